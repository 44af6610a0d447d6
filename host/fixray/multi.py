"""Many boards, one image: the rows of a frame dealt across several devices at once.

Every device gets the scene; a dealer hands out small contiguous runs of rows as the
devices ask for work, so a faster board (or a faster link) renders more of the frame. Each
device is driven by its own Session in its own thread, and the runs it returns are copied
into one image, in place. Rendering is deterministic, so when the devices share a number
profile the image is bit-identical to a single device's. A device that fails mid-frame
(silent, reset without recovering, unplugged) is dropped after its Session's usual retries
and deadlines; the rows it had not delivered go back to the dealer for the others. The
render fails only when every device has failed.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from contextlib import ExitStack
from dataclasses import dataclass

import numpy as np

from .errors import FixrayError, LinkError, SceneError, UsageError
from .scene import Scene
from .session import MAX_WINDOW, Session

__all__ = ["DeviceShare", "MultiResult", "render_many"]


@dataclass
class DeviceShare:
    """What one device did for the frame."""

    device: str
    profile: str = ""
    board: str = ""
    rows: int = 0             # rows of the final image this device rendered
    runs: int = 0             # RENDER requests it answered
    link_bytes: int = 0
    device_ticks: int = 0
    tick_unit: str = ""
    retransmits: int = 0
    busy_s: float = 0.0       # wall time spent in its renders
    lines_in: int = 0         # lines received (a dropped device's last run included)
    dropped: str | None = None   # why it was dropped, when it was
    tick_note: str = ""

    @property
    def lines_per_s(self) -> float:
        return self.rows / self.busy_s if self.busy_s > 0 else 0.0

    def as_dict(self) -> dict:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["lines_per_s"] = self.lines_per_s
        return d


@dataclass
class MultiResult:
    image: np.ndarray
    shares: list[DeviceShare]
    wall_s: float

    @property
    def dropped(self) -> list[DeviceShare]:
        return [s for s in self.shares if s.dropped]


class _Dealer:
    """The rows not yet rendered, as runs; a device takes one run at a time. A run given
    back (its device failed) is dealt again first. `take` waits while runs are out with
    other devices, since one of them may fail and give rows back."""

    def __init__(self, height: int, run: int):
        self.pool = deque(range(a, min(a + run, height)) for a in range(0, height, run))
        self.out = 0
        self.cv = threading.Condition()

    def take(self, stop: threading.Event) -> range | None:
        with self.cv:
            while not self.pool and self.out and not stop.is_set():
                self.cv.wait(0.1)
            if not self.pool or stop.is_set():
                return None
            self.out += 1
            return self.pool.popleft()

    def done(self, missing: list[range]) -> None:
        with self.cv:
            self.out -= 1
            self.pool.extendleft(reversed(missing))
            self.cv.notify_all()


def _missing_runs(have: np.ndarray, rows: range) -> list[range]:
    """The runs of `rows` that `have` lacks."""
    out, start = [], None
    for r in rows:
        if not have[r] and start is None:
            start = r
        elif have[r] and start is not None:
            out.append(range(start, r))
            start = None
    if start is not None:
        out.append(range(start, rows.stop))
    return out


def _starts_its_own(name: str) -> bool:
    return name in ("sim", "sim-tcp", "usb-sim") or \
        name.startswith(("sim:", "qemu-", "simavr-", "rp2040js-"))


def run_length(height: int, devices: int) -> int:
    """Rows per request: small enough that the frame's tail is shared out evenly (eight
    runs per device at least), large enough that a request's fixed cost is a small part."""
    return max(1, min(16, height // (8 * devices)))


def render_many(scene: Scene, devices: list[str], *, timeout: float = 3.0, retries: int = 3,
                pixel_format: int | None = None, compress: int | None = None,
                baud: int | None = None, progress=None, on_line=None,
                open_link=None) -> MultiResult:
    """Renders `scene` with every device in `devices` (names or URLs, as --device).

    Refuses (SceneError, before the scene is sent) devices whose number profiles differ,
    and any device that cannot hold the scene. Returns the image and one DeviceShare per
    device; raises LinkError, carrying `partial = (image, have)`, only when every device
    failed. `progress(n)` is called as lines arrive; `on_line(device_index, row)` too
    (tests use it to kill a device mid-frame)."""
    if open_link is None:
        from .devices import open_link
    # a name that starts its own device (sim, qemu-microbit, ...) may be given N times for
    # N devices; a port or URL names one device, which two Sessions cannot share
    shared = [d for d in devices if devices.count(d) > 1 and not _starts_its_own(d)]
    if shared:
        raise UsageError(f"--device {shared[0]} is given twice: a port is one device")
    opts = {}
    if pixel_format is not None:
        opts["pixel_format"] = pixel_format
    if compress is not None:
        opts["compress"] = compress
    with ExitStack() as stack:
        live, shares = [], []   # live: (session, share) of the devices that answered
        for name in devices:
            share = DeviceShare(name)
            shares.append(share)
            try:   # a device that cannot be opened or does not answer is dropped at once
                link = stack.enter_context(open_link(name, baudrate=baud))
                window = 255 if getattr(link, "exact_window", False) else MAX_WINDOW
                sess = Session(link.port, timeout=timeout, retries=retries, baud=baud,
                               window_limit=window, **opts)
                hello = sess.hello()
            except LinkError as exc:
                share.dropped = str(exc)
                continue
            share.profile, share.board, share.tick_note = hello.profile, hello.board, link.note
            live.append((sess, share))
        profiles = {s.profile for _, s in live}
        if len(profiles) > 1:
            named = ", ".join(f"{s.device} ({s.profile})" for _, s in live)
            raise SceneError("--device", f"the devices have different number profiles, so "
                                         f"their rows would not match: {named}")
        for sess, share in live:
            try:
                sess.load_scene(scene)
            except SceneError as exc:
                raise SceneError(exc.field, f"{str(exc).partition(': ')[2] or exc} "
                                            f"(on {share.device})") from None
            except LinkError as exc:
                share.dropped = str(exc)
        live = [(sess, share) for sess, share in live if not share.dropped]
        if not live:
            why = "; ".join(f"{s.device}: {s.dropped}" for s in shares)
            raise LinkError(f"every device failed ({why})")
        try:
            result = _deal(scene, [x for x, _ in live], [s for _, s in live], progress,
                           on_line)
        except LinkError as exc:
            if getattr(exc, "result", None) is not None:
                exc.result.shares = shares
            raise
        result.shares = shares   # the devices dropped before the frame began too
        return result


def _deal(scene, sessions, shares, progress, on_line) -> MultiResult:
    img = np.zeros((scene.height, scene.width, 3), dtype=np.uint8)
    have = np.zeros(scene.height, dtype=bool)
    dealer = _Dealer(scene.height, run_length(scene.height, len(sessions)))
    lock = threading.Lock()
    stop = threading.Event()
    crashed: list[BaseException] = []
    t0 = time.monotonic()

    def work(i: int) -> None:
        sess, share = sessions[i], shares[i]
        while True:
            rows = dealer.take(stop)
            if rows is None:
                return

            def line(n, _i=i):
                with lock:
                    share.lines_in += n
                    if progress:
                        progress(n)
                if on_line:
                    on_line(_i, share.lines_in)

            t = time.monotonic()
            try:
                res = sess.render(scene, progress=line, rows=rows)
            except FixrayError as exc:
                part, part_have = getattr(exc, "partial", (None, None))
                with lock:
                    if part is not None:
                        new = part_have & ~have
                        img[new] = part[new]
                        have[new] = True
                        share.rows += int(new.sum())
                    share.busy_s += time.monotonic() - t
                    share.dropped = str(exc)
                dealer.done(_missing_runs(have, rows))
                return
            except BaseException as exc:   # not the link's doing: stop and report it
                crashed.append(exc)
                stop.set()
                dealer.done([])
                return
            with lock:
                img[rows.start:rows.stop] = res.image[rows.start:rows.stop]
                have[rows.start:rows.stop] = True
                share.rows += len(rows)
                share.runs += 1
                share.device_ticks += res.render_ticks
                share.tick_unit = res.tick_unit
                share.busy_s += time.monotonic() - t
            dealer.done([])

    threads = [threading.Thread(target=work, args=(i,), daemon=True,
                                name=f"fixray-{shares[i].device}") for i in range(len(sessions))]
    for t in threads:
        t.start()
    try:
        for t in threads:
            while t.is_alive():
                t.join(0.1)   # a short join keeps Ctrl-C reaching this thread
    except BaseException as exc:
        stop.set()
        exc.partial = (img, have)
        raise
    for sess, share in zip(sessions, shares):
        share.link_bytes = sess.stats.link_bytes   # the scene's upload included
        share.retransmits = sess.stats.retransmits
    if crashed:
        raise crashed[0]
    result = MultiResult(img, shares, time.monotonic() - t0)
    if not have.all():
        why = "; ".join(f"{s.device}: {s.dropped}" for s in shares if s.dropped)
        err = LinkError(f"every device failed ({why})")
        err.partial = (img, have)
        err.result = result
        raise err
    return result
