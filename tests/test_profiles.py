"""Every number profile renders the bundled suite; its accuracy is reported (pytest -rP)
and held to what the issue requires (f32 >= 50 dB like fx64) or to what was measured
(fx32, docs/accuracy-vs-time.md)."""

import numpy as np
import pytest

import fixray
from fixray import reference
from fixray.errors import SceneError
from fixray.scene import bundled_scenes, load_scene
from conftest import huge_close_sphere
import measured

SCENES = bundled_scenes()
REFS = {}


def ref(name):
    if name not in REFS:
        REFS[name] = reference.render(load_scene(name))
    return REFS[name]


def suite(variant):
    """(per-scene PSNR, pooled PSNR, refused scenes) of one profile's build."""
    out, sq, n, refused = {}, 0.0, 0, []
    with fixray.open_device(f"sim:{variant}", timeout=30.0) as dev:
        assert dev.hello.profile == variant
        for name in SCENES:
            try:
                img = dev.render(name).image
            except SceneError:
                refused.append(name)
                continue
            d = img.astype(float) - ref(name)
            mse = float((d ** 2).mean())
            out[name] = np.inf if mse == 0 else 10 * np.log10(255 ** 2 / mse)
            sq, n = sq + float((d ** 2).sum()), n + d.size
    pooled = np.inf if sq == 0 else 10 * np.log10(255 ** 2 / (sq / n))
    print(f"{variant}: pooled {pooled:.2f} dB; " +
          ", ".join(f"{k} {v:.1f}" for k, v in out.items()) +
          (f"; refused {refused}" if refused else ""))
    return out, pooled, refused


def test_f32_is_within_50_db_on_every_scene():
    per, pooled, refused = suite("f32")
    assert not refused
    assert min(per.values()) >= 50, per
    m = measured.get("profile_psnr_db")["f32"]   # and at what was measured (make floors)
    low = {n: (v, m["scenes"][n]) for n, v in per.items()
           if min(v, measured.EXACT_DB) < measured.floor_db(m["scenes"][n])}
    assert not low, low


@pytest.fixture(scope="module")
def fx32():
    return {f: suite(f"fx32-{f}") for f in (8, 10, 12, 14)}


def test_fx32_wider_is_better(fx32):
    pooled = {f: v[1] for f, v in fx32.items()}
    assert pooled[14] > pooled[8] + 5 and pooled[12] > pooled[8] + 5, pooled


def test_fx32_measured_floors(fx32):
    # every width holds every bundled scene, and F >= 12 keeps each of them above 35 dB
    # (overlap's coincident twin included: an identical sphere does not shadow the outer
    # surface); and no scene, nor the pool, falls more than measured.FLOOR_DB below what
    # was measured (tests/measured.json, `make floors`)
    want = measured.get("profile_psnr_db")
    for f in (8, 10, 12, 14):
        per, pooled, refused = fx32[f]
        assert refused == [], (f, refused)
        m = want[f"fx32-{f}"]
        low = {n: (v, m["scenes"][n]) for n, v in per.items()
               if v < measured.floor_db(min(m["scenes"][n], measured.EXACT_DB))}
        assert not low, (f, low)
        assert min(pooled, measured.EXACT_DB) >= measured.floor_db(m["pooled"]), (f, pooled, m["pooled"])
    for f in (12, 14):
        per, pooled, _ = fx32[f]
        assert all(v >= 35 for v in per.values()), (f, per)
        assert pooled >= 45, (f, pooled)


def test_fx32_refuses_a_radius_its_frame_format_cannot_hold():
    """fx32 rounds a ray's |d|^2 to a unit of its frame format (2^(qs-12) units^2): a huge
    sphere raises qs while a close viewer keeps the rays short, and that sphere is refused
    by name before anything is sent."""
    scene = huge_close_sphere()
    with fixray.open_device("sim:fx32-14", timeout=10.0) as dev:
        with pytest.raises(SceneError, match=r"spheres\[1\]\.radius.*too large for fx32-14"):
            dev.render(scene)
