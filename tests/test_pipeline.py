"""Simulate only what a scene calls for: culling and the exact row shortcuts (plane shadows
by runs along a row, FR_BG_RUNS) never change a pixel, and builds with features compiled
out refuse, by name, the scenes that need them. `sim:nocull` is the build with every
shortcut off: each pixel tests every sphere's segment."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from conftest import render_on, session_on
from fixray.cli import main
from fixray.devices import open_link
from fixray.scene import bundled_scenes, load_scene, parse_scene
from fixray.session import Session
from test_properties import EXAMPLES, dense_scene, wide_scene

HARD = [
    # light below the viewer: sphere points' shadow region is unbounded
    {"width": 60, "height": 40, "viewer": [30, 20, 300], "light": [10, 5, 40],
     "spheres": [{"center": [25, 20, 20], "radius": 12, "color": [200, 90, 90], "ks": 0.5, "n": 9},
                 {"center": [40, 25, 5], "radius": 8, "color": [90, 200, 90]}]},
    # a sphere reaching above the viewer and one wholly behind the plane
    {"width": 50, "height": 40, "viewer": [25, 20, 60],
     "lights": [{"position": [0, 0, 400]}, {"position": [50, 40, 30]}],
     "spheres": [{"center": [10, 30, 50], "radius": 30, "color": [150, 150, 250]},
                 {"center": [30, 10, -40], "radius": 20, "color": [250, 50, 50]},
                 {"center": [35, 25, 0], "radius": 9, "color": [50, 250, 50], "ks": 1, "n": 40}]},
    # viewer inside a huge sphere straddling the plane, light inside too
    {"width": 40, "height": 30, "viewer": [20, 15, 40], "light": [22, 14, 20],
     "spheres": [{"center": [20, 15, 0], "radius": 10000, "color": [220, 220, 220]},
                 {"center": [15, 12, 10], "radius": 4, "color": [200, 60, 60], "ks": 0.4, "n": 30}]},
    # many small spheres, some off-image, under two lights
    {"width": 64, "height": 48, "viewer": [32, 24, 200],
     "lights": [{"position": [100, -40, 150]}, {"position": [-60, 60, 90]}],
     "spheres": [{"center": [(i * 37) % 80 - 8, (i * 23) % 60 - 6, (i * 11) % 30],
                  "radius": 1.5 + (i % 4), "color": [40 + i * 3, 200 - i * 2, 90], "ks": 0.3,
                  "n": 10} for i in range(40)]},
]


@pytest.fixture(scope="module")
def nocull():
    yield from session_on("sim:nocull")


def same_with_and_without_culling(session, nocull, scene):
    a, b = render_on(session, scene), render_on(nocull, scene)
    assert np.array_equal(a, b), f"culling changed {int((a != b).any(-1).sum())} pixels"


@pytest.mark.parametrize("name", bundled_scenes())
def test_culling_is_invisible_on_the_suite(session, nocull, name):
    same_with_and_without_culling(session, nocull, load_scene(name))


@pytest.mark.parametrize("spec", HARD, ids=["light-below-viewer", "above-and-behind",
                                             "inside-huge", "many-small"])
def test_culling_is_invisible_on_hard_cases(session, nocull, spec):
    same_with_and_without_culling(session, nocull, parse_scene(spec))


@settings(max_examples=EXAMPLES // 2, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dense_scene())
def test_culling_is_invisible_on_random_scenes(session, nocull, spec):
    same_with_and_without_culling(session, nocull, parse_scene(spec))


@settings(max_examples=EXAMPLES // 3, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(wide_scene())
def test_culling_is_invisible_on_wide_random_scenes(session, nocull, spec):
    same_with_and_without_culling(session, nocull, parse_scene(spec))


@pytest.mark.parametrize("variant,scene,feature", [
    ("flat", "demo", "'diffuse' is not compiled"),
    ("noshadows", "shadows", "'shadows' is not compiled"),
    ("nohighlights", "highlights", "'highlights' is not compiled"),
    ("onelight", "multilight", "'multilight' feature"),
])
def test_missing_feature_is_refused_by_name(tmp_path, capsys, variant, scene, feature):
    out = tmp_path / "x.png"
    assert main(["render", scene, "-o", str(out), "--device", f"sim:{variant}"]) == 2
    err = capsys.readouterr().err
    assert feature in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("variant,scene", [("flat", "flat"), ("noshadows", "diffuse"),
                                           ("nohighlights", "shadows"), ("onelight", "demo")])
def test_reduced_builds_render_what_they_have_identically(session, variant, scene):
    s = load_scene(scene)
    with open_link(f"sim:{variant}") as link:
        small = Session(link.port, timeout=10.0)
        small.hello()
        assert np.array_equal(render_on(small, s), render_on(session, s))


def flat(spec):
    return dict(spec, effects=[])


@pytest.mark.parametrize("spec", HARD, ids=["light-below-viewer", "above-and-behind",
                                             "inside-huge", "many-small"])
def test_flat_pixels_without_roots_are_invisible_on_hard_cases(session, nocull, spec):
    """A flat pixel under one sphere's box takes no root (FR_FLAT_NO_ROOT; sim:nocull
    takes every one): the same image, inner hits and overlapping boxes included."""
    same_with_and_without_culling(session, nocull, parse_scene(flat(spec)))


@settings(max_examples=EXAMPLES // 2, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dense_scene())
def test_flat_pixels_without_roots_are_invisible_on_random_scenes(session, nocull, spec):
    same_with_and_without_culling(session, nocull, parse_scene(flat(spec)))
