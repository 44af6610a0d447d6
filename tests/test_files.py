"""Hostile files and options: scene files that are too deep, too big, not UTF-8, with huge
numbers or duplicate keys; output paths that are directories, unwritable, too long, FIFOs
or symlinks; option values that are nan or negative. Each ends in its documented status
with one line naming the culprit, no traceback, and no file left half-written."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading

import numpy as np
import pytest

from fixray import outputs
from fixray.cli import main
from fixray.compare import load_rgb

GOOD = {"width": 16, "height": 12, "viewer": [8, 6, 50], "light": [0, 0, 60],
        "spheres": [{"center": [8, 6, 5], "radius": 4, "color": [200, 10, 10]}]}


def run(capsys, *argv):
    rc = main([str(a) for a in argv])
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err + cap.out
    err = cap.err.strip()
    assert len(err.splitlines()) <= 1, err
    return rc, err


def scene_bytes(tmp_path, data: bytes):
    p = tmp_path / "s.json"
    p.write_bytes(data)
    return p


def good_with(**kv) -> bytes:
    return json.dumps({**GOOD, **kv}).encode()


@pytest.mark.parametrize("data, message", [
    (b"[" * 1000 + b"]" * 1000, "s.json: nested deeper than 16 levels at byte 16"),
    (good_with()[:-1] + b', "ambient": ' + b"9" * 400 + b"}",
     "ambient: a 400-digit integer (999999999999...) is out of range"),
    (good_with()[:-1] + b', "ambient": ' + b"9" * 5000 + b"}",
     "ambient: a 5000-digit integer (999999999999...) is out of range"),
    (b'{"width": "\xe9"}', "s.json: not UTF-8 text (byte 11 is 0xe9)"),
    ('{"width": 16}'.encode("utf-16"), "s.json: not UTF-8 text (byte 0 is 0xff)"),
    (b'{"width": 16, "height": 12, "width": 17}', "width: duplicate key"),
    (good_with(width="x" * 1_000_000), 'width: must be an integer, not "' + "x" * 40 + '..."'),
    (good_with(spheres=[0] * 65536), "spheres: 65536 spheres exceed the format's limit of 65535"),
    (good_with(viewer=[8, 6, 1e400]), "viewer[2]: must be finite"),
    (good_with(spheres=[{"center": [30000.001, 0, 0], "radius": 1, "color": [1, 1, 1]}]),
     "spheres[0].center[0]: 30000.001 is outside the profile's range of ±30000"),
])
def test_bad_scene_files_are_status_2_naming_the_field_or_byte(capsys, tmp_path, monkeypatch,
                                                              data, message):
    monkeypatch.chdir(tmp_path)
    scene_bytes(tmp_path, data)
    rc, err = run(capsys, "render", "s.json", "-o", "r.png")
    assert rc == 2
    assert err == f"fixray: {message}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]


def test_scene_file_size_is_checked_before_it_is_parsed(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    p = tmp_path / "big.json"
    with open(p, "wb") as f:
        f.truncate((16 << 20) + 1)   # sparse: nothing is written, it is only large
    rc, err = run(capsys, "render", "big.json")
    assert rc == 2 and err == "fixray: big.json: larger than the 16 MiB a scene file may be"


def test_long_scene_names_are_quoted_short(capsys):
    rc, err = run(capsys, "render", "a" * 5000)
    assert rc == 2 and len(err) < 400 and "'" + "a" * 40 + "..." in err


@pytest.mark.parametrize("opt, value", [
    ("--timeout", "nan"), ("--timeout", "-1"), ("--timeout", "inf"), ("--timeout", "0"),
    ("--timeout", "x"), ("--retries", "-1"), ("--retries", "1.5"), ("--baud", "0"),
    ("--baud", "-9600"), ("--baud", "nan"),
])
def test_device_options_are_range_checked(capsys, opt, value):
    rc, err = run(capsys, "render", "flat", opt, value)
    assert rc == 1
    assert err.startswith(f"fixray render: argument {opt}: ") and value in err


@pytest.mark.parametrize("target", ["DIR", ".", "/", "/proc/x.png", "/proc/version",
                                    "x" * 300 + ".png", "NAME_FOR_PARTIAL"])
def test_bad_output_paths_are_refused_before_the_render(capsys, tmp_path, monkeypatch, target):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "DIR").mkdir()
    if target == "NAME_FOR_PARTIAL":   # fits NAME_MAX, but OUT.partial.png does not
        target = "p" * 250 + ".png"
    before = sorted(os.listdir(tmp_path))
    # the device is one that cannot exist: a refusal must come before it is opened
    rc, err = run(capsys, "render", "flat", "-o", target, "--device", "/nonexistent/tty")
    assert rc == 2
    assert err.startswith("fixray: cannot write ") and ": " in err[len("fixray: "):]
    assert sorted(os.listdir(tmp_path)) == before and not os.listdir(tmp_path / "DIR")


@pytest.mark.parametrize("opt", ["--stats-json", "--diff"])
def test_unwritable_stats_and_diff_paths_are_refused_before_the_render(capsys, tmp_path, opt):
    path = "/proc/s.png" if opt == "--diff" else "/proc/s.out"   # --diff's is an image
    rc, err = run(capsys, "render", "flat", "-o", tmp_path / "x.png", opt, path,
                  "--device", "/nonexistent/tty")
    assert rc == 2 and err.startswith(f"fixray: cannot write {path}: ")
    assert os.listdir(tmp_path) == []


def test_render_budget_counts_lines_retries_and_link_time():
    from fixray.deadline import render_budget, request_budget

    # 240 lines of 966 bytes at 115200 baud: 2 x 231840 x 10 / 115200 s of link
    b = render_budget(240, 966, 3.0, 3, 115200)
    assert b.seconds == pytest.approx((240 + 4) * 3.0 + 2 * 240 * 966 * 10 / 115200)
    assert str(request_budget(3.0, 3, 0, None)) == "12 s (4 tries x 3 s)"   # README's example


def test_output_through_a_symlink_replaces_its_target(capsys, tmp_path):
    (tmp_path / "real.png").write_bytes(b"old")
    (tmp_path / "link.png").symlink_to("real.png")
    rc, err = run(capsys, "reference", "flat", "-o", tmp_path / "link.png")
    assert rc == 0, err
    assert (tmp_path / "link.png").is_symlink()
    assert load_rgb(tmp_path / "real.png").shape == (150, 200, 3)
    assert sorted(os.listdir(tmp_path)) == ["link.png", "real.png"]


def test_output_to_a_fifo_is_written_in_place(capsys, tmp_path):
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    rc, err = run(capsys, "reference", "flat", "-o", fifo)
    reader.join(timeout=30)
    assert rc == 0, err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)   # still a FIFO, not a regular file
    assert got and got[0].startswith(b"\x89PNG")
    assert os.listdir(tmp_path) == ["pipe.png"]


def test_a_failed_write_leaves_no_temp_file_and_the_old_file(tmp_path):
    p = tmp_path / "x.png"
    p.write_bytes(b"old")

    def broken(f):
        f.write(b"half")
        raise OSError(28, "No space left on device")
    with pytest.raises(outputs.OutputError, match=r"cannot write .*x.png: No space left"):
        outputs.write(p, broken)
    assert p.read_bytes() == b"old" and os.listdir(tmp_path) == ["x.png"]


def test_concurrent_renders_to_one_output_leave_a_whole_image(tmp_path):
    """Each writer has its own temp file: whichever rename comes last, the file is one
    whole PNG (with one shared temp name, 3 tries in 6 left an undecodable file)."""
    out = tmp_path / "same.png"
    cmd = [sys.executable, "-m", "fixray", "reference", "demo", "-o", str(out)]
    for _ in range(3):
        procs = [subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
                 for _ in range(2)]
        for p in procs:
            _, err = p.communicate(timeout=120)
            assert p.returncode == 0, err
        img = load_rgb(out)
        assert img.shape == (240, 320, 3) and np.asarray(img).any()
        assert os.listdir(tmp_path) == ["same.png"]
