"""Scenes that differ in one thing only: the effect level on one geometry, and frames of N
small spheres. The bench's per-effect rows and the performance report (tools/fixraydev/perf.py)
both render them, so the two measure the same work.
"""

from __future__ import annotations

import copy
import random

BASE = {
    "width": 160, "height": 120, "viewer": [80, 60, 400], "background": [40, 60, 90],
    "light": [260, -60, 500],
    "spheres": [
        {"center": [55, 65, 40], "radius": 30, "color": [220, 60, 50], "ks": 0.6, "n": 40},
        {"center": [105, 50, 60], "radius": 24, "color": [60, 200, 90], "ks": 0.4, "n": 12},
        {"center": [125, 95, 20], "radius": 18, "color": [70, 90, 230], "ks": 0.8, "n": 120},
        {"center": [80, 100, 70], "radius": 10, "color": [240, 220, 80], "ks": 0.5, "n": 8},
    ],
}

LEVELS = [("flat", []), ("diffuse", ["diffuse"]), ("shadows", ["diffuse", "shadows"]),
          ("highlights", ["diffuse", "shadows", "highlights"])]


def effect_scene(effects, ks_zero=False):
    s = copy.deepcopy(BASE)
    s["effects"] = list(effects)
    if ks_zero:
        for sp in s["spheres"]:
            sp["ks"] = 0
    return s


def small_spheres(n: int, seed: int = 1) -> dict:
    """n small spheres spread over a 320x240 image, all effects, one light."""
    rnd = random.Random(seed)
    sph = [{"center": [rnd.uniform(8, 312), rnd.uniform(8, 232), rnd.uniform(2, 40)],
            "radius": rnd.uniform(3, 6),
            "color": [rnd.randrange(60, 256), rnd.randrange(60, 256), rnd.randrange(60, 256)],
            "ks": 0.4, "n": 20} for _ in range(n)]
    return {"width": 320, "height": 240, "viewer": [160, 120, 500], "background": [20, 25, 30],
            "light": [420, -100, 700], "spheres": sph}
