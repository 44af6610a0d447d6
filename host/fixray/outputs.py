"""Output files written so that no reader ever sees half of one, and every failure is one
line naming the path.

A regular file (or a path that does not exist yet) is written to a temporary file of a
unique name in the target's own directory and renamed over it, so the replacement is
atomic and two writers of the same path cannot mix their bytes. A symlink is followed and
its target replaced. Anything else that exists (a FIFO, a device node, /dev/stdout) is
written in place: renaming over it would replace it with a regular file. `check()` runs the
same tests before a render, so a path that cannot be written is refused before the device
is asked for anything.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path
from typing import BinaryIO, Callable

from .errors import FixrayError, UsageError


class OutputError(FixrayError):
    """An output path that cannot be written. Exit status 2, as for any bad argument."""

    exit_code = 2

    def __init__(self, path, reason: str):
        super().__init__(f"cannot write {_short(str(path))}: {reason}")
        self.path = path


def _short(text: str, most: int = 120) -> str:
    return text if len(text) <= most else text[:most] + "..."


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def _target(path) -> tuple[str, os.stat_result | None]:
    """The file a write to `path` ends in (symlinks followed), and its stat if it exists."""
    try:
        real = os.path.realpath(path)
        st = os.stat(real)
    except FileNotFoundError:
        return real, None
    except (OSError, ValueError) as exc:   # ValueError: an embedded NUL
        raise OutputError(path, _reason(exc) if isinstance(exc, OSError) else str(exc))
    if stat.S_ISDIR(st.st_mode):
        raise OutputError(path, "is a directory")
    return real, st


def _mode(st: os.stat_result | None) -> int:
    if st is not None:
        return stat.S_IMODE(st.st_mode)
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _temp(real: str, path) -> tuple[int, str]:
    parent = os.path.dirname(real) or "."
    try:
        os.makedirs(parent, exist_ok=True)
        # a short prefix: the temporary name must fit NAME_MAX even when the target's does
        return tempfile.mkstemp(dir=parent, prefix="." + os.path.basename(real)[:64] + ".",
                                suffix=".tmp")
    except OSError as exc:
        raise OutputError(path, _reason(exc)) from None


def check(path) -> None:
    """Raises OutputError when `path` cannot be written: its directory cannot be made or
    written, it is a directory, or it is a file this user may not write. Creates
    nothing that stays."""
    real, st = _target(path)
    if st is not None and not os.access(real, os.W_OK):
        raise OutputError(path, "permission denied")
    if st is not None and not stat.S_ISREG(st.st_mode):
        return
    parent = os.path.dirname(real) or "."
    if not os.path.isdir(parent):
        # nothing is made before the render: the nearest directory that exists must let
        # us make the rest (write() makes them)
        up = parent
        while up != os.path.dirname(up) and not os.path.exists(up):
            up = os.path.dirname(up)
        if not os.path.isdir(up):
            raise OutputError(path, f"{up} is not a directory")
        if not os.access(up, os.W_OK | os.X_OK):
            raise OutputError(path, f"cannot create directories in {up}")
        return
    fd, tmp = _temp(real, path)
    try:
        most = os.fpathconf(fd, "PC_NAME_MAX")
    except (OSError, ValueError):
        most = 255
    if len(os.fsencode(os.path.basename(real))) > most:
        os.close(fd)
        os.unlink(tmp)
        raise OutputError(path, f"file name longer than {most} bytes")
    os.close(fd)
    os.unlink(tmp)


def write(path, save: Callable[[BinaryIO], None]) -> None:
    """Calls `save(file)` to write `path` whole, or raises OutputError (leaving no
    temporary file and the old contents untouched)."""
    real, st = _target(path)
    if st is not None and not stat.S_ISREG(st.st_mode):
        try:
            with open(real, "wb") as f:
                save(f)
        except OSError as exc:
            raise OutputError(path, _reason(exc)) from None
        return
    if st is not None and not os.access(real, os.W_OK):
        raise OutputError(path, "permission denied")
    fd, tmp = _temp(real, path)
    try:
        with os.fdopen(fd, "wb") as f:
            save(f)
            f.flush()
            os.fchmod(f.fileno(), _mode(st))
        os.replace(tmp, real)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise OutputError(path, _reason(exc)) from None
        raise


# image formats by extension (Pillow's names); no extension is PNG, so /dev/stdout works
IMAGE_FORMATS = {".png": "PNG", ".ppm": "PPM", ".bmp": "BMP", ".tif": "TIFF", ".tiff": "TIFF"}
STDOUT = "-"   # an output path that means standard output (PNG)


def image_format(path) -> str:
    """The Pillow format an image written to `path` gets, from its extension; UsageError
    (exit 1) for one that is not an image format this tool writes."""
    if str(path) == STDOUT:
        return "PNG"
    ext = Path(path).suffix.lower()
    if not ext:
        return "PNG"
    if ext not in IMAGE_FORMATS:
        raise UsageError(f"{_short(str(path))}: unknown image format '{ext}' (known: "
                         f"{', '.join(IMAGE_FORMATS)}, or '-' for PNG on stdout)")
    return IMAGE_FORMATS[ext]


def check_image(path) -> None:
    """check() for an image: its format first (a usage error), then the path."""
    image_format(path)
    if str(path) != STDOUT:
        check(path)


def write_image(path, arr) -> None:
    """Writes an (H, W, 3) uint8 array in the format of `path`'s extension, whole or not
    at all; '-' writes PNG to standard output."""
    from PIL import Image

    fmt = image_format(path)

    def save(f):
        Image.fromarray(arr, "RGB").save(f, format=fmt)

    if str(path) != STDOUT:
        write(path, save)
        return
    import io
    import sys

    buf = io.BytesIO()   # encoded whole first: a failed encode writes nothing
    save(buf)
    try:
        sys.stdout.buffer.write(buf.getvalue())
        sys.stdout.buffer.flush()
    except OSError as exc:
        raise OutputError("standard output", _reason(exc)) from None


def write_png(path, arr) -> None:
    from PIL import Image

    write(path, lambda f: Image.fromarray(arr, "RGB").save(f, format="PNG"))


def write_text(path, text: str) -> None:
    write(path, lambda f: f.write(text.encode()))


def partial_path(out) -> Path:
    out = Path(out)
    return out.with_name(out.stem + ".partial" + out.suffix)
