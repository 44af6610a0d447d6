"""The Python API (fixray.render, reference, metrics, open_device, the scene types and the
errors) against the device and the pieces it is built from."""

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import fixray
from conftest import device_name, render_result
from fixray import compare
from fixray import reference as reference_module
from fixray.cli import main
from fixray.scene import load_scene, parse_scene


def test_import_is_cheap_and_every_public_name_resolves():
    """`import fixray` loads neither numpy nor a device launcher; each name in __all__
    is there when asked for."""
    code = ("import sys, fixray; print(sorted(m for m in ('numpy', 'serial', 'PIL') "
            "if m in sys.modules)); [getattr(fixray, n) for n in fixray.__all__]")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
    assert {"render", "reference", "metrics", "open_device", "Scene", "Sphere",
            "FixrayError", "UsageError", "SceneError", "LinkError",
            "DeviceError"} <= set(fixray.__all__)


def test_render_returns_the_devices_image_and_its_stats(session):
    scene = load_scene("demo")
    res = fixray.render("demo", device=device_name(), timeout=10.0)
    assert res.image.shape == (240, 320, 3) and res.image.dtype == np.uint8
    # the same pixels as the session layer gets from the device (rendering is deterministic)
    direct = render_result(session, scene)
    assert np.array_equal(res.image, direct.image)
    st = res.stats
    assert (st.profile, st.board) == (session.hello_info.profile, session.hello_info.board)
    assert st.tick_unit == direct.tick_unit and st.device_ticks > 0
    assert st.ticks_per_pixel == st.device_ticks / (320 * 240)
    assert st.link_bytes == st.link["bytes_in"] + st.link["bytes_out"] > 0
    assert st.retransmits == 0 and st.crc_errors == 0
    assert res.accuracy is None and res.reference is None   # not asked for


def test_check_gives_the_figures_of_compare_against_the_reference():
    res = fixray.render("diffuse", device=device_name(), check=True, timeout=10.0)
    ref = reference_module.render(load_scene("diffuse"))
    assert np.array_equal(res.reference, ref)
    assert res.accuracy == compare.metrics(res.image, ref)
    assert fixray.metrics(res, fixray.reference("diffuse")) == res.accuracy
    assert fixray.metrics(res.image, ref) == res.accuracy
    assert np.array_equal(res.error_map(), compare.heatmap(res.image, ref))


def test_reference_is_float64_and_rounds_to_the_uint8_reference():
    ref = fixray.reference("highlights")
    assert ref.exact.dtype == np.float64 and ref.exact.shape == ref.image.shape
    assert ref.image.dtype == np.uint8
    assert np.array_equal(ref.image, reference_module.render(load_scene("highlights")))
    # unclipped: a highlight's value may pass 255, which the uint8 image saturates
    assert ref.exact.max() > 255
    assert np.abs(np.clip(ref.exact, 0, 255) - ref.image).max() <= 0.5 + 1e-9
    assert not np.array_equal(ref.exact, ref.image.astype(np.float64))   # not pre-rounded


def test_a_scene_is_a_name_a_path_a_dict_or_a_scene(tmp_path):
    data = {"width": 16, "height": 8, "viewer": [8, 4, 40], "light": [0, 0, 100],
            "effects": [], "spheres": [{"center": [8, 4, 0], "radius": 3, "color": [200, 10, 10]}]}
    path = tmp_path / "tiny.json"
    import json

    path.write_text(json.dumps(data))
    ref = fixray.reference(parse_scene(data)).image
    for scene in (data, path, str(path), parse_scene(data)):
        assert np.array_equal(fixray.render(scene, device=device_name(), timeout=10.0).image,
                              ref)   # a flat scene is exact on every profile
    with pytest.raises(fixray.UsageError):
        fixray.render(42)


def test_open_device_renders_several_scenes_on_one_device():
    with fixray.open_device(device_name(), timeout=10.0) as dev:
        proc = dev.link.proc
        hello = dev.hello
        a = dev.render("flat", check=True)
        b = dev.render("diffuse", check=True)
        assert dev.link.proc is proc   # the same device throughout
    assert (a.hello, b.hello) == (hello, hello)
    for res in (a, b):
        assert res.image.shape == (res.scene.height, res.scene.width, 3)
    assert a.accuracy["max_err"] == 0          # flat: exact
    assert b.accuracy["psnr_db"] >= 50
    assert dev.link is None                    # closed by the with block
    with pytest.raises(fixray.UsageError):
        dev.render("flat")


def test_an_open_device_is_accepted_by_render():
    with fixray.open_device(device_name(), timeout=10.0) as dev:
        assert np.array_equal(fixray.render("flat", device=dev).image,
                              fixray.reference("flat").image)
        with pytest.raises(fixray.UsageError, match="open_device"):
            fixray.render("flat", device=dev, timeout=1.0)


def test_result_saves_by_extension_and_has_a_pil_view(tmp_path):
    res = fixray.render("flat", device=device_name(), timeout=10.0)
    assert res.to_pil().size == (200, 150) and res.pil.mode == "RGB"
    for ext, fmt in ((".png", "PNG"), (".bmp", "BMP"), (".ppm", "PPM"), (".tiff", "TIFF")):
        res.save(tmp_path / f"x{ext}")
        with Image.open(tmp_path / f"x{ext}") as im:
            assert im.format == fmt
            assert np.array_equal(np.asarray(im.convert("RGB")), res.image)
    with pytest.raises(fixray.UsageError, match="unknown image format '.jpg'"):
        res.save(tmp_path / "x.jpg")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.bmp", "x.png", "x.ppm", "x.tiff"]


def test_an_invalid_sphere_raises_the_scene_files_error_naming_the_field():
    with pytest.raises(fixray.SceneError) as direct:
        fixray.Sphere(center=(0, 0, 0), radius=-1, color=(1, 2, 3))
    assert direct.value.field == "radius" and str(direct.value) == "radius: must be > 0, not -1"
    with pytest.raises(fixray.SceneError) as from_json:
        parse_scene({"width": 4, "height": 4, "viewer": [2, 2, 9], "light": [0, 0, 9],
                     "spheres": [{"center": [0, 0, 0], "radius": -1, "color": [1, 2, 3]}]})
    assert from_json.value.field == "spheres[0].radius"
    assert from_json.value.reason == direct.value.reason
    with pytest.raises(fixray.SceneError, match=r"^color\[1\]: must be in 0\.\.255, not 300$"):
        fixray.Sphere((0, 0, 0), 1, (0, 300, 0))


@pytest.mark.parametrize("kw,field", [
    ({"width": 0}, "width"), ({"viewer": (1, 2, -3)}, "viewer[2]"),
    ({"lights": []}, "lights"), ({"lights": [(0, 0, 1), (0, 0, -1)]}, "lights[1][2]"),
    ({"effects": ("shadows",)}, "effects"), ({"ambient": 3}, "ambient"),
    ({"spheres": [{"center": (0, 0, 0), "radius": 0, "color": (0, 0, 0)}]}, "spheres[0].radius"),
    ({"spheres": [{"center": (0, 0, 0), "radius": 1, "color": (0, 0, 0), "r": 1}]},
     "spheres[0].r"),
])
def test_an_invalid_scene_raises_scene_error_naming_the_field(kw, field):
    args = {"width": 8, "height": 8, "viewer": (4, 4, 20), "lights": [(0, 0, 50)], **kw}
    with pytest.raises(fixray.SceneError) as exc:
        fixray.Scene(**args)
    assert exc.value.field == field and exc.value.exit_code == 2


def test_scene_types_normalise_what_python_callers_pass():
    s = fixray.Scene(8, 8, np.array([4, 4, 20]), [[0, 0, 50]], effects=["shadows", "diffuse"],
                     spheres=[{"center": [1, 2, 3], "radius": np.float32(2), "color": [1, 2, 3]}])
    assert s.viewer == (4.0, 4.0, 20.0) and s.effects == ("diffuse", "shadows")
    assert isinstance(s.spheres[0], fixray.Sphere) and s.spheres[0].radius == 2.0


def test_exceptions_map_onto_the_clis_exit_statuses(tmp_path, capsys):
    from fixray.outputs import OutputError

    expected = {fixray.UsageError: 1, fixray.SceneError: 2, OutputError: 2,
                fixray.LinkError: 3, fixray.DeviceError: 3}
    for cls, code in expected.items():
        assert issubclass(cls, fixray.FixrayError) and cls.exit_code == code
    # the same failure through the API and the CLI: the exception's code is the status
    with pytest.raises(fixray.LinkError) as exc:
        fixray.render("flat", device="/nonexistent/tty")
    assert main(["render", "flat", "-d", "/nonexistent/tty", "-o", str(tmp_path / "x.png")]) \
        == exc.value.exit_code == 3
    with pytest.raises(fixray.SceneError) as exc:
        fixray.render("no-such-scene")
    assert main(["render", "no-such-scene"]) == exc.value.exit_code == 2
    with pytest.raises(fixray.UsageError) as exc:
        fixray.open_device("sim", format="rgb444")
    assert exc.value.exit_code == 1
