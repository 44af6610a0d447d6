"""Where the device builds come from and go: the firmware sources, make, the build output.

Two cases, told apart by where this package sits:

- a checkout (the package is `<checkout>/host/fixray`, as `make venv`'s editable install
  and tools/mutate.py's tree copies have it): the sources are the checkout's, builds go
  to its out/ through its Makefile, as `make demo` and `make test` do;
- an installed package (a wheel, `pip install .`): the sources ship inside it
  (fixray/_firmware, written by setup.py) and builds go to a per-user cache,
  `platformdirs.user_cache_dir("fixray")/<key>`, the key a hash of those sources and of the
  environment's build flags (CC, CFLAGS, ...), so a changed compiler or a new release never
  reuses a stale binary.

`make()` runs one build, says on stderr what it builds when make finds something stale,
and on failure raises LinkError with everything make said (stdout and stderr).
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import signal
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

from ..errors import LinkError

PACKAGE = Path(__file__).resolve().parents[1]     # .../fixray
SHIPPED = PACKAGE / "_firmware"                   # the sources in an installed package
# environment variables that change what the builds produce (Makefile, boards.mk, uno.mk)
FLAG_VARS = ("CC", "CFLAGS", "ARM_PREFIX", "RV_PREFIX", "AVR_CC", "AVR_OBJCOPY",
             "UNO_PROFILE", "UNO_BAUD", "UNO_OPT", "UNO_OPT_HOT")


def checkout() -> Path | None:
    """The repository this package runs from, or None for an installed package."""
    top = PACKAGE.parents[1]
    if PACKAGE.parent.name == "host" and (top / "firmware" / "core").is_dir() \
            and (top / "Makefile").is_file():
        return top
    return None


def root() -> Path:
    """The tree that holds firmware/ and the build's tools/ files."""
    top = checkout()
    if top is not None:
        return top
    if (SHIPPED / "firmware" / "build.mk").is_file():
        return SHIPPED
    raise LinkError(f"this fixray has no firmware sources ({SHIPPED} is missing): reinstall "
                    f"it from a wheel or a checkout")


@lru_cache(maxsize=None)
def _key(src: Path, flags: tuple) -> str:
    h = hashlib.sha256()
    for f in sorted(p for p in src.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
        h.update(str(f.relative_to(src)).encode() + b"\0" + f.read_bytes() + b"\0")
    h.update(repr(flags).encode())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    import platformdirs

    return Path(platformdirs.user_cache_dir("fixray"))


def out_dir() -> Path:
    """Where builds go: the checkout's out/, or this package's cache folder."""
    top = checkout()
    if top is not None:
        return top / "out"
    src = root()
    return cache_dir() / _key(src, tuple((v, os.environ.get(v)) for v in FLAG_VARS))


def target(path: Path) -> str:
    """`path` as make names it: relative to the tree in a checkout (out/sim/...), else
    absolute (the cache is OUT)."""
    top = checkout()
    return str(path.relative_to(top)) if top is not None else str(path)


def rp2040js_dir() -> Path:
    """Where the Pico harness runs, beside its node_modules (boards.mk's RP2040JS)."""
    top = checkout()
    return top / "tools" / "rp2040js" if top is not None else out_dir() / "rp2040js"


def _shown(path: Path) -> str:
    home = Path.home()
    try:
        return "~/" + str(path.relative_to(home))
    except ValueError:
        return str(path)


def make(targets: list[str], what: str, **variables: str) -> None:
    """Brings `targets` up to date with make (make decides what is stale); `what` names
    them for people ("the simulated device (fx64)"). Raises LinkError with make's whole
    output when the build fails or make is missing."""
    if shutil.which("make") is None:
        raise LinkError(f"building {what} needs 'make' on PATH (Debian: make, build-essential)")
    src, out = root(), out_dir()
    args = ["make", "-s", "-C", str(src)]
    if checkout() is None:
        args += ["-f", "firmware/build.mk", f"OUT={out}", f"PYTHON={sys.executable}",
                 f"RP2040JS={rp2040js_dir()}"]
    args += [f"{k}={v}" for k, v in variables.items()] + list(targets)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)   # another fixray building the same tree waits
        stale = subprocess.run(args[:1] + ["-q"] + args[1:], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL).returncode != 0
        if not stale:
            return
        print(f"fixray: building {what} into {_shown(out)} ...", file=sys.stderr, flush=True)
        res = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if res.returncode != 0:
        said = res.stdout.strip() or f"make exited with status {res.returncode}"
        raise LinkError(f"building {what} failed ({' '.join(args)}):\n{said[-4000:]}")


def make_list(target: str) -> list[str]:
    """What make prints for a listing target of build.mk (e.g. `sim-variants`), a line
    each; [] when make cannot say."""
    if shutil.which("make") is None:
        return []
    args = ["make", "-s", "-C", str(root())]
    if checkout() is None:
        args += ["-f", "firmware/build.mk", f"OUT={out_dir()}"]
    res = subprocess.run(args + [target], capture_output=True, text=True)
    return res.stdout.split() if res.returncode == 0 else []


def stop_process(proc: subprocess.Popen) -> None:
    """Ends a device process this tool started (the simulator, QEMU): politely, then not."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    for pipe in (proc.stdout, proc.stderr):
        if pipe:
            pipe.close()


def _die_with_parent():
    """Runs in the child between fork and exec: the kernel sends it SIGTERM when the
    host dies, even by SIGKILL (the flag survives exec). Linux only; the simulator also
    watches its parent itself (firmware/ports/posix/main.c)."""
    if _prctl is not None:
        _prctl(1, signal.SIGTERM)   # PR_SET_PDEATHSIG


_prctl = None
if sys.platform.startswith("linux"):
    try:
        import ctypes

        _prctl = ctypes.CDLL(None, use_errno=True).prctl   # resolved before any fork
    except (OSError, AttributeError):
        pass


def start_device(args: list[str], **kw) -> subprocess.Popen:
    """Starts a device process (the simulator, QEMU, simavr) that ends with this one,
    however it ends, in a session of its own: a Ctrl-C on the terminal reaches the host,
    which stops the device after saving what it received, not the device first."""
    return subprocess.Popen(args, start_new_session=True, preexec_fn=_die_with_parent, **kw)
