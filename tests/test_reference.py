"""The float64 reference against values worked out by hand from the semantics."""

import math

import numpy as np

from fixray import reference
from fixray.scene import parse_scene


def scene(**kw):
    base = {"width": 21, "height": 21, "viewer": [10, 10, 100], "light": [10, 10, 1000],
            "spheres": [{"center": [10, 10, 0], "radius": 5, "color": [200, 100, 50]}]}
    if "lights" in kw:
        del base["light"]
    base.update(kw)
    return parse_scene(base)


def test_flat_disk_is_the_sphere_silhouette():
    img = reference.render(scene(effects=[]))
    jj, ii = np.mgrid[0:21, 0:21]
    # the sphere straddles the plane: the plane point itself lies inside for r <= 5,
    # and rays from the viewer reach the sphere before the plane there
    inside = (ii - 10) ** 2 + (jj - 10) ** 2 <= 25
    assert np.array_equal(img[..., 0] == 200, inside)


def test_diffuse_at_the_top_point():
    img = reference.render(scene(effects=["diffuse"]))
    # N = L = (0,0,1): Cp = (0.2 + 0.8) S
    assert tuple(img[10, 10]) == (200, 100, 50)


def test_diffuse_off_axis_value():
    s = scene(effects=["diffuse"], light=[1000, 10, 0.001])
    img = reference.render(s)
    # pixel (12, 10): t from |VP + t d - C| = 5 with d = (2, 0, -100)
    d = np.array([2.0, 0, -100]); m = np.array([0.0, 0, 100])
    a, bh, c = d @ d, d @ m, m @ m - 25
    t = (-bh - math.sqrt(bh * bh - a * c)) / a
    p = np.array([10.0, 10, 100]) + t * d
    n = (p - [10, 10, 0]) / 5
    lv = np.array([1000, 10, 0.001]) - p
    fctr = max(0.0, n @ (lv / np.linalg.norm(lv)))
    want = [math.floor(255 * (0.2 + 0.8 * fctr) * ch / 255 + 0.5) for ch in (200, 100, 50)]
    assert list(img[10, 12]) == want


def test_background_shadow_fraction():
    s = scene(effects=["diffuse", "shadows"], background=[100, 100, 100],
              shadow={"background": 0.25},
              lights=[{"position": [10, 10, 1000]}, {"position": [-1000, 10, 1]}])
    img = reference.render(s)
    # (20, 10) is outside the disk; the overhead light reaches it, the grazing light from
    # -x passes through the sphere: lit = 1 of 2 -> B (0.25 + 0.75 / 2) = 62.5 -> 63
    assert tuple(img[10, 20]) == (63, 63, 63)
    # (0, 10) lies left of the sphere: the grazing light reaches it, the overhead one too
    assert tuple(img[10, 0]) == (100, 100, 100)


def test_saturation_clamps():
    s = scene(effects=["diffuse", "highlights"], ambient=2, diffuse=2,
              spheres=[{"center": [10, 10, 0], "radius": 5, "color": [255, 255, 255],
                        "ks": 2, "n": 1}])
    img = reference.render(s)
    assert tuple(img[10, 10]) == (255, 255, 255)


def test_viewer_inside_sees_inner_surface():
    s = parse_scene({"width": 5, "height": 5, "viewer": [2, 2, 5], "light": [2, 2, 5],
                     "effects": ["diffuse"],
                     "spheres": [{"center": [2, 2, 5], "radius": 3, "color": [100, 100, 100]}]})
    img = reference.render(s)
    # light at the centre, inner normal points to it: fctr = 1 at the pixel below
    assert tuple(img[2, 2]) == (100, 100, 100)
