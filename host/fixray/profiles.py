"""What each number profile can represent, checked on the host before anything is sent.

The device announces its profile in HELLO (`fx64`, `fx32-F`, `f32`); every profile takes
the same wire encoding (coordinates Q.12, coefficients Q.16, docs/protocol.md). fx64 and
f32 hold every scene within the declared range. fx32 scales each sphere, with the rays,
by one power of two so that they fit F fraction bits (firmware/core/fr_num_fx32.h); a
sphere whose radius is then below 2 units of that scale would vanish or turn into a
square, so the host refuses it, naming the sphere and the smallest radius that works.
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


def fx32_shifts(scene, frac: int) -> list[int]:
    """Each sphere's scale shift, computed as fk_frame_init / fk_prep_sphere do."""
    one = 1 << COORD_FRAC
    vx, vy, vz = (_q(c) for c in scene.viewer)
    big = max(abs(vz), abs(vx), abs((scene.width - 1) * one - vx), abs(vy),
              abs((scene.height - 1) * one - vy))
    e_ray = _bits(big) + 1
    out = []
    for s in scene.spheres:
        b = max([_q(s.radius)] + [abs(v - _q(c)) for v, c in zip((vx, vy, vz), s.center)])
        e = max(_bits(b) + 1, frac, e_ray)
        out.append(e - frac)
    return out


def check_profile(scene, profile: str) -> None:
    """Raises SceneError for what `profile` cannot represent."""
    frac = fx32_frac(profile)
    if frac is None:
        return
    for i, (s, sh) in enumerate(zip(scene.spheres, fx32_shifts(scene, frac))):
        if _q(s.radius) < 2 << sh:
            need = (2 << sh) / (1 << COORD_FRAC)
            raise SceneError(f"spheres[{i}].radius",
                             f"{s.radius:g} is too small for {profile} at this scene's scale "
                             f"(needs at least {need:g}; a wider profile holds it)")
