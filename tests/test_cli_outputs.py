"""The CLI's conveniences: `-o -`, the image format from the extension, --min-psnr implying
--check, --stats-json on success and on failure, the ports header, the help texts."""

import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from conftest import device_name
from fixray import __version__, reference
from fixray.cli import main
from fixray.compare import load_rgb, metrics
from fixray.scene import load_scene

NO_DEVICE = "/nonexistent/tty"   # opening it fails: anything refused before is refused early


def run(capsys, *argv):
    rc = main([str(a) for a in argv])
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err + cap.out
    return rc, cap.out, cap.err.strip()


def test_dash_writes_the_png_to_stdout_and_the_summary_to_stderr(tmp_path):
    p = subprocess.run([sys.executable, "-m", "fixray", "render", "flat", "-o", "-",
                        "-d", device_name()], capture_output=True, cwd=tmp_path, timeout=120)
    assert p.returncode == 0, p.stderr
    with Image.open(io.BytesIO(p.stdout)) as im:
        assert im.format == "PNG"
        img = np.asarray(im.convert("RGB"))
    assert np.array_equal(img, reference.render(load_scene("flat")))   # flat: exact
    assert b"200x150 from" in p.stderr
    assert os.listdir(tmp_path) == []   # no file named '-'


@pytest.mark.parametrize("ext,fmt", [(".png", "PNG"), (".ppm", "PPM"), (".bmp", "BMP"),
                                     (".tif", "TIFF"), (".TIFF", "TIFF")])
def test_the_extension_picks_the_format(capsys, tmp_path, ext, fmt):
    out = tmp_path / f"flat{ext}"
    rc, _, err = run(capsys, "render", "flat", "-o", out, "-d", device_name())
    assert rc == 0, err
    with Image.open(out) as im:
        assert im.format == fmt
    assert np.array_equal(load_rgb(out), reference.render(load_scene("flat")))


@pytest.mark.parametrize("opt", ["-o", "--diff"])
def test_an_unknown_extension_is_a_usage_error_before_the_device(capsys, tmp_path, opt):
    argv = ["render", "flat", "-d", NO_DEVICE, "-o", tmp_path / "x.png"]
    argv += [opt, tmp_path / "x.jpg"]
    rc, _, err = run(capsys, *argv)
    assert rc == 1   # not 3: the device was never opened
    assert err == f"fixray: {tmp_path / 'x.jpg'}: unknown image format '.jpg' (known: .png, " \
                  f".ppm, .bmp, .tif, .tiff, or '-' for PNG on stdout)"
    assert os.listdir(tmp_path) == []


def test_reference_follows_the_extension_too(capsys, tmp_path):
    rc, _, err = run(capsys, "reference", "flat", "-o", tmp_path / "r.bmp")
    assert rc == 0, err
    with Image.open(tmp_path / "r.bmp") as im:
        assert im.format == "BMP"
    assert run(capsys, "reference", "flat", "-o", tmp_path / "r.gif")[0] == 1


def test_min_psnr_implies_check(capsys, tmp_path):
    """rgb565 loses the low bits on the link: far below 60 dB, so --min-psnr 60 alone
    must measure it and fail with status 1 (it used to be ignored without --check)."""
    out = tmp_path / "d.png"
    rc, stdout, err = run(capsys, "render", "demo", "-o", out, "--format", "rgb565",
                          "--min-psnr", "60", "-d", device_name())
    assert rc == 1
    assert "accuracy vs float64 reference: PSNR" in stdout
    psnr = metrics(load_rgb(out), reference.render(load_scene("demo")))["psnr_db"]
    assert err == f"fixray: PSNR {psnr:.2f} dB is below --min-psnr 60.0"


def test_stats_json_holds_accuracy_scene_output_and_version(capsys, tmp_path):
    scene_file = tmp_path / "my.json"
    from importlib import resources

    scene_file.write_text((resources.files("fixray") / "scenes" / "diffuse.json").read_text())
    out, stats = tmp_path / "o.png", tmp_path / "s.json"
    rc, _, err = run(capsys, "render", scene_file, "-o", out, "--check", "--stats-json",
                     stats, "-d", device_name())
    assert rc == 0, err
    s = json.loads(stats.read_text())
    ref = reference.render(load_scene(str(scene_file)))
    assert s["accuracy"] == json.loads(json.dumps(metrics(load_rgb(out), ref)))
    scene = load_scene(str(scene_file))
    assert s["scene"] == {"name": "my", "path": str(scene_file),
                          "bytes": scene_file.stat().st_size, "width": scene.width,
                          "height": scene.height, "spheres": len(scene.spheres),
                          "lights": len(scene.lights), "effects": list(scene.effects)}
    assert (s["output"], s["version"], s["exit_status"], s["error"]) == \
        (str(out), __version__, 0, None)
    assert s["device_ticks"] > 0 and s["lines"] == s["height"]


def test_stats_json_is_written_when_the_render_fails(capsys, tmp_path):
    stats = tmp_path / "s.json"
    rc, _, err = run(capsys, "render", "flat", "-o", tmp_path / "x.png", "--stats-json",
                     stats, "-d", NO_DEVICE)
    assert rc == 3
    s = json.loads(stats.read_text())
    assert s["exit_status"] == 3 and f"fixray: {s['error']}" == err
    assert s["error"].startswith(f"cannot open {NO_DEVICE}")
    assert (s["scene"]["name"], s["output"], s["version"]) == ("flat", str(tmp_path / "x.png"),
                                                               __version__)
    assert sorted(os.listdir(tmp_path)) == ["s.json"]   # no image, no partial


def test_ports_has_a_header_row(capsys, monkeypatch):
    from serial.tools import list_ports, list_ports_common

    from fixray.devices.usb import listing

    port = list_ports_common.ListPortInfo("/dev/ttyACM7")
    port.vid, port.pid, port.serial_number, port.description = 0x2E8A, 0x000A, "E66", "Pico"
    monkeypatch.setattr(list_ports, "comports", lambda: [port])
    monkeypatch.setattr(listing, "usb_rows", lambda: ([], None))
    rc, out, _ = run(capsys, "ports")
    assert rc == 0
    head, row = out.splitlines()
    assert head.split() == ["DEVICE", "VID:PID", "SERIAL", "DESCRIPTION"]
    assert row.split() == ["/dev/ttyACM7", "2e8a:000a", "E66", "Pico"]
    assert row.index("2e8a") == head.index("VID:PID")   # the columns line up


@pytest.mark.parametrize("command,words", [("reference", "float64 reference"),
                                           ("compare", "PSNR")])
def test_reference_and_compare_describe_themselves(capsys, command, words):
    rc, out, _ = run(capsys, command, "--help")
    assert rc == 0
    description = out.split("\n\n")[1]   # argparse: usage, then the description
    assert words in " ".join(description.split())


def test_a_reader_that_goes_away_ends_it_quietly():
    """`fixray info | head`: stdout's reader closes first; no traceback, exit 141."""
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-m", "fixray", "info", "--device", "sim"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()
    err = p.stderr.read()
    p.stderr.close()
    assert p.wait(timeout=60) == 141, err
    assert b"Traceback" not in err and b"Exception ignored" not in err, err
