"""What a device kind needs on this machine, and what to install when it is missing.

Each launcher declares its `NEEDS`; the registry (registry.py) shows them in `--device`
problems and `fixray doctor`, and the tests' tier switches (FIXRAY_REQUIRE_*) read the same
lists, so "available here" means one thing everywhere.
"""

from __future__ import annotations

import importlib.util
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional


@dataclass(frozen=True)
class Needs:
    tools: tuple = ()      # programs on PATH
    modules: tuple = ()    # Python packages (import names)
    files: tuple = ()      # files that must exist: a C library's headers
    debian: str = ""       # the Debian packages that bring what is missing
    check: Optional[Callable[[], Optional[str]]] = None   # a last test: why not, or None

    def report(self) -> dict:
        """Each need and whether it is met: {"tools": {name: bool}, ...}."""
        return {"tools": {t: shutil.which(t) is not None for t in self.tools},
                "modules": {m: importlib.util.find_spec(m) is not None for m in self.modules},
                "files": {f: Path(f).exists() for f in self.files}}

    def missing(self) -> list[str]:
        """What is not here, by name, in the order declared ([] when all is)."""
        r = self.report()
        gone = [t for t, ok in r["tools"].items() if not ok] + \
            [f"the Python package {m}" for m, ok in r["modules"].items() if not ok] + \
            [f for f, ok in r["files"].items() if not ok]
        if not gone and self.check is not None:
            why = self.check()
            if why:
                gone.append(why)
        return gone

    def __add__(self, other: "Needs") -> "Needs":
        def merged(a, b):
            return a + tuple(x for x in b if x not in a)
        return Needs(merged(self.tools, other.tools), merged(self.modules, other.modules),
                     merged(self.files, other.files),
                     ", ".join(p for p in (self.debian, other.debian) if p),
                     self.check or other.check)
