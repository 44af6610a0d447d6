"""Per-quantity error bounds of the fx64 arithmetic (docs/numerics.md), measured.

The scene is first rounded to Q.12, so the reference and the core see the same numbers and
only the core's arithmetic differs. Over the hard-case generators and random scenes, at
every pixel both classify alike outside the band, the core's t, normal, N.L and
highlight factor stay within the stated bounds:

    |dt|      <= 2^-20
    e_p        = 2^-14 + |d| 2^-28                (the hit point: Q.16, and t in Q.30 times |d|)
    |dN|      <= e_p / R + 2^-26                  (per component)
    |d(N.L)|  <= e_p / R + e_p / |L - p| + 2^-25
    |d(hf)|   <= n (2 e_p / R + e_p / |L - p| + e_p / |V - p| + 2^-24) + 2^-20
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from fixray import ambiguity, hardcases, reference
from fixray.scene import parse_scene
from probe import probe
from test_properties import EXAMPLES, dense_scene, wide_scene


def quantise(spec: dict) -> dict:
    q = lambda v: round(v * 4096) / 4096  # noqa: E731  (Q.12, as the device holds it)
    s = dict(spec)
    s["viewer"] = [q(c) for c in spec["viewer"]]
    if "light" in s:
        s["light"] = [q(c) for c in s["light"]]
    if "lights" in s:
        s["lights"] = [{"position": [q(c) for c in l["position"]]} for l in s["lights"]]
    s["spheres"] = [dict(sp, center=[q(c) for c in sp["center"]], radius=q(sp["radius"]))
                    for sp in spec.get("spheres", [])]
    return s


def excess(spec: dict) -> dict:
    """Largest measured error over its bound, per quantity (<= 1 means within)."""
    sc = parse_scene(quantise(spec))
    dev, c = probe(sc), reference.classify_rows(sc, 0, sc.height)
    out = {"t": 0.0, "n": 0.0, "fctr": 0.0, "hf": 0.0, "checked": 0}
    if "diffuse" not in sc.effects:
        return out
    amb = ambiguity.band(sc).reshape(-1)
    idx = np.flatnonzero(c["hit"])
    ok = (dev["k"].reshape(-1)[idx] == c["k"][idx]) & ~amb[idx]
    out["checked"] = int(ok.sum())   # sphere pixels compared: a test can ask for some
    if not ok.any():
        return out
    k = c["k"][idx][ok]
    radius = np.array([s.radius for s in sc.spheres])[k]
    nexp = np.array([s.n for s in sc.spheres], dtype=float)[k]
    vp = np.asarray(sc.viewer)
    flat = idx[ok]
    t_ref = c["t"][flat]
    d = np.stack([flat % sc.width - vp[0], flat // sc.width - vp[1],
                  np.full(len(flat), -vp[2])], axis=-1)
    p = vp + t_ref[:, None] * d
    out["t"] = float(np.max(np.abs(dev["t"].reshape(-1)[flat] - t_ref)) / 2 ** -20)
    dn = np.abs(dev["normal"].reshape(-1, 3)[flat] - c["normal"][ok]).max(axis=1)
    e_p = 2 ** -14 + np.linalg.norm(d, axis=1) * 2 ** -28
    out["n"] = float(np.max(dn / (e_p / radius + 2 ** -26)))
    dist_v = np.linalg.norm(vp - p, axis=1)
    nl = len(sc.lights)
    for l, lpos in enumerate(sc.lights):
        dist_l = np.linalg.norm(np.asarray(lpos) - p, axis=1)
        # max(0, N.L) on both sides (the device reports N.L <= 0 unclamped, the
        # reference always): a term one side drops and the other keeps is an error too
        f_dev = np.clip(dev["fctr"].reshape(-1, nl)[flat, l], 0.0, 1.0)
        f_ref = np.clip(c["fctr"][l][ok], 0.0, 1.0)
        m = (f_dev > 0) | (f_ref > 0)
        if m.any():
            bound = e_p / radius + e_p / dist_l + 2 ** -25
            out["fctr"] = max(out["fctr"], float(np.max(np.abs(f_dev - f_ref)[m] / bound[m])))
        # a highlight on one side only is an error unless its gate is ambiguous, and the
        # band holds those pixels (N.L within its bound of 0): outside it, compare all
        h_dev = dev["hf"].reshape(-1, nl)[flat, l]
        h_ref = c["hf"][l][ok]
        m = (h_dev > 0) | (h_ref > 0)
        if m.any():
            bound = nexp * (2 * e_p / radius + e_p / dist_l + e_p / dist_v + 2 ** -24) + 2 ** -20
            out["hf"] = max(out["hf"], float(np.max(np.abs(h_dev - h_ref)[m] / bound[m])))
    return out


@pytest.mark.parametrize("kind", sorted(hardcases.KINDS))
def test_bounds_on_hard_cases(kind):
    for seed in range(1, 4):
        e = excess(hardcases.KINDS[kind](seed))
        assert e.pop("checked") > 0, f"{kind} seed {seed}: no pixel compared"
        assert max(e.values()) <= 1.0, (seed, e)


@settings(max_examples=max(10, EXAMPLES // 2), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(dense_scene())
def test_bounds_on_random_scenes(spec):
    e = excess(spec)
    e.pop("checked")
    assert max(e.values()) <= 1.0, e


@settings(max_examples=max(10, EXAMPLES // 3), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(wide_scene())
def test_bounds_on_wide_random_scenes(spec):
    e = excess(spec)
    e.pop("checked")
    assert max(e.values()) <= 1.0, e
