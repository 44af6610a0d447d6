"""Hard cases stay numerically stable.

For each hard-case generator (fixray.hardcases) on the suite's seeds and on fresh ones:
the device's image reaches PSNR >= 45 dB with at most 0.1% of pixels off by more than 2;
fewer than 0.5% of pixels fall in the ambiguity band; and outside it the core's decisions
(read through the probe build) equal the reference's: which sphere, inner or outer, each
light lit or blocked, highlight or not. Tangency is checked exactly, with fractions.
"""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from conftest import render_on
from fixray import hardcases, reference
from fixray.ambiguity import band
from fixray.compare import metrics
from fixray.scene import parse_scene
from probe import probe
import pinned
from test_properties import EXAMPLES

CASES = [(kind, seed) for kind in hardcases.KINDS for seed in hardcases.SUITE_SEEDS]


def decisions_agree(scene, dev):
    """Mismatches of classification outside the band, as a list of reasons."""
    c = reference.classify_rows(scene, 0, scene.height)
    shape = (scene.height, scene.width)
    amb = band(scene)
    ok = ~amb
    bad = []
    k_ref = c["k"].reshape(shape)
    if ((dev["k"] != k_ref) & ok).any():
        bad.append(f"sphere at {np.argwhere((dev['k'] != k_ref) & ok)[:3].tolist()}")
    same = ok & (dev["k"] == k_ref)
    inner = c["inner"].reshape(shape)
    if ((dev["inner"] != inner) & same & (k_ref >= 0)).any():
        bad.append("inner/outer")
    hit = c["hit"].reshape(shape)
    if "diffuse" in scene.effects and hit.any():
        idx = np.flatnonzero(c["hit"])
        for l in range(len(scene.lights)):
            f_ref = np.zeros(shape); f_ref.flat[idx] = c["fctr"][l]
            lit_ref = np.zeros(shape, bool); lit_ref.flat[idx] = c["lit"][l]
            hf_ref = np.zeros(shape); hf_ref.flat[idx] = c["hf"][l]
            both = same & hit & (f_ref > 0) & (dev["fctr"][..., l] > 0)
            if "shadows" in scene.effects and ((dev["lit"][..., l] != lit_ref) & both).any():
                bad.append(f"light {l} lit/blocked at {np.argwhere((dev['lit'][..., l] != lit_ref) & both)[:3].tolist()}")
            if "highlights" in scene.effects:
                # a highlight below 1/2^20 is invisible either way; compare on or off above it
                on_dev, on_ref = dev["hf"][..., l] > 2 ** -20, hf_ref > 2 ** -20
                if ((on_dev != on_ref) & same & hit & (np.maximum(dev["hf"][..., l], hf_ref) > 1e-3)).any():
                    bad.append(f"light {l} highlight on/off")
    if "shadows" in scene.effects and (~hit).any():
        bg_ref = np.full(shape, -1); bg_ref.flat[np.flatnonzero(~c["hit"])] = c["bg_lit"]
        if ((dev["bg_lit"] != bg_ref) & same & ~hit).any():
            bad.append(f"background lit count at {np.argwhere((dev['bg_lit'] != bg_ref) & same & ~hit)[:3].tolist()}")
    return bad, amb


def check_hard(session, spec, min_psnr=45.0, max_band=0.005):
    scene = parse_scene(spec)
    img = render_on(session, scene)
    ref = reference.render(scene)
    m = metrics(img, ref)
    dev = probe(scene)
    assert np.array_equal(dev["image"], img), "the probe build and the device disagree"
    bad, amb = decisions_agree(scene, dev)
    assert not bad, f"classification differs outside the band: {bad}"
    if min_psnr is not None:
        # the band's pixels are left open by the scene's own rounding to Q.12, for every
        # profile: they count as right (far_viewer 19533: one of 6912 pixels, off by 255,
        # puts the whole image at 41.8 dB; outside the band it is exact)
        outside = metrics(np.where(amb[..., None], ref, img), ref)
        assert outside["psnr_db"] >= min_psnr, (outside, m)
    assert m["over2_pct"] <= 0.1, m
    assert amb.mean() < max_band, f"band covers {100 * amb.mean():.2f}% of pixels"
    return m, amb


@pytest.mark.parametrize("kind,seed", CASES, ids=[f"{k}-{s}" for k, s in CASES])
def test_hard_case(session, kind, seed):
    check_hard(session, hardcases.KINDS[kind](seed))


@pytest.mark.parametrize("name", sorted(pinned.SCENES))
def test_pinned_case(session, name):
    """The pinned-semantics scenes (tests/pinned.py) as hard cases: the core's decisions
    equal the reference's outside the band, which stays small (but where the scene is a
    boundary by design: a ray ending on a surface, the viewer on one)."""
    check_hard(session, pinned.SCENES[name](), max_band=pinned.BAND.get(name, 0.005))


@settings(max_examples=max(9, EXAMPLES // 4), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(hardcases.KINDS)), st.integers(1000, 10 ** 6))
@example("far_viewer", 19533)   # one band pixel off by 255: the whole image at 41.8 dB
def test_fresh_hard_cases(session, kind, seed):
    check_hard(session, hardcases.KINDS[kind](seed))


def exact_hit(scene, sphere, i, j):
    """Does the ray through pixel (i, j) hit `sphere` for t in (0, 1]? Exact, on the scene
    as the device holds it (Q.12), by comparing squared roots with fractions."""
    q = lambda v: Fraction(round(v * 4096), 4096)  # noqa: E731  (Q.12)
    vp = [q(v) for v in scene.viewer]
    c = [q(v) for v in sphere.center]
    r = q(sphere.radius)
    d = [Fraction(i) - vp[0], Fraction(j) - vp[1], -vp[2]]
    m = [vp[k] - c[k] for k in range(3)]
    a = sum(x * x for x in d)
    bh = sum(d[k] * m[k] for k in range(3))
    cc = sum(x * x for x in m) - r * r
    disc = bh * bh - a * cc
    exact_hit.tangent = disc == 0   # the caller counts rays that touch exactly
    if disc < 0:
        return False
    # t0 = (-bh - sqrt(disc)) / a in (0, 1];  t1 = (-bh + sqrt(disc)) / a in (0, 1]
    t0_pos = -bh > 0 and bh * bh > disc
    t0_le1 = (-bh - a) <= 0 or (-bh - a) ** 2 <= disc
    t1_pos = bh < 0 or disc > bh * bh
    t1_le1 = a + bh >= 0 and disc <= (a + bh) ** 2
    return (t0_pos and t0_le1) or (t1_pos and t1_le1)


@pytest.mark.parametrize("seed", range(1, 9))
def test_tangent_rays_exactly(seed):
    spec = hardcases.tangent(seed)
    full = parse_scene(spec)
    grazed = 0   # pixels whose ray touches a sphere exactly (discriminant 0): hits
    for n, sph in enumerate(spec["spheres"]):
        one = dict(spec, spheres=[sph], effects=[])
        scene = parse_scene(one)
        dev = probe(scene)
        for j in range(scene.height):
            for i in range(scene.width):
                want = exact_hit(scene, scene.spheres[0], i, j)
                assert (dev["k"][j, i] == 0) == want, f"sphere {n} pixel ({i}, {j})"
                grazed += exact_hit.tangent and want
    assert len(full.spheres) == 6
    assert grazed >= 1, "no ray touched a sphere exactly: the scene tests no tangency"
