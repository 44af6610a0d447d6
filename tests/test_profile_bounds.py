"""The stability suite for every profile: each hard case of fixray.hardcases x every number
profile, on the profile's own host build (`sim:fx32-12`, ...). A profile renders a case
within the bound it states (profiles.stated_bound, derived in docs/numerics.md) outside
its ambiguity band, or the host refuses it before a byte is sent, naming the reason and
the profiles that would hold it. Never silently wrong.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import pinned
from conftest import session_on
from fixray import hardcases, reference
from fixray.ambiguity import band
from fixraydev import atlas, matrix
from fixray.cli import main
from fixray.compare import metrics
from fixray.errors import SceneError
from fixray.profiles import PROFILES, holders, refusals, stated_bound, tolerance
from fixray.scene import bundled_scenes, check_limits, load_scene, parse_scene
from test_properties import EXAMPLES

ROOT = Path(__file__).resolve().parents[1]

# What each profile refuses of the suite (every seed of each generator), by derived limit
# (docs/numerics.md, "Bounds and limits per profile"); every other case it must hold.
FX32_REFUSES = {"huge_spheres": "spheres[0].radius", "wide_image": "viewer",
                "inside": "lights[0].position"}
REFUSES = {"fx64": {}, "f32": {"far_viewer": "spheres[", "wide_image": "spheres["},
           **{f"fx32-{f}": FX32_REFUSES for f in (8, 10, 12, 14)}}


@pytest.fixture(scope="module")
def suite():
    cases = matrix.suite_cases()
    refs = {n: reference.render(s) for n, s in cases}
    return matrix.run(cases, keep_images=True, refs=refs), refs


@pytest.fixture(scope="module")
def cells(suite):
    return {(c.case, c.profile): c for c in suite[0]}


CELLS = [(k, s, p) for k in hardcases.KINDS for s in hardcases.SUITE_SEEDS for p in PROFILES]


@pytest.mark.parametrize("kind,seed,profile", CELLS, ids=[f"{k}-{s}-{p}" for k, s, p in CELLS])
def test_within_its_bound_or_refused(cells, kind, seed, profile):
    c = cells[(f"{kind}-{seed}", profile)]
    want = REFUSES[profile].get(kind)
    if want is None:
        assert c.refused is None, f"{profile} refuses a case it holds: {c.refused}"
        b = stated_bound(profile)
        assert c.within_bound, (b, c.outside)
        # fx32-8 and fx32-10 (off by > 2 not bounded) place a shadow segment's line only
        # to |m| 2^-F-ish (docs/numerics.md, "The band"): their band is wider
        limit = 0.5 if b.max_over2_pct is not None else 2.0
        assert c.band_pct < limit, f"the band covers {c.band_pct:.2f}% of the pixels"
    else:
        assert c.refused is not None and c.refused.startswith(want), c.refused
        assert "holds it" in c.refused, "a refusal names the profiles that would hold it"


@pytest.mark.parametrize("profile", ["fx64", "fx32-12", "fx32-14"])
def test_the_45_db_bar_on_the_whole_image(cells, profile):
    """fx64, fx32-12 and fx32-14 on every suite case they accept: PSNR >= 45 dB with at most
    0.1% of the pixels off by more than 2, band included."""
    for (case, p), c in cells.items():
        if p == profile and c.refused is None:
            assert c.metrics["psnr_db"] >= 45.0 and c.metrics["over2_pct"] <= 0.1, (case, c.metrics)


@pytest.fixture(scope="module")
def bundled():
    return matrix.run([(n, load_scene(n)) for n in bundled_scenes()], keep_images=True)


@pytest.mark.parametrize("profile", PROFILES)
def test_every_bundled_scene_is_held_within_the_bound(bundled, profile):
    """The suite's scenes: the limits refuse none of them for any profile (they all held
    before), and each renders within the profile's stated bound."""
    for c in bundled:
        if c.profile == profile:
            assert c.refused is None, (c.case, c.refused)
            assert c.within_bound, (c.case, stated_bound(profile), c.outside)
            if profile in ("fx64", "fx32-12", "fx32-14", "f32"):
                assert c.metrics["psnr_db"] >= 45.0, (c.case, c.metrics)




@pytest.mark.parametrize("profile", ["fx32-10", "fx32-12", "fx32-14"])
def test_no_decision_flips_outside_the_band(suite, bundled, profile):
    """Outside the profile's band no pixel is off by more than 40 levels and its per-pixel
    bound 1 + B: that far off is a decision (which sphere, lit or blocked) taken the other
    way, and the band is where the profile's formats cannot take it (fx32: a shadow
    segment's line placed to |m| times its Q.F direction's error plus R 2^-F,
    profiles.fx32_segment_error; two hits' depth keys, each to profiles.fx32_key_error).
    Without those terms fx32-10 flipped 6 shadow-edge pixels outside its band on demo,
    multilight and overlap, and one on closeup where two spheres' surfaces cross."""
    from fixray.ambiguity import shading_bound
    from fixray.profiles import unit_vector_error

    scenes = dict(matrix.suite_cases())
    scenes.update((n, load_scene(n)) for n in bundled_scenes())
    refs = dict(suite[1])
    for c in [*suite[0], *bundled]:
        if c.profile != profile or c.refused is not None:
            continue
        scene = scenes[c.case]
        ref = refs[c.case] if c.case in refs else reference.render(scene)
        tol = tolerance(scene, profile)
        allowed = 1.0 + shading_bound(scene, tol["delta"], unit_vector_error(profile))
        err = np.abs(c.image.astype(np.int16) - ref.astype(np.int16)).max(axis=-1)
        flips = (err > 40) & (err > allowed) & ~band(scene, tol)
        found = np.argwhere(flips)[:5].tolist()
        assert found == [], (c.case, found)


def test_refused_before_anything_is_sent_with_exit_2(tmp_path, capsys):
    """fx32-12 refuses the light on a sphere's surface of the `inside` hard case: no frame
    goes to the device, and the CLI says why in one line with status 2."""
    scene = parse_scene(hardcases.inside(1), "inside-1")
    gen = session_on("sim:fx32-12")
    sess = next(gen)
    try:
        sent = []
        sess.send = lambda *a, **k: sent.append(a)
        with pytest.raises(SceneError, match=r"lights\[0\]\.position: lies on spheres\[1\]"):
            sess.load_scene(scene)
        assert sent == []
    finally:
        gen.close()
    path = tmp_path / "inside.json"
    path.write_text(json.dumps(hardcases.inside(1)))
    capsys.readouterr()
    rc = main(["render", str(path), "--device", "sim:fx32-12", "-o", str(tmp_path / "x.png")])
    assert not (tmp_path / "x.png").exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert "fx64 or f32 holds it" in err[0], err


def test_atlas_is_current(suite):
    """docs/accuracy-atlas.md and its heatmap grid are what `make atlas` writes now."""
    from fixray.compare import load_rgb

    got, refs = suite
    pins = matrix.run(pinned.cases())
    assert (ROOT / "docs" / "accuracy-atlas.md").read_text() == atlas.markdown(got, pins), \
        "docs/accuracy-atlas.md is stale: run `make atlas`"
    want = atlas.grid(got, refs)
    have = load_rgb(ROOT / "docs" / "accuracy-atlas.png")
    assert have.shape == want.shape, "docs/accuracy-atlas.png is stale: run `make atlas`"
    # the heatmaps themselves (labels are drawn with whatever font Pillow has)
    cells_area = (slice(atlas.LABEL_H, None), slice(atlas.LABEL_W, None))
    assert np.array_equal(have[cells_area], want[cells_area]), \
        "docs/accuracy-atlas.png is stale: run `make atlas`"


def test_bench_advice_names_the_hard_cases_of_its_profiles():
    """Each advice line (README's bench block, docs/accuracy-vs-time.md) carries, for every
    profile it recommends, what that profile refuses among the hard cases and its bound
    where looser than fx64's, as the limits are now."""
    for doc in ("README.md", "docs/accuracy-vs-time.md"):
        lines = [l for l in (ROOT / doc).read_text().splitlines()
                 if l.startswith("- **") and "use " in l]
        assert len(lines) >= 4, doc
        for line in lines:
            assert atlas.refresh_advice(line) == line, f"{doc} advice is stale: run `make atlas`"
            assert "On the hard cases" in line
    cm0 = next(l for l in (ROOT / "README.md").read_text().splitlines()
               if l.startswith("- **cortex-m0**"))
    assert re.search(r"use (fx32-1[24]):.* \1 refuses 3 of 9 \(huge_spheres, wide_image, "
                     r"inside\); on the rest it holds fx64's bound", cm0), cm0


def test_advice_sentences_come_with_the_note():
    from fixray.bench.run import Row
    from fixray.bench.report import advice

    rows = [Row("fx32", 10, "avr", "all", "simavr-uno:fx32-10", ticks_per_pixel=100.0,
                tick_unit="cycles", psnr_db=55.0),
            Row("fx64", 12, "avr", "all", "simavr-uno:fx64", ticks_per_pixel=300.0,
                tick_unit="cycles", psnr_db=80.0)]
    text = " ".join(advice(rows, "avr"))
    assert "use fx32-10" in text and atlas.hardcase_note("fx32-10") in text, text
    assert "looser than fx64's: PSNR >= 39.4 dB" in text


def test_holders_agree_with_refusals():
    for name, scene in matrix.suite_cases():
        assert holders(scene) == [p for p in PROFILES if not refusals(scene, p)]
        assert "fx64" in holders(scene), name   # fx64 holds the declared range


SESSIONS = {}


def _session(profile):
    if profile not in SESSIONS:
        gen = session_on(matrix.sim_device(profile), timeout=30.0)
        SESSIONS[profile] = (gen, next(gen))
    return SESSIONS[profile][1]


@pytest.fixture(scope="module", autouse=True)
def _close_sessions():
    yield
    for gen, _ in SESSIONS.values():
        gen.close()
    SESSIONS.clear()


def within_or_refused(profile, scene, label):
    """The promise on one scene: refused before sending by one of the limits, naming the
    profiles that hold it, or rendered within the profile's stated bound."""
    sess = _session(profile)
    try:
        sess.load_scene(scene)
    except SceneError as exc:
        assert refusals(scene, profile) and "holds it" in str(exc), exc
        return
    img = sess.render(scene).image
    ref = reference.render(scene)
    c = matrix.score(scene.name, profile, scene, img, ref)
    assert c.within_bound, (profile, label, c.floor_db, c.over2_checked_pct, c.outside)
    if profile in BAR_PROFILES:
        # the bar on the whole image, fx64's band and the profile's shadow band counted as
        # right (bar_metrics)
        m = bar_metrics(scene, img, ref, profile)
        assert m["psnr_db"] >= 45.0 and m["over2_pct"] <= 0.1, (profile, label, m)


# Issue 15's bar: fx32-12 and fx32-14 on every hard case they accept, PSNR >= 45 dB with at
# most 0.1% of the pixels off by more than 2, on the whole image, the bar fx64 meets.
BAR_PROFILES = ("fx32-12", "fx32-14")


def bar_metrics(scene, img, ref, profile="fx64") -> dict:
    """compare.metrics of the whole image, with the pixels of fx64's band counted as right:
    the scene's own rounding to Q.12 leaves them open for every profile, fx64 included (a
    fresh `contacts` seed, 59, has fx64 at 44.3 dB from one such pixel). Of `profile`'s
    own band only the shadow segments' part counts as right too (fx32: the Q.F segment
    direction and hit point, profiles.fx32_segment_error, derived from the format);
    every other pixel counts, those of its wider visibility band included."""
    return metrics(np.where(bar_band(scene, profile)[..., None], ref, img), ref)


def bar_band(scene, profile):
    tol = dict(tolerance(scene, "fx64"))
    own = tolerance(scene, profile)
    tol.update({k: own[k] for k in ("shadow", "shadow_end", "shadow_dir", "shadow_hit")
                if k in own})
    return band(scene, tol)


def _tangent_27(profile):
    scene = parse_scene(hardcases.tangent(27), "tangent-27")
    sess = _session(profile)
    sess.load_scene(scene)   # accepted: no limit of fx32-12 is near it
    return scene, sess.render(scene).image, reference.render(scene)


def test_tangent_27_visibility_on_fx32_12():
    """A fresh seed the hypothesis test drew: fx32-12 showed the background where a ray
    passes 3e-5 units inside a sphere (D = 6.25 exactly, column 33 of row 24), because w.x
    alone was compared with a R^2 before the near-tangent decision (fr_num_fx32.h,
    fk_pixel). Now every pixel off by more than 2, outside fx64's band, is a shadow edge
    within fx32's shadow tolerance: no visibility decision is wrong."""
    scene, img, ref = _tangent_27("fx32-12")
    err = np.abs(img.astype(np.int16) - ref.astype(np.int16)).max(axis=-1)
    fx64 = tolerance(scene, "fx64")
    shadow_only = dict(fx64, shadow=tolerance(scene, "fx32-12")["shadow"],
                       shadow_end=tolerance(scene, "fx32-12")["shadow_end"])
    off = (err > 2) & ~band(scene, fx64)
    assert not (off & ~band(scene, shadow_only)).any(), np.argwhere(off).tolist()
    assert err[24, 33] <= 2, "the tangent ray of column 33, row 24"


def test_tangent_27_meets_the_bar_on_fx32_12():
    """The same seed on the bar: one shadow-edge pixel, (31, 53), off by 169, whose segment
    passes 0.00066 units from spheres[2]. fx32-12 places that segment's line only to
    about 0.015 units there (its direction in Q.12 over 42 units, its origin p = C + R N
    to R 2^-12): the pixel is in the band fx32's format derives
    (profiles.fx32_segment_error), and the rest of the image meets the bar."""
    scene, img, ref = _tangent_27("fx32-12")
    err = np.abs(img.astype(np.int16) - ref.astype(np.int16)).max(axis=-1)
    assert err[53, 31] > 2 and not band(scene, tolerance(scene, "fx64"))[53, 31]
    assert bar_band(scene, "fx32-12")[53, 31], "the segment's derived error covers it"
    m = bar_metrics(scene, img, ref, "fx32-12")
    assert m["psnr_db"] >= 45.0 and m["over2_pct"] <= 0.1, m


# far_viewer seeds scanned over 1..40 on fx32-12 when its H.N was a dot product of Q.12
# unit vectors: 0.12-0.32% of the pixels off by more than 2 on these (13 the worst, 61 dB),
# all on n = 200 highlights; 8 keeps two pixels off by 3 (0.03%)
FAR_VIEWER_SEEDS = (3, 5, 8, 10, 13, 16, 19, 37)


@pytest.mark.parametrize("profile", BAR_PROFILES)
def test_far_viewer_highlights_meet_the_bar(profile):
    """A viewer at z = 20000-30000 on n = 200 highlights: fx32-12 and fx32-14 meet the
    bar on every seed, PSNR >= 45 dB with at most 0.1% of the pixels off by more than 2
    (fx32's highlight from the sine, fr_num_fx32.h fk_half)."""
    for seed in FAR_VIEWER_SEEDS:
        scene = parse_scene(hardcases.far_viewer(seed), f"far_viewer-{seed}")
        sess = _session(profile)
        sess.load_scene(scene)   # held: the frame format's silhouette is within 1/64 pixel
        img = sess.render(scene).image
        m = bar_metrics(scene, img, reference.render(scene), profile)
        assert m["psnr_db"] >= 45.0 and m["over2_pct"] <= 0.1, (seed, m)


@settings(max_examples=max(12, EXAMPLES // 2), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(PROFILES), st.sampled_from(sorted(hardcases.KINDS)),
       st.integers(1000, 10 ** 6))
@example("fx32-12", "far_viewer", 13)   # the worst of the seeds above, 0.32% before
@example("fx32-12", "tangent", 27)      # a shadow edge within the segment's derived error
def test_fresh_hard_cases_within_bound_or_refused(profile, kind, seed):
    """Fresh seeds of every generator, on every profile: within the stated bound outside
    the profile's band, or refused before sending with the reason."""
    within_or_refused(profile, parse_scene(hardcases.KINDS[kind](seed)), (kind, seed))

BOARD_PROFILES = ("fx32-8", "fx32-12", "f32")


@pytest.mark.parametrize("profile", BOARD_PROFILES)
def test_board_tier_subset(cells, profile):
    """A subset on the Cortex-M0 tier (the micro:bit image built with the profile, under
    QEMU): each hard case of the first suite seed renders within the profile's bound, and
    the fixed-point images are the host build's, pixel for pixel (f32 is soft-float there)."""
    import os

    from fixray.devices import qemu
    missing = qemu.missing_tools()
    if missing:
        if os.environ.get("FIXRAY_REQUIRE_BOARDS") == "1":
            pytest.fail(f"FIXRAY_REQUIRE_BOARDS=1 but {', '.join(missing)} missing")
        pytest.skip(f"the board tier needs {', '.join(missing)}")
    seed = hardcases.SUITE_SEEDS[0]
    cases = [(f"{k}-{seed}", parse_scene(g(seed))) for k, g in hardcases.KINDS.items()]
    gen = session_on(f"qemu-microbit:{profile}", timeout=60.0, window_limit=255)
    sess = next(gen)
    try:
        assert sess.hello_info.profile == profile
        held = 0
        for name, scene in cases:
            host = cells[(name, profile)]
            try:
                check_limits(scene, sess.hello_info)
            except SceneError:
                continue   # the board's limits (width, spheres), not the profile's
            try:
                sess.load_scene(scene)
            except SceneError as exc:
                assert host.refused is not None, (name, str(exc))
                continue
            assert host.refused is None, name
            img = sess.render(scene).image
            c = matrix.score(name, profile, scene, img, reference.render(scene))
            assert c.within_bound, (name, c.outside)
            if profile != "f32":
                assert np.array_equal(img, host.image), f"{name}: the board and sim differ"
            held += 1
        assert held >= 3   # tangent, contacts, grazing (the others exceed its limits or are refused)
    finally:
        gen.close()


# derandomize: the draws are the same on every run, so CI cannot fail on a draw nobody saw
# (run with FIXRAY_PROPERTY_EXAMPLES=400 to search further, as the other hypothesis tests)
@settings(max_examples=max(12, EXAMPLES // 3), deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(PROFILES), st.sampled_from(sorted(hardcases.KINDS)),
       st.integers(1000, 10 ** 6), st.floats(0.5, 40.0))
# a finding of CI's random draws: f32 rendered this coincident twin seen from three times
# as high below its stated bound; its twin limit is now eps/8 (docs/numerics.md, "f32, a
# coincident twin seen from afar"), so the scene is refused with the reason
@example("f32", "contacts", 1293, 3.0)
# drawn here once: from z = 29000 fx32-12 showed the plane on a sphere's rim (43.2 dB), the
# row's drift moving a near-tangent ray until fk_pixel formed it afresh
@example("fx32-12", "far_viewer", 1571, 2.0)
def test_hard_cases_seen_from_other_heights(profile, kind, seed, k):
    """The same, with the viewer raised or lowered (z times k, within the range): across
    the limits' edges (frame shift, f32's distance), not only where the generators sit."""
    spec = hardcases.KINDS[kind](seed)
    vx, vy, vz = spec["viewer"]
    spec = dict(spec, viewer=[vx, vy, min(29000.0, vz * k)])
    within_or_refused(profile, parse_scene(spec), (kind, seed, k))
