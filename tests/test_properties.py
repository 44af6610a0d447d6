"""Random scenes nobody tuned for: the device agrees with the reference outside the band.

Hypothesis draws scenes over the declared range (coordinates up to +-30000 on the big
strategy, a dense small one for overlaps), every effect mix and 1-4 lights. For each, a
pixel may differ by more than 2 only where the ambiguity band allows it, and the image's
error elsewhere is rounding-sized.
"""

import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import render_on
from fixray import reference
from fixray.ambiguity import band, fx64_tolerance, shading_bound
from fixray.scene import parse_scene

EXAMPLES = int(os.environ.get("FIXRAY_PROPERTY_EXAMPLES", "60"))
EFFECTS = st.sampled_from([[], ["diffuse"], ["diffuse", "shadows"], ["diffuse", "highlights"],
                           ["diffuse", "shadows", "highlights"]])


def coords(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def dense_scene(draw):
    w, h = draw(st.integers(8, 40)), draw(st.integers(6, 30))
    sph = []
    for _ in range(draw(st.integers(1, 6))):
        sph.append({"center": [draw(coords(-5, w + 5)), draw(coords(-5, h + 5)), draw(coords(-10, 40))],
                    "radius": draw(coords(0.3, 25)),
                    "color": [draw(st.integers(0, 255)) for _ in range(3)],
                    "ks": draw(st.sampled_from([0, 0.3, 1.0, 2.0])),
                    "n": draw(st.sampled_from([1, 3, 50, 4096])),
                    "ka": draw(coords(0, 2)), "kd": draw(coords(0, 2))})
    lights = [{"position": [draw(coords(-200, 200)), draw(coords(-200, 200)), draw(coords(1, 300))]}
              for _ in range(draw(st.integers(1, 4)))]
    return {"width": w, "height": h, "viewer": [draw(coords(-20, w + 20)), draw(coords(-20, h + 20)),
                                                draw(coords(20, 200))],
            "background": [draw(st.integers(0, 255)) for _ in range(3)],
            "effects": draw(EFFECTS), "lights": lights, "spheres": sph,
            "shadow": {"background": draw(coords(0, 1)), "sphere_diffuse": draw(coords(0, 1))}}


@st.composite
def wide_scene(draw):
    """Far viewers, huge spheres and big coordinates: the edges of the declared range."""
    w, h = draw(st.integers(8, 32)), draw(st.integers(6, 24))
    vp = [draw(coords(-30000, 30000)), draw(coords(-30000, 30000)), draw(coords(1, 30000))]
    sph = []
    for n in range(draw(st.integers(1, 4))):
        r = draw(st.sampled_from([0.5, 20, 2000, 10000, 30000]))
        if n == 0:
            # the first sphere on the ray of a pixel, so the image shows it (drawn anywhere,
            # two thirds of these scenes showed no sphere at all); in range, between VP and P1
            i, j, t = draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1)), draw(coords(0.05, 1))
            centre = [vp[0] + t * (i - vp[0]), vp[1] + t * (j - vp[1]), vp[2] * (1 - t)]
        else:
            centre = [draw(coords(-30000, 30000)) for _ in range(3)]
        sph.append({"center": centre, "radius": r, "color": [200, 150, 100], "ks": 0.5, "n": 20})
    return {"width": w, "height": h, "viewer": vp,
            "lights": [{"position": [draw(coords(-30000, 30000)), draw(coords(-30000, 30000)),
                                     draw(coords(1, 30000))]}],
            "effects": draw(EFFECTS), "spheres": sph}


def check(session, spec):
    scene = parse_scene(spec)
    img = render_on(session, scene)
    ref = reference.render(scene)
    err = np.abs(img.astype(int) - ref).max(axis=-1)
    tol = fx64_tolerance(scene)
    amb = band(scene, tol)
    allowed = 2 + shading_bound(scene, tol["delta"])
    over = (err > allowed) & ~amb
    assert not over.any(), (
        f"error {err[over].max()} beyond the stated bound outside the band at "
        f"{np.argwhere(over)[:5].tolist()} (bound there {allowed[over][:5].tolist()})")
    if not scene.effects:
        assert not ((err > 0) & ~amb).any(), "flat pixels outside the band are exact"


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dense_scene())
def test_dense_random_scenes(session, spec):
    check(session, spec)


@settings(max_examples=EXAMPLES // 2, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(wide_scene())
def test_wide_range_random_scenes(session, spec):
    check(session, spec)
