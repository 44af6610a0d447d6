"""Where the project's own files are: the firmware sources and the build output.

The host package is installed editable from the repository, so the firmware sits beside
it; FIXRAY_ROOT overrides that for an out-of-tree install.
"""

from __future__ import annotations

import os
import subprocess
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
