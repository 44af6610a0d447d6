#!/usr/bin/env python3
"""Where do a board's instructions go? Renders a scene on `qemu-BOARD[:PROFILE]` with
QEMU logging every translated block it executes, then charges each instruction to
its function and source line (arm-none-eabi-addr2line) and prints the top entries.

Counts are exact instruction counts of the emulated image (the same ones
`-icount shift=0` turns into DONE ticks), so they show what the profile costs on
that core, not on the host. The log grows ~9 bytes per instruction: use a small
scene (--scale shrinks one uniformly).

    tools/qemu_profile.py demo --board microbit --scale 0.25
    tools/qemu_profile.py overlap --board microbit --profile fx32-12 --lines 30
"""
import argparse
import collections
import json
import os
import subprocess
import sys
import tempfile
from importlib import resources
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from fixray.devices import qemu  # noqa: E402


def scaled_scene(name: str, k: float) -> dict:
    path = Path(name)
    if path.exists():
        s = json.loads(path.read_text())
    else:
        s = json.loads((resources.files("fixray") / "scenes" / f"{name}.json").read_text())
    if k == 1.0:
        return s
    s["width"], s["height"] = max(1, round(s["width"] * k)), max(1, round(s["height"] * k))
    s["viewer"] = [v * k for v in s["viewer"]]
    if "light" in s:
        s["light"] = [v * k for v in s["light"]]
    if "lights" in s:
        s["lights"] = [[v * k for v in l] if isinstance(l, list) else
                       {**l, "position": [v * k for v in l["position"]]} for l in s["lights"]]
    # shadow/ambient settings and sphere materials are scale-free
    for sp in s["spheres"]:
        sp["center"] = [v * k for v in sp["center"]]
        sp["radius"] *= k
    return s


def parse(log: Path) -> collections.Counter:
    blocks: dict[int, list[int]] = {}
    runs: collections.Counter = collections.Counter()
    pending = None
    with open(log, errors="replace") as f:
        for line in f:
            if line.startswith("IN:"):
                pending = []
            elif line.startswith("0x") and pending is not None:
                pending.append(int(line[:10], 16))
            elif line.startswith("Trace"):
                pc = int(line.split("[")[1].split("/")[1], 16)
                if pending is not None:
                    blocks.setdefault(pc, pending)
                    pending = None
                runs[pc] += 1
    per_pc: collections.Counter = collections.Counter()
    for pc, n in runs.items():
        for ipc in blocks.get(pc, [pc]):
            per_pc[ipc] += n
    return per_pc


def by_symbol(elf: Path, per_pc: collections.Counter) -> tuple[collections.Counter, collections.Counter]:
    """Instructions per out-of-line function (the ELF symbol whose range holds
    the pc): what a call costs, everything it inlined included; and its calls."""
    nm = subprocess.run(["arm-none-eabi-nm", "-S", "--defined-only", str(elf)],
                        capture_output=True, text=True).stdout.split("\n")
    spans = []
    for row in nm:
        f = row.split()
        if len(f) == 4 and f[2] in "tTwW":
            start = int(f[0], 16) & ~1   # the Thumb bit
            spans.append((start, start + int(f[1], 16), f[3]))
    out: collections.Counter = collections.Counter()
    calls: collections.Counter = collections.Counter()
    for pc, n in per_pc.items():
        span = next(((a, s) for a, b, s in spans if a <= pc < b), (None, "?"))
        out[span[1]] += n
        if pc == span[0]:   # the entry instruction runs once a call (no loop jumps to it)
            calls[span[1]] += n
    return out, calls


def inclusive(elf: Path, per_pc: collections.Counter) -> collections.Counter:
    """Instructions per function with everything it inlined, counted once for
    each function on the pc's inline chain (addr2line -i): what an inlined
    step such as a kernel's fk_* function costs at all its call sites."""
    addrs = sorted(per_pc)
    out = subprocess.run(["arm-none-eabi-addr2line", "-f", "-i", "-a", "-e", str(elf)] +
                         [hex(x) for x in addrs], capture_output=True, text=True).stdout
    incl: collections.Counter = collections.Counter()
    chain: list[str] = []
    pc = None
    lines = out.split("\n")
    for i, row in enumerate(lines + ["0x"]):
        if row.startswith("0x"):
            if pc is not None:
                for name in set(chain):
                    incl[name] += per_pc[pc]
            pc = int(row, 16) if len(row) > 2 else None
            chain = []
        elif row and not row.startswith("/") and ":" not in row:
            chain.append(row)
    return incl


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", help="bundled scene name or .json path")
    ap.add_argument("--board", default="microbit", choices=sorted(qemu.BOARDS))
    ap.add_argument("--profile", default="", help="number profile (default: the board's fx64)")
    ap.add_argument("--scale", type=float, default=1.0, help="shrink the scene uniformly")
    ap.add_argument("--lines", type=int, default=25, help="entries per table")
    ap.add_argument("--annotate", metavar="FUNC", action="append", default=[],
                    help="also print FUNC's disassembly with each instruction's count")
    a = ap.parse_args(argv)

    with tempfile.TemporaryDirectory() as td:
        td = Path(td)
        sc = td / "scene.json"
        sc.write_text(json.dumps(scaled_scene(a.scene, a.scale)))
        log = td / "qemu.log"
        wrap = td / "qemu-logging.sh"
        wrap.write_text(f'#!/bin/sh\nexec {qemu.QEMU} "$@" -d exec,nochain,in_asm -D {log}\n')
        wrap.chmod(0o755)
        dev = f"qemu-{a.board}" + (f":{a.profile}" if a.profile else "")
        env = dict(os.environ, FIXRAY_QEMU=str(wrap))
        r = subprocess.run([sys.executable, "-m", "fixray", "render", str(sc), "-d", dev,
                            "-o", str(td / "out.png"), "--timeout", "120"],
                           env={**env, "PYTHONPATH": str(ROOT / "host")})
        if r.returncode != 0:
            return r.returncode
        per_pc = parse(log)
    elf = qemu.ensure_built(a.board, a.profile).with_suffix(".elf")
    addrs = sorted(per_pc)
    out = subprocess.run(["arm-none-eabi-addr2line", "-f", "-e", str(elf)] +
                         [hex(x) for x in addrs], capture_output=True, text=True).stdout.split("\n")
    total = sum(per_pc.values())
    by_sym, calls = by_symbol(elf, per_pc)
    by_incl = inclusive(elf, per_pc)
    by_fn: collections.Counter = collections.Counter()
    by_line: collections.Counter = collections.Counter()
    for i, pc in enumerate(addrs):
        by_fn[out[2 * i]] += per_pc[pc]
        by_line[out[2 * i + 1].rsplit("/", 1)[-1].split(" ")[0]] += per_pc[pc]
    print(f"{total} instructions executed (boot, link and render) on {dev}")
    for title, table in (("function, inlined code in its caller", by_sym),
                         ("function and all it inlined (a pc counts for each)", by_incl),
                         ("function, inlined code in itself", by_fn), ("source line", by_line)):
        print(f"\n  share  {title}")
        for k, v in table.most_common(a.lines):
            per_call = f"  ({calls[k]} calls, {v / calls[k]:.0f} each)" if table is by_sym and calls[k] else ""
            print(f"{100 * v / total:6.2f}%  {k}{per_call}")
    for name in a.annotate:
        annotate(elf, name, per_pc)
    return 0


def annotate(elf: Path, name: str, per_pc: collections.Counter) -> None:
    """FUNC's disassembly (objdump), each instruction prefixed by how often it ran."""
    dis = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", str(elf)],
                         capture_output=True, text=True).stdout.split("\n")
    inside = False
    print(f"\n  count  {name}")
    for row in dis:
        if row.endswith(">:"):
            inside = row.split("<", 1)[1].split(">")[0] in (name, *[name + s for s in (".constprop.0", ".isra.0", ".part.0")])
            continue
        if inside and ":" in row and row.strip():
            try:
                pc = int(row.split(":")[0], 16)
            except ValueError:
                continue
            print(f"{per_pc.get(pc, 0):8d} {row.strip()}")


if __name__ == "__main__":
    sys.exit(main())
