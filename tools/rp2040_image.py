#!/usr/bin/env python3
"""RP2040 images: boot2's checksum and the UF2 container (`make firmware BOARD=pico`).

    rp2040_image.py boot2 BOOT2.bin OUT.bin     pad boot2 to 252 bytes, append its CRC-32
    rp2040_image.py uf2 IMAGE.bin OUT.uf2       a UF2 file of the flash image at 0x10000000

The boot ROM runs boot2 only when the CRC-32 over its first 252 bytes (polynomial
0x04C11DB7, initial value 0xFFFFFFFF, bits not reflected, no final XOR: CRC-32/MPEG-2) is
the word that follows them. The UF2 container (https://github.com/microsoft/uf2) carries
256 bytes of the image per 512-byte block with the RP2040 family ID, which the Pico's boot
drive (BOOTSEL) writes to flash. tests/test_pico.py and tools/rp2040js_pico.mjs read both
back.
"""

from __future__ import annotations

import struct
import sys
from pathlib import Path

BOOT2_CODE = 252
FLASH_BASE = 0x10000000
UF2_MAGIC = (0x0A324655, 0x9E5D5157, 0x0AB16F30)
UF2_FLAG_FAMILY = 0x00002000
RP2040_FAMILY = 0xE48BFF56
UF2_PAYLOAD = 256


def crc32_mpeg2(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b << 24
        for _ in range(8):
            crc = ((crc << 1) ^ 0x04C11DB7) if crc & 0x80000000 else crc << 1
            crc &= 0xFFFFFFFF
    return crc


def boot2(code: bytes) -> bytes:
    if len(code) > BOOT2_CODE:
        raise ValueError(f"boot2 is {len(code)} bytes, more than the {BOOT2_CODE} it may have")
    code = code.ljust(BOOT2_CODE, b"\0")
    return code + struct.pack("<I", crc32_mpeg2(code))


def uf2(image: bytes, base: int = FLASH_BASE) -> bytes:
    chunks = [image[i:i + UF2_PAYLOAD] for i in range(0, len(image), UF2_PAYLOAD)]
    out = bytearray()
    for n, chunk in enumerate(chunks):
        head = struct.pack("<8I", UF2_MAGIC[0], UF2_MAGIC[1], UF2_FLAG_FAMILY,
                           base + n * UF2_PAYLOAD, UF2_PAYLOAD, n, len(chunks), RP2040_FAMILY)
        out += head + chunk.ljust(476, b"\0") + struct.pack("<I", UF2_MAGIC[2])
    return bytes(out)


def main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[0] not in ("boot2", "uf2"):
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 1
    data = Path(argv[1]).read_bytes()
    try:
        out = boot2(data) if argv[0] == "boot2" else uf2(data)
    except ValueError as exc:
        print(f"rp2040_image: {argv[1]}: {exc}", file=sys.stderr)
        return 2
    Path(argv[2]).write_bytes(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
