"""Generators of the hard cases fixed point is known to get wrong.

Each generator takes a seed and returns a scene dict; the stability suite runs a fixed set
of seeds (the scenes in docs/stability.md) and the property tests draw fresh ones, so the
design is tested on the class of case, not on one instance. Every scene stays inside the
declared range of the default profile (coordinates and radii within +-30000).
"""

from __future__ import annotations

import random


def _rgb(rnd):
    return [rnd.randrange(40, 256) for _ in range(3)]


def tangent(seed: int) -> dict:
    """Rays that graze spheres exactly, and by 1/256 either way.

    For the pixel P1 = VP + (3m, 4m, -vz) (a Pythagorean offset), u = k (4m, -3m, 0) is
    perpendicular to the ray and |u| = 5mk is exact, so the sphere centred at
    P1 - s d + u with radius 5mk touches the ray exactly at t = 1 - s (discriminant 0), in
    the reals and in Q.12 alike. Neighbouring pixels miss or hit it by a hair.
    """
    rnd = random.Random(seed)
    w, h = 96, 72
    vx, vy, vz = rnd.randrange(16, 32), rnd.randrange(12, 24), rnd.randrange(60, 400)
    sph = []
    for _ in range(6):
        m = rnd.choice([1, 2])
        sx, sy = rnd.choice([-1, 1]), rnd.choice([-1, 1])
        dx, dy = (3 * m * sx, 4 * m * sy) if rnd.random() < 0.5 else (4 * m * sx, 3 * m * sy)
        k = rnd.choice([0.25, 0.5, 1])
        s_ = rnd.choice([0.25, 0.5, 0.75])
        p1 = (vx + dx, vy + dy, 0)
        d = (dx, dy, -vz)
        c = [p1[i] - s_ * d[i] + k * u for i, u in enumerate((dy, -dx, 0))]
        bump = rnd.choice([0, 0, 1 / 256, -1 / 256])
        sph.append({"center": c, "radius": 5 * m * k + bump, "color": _rgb(rnd), "ks": 0.5, "n": 30})
    return {"width": w, "height": h, "viewer": [vx, vy, vz],
            "light": [rnd.uniform(-200, 200), rnd.uniform(-200, 200), 900], "spheres": sph}


def far_viewer(seed: int) -> dict:
    """A viewer at z >= 20000 and big coordinates near the range's edge."""
    rnd = random.Random(seed)
    w, h = 96, 72
    vz = rnd.uniform(20000, 30000)
    sph = [{"center": [rnd.uniform(0, w), rnd.uniform(0, h), rnd.uniform(0, 2000)],
            "radius": rnd.uniform(4, 20), "color": _rgb(rnd), "ks": 0.6, "n": rnd.choice([10, 200])}
           for _ in range(5)]
    return {"width": w, "height": h, "viewer": [w / 2 + rnd.uniform(-5, 5), h / 2, vz],
            "lights": [{"position": [rnd.uniform(-30000, 30000), rnd.uniform(-30000, 30000), 29000]},
                       {"position": [w / 2, -29999, 100]}],
            "spheres": sph}


def huge_spheres(seed: int) -> dict:
    """Spheres with R >= 10000 straddling the plane, the viewer close above them."""
    rnd = random.Random(seed)
    w, h = 96, 72
    r = rnd.uniform(10000, 20000)
    sph = [{"center": [w / 2, h / 2, -r + rnd.uniform(5, 15)], "radius": r, "color": _rgb(rnd),
            "ks": 0.4, "n": 50},
           {"center": [rnd.uniform(-30000, 30000), rnd.uniform(-30000, 30000), -29000],
            "radius": 29999, "color": _rgb(rnd)},
           {"center": [w / 3, h / 3, 25], "radius": 6, "color": _rgb(rnd), "ks": 1, "n": 80}]
    return {"width": w, "height": h, "viewer": [w / 2, h / 2, rnd.uniform(30, 60)],
            "light": [rnd.uniform(-100, 100), rnd.uniform(-100, 100), 200], "spheres": sph}


def wide_image(seed: int) -> dict:
    """A 4096-pixel-wide strip: the largest columns and ray components."""
    rnd = random.Random(seed)
    sph = [{"center": [rnd.uniform(0, 4096), rnd.uniform(-2, 10), rnd.uniform(0, 30)],
            "radius": rnd.uniform(2, 40), "color": _rgb(rnd), "ks": 0.5, "n": 20} for _ in range(12)]
    return {"width": 4096, "height": 6, "viewer": [rnd.uniform(0, 4096), 3, rnd.uniform(50, 3000)],
            "light": [rnd.uniform(0, 4096), -500, 2000], "spheres": sph}


def sub_pixel(seed: int) -> dict:
    """Many spheres with R < 1."""
    rnd = random.Random(seed)
    w, h = 96, 72
    sph = [{"center": [rnd.uniform(0, w), rnd.uniform(0, h), rnd.uniform(0, 10)],
            "radius": rnd.uniform(0.05, 0.99), "color": _rgb(rnd), "ks": 0.5, "n": 10} for _ in range(60)]
    return {"width": w, "height": h, "viewer": [w / 2, h / 2, 100],
            "light": [w, 0, 120], "spheres": sph}


def contacts(seed: int) -> dict:
    """Coincident, interpenetrating and touching spheres; spheres on, through and behind z=0."""
    rnd = random.Random(seed)
    w, h = 96, 72
    c = [rnd.uniform(20, 44), rnd.uniform(15, 33), rnd.uniform(5, 15)]
    r = rnd.uniform(6, 10)
    sph = [{"center": c, "radius": r, "color": _rgb(rnd), "ks": 0.5, "n": 20},
           {"center": list(c), "radius": r, "color": _rgb(rnd), "ks": 0.5, "n": 20},   # coincident
           {"center": [c[0] + r * 1.2, c[1], c[2]], "radius": r, "color": _rgb(rnd)},  # interpenetrating
           {"center": [c[0] - 2 * r, c[1], c[2]], "radius": r, "color": _rgb(rnd)},    # touching
           {"center": [10, 40, 0], "radius": 7, "color": _rgb(rnd)},                   # centred on z=0
           {"center": [54, 8, 6], "radius": 6, "color": _rgb(rnd)},                    # touching z=0
           {"center": [50, 40, -12], "radius": 8, "color": _rgb(rnd)}]                 # behind z=0
    return {"width": w, "height": h, "viewer": [w / 2, h / 2, rnd.uniform(80, 200)],
            "lights": [{"position": [rnd.uniform(-50, 110), rnd.uniform(-50, 100), 90]},
                       {"position": [w / 2, h / 2, 150]}],
            "spheres": sph}


def inside(seed: int) -> dict:
    """Viewer inside a sphere (inner surface), a light inside it, a light exactly on the
    surface of another."""
    rnd = random.Random(seed)
    w, h = 64, 48
    big = [w / 2, h / 2, 30]
    small = [w // 3, h // 3, 10]
    lon = [small[0], small[1], small[2] + 5]        # exactly on the small sphere's top
    return {"width": w, "height": h, "viewer": [w / 2 + rnd.randrange(-12, 13) / 4, h / 2, 45],
            "lights": [{"position": lon}, {"position": [big[0], big[1], big[2] + rnd.randrange(-20, 21) / 4]}],
            "spheres": [{"center": big, "radius": 40, "color": _rgb(rnd), "ks": 0.3, "n": 10},
                        {"center": small, "radius": 5, "color": _rgb(rnd), "ks": 0.7, "n": 40},
                        {"center": [2 * w // 3, h // 2, 12], "radius": 4, "color": _rgb(rnd)}]}


def grazing(seed: int) -> dict:
    """Lights on the horizon of spheres (N.L ~ 0 along a terminator), L + V = 0 (the light
    straight behind the sphere from the viewer) and high exponents."""
    rnd = random.Random(seed)
    w, h = 96, 72
    c = [w / 2, h / 2, 10]
    return {"width": w, "height": h, "viewer": [w / 2, h / 2, 300],
            "lights": [{"position": [c[0] + 2000, c[1] + rnd.uniform(-5, 5), c[2] + rnd.uniform(0, 1)]},
                       {"position": [c[0], c[1], 0.5]}],
            "spheres": [{"center": c, "radius": 15, "color": _rgb(rnd), "ks": 1.0,
                         "n": rnd.choice([1, 64, 1024, 4096])},
                        {"center": [10, 10, 4], "radius": 4, "color": _rgb(rnd), "ks": 2, "n": 4096}]}


def saturation(seed: int) -> dict:
    """ka + kd + ks far above 1: every channel must clamp at 255, never wrap."""
    rnd = random.Random(seed)
    w, h = 96, 72
    sph = [{"center": [rnd.uniform(8, 40), rnd.uniform(8, 28), rnd.uniform(0, 10)],
            "radius": rnd.uniform(4, 9), "color": [255, rnd.randrange(128, 256), 255],
            "ks": 2, "n": rnd.choice([1, 2, 8]), "ka": 2, "kd": 2} for _ in range(4)]
    return {"width": w, "height": h, "viewer": [w / 2, h / 2, 200], "background": [255, 255, 255],
            "lights": [{"position": [0, 0, 300]}, {"position": [w, h, 300]},
                       {"position": [w / 2, -100, 200]}, {"position": [w / 2, h / 2, 400]}],
            "spheres": sph}


KINDS = {f.__name__: f for f in (tangent, far_viewer, huge_spheres, wide_image, sub_pixel,
                                  contacts, inside, grazing, saturation)}

# The fixed set reported in docs/stability.md; fresh seeds are drawn by the property tests.
SUITE_SEEDS = (1, 2)
