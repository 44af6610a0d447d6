#!/usr/bin/env python3
"""Where do the Uno's cycles go? Renders a scene on the simavr Uno with the harness
counting the cycles spent at every instruction address (`simavr-uno --profile`), then
charges them to functions (avr-nm) and, with --lines, source lines (avr-addr2line).

simavr is cycle-accurate, so these are ATmega328P cycles; they are self cycles (a
function's own instructions: libgcc's helpers such as __mulsi3 show up as themselves).
Everything from boot to the end of the render is counted; the idle wait for the host's
bytes (the sleep in uno_uart_getc) is shown apart.

    tools/uno_profile.py                   uno4, the image make firmware BOARD=uno builds
    tools/uno_profile.py --elf out/fw/uno/fixray.elf --lines 30
    tools/uno_profile.py --stack           also the call chain when the stack was deepest

--stack reads the harness's snapshot of the stack at its lowest point (`--stats`): every
two bytes there that are the address after a call instruction are a return address, so
the chain is listed innermost first with the stack depth at each frame.
"""
from __future__ import annotations

import argparse
import bisect
import collections
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from fixray.devices import simavr  # noqa: E402
from fixray.scene import load_scene  # noqa: E402
from fixray.session import Session  # noqa: E402


sized: set[str] = set()   # functions avr-nm gives a size (C; the rest are assembly)


def functions(elf: Path) -> list[tuple[int, int, str]]:
    out = subprocess.run(["avr-nm", "-S", "-n", "-C", str(elf)], check=True,
                         capture_output=True, text=True).stdout
    funcs = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tTwW":
            funcs.append((int(parts[0], 16), int(parts[1], 16), parts[3]))
            sized.add(parts[3])
        elif len(parts) == 3 and parts[1] in "tTwW" and not parts[2].startswith("."):
            # a routine written in assembly has no size: it runs to the next symbol
            funcs.append((int(parts[0], 16), -1, parts[2]))
    for i, (start, size, name) in enumerate(funcs):
        if size < 0:
            end = next((f[0] for f in funcs[i + 1:] if f[0] > start), start + 2)
            funcs[i] = (start, end - start, name)
    return funcs


def return_sites(elf: Path) -> set[int]:
    """Byte addresses right after each call instruction (call, rcall, icall, eicall)."""
    import re
    dis = subprocess.run(["avr-objdump", "-d", str(elf)], check=True, capture_output=True,
                         text=True).stdout
    sites = set()
    for line in dis.splitlines():
        m = re.match(r"^\s+([0-9a-f]+):\t((?:[0-9a-f]{2} )+)\s*\t(r?call|e?icall)\b", line)
        if m:
            sites.add(int(m[1], 16) + len(m[2].split()))
    return sites


def deepest_chain(elf: Path, stats: dict) -> list[tuple[int, str]]:
    """(depth in bytes below RAMEND, function) innermost first, from the stack snapshot."""
    funcs = functions(elf)
    starts = [f[0] for f in funcs]

    def name(addr: int) -> str:
        i = bisect.bisect_right(starts, addr) - 1
        return funcs[i][2] if i >= 0 else f"?{addr:#x}"

    sites = return_sites(elf)
    raw = bytes.fromhex(stats.get("min_sp_stack", ""))
    chain = [(len(raw), name(stats.get("min_sp_pc", 0)))]
    i = 0
    while i + 1 < len(raw):
        addr = ((raw[i] << 8) | raw[i + 1]) * 2   # pushed high byte lowest: big-endian words
        if addr in sites:
            chain.append((len(raw) - i, name(addr - 2)))
            i += 2
        else:
            i += 1
    return chain


def run(elf: Path, scene_name: str, prof: Path, stats: Path | None = None) -> int:
    import serial
    proc = subprocess.Popen([str(simavr.harness()), "--profile", str(prof)] +
                            (["--stats", str(stats)] if stats else []) + [str(elf)],
                            stdout=subprocess.PIPE, text=True)
    url = None
    for line in proc.stdout:
        if line.startswith("fixray-simavr: pty "):
            url = line.split()[2]
            break
    if url is None:
        proc.wait()
        raise SystemExit("uno_profile: the harness did not start")
    port = serial.serial_for_url(url, timeout=0.2)
    try:
        scene = load_scene(scene_name)
        sess = Session(port, timeout=120.0, retries=1)
        sess.hello()
        sess.load_scene(scene)
        res = sess.render(scene)
    finally:
        port.close()
        simavr.stop(proc)
    return res.render_ticks


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", nargs="?", default="uno4")
    ap.add_argument("--elf", type=Path, default=None, help="default: build and use out/fw/uno")
    ap.add_argument("--top", type=int, default=25, help="functions to list")
    ap.add_argument("--lines", type=int, default=0, help="also list the N costliest lines")
    ap.add_argument("--stack", action="store_true", help="also the call chain at the deepest stack")
    args = ap.parse_args(argv)
    if args.elf is None:
        simavr.ensure_built()
        args.elf = simavr.image()
    with tempfile.TemporaryDirectory() as d:
        prof = Path(d) / "profile.txt"
        stats_path = Path(d) / "stats.json"
        render_ticks = run(args.elf, args.scene, prof, stats_path)
        stats = simavr.read_stats(stats_path)
        samples = [(int(a, 16), int(c)) for a, c in
                   (line.split() for line in prof.read_text().splitlines())]
    funcs = functions(args.elf)
    starts = [f[0] for f in funcs]
    per_fn: collections.Counter = collections.Counter()
    for addr, cyc in samples:
        i = bisect.bisect_right(starts, addr) - 1
        name = funcs[i][2] if i >= 0 and addr < funcs[i][0] + max(funcs[i][1], 2) else f"?{addr:#x}"
        per_fn[name] += cyc
    idle = per_fn.pop("uno_uart_getc", 0)
    busy = sum(per_fn.values())
    print(f"{args.scene}: DONE render ticks {render_ticks} ({render_ticks / simavr.CLOCK_HZ:.3f} s "
          f"at 16 MHz); {busy} busy cycles from boot, {idle} in uno_uart_getc (idle wait)")
    print(f"{'cycles':>12} {'%busy':>6}  function")
    for name, cyc in per_fn.most_common(args.top):
        print(f"{cyc:12d} {100 * cyc / busy:6.2f}  {name}")
    if args.stack:
        print(f"\ndeepest stack: {stats['stack_bytes']} bytes (lowest SP {stats['min_sp']:#x}); "
              f"call chain, innermost first, with the depth below RAMEND:")
        for depth, fn in deepest_chain(args.elf, stats):
            print(f"  {depth:5d}  {fn}")
    if args.lines:
        asm = {name for _, _, name in funcs if name not in sized}
        top = sorted(samples, key=lambda s: -s[1])
        per_line: collections.Counter = collections.Counter()
        addrs = [f"{a:x}" for a, _ in top]
        out = subprocess.run(["avr-addr2line", "-e", str(args.elf)] + addrs[:4000],
                             check=True, capture_output=True, text=True).stdout.splitlines()
        for (a, c), where in zip(top, out):
            i = bisect.bisect_right(starts, a) - 1
            fn = funcs[i][2] if i >= 0 else "?"
            if fn.startswith("__") or fn in asm:   # libgcc, avr-libc, our assembly: no line
                where = f"({fn})"
            per_line[where.replace(str(ROOT) + "/", "")] += c
        print(f"\n{'cycles':>12} {'%busy':>6}  source line")
        for where, cyc in per_line.most_common(args.lines):
            print(f"{cyc:12d} {100 * cyc / busy:6.2f}  {where}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
