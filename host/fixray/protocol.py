"""Protocol v1, host side: frames and messages exactly as docs/protocol.md defines them.

A frame on the wire is COBS(type, seq, body..., crc32-le) followed by 0x00. The CRC is
zlib's CRC-32 over type..body. Golden vectors in tests/vectors/ pin both this module and
the firmware's C to the same bytes.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass

from cobs import cobs

VERSION = 1

HELLO_REQ, SCENE_HEADER, SCENE_SPHERES, RENDER = 0x01, 0x10, 0x11, 0x20
HELLO, ACK, LINE, DONE, ERROR = 0x80, 0x81, 0x82, 0x83, 0xEE

PIX_RGB888 = 1
PIXEL_FORMATS = {PIX_RGB888: "rgb888"}

PROFILES = {1: "fx64", 2: "fx32", 3: "f32"}

FEAT_DIFFUSE, FEAT_SHADOWS, FEAT_HIGHLIGHTS, FEAT_MULTILIGHT = 1, 2, 4, 8
FEATURE_NAMES = {FEAT_DIFFUSE: "diffuse", FEAT_SHADOWS: "shadows",
                 FEAT_HIGHLIGHTS: "highlights", FEAT_MULTILIGHT: "multilight"}

FRAME_OVERHEAD = 6  # type, seq, crc32
HEADER_FIXED = 33
LIGHT_BYTES = 12
SPHERE_BYTES = 33

ERROR_NAMES = {
    -5: "I/O error", -12: "exceeds the device's limits", -16: "not valid now",
    -22: "malformed", -34: "out of range", -61: "no scene loaded",
    -71: "unknown request", -74: "CRC mismatch", -90: "frame too long",
    -95: "feature not compiled into the device",
}


class FrameError(ValueError):
    """A frame that fails COBS decoding, its length check or its CRC."""


def encode_frame(msg_type: int, seq: int, body: bytes = b"") -> bytes:
    payload = bytes([msg_type, seq & 0xFF]) + body
    payload += struct.pack("<I", zlib.crc32(payload))
    return cobs.encode(payload) + b"\x00"


@dataclass(frozen=True)
class Frame:
    type: int
    seq: int
    body: bytes


def decode_frame(encoded: bytes) -> Frame:
    """Decodes one frame without its 0x00 delimiter."""
    try:
        payload = cobs.decode(encoded)
    except cobs.DecodeError as exc:
        raise FrameError(f"bad COBS: {exc}") from None
    if len(payload) < FRAME_OVERHEAD:
        raise FrameError(f"frame of {len(payload)} bytes is shorter than {FRAME_OVERHEAD}")
    (crc,) = struct.unpack_from("<I", payload, len(payload) - 4)
    if zlib.crc32(payload[:-4]) != crc:
        raise FrameError("CRC mismatch")
    return Frame(payload[0], payload[1], payload[2:-4])


def _take_str(body: bytes, pos: int) -> tuple[str, int]:
    n = body[pos]
    return body[pos + 1:pos + 1 + n].decode("ascii", "replace"), pos + 1 + n


@dataclass(frozen=True)
class Hello:
    version: int
    profile: str
    coord_frac: int
    coef_frac: int
    max_spheres: int
    max_lights: int
    max_width: int
    features: int
    pixel_formats: int
    rx_max: int
    board: str
    tick_unit: str

    @property
    def feature_names(self) -> list[str]:
        return [n for bit, n in FEATURE_NAMES.items() if self.features & bit]

    def as_dict(self) -> dict:
        return {
            "protocol": self.version, "profile": self.profile, "board": self.board,
            "number_format": {"coordinates": f"Q.{self.coord_frac}",
                              "coefficients": f"Q.{self.coef_frac}"},
            "limits": {"max_spheres": self.max_spheres, "max_lights": self.max_lights,
                       "max_width": self.max_width, "rx_max": self.rx_max},
            "features": self.feature_names,
            "pixel_formats": [n for b, n in PIXEL_FORMATS.items() if self.pixel_formats & b],
            "tick_unit": self.tick_unit,
        }


def parse_hello(body: bytes) -> Hello:
    if len(body) < 17:
        raise FrameError("HELLO too short")
    (ver, prof, cf, kf, msph, mlight, mwidth, feat, pix, rxmax, _r) = struct.unpack_from(
        "<BBBBHBHBBHB", body)
    pos = 14
    pname, pos = _take_str(body, pos)
    board, pos = _take_str(body, pos)
    unit, pos = _take_str(body, pos)
    return Hello(ver, pname or PROFILES.get(prof, f"profile-{prof}"), cf, kf, msph, mlight,
                 mwidth, feat, pix, rxmax, board, unit)


@dataclass(frozen=True)
class Done:
    render_ticks: int
    total_ticks: int
    row0: int
    count: int
    tick_unit: str


def parse_done(body: bytes) -> Done:
    busy, total, row0, count = struct.unpack_from("<QQHH", body)
    unit, _ = _take_str(body, 20)
    return Done(busy, total, row0, count, unit)


def parse_error(body: bytes) -> tuple[int, int, int, str]:
    code, req, index = struct.unpack_from("<hBh", body)
    what, _ = _take_str(body, 5)
    return code, req, index, what


def parse_ack(body: bytes) -> tuple[int, int]:
    req, value = struct.unpack_from("<BH", body)
    return req, value


def render_request(row0: int, count: int, pixel_format: int = PIX_RGB888) -> bytes:
    return struct.pack("<HHB", row0, count, pixel_format)


def parse_line(body: bytes) -> tuple[int, int, bytes]:
    row, fmt = struct.unpack_from("<HB", body)
    return row, fmt, body[3:]
