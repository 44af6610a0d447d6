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

from . import hardcases, reference
from .ambiguity import band
from .compare import metrics
from .errors import SceneError
from .link import open_link
from .profiles import PROFILES, stated_bound, tolerance
from .scene import parse_scene
from .session import Session


def sim_device(profile: str) -> str:
    """The host build of `profile` (Makefile SIM_FLAGS_*)."""
    return "sim" if profile == "fx64" else f"sim:{profile}"


@dataclass
class Cell:
    case: str
    profile: str
    refused: str | None = None      # the host's one-line reason
    metrics: dict | None = None     # whole image, compare.metrics
    outside: dict | None = None     # the pixels outside the profile's band
    band_pct: float = 0.0
    ticks_per_pixel: float | None = None
    tick_unit: str | None = None
    image: np.ndarray | None = None

    @property
    def within_bound(self) -> bool | None:
        """Does the image keep the profile's stated bound outside its band (None: refused)?"""
        if self.refused is not None:
            return None
        b = stated_bound(self.profile)
        m = self.outside
        return m["psnr_db"] >= b.min_psnr_db and \
            (b.max_over2_pct is None or m["over2_pct"] <= b.max_over2_pct)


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
    amb = band(scene, tolerance(scene, profile))
    return Cell(case, profile, metrics=metrics(img, ref), outside=_outside(img, ref, amb),
                band_pct=100.0 * float(amb.mean()), image=img)


def run(cases, profiles=PROFILES, progress=None, keep_images=False, refs=None) -> list[Cell]:
    """One Cell per case x profile, rendered on each profile's simulated device. `progress`
    is called once per cell."""
    refs = refs if refs is not None else {n: reference.render(s) for n, s in cases}
    cells = []
    for prof in profiles:
        with open_link(sim_device(prof)) as link:
            sess = Session(link.port, timeout=30.0)
            sess.hello()
            for name, scene in cases:
                try:
                    sess.load_scene(scene)
                except SceneError as exc:
                    cells.append(Cell(name, prof, refused=str(exc)))
                else:
                    res = sess.render(scene)
                    cell = score(name, prof, scene, res.image, refs[name])
                    cell.ticks_per_pixel = res.render_ticks / (scene.width * scene.height)
                    cell.tick_unit = res.tick_unit
                    if not keep_images:
                        cell.image = None
                    cells.append(cell)
                if progress:
                    progress(cells[-1])
    return cells
