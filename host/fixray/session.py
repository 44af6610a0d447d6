"""Talking to one device: HELLO, scene upload, render with re-requests.

The device only speaks when asked and streams LINE frames for a RENDER; the host keeps
every line it received intact and asks again, row range by row range, for those that
were lost or corrupt, so an image is either exactly what the device rendered or an error.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import serial

from . import protocol as P
from .errors import DeviceError, LinkError, SceneError
from .scene import Scene, check_for_device, compile_scene


@dataclass
class LinkStats:
    bytes_in: int = 0
    bytes_out: int = 0
    frames_in: int = 0
    crc_errors: int = 0
    seq_gaps: int = 0
    retransmits: int = 0
    timeouts: int = 0

    @property
    def link_bytes(self) -> int:
        return self.bytes_in + self.bytes_out


@dataclass
class RenderResult:
    image: np.ndarray
    render_ticks: int
    tick_unit: str
    wall_s: float
    stats: LinkStats
    missing: list[int] = field(default_factory=list)


class Session:
    def __init__(self, port: serial.SerialBase, timeout: float = 3.0, retries: int = 3):
        self.port = port
        self.timeout = timeout
        self.retries = retries
        self.seq = 0
        self.rx_seq = None
        self.buf = bytearray()
        self.stats = LinkStats()
        self.hello_info: P.Hello | None = None

    # --- frames --------------------------------------------------------------------
    def send(self, msg_type: int, body: bytes = b"") -> None:
        frame = P.encode_frame(msg_type, self.seq, body)
        self.seq = (self.seq + 1) & 0xFF
        try:
            self.port.write(frame)
            self.port.flush()
        except (serial.SerialException, OSError) as exc:
            raise LinkError(f"writing to the device failed: {exc}") from None
        self.stats.bytes_out += len(frame)

    def read_frame(self, timeout: float | None = None) -> P.Frame | None:
        """The next intact frame, or None when nothing intact arrives within timeout."""
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while True:
            end = self.buf.find(0)
            while end >= 0:
                raw = bytes(self.buf[:end])
                del self.buf[:end + 1]
                if raw:
                    try:
                        frame = P.decode_frame(raw)
                    except P.FrameError:
                        self.stats.crc_errors += 1
                    else:
                        self._track_seq(frame)
                        self.stats.frames_in += 1
                        return frame
                end = self.buf.find(0)
            if time.monotonic() >= deadline:
                return None
            try:
                chunk = self.port.read(max(1, self.port.in_waiting))
            except (serial.SerialException, OSError) as exc:
                raise LinkError(f"reading from the device failed: {exc}") from None
            self.stats.bytes_in += len(chunk)
            self.buf += chunk

    def _track_seq(self, frame: P.Frame) -> None:
        if self.rx_seq is not None and frame.seq != (self.rx_seq + 1) & 0xFF:
            self.stats.seq_gaps += 1
        self.rx_seq = frame.seq

    def _raise_error(self, frame: P.Frame):
        code, req, index, what = P.parse_error(frame.body)
        raise DeviceError(code, req, index, what)

    def request(self, msg_type: int, body: bytes, want: int, what: str) -> P.Frame:
        """Sends a request and waits for a `want` frame, retrying on silence."""
        for attempt in range(self.retries + 1):
            if attempt:
                self.stats.retransmits += 1
            self.send(msg_type, body)
            while True:
                frame = self.read_frame()
                if frame is None:
                    self.stats.timeouts += 1
                    break
                if frame.type == want:
                    return frame
                if frame.type == P.ERROR:
                    self._raise_error(frame)
                # anything else (a boot HELLO, a stale line) is not the answer: skip it
        raise LinkError(f"no reply from device after {self.retries} retries at {what}")

    # --- messages ------------------------------------------------------------------
    def hello(self) -> P.Hello:
        frame = self.request(P.HELLO_REQ, b"", P.HELLO, "HELLO")
        self.hello_info = P.parse_hello(frame.body)
        if self.hello_info.version != P.VERSION:
            raise LinkError(f"device speaks protocol v{self.hello_info.version}, this host v{P.VERSION}")
        return self.hello_info

    def load_scene(self, scene: Scene) -> None:
        info = self.hello_info or self.hello()
        check_for_device(scene, info)
        compiled = compile_scene(scene, info.coord_frac, info.coef_frac)
        if len(compiled.header) + P.FRAME_OVERHEAD > info.rx_max:
            raise SceneError("lights", "the scene header does not fit the device's receive buffer")
        self.request(P.SCENE_HEADER, compiled.header, P.ACK, "scene header")
        for chunk in compiled.sphere_chunks(info.rx_max):
            first = int.from_bytes(chunk[:2], "little")
            self.request(P.SCENE_SPHERES, chunk, P.ACK, f"scene spheres from {first}")

    def render(self, scene: Scene, progress=None) -> RenderResult:
        """Renders every row; re-requests lost or corrupt rows; raises when it cannot."""
        t0 = time.monotonic()
        img = np.zeros((scene.height, scene.width, 3), dtype=np.uint8)
        have = np.zeros(scene.height, dtype=bool)
        ticks, unit = 0, self.hello_info.tick_unit if self.hello_info else "?"
        ranges = [(0, scene.height)]
        attempts = 0
        while ranges:
            row0, count = ranges.pop(0)
            got_done = False
            self.send(P.RENDER, P.render_request(row0, count))
            while True:
                frame = self.read_frame()
                if frame is None:
                    self.stats.timeouts += 1
                    break
                if frame.type == P.LINE:
                    row, fmt, px = P.parse_line(frame.body)
                    if (fmt == P.PIX_RGB888 and len(px) == 3 * scene.width
                            and row0 <= row < row0 + count and not have[row]):
                        img[row] = np.frombuffer(px, dtype=np.uint8).reshape(-1, 3)
                        have[row] = True
                        if progress:
                            progress(1)
                elif frame.type == P.DONE:
                    done = P.parse_done(frame.body)
                    ticks += done.render_ticks
                    unit = done.tick_unit
                    got_done = True
                    break
                elif frame.type == P.ERROR:
                    self._raise_error(frame)
            missing = [r for r in range(row0, row0 + count) if not have[r]]
            if missing:
                attempts += 1
                if attempts > self.retries:
                    why = "no reply from device" if not got_done else "lines still corrupt"
                    err = LinkError(f"{why} after {self.retries} retries at line {missing[0]}")
                    err.partial = (img, have)
                    raise err
                self.stats.retransmits += 1
                ranges = _runs(missing) + ranges
        return RenderResult(img, ticks, unit, time.monotonic() - t0, self.stats)


def _runs(rows: list[int]) -> list[tuple[int, int]]:
    out = []
    for r in rows:
        if out and out[-1][0] + out[-1][1] == r:
            out[-1] = (out[-1][0], out[-1][1] + 1)
        else:
            out.append((r, 1))
    return out
