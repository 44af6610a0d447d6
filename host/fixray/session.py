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
from collections import Counter
from dataclasses import asdict, dataclass, field

import numpy as np
import serial

from . import protocol as P
from .deadline import Deadline, render_budget, request_budget
from .errors import DeviceError, FixrayError, LinkError, SceneError
from .scene import Scene, check_for_device, compile_scene

# lines the host lets the device have in flight: bounded by what the host side buffers
HOST_BUFFER_BYTES = 32768
MAX_WINDOW = 16
BOOT_GRACE_S = 0.5   # how long hello() waits for the answer behind a boot HELLO
READ_MAX = 65536     # the most bytes taken from the port at once


@dataclass
class LinkStats:
    bytes_in: int = 0
    bytes_out: int = 0
    frames_in: int = 0
    crc_errors: int = 0      # frames whose CRC did not match
    cobs_errors: int = 0     # frames that were not valid COBS or too short
    resyncs: int = 0         # garbage skipped up to the next delimiter (every bad frame)
    bad_lines: int = 0       # intact frames whose pixels did not decode (never expected)
    malformed: int = 0       # intact frames whose body is not a valid message
    oversize: int = 0        # runs of bytes longer than any frame, dropped unread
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


@dataclass
class _Render:
    """Everything one render() keeps while it runs: the image so far, which rows are in
    and how often each was asked for, its deadline, and the device's ticks. A Session
    holds only the link's state (sequence numbers, buffers, statistics, the device's HELLO
    and the scene it holds), so nothing of one render leaks into the next."""

    scene: Scene
    span: range             # the rows asked of this device (all of them, or a share)
    img: np.ndarray
    have: np.ndarray        # rows outside `span` count as had: nobody waits for them here
    asked: np.ndarray
    budget: object          # deadline.Budget: the render's overall deadline, and why
    overall: Deadline
    progress: object = None
    ticks: int = 0
    unit: str = "?"

    @classmethod
    def start(cls, scene: Scene, span: range, budget, progress, unit: str) -> "_Render":
        h, w = scene.height, scene.width
        have = np.zeros(h, dtype=bool)
        have[:span.start] = have[span.stop:] = True
        return cls(scene, span, np.zeros((h, w, 3), dtype=np.uint8), have,
                   np.zeros(h, dtype=np.int32), budget, Deadline(budget.seconds), progress,
                   unit=unit)


class _DeviceReset(Exception):
    """The device booted (it said HELLO unasked, or lost its scene)."""


def _is_boot(frame: P.Frame) -> bool:
    try:
        return P.parse_hello(frame.body).boot
    except P.FrameError:
        return False


class Session:
    def __init__(self, port, timeout: float = 3.0, retries: int = 3,
                 pixel_format: int = P.PIX_RGB888, compress: int = P.COMP_RLE,
                 window_limit: int = MAX_WINDOW, baud: int | None = None):
        self.port = port
        # A measuring host (tools/fixraydev/perf.py, the board tier) grants a whole request up front
        # (window_limit=255): then no CREDIT arrives while the device is timing its rows,
        # and its tick counts stay exactly reproducible under QEMU -icount.
        self.window_limit = window_limit
        self.timeout = timeout
        self.retries = retries
        self.baud = baud          # the link's rate when it has one: part of the deadlines
        self.pixel_format = pixel_format
        self.compress = compress
        self.seq = 0
        self.rx_seq = None
        self.buf = bytearray()
        self._scan = 0            # buf[:_scan] holds no delimiter: never searched again
        self._discarding = False  # inside an over-long frame: drop up to its delimiter
        self.max_frame = P.max_frame_bytes()
        self._sent_any = False
        self.stats = LinkStats()
        self.hello_info: P.Hello | None = None
        self._scene: Scene | None = None
        self._backlog: list[P.Frame] = []
        # what the device sent that was not the answer, since the current request or
        # render pass began: named when it is cut off for talking without progress
        self.noise: Counter = Counter()

    # --- frames --------------------------------------------------------------------
    def send(self, msg_type: int, body: bytes = b"") -> int:
        """Sends one frame; returns its seq. The first frame of a session is preceded by a
        lone 0x00, which ends any partial frame the device holds from before."""
        seq = self.seq
        frame = P.encode_frame(msg_type, seq, body)
        if not self._sent_any:
            frame = b"\x00" + frame
        self.seq = (self.seq + 1) & 0xFF
        try:
            self.port.write(frame)
            self.port.flush()
        except (serial.SerialException, OSError) as exc:
            raise LinkError(f"writing to the device failed: {exc}") from None
        self._sent_any = True
        self.stats.bytes_out += len(frame)
        return seq

    def read_frame(self, timeout: float | None = None) -> P.Frame | None:
        """The next intact frame, or None when nothing intact arrives within timeout."""
        if self._backlog:
            return self._backlog.pop(0)
        deadline = Deadline(self.timeout if timeout is None else timeout)
        while True:
            frame = self._take_buffered()
            if frame is not None:
                return frame
            if deadline.expired():
                return None
            try:
                chunk = self.port.read(min(READ_MAX, max(1, self.port.in_waiting)))
            except (serial.SerialException, OSError) as exc:
                raise LinkError(f"reading from the device failed: {exc}") from None
            self._feed(chunk)

    def _input_pending(self) -> bool:
        """Whether a frame (or bytes of one) has already arrived and waits to be read."""
        if self._backlog or self.buf.find(0, self._scan) >= 0:
            return True
        try:
            return self.port.in_waiting > 0
        except (serial.SerialException, OSError):
            return False   # the next read reports the failure

    def _feed(self, chunk: bytes) -> None:
        self.stats.bytes_in += len(chunk)
        if self._discarding:
            end = chunk.find(0)
            if end < 0:
                return
            chunk = chunk[end + 1:]
            self._discarding = False
        self.buf += chunk

    def _take_buffered(self) -> P.Frame | None:
        """Decodes the next complete frame in the buffer. Bytes are searched for a
        delimiter once; more than a frame can hold without one are dropped, up to the
        next delimiter, so the buffer never exceeds max_frame plus one read."""
        while True:
            end = self.buf.find(0, self._scan)
            if end < 0:
                self._scan = len(self.buf)
                if self._scan > self.max_frame:
                    self.buf.clear()
                    self._scan = 0
                    self._discarding = True
                    self.stats.oversize += 1
                    self.stats.resyncs += 1
                    self.noise[f"over-long frames (over {self.max_frame} bytes)"] += 1
                return None
            raw = bytes(self.buf[:end])
            del self.buf[:end + 1]
            self._scan = 0
            if not raw:
                continue
            try:
                frame = P.decode_frame(raw)
            except P.FrameError as exc:
                self.stats.resyncs += 1
                if "CRC" in str(exc):
                    self.stats.crc_errors += 1
                else:
                    self.stats.cobs_errors += 1
                self.noise["corrupt frames"] += 1
                continue
            self._track_seq(frame)
            self.stats.frames_in += 1
            return frame

    def _track_seq(self, frame: P.Frame) -> None:
        if self.rx_seq is not None and frame.seq != (self.rx_seq + 1) & 0xFF:
            self.stats.seq_gaps += 1
        self.rx_seq = frame.seq

    def _malformed(self, exc: P.MessageError) -> None:
        """An intact frame that is not a valid message: counted like a corrupt one (the
        request is retried), and named if the device never sends anything better."""
        self.stats.malformed += 1
        self.noise[f"malformed {exc}"] += 1

    def _noise_frame(self, frame: P.Frame) -> None:
        # a host's request coming back is our own bytes echoed (loop://, a wire
        # looped back): the device said nothing
        if frame.type & 0x80:
            self.noise[P.message_name(frame.type)] += 1

    def _kept_sending(self) -> str:
        what, n = self.noise.most_common(1)[0]
        return f"{what} ({n} time{'s' if n > 1 else ''})"

    def _raise_error(self, frame: P.Frame):
        code, req, index, what = P.parse_error(frame.body)
        raise DeviceError(code, req, index, what)

    def request(self, msg_type: int, body: bytes, want: int, what: str,
                accept=lambda frame: True) -> P.Frame:
        """Sends a request and waits for a `want` frame that `accept`s, retrying on
        silence. Requests are idempotent on the device, so a retry is always safe.
        Frames that are not the answer do not extend a try: a device that keeps talking
        without answering is cut off at the request's deadline like a silent one."""
        first = body(0) if callable(body) else body
        # the request's bytes and its answer's, at most a HELLO (max_frame_bytes(0))
        budget = request_budget(self.timeout, self.retries,
                                len(first) + P.FRAME_OVERHEAD + P.max_frame_bytes(0), self.baud)
        self.noise.clear()
        for attempt in range(self.retries + 1):
            if attempt:
                self.stats.retransmits += 1
            self.send(msg_type, body(attempt) if callable(body) and attempt else first)
            one_try = Deadline(budget.seconds / (self.retries + 1))
            while True:
                frame = self.read_frame(timeout=one_try.left())
                if frame is None:
                    self.stats.timeouts += 1
                    break
                try:
                    if frame.type == want and accept(frame):
                        return frame
                    if frame.type == P.ERROR:
                        if (P.parse_error(frame.body)[0] == P.Err.BUSY
                                and msg_type == P.SCENE_SPHERES):
                            raise _DeviceReset()  # it lost the header: it booted unseen
                        self._raise_error(frame)
                    if frame.type == P.HELLO and want != P.HELLO and _is_boot(frame):
                        raise _DeviceReset()
                except P.MessageError as exc:
                    self._malformed(exc)
                    continue
                # anything else (a stale ACK, a line of an earlier render) is not the answer
                self._noise_frame(frame)
        if not self.noise:
            raise LinkError(f"no reply from device after {self.retries} retries at {what}")
        err = LinkError(f"device kept sending {self._kept_sending()} but no answer at {what} "
                        f"within the request's deadline of {budget}")
        err.deadline = budget
        raise err

    # --- messages ------------------------------------------------------------------
    def hello(self) -> P.Hello:
        frame = self.request(P.HELLO_REQ, b"", P.HELLO, "HELLO",
                             lambda f: P.parse_hello(f.body) is not None)
        if _is_boot(frame):
            # The device booted around our request: that was its greeting, and its answer
            # to HELLO_REQ may be on the way. Take it before sending anything else: a
            # device with little receive buffering (the Uno: 18 bytes) cannot take a
            # frame while it is still transmitting one. If the request was lost to the
            # boot, nothing comes, and BOOT_GRACE_S is all it costs.
            deadline = Deadline(min(self.timeout, BOOT_GRACE_S))
            while not deadline.expired():
                late = self.read_frame(timeout=deadline.left())
                if late is None:
                    break
                if late.type == P.HELLO and not _is_boot(late):
                    try:
                        P.parse_hello(late.body)
                    except P.MessageError as exc:
                        self._malformed(exc)
                        continue
                    frame = late
                    break
        self._set_hello(P.parse_hello(frame.body))
        return self.hello_info

    def _set_hello(self, info: P.Hello) -> None:
        if info.version != P.VERSION:
            raise LinkError(f"device speaks protocol v{info.version}, this host v{P.VERSION}")
        self.hello_info = info
        self.max_frame = P.max_frame_bytes(info.max_width)

    def load_scene(self, scene: Scene) -> None:
        """Checks `scene` against the device's HELLO and uploads it; render() of the same
        Scene object then renders it without sending it again."""
        self._scene = None   # whatever the device held is being replaced
        info = self.hello_info or self.hello()
        check_for_device(scene, info)
        if not info.pixel_formats & self.pixel_format:
            raise SceneError("--format", f"the device has no "
                             f"{P.PIXEL_FORMATS.get(self.pixel_format, self.pixel_format)}")
        if not info.compressions >> self.compress & 1:
            raise SceneError("--compress", f"the device has no "
                             f"{P.COMPRESSIONS.get(self.compress, self.compress)} compression")
        # HELLO's rx_max holds a header of max_lights lights (parse_hello checks it)
        compiled = compile_scene(scene, info.coord_frac, info.coef_frac)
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

    def render(self, scene: Scene, progress=None, rows=None) -> RenderResult:
        """Renders every row of `scene`, or the contiguous range `rows` (a range: the part
        of a frame dealt to this device, fixray.multi), uploading the scene first unless it
        is the one load_scene() sent; re-requests lost or corrupt rows; raises when it
        cannot. Whatever ends it (a LinkError, a DeviceError, Ctrl-C), the exception
        carries the rows received so far as `partial = (image, have)`."""
        span = range(scene.height) if rows is None else rows
        if span.step != 1 or not 0 <= span.start < span.stop <= scene.height:
            raise ValueError(f"rows {span} are not a range of the image's {scene.height} rows")
        if self._scene is not scene:
            self.load_scene(scene)
        unit = self.hello_info.tick_unit if self.hello_info else "?"
        st = _Render.start(scene, span, self.render_budget(scene, len(span)), progress, unit)
        try:
            return self._render(st)
        except BaseException as exc:
            if getattr(exc, "partial", None) is None:
                st.have[:span.start] = st.have[span.stop:] = False
                exc.partial = (st.img, st.have)
            raise

    def render_budget(self, scene: Scene, lines: int | None = None):
        """The render's overall deadline (fixray.deadline), from its lines and bytes."""
        line = scene.width * P.BYTES_PER_PIXEL[self.pixel_format] + 4 + P.FRAME_OVERHEAD
        return render_budget(scene.height if lines is None else lines, line, self.timeout,
                             self.retries, self.baud)

    def _render(self, st: _Render) -> RenderResult:
        t0 = time.monotonic()
        in0 = self.stats.bytes_in
        scene, have, asked, span = st.scene, st.have, st.asked, st.span
        # a row asked for this often and never intact means the link is unusable (a line
        # that gets through 1 time in 4 still fails 64 times in a row only 1e-8 of the time)
        row_budget = max(64, 4 * self.retries + 4)
        idle = 0
        first_pass = True
        while not have.all():
            if st.overall.expired():
                line = int(np.flatnonzero(~have)[0])
                err = LinkError(f"the render did not finish within its deadline of "
                                f"{st.budget}: {int(have[span].sum())}/{len(span)} lines "
                                f"in, at line {line}")
                err.deadline = st.budget
                raise err
            missing = np.flatnonzero(~have)
            row0 = int(missing[0])
            if first_pass:
                count, rows = len(span), None
            else:
                reach = P.max_mask_rows(self.hello_info.rx_max)
                rows = [int(r) for r in missing if r < row0 + reach]
                count = rows[-1] - row0 + 1
                self.stats.retransmits += 1
                self.stats.lines_rerequested += len(rows)
            worst = int(missing[np.argmax(asked[missing])])
            if asked[worst] >= row_budget:
                raise LinkError(f"line {worst} still corrupt after {asked[worst]} requests")
            wanted = list(range(row0, row0 + count)) if rows is None else rows
            asked[wanted] += 1
            try:
                progressed = self._stream(st, row0, count, rows, wanted)
            except _DeviceReset:
                try:
                    self._recover(scene)
                except LinkError as exc:
                    raise LinkError(f"{exc} (after the device reset)") from None
                self.noise["boot HELLO (device resets)"] += 1
                progressed = False
            first_pass = False
            idle = 0 if progressed else idle + 1   # passes in a row that got nowhere
            if idle > self.retries:
                line = int(np.flatnonzero(~have)[0])
                if not self.noise:
                    raise LinkError(f"no reply from device after {self.retries} retries at "
                                    f"line {line}")
                raise LinkError(f"device kept sending {self._kept_sending()} but no missing "
                                f"line in {idle} passes at line {line}")
        return RenderResult(st.img, st.ticks, st.unit, time.monotonic() - t0, self.stats,
                            self.stats.bytes_in - in0)

    def _done(self, st: _Render, frame: P.Frame, row0: int, count: int) -> bool:
        """Takes this render's DONE (its ticks); False for another render's."""
        done = P.parse_done(frame.body)
        if (done.row0, done.count) != (row0, count):
            return False
        st.ticks += done.render_ticks
        st.unit = done.tick_unit
        return True

    def _await_done(self, st: _Render, row0: int, count: int) -> None:
        frame = self.read_frame(timeout=min(self.timeout, 0.1))
        if frame is not None and frame.type == P.DONE:
            try:
                self._done(st, frame, row0, count)
            except P.MessageError as exc:
                self._malformed(exc)
        elif frame is not None:
            self._backlog.append(frame)  # not ours: the next read_frame returns it

    def _stream(self, st: _Render, row0: int, count: int, rows, wanted) -> bool:
        """One RENDER: takes its lines, returns credit, and returns whether the pass got
        anywhere (a missing line came in, or the device's DONE for it). Ends at DONE, when
        every wanted row is in, or when `timeout` passes without a missing line (frames
        that bring none do not extend it)."""
        scene, img, have, overall = st.scene, st.img, st.have, st.overall
        window = self.window(scene.width)
        index = {r: k for k, r in enumerate(wanted)}
        seq = self.send(P.RENDER, P.render_request(row0, count, self.pixel_format,
                                                   self.compress, window, rows))
        consumed = credited = 0
        step = max(1, window // 4)
        outstanding = set(wanted)
        progressed = False
        self.noise.clear()
        quiet = Deadline(min(self.timeout, overall.left()))
        while outstanding:
            # Credit waits until the host has taken what already arrived: a host that fell
            # behind then returns it in one CREDIT, not one per `step` lines back to back,
            # which would overrun a small device's receive ring while it renders a row.
            # Waiting cannot stall the device: it stops at its window, the input dries up.
            # (Credit matters only when the grant does not cover the request.)
            if (window < len(wanted) and consumed - credited >= step
                    and consumed < len(wanted) and not self._input_pending()):
                self.send(P.CREDIT, P.credit(seq, consumed))
                self.stats.credits_sent += 1
                credited = consumed
            frame = self.read_frame(timeout=quiet.left())
            if frame is None:
                self.stats.timeouts += 1
                return progressed
            try:
                if frame.type == P.LINE:
                    line = P.parse_line(frame.body)
                elif frame.type == P.DONE:
                    if self._done(st, frame, row0, count):
                        # it did what was asked: the lines were lost or corrupt on the way,
                        # which the row budget bounds (a noisy link is not a stuck device)
                        return True
                    self.noise["DONE of another render"] += 1
                    continue
                elif frame.type == P.HELLO and _is_boot(frame):
                    self._set_hello(P.parse_hello(frame.body))
                    raise _DeviceReset()
                elif frame.type == P.ERROR:
                    code = P.parse_error(frame.body)[0]
                    if code == P.Err.NOSCENE:  # it booted and we missed its HELLO
                        raise _DeviceReset()
                    self._raise_error(frame)
                else:
                    self._noise_frame(frame)
                    continue
            except P.MessageError as exc:
                self._malformed(exc)
                continue
            r = line.row
            if (line.format, line.compress) != (self.pixel_format, self.compress) \
                    or r >= scene.height:
                # from a render asked for differently, or no row of this image: not ours
                self.noise["LINE frames of rows or formats not asked for"] += 1
                continue
            try:
                px = P.decode_pixels(line, scene.width)
            except P.FrameError as exc:
                # the frame passed its CRC, so the device sent exactly this: asking again
                # gives the same bytes, and host and device disagree on the format
                self.stats.bad_lines += 1
                raise LinkError(f"the device sent a line that does not decode: {exc}") from None
            if not have[r]:
                img[r] = px
                have[r] = True
                progressed = True
                quiet = Deadline(min(self.timeout, overall.left()))
                if st.progress:
                    st.progress(1)
            else:
                self.noise["LINE frames of rows already received"] += 1
            outstanding.discard(r)
            if r in index:
                # lines come in order: everything before this one is consumed too
                consumed = max(consumed, index[r] + 1)
                outstanding.difference_update(wanted[:consumed])
            if not outstanding:  # all in; DONE (the device's ticks) follows at once
                self._await_done(st, row0, count)
        return progressed
