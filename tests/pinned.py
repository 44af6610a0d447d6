"""Scenes that pin one rule of README.md's semantics each, so that changing the rule
changes many pixels (not 3 inside a band).

Every value is a multiple of 1/4096 (Q.12), so the device, the float64 reference and the
exact check (tests/exact.py) all see the same scene. Used by test_end_to_end (the device
against the reference), test_stability (the core's decisions) and test_pinned (the exact
check, every profile).
"""

from __future__ import annotations

Q = 1 / 4096
EPS_Q = 16   # eps = 1/256 = 16/4096


def eps_light(depth_q: int) -> dict:
    """A light `depth_q`/4096 above the bottom of a small sphere (inside it for
    depth_q > 0) over a lit plane. A plane point's segment ends in the sphere; it is blocked
    unless it leaves the sphere within eps of the light (README 4: the window's far end), so
    the plane shows a lit disk whose radius is set by eps - depth: inside by less than eps,
    a disk; deeper than eps, none; outside, the whole plane is lit."""
    r, lz = 4, 20
    return {"width": 64, "height": 64, "viewer": [32, 32, 400], "background": [200, 180, 160],
            "light": [32, 32, lz],
            "spheres": [{"center": [32, 32, lz + r - depth_q * Q], "radius": r,
                         "color": [90, 160, 220]}]}


def neighbour_graze() -> dict:
    """A sphere point's segment to the light grazes a neighbour: B touches A on the side of
    a low light, so B's shadow falls across A's lit side and its edge is decided by
    segments that pass B at a hair."""
    return {"width": 64, "height": 48, "viewer": [32, 24, 120], "background": [60, 70, 80],
            "light": [-200, 34, 10], "shadow": {"background": 0.5, "sphere_diffuse": 0.25},
            "spheres": [{"center": [40, 24, 8], "radius": 8, "color": [200, 200, 200]},
                        {"center": [26, 24, 8], "radius": 6, "color": [200, 40, 40]}]}


def segment_tangent() -> dict:
    """Plane points whose segments to the light touch a sphere (discriminant exactly 0 at
    t = 1/2 for pixel (20, 16): d = (3, 4, 12) * 4, u = (4, -3, 0) perpendicular to it): a
    tangent segment is blocked (a root at t = 1/2 lies in the window)."""
    p, d, u = (20, 16, 0), (12, 16, 48), (8, -6, 0)
    c = [p[i] + d[i] / 2 + u[i] for i in range(3)]
    return {"width": 40, "height": 32, "viewer": [20, 16, 300], "background": [250, 250, 250],
            "light": [p[i] + d[i] for i in range(3)],
            "spheres": [{"center": c, "radius": 10, "color": [10, 200, 10]}]}


def segment_tangent_above() -> dict:
    """The same exact touch at t = 3/4 of pixel (20, 16)'s segment, by a sphere that rises
    above the light (u = (8, -24, 6), |u| = 26, perpendicular to d = (12, 16, 48)): the
    plane's row runs do not apply to it, so the segment test itself decides the touch."""
    p, d, u = (20, 16, 0), (12, 16, 48), (8, -24, 6)
    c = [p[i] + 3 * d[i] / 4 + u[i] for i in range(3)]
    return {"width": 40, "height": 32, "viewer": [-100, 60, 200], "background": [250, 250, 250],
            "light": [p[i] + d[i] for i in range(3)],
            "spheres": [{"center": c, "radius": 26, "color": [10, 200, 10]}]}


def nearest_tie() -> dict:
    """Coincident spheres of different colours: every hit is a tie and the lower index
    wins (README 1); and a small sphere inside a big one touching it at its top, seen
    straight down there, ties at one pixel. Flat, so a colour says which sphere won."""
    return {"width": 48, "height": 32, "viewer": [24, 16, 200], "effects": [], "light": [0, 0, 100],
            "spheres": [{"center": [12, 16, 5], "radius": 8, "color": [250, 0, 0]},
                        {"center": [12, 16, 5], "radius": 8, "color": [0, 250, 0]},
                        {"center": [36, 16, 5], "radius": 9, "color": [0, 0, 250]},
                        {"center": [36, 16, 5], "radius": 9, "color": [250, 250, 0]}]}


def inner_outer() -> dict:
    """The viewer inside a sphere sees only its inner surface (the normal reversed, so the
    light inside lights it; its own shell casts no shadow) and, in front of it, a small
    sphere's outer surface; a sphere behind the viewer is not seen (t <= 0) but shadows."""
    return {"width": 48, "height": 36, "viewer": [24, 18, 30], "background": [0, 0, 255],
            "lights": [{"position": [20, 14, 34]}, {"position": [30, 20, 300]}],
            "spheres": [{"center": [24, 18, 24], "radius": 20, "color": [200, 150, 100],
                         "ks": 0.5, "n": 8},
                        {"center": [30, 14, 12], "radius": 5, "color": [50, 200, 120],
                         "ks": 1, "n": 20},
                        {"center": [24, 18, 40], "radius": 3, "color": [255, 255, 255]}]}


def ray_ends() -> dict:
    """The t window's ends (README 1: 0 < t <= 1): spheres centred on the plane, whose rim
    pixels' rays end exactly on the front surface (t = 1, a hit); and the viewer exactly on
    a sphere's top (t = 0 is not a hit: it sees that sphere's inner surface, t1 > 0)."""
    return {"width": 48, "height": 36, "viewer": [24, 18, 40], "background": [30, 60, 90],
            "light": [0, 0, 200],
            "spheres": [{"center": [10, 18, 0], "radius": 5, "color": [240, 200, 40]},
                        {"center": [36, 18, 0], "radius": 8, "color": [40, 200, 240]}]}


def viewer_on_surface() -> dict:
    """The viewer exactly on a sphere's top: t0 = 0 is not a hit, so it sees the sphere's
    inner surface (t1), and a small sphere inside it."""
    return {"width": 40, "height": 30, "viewer": [20, 15, 24], "background": [90, 90, 90],
            "lights": [{"position": [20, 15, 12]}, {"position": [0, 0, 200]}],
            "spheres": [{"center": [20, 15, 12], "radius": 12, "color": [220, 120, 60]},
                        {"center": [14, 10, 8], "radius": 3, "color": [60, 220, 120]}]}


def background_count() -> dict:
    """Three lights and two blockers: the plane shows B * (f + (1 - f) lit / 3) for lit =
    1, 2 and 3 (README 4), f = 0.25, each level on many pixels."""
    return {"width": 64, "height": 48, "viewer": [32, 24, 300], "background": [240, 120, 60],
            "shadow": {"background": 0.25},
            "lights": [{"position": [0, 24, 40]}, {"position": [64, 24, 40]},
                       {"position": [32, -40, 40]}],
            "spheres": [{"center": [24, 24, 12], "radius": 6, "color": [100, 100, 100]},
                        {"center": [40, 30, 10], "radius": 5, "color": [100, 100, 100]}]}


def clamp_round() -> dict:
    """Channels that clamp (ka + kd + ks far above 1: 255, never wrapped) and channels at
    exactly k + 1/2 (README 6 rounds half up): ambient 0.5 of 51 on a sphere's dark side is
    25.5 -> 26, and the plane in shadow, 51 * 0.5, too."""
    return {"width": 48, "height": 36, "viewer": [24, 18, 200], "background": [51, 153, 255],
            "ambient": 0.5, "diffuse": 0.75, "light": [48, 0, 40],
            "shadow": {"background": 0.5},
            "spheres": [{"center": [14, 18, 8], "radius": 7, "color": [51, 255, 101]},
                        {"center": [34, 18, 8], "radius": 7, "color": [255, 200, 255],
                         "ka": 2, "kd": 2, "ks": 2, "n": 2}]}


SCENES = {
    "eps_light_inside_4": lambda: eps_light(4),
    "eps_light_inside_12": lambda: eps_light(12),
    "eps_light_deeper_20": lambda: eps_light(20),
    "eps_light_outside_4": lambda: eps_light(-4),
    "neighbour_graze": neighbour_graze,
    "segment_tangent": segment_tangent,
    "segment_tangent_above": segment_tangent_above,
    "nearest_tie": nearest_tie,
    "inner_outer": inner_outer,
    "ray_ends": ray_ends,
    "viewer_on_surface": viewer_on_surface,
    "background_count": background_count,
    "clamp_round": clamp_round,
}

# the ambiguity band's share of the scenes that sit on a boundary by design (elsewhere the
# stability set's 0.5%): the rim of a sphere centred on the plane, a viewer on a surface
BAND = {"ray_ends": 0.02, "viewer_on_surface": 1.01}


def cases() -> list:
    """(name, Scene) of every pinned scene, for matrix.run (the accuracy atlas)."""
    from fixray.scene import parse_scene
    return [(n, parse_scene(make(), n)) for n, make in SCENES.items()]
