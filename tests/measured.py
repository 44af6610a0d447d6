"""Floors and ceilings at what was measured: tests/measured.json, written by `make floors`
(tools/floors.py), never typed. A test holds a deterministic count (cycles, bytes) to
within CEILING_PCT of its measured value and an accuracy to within FLOOR_DB of it, so a
2.5x slowdown or a 15 dB loss fails; re-measure with `make floors` after a change that
moves them on purpose (the diff of measured.json shows by how much)."""

from __future__ import annotations

import json
from pathlib import Path

PATH = Path(__file__).with_name("measured.json")
FLOOR_DB = 1.0      # an accuracy may fall this far below its measurement
CEILING_PCT = 2.0   # a deterministic count may rise this far above its measurement
EXACT_DB = 99.0     # the PSNR recorded for an image equal to the reference


def get(key: str):
    data = json.loads(PATH.read_text())
    if key not in data:
        raise KeyError(f"{PATH.name} has no '{key}': run `make floors`")
    return data[key]


def psnr_db(img, ref) -> float:
    import numpy as np
    mse = float(((img.astype(float) - ref) ** 2).mean())
    return EXACT_DB if mse == 0 else min(EXACT_DB, 10 * float(np.log10(255 ** 2 / mse)))


def floor_db(value: float) -> float:
    return value - FLOOR_DB


def ceiling(value: int) -> float:
    return value * (1 + CEILING_PCT / 100)
