"""What each number profile can represent and what it guarantees, checked on the host
before anything is sent.

The device announces its profile in HELLO (`fx64`, `fx32-F`, `f32`); every profile takes
the same wire encoding (coordinates Q.12, coefficients Q.16, docs/protocol.md). Each
profile states a bound (`stated_bound`: the PSNR and the share of pixels off by more
than 2 it holds on every scene it accepts) and the limits under which its formats hold
that bound (`refusals`); a scene outside them is refused by name, with the reason and the
profiles that would hold it. docs/numerics.md ("Bounds and limits per profile") derives
every figure here from the profile's formats:

- fx64: visibility is exact on the Q.12 scene; it holds every scene of the declared range.
- fx32-F carries the per-pixel visibility quantities in one frame-wide format, Q.(12 - qs)
  world units squared (firmware/core/fr_num_fx32.h, fk_frame_init). A ray's a = |d|^2 is
  rounded to one unit of it (a huge sphere seen from close by is misplaced), and w = m x d
  is rounded and drifts along a row, so a silhouette is placed only to
  ((sqrt 3 + width) u/2)/|d| + R u/(4 |d|^2) world units, u = 2^(qs - 12): a wide image
  raises qs until that exceeds 1/64 pixel. Its shadow directions are Q.F, so a light just
  outside a sphere's surface, whose shadow cone opens to a half-plane, moves that cone's
  edge by (R + h)/sqrt(2Rh + h^2) times the ordinary shadow-edge error, and a light just
  inside one is on the eps window's far end, which it places only to fx32_root_error. Its keys
  order two hits only to R 2^-F of depth, so near-coincident spheres are refused.
- f32 forms D = b'^2 - a c in single precision: the silhouette moves by 7 2^-25 |m|^2 / R
  world units at worst, sqrt(7/3) 2^-25 |m|^2 / R typically (|m| the viewer's distance
  from the centre), so a far viewer is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import SceneError

COORD_FRAC = 12
PROFILES = ("fx64", "fx32-8", "fx32-10", "fx32-12", "fx32-14", "f32")
# how finely a silhouette must be placed, in pixels, for a profile to hold a scene (a pixel
# centre flips only if it lies that close to the true silhouette): a stated choice, four
# times the largest error of the bundled scenes (docs/numerics.md)
SILHOUETTE_PX = 1.0 / 64
# fx32: the most a light close to a sphere may magnify that sphere's shadow-edge error
# over a distant light's (the cone's half-angle; docs/numerics.md)
MAGNIFY_MAX = 2.0
EPS = 1.0 / 256   # the semantics' shadow window


@dataclass(frozen=True)
class Bound:
    """On every scene the profile accepts: PSNR >= min_psnr_db and at most max_over2_pct %
    of pixels off by more than 2 (None: not bounded, the shading quantum exceeds 2)."""
    profile: str
    min_psnr_db: float
    max_over2_pct: float | None
    quantum: float   # worst shading error outside the band, channel levels


def fx32_frac(profile: str) -> int | None:
    """F of an `fx32-F` profile name, else None."""
    if profile.startswith("fx32-") and profile[5:].isdigit():
        return int(profile[5:])
    return None


def stated_bound(profile: str) -> Bound:
    """The bound docs/numerics.md derives for `profile`. The shading quantum is the output
    rounding (1 level) plus, for fx32-F, four units of kd·lights at N·L's error from two
    Q.F unit vectors (sqrt 3 · 2^-F); PSNR of a uniform error of that size, capped at the
    suite's 45 dB (the band's pixels come on top); off by > 2 bounded where it is <= 2."""
    frac = fx32_frac(profile)
    if frac is None:
        return Bound(profile, 45.0, 0.1, 1.0)
    q = 1.0 + 4 * 255 * math.sqrt(3) * 2.0 ** -frac
    psnr = min(45.0, math.floor(20 * math.log10(255 / q) * 10) / 10)
    return Bound(profile, psnr, 0.1 if q <= 2 else None, q)


def unit_vector_error(profile: str) -> float:
    """How far the profile's own unit vectors (N, L, V) can be off, beyond what the scene's
    rounding moves: fx32-F rounds each component to Q.F, sqrt 3 2^-(F+1) in all; fx64's and
    f32's (2^-26, 2^-22) are far inside the shading bound's delta."""
    frac = fx32_frac(profile)
    return 0.0 if frac is None else math.sqrt(3) * 2.0 ** -(frac + 1)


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
    return max(0, bm + bd - 40, 2 * bd - 40, 2 * bm - 40)


def _to_pixels(scene, s) -> float:
    """A sideways move at the sphere, seen on the image plane (similar triangles along z)."""
    vz = scene.viewer[2]
    return vz / max(vz - s.center[2], s.radius)


def fx32_silhouette(scene, s) -> float:
    """How far fx32's frame format can move sphere s's silhouette, in pixels."""
    u = 2.0 ** (fx32_frame_shift(scene) - COORD_FRAC)
    vz = scene.viewer[2]
    world = (math.sqrt(3) + scene.width) * u / 2 / vz + s.radius * u / (4 * vz * vz)
    return world * _to_pixels(scene, s)


def f32_silhouette(scene, s, worst: bool = False) -> float:
    """How far single precision moves sphere s's silhouette, in pixels: D = b'^2 - a c
    takes seven roundings of at most 2^-24 of a |m|^2 each, and the distance from the
    centre moves by D's error over 2 a R. Independent roundings of zero mean add as their
    root sum of squares: sqrt(7/3) 2^-24 (rms) rather than 7 2^-24 (worst)."""
    mm = sum((v - c) ** 2 for v, c in zip(scene.viewer, s.center))
    k = 7.0 if worst else math.sqrt(7 / 3)
    return k * 2.0 ** -25 * mm / s.radius * _to_pixels(scene, s)


def _rsr_away(x: int, s: int) -> int:
    """fr_rsr32_away / fr_mul32_rsr_away: x / 2^s to nearest, halves away from zero."""
    if s <= 0:
        return x << -s
    m = ((abs(x) >> (s - 1)) + 1) >> 1
    return m if x >= 0 else -m


def fx32_key_terms(scene, frac: int) -> list[tuple[float, float, float]]:
    """Per sphere, what fx32-F's depth key (fk_classify's root numerator, -b' -/+ sqrt D)
    can be off by, as (u, k, b): sqrt(D) is formed from |w| and a R^2 reduced by 2^s2
    (frame units) with an error of at most k reduced units^2 (the components' rounding,
    the row's drift, fr_sqrt_p15's unit), and b' is off by at most b frame units; u is
    2^s2 frame units in world^2. fk_prep_sphere's reductions, step by step (see
    fx32_key_error for the depth; docs/numerics.md, "fx32's depth key")."""
    rw = frac + 1
    one = 1 << COORD_FRAC
    q = fx32_frame_shift(scene)
    sq = COORD_FRAC + q
    vx, vy, vz = (_q(c) for c in scene.viewer)
    dx = max(abs(vx), abs((scene.width - 1) * one - vx))
    dy = max(abs(vy), abs((scene.height - 1) * one - vy))
    amax = sum(_rsr_away(v * v, sq) for v in (dx, dy, abs(vz)))
    ba = _bits(amax)
    xa = ba - rw if ba > rw else 0
    dr = (scene.width + 1) // 2 + 1 if q else 0
    out = []
    for sp in scene.spheres:
        r = _q(sp.radius)
        br2 = _bits(_rsr_away(r * r, sq))
        t = ba + br2 - 2 * rw
        s2 = (t + 1) // 2 if t > 0 else 0
        t = br2 + xa - 16
        if t > 2 * s2:
            s2 = (t + 1) // 2
        r2s = _rsr_away(r * r, sq + 2 * s2 - xa)
        rmax = (((1 << ba) - 1) >> xa) * r2s
        sr = math.isqrt(rmax) + 1          # >= |w| >> s2 on a hit: |w|^2 <= a R^2
        # |w|^2: w.y and w.z off by the row's drift (dr frame units) and their rounding
        # to nearest, w.x by its rounding; sum 2 |w_i| e_i + e_i^2 <= 2 |w| |e| + |e|^2
        e = math.sqrt(2 * (dr * 2.0 ** -s2 + 0.5) ** 2 + 0.25)
        # a R^2: a >> xa truncated and drifted (times r2s), r2s rounded (times a >> xa)
        k = 2 * sr * e + e * e + (dr * 2.0 ** -xa + 1) * r2s + (1 << (rw - 1))
        b = 1.5 + dr / 2
        out.append((2.0 ** (s2 + q - COORD_FRAC), k, b * 2.0 ** (q - COORD_FRAC)))
    return out


def fx32_key_error(terms, length, half_chord):
    """How far, in world units along the ray, fx32's key can place a hit of the sphere
    whose fx32_key_terms are `terms`, on rays of `length` (|d|) that cross it along a
    chord of half-length `half_chord` (arrays). sqrt(D + e) - sqrt(D) is at most
    min(e / (2 sqrt D), sqrt e); fr_sqrt_p15 adds a unit and 2^-13 of the root; the key
    is over a = |d|^2, so a key error of x world^2 is x / |d| of depth."""
    import numpy as np

    u, k, b = terms
    root = half_chord * length / u          # sqrt(D) in reduced units
    with np.errstate(divide="ignore", invalid="ignore"):
        grow = np.where(root > 0, np.minimum(k / (2 * root), math.sqrt(k)), math.sqrt(k))
    return ((1 + grow) * u + b) / length + 2.0 ** -13 * half_chord


def fx32_key_resolution(frac: int, radius: float) -> float:
    """The depth (world units along a ray) to which fx32-F orders two hits: each key's
    sqrt(D) keeps F + 1 bits, R 2^-(F+1) of depth, and two keys are compared."""
    return radius * 2.0 ** -frac


def tolerance(scene, profile: str) -> dict:
    """The ambiguity band's tolerances (ambiguity.band) for `profile`: fx64's (the scene's
    rounding to Q.12) plus, on visibility, how far the profile's own formats move a
    silhouette, in world units at the sphere, and on shadows how far they move a
    segment's line and roots (fx32: fx32_segment_error's per-distance terms too)."""
    from .ambiguity import fx64_tolerance

    tol = dict(fx64_tolerance(scene))
    if fx32_frac(profile) is not None:
        extra = max((fx32_silhouette(scene, s) / _to_pixels(scene, s) for s in scene.spheres),
                    default=0.0)
        # the segment test reduces m = a - C and R to 14 bits: a root to max(|m|, R) 2^-14,
        # |m| at most a sphere's reach to the farthest other sphere or image corner
        reach = max((_reach(scene, s) for s in scene.spheres), default=0.0)
        r_max = max((s.radius for s in scene.spheres), default=0.0)
        for k in ("shadow", "shadow_end"):
            # plus the segment's length to 2^-15 (over a sphere's radius beyond |m|) and
            # the hit point's rounding to Q.12 coordinates
            tol[k] += reach * 2.0 ** -14 + r_max * 2.0 ** -15 + math.sqrt(3) * 2.0 ** -13
        tol.update(fx32_segment_error(fx32_frac(profile)))
        tol["key"] = fx32_key_terms(scene, fx32_frac(profile))
    elif profile == "f32":
        extra = max((f32_silhouette(scene, s, worst=True) / _to_pixels(scene, s)
                     for s in scene.spheres), default=0.0)
        # a hit point p = VP + t d is rounded to a few 2^-24 of the scene's extent, and a
        # segment's root moves by that over the cosine: a coincident twin's root at t = 0
        # can land in the eps window (acne; fx64 and fx32 exempt twins, f32 does not)
        extent = max(abs(c) for p in [scene.viewer, *scene.lights,
                                       *(s.center for s in scene.spheres)] for c in p)
        arith = 4 * 2.0 ** -24 * (extent + max((s.radius for s in scene.spheres), default=0))
        for k in ("shadow", "shadow_end", "twin"):
            tol[k] = tol.get(k, tol["shadow"]) + arith
    else:
        extra = 0.0
    tol["primary"] += extra
    return tol


def _reach(scene, s) -> float:
    """The farthest a shadow segment's origin lies from sphere s's centre: another sphere's
    far side or an image corner on the plane."""
    corners = [(x, y, 0.0) for x in (0, scene.width - 1) for y in (0, scene.height - 1)]
    return max([math.dist(s.center, o.center) + o.radius for o in scene.spheres] +
               [math.dist(s.center, c) for c in corners])


def fx32_segment_error(frac: int) -> dict:
    """How far fx32-F can move a shadow segment's line at a sphere, per unit of the
    distance |m| from the segment's origin to the sphere's centre (shadow_dir: the
    direction u in Q.F, each component to 2^-(F+1), rsqrt to 2^-14, the length to 2^-15),
    and per unit of the radius of the sphere the origin lies on (shadow_hit: the hit
    point p = C + R N with N in Q.F, to R 2^-F, fr_num.h). The tangency and the roots are
    placed no better than that; ambiguity.band widens the segment's tolerance by it."""
    return {"shadow_dir": math.sqrt(3) * 2.0 ** -(frac + 1) + 2.0 ** -14 + 2.0 ** -15,
            "shadow_hit": 2.0 ** -frac}


def fx32_root_error(frac: int, scene, s) -> float:
    """How far fx32-F can move a shadow segment's root on sphere s along the segment, in
    world units: b = u.m with u in Q.F (each component to 2^-(F+1)) over |m| up to the
    sphere's reach, m and R reduced to 14 bits, and the segment's length to 2^-15."""
    reach = _reach(scene, s)
    return reach * (math.sqrt(3) * 2.0 ** -(frac + 1) + 2.0 ** -14) + \
        (reach + s.radius) * 2.0 ** -15


def _light_magnification(r: float, h: float) -> float:
    """Shadow-edge magnification of a light h outside a sphere of radius r: 1/cos of the
    shadow cone's half-angle, asin(r/(r + h))."""
    return (r + h) / math.sqrt(2 * r * h + h * h)


def _misplaced(scene, silhouette):
    """(index, pixels) of the first sphere whose silhouette error exceeds SILHOUETTE_PX,
    or (None, 0)."""
    for i, s in enumerate(scene.spheres):
        px = silhouette(scene, s)
        if px > SILHOUETTE_PX:
            return i, px
    return None, 0.0


def refusals(scene, profile: str) -> list[tuple[str, str]]:
    """(field, reason) for each limit of `profile` the scene exceeds; [] if it holds it."""
    out = []
    frac = fx32_frac(profile)
    if profile == "f32":
        if "shadows" in scene.effects:
            for i, s in enumerate(scene.spheres):
                twin = next((k for k in range(i) if (scene.spheres[k].center, scene.spheres[k].radius)
                             == (s.center, s.radius)), None)
                e = f32_silhouette(scene, s) / _to_pixels(scene, s)   # the hit's depth error
                # the acne's squared error grows as (e/eps)^3 (docs/numerics.md, "f32, a
                # coincident twin seen from afar", says what moved the limit)
                if twin is not None and e > EPS / 8:
                    out.append((f"spheres[{i}]", f"coincides with spheres[{twin}], and seen from "
                                f"{math.dist(scene.viewer, s.center):g} units f32 places a hit on "
                                f"it only to {e:.3g} units: the twin's shadow root at the "
                                f"segment's start then lands in the 1/256 window (acne) wherever "
                                f"N.L < {min(1.0, e / EPS):.2g} (it holds {EPS / 8:g} units, "
                                f"N.L < 1/8; fx64 and fx32 exempt identical twins)"))
                    return out
        i, px = _misplaced(scene, f32_silhouette)
        if i is not None:
            out.append((f"spheres[{i}]", f"seen from "
                        f"{math.dist(scene.viewer, scene.spheres[i].center):g} units, f32's "
                        f"24-bit significand places its silhouette only to {px:.3g} pixels "
                        f"(it must hold 1/64)"))
        return out
    if frac is None:
        return out
    qs = fx32_frame_shift(scene)
    vz = _q(scene.viewer[2])
    a_min = (vz * vz) >> (COORD_FRAC + qs)    # the shortest ray's |d|^2, frame units
    for i, s in enumerate(scene.spheres):
        if 2 * s.radius > a_min:
            out.append((f"spheres[{i}].radius",
                        f"{s.radius:g} is too large for {profile} with the viewer this "
                        f"close (a radius up to {a_min / 2:g} at this distance)"))
            return out
    i, px = _misplaced(scene, fx32_silhouette)
    if i is not None:
        out.append(("viewer", f"{profile}'s frame format (units of 2^{qs - COORD_FRAC} "
                    f"world units squared for this {scene.width}-pixel-wide view from "
                    f"z = {scene.viewer[2]:g}) places spheres[{i}]'s silhouette only to "
                    f"{px:.3g} pixels (it must hold 1/64)"))
    for i, s in enumerate(scene.spheres):
        for k in range(i):
            o = scene.spheres[k]
            gap = math.dist(s.center, o.center) + abs(s.radius - o.radius)
            res = fx32_key_resolution(frac, max(s.radius, o.radius))
            if 0 < gap < res:
                out.append((f"spheres[{i}]", f"within {gap:.3g} units of spheres[{k}] "
                            f"(centres and radii): {profile} orders two hits only to "
                            f"{res:.3g} units of depth, so it cannot tell which is in front"))
                return out
    for j, lp in enumerate(scene.lights):
        for i, s in enumerate(scene.spheres):
            h = math.dist(lp, s.center) - s.radius
            if abs(h) <= EPS:
                out.append((f"lights[{j}].position",
                            f"lies on spheres[{i}]'s surface ({abs(h):.3g} units from it): "
                            f"{profile}'s Q.{frac} shadow directions cannot place that "
                            f"sphere's shadow edge, which opens to a half-plane there (it "
                            f"holds a light inside a sphere, or at least "
                            f"{0.155 * s.radius:.3g} units outside it)"))
                return out
            e = fx32_root_error(frac, scene, s)
            if h < 0 and -h < EPS + e:
                out.append((f"lights[{j}].position",
                            f"lies {-h:.3g} units inside spheres[{i}]'s surface: {profile} "
                            f"places a shadow segment's root there only to {e:.3g} units "
                            f"(Q.{frac} directions over {_reach(scene, s):.3g} units), so it "
                            f"cannot tell whether the segment leaves the sphere within the "
                            f"1/256 window before the light (it holds a light at least "
                            f"{EPS + e:.3g} units inside it, or {0.155 * s.radius:.3g} outside)"))
                return out
            if h > 0 and _light_magnification(s.radius, h) > MAGNIFY_MAX:
                out.append((f"lights[{j}].position",
                            f"{h:.3g} units outside spheres[{i}]'s surface: {profile}'s Q.{frac} "
                            f"shadow directions move that sphere's shadow edges "
                            f"{_light_magnification(s.radius, h):.3g} times more than a "
                            f"distant light's (it holds at most {MAGNIFY_MAX:g}: a light inside "
                            f"a sphere, or at least {0.155 * s.radius:.3g} units outside it)"))
                return out
    return out


def holders(scene) -> list[str]:
    """The profiles that hold the scene."""
    return [p for p in PROFILES if not refusals(scene, p)]


def check_profile(scene, profile: str) -> None:
    """Raises SceneError for what `profile` cannot hold, naming the profiles that would."""
    bad = refusals(scene, profile)
    if bad:
        field, why = bad[0]
        ok = [p for p in holders(scene) if p != profile]
        raise SceneError(field, why + (f"; {' or '.join(ok)} holds it" if ok else
                                       "; no profile holds it"))


def sim_device(profile: str) -> str:
    """The host build of `profile` (Makefile SIM_FLAGS_*)."""
    return "sim" if profile == "fx64" else f"sim:{profile}"
