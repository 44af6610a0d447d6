"""Bad scenes: every error names its field, exits 2, and prints no traceback."""

import copy
import json

import pytest

from fixray.cli import main
from fixray.errors import SceneError
from fixray.scene import compile_scene, load_scene, parse_scene

GOOD = {
    "width": 16, "height": 12, "viewer": [8, 6, 50], "light": [0, 0, 60],
    "spheres": [{"center": [8, 6, 5], "radius": 4, "color": [200, 10, 10]},
                {"center": [3, 3, 5], "radius": 2, "color": [10, 200, 10]},
                {"center": [12, 9, 5], "radius": 2, "color": [10, 10, 200]}],
}


def mutate(path, value):
    d = copy.deepcopy(GOOD)
    *head, last = path
    node = d
    for p in head:
        node = node[p]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value
    return d


CASES = [
    (("spheres", 2, "radius"), -1, "spheres[2].radius: must be > 0"),
    (("spheres", 2, "radius"), 0, "spheres[2].radius: must be > 0"),
    (("spheres", 0, "color"), [1, 2, 256], "spheres[0].color[2]"),
    (("spheres", 0, "color"), [1, 2], "spheres[0].color"),
    (("spheres", 1, "n"), 0, "spheres[1].n"),
    (("spheres", 1, "n"), 1.5, "spheres[1].n: must be an integer"),
    (("spheres", 1, "ks"), 2.5, "spheres[1].ks"),
    (("spheres", 1, "shiny"), 1, "spheres[1].shiny: unknown key"),
    (("spheres", 1, "center"), KeyError, "spheres[1].center: is required"),
    (("spheres", 0, "center"), [1, "a", 3], "spheres[0].center[1]: must be a number"),
    (("width",), 0, "width"),
    (("width",), 4097, "width"),
    (("width",), True, "width: must be an integer"),
    (("height",), "12", "height"),
    (("viewer",), [1, 2, 0], "viewer[2]: must be > 0"),
    (("viewer",), [1, 2], "viewer"),
    (("light",), [1, 2, -3], "light[2]: must be > 0"),
    (("ambient",), 3, "ambient"),
    (("diffuse",), -0.1, "diffuse"),
    (("background",), [0, 0, -1], "background[2]"),
    (("effects",), ["shadows"], "effects: 'shadows' requires 'diffuse'"),
    (("effects",), ["highlights"], "effects: 'highlights' requires 'diffuse'"),
    (("effects",), ["glow"], "effects[0]: unknown effect"),
    (("shadow",), {"background": 1.5}, "shadow.background"),
    (("shadow",), {"umbra": 1}, "shadow.umbra: unknown key"),
    (("camera",), [0, 0, 0], "camera: unknown key"),
    (("lights",), [], "light"),
]


@pytest.mark.parametrize("path,value,message", CASES)
def test_bad_scene_names_the_field(path, value, message):
    with pytest.raises(SceneError) as exc:
        parse_scene(mutate(path, value))
    assert message in str(exc.value)


@pytest.mark.parametrize("path,value,message", CASES[:6])
def test_cli_exit_2_without_traceback(tmp_path, capsys, path, value, message):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(mutate(path, value)))
    # the device is never contacted: validation happens first
    assert main(["render", str(f), "-o", str(tmp_path / "x.png"), "--device", "loop://"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "x.png").exists()


def test_lights_list_and_shorthand():
    d = mutate(("light",), KeyError)
    d["lights"] = [{"position": [0, 0, 10]}, {"position": [5, 5, 10]}]
    assert len(parse_scene(d).lights) == 2
    d["light"] = [1, 1, 1]
    with pytest.raises(SceneError, match="not both"):
        parse_scene(d)
    d = mutate(("light",), KeyError)
    d["lights"] = [{"position": [0, 0, 1]}] * 5
    with pytest.raises(SceneError, match="1 to 4"):
        parse_scene(d)


def test_defaults():
    s = parse_scene(copy.deepcopy(GOOD))
    assert s.effects == ("diffuse", "shadows", "highlights")
    assert (s.ambient, s.diffuse, s.shadow_background, s.shadow_sphere_diffuse) == (0.2, 0.8, 0.5, 0.0)
    assert s.background == (0, 0, 0)
    assert all((sp.ks, sp.n, sp.ka, sp.kd) == (0.0, 1, 0.2, 0.8) for sp in s.spheres)
    d = copy.deepcopy(GOOD)
    d["ambient"] = 0.5
    d["spheres"][1]["ka"] = 0.1
    s = parse_scene(d)
    assert [sp.ka for sp in s.spheres] == [0.5, 0.1, 0.5]


def test_out_of_profile_range_is_refused_naming_the_value():
    with pytest.raises(SceneError, match=r"spheres\[0\]\.center\[0\]: 30001 is outside"):
        compile_scene(parse_scene(mutate(("spheres", 0, "center"), [30001, 0, 0])))
    with pytest.raises(SceneError, match=r"spheres\[0\]\.radius: .*resolution"):
        compile_scene(parse_scene(mutate(("spheres", 0, "radius"), 0.0001)))
    compile_scene(parse_scene(mutate(("spheres", 0, "center"), [30000, -30000, 30000])))


def test_unknown_bundled_name_and_bad_json(tmp_path):
    with pytest.raises(SceneError, match="no bundled scene"):
        load_scene("no-such-scene")
    f = tmp_path / "broken.json"
    f.write_text('{"width": 3,')
    with pytest.raises(SceneError, match="not valid JSON"):
        load_scene(str(f))
    f.write_text('{"width": 3, "height": 3, "viewer": [0, 0, NaN], "light": [0, 0, 1]}')
    with pytest.raises(SceneError, match="viewer\\[2\\]: must be finite"):
        load_scene(str(f))
