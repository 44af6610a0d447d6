"""The ambiguity band: pixels whose classification a tiny perturbation of the scene flips.

A device stores the scene in its own number format (Q.12 coordinates in fx64), so its scene
differs from the JSON by up to half a unit of that format. Where the reference's deciding
quantity lies within that much of its threshold, either answer is right:

- a primary ray that passes within `tol` of tangency to a sphere, or whose end points
  (viewer, pixel) lie within `tol` of a sphere's surface;
- two spheres hit at depths (t*|d|) within `tol` of each other;
- a shadow segment within `tol` of tangency to a sphere inside the segment, or with a root
  within `tol` of either end of its eps window;
- a shiny sphere's hit where N.L lies within its first-order error bound of 0 (the
  highlight switches on at N.L > 0, so the terminator of a highlight is a threshold).

Identical spheres (same centre and radius) are exempt from each other's depth ties: they
are quantised identically, so the device decides between them exactly (the lower index
wins). A root's uncertainty along a segment grows as 1/cos of its angle to the surface.

`band(scene, tol)` returns a boolean (height, width) mask; docs/numerics.md derives the
tolerance of each profile. Outside the band the device must classify as the reference does.
"""

from __future__ import annotations

import numpy as np

from . import reference as R
from .profiles import fx32_key_error
from .scene import Scene


def _sphere_margins(a, d, m, radius, tol, eps=None, tol_end=None):
    """For rays origin+t*d, t in [0,1]: near-tangency or roots near window ends."""
    dd = R._dot(d, d)
    bh = R._dot(d, m)
    mm = R._dot(m, m)
    length = np.sqrt(dd)
    with np.errstate(divide="ignore", invalid="ignore"):
        tstar = -bh / dd
        dist = np.sqrt(np.maximum(mm - bh * bh / dd, 0.0))
    slack = np.where(length > 0, tol / np.maximum(length, 1e-300), np.inf)
    near = (np.abs(dist - radius) < tol) & (tstar > -slack) & (tstar < 1 + slack)
    disc = bh * bh - dd * (mm - radius * radius)
    sq = np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = [(-bh - sq) / dd, (-bh + sq) / dd]
        u = d / length[..., None]
    lo = 0.0 if eps is None else eps
    for t in roots:
        along = t * length
        # a surface moved by tol moves the root along the segment by tol / cos(angle
        # to the surface's normal there): grazing roots are the uncertain ones
        point = m + t[..., None] * d
        cos = np.abs(R._dot(point, u)) / radius
        end = tol if tol_end is None else tol_end
        with np.errstate(divide="ignore", invalid="ignore"):
            slack = np.minimum(tol / np.maximum(cos, 1e-9), 1e9)
            slack_end = np.minimum(end / np.maximum(cos, 1e-9), 1e9)
        near |= (disc >= 0) & ((np.abs(along - lo) < slack) |
                               (np.abs(length - along - lo) < slack_end))
    return near


def band_rows(scene: Scene, row0: int, rows: int, tol) -> np.ndarray:
    """`tol` is one tolerance for every decision, or a dict with 'primary' (visibility),
    'shadow' (segments) and 'delta' (shading) tolerances."""
    if not isinstance(tol, dict):
        tol = {"primary": tol, "shadow": tol, "delta": tol}
    tol_p, tol_s, tol_d = tol["primary"], tol["shadow"], tol["delta"]
    tol_e = tol.get("shadow_end", tol_s)
    jj, ii = np.mgrid[row0:row0 + rows, 0:scene.width].astype(float)
    vp = np.asarray(scene.viewer)
    d = np.stack([ii - vp[0], jj - vp[1], np.full_like(ii, -vp[2])], axis=-1).reshape(-1, 3)
    amb = np.zeros(len(d), dtype=bool)
    origin = np.broadcast_to(vp, d.shape)
    for s in scene.spheres:
        amb |= _sphere_margins(origin, d, origin - np.asarray(s.center), s.radius, tol_p)
    k, t, inner = R.visible(scene, d)
    n = len(scene.spheres)
    # twin[q][k]: sphere k is identical to sphere q (index n stands for "no sphere")
    keys = [(tuple(s.center), s.radius) for s in scene.spheres]
    twin = np.array([[keys[q] == keys[j] for j in range(n)] + [False] for q in range(n)],
                    dtype=bool).reshape(n, n + 1)
    kk = np.where(k >= 0, k, n)
    # depth ties: the nearest and second-nearest hits within tol of each other
    if len(scene.spheres) > 1:
        length = np.sqrt(R._dot(d, d))
        # a profile whose depth key is coarse (fx32: profiles.fx32_key_error) can place
        # each of the two hits off by its own key error as well
        keys = tol.get("key")
        hits, errs, own = [], [], np.zeros(len(d))
        for q, s in enumerate(scene.spheres):
            m = vp - np.asarray(s.center)
            bh = R._dot(d, m)
            c = float(m @ m) - s.radius ** 2
            dd = R._dot(d, d)
            disc = bh * bh - dd * c
            sq = np.sqrt(np.maximum(disc, 0))
            e = fx32_key_error(keys[q], length, sq / length) if keys else np.zeros(len(d))
            own = np.where(k == q, e, own)
            for tt in ((-bh - sq) / dd, (-bh + sq) / dd):
                ok = (disc >= 0) & (tt > 0) & (tt <= 1) & (k != q) & ~twin[q][kk]
                hits.append(np.where(ok, tt, np.inf))
                errs.append(e)
        hits, at = np.stack(hits), np.arange(len(d))
        nearest = np.argmin(hits, axis=0)
        other, other_e = hits[nearest, at], np.stack(errs)[nearest, at]
        with np.errstate(invalid="ignore"):
            amb |= (k >= 0) & np.isfinite(other) & \
                (np.abs(other - t) * length < 4 * tol_p + own + other_e)
    if "highlights" in scene.effects and (k >= 0).any():
        hit = k >= 0
        ks = np.array([s.ks for s in scene.spheres])[k[hit]]
        for lpos, fctr, dfctr in _light_terms(scene, k[hit], t[hit], inner[hit], d[hit], tol_d):
            sub = np.zeros(len(d), dtype=bool)
            sub[hit] = (ks > 0) & (np.abs(fctr) <= dfctr)
            amb |= sub
    if "shadows" in scene.effects:
        hit = k >= 0
        pts = np.stack([ii.reshape(-1), jj.reshape(-1), np.zeros(ii.size)], axis=-1)
        pts[hit] = vp + t[hit, None] * d[hit]
        # a profile whose segment direction is coarse (fx32's Q.F) moves the line by that
        # error times the distance to the sphere tested, and its hit points by a share of
        # their own sphere's radius (profiles.tolerance: shadow_dir, shadow_hit)
        dir_e, hit_e = tol.get("shadow_dir", 0.0), tol.get("shadow_hit", 0.0)
        r_hit = np.zeros(len(d))
        if hit.any():
            r_hit[hit] = np.array([s.radius for s in scene.spheres])[k[hit]]
        for lpos in scene.lights:
            seg = np.asarray(lpos) - pts
            for q, s in enumerate(scene.spheres):
                ts, te = tol_s, tol_e
                if dir_e or hit_e:
                    mq = pts - np.asarray(s.center)
                    extra = dir_e * np.sqrt(R._dot(mq, mq)) + hit_e * r_hit
                    ts, te = tol_s + extra, tol_e + extra
                near = _sphere_margins(pts, seg, pts - np.asarray(s.center), s.radius, ts,
                                       eps=R.EPS, tol_end=te)
                # a point on sphere q's twin is on q too, up to the hit point's own rounding
                twin_q = twin[q][kk]
                if twin_q.any():
                    near_t = _sphere_margins(pts, seg, pts - np.asarray(s.center), s.radius,
                                             tol.get("twin", tol_s), eps=R.EPS, tol_end=tol_e)
                    near = np.where(twin_q, near_t, near)
                amb |= near & (k != q)
    return amb.reshape(rows, scene.width)


def band(scene: Scene, tol=None) -> np.ndarray:
    """The band on the fx64 profile (tolerances from fx64_tolerance) unless `tol` is given."""
    if tol is None:
        tol = fx64_tolerance(scene)
    out = np.zeros((scene.height, scene.width), dtype=bool)
    for r0 in range(0, scene.height, R.ROWS_PER_CHUNK):
        n = min(R.ROWS_PER_CHUNK, scene.height - r0)
        out[r0:r0 + n] = band_rows(scene, r0, n, tol)
    return out



def _light_terms(scene: Scene, kh, th, inner, dh, delta):
    """Per light: (position, N.L, first-order bound on N.L's error) at sphere hits."""
    vp = np.asarray(scene.viewer)
    sph = scene.spheres
    c = np.array([s.center for s in sph])[kh]
    r = np.array([s.radius for s in sph])[kh]
    p = vp + th[:, None] * dh
    normal = (p - c) / r[:, None]
    normal = np.where(inner[:, None], -normal, normal)
    cos = np.abs(R._dot(normal, R._unit(dh)))
    with np.errstate(divide="ignore"):
        dp = np.minimum(3 * delta / cos, 2 * r)
    dn = np.minimum((dp + 2 * delta) / r, 2.0)
    for lpos in scene.lights:
        lv = np.asarray(lpos) - p
        dl = np.minimum((dp + delta) / np.maximum(np.sqrt(R._dot(lv, lv)), delta), 2.0)
        yield lpos, R._dot(normal, R._unit(lv)), dn + dl


def shading_bound_rows(scene: Scene, row0: int, rows: int, delta: float,
                       angle: float = 0.0) -> np.ndarray:
    """First-order bound, in channel levels, on how far a pixel's shade can move when every
    scene coordinate moves by up to `delta` (the device's input quantisation).

    The hit point slides along the ray by up to 3*delta/cos(theta) (theta between ray and
    normal), which tilts the normal by (|dp| + 2*delta)/R and the light and view directions
    by (|dp| + delta)/distance; diffuse terms move by kd*colour*dfctr and the highlight by
    255*ks*n*x^(n-1)*dx. Background pixels have no continuous error (their shade is a
    table), so their bound is 0. `angle` is the profile's own error in each unit vector
    (N, L, V: fx32-F's Q.F components), added to their tilts. docs/numerics.md states the
    bound; tests assert it.
    """
    jj, ii = np.mgrid[row0:row0 + rows, 0:scene.width].astype(float)
    vp = np.asarray(scene.viewer)
    d = np.stack([ii - vp[0], jj - vp[1], np.full_like(ii, -vp[2])], axis=-1).reshape(-1, 3)
    k, t, inner = R.visible(scene, d)
    out = np.zeros(len(d))
    hit = k >= 0
    if not hit.any() or "diffuse" not in scene.effects:
        return out.reshape(rows, scene.width)
    sph = scene.spheres
    kh, dh = k[hit], d[hit]
    c = np.array([s.center for s in sph])[kh]
    r = np.array([s.radius for s in sph])[kh]
    col = np.array([s.color for s in sph], dtype=float)[kh].max(axis=1)
    kd = np.array([s.kd for s in sph])[kh]
    ks = np.array([s.ks for s in sph])[kh]
    nexp = np.array([s.n for s in sph], dtype=float)[kh]
    p = vp + t[hit, None] * dh
    normal = (p - c) / r[:, None]
    cos = np.abs(R._dot(normal, R._unit(dh)))
    with np.errstate(divide="ignore"):
        dp = np.minimum(3 * delta / cos, 2 * r)
        dn = np.minimum((dp + 2 * delta) / r + angle, 2.0)
    view = R._unit(vp - p)
    dv = (dp + delta) / np.maximum(np.sqrt(R._dot(vp - p, vp - p)), delta) + angle
    bound = np.zeros(len(kh))
    for lpos in scene.lights:
        lv = np.asarray(lpos) - p
        lu = R._unit(lv)
        dl = np.minimum((dp + delta) / np.maximum(np.sqrt(R._dot(lv, lv)), delta) + angle, 2.0)
        dfctr = dn + dl
        bound += kd * col * dfctr
        if "highlights" in scene.effects:
            h = lu + view
            hl = np.sqrt(R._dot(h, h))
            hu = R._unit(h)
            x = np.maximum(0.0, R._dot(hu, np.where(inner[hit, None], -normal, normal)))
            with np.errstate(divide="ignore", invalid="ignore"):
                dh_ = np.where(hl > 0, (dl + dv) / hl, 2.0)
            dx = np.minimum(dn + dh_, 2.0)
            top = np.minimum(1.0, x + dx)
            bound += 255 * ks * np.minimum(nexp * top ** (nexp - 1) * dx, 1.0)
    out[hit] = bound
    return out.reshape(rows, scene.width)


def shading_bound(scene: Scene, delta: float, angle: float = 0.0) -> np.ndarray:
    out = np.zeros((scene.height, scene.width))
    for r0 in range(0, scene.height, R.ROWS_PER_CHUNK):
        n = min(R.ROWS_PER_CHUNK, scene.height - r0)
        out[r0:r0 + n] = shading_bound_rows(scene, r0, n, delta, angle)
    return out




def quantisation_error(points, radii, frac_bits: int) -> tuple[float, float]:
    """Largest move of a point and of a radius when rounded to Q.frac_bits: 0 for values
    the profile represents exactly."""
    one = float(1 << frac_bits)

    def err(v):
        return abs(v - round(v * one) / one)

    point = max((sum(err(c) ** 2 for c in p) ** 0.5 for p in points), default=0.0)
    radius = max((err(r) for r in radii), default=0.0)
    return point, radius


FX64_COORD_FRAC = 12
# Error of the fx64 arithmetic in the decisions that are not exact (shadow roots from Q.16
# hit points, rounded square roots, unit vectors), in world units: above the measured
# worst case (tests/test_stability.py), far below the semantics' eps of 1/256.
FX64_ARITH = 2.0 ** -14
# Visibility is exact integer arithmetic on the rounded scene; only the reference's own
# float64 error remains.
REF_ARITH = 1e-9


def fx64_tolerance(scene: Scene) -> dict:
    """Tolerances of the fx64 profile for this scene, per kind of decision.

    primary: a ray line moves by the viewer's and a centre's rounding, a surface by the
    radius's, times two for margin. shadow: the same with the lights' and the hit point's
    rounding, plus the arithmetic's error. delta: the largest move of a point (shading)."""
    spheres = scene.spheres
    pv, rv = quantisation_error([scene.viewer, *(s.center for s in spheres)],
                                [s.radius for s in spheres], FX64_COORD_FRAC)
    pl, _ = quantisation_error(scene.lights, [], FX64_COORD_FRAC)
    primary = 2 * (2 * pv + rv) + REF_ARITH
    shadow = 2 * (2 * max(pv, pl) + rv) + FX64_ARITH
    # a root at the light's end of a segment moves only with the light and the spheres
    # (the light is exact on the device; the hit point's rounding is at the other end)
    shadow_end = 2 * (2 * max(pv, pl) + rv) + REF_ARITH
    return {"primary": primary, "shadow": shadow, "shadow_end": shadow_end,
            "twin": FX64_ARITH, "delta": max(pv, pl) + FX64_ARITH}
