#!/usr/bin/env python3
"""Writes the protocol's golden vectors (tests/vectors/*.txt) from host/fixray/protocol.py.

Run it only when the protocol changes on purpose (and bump the version in
docs/protocol.md); both the C tests (tests/c/core_tests.c) and the Python tests
(tests/test_protocol.py) check the committed files, so a drift on either side fails.

    frames.txt:  <name> <payload hex: type seq body, no crc> <frame hex: cobs(payload+crc) 00>
    scenes.txt:  <name> <expected fr_err> <header hex> <spheres body hex or ->
    rle.txt:     <name> <bpp> <width> <pixels hex> <RLE code hex>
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


def rle_spec(px: bytes, bpp: int) -> bytes:
    """RLE exactly as docs/protocol.md words it, written from the text: packets of at most
    128 pixels, h >= 0x80 one pixel repeated (h & 0x7F) + 1 times, h < 0x80 a literal of
    h + 1 pixels; runs of 2 or more equal pixels are coded as runs."""
    p = [px[i:i + bpp] for i in range(0, len(px), bpp)]
    out, i = bytearray(), 0
    while i < len(p):
        j = i + 1
        while j < len(p) and j - i < 128 and p[j] == p[i]:
            j += 1
        if j - i >= 2:
            out += bytes([0x80 | (j - i - 1)]) + p[i]
        else:   # a literal runs up to the next pair of equal pixels
            while j < len(p) and j - i < 128 and not (j + 1 < len(p) and p[j] == p[j + 1]):
                j += 1
            out += bytes([j - i - 1]) + b"".join(p[i:j])
        i = j
    return bytes(out)


def _distinct(n: int, bpp: int, base: int = 0) -> bytes:
    """n pixels no two neighbours of which are equal (and no byte pattern repeats)."""
    return b"".join(((base + 37 * k + 1) * 0x10101 & (1 << 8 * bpp) - 1).to_bytes(bpp, "little")
                    for k in range(n))


def _run(n: int, bpp: int, v: int = 0xA5C3E1) -> bytes:
    return (v & (1 << 8 * bpp) - 1).to_bytes(bpp, "little") * n


# Runs and literals at the packet limits (128 pixels: a count of 7 bits), and lines that
# mix them; every count a 6-bit, off-by-one or sign slip would change is here.
RLE = [(f"{kind}_{n}_bpp{bpp}", bpp, (_run if kind == "run" else _distinct)(n, bpp))
       for bpp in (2, 3) for kind, ns in (("run", (1, 2, 3, 63, 64, 65, 127, 128, 129, 256, 257)),
                                           ("literal", (1, 2, 127, 128, 129, 256)))
       for n in ns] + [
    (f"mixed_bpp{bpp}", bpp, _distinct(3, bpp) + _run(2, bpp) + _distinct(1, bpp, 9)
     + _run(129, bpp, 0x123456) + _distinct(128, bpp, 500) + _run(127, bpp) + _distinct(2, bpp, 7))
    for bpp in (2, 3)]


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

    lines = [f"{name} {bpp} {len(px) // bpp} {px.hex()} {rle_spec(px, bpp).hex()}"
             for name, bpp, px in RLE]
    (out / "rle.txt").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
