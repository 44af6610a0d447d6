"""Where the project's own files are: the firmware sources and the build output.

The host package is installed editable from the repository, so the firmware sits beside
it; FIXRAY_ROOT overrides that for an out-of-tree install.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path


def root() -> Path:
    env = os.environ.get("FIXRAY_ROOT")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "firmware" / "core").is_dir():
            return parent
    raise FileNotFoundError("cannot find the fixray repository (set FIXRAY_ROOT)")


def out_dir() -> Path:
    return root() / "out"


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
