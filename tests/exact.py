"""Visibility and shadow decisions in exact arithmetic, written from README.md's semantics.

An independent check of the float64 reference (fixray.reference) and of the core: it
shares no code and no decision tree with either. Every coordinate is an integer multiple
of 2^-SCALE_BITS (the scene is rounded to Q.12 first, as the device holds it), so the
quadratics' coefficients are exact integers, and every comparison of a root
(-b + s sqrt(D)) / a against 0, 1, the eps window or another sphere's root is decided
exactly by `sign`, the sign of p + q sqrt(A) + r sqrt(B).

A sphere point's shadow segment starts at the hit point P0 + t d, whose t is irrational in
general; there t is rounded to 2^-ROOT_BITS (far below any profile's resolution), and the
segment is then decided exactly from that point.

`classify(scene, tol)` also says which pixels are *near* a decision: those whose decision
changes when every radius moves by tol or eps by tol (world units). A device is compared
only outside its near set, and the near set is small (the tests assert it).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

SCALE_BITS = 16          # coordinates on a grid of 2^-16 world units: Q.12 is exact on it
ONE = 1 << SCALE_BITS
ROOT_BITS = 64           # a hit point's t, rounded to 2^-64
EPS = Fraction(1, 256)   # README, "Rendering semantics" 4


def _sgn(x) -> int:
    return (x > 0) - (x < 0)


def _sign2(p, q, a) -> int:
    """sign(p + q sqrt(a)), a >= 0, exactly."""
    sp, sq = _sgn(p), _sgn(q) if a else 0
    if sp == 0 or sq == 0 or sp == sq:
        return sp or sq
    return sp * _sgn(p * p - q * q * a)     # opposite signs: the larger magnitude wins


def sign(p, q, a, r=0, b=0) -> int:
    """sign(p + q sqrt(a) + r sqrt(b)), a, b >= 0, exactly."""
    x = _sign2(p, q, a)                      # sign of X = p + q sqrt(a)
    y = _sgn(r) if b else 0                  # sign of r sqrt(b)
    if x == 0 or y == 0 or x == y:
        return x or y
    # opposite signs: sign(X) times sign(X^2 - r^2 b), X^2 = p^2 + q^2 a + 2 p q sqrt(a)
    return x * _sign2(p * p + q * q * a - r * r * b, 2 * p * q, a)


def _grid(v) -> int:
    """A scene value on the 2^-16 grid after rounding to Q.12 (what the device holds)."""
    return math.floor(Fraction(v) * 4096 + Fraction(1, 2)) << (SCALE_BITS - 12)


class _Sph:
    def __init__(self, s, dr):
        self.c = [_grid(v) for v in s.center]
        self.r = _grid(s.radius) + dr


def _quad(p0, d, sph):
    """(a, bh, D) of |p0 + t d - C|^2 = R^2 on the grid: roots (-bh +- sqrt(D)) / a."""
    m = [p0[i] - sph.c[i] for i in range(3)]
    a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    bh = d[0] * m[0] + d[1] * m[1] + d[2] * m[2]
    c = m[0] * m[0] + m[1] * m[1] + m[2] * m[2] - sph.r * sph.r
    return a, bh, bh * bh - a * c


def visible_ray(vp, d, spheres):
    """(k, inner, root) of the nearest hit for t in (0, 1], or (-1, False, None).

    Per sphere: the outer root t0 = (-bh - sqrt(D)) / a if 0 < t0 <= 1, else the inner
    root t1 if 0 < t1 <= 1. The nearest wins; an equal root keeps the lower index."""
    best = None
    for k, sph in enumerate(spheres):
        a, bh, disc = _quad(vp, d, sph)
        if disc < 0:
            continue
        for s, inner in ((-1, False), (1, True)):
            # 0 < (-bh + s sqrt(D)) / a <= 1  <=>  -bh + s sqrt(D) > 0  and  -bh - a + s sqrt(D) <= 0
            if sign(-bh, s, disc) > 0 and sign(-bh - a, s, disc) <= 0:
                break
        else:
            continue
        if best is None or sign(best[2] - bh, s, disc, -best[3], best[4]) < 0:
            best = (k, inner, bh, s, disc)
    if best is None:
        return -1, False, None
    return best[0], best[1], (best[2], best[3], best[4])


def segment_blocked(p, lpos, spheres, skip, eps):
    """Does some sphere but `skip` have a root t in (eps/|d|, 1 - eps/|d|), d = lpos - p?

    p and lpos are integer points on a grid of 2^-bits with eps in the same units."""
    d = [lpos[i] - p[i] for i in range(3)]
    for q, sph in enumerate(spheres):
        if q == skip:
            continue
        dd, bh, disc = _quad(p, d, sph)
        if disc < 0:
            continue
        for s in (-1, 1):
            # t > eps/|d|  <=>  -bh + s sqrt(D) - eps sqrt(dd) > 0
            # t < 1 - eps/|d|  <=>  -bh - dd + s sqrt(D) + eps sqrt(dd) < 0
            if sign(-bh, s, disc, -eps, dd) > 0 and sign(-bh - dd, s, disc, eps, dd) < 0:
                return True
    return False


def _hit_point(vp, d, root, extra):
    """P0 + t d with t = (-bh + s sqrt(D)) / a rounded to 2^-ROOT_BITS, on a grid of
    2^-(SCALE_BITS + extra) (extra >= ROOT_BITS keeps it exact given t)."""
    bh, s, disc = root
    a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    sc = 1 << ROOT_BITS
    sq = math.isqrt(disc * sc * sc)                        # floor(sqrt(D) 2^64)
    t = Fraction(-bh * sc + s * sq, a * sc)
    return [(vp[i] << extra) + round(t * (d[i] << extra)) for i in range(3)]


def _classify(scene, dr, deps):
    spheres = [_Sph(s, dr) for s in scene.spheres]
    lights = [[_grid(v) for v in lp] for lp in scene.lights]
    vp = [_grid(v) for v in scene.viewer]
    shadows = "shadows" in scene.effects
    eps_grid = int(EPS * ONE) + deps
    h, w, nl = scene.height, scene.width, len(lights)
    k = np.full((h, w), -1, np.int32)
    inner = np.zeros((h, w), bool)
    lit = np.ones((h, w, nl), bool)
    front = np.zeros((h, w, nl), bool)
    bg_lit = np.full((h, w), -1, np.int32)
    extra = ROOT_BITS
    big = [[(c << extra) for c in sph.c] for sph in spheres]
    for j in range(h):
        for i in range(w):
            d = [i * ONE - vp[0], j * ONE - vp[1], -vp[2]]
            kk, inn, root = visible_ray(vp, d, spheres)
            k[j, i], inner[j, i] = kk, inn
            if not shadows:
                continue
            if kk < 0:
                p = [i * ONE, j * ONE, 0]
                bg_lit[j, i] = sum(not segment_blocked(p, lp, spheres, None, eps_grid)
                                   for lp in lights)
            else:
                p = _hit_point(vp, d, root, extra)
                fine = [_Fine(sph, b, extra) for sph, b in zip(spheres, big)]
                c = big[kk]
                for l, lp in enumerate(lights):
                    lp2 = [v << extra for v in lp]
                    # N.L > 0, N = +-(p - C): only a light in front of p has a shadow to cast
                    nl_ = sum((p[m] - c[m]) * (lp2[m] - p[m]) for m in range(3))
                    front[j, i, l] = (-nl_ if inn else nl_) > 0
                    lit[j, i, l] = not segment_blocked(p, lp2, fine, kk, eps_grid << extra)
    return {"k": k, "inner": inner, "lit": lit, "front": front, "bg_lit": bg_lit}


class _Fine:
    """A sphere on the finer grid of a hit point (2^-(SCALE_BITS + extra))."""
    def __init__(self, sph, c, extra):
        self.c = c
        self.r = sph.r << extra


def classify(scene, tol: float = 2.0 ** -14, tol_eps: float = 2.0 ** -16) -> dict:
    """Exact decisions per pixel: k (-1 background), inner, lit[..., light] at sphere
    pixels (True elsewhere) and front[..., light] (N.L > 0 there), bg_lit at background
    pixels (-1 elsewhere); and `near`, the pixels whose decisions change when every radius
    moves by +-tol or eps by +-tol_eps (world units; a lit disk's edge set by eps moves
    fast with it, and the core's window is exact to far less)."""
    base = _classify(scene, 0, 0)
    if tol == 0:   # the decisions alone
        base["near"] = np.zeros(base["k"].shape, bool)
        return base
    t, te = max(1, round(tol * ONE)), max(1, round(tol_eps * ONE))
    near = np.zeros(base["k"].shape, bool)
    for dr, de in ((t, 0), (-t, 0), (0, te), (0, -te)):
        other = _classify(scene, dr, de)
        for key in ("k", "inner", "bg_lit"):
            near |= other[key] != base[key]
        near |= (other["lit"] != base["lit"]).any(axis=-1)
        near |= (other["front"] != base["front"]).any(axis=-1)
    base["near"] = near
    return base
