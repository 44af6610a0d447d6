#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz harnesses (tests/fuzz/corpus/{frames,scene}/) from
host/fixray/protocol.py, so the fuzzer starts from real protocol traffic. Run it when the
protocol changes; libFuzzer's own finds go to out/fuzz/, reproducers to tests/fuzz/crashes/.

    frames/  raw bytes from the host: whole sessions, garbage, cut and over-long frames
    scene/   [header length:u8] [SCENE_HEADER body] [sphere records...]
"""

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from fixray import protocol as P  # noqa: E402
from fixray.scene import compile_scene, load_scene, parse_scene  # noqa: E402


def scenes():
    for path in sorted((ROOT / "tests" / "vectors" / "scenes").glob("*.json")):
        spec = json.loads(path.read_text())
        spec.pop("_expect_device_error", None)
        yield path.stem, compile_scene(parse_scene(spec, path.stem))
    for name in ("demo", "many", "flat"):
        yield name, compile_scene(load_scene(name))


def main() -> None:
    out = ROOT / "tests" / "fuzz" / "corpus"
    (out / "frames").mkdir(parents=True, exist_ok=True)
    (out / "scene").mkdir(parents=True, exist_ok=True)
    f = P.encode_frame
    for name, comp in scenes():
        (out / "scene" / name).write_bytes(bytes([len(comp.header)]) + comp.header
                                           + b"".join(comp.spheres))
        upload = f(P.SCENE_HEADER, 1, comp.header) + b"".join(
            f(P.SCENE_SPHERES, 2 + i, c) for i, c in enumerate(comp.sphere_chunks(256)))
        render = f(P.RENDER, 9, P.render_request(0, 3, P.PIX_RGB565, P.COMP_RLE, 2))
        credits = f(P.CREDIT, 10, P.credit(9, 1)) + f(P.CREDIT, 11, P.credit(9, 2))
        masked = f(P.RENDER, 12, P.render_request(1, 9, P.PIX_RGB888, P.COMP_NONE, 1,
                                                  rows={1, 5, 9}))
        (out / "frames" / f"session_{name}").write_bytes(
            f(P.HELLO_REQ, 0) + upload + render + credits + masked)
    (out / "frames" / "garbage_then_hello").write_bytes(
        bytes(range(1, 200)) + b"\x00" + f(P.HELLO_REQ, 0))
    (out / "frames" / "too_long").write_bytes(b"\x07" * 600 + b"\x00" + f(P.HELLO_REQ, 1))
    (out / "frames" / "cut_frame").write_bytes(f(P.RENDER, 3, P.render_request(0, 9))[:6]
                                               + f(P.HELLO_REQ, 4))


if __name__ == "__main__":
    main()
