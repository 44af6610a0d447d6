"""Where the project's own files are: the firmware sources and the build output.

The host package is installed editable from the repository, so the firmware sits beside
it; FIXRAY_ROOT overrides that for an out-of-tree install.
"""

from __future__ import annotations

import os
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
