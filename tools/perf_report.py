#!/usr/bin/env python3
"""Writes docs/performance.md (`make perf`): what each piece of work costs on one device.
The measurements are tools/fixraydev/perf.py's; this is its command line."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from fixraydev import perf  # noqa: E402

if __name__ == "__main__":
    sys.exit(perf.main())
