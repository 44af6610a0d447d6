"""Every number profile on a set of scenes, on the simulated device: each cell is either
the image scored against the float64 reference (inside and outside the profile's
ambiguity band), or the host's refusal with its reason.

The same cells feed the stability suite for every profile (tests/test_profile_bounds.py),
the accuracy atlas (tools/accuracy_atlas.py) and `fixray advise`. The device is the
firmware's own host build for each profile (`sim`, `sim:fx32-12`, ...); nothing is
modelled here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fixray import hardcases, reference
from fixray.ambiguity import band, shading_bound
from fixray.api import open_device
from fixray.compare import metrics
from fixray.errors import SceneError
from fixray.profiles import PROFILES, sim_device, stated_bound, tolerance, unit_vector_error
from fixray.scene import parse_scene


@dataclass
class Cell:
    case: str
    profile: str
    refused: str | None = None      # the host's one-line reason
    metrics: dict | None = None     # whole image, compare.metrics
    outside: dict | None = None     # the pixels outside the profile's band
    band_pct: float = 0.0
    floor_db: float = 0.0           # the stated PSNR floor on this scene (outside the band)
    over2_checked_pct: float = 0.0  # % of all pixels off by > 2 where the bound says <= 2
    ticks_per_pixel: float | None = None
    tick_unit: str | None = None
    image: np.ndarray | None = None

    @property
    def within_bound(self) -> bool | None:
        """Does the image keep the profile's stated bound outside its band (None: refused)?"""
        if self.refused is not None:
            return None
        b = stated_bound(self.profile)
        return self.outside["psnr_db"] >= self.floor_db and \
            (b.max_over2_pct is None or self.over2_checked_pct <= b.max_over2_pct)


def suite_cases(seeds=hardcases.SUITE_SEEDS) -> list[tuple[str, object]]:
    """(name, Scene) of every hard-case generator on `seeds`."""
    return [(f"{kind}-{seed}", parse_scene(gen(seed), f"{kind}-{seed}"))
            for kind, gen in hardcases.KINDS.items() for seed in seeds]


def _outside(img, ref, amb) -> dict:
    keep = ~amb
    if not keep.any():
        return {"psnr_db": math.inf, "max_err": 0, "over2_pct": 0.0, "exact_pct": 100.0,
             "within1_pct": 100.0, "pixels": 0}
    return metrics(img[keep][None], ref[keep][None])


def score(case: str, profile: str, scene, img, ref) -> Cell:
    """The image against the reference and against the profile's stated bound on this
    scene: outside the band each pixel is within 1 + B levels (B: ambiguity.shading_bound
    with the profile's unit-vector error), so the PSNR floor is the lower of the profile's
    and that of an error of 1 + B, and where 1 + B <= 2 at most max_over2_pct % of the
    pixels may be off by more than 2 (docs/numerics.md)."""
    tol = tolerance(scene, profile)
    amb = band(scene, tol)
    allowed = 1.0 + shading_bound(scene, tol["delta"], unit_vector_error(profile))
    keep = ~amb
    mse = float(np.mean(np.minimum(allowed[keep], 255.0) ** 2)) if keep.any() else 0.0
    floor = stated_bound(profile).min_psnr_db
    if mse > 0:
        floor = min(floor, 10 * math.log10(255.0 ** 2 / mse))
    err = np.abs(img.astype(np.int16) - ref.astype(np.int16)).max(axis=-1)
    checked = keep & (allowed <= 2.0)
    return Cell(case, profile, metrics=metrics(img, ref), outside=_outside(img, ref, amb),
                band_pct=100.0 * float(amb.mean()), image=img, floor_db=floor,
                over2_checked_pct=100.0 * float(np.count_nonzero(checked & (err > 2))) / err.size)


def run(cases, profiles=PROFILES, progress=None, keep_images=False, refs=None) -> list[Cell]:
    """One Cell per case x profile, rendered on each profile's simulated device. `progress`
    is called once per cell."""
    refs = refs if refs is not None else {n: reference.render(s) for n, s in cases}
    cells = []
    for prof in profiles:
        with open_device(sim_device(prof), timeout=30.0) as dev:
            for name, scene in cases:
                try:
                    res = dev.render(scene)
                except SceneError as exc:   # the profile refuses it, naming why
                    cells.append(Cell(name, prof, refused=str(exc)))
                else:
                    cell = score(name, prof, scene, res.image, refs[name])
                    cell.ticks_per_pixel = res.stats.ticks_per_pixel
                    cell.tick_unit = res.stats.tick_unit
                    if not keep_images:
                        cell.image = None
                    cells.append(cell)
                if progress:
                    progress(cells[-1])
    return cells
