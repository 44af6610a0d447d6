"""Talking to one device: HELLO, scene upload, render under credit with re-requests.

The device only speaks when asked. A RENDER grants it `window` lines of credit; the host
returns credit (CREDIT, cumulative) as lines arrive, so neither side can overrun the
other. The host keeps every line that arrived intact and asks again, with a row mask, for
those that were lost, corrupt or out of place; rendering is deterministic, so a line asked
for twice is identical. A device that boots mid-render (HELLO, or ERROR "no scene") gets
the scene again and is asked only for the missing lines. An image is either exactly what
the device rendered or an error.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
import serial

from . import protocol as P
from .errors import DeviceError, FixrayError, LinkError, SceneError
from .scene import Scene, check_for_device, compile_scene

# lines the host lets the device have in flight: bounded by what the host side buffers
HOST_BUFFER_BYTES = 32768
MAX_WINDOW = 16
BOOT_GRACE_S = 0.5   # how long hello() waits for the answer behind a boot HELLO


@dataclass
class LinkStats:
    bytes_in: int = 0
    bytes_out: int = 0
    frames_in: int = 0
    crc_errors: int = 0      # frames whose CRC did not match
    cobs_errors: int = 0     # frames that were not valid COBS or too short
    resyncs: int = 0         # garbage skipped up to the next delimiter (every bad frame)
    bad_lines: int = 0       # intact frames whose pixels did not decode (never expected)
    seq_gaps: int = 0
    retransmits: int = 0     # requests sent again (a retry or a re-request pass)
    lines_rerequested: int = 0
    timeouts: int = 0
    resets: int = 0          # device boots detected (HELLO or "no scene" mid-session)
    credits_sent: int = 0

    @property
    def link_bytes(self) -> int:
        return self.bytes_in + self.bytes_out

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class RenderResult:
    image: np.ndarray
    render_ticks: int
    tick_unit: str
    wall_s: float
    stats: LinkStats
    render_bytes_in: int = 0   # device -> host bytes during the render phase
    missing: list[int] = field(default_factory=list)


class _DeviceReset(Exception):
    """The device booted (it said HELLO unasked, or lost its scene)."""


def _is_boot(frame: P.Frame) -> bool:
    try:
        return P.parse_hello(frame.body).boot
    except (P.FrameError, IndexError, ValueError):
        return False


class Session:
    def __init__(self, port, timeout: float = 3.0, retries: int = 3,
                 pixel_format: int = P.PIX_RGB888, compress: int = P.COMP_RLE,
                 window_limit: int = MAX_WINDOW):
        self.port = port
        # A measuring host (fixray.perf, the board tier) grants a whole request up front
        # (window_limit=255): then no CREDIT arrives while the device is timing its rows,
        # and its tick counts stay exactly reproducible under QEMU -icount.
        self.window_limit = window_limit
        self.timeout = timeout
        self.retries = retries
        self.pixel_format = pixel_format
        self.compress = compress
        self.seq = 0
        self.rx_seq = None
        self.buf = bytearray()
        self.stats = LinkStats()
        self.hello_info: P.Hello | None = None
        self._scene: Scene | None = None
        self._backlog: list[P.Frame] = []

    # --- frames --------------------------------------------------------------------
    def send(self, msg_type: int, body: bytes = b"") -> int:
        """Sends one frame; returns its seq."""
        seq = self.seq
        frame = P.encode_frame(msg_type, seq, body)
        self.seq = (self.seq + 1) & 0xFF
        try:
            self.port.write(frame)
            self.port.flush()
        except (serial.SerialException, OSError) as exc:
            raise LinkError(f"writing to the device failed: {exc}") from None
        self.stats.bytes_out += len(frame)
        return seq

    def read_frame(self, timeout: float | None = None) -> P.Frame | None:
        """The next intact frame, or None when nothing intact arrives within timeout."""
        if self._backlog:
            return self._backlog.pop(0)
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while True:
            end = self.buf.find(0)
            while end >= 0:
                raw = bytes(self.buf[:end])
                del self.buf[:end + 1]
                if raw:
                    try:
                        frame = P.decode_frame(raw)
                    except P.FrameError as exc:
                        self.stats.resyncs += 1
                        if "CRC" in str(exc):
                            self.stats.crc_errors += 1
                        else:
                            self.stats.cobs_errors += 1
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

    def request(self, msg_type: int, body: bytes, want: int, what: str,
                accept=lambda frame: True) -> P.Frame:
        """Sends a request and waits for a `want` frame that `accept`s, retrying on
        silence. Requests are idempotent on the device, so a retry is always safe."""
        for attempt in range(self.retries + 1):
            if attempt:
                self.stats.retransmits += 1
            self.send(msg_type, body(attempt) if callable(body) else body)
            while True:
                frame = self.read_frame()
                if frame is None:
                    self.stats.timeouts += 1
                    break
                if frame.type == want and accept(frame):
                    return frame
                if frame.type == P.ERROR:
                    if P.parse_error(frame.body)[0] == -16 and msg_type == P.SCENE_SPHERES:
                        raise _DeviceReset()  # it lost the header: it booted unseen
                    self._raise_error(frame)
                if frame.type == P.HELLO and want != P.HELLO and _is_boot(frame):
                    raise _DeviceReset()
                # anything else (a stale ACK, a line of an earlier render) is not the answer
        raise LinkError(f"no reply from device after {self.retries} retries at {what}")

    # --- messages ------------------------------------------------------------------
    def hello(self) -> P.Hello:
        frame = self.request(P.HELLO_REQ, b"", P.HELLO, "HELLO")
        if _is_boot(frame):
            # The device booted around our request: that was its greeting, and its answer
            # to HELLO_REQ may be on the way. Take it before sending anything else: a
            # device with little receive buffering (the Uno: 18 bytes) cannot take a
            # frame while it is still transmitting one. If the request was lost to the
            # boot, nothing comes, and BOOT_GRACE_S is all it costs.
            deadline = time.monotonic() + min(self.timeout, BOOT_GRACE_S)
            while (left := deadline - time.monotonic()) > 0:
                late = self.read_frame(timeout=left)
                if late is None:
                    break
                if late.type == P.HELLO and not _is_boot(late):
                    frame = late
                    break
        self._set_hello(P.parse_hello(frame.body))
        return self.hello_info

    def _set_hello(self, info: P.Hello) -> None:
        if info.version != P.VERSION:
            raise LinkError(f"device speaks protocol v{info.version}, this host v{P.VERSION}")
        self.hello_info = info

    def load_scene(self, scene: Scene) -> None:
        info = self.hello_info or self.hello()
        check_for_device(scene, info)
        if not info.pixel_formats & self.pixel_format:
            raise SceneError("--format", f"the device has no "
                             f"{P.PIXEL_FORMATS.get(self.pixel_format, self.pixel_format)}")
        if not info.compressions >> self.compress & 1:
            raise SceneError("--compress", f"the device has no "
                             f"{P.COMPRESSIONS.get(self.compress, self.compress)} compression")
        compiled = compile_scene(scene, info.coord_frac, info.coef_frac)
        if len(compiled.header) + P.FRAME_OVERHEAD > info.rx_max:
            raise SceneError("lights", "the scene header does not fit the device's receive buffer")
        for _ in range(self.retries + 1):
            try:
                self._upload(compiled)
                self._scene = scene
                return
            except _DeviceReset:
                self.stats.resets += 1  # it booted during the upload: start again
        raise LinkError(f"device reset {self.retries + 1} times during the scene upload")

    def _upload(self, compiled) -> None:
        self.request(P.SCENE_HEADER, compiled.header, P.ACK, "scene header",
                     lambda f: P.parse_ack(f.body) == (P.SCENE_HEADER, 0))
        spheres = compiled.spheres
        per = max(1, (self.hello_info.rx_max - P.FRAME_OVERHEAD - 2) // P.SPHERE_BYTES)
        pos = 0
        while pos < len(spheres):
            tried = []

            def chunk(attempt, pos=pos, tried=tried):
                # a retry sends a smaller chunk: short frames get through a noisy link
                # more often, and the device answers for what it already has
                k = max(1, per >> attempt)
                tried.append(k)
                return pos.to_bytes(2, "little") + b"".join(spheres[pos:pos + k])

            def acked(f, pos=pos):
                req, value = P.parse_ack(f.body)
                return req == P.SCENE_SPHERES and value > pos

            ack = self.request(P.SCENE_SPHERES, chunk, P.ACK, f"scene spheres from {pos}",
                               acked)
            pos = P.parse_ack(ack.body)[1]
            if len(tried) > 1:
                per = tried[-1]  # the link is noisy: stay with the size that worked

    def _recover(self, scene: Scene) -> None:
        """The device booted: learn its HELLO again and send the scene again."""
        self.stats.resets += 1
        self.load_scene(scene)

    def window(self, width: int) -> int:
        line = width * P.BYTES_PER_PIXEL[self.pixel_format] + 16
        if self.window_limit > MAX_WINDOW:
            return min(255, self.window_limit)
        return max(2, min(self.window_limit, HOST_BUFFER_BYTES // line))

    def render(self, scene: Scene, progress=None) -> RenderResult:
        """Renders every row; re-requests lost or corrupt rows; raises when it cannot."""
        t0 = time.monotonic()
        in0 = self.stats.bytes_in
        img = np.zeros((scene.height, scene.width, 3), dtype=np.uint8)
        have = np.zeros(scene.height, dtype=bool)
        asked = np.zeros(scene.height, dtype=np.int32)
        self.ticks, self.unit = 0, self.hello_info.tick_unit if self.hello_info else "?"
        # a row asked for this often and never intact means the link is unusable (a line
        # that gets through 1 time in 4 still fails 64 times in a row only 1e-8 of the time)
        row_budget = max(64, 4 * self.retries + 4)
        silent = 0
        first_pass = True
        while not have.all():
            missing = np.flatnonzero(~have)
            row0 = int(missing[0])
            if first_pass:
                count, rows = scene.height, None
            else:
                span = P.max_mask_rows(self.hello_info.rx_max)
                rows = [int(r) for r in missing if r < row0 + span]
                count = rows[-1] - row0 + 1
                self.stats.retransmits += 1
                self.stats.lines_rerequested += len(rows)
            worst = int(missing[np.argmax(asked[missing])])
            if asked[worst] >= row_budget:
                self._fail(f"line {worst} still corrupt after {asked[worst]} requests", img, have)
            wanted = list(range(row0, row0 + count)) if rows is None else rows
            asked[wanted] += 1
            try:
                heard = self._stream(scene, row0, count, rows, wanted, img, have, progress)
            except _DeviceReset:
                try:
                    self._recover(scene)
                except LinkError as exc:
                    self._fail(f"{exc} (after the device reset)", img, have)
                heard = True
            first_pass = False
            silent = 0 if heard else silent + 1
            if silent > self.retries:
                line = int(np.flatnonzero(~have)[0])
                self._fail(f"no reply from device after {self.retries} retries at line {line}",
                           img, have)
        return RenderResult(img, self.ticks, self.unit, time.monotonic() - t0, self.stats,
                            self.stats.bytes_in - in0)

    def _fail(self, why: str, img, have) -> None:
        err = LinkError(why)
        err.partial = (img, have)
        raise err

    def _await_done(self, row0: int, count: int) -> None:
        frame = self.read_frame(timeout=min(self.timeout, 0.1))
        if frame is not None and frame.type == P.DONE:
            done = P.parse_done(frame.body)
            if (done.row0, done.count) == (row0, count):
                self.ticks += done.render_ticks
                self.unit = done.tick_unit
        elif frame is not None:
            self._backlog.append(frame)  # not ours: the next read_frame returns it

    def _stream(self, scene, row0, count, rows, wanted, img, have, progress) -> bool:
        """One RENDER: takes its lines, returns credit, and returns whether the device
        said anything intact. Ends at DONE, when every wanted row is in, or on silence."""
        window = self.window(scene.width)
        index = {r: k for k, r in enumerate(wanted)}
        seq = self.send(P.RENDER, P.render_request(row0, count, self.pixel_format,
                                                   self.compress, window, rows))
        consumed = credited = 0
        step = max(1, window // 4)
        outstanding = set(wanted)
        heard = False
        while outstanding:
            frame = self.read_frame()
            if frame is None:
                self.stats.timeouts += 1
                return heard
            heard = True
            if frame.type == P.LINE:
                try:
                    line = P.parse_line(frame.body)
                    px = P.decode_pixels(line, scene.width)
                except P.FrameError as exc:
                    # the frame passed its CRC, so the device sent exactly this: asking
                    # again gives the same bytes, and host and device disagree on the format
                    self.stats.bad_lines += 1
                    self._fail(f"the device sent a line that does not decode: {exc}", img, have)
                r = line.row
                if (line.format, line.compress) != (self.pixel_format, self.compress) \
                        or r >= scene.height:
                    continue  # from a render asked for differently: not ours
                if not have[r]:
                    img[r] = px
                    have[r] = True
                    if progress:
                        progress(1)
                outstanding.discard(r)
                if r in index:
                    # lines come in order: everything before this one is consumed too
                    consumed = max(consumed, index[r] + 1)
                    # credit matters only when the grant does not cover the request
                    if (window < len(wanted) and consumed - credited >= step
                            and consumed < len(wanted)):
                        self.send(P.CREDIT, P.credit(seq, consumed))
                        self.stats.credits_sent += 1
                        credited = consumed
                    outstanding.difference_update(wanted[:consumed])
                if not outstanding:  # all in; DONE (the device's ticks) follows at once
                    self._await_done(row0, count)
            elif frame.type == P.DONE:
                done = P.parse_done(frame.body)
                if (done.row0, done.count) == (row0, count):
                    self.ticks += done.render_ticks
                    self.unit = done.tick_unit
                    return True
            elif frame.type == P.HELLO and _is_boot(frame):
                self._set_hello(P.parse_hello(frame.body))
                raise _DeviceReset()
            elif frame.type == P.ERROR:
                code = P.parse_error(frame.body)[0]
                if code == -61:  # no scene: it booted and we missed its HELLO
                    raise _DeviceReset()
                self._raise_error(frame)
        return True
