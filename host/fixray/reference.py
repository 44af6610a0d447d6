"""The float64 reference: the rendering semantics of README.md, vectorised with numpy.

This is the zero-error anchor every device is scored against. It is written from the
semantics, not from the firmware: it uses the scene's own values (not the device's
quantised ones), real square roots and divisions, and N = (p - C) / R as specified.
"""

from __future__ import annotations

import numpy as np

from .scene import Scene

EPS = 1.0 / 256.0
ROWS_PER_CHUNK = 64


def _dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _unit(v):
    n = np.sqrt(_dot(v, v))
    with np.errstate(invalid="ignore", divide="ignore"):
        u = v / n[..., None]
    return np.where((n > 0)[..., None], u, 0.0)


def segment_blocked(scene: Scene, a: np.ndarray, b: np.ndarray, skip: np.ndarray | int | None):
    """For points a (N,3) to b (3,) or (N,3): is the open segment blocked by a sphere?

    A root t must lie in (eps/|b-a|, 1 - eps/|b-a|); sphere `skip` (per point) is ignored.
    """
    d = np.broadcast_to(b, a.shape) - a
    dd = _dot(d, d)
    length = np.sqrt(dd)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.where(length > 0, EPS / length, np.inf)
    blocked = np.zeros(a.shape[0], dtype=bool)
    for q, s in enumerate(scene.spheres):
        m = a - np.asarray(s.center)
        bh = _dot(d, m)
        c = _dot(m, m) - s.radius * s.radius
        disc = bh * bh - dd * c
        ok = (disc >= 0) & (dd > 0)
        sq = np.sqrt(np.where(ok, disc, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            t0 = (-bh - sq) / dd
            t1 = (-bh + sq) / dd
        hit = ok & (((t0 > e) & (t0 < 1 - e)) | ((t1 > e) & (t1 < 1 - e)))
        if skip is not None:
            hit &= np.asarray(skip) != q
        blocked |= hit
    return blocked


def visible(scene: Scene, d: np.ndarray):
    """Nearest hit along rays VP + t d, t in (0, 1]: (sphere index or -1, t, inner)."""
    vp = np.asarray(scene.viewer)
    a = _dot(d, d)
    best_t = np.full(a.shape, np.inf)
    best_k = np.full(a.shape, -1, dtype=np.int32)
    best_inner = np.zeros(a.shape, dtype=bool)
    for k, s in enumerate(scene.spheres):
        m = vp - np.asarray(s.center)
        bh = _dot(d, m)
        c = float(m @ m) - s.radius * s.radius
        disc = bh * bh - a * c
        hit = disc >= 0
        sq = np.sqrt(np.where(hit, disc, 0.0))
        # Where the roots lie against 0 and 1 is read from the quadratic's values there,
        # g(0) = c and g(1) = |P1 - C|^2 - R^2, and its vertex -bh/a, not from rounded
        # roots: a ray that ends exactly on a surface (t = 1, common with integer
        # scenes) or starts on one must not be lost to a square root's last bit.
        m1 = np.stack([d[:, 0] + m[0], d[:, 1] + m[1], d[:, 2] + m[2]], axis=-1)  # P1 - C
        g1 = _dot(m1, m1) - s.radius * s.radius
        vertex_le1 = a + bh >= 0
        outer = hit & (c > 0) & (bh < 0) & ((g1 <= 0) | vertex_le1)
        inner = hit & ~outer & ((c < 0) | (bh < 0)) & (g1 >= 0) & vertex_le1
        t = np.where(outer, (-bh - sq) / a, np.where(inner, (-bh + sq) / a, np.inf))
        t = np.where(outer | inner, np.clip(t, 0.0, 1.0), np.inf)
        better = t < best_t  # strict: ties keep the lower index
        best_t = np.where(better, t, best_t)
        best_k = np.where(better, k, best_k)
        best_inner = np.where(better, inner, best_inner)
    return best_k, best_t, best_inner


def _shade_spheres(scene: Scene, k, t, inner, d, details=None):
    """Channel values (N,3) in 0..255 units before rounding, for sphere hits.

    With a `details` dict, also records the deciding quantities: normal, and per light
    fctr, lit and hf (lists indexed by light)."""
    vp = np.asarray(scene.viewer)
    sph = scene.spheres
    centers = np.array([s.center for s in sph])[k]
    radius = np.array([s.radius for s in sph])[k]
    color = np.array([s.color for s in sph], dtype=float)[k]
    if "diffuse" not in scene.effects:
        return color
    ka = np.array([s.ka for s in sph])[k]
    kd = np.array([s.kd for s in sph])[k]
    ks = np.array([s.ks for s in sph])[k]
    nexp = np.array([s.n for s in sph], dtype=float)[k]
    p = vp + t[:, None] * d
    normal = (p - centers) / radius[:, None]
    normal = np.where(inner[:, None], -normal, normal)
    if details is not None:
        details.update(normal=normal, fctr=[], lit=[], hf=[])
    out = ka[:, None] * color
    shadows = "shadows" in scene.effects
    highlights = "highlights" in scene.effects
    view = _unit(vp - p) if highlights else None
    sd = scene.shadow_sphere_diffuse
    for lpos in scene.lights:
        lpos = np.asarray(lpos)
        lu = _unit(lpos - p)
        fctr = np.maximum(0.0, _dot(normal, lu))
        lit = np.ones(len(k), dtype=bool)
        if shadows:
            lit = ~segment_blocked(scene, p, lpos, k)
        w = np.where(lit, kd * fctr, sd * kd * fctr)
        out = out + w[:, None] * color
        hf = np.zeros(len(k))
        if highlights:
            h = _unit(lu + view)
            hn = np.maximum(0.0, _dot(h, normal))
            add = lit & (fctr > 0) & (ks > 0)
            hf = np.where(add, hn ** nexp, 0.0)
            out = out + (255.0 * ks * hf)[:, None]
        if details is not None:
            details["fctr"].append(_dot(normal, lu))
            details["lit"].append(lit)
            details["hf"].append(hf)
    return out


def _shade_background(scene: Scene, pts, details=None):
    bg = np.asarray(scene.background, dtype=float)
    if "shadows" not in scene.effects:
        if details is not None:
            details["bg_lit"] = np.full(len(pts), len(scene.lights))
        return np.broadcast_to(bg, (len(pts), 3)).copy()
    lit = np.zeros(len(pts))
    for lpos in scene.lights:
        lit += ~segment_blocked(scene, pts, np.asarray(lpos), None)
    if details is not None:
        details["bg_lit"] = lit.astype(int)
    f = scene.shadow_background
    w = f + (1 - f) * lit / len(scene.lights)
    return bg[None, :] * w[:, None]


def render_rows(scene: Scene, row0: int, rows: int) -> np.ndarray:
    """Rows row0.. of the image, (rows, width, 3) uint8: the float64 values rounded."""
    return quantize(render_rows_float(scene, row0, rows))


def quantize(img: np.ndarray) -> np.ndarray:
    """A float64 image (0..255 scale) to uint8, rounded half up as the devices round."""
    return np.clip(np.floor(img + 0.5), 0, 255).astype(np.uint8)


def render_rows_float(scene: Scene, row0: int, rows: int) -> np.ndarray:
    """Rows row0.. of the image, (rows, width, 3) float64 on the 0..255 scale, unrounded."""
    jj, ii = np.mgrid[row0:row0 + rows, 0:scene.width].astype(float)
    vp = np.asarray(scene.viewer)
    d = np.stack([ii - vp[0], jj - vp[1], np.full_like(ii, -vp[2])], axis=-1).reshape(-1, 3)
    k, t, inner = visible(scene, d)
    out = np.empty((len(d), 3))
    hit = k >= 0
    if hit.any():
        out[hit] = _shade_spheres(scene, k[hit], t[hit], inner[hit], d[hit])
    if (~hit).any():
        pts = np.stack([ii.reshape(-1), jj.reshape(-1), np.zeros(ii.size)], axis=-1)[~hit]
        out[~hit] = _shade_background(scene, pts)
    return out.reshape(rows, scene.width, 3)


def render(scene: Scene, progress=None, exact: bool = False) -> np.ndarray:
    """The whole image, (height, width, 3) uint8 (float64, unrounded, when `exact`), in
    row chunks to bound memory."""
    img = np.empty((scene.height, scene.width, 3), dtype=np.float64 if exact else np.uint8)
    rows = render_rows_float if exact else render_rows
    for r0 in range(0, scene.height, ROWS_PER_CHUNK):
        n = min(ROWS_PER_CHUNK, scene.height - r0)
        img[r0:r0 + n] = rows(scene, r0, n)
        if progress:
            progress(n)
    return img


def classify_rows(scene: Scene, row0: int, rows: int) -> dict:
    """The reference's decisions per pixel, flattened row-major: k, t, inner, and at sphere
    hits (index `hit`) normal, per-light fctr / lit / hf; at background pixels bg_lit."""
    jj, ii = np.mgrid[row0:row0 + rows, 0:scene.width].astype(float)
    vp = np.asarray(scene.viewer)
    d = np.stack([ii - vp[0], jj - vp[1], np.full_like(ii, -vp[2])], axis=-1).reshape(-1, 3)
    k, t, inner = visible(scene, d)
    hit = k >= 0
    out = {"k": k, "t": t, "inner": inner, "hit": hit}
    if hit.any() and "diffuse" in scene.effects:
        det = {}
        _shade_spheres(scene, k[hit], t[hit], inner[hit], d[hit], det)
        out.update(det)
    if (~hit).any():
        det = {}
        pts = np.stack([ii.reshape(-1), jj.reshape(-1), np.zeros(ii.size)], axis=-1)[~hit]
        _shade_background(scene, pts, det)
        out["bg_lit"] = det["bg_lit"]
    return out


class _CallableModule(type(np)):
    """`fixray.reference(scene)` is the API's reference image (api.reference), while
    `fixray.reference.render(...)` stays this module's: the name is both, since a
    submodule's import would otherwise replace a function of that name on the package."""

    def __call__(self, scene, progress=None):
        from .api import reference

        return reference(scene, progress=progress)


import sys as _sys  # noqa: E402

_sys.modules[__name__].__class__ = _CallableModule
