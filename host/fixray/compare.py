"""Image accuracy: the figures every report in fixray uses, computed in one place."""

from __future__ import annotations

import math

import numpy as np
from PIL import Image


def metrics(img: np.ndarray, ref: np.ndarray) -> dict:
    if img.shape != ref.shape:
        raise ValueError(f"image is {img.shape[1]}x{img.shape[0]}, reference "
                         f"{ref.shape[1]}x{ref.shape[0]}")
    diff = np.abs(img.astype(np.int16) - ref.astype(np.int16))
    per_px = diff.max(axis=-1)
    mse = float(np.mean(diff.astype(np.float64) ** 2))
    n = per_px.size
    return {
        "psnr_db": math.inf if mse == 0 else 10 * math.log10(255.0 ** 2 / mse),
        "max_err": int(diff.max()) if diff.size else 0,
        "exact_pct": 100.0 * float(np.count_nonzero(per_px == 0)) / n,
        "within1_pct": 100.0 * float(np.count_nonzero(per_px <= 1)) / n,
        "over2_pct": 100.0 * float(np.count_nonzero(per_px > 2)) / n,
        "pixels": int(n),
    }


def heatmap(img: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Error heatmap: black = exact, then blue (1), green (2), yellow (3..7), red (>= 8)."""
    err = np.abs(img.astype(np.int16) - ref.astype(np.int16)).max(axis=-1)
    out = np.zeros(err.shape + (3,), dtype=np.uint8)
    out[err == 1] = (40, 80, 255)
    out[err == 2] = (0, 200, 0)
    out[(err >= 3) & (err < 8)] = (255, 220, 0)
    out[err >= 8] = (255, 0, 0)
    return out


def format_metrics(m: dict) -> str:
    psnr = "inf (identical)" if math.isinf(m["psnr_db"]) else f"{m['psnr_db']:.2f} dB"
    return (f"PSNR {psnr}, max channel error {m['max_err']}, exact {m['exact_pct']:.3f}%, "
            f"within 1 {m['within1_pct']:.3f}%, off by >2 {m['over2_pct']:.4f}%")


def load_rgb(path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def save_rgb(arr: np.ndarray, path) -> None:
    Image.fromarray(arr, "RGB").save(path)
