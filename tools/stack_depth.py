"""The deepest stack a board image can use, from gcc's own call graph.

    python tools/stack_depth.py CI_DIR --root Reset_Handler --isr uart0_irq \
        --indirect port_getc,port_write,port_ticks [--json]

CI_DIR holds the .ci files of `gcc -fcallgraph-info=su` for every source of the image
(firmware/ports/boards.mk, `make stack BOARD=...`). Each function's frame is gcc's
static figure; the depth is the largest sum of frames along a call chain from the root,
plus the Cortex-M exception frame (32 bytes) and the deepest interrupt handler's chain,
which can arrive at that point. A call through a pointer (`__indirect_call`) is charged
the deepest of the --indirect functions (the fr_port callbacks: fr_device.c calls nothing
else through a pointer). libgcc's routines have no .su figure: each is charged
--lib-frame bytes (their pushes are at most a few registers). Recursion, a dynamic frame
or a call to a function that is neither in the graph nor a known library routine is an
error: the figure would not be a bound. Functions written in ARM assembly (--asm: the C
files whose top-level `.pushsection ...,%progbits` blocks define them, fr_fixed.c's
Thumb-1 forms) have no .ci node: each is charged the sum of its PUSH lists and SUB SP
immediates, and calls what its BL instructions name. Exit status: 0, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
FRAME = re.compile(r"\\n(\d+) bytes \((static|dynamic[^)]*|bounded)\)")
EXCEPTION_FRAME = 32
LIBRARY = re.compile(r"^(__aeabi_\w+|__\w+[sdt]i[23]|__(u?div|u?mod|clz|ctz|popcount)\w*|"
                     r"mem(cpy|set|move|cmp)|strlen)$")


class GraphError(Exception):
    pass


ASM_BLOCK = re.compile(r'\.pushsection \.text\.\w+,\\"ax\\",%progbits(.*?)\.popsection', re.S)
ASM_FUNC = re.compile(r'"(\w+):\\n"(.*?)"\.size \1,', re.S)
ASM_PUSH = re.compile(r'\\tpush \{([^}]*)\}')       # "\tpush {r4, lr}\n" in the C string
ASM_SUB_SP = re.compile(r'\\tsub sp, #(\d+)')
ASM_BL = re.compile(r'\\tbl (\w+)')
ASM_MACRO = re.compile(r'"\.macro .*?"\.endm', re.S)


def load_asm(sources: list, frames: dict, calls: dict) -> None:
    """Add the assembly functions of each C source to the graph (see the module doc)."""
    for src in sources:
        text = Path(src).read_text()
        for macro in ASM_MACRO.findall(text):   # its PUSH or BL would go uncounted
            if ASM_PUSH.search(macro) or ASM_SUB_SP.search(macro) or ASM_BL.search(macro):
                raise GraphError(f"{src}: an assembly macro pushes or calls; write it out")
        for block in ASM_BLOCK.findall(text):
            for name, body in ASM_FUNC.findall(block):
                if name in frames:
                    raise GraphError(f"{name}: both in the call graph and in {src}'s assembly")
                pushed = sum(4 * len([r for r in regs.split(",") if r.strip()])
                             for regs in ASM_PUSH.findall(body))
                frames[name] = pushed + sum(int(n) for n in ASM_SUB_SP.findall(body))
                calls[name] = ASM_BL.findall(body)


def load(ci_dir: Path):
    """(frame bytes by function, callees by function) over every .ci file."""
    frames, calls = {}, {}
    files = sorted(ci_dir.glob("*.ci"))
    if not files:
        raise GraphError(f"{ci_dir}: no .ci files (built with -fcallgraph-info=su?)")
    for f in files:
        text = f.read_text()
        for title, label in NODE.findall(text):
            m = FRAME.search(label)
            if m:
                if m.group(2) != "static":
                    raise GraphError(f"{title}: a {m.group(2)} frame has no static bound")
                frames[title] = int(m.group(1))
        for src, dst in EDGE.findall(text):
            calls.setdefault(src, []).append(dst)
    return frames, calls


def resolve(name: str, frames: dict) -> str:
    """A node's title: a global's name, or a static's `file:name` (unique)."""
    if name in frames:
        return name
    hits = [t for t in frames if t.endswith(":" + name)]
    if len(hits) == 1:
        return hits[0]
    raise GraphError(f"{name}: {'no' if not hits else 'more than one'} such function in the graph")


def deepest(root: str, frames: dict, calls: dict, indirect: list, lib_frame: int):
    """(bytes, chain) of the deepest path from root."""
    memo, on_path = {}, set()

    def walk(fn):
        if fn in memo:
            return memo[fn]
        if fn in on_path:
            raise GraphError(f"recursion through {fn}: no static bound")
        on_path.add(fn)
        best = (0, [])
        for callee in calls.get(fn, []):
            if callee == "__indirect_call":
                options = [walk(resolve(n, frames)) for n in indirect]
                if not options:
                    raise GraphError(f"{fn} calls through a pointer and no --indirect is given")
                sub = max(options, key=lambda o: o[0])
            elif callee in frames or any(t.endswith(":" + callee) for t in frames):
                sub = walk(resolve(callee, frames) if callee not in frames else callee)
            elif LIBRARY.match(callee):
                sub = (lib_frame, [f"{callee} (library, {lib_frame})"])
            else:
                raise GraphError(f"{fn} calls {callee}, which is not in the call graph")
            if sub[0] > best[0]:
                best = sub
        on_path.discard(fn)
        own = frames[fn]
        memo[fn] = (own + best[0], [f"{fn.rsplit(':', 1)[-1]} {own}"] + best[1])
        return memo[fn]

    return walk(resolve(root, frames))


def measure(ci_dir: Path, root: str, isrs: list, indirect: list, lib_frame: int = 24,
            asm: list = ()) -> dict:
    frames, calls = load(ci_dir)
    # only the assembly the image calls and gcc did not compile counts
    asm_frames, asm_calls = {}, {}
    load_asm(asm, asm_frames, asm_calls)
    for name in asm_frames:
        if name not in frames:
            frames[name], calls[name] = asm_frames[name], asm_calls[name]
    main_bytes, chain = deepest(root, frames, calls, indirect, lib_frame)
    isr_bytes, isr_chain = max((deepest(i, frames, calls, indirect, lib_frame) for i in isrs),
                               key=lambda o: o[0], default=(0, []))
    total = main_bytes + (EXCEPTION_FRAME + isr_bytes if isrs else 0)
    return {"bytes": total, "chain_bytes": main_bytes, "chain": chain,
            "interrupt_bytes": EXCEPTION_FRAME + isr_bytes if isrs else 0,
            "interrupt_chain": isr_chain}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("ci_dir", type=Path)
    ap.add_argument("--root", default="Reset_Handler")
    ap.add_argument("--isr", default="", help="comma-separated interrupt handlers")
    ap.add_argument("--indirect", default="", help="comma-separated targets of pointer calls")
    ap.add_argument("--lib-frame", type=int, default=24)
    ap.add_argument("--asm", default="", help="comma-separated C sources with ARM assembly functions")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    split = lambda s: [x for x in s.split(",") if x]  # noqa: E731
    try:
        r = measure(args.ci_dir, args.root, split(args.isr), split(args.indirect), args.lib_frame,
                    split(args.asm))
    except (GraphError, OSError) as exc:
        print(f"stack_depth: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(r, indent=1))
    else:
        print(f"deepest stack {r['bytes']} bytes: {' -> '.join(r['chain'])} = {r['chain_bytes']}"
              f", plus an interrupt {r['interrupt_bytes']} ({' -> '.join(r['interrupt_chain'])}"
              f" and the exception frame {EXCEPTION_FRAME})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
