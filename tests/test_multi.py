"""Many boards, one image (fixray.multi): rows dealt across devices are the single device's
image, bit for bit; a device that dies mid-frame costs time, not the image; only when every
device fails is the render a failure (exit 3, OUT.partial.png); devices of different
profiles are refused before the scene is sent."""

from __future__ import annotations

import json
import os
import signal

import numpy as np
import pytest
from PIL import Image

from fixray.cli import main
from fixray.devices import open_link, qemu
from fixray.errors import LinkError, SceneError
from fixray.multi import render_many
from fixray.scene import load_scene
from conftest import render_on, require_tools, session_on


@pytest.fixture(scope="module")
def demo():
    return load_scene("demo")


@pytest.fixture(scope="module")
def single(demo):
    on = session_on("sim")
    try:
        return render_on(next(on), demo)
    finally:
        on.close()


def _recording_opener(links):
    def opener(name, baudrate=None):
        link = open_link(name, baudrate=baudrate)
        links.append(link)
        return link
    return opener


@pytest.mark.parametrize("n", [2, 4])
def test_n_devices_give_the_single_device_image(demo, single, n):
    devices = ["sim"] + ["sim:asan" if k == 1 else "sim-tcp" if k == 2 else "usb-sim"
                         for k in range(1, n)]
    res = render_many(demo, devices)
    assert np.array_equal(res.image, single)
    assert sum(s.rows for s in res.shares) == demo.height
    assert not res.dropped


def test_rows_are_shared_out_as_the_work_goes(demo):
    """Every device renders part of the frame; none is handed it all up front."""
    res = render_many(demo, ["sim", "sim-tcp"])
    assert all(0 < s.rows < demo.height for s in res.shares), [s.rows for s in res.shares]


def test_mixed_kinds_give_the_single_device_image(demo, single):
    require_tools("FIXRAY_REQUIRE_BOARDS", qemu.missing_tools("microbit"), "qemu-microbit")
    res = render_many(demo, ["sim", "qemu-microbit", "usb-sim"])
    assert np.array_equal(res.image, single)
    assert {s.board for s in res.shares} == {"posix", "microbit"}


def test_a_device_killed_mid_frame_costs_time_not_the_image(demo, single):
    links = []

    def kill_after_a_few(i, lines):
        if i == 1 and lines == 5:
            os.kill(links[1].proc.pid, signal.SIGKILL)

    res = render_many(demo, ["sim", "sim-tcp"], open_link=_recording_opener(links),
                      on_line=kill_after_a_few, timeout=0.5, retries=1)
    assert np.array_equal(res.image, single)
    (dropped,) = res.dropped
    assert dropped.device == "sim-tcp" and dropped.dropped
    assert res.shares[0].rows + dropped.rows == demo.height


def test_every_device_killed_is_a_failure_with_the_rows_received(demo, single):
    links = []

    def kill(i, lines):
        if lines == 3:
            os.kill(links[i].proc.pid, signal.SIGKILL)

    with pytest.raises(LinkError, match="every device failed") as ei:
        render_many(demo, ["sim", "sim-tcp"], open_link=_recording_opener(links),
                    on_line=kill, timeout=0.5, retries=1)
    img, have = ei.value.partial
    assert 0 < have.sum() < demo.height
    assert np.array_equal(img[have], single[have])   # what arrived is right


def test_different_profiles_are_refused_before_the_scene_is_sent(demo):
    with pytest.raises(SceneError, match=r"sim \(fx64\), sim:fx32-12 \(fx32-12\)"):
        render_many(demo, ["sim", "sim:fx32-12"])


def run(capsys, *argv):
    rc = main(list(argv))
    cap = capsys.readouterr()
    assert "Traceback" not in cap.out + cap.err
    return rc, cap.out, cap.err.strip()


def test_cli_deals_rows_and_reports_each_device(tmp_path, capsys, single):
    out, stats = tmp_path / "d.png", tmp_path / "s.json"
    rc, text, err = run(capsys, "render", "demo", "-d", "sim", "-d", "sim-tcp", "-o", str(out),
                        "--stats-json", str(stats), "--check")
    assert rc == 0, err
    assert np.array_equal(np.asarray(Image.open(out).convert("RGB")), single)
    assert "  sim (posix): " in text and "  sim-tcp (posix): " in text and "lines/s" in text
    s = json.loads(stats.read_text())
    assert [d["device"] for d in s["per_device"]] == ["sim", "sim-tcp"]
    assert sum(d["rows"] for d in s["per_device"]) == 240
    assert all(d["link_bytes"] > 0 and d["device_ticks"] > 0 for d in s["per_device"])
    assert s["accuracy"]["psnr_db"] > 80


def test_cli_drops_a_dead_port_and_says_so(tmp_path, capsys, single):
    out = tmp_path / "d.png"
    rc, text, err = run(capsys, "render", "demo", "-d", "sim", "-d", str(tmp_path / "no-port"),
                        "-o", str(out))
    assert rc == 0, err
    assert np.array_equal(np.asarray(Image.open(out).convert("RGB")), single)
    assert "no-port" in text and "dropped: cannot open" in text


def test_cli_every_device_dead_is_exit_3_with_a_partial_image(tmp_path, capsys):
    out = tmp_path / "d.png"
    rc, text, err = run(capsys, "render", "demo", "-d", str(tmp_path / "a"), "-d",
                        str(tmp_path / "b"), "-o", str(out))
    assert rc == 3 and "every device failed" in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_cli_mismatched_profiles_exit_2(tmp_path, capsys):
    rc, _, err = run(capsys, "render", "demo", "-d", "sim", "-d", "sim:fx32-12", "-o",
                     str(tmp_path / "x.png"))
    assert rc == 2 and "different number profiles" in err
    assert not (tmp_path / "x.png").exists()


def test_the_uno_shares_a_frame_with_the_host_build_of_its_limits():
    from fixray.devices import simavr

    require_tools("FIXRAY_REQUIRE_AVR", simavr.missing_tools(), "simavr-uno")
    scene = load_scene("uno4")
    on = session_on("sim:uno")
    try:
        alone = render_on(next(on), scene)
    finally:
        on.close()
    res = render_many(scene, ["simavr-uno", "sim:uno"])
    assert np.array_equal(res.image, alone)
    assert res.shares[0].board == "uno" and res.shares[0].rows > 0


def test_a_port_given_twice_is_a_usage_error(demo):
    from fixray.errors import UsageError

    with pytest.raises(UsageError, match="given twice"):
        render_many(demo, ["/dev/ttyACM7", "/dev/ttyACM7"])


def test_the_multi_device_figures_are_in_the_docs():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "performance.md").read_text()
    assert "<!-- bench-multi:begin (generated by `make bench-multi`) -->" in text
    assert "| 4 (one killed half-way) |" in text


def test_the_api_takes_a_list_of_devices(single):
    import fixray

    res = fixray.render("demo", ["sim", "sim-tcp"], check=True)
    assert isinstance(res, fixray.SharedResult)
    assert np.array_equal(res.image, single) and res.image.dtype == np.uint8
    assert [s.device for s in res.shares] == ["sim", "sim-tcp"] and not res.dropped
    assert res.accuracy == fixray.metrics(res.image, fixray.reference("demo").image)


def test_cli_multi_to_stdout_keeps_the_summary_off_the_image(tmp_path, single):
    import io
    import subprocess
    import sys

    got = subprocess.run([sys.executable, "-m", "fixray", "render", "demo", "-d", "sim", "-d",
                          "sim-tcp", "-o", "-"], capture_output=True, timeout=120)
    assert got.returncode == 0, got.stderr
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(got.stdout)).convert("RGB")), single)
    assert b"  sim-tcp (posix): " in got.stderr


@pytest.mark.parametrize("mode", ["reset-loop", "ack-flood-render"])
def test_cli_drops_a_device_that_fails_mid_frame_and_keeps_the_image(tmp_path, capsys, mode):
    """A device that resets on every RENDER without recovering, or talks without sending
    a line (tests/hostile_device.py), next to a good one: exit 0, the good one's image,
    the drop named in the summary and the stats."""
    from test_hostile import hostile

    scene = load_scene("shadows")   # within the hostile device's 256-pixel width
    on = session_on("sim")
    try:
        alone = render_on(next(on), scene)
    finally:
        on.close()
    out, stats = tmp_path / "s.png", tmp_path / "s.json"
    with hostile(mode) as url:
        rc, text, err = run(capsys, "render", "shadows", "-d", "sim", "-d", url, "-o", str(out),
                            "--timeout", "0.5", "--retries", "1", "--stats-json", str(stats))
    assert rc == 0, err
    assert np.array_equal(np.asarray(Image.open(out).convert("RGB")), alone)
    assert f"  {url} (hostile): " in text and "dropped: " in text
    blocks = json.loads(stats.read_text())["per_device"]
    assert blocks[0]["dropped"] is None and blocks[1]["dropped"]
    assert blocks[0]["rows"] + blocks[1]["rows"] == scene.height
