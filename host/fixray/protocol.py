"""Protocol v2, host side: frames and messages exactly as docs/protocol.md defines them.

A frame on the wire is COBS(type, seq, body..., crc32-le) followed by 0x00. The CRC is
zlib's CRC-32 over type..body. Golden vectors in tests/vectors/ pin both this module and
the firmware's C to the same bytes.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from cobs import cobs

VERSION = 2

HELLO_REQ, SCENE_HEADER, SCENE_SPHERES, RENDER, CREDIT = 0x01, 0x10, 0x11, 0x20, 0x21
HELLO, ACK, LINE, DONE, ERROR = 0x80, 0x81, 0x82, 0x83, 0xEE

MESSAGE_NAMES = {HELLO_REQ: "HELLO_REQ", SCENE_HEADER: "SCENE_HEADER",
                 SCENE_SPHERES: "SCENE_SPHERES", RENDER: "RENDER", CREDIT: "CREDIT",
                 HELLO: "HELLO", ACK: "ACK", LINE: "LINE", DONE: "DONE", ERROR: "ERROR"}


def message_name(msg_type: int) -> str:
    return MESSAGE_NAMES.get(msg_type, f"frames of unknown type {msg_type:#04x}")


PIX_RGB888, PIX_RGB565 = 1, 2
PIXEL_FORMATS = {PIX_RGB888: "rgb888", PIX_RGB565: "rgb565"}
BYTES_PER_PIXEL = {PIX_RGB888: 3, PIX_RGB565: 2}

COMP_NONE, COMP_RLE = 0, 1
COMPRESSIONS = {COMP_NONE: "none", COMP_RLE: "rle"}

RENDER_FIXED = 7  # row0 count format compress window, before the optional row mask

PROFILES = {1: "fx64", 2: "fx32", 3: "f32"}

FEAT_DIFFUSE, FEAT_SHADOWS, FEAT_HIGHLIGHTS, FEAT_MULTILIGHT = 1, 2, 4, 8
FEATURE_NAMES = {FEAT_DIFFUSE: "diffuse", FEAT_SHADOWS: "shadows",
                 FEAT_HIGHLIGHTS: "highlights", FEAT_MULTILIGHT: "multilight"}

FRAME_OVERHEAD = 6  # type, seq, crc32
HEADER_FIXED = 33
LIGHT_BYTES = 12
SPHERE_BYTES = 33

class Err(IntEnum):
    """The device's error codes by name: firmware/core/fr_err.h's enum, FR_ERR_ dropped."""

    IO = -5         # port read or write failed
    NOMEM = -12     # scene exceeds a compiled limit
    BUSY = -16      # request not valid in this state (spheres before their header)
    INVAL = -22     # malformed message or field
    RANGE = -34     # value outside the profile's range
    NOSCENE = -61   # render requested without a complete scene
    PROTO = -71     # unknown message type or bad framing
    CRC = -74       # frame failed its CRC
    TOOBIG = -90    # frame longer than the receive buffer
    NOTSUP = -95    # scene needs a feature not compiled in


ERROR_NAMES = {
    Err.IO: "I/O error", Err.NOMEM: "exceeds the device's limits", Err.BUSY: "not valid now",
    Err.INVAL: "malformed", Err.RANGE: "out of range", Err.NOSCENE: "no scene loaded",
    Err.PROTO: "unknown request", Err.CRC: "CRC mismatch", Err.TOOBIG: "frame too long",
    Err.NOTSUP: "feature not compiled into the device",
}


class FrameError(ValueError):
    """A frame that fails COBS decoding, its length check or its CRC."""


class MessageError(FrameError):
    """An intact frame (its CRC matched) whose body is not a valid message: too short,
    a string running past its end, a field out of range. Names the message and field."""

    def __init__(self, message: str, field: str, why: str):
        super().__init__(f"{message}.{field}: {why}")
        self.message, self.field, self.why = message, field, why


# The largest frame a device can send, encoded: a LINE of MAX_WIDTH RGB888 pixels under
# RLE's worst case (one header byte per 128 literal pixels), with its COBS overhead. No
# other message comes close (HELLO is at most 783 bytes of body). A receiver that sees
# more bytes than this without a delimiter is not looking at a frame.
MAX_WIDTH = 4096


def max_frame_bytes(max_width: int = MAX_WIDTH) -> int:
    body = max(4 + 3 * max_width + -(-max_width // 128), 14 + 3 * 256 + 1)
    n = body + FRAME_OVERHEAD
    return n + n // 254 + 2   # COBS code bytes, the delimiter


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


def printable(raw: bytes) -> str:
    """A device's string made safe for a terminal: printable ASCII, anything else '?'
    (an escape sequence in a board name must not reach the screen)."""
    return "".join(chr(b) if 0x20 <= b < 0x7F else "?" for b in raw)


def _take_str(body: bytes, pos: int, message: str, field: str) -> tuple[str, int]:
    if pos >= len(body):
        raise MessageError(message, field, f"missing (the body ends at byte {len(body)})")
    n = body[pos]
    if pos + 1 + n > len(body):
        raise MessageError(message, field, f"a string of {n} bytes runs past the body's end "
                                           f"({len(body) - pos - 1} left)")
    return printable(body[pos + 1:pos + 1 + n]), pos + 1 + n


def _need(body: bytes, n: int, message: str) -> None:
    if len(body) < n:
        raise MessageError(message, "length", f"{len(body)} bytes, at least {n} needed")


def _in(v: int, lo: int, hi: int, message: str, field: str) -> int:
    if not lo <= v <= hi:
        raise MessageError(message, field, f"{v} is outside {lo}..{hi}")
    return v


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
    compressions: int
    board: str
    tick_unit: str
    boot: bool = False   # sent at boot, unasked (not an answer to HELLO_REQ)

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
            "compressions": [n for c, n in COMPRESSIONS.items() if self.compressions >> c & 1],
            "tick_unit": self.tick_unit,
        }


# What the host can encode for: coordinates up to ±30000 in an i32 need coord_frac <= 16,
# coefficients up to 2 need coef_frac <= 29; a device announcing more is broken.
COORD_FRAC_MAX, COEF_FRAC_MAX = 16, 29


def min_rx_max(max_lights: int) -> int:
    """The smallest rx_max that holds a scene header with max_lights lights."""
    return HEADER_FIXED + LIGHT_BYTES * max_lights + FRAME_OVERHEAD


def parse_hello(body: bytes) -> Hello:
    """Raises MessageError for a HELLO that is short, runs past its end or announces
    limits no device can have (so the device is blamed, not the scene)."""
    _need(body, 17, "HELLO")
    (ver, prof, cf, kf, msph, mlight, mwidth, feat, pix, rxmax, comp) = struct.unpack_from(
        "<BBBBHBHBBHB", body)
    if ver != VERSION:   # another layout: only the version means anything (the session says so)
        return Hello(ver, "?", cf, kf, msph, mlight, mwidth, feat, pix, rxmax, comp, "?", "?")
    pos = 14
    pname, pos = _take_str(body, pos, "HELLO", "profile_name")
    board, pos = _take_str(body, pos, "HELLO", "board")
    unit, pos = _take_str(body, pos, "HELLO", "tick_unit")
    boot = len(body) > pos and body[pos] == 1
    _in(cf, 0, COORD_FRAC_MAX, "HELLO", "coord_frac")
    _in(kf, 0, COEF_FRAC_MAX, "HELLO", "coef_frac")
    _in(mlight, 1, 4, "HELLO", "max_lights")
    _in(mwidth, 1, MAX_WIDTH, "HELLO", "max_width")
    _in(rxmax, min_rx_max(mlight), 0xFFFF, "HELLO", "rx_max")
    if not pix & (PIX_RGB888 | PIX_RGB565):
        raise MessageError("HELLO", "pixel_formats", f"{pix:#x} names no known format")
    if not comp & 3:
        raise MessageError("HELLO", "compressions", f"{comp:#x} names no known compression")
    return Hello(ver, pname or PROFILES.get(prof, f"profile-{prof}"), cf, kf, msph, mlight,
                 mwidth, feat, pix, rxmax, comp, board, unit, boot)


@dataclass(frozen=True)
class Done:
    render_ticks: int
    total_ticks: int
    row0: int
    count: int
    tick_unit: str


def parse_done(body: bytes) -> Done:
    _need(body, 21, "DONE")
    busy, total, row0, count = struct.unpack_from("<QQHH", body)
    unit, _ = _take_str(body, 20, "DONE", "tick_unit")
    return Done(busy, total, row0, count, unit)


def parse_error(body: bytes) -> tuple[int, int, int, str]:
    _need(body, 6, "ERROR")
    code, req, index = struct.unpack_from("<hBh", body)
    what, _ = _take_str(body, 5, "ERROR", "what")
    return code, req, index, what


def parse_ack(body: bytes) -> tuple[int, int]:
    _need(body, 3, "ACK")
    req, value = struct.unpack_from("<BH", body)
    return req, value


def render_request(row0: int, count: int, pixel_format: int = PIX_RGB888,
                   compress: int = COMP_NONE, window: int = 16,
                   rows: "set[int] | None" = None) -> bytes:
    """RENDER for rows row0..row0+count-1, or only `rows` among them (a row mask)."""
    body = struct.pack("<HHBBB", row0, count, pixel_format, compress, window)
    if rows is not None:
        mask = bytearray((count + 7) // 8)
        for r in rows:
            k = r - row0
            mask[k >> 3] |= 1 << (k & 7)
        body += bytes(mask)
    return body


def max_mask_rows(rx_max: int) -> int:
    """The most rows one masked RENDER can span within the device's receive buffer."""
    return 8 * (rx_max - FRAME_OVERHEAD - RENDER_FIXED)


def credit(render_seq: int, consumed: int) -> bytes:
    return struct.pack("<BH", render_seq & 0xFF, consumed)


@dataclass(frozen=True)
class Line:
    row: int
    format: int
    compress: int
    data: bytes


def parse_line(body: bytes) -> Line:
    _need(body, 4, "LINE")
    row, fmt, comp = struct.unpack_from("<HBB", body)
    return Line(row, fmt, comp, body[4:])


def unrle(data: bytes, width: int, bpp: int) -> bytes:
    """Undoes the device's per-line RLE (docs/protocol.md); raises FrameError when the
    packets do not make exactly `width` pixels."""
    out = bytearray()
    pos, n = 0, len(data)
    while pos < n:
        h = data[pos]
        pos += 1
        if h & 0x80:
            px = data[pos:pos + bpp]
            pos += bpp
            out += px * ((h & 0x7F) + 1)
        else:
            take = (h + 1) * bpp
            out += data[pos:pos + take]
            pos += take
        if pos > n or len(out) > width * bpp:
            raise FrameError("RLE line overruns its width")
    if len(out) != width * bpp:
        raise FrameError(f"RLE line has {len(out) // bpp} pixels, not {width}")
    return bytes(out)


def decode_pixels(line: Line, width: int) -> np.ndarray:
    """A LINE's pixels as width x 3 RGB888 (RGB565 expanded by bit replication)."""
    if line.format not in BYTES_PER_PIXEL:
        raise FrameError(f"unknown pixel format {line.format}")
    bpp = BYTES_PER_PIXEL[line.format]
    if line.compress == COMP_RLE:
        raw = unrle(line.data, width, bpp)
    elif line.compress == COMP_NONE:
        raw = line.data
        if len(raw) != width * bpp:
            raise FrameError(f"line of {len(raw)} bytes, not {width * bpp}")
    else:
        raise FrameError(f"unknown compression {line.compress}")
    if line.format == PIX_RGB888:
        return np.frombuffer(raw, dtype=np.uint8).reshape(-1, 3)
    return rgb565_to_rgb888(np.frombuffer(raw, dtype="<u2"))


def rgb565_to_rgb888(v: np.ndarray) -> np.ndarray:
    r, g, b = (v >> 11) & 0x1F, (v >> 5) & 0x3F, v & 0x1F
    return np.stack([(r << 3) | (r >> 2), (g << 2) | (g >> 4), (b << 3) | (b >> 2)],
                    axis=-1).astype(np.uint8)
