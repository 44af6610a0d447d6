"""The exact check (tests/exact.py) against the float64 reference and the core, pixel by
pixel, on the pinned scenes (tests/pinned.py) and small multi-sphere hard cases; and the
pinned scenes on every number profile.

Outside the exact check's near set (a decision that moves when a radius or eps moves by
2^-14) the three must agree on which sphere, inner or outer, each light lit or blocked
where it faces the point, and the background's lit count. The near set must stay small,
so the comparison covers almost every pixel.
"""

import numpy as np
import pytest

import exact
import measured
import pinned
import fixray
from fixray import hardcases, reference
from fixray.errors import SceneError
from fixray.scene import parse_scene
from probe import probe
from test_error_bounds import quantise

PINNED = sorted(pinned.SCENES)
HARD = [("contacts", 1), ("inside", 1), ("inside", 2), ("tangent", 1)]
PROFILES = ["fx64", "f32", "fx32-8", "fx32-10", "fx32-12", "fx32-14"]


def reference_decisions(scene):
    c = reference.classify_rows(scene, 0, scene.height)
    shape = (scene.height, scene.width)
    nl = len(scene.lights)
    out = {"k": c["k"].reshape(shape), "inner": c["inner"].reshape(shape),
           "lit": np.ones(shape + (nl,), bool), "fctr": np.zeros(shape + (nl,)),
           "bg_lit": np.full(shape, -1)}
    idx = np.flatnonzero(c["hit"])
    for l in range(nl):
        if "fctr" in c:
            out["fctr"].reshape(-1, nl)[idx, l] = c["fctr"][l]
            out["lit"].reshape(-1, nl)[idx, l] = c["lit"][l]
    if (~c["hit"]).any():
        out["bg_lit"].flat[np.flatnonzero(~c["hit"])] = c["bg_lit"]
    return out


def disagreements(scene, ex, dec):
    """Where `dec` (reference or probe decisions) differs from the exact ones outside the
    near set: a list of 'what at [row, col]' strings."""
    ok = ~ex["near"]
    bad = []

    def where(mask, what):
        if mask.any():
            bad.append(f"{what} at {np.argwhere(mask)[:3].tolist()} ({int(mask.sum())} px)")

    where(ok & (dec["k"] != ex["k"]), "sphere")
    same = ok & (dec["k"] == ex["k"])
    where(same & (ex["k"] >= 0) & (dec["inner"] != ex["inner"]), "inner/outer")
    if "shadows" in scene.effects:
        for l in range(len(scene.lights)):
            faces = same & (ex["k"] >= 0) & ex["front"][..., l] & (dec["fctr"][..., l] > 0)
            where(faces & (dec["lit"][..., l] != ex["lit"][..., l]), f"light {l} lit/blocked")
        where(same & (ex["k"] < 0) & (dec["bg_lit"] != ex["bg_lit"]), "background lit count")
    return bad


def check_exact(scene, max_near=0.02):
    ex = exact.classify(scene)
    assert ex["near"].mean() <= max_near, f"near set {100 * ex['near'].mean():.1f}% of pixels"
    bad = disagreements(scene, ex, reference_decisions(scene))
    assert not bad, f"the float64 reference differs from the exact check: {bad}"
    dev = probe(scene)
    bad = disagreements(scene, ex, dev)
    assert not bad, f"the core (probe build) differs from the exact check: {bad}"
    return ex


@pytest.mark.parametrize("name", PINNED)
def test_pinned_scene_exactly(name):
    # an eps scene's lit disk has its edge where eps - depth decides, and a radius moved
    # by 2^-14 moves the depth: its near set is the edge's ring (4.9% of eps_light_inside_12);
    # a viewer on a surface is on the boundary at every pixel (test_fx64_visibility_is_exact)
    near = 1.0 if name == "viewer_on_surface" else 0.06 if name.startswith("eps_") else 0.02
    check_exact(parse_scene(pinned.SCENES[name](), name), max_near=near)


@pytest.mark.parametrize("case", PINNED + [f"{k}-{s}" for k, s in HARD])
def test_fx64_visibility_is_exact(case):
    """fx64's visibility is exact (README, "What accuracy costs"): which sphere and which
    surface equal the exact check at every pixel, boundaries included (a ray ending on a
    surface, t = 1; the viewer on one, t = 0; tangents; ties)."""
    if case in pinned.SCENES:
        scene = parse_scene(pinned.SCENES[case](), case)
    else:
        kind, seed = case.rsplit("-", 1)
        scene = parse_scene(quantise(hardcases.KINDS[kind](int(seed))))
    ex = exact.classify(scene, tol=0)
    dev = probe(scene)
    diff = dev["k"] != ex["k"]
    assert not diff.any(), f"sphere differs at {np.argwhere(diff)[:3].tolist()}"
    diff = (ex["k"] >= 0) & (dev["inner"] != ex["inner"])
    assert not diff.any(), f"inner/outer differs at {np.argwhere(diff)[:3].tolist()}"


@pytest.mark.parametrize("kind,seed", HARD, ids=[f"{k}-{s}" for k, s in HARD])
def test_hard_case_exactly(kind, seed):
    scene = parse_scene(quantise(hardcases.KINDS[kind](seed)))
    check_exact(scene)


def test_pinned_scenes_pin_what_they_say():
    """The scenes decide what they claim: eps's far end gives a lit disk inside by less
    than eps and none deeper; the tie shows only the lower index; every background level."""
    bg = {}
    for name in ("eps_light_inside_12", "eps_light_deeper_20", "eps_light_outside_4"):
        ex = exact.classify(parse_scene(pinned.SCENES[name]()))
        plane = ex["k"] < 0
        bg[name] = ex["bg_lit"][plane].mean()
    assert 0.1 < bg["eps_light_inside_12"] < 0.9, bg
    assert bg["eps_light_deeper_20"] == 0 and bg["eps_light_outside_4"] == 1, bg
    ex = exact.classify(parse_scene(pinned.nearest_tie()))
    assert set(np.unique(ex["k"])) == {-1, 0, 2}
    ex = exact.classify(parse_scene(pinned.background_count()))
    levels, counts = np.unique(ex["bg_lit"][ex["k"] < 0], return_counts=True)
    assert set(levels) >= {1, 2, 3} and counts.min() >= 50, (levels, counts)
    ex = exact.classify(parse_scene(pinned.inner_outer()))
    assert ex["inner"].sum() > 1000 and (ex["k"] == 1).sum() > 100
    for make in (pinned.segment_tangent, pinned.segment_tangent_above):
        scene = parse_scene(make())
        ex = exact.classify(scene)
        assert ex["k"][16, 20] == -1, "the touching segment's plane point is seen"
        assert not ex["bg_lit"][16, 20] and ex["near"][16, 20], "the tangent segment is blocked"
        # there the float64 reference is exact too (small integers), and so is the core
        ref = reference_decisions(scene)
        assert ref["bg_lit"][16, 20] == 0, "the reference lets a tangent segment through"
        assert probe(scene)["bg_lit"][16, 20] == 0, "the core lets a tangent segment through"


@pytest.fixture(scope="module", params=PROFILES)
def profile_session(request):
    with fixray.open_device("sim" if request.param == "fx64" else f"sim:{request.param}",
                            timeout=30.0) as dev:
        assert dev.hello.profile == request.param
        yield request.param, dev.session


def test_pinned_scenes_on_every_profile(profile_session):
    """Each profile renders every pinned scene it accepts at no less than the PSNR
    measured for it (tests/measured.json, `make floors`), and refuses exactly the scenes
    it was measured to refuse."""
    profile, sess = profile_session
    want = measured.get("pinned_psnr_db")[profile]
    got, refused = {}, []
    for name in PINNED:
        scene = parse_scene(pinned.SCENES[name](), name)
        try:
            sess.load_scene(scene)
        except SceneError:
            refused.append(name)
            continue
        got[name] = measured.psnr_db(sess.render(scene).image, reference.render(scene))
    assert sorted(refused) == sorted(n for n, v in want.items() if v is None)
    for name, v in got.items():
        assert v >= measured.floor_db(want[name]), (profile, name, v, want[name])
