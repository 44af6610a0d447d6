#!/usr/bin/env python3
"""Writes the protocol's golden vectors (tests/vectors/*.txt) from host/fixray/protocol.py.

Run it only when the protocol changes on purpose (and bump the version in
docs/protocol.md); both the C tests (tests/c/core_tests.c) and the Python tests
(tests/test_protocol.py) check the committed files, so a drift on either side fails.

    frames.txt:  <name> <payload hex: type seq body, no crc> <frame hex: cobs(payload+crc) 00>
    scenes.txt:  <name> <expected fr_err> <header hex> <spheres body hex or ->
"""

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from fixray import protocol as P  # noqa: E402
from fixray.scene import compile_scene, parse_scene  # noqa: E402

FRAMES = [
    ("hello_req", P.HELLO_REQ, 0, b""),
    ("render_all", P.RENDER, 5, P.render_request(0, 240)),
    ("render_mask", P.RENDER, 6, P.render_request(3, 12, P.PIX_RGB565, P.COMP_RLE, 8,
                                                  rows={3, 4, 9, 14})),
    ("credit", P.CREDIT, 7, P.credit(6, 260)),
    ("line_rle", P.LINE, 8, b"\x05\x00\x02\x01" + bytes([0x83, 0x00, 0xF8, 0x01, 0x1F, 0x00,
                                                           0xE0, 0x07])),
    ("zeros", P.ACK, 0, b"\x00\x00\x00"),
    ("seq_255", P.HELLO_REQ, 255, b""),
    ("run_254", P.LINE, 1, bytes([7]) * 250),        # payload+crc crosses one full block
    ("run_600", P.LINE, 2, bytes(range(1, 256)) * 2 + bytes(range(1, 91))),
    ("line_zeros", P.LINE, 3, b"\x00\x01" + b"\x01" + b"\x00" * 30),
    ("error", P.ERROR, 9, b"\xde\xff\x11\x02\x00" + bytes([14]) + b"spheres.radius"),
]


def main() -> None:
    out = ROOT / "tests" / "vectors"
    lines = []
    for name, t, seq, body in FRAMES:
        payload = bytes([t, seq]) + body
        lines.append(f"{name} {payload.hex()} {P.encode_frame(t, seq, body).hex()}")
    (out / "frames.txt").write_text("\n".join(lines) + "\n")

    lines = []
    for path in sorted((out / "scenes").glob("*.json")):
        spec = json.loads(path.read_text())
        expect = spec.pop("_expect_device_error", 0)
        comp = compile_scene(parse_scene(spec, path.stem))
        chunks = comp.sphere_chunks(1 << 16)
        body = chunks[0].hex() if chunks else "-"
        lines.append(f"{path.stem} {expect} {comp.header.hex()} {body}")
    (out / "scenes.txt").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
