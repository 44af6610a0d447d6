"""What each number profile can represent, checked on the host before anything is sent.

The device announces its profile in HELLO (`fx64`, `fx32-F`, `f32`); every profile takes
the same wire encoding (coordinates Q.12, coefficients Q.16, docs/protocol.md). fx64 and
f32 hold every scene within the declared range. fx32 carries its per-pixel visibility
quantities (products of the viewer offsets and the rays) in one frame-wide format,
Q.(12 - qs) world units squared, with qs chosen so that the scene's largest products fit
32 bits (firmware/core/fr_num_fx32.h, fk_frame_init). There a ray's a = |d|^2 is rounded
to one unit, which moves a sphere's silhouette by about R / (4 a) world units: a sphere
with 2 R (world units) above the smallest a (the viewer's height squared, in that format)
would be misplaced by more than 1/8 unit, so the host refuses it, naming the sphere. That
happens only with huge spheres seen from close by (qs is raised by their size while the
rays stay short); the bundled scenes are far inside the limit. The width F does not change
what fx32 can hold, only how finely.
"""

from __future__ import annotations

import math

from .errors import SceneError

COORD_FRAC = 12


def fx32_frac(profile: str) -> int | None:
    """F of an `fx32-F` profile name, else None."""
    if profile.startswith("fx32-") and profile[5:].isdigit():
        return int(profile[5:])
    return None


def _q(v: float) -> int:
    return int(math.floor(v * (1 << COORD_FRAC) + 0.5))


def _bits(x: int) -> int:
    return x.bit_length()


def fx32_frame_shift(scene) -> int:
    """qs of the scene, computed as fk_frame_init does."""
    one = 1 << COORD_FRAC
    vx, vy, vz = (_q(c) for c in scene.viewer)
    dx = max(abs(vx), abs((scene.width - 1) * one - vx))
    dy = max(abs(vy), abs((scene.height - 1) * one - vy))
    bd = _bits(max(dx, dy, abs(vz)))
    mb = 0
    for s in scene.spheres:
        mb = max([mb, _q(s.radius)] + [abs(v - _q(c)) for v, c in zip((vx, vy, vz), s.center)])
    bm = _bits(mb)
    return max(0, bm + bd - 38, 2 * bd - 38, 2 * bm - 38)


def check_profile(scene, profile: str) -> None:
    """Raises SceneError for what `profile` cannot represent."""
    frac = fx32_frac(profile)
    if frac is None:
        return
    qs = fx32_frame_shift(scene)
    vz = _q(scene.viewer[2])
    a_min = (vz * vz) >> (COORD_FRAC + qs)    # the shortest ray's |d|^2, frame units
    for i, s in enumerate(scene.spheres):
        if 2 * s.radius > a_min:
            raise SceneError(f"spheres[{i}].radius",
                             f"{s.radius:g} is too large for {profile} with the viewer this "
                             f"close (a radius up to {a_min / 2:g} at this distance; fx64 or "
                             f"f32 holds it)")
