"""fixray as a library: render a scene on a device, the float64 reference, the figures.

    import fixray
    result = fixray.render("demo", device="sim", check=True)
    result.image          # (240, 320, 3) uint8
    result.accuracy       # compare.metrics against the reference: psnr_db, max_err, ...
    with fixray.open_device("qemu-microbit") as dev:
        for name in ("flat", "diffuse"):
            dev.render(name).save(f"{name}.png")

Every failure is a FixrayError whose `exit_code` is the CLI's exit status for it; the CLI
(cli.py) is a layer over these functions, and so are the bench, advise and the tools.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from . import protocol as P
from .errors import UsageError
from .scene import Scene, load_scene, parse_scene

PIXEL_FORMATS = {v: k for k, v in P.PIXEL_FORMATS.items()}   # "rgb888" -> its code
COMPRESSIONS = {v: k for k, v in P.COMPRESSIONS.items()}     # "rle" -> its code


def as_scene(scene, name: str = "scene") -> Scene:
    """A Scene from a Scene, a dict in the scene file format, a path or a bundled name."""
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, dict):
        return parse_scene(scene, name)
    if isinstance(scene, (str, os.PathLike)):
        return load_scene(os.fspath(scene))
    raise UsageError(f"a scene is a Scene, a dict, a path or a bundled name, not "
                     f"{type(scene).__name__}")


class _Image:
    """What every image result offers: a PIL view and saving by extension."""

    image: np.ndarray

    def to_pil(self):
        from PIL import Image

        return Image.fromarray(self.image, "RGB")

    @property
    def pil(self):
        return self.to_pil()

    def save(self, path) -> None:
        """Writes the image whole (atomically), in the format of the path's extension
        (.png .ppm .bmp .tif); '-' is PNG on standard output."""
        from . import outputs

        outputs.write_image(path, self.image)


@dataclass
class RenderStats:
    """What a render cost: the device's own tick count, the link's bytes and repairs."""

    device: str
    profile: str
    board: str
    width: int
    height: int
    device_ticks: int
    tick_unit: str
    wall_s: float
    link_bytes: int
    retransmits: int
    crc_errors: int
    timeouts: int
    resyncs: int
    resets: int
    render_bytes_in: int   # device -> host bytes of the render phase
    format: str
    compress: str
    baud: int | None
    link: dict             # every LinkStats counter
    tick_note: str = ""    # how to read the ticks, when it is not self-evident

    @property
    def ticks_per_pixel(self) -> float:
        return self.device_ticks / (self.width * self.height)

    def as_dict(self) -> dict:
        """The figures in `fixray render --stats-json`'s order."""
        d = {"device": self.device, "profile": self.profile, "board": self.board,
             "width": self.width, "height": self.height, "lines": self.height,
             "link_bytes": self.link_bytes, "retransmits": self.retransmits,
             "crc_errors": self.crc_errors, "timeouts": self.timeouts,
             "device_ticks": self.device_ticks, "tick_unit": self.tick_unit,
             "ticks_per_pixel": self.ticks_per_pixel, "wall_s": self.wall_s,
             "format": self.format, "compress": self.compress, "baud": self.baud,
             "resyncs": self.resyncs, "resets": self.resets,
             "render_bytes_in": self.render_bytes_in, "link": self.link}
        if self.tick_note:
            d["tick_note"] = self.tick_note
        if self.baud:  # what a UART at this rate needs for the render's bytes (8N1)
            d["link_s"] = self.render_bytes_in * 10 / self.baud
            d["wall_over_link"] = self.wall_s / d["link_s"]
        return d


class _Checked(_Image):
    """A device's image of a scene, which can be held against the float64 reference."""

    scene: Scene
    reference: np.ndarray | None

    def error_map(self) -> np.ndarray:
        """The error heatmap against the reference (compare.heatmap); rendered if needed."""
        from .compare import heatmap

        if self.reference is None:
            self.reference = reference(self.scene).image
        return heatmap(self.image, self.reference)

    def _check(self) -> None:
        from . import reference as ref
        from .compare import metrics as figures

        self.reference = ref.render(self.scene)
        self.accuracy = figures(self.image, self.reference)


@dataclass
class Result(_Checked):
    """One render: `image` (H, W, 3) uint8 exactly as the device rendered it, `stats`,
    the device's `hello`, and with check=True the float64 `reference` (rounded to
    uint8) and the `accuracy` figures (compare.metrics)."""

    image: np.ndarray
    scene: Scene
    stats: RenderStats
    hello: P.Hello
    reference: np.ndarray | None = None
    accuracy: dict | None = None


@dataclass
class SharedResult(_Checked):
    """One frame dealt across several devices (render with a list of devices;
    fixray.multi): `image`, `shares` (a multi.DeviceShare per device: rows rendered, link
    bytes, ticks, and why it was dropped, if it was), `wall_s`, and with check=True
    `reference` and `accuracy`."""

    image: np.ndarray
    scene: Scene
    shares: list
    wall_s: float
    reference: np.ndarray | None = None
    accuracy: dict | None = None

    @property
    def dropped(self) -> list:
        return [s for s in self.shares if s.dropped]

    @property
    def link_bytes(self) -> int:
        return sum(s.link_bytes for s in self.shares)


@dataclass
class Reference(_Image):
    """The float64 reference of a scene: `exact` (H, W, 3) float64 on the 0..255 scale,
    unrounded and unclipped (a highlight may pass 255); `image` the same rounded to
    uint8 and saturated, as the devices do."""

    exact: np.ndarray
    scene: Scene
    image: np.ndarray = field(init=False)

    def __post_init__(self):
        from .reference import quantize

        self.image = quantize(self.exact)


def reference(scene, progress=None) -> Reference:
    """The float64 reference image of `scene` (a Scene, dict, path or bundled name)."""
    from . import reference as ref

    scene = as_scene(scene)
    return Reference(ref.render(scene, progress=progress, exact=True), scene)


def _array(image) -> np.ndarray:
    if isinstance(image, _Image):
        return image.image
    if isinstance(image, (str, os.PathLike)):
        from .compare import load_rgb

        return load_rgb(image)
    return np.asarray(image)


def metrics(image, reference) -> dict:
    """compare.metrics of two images: arrays, results of render()/reference(), or image
    files. Keys: psnr_db (inf when identical), max_err, exact_pct, within1_pct,
    over2_pct, pixels."""
    from .compare import metrics as figures

    return figures(_array(image), _array(reference))


def _link_codes(format: str, compress: str) -> tuple[int, int]:
    """The protocol's codes of a pixel format and a compression named as the CLI names them."""
    if format not in PIXEL_FORMATS:
        raise UsageError(f"unknown pixel format {format!r} (known: "
                         f"{', '.join(PIXEL_FORMATS)})")
    if compress not in COMPRESSIONS:
        raise UsageError(f"unknown compression {compress!r} (known: "
                         f"{', '.join(COMPRESSIONS)})")
    return PIXEL_FORMATS[format], COMPRESSIONS[compress]


class Device:
    """One device, opened once (HELLO done) and rendering any number of scenes. A
    context manager; `open_device()` makes one. Options: timeout and retries per request,
    baud (a serial port's rate; paces sim), format ('rgb888' or 'rgb565'), compress
    ('rle' or 'none'), window (lines granted at once; 255 grants a whole render up front,
    as the measuring tools do, and the default for emulated boards), inject (a
    devices.inject.FaultSpec or its text)."""

    def __init__(self, name: str = "sim", *, timeout: float = 3.0, retries: int = 3,
                 baud: int | None = None, format: str = "rgb888", compress: str = "rle",
                 window: int | None = None, inject=None):
        _link_codes(format, compress)
        if isinstance(inject, str):
            from .devices.inject import FaultSpec

            inject = FaultSpec.parse(inject)
        self.name, self.timeout, self.retries, self.baud = name, timeout, retries, baud
        self.format, self.compress, self.window, self.inject = format, compress, window, inject
        self.link = self.session = self.hello = None
        self.faults = None   # the FaultyPort, when faults are injected: its .counts

    def open(self) -> "Device":
        """connect(), then HELLO: the device's limits and profile are in `hello`."""
        self.connect()
        try:
            self.hello = self.session.hello()
        except BaseException:
            self.close()
            raise
        return self

    def connect(self) -> "Device":
        """Starts the device (where it is a process) and opens its link, without a word
        to it yet: a caller that tells "cannot start" from "does not answer" (the bench)
        calls this, then open()."""
        if self.link is not None:
            return self
        from .devices import open_link
        from .session import Session

        link = open_link(self.name, baudrate=self.baud)
        try:
            port = link.port
            if self.inject:
                from .devices.inject import FaultyPort

                port = self.faults = FaultyPort(port, self.inject, link.reset)
            self.session = Session(port, timeout=self.timeout, retries=self.retries,
                                   pixel_format=PIXEL_FORMATS[self.format],
                                   compress=COMPRESSIONS[self.compress],
                                   window_limit=self.window or self._window(link),
                                   baud=self.baud)
        except BaseException:
            link.close()
            raise
        self.link = link
        return self

    @staticmethod
    def _window(link) -> int:
        """An emulated board's ticks are exact only if no CREDIT reaches it while it times
        its rows: it is granted the whole request up front (README "Boards")."""
        from .session import MAX_WINDOW

        return 255 if getattr(link, "exact_window", False) else MAX_WINDOW

    def close(self) -> None:
        if self.link is not None:
            link, self.link, self.session = self.link, None, None
            link.close()

    def __enter__(self) -> "Device":
        return self if self.link is not None else self.open()

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def tick_note(self) -> str:
        return self.link.note if self.link is not None else ""

    def render(self, scene, *, check: bool = False, progress=None) -> Result:
        """Renders `scene` (a Scene, dict, path or bundled name); with check=True also
        the reference and the accuracy. Raises SceneError when the device refuses the
        scene (naming the field), LinkError or DeviceError when the render fails; those
        carry the lines received as `partial = (image, have)`."""
        if self.session is None:
            raise UsageError(f"device {self.name} is not open (use it in a with block)")
        if self.hello is None:
            self.hello = self.session.hello()
        scene = as_scene(scene)
        if self.faults is not None:
            self.faults.expect_lines(scene.height)
        res = self.session.render(scene, progress=progress)
        s = res.stats
        stats = RenderStats(
            device=self.name, profile=self.hello.profile, board=self.hello.board,
            width=scene.width, height=scene.height, device_ticks=res.render_ticks,
            tick_unit=res.tick_unit, wall_s=res.wall_s, link_bytes=s.link_bytes,
            retransmits=s.retransmits, crc_errors=s.crc_errors, timeouts=s.timeouts,
            resyncs=s.resyncs, resets=s.resets, render_bytes_in=res.render_bytes_in,
            format=self.format, compress=self.compress, baud=self.baud, link=s.as_dict(),
            tick_note=self.tick_note)
        out = Result(res.image, scene, stats, self.hello)
        if check:
            out._check()
        return out


def open_device(name: str = "sim", **options) -> Device:
    """Opens a device for several renders: `with open_device("sim") as dev: dev.render(s)`.
    Options as for Device."""
    return Device(name, **options).open()


def render(scene, device="sim", *, check: bool = False, progress=None, **options) -> Result:
    """Renders `scene` (a Scene, a dict in the scene file format, a path or a bundled name
    such as 'demo') on `device` (a name as --device takes, or an open Device), and returns
    a Result: .image (H, W, 3) uint8, .stats, .to_pil(), .save(path), and with check=True
    .accuracy and .reference. Options as for Device (timeout, retries, baud, format,
    compress, window, inject). A list of device names deals the frame's rows across them
    (fixray.multi) and returns a SharedResult."""
    if isinstance(device, (list, tuple)):
        if len(device) != 1:
            return _render_shared(as_scene(scene), list(device), check, progress, **options)
        device = device[0]
    if isinstance(device, Device):
        if options:
            raise UsageError(f"options {', '.join(sorted(options))} belong to open_device() "
                             f"when the device is already open")
        return device.render(scene, check=check, progress=progress)
    scene = as_scene(scene)   # an invalid scene is refused before a device is started
    with open_device(device, **options) as dev:
        return dev.render(scene, check=check, progress=progress)


def _render_shared(scene, devices, check, progress, *, timeout: float = 3.0,
                   retries: int = 3, baud: int | None = None, format: str = "rgb888",
                   compress: str = "rle", **others) -> SharedResult:
    from .multi import render_many

    if not devices:
        raise UsageError("render: an empty list of devices")
    if others:
        raise UsageError(f"options {', '.join(sorted(others))} work on one device only")
    fmt, comp = _link_codes(format, compress)
    got = render_many(scene, devices, timeout=timeout, retries=retries, baud=baud,
                      pixel_format=fmt, compress=comp, progress=progress)
    out = SharedResult(got.image, scene, got.shares, got.wall_s)
    if check:
        out._check()
    return out


def json_safe(figures: dict) -> dict:
    """Metrics with an infinite PSNR (identical images) as None, which JSON can hold."""
    return {k: (None if isinstance(v, float) and math.isinf(v) else v)
            for k, v in figures.items()}
