"""The host survives a hostile device: every misbehaviour of tests/hostile_device.py (a small
program speaking the real protocol over TCP, not the simulator) ends in status 3 with one
line naming what the device did, no traceback, the lines it did send in OUT.partial.png,
and no other file. Time is bounded in the deadline's own terms: the message names the
bound that ended the session (a request's tries x timeout, a render's passes), and the test
checks it is the one the options imply, never the wall clock."""

from __future__ import annotations

import json
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from fixray.cli import main
from fixray.compare import load_rgb
from fixray.deadline import request_budget
from fixray.errors import LinkError
from fixray.devices import open_link
from fixray.scene import load_scene
from fixray.session import Session

HOSTILE = Path(__file__).with_name("hostile_device.py")
TIMEOUT, RETRIES = 0.5, 1   # 0.5 s: room for a loaded machine between a request and its answer
OPTS = ["--timeout", str(TIMEOUT), "--retries", str(RETRIES)]
SCENE = {"width": 16, "height": 8, "viewer": [8, 4, 50], "light": [0, 0, 60],
         "spheres": [{"center": [8, 4, 5], "radius": 3, "color": [200, 10, 10]}]}

pytestmark = pytest.mark.timeout(60)   # a safety net: the assertions are on causes


@contextmanager
def hostile(mode: str, delay: float | None = None, pty: bool = False):
    args = [sys.executable, str(HOSTILE), mode] + (["--delay", str(delay)] if delay else []) \
        + (["--pty"] if pty else [])
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline().split()
        assert line and line[0] == "hostile:", line
        yield line[1]
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()


@pytest.fixture
def scene_file(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(json.dumps(SCENE))
    return p


def run(capsys, *argv):
    rc = main(list(argv))
    cap = capsys.readouterr()
    err = cap.err.strip()
    assert "Traceback" not in cap.err + cap.out
    assert len(err.splitlines()) <= 1, err
    return rc, err, cap.out


def render(capsys, mode, scene_file, tmp_path, *extra, delay=None):
    out = tmp_path / "out" / "x.png"
    with hostile(mode, delay) as url:
        rc, err, _ = run(capsys, "render", str(scene_file), "-o", str(out), "--device", url,
                         *OPTS, *extra)
    files = sorted(p.name for p in out.parent.iterdir()) if out.parent.exists() else []
    return rc, err, out, files


def request_deadline(nbytes_of_request: int = 0) -> str:
    """The deadline the host computes for a request on a link without a baud rate."""
    return str(request_budget(TIMEOUT, RETRIES, 0, None))


def partial_rows(out: Path) -> np.ndarray:
    """Which rows of OUT.partial.png hold the device's colours (the rest are magenta)."""
    img = load_rgb(out.with_name(out.stem + ".partial.png"))
    return np.array([not (img[r] == (255, 0, 255)).all() for r in range(img.shape[0])])


def test_honest_hostile_device_renders(capsys, scene_file, tmp_path):
    """The control: the fake device's protocol is right, so every failure below is the
    behaviour under test, not a bug of the double."""
    rc, err, out, files = render(capsys, "honest", scene_file, tmp_path)
    assert rc == 0, err
    assert files == ["x.png"]
    img = load_rgb(out)
    assert [tuple(img[r, 0]) for r in range(8)] == [((r * 37) & 255, 100, 200) for r in range(8)]


@pytest.mark.parametrize("mode, kept", [
    ("ack-flood-hello", "ACK"),
    ("ack-trickle", "ACK"),   # one ACK every 0.05 s: silence never lasts a timeout
    ("garbage-hello", "over-long frames (over 12380 bytes)"),
])
def test_talking_without_answering_hello_is_cut_off_at_the_request_deadline(
        capsys, scene_file, tmp_path, mode, kept):
    rc, err, out, files = render(capsys, mode, scene_file, tmp_path)
    assert rc == 3
    assert err.startswith(f"fixray: device kept sending {kept} (")
    assert err.endswith(f"but no answer at HELLO within the request's deadline of "
                        f"{request_deadline()}")
    assert files == []   # nothing received, nothing written


def test_ack_flood_during_upload(capsys, scene_file, tmp_path):
    rc, err, out, files = render(capsys, "ack-flood-upload", scene_file, tmp_path)
    assert rc == 3
    assert err == (f"fixray: device kept sending ACK ({err.split('(')[1].split(')')[0]}) but "
                   f"no answer at scene header within the request's deadline of "
                   f"{request_deadline()}")
    assert files == []


@pytest.mark.parametrize("mode, field", [
    ("hello-short", "HELLO.length: 2 bytes, at least 17 needed"),
    ("hello-strlen", "HELLO.profile_name: a string of 200 bytes runs past the body's end"),
    ("hello-coord-frac", "HELLO.coord_frac: 255 is outside 0..16"),
    ("hello-coef-frac", "HELLO.coef_frac: 200 is outside 0..29"),
    ("hello-rx-max", "HELLO.rx_max: 10 is outside 87..65535"),   # absurd limits: the device's fault
    ("hello-max-width", "HELLO.max_width: 0 is outside 1..4096"),
    ("ack-short", "ACK.length: 1 bytes, at least 3 needed"),
    ("error-short", "ERROR.length: 2 bytes, at least 6 needed"),
])
def test_malformed_messages_are_protocol_errors_naming_the_field(
        capsys, scene_file, tmp_path, mode, field):
    rc, err, out, files = render(capsys, mode, scene_file, tmp_path)
    assert rc == 3
    assert f"device kept sending malformed {field}" in err
    # counted like a corrupt frame: one per try, then the request's deadline
    assert f"({RETRIES + 1} times)" in err and err.endswith(request_deadline())
    assert files == []


def test_device_strings_are_sanitized(capsys):
    with hostile("hello-escape") as url:
        rc, err, outtext = run(capsys, "info", "--device", url, *OPTS)
    assert rc == 0, err
    assert "\x1b" not in outtext and "\x07" not in outtext
    assert "?[2J?]0;pwned?" in outtext


@pytest.mark.parametrize("mode, kept, rows_in", [
    ("ack-flood-render", "ACK", 0),
    ("bad-rows", "LINE frames of rows or formats not asked for", 0),
    ("same-row", "LINE frames of rows already received", 1),
    ("done-short", "malformed DONE.length: 3 bytes, at least 21 needed", 0),
    ("reset-loop", "boot HELLO (device resets)", 0),
    ("giant-frame", "over-long frames (over 794 bytes)", 7),  # 4 + 2 + 1 lines, then no more
])
def test_talking_without_progress_mid_render_is_cut_off_with_the_partial_image(
        capsys, scene_file, tmp_path, mode, kept, rows_in):
    rc, err, out, files = render(capsys, mode, scene_file, tmp_path)
    assert rc == 3
    # the bound: retries + 1 passes in a row, each ended by one timeout without a new line
    assert err.startswith(f"fixray: device kept sending {kept} (")
    assert f"but no missing line in {RETRIES + 1} passes at line" in err
    if rows_in:
        assert files == ["x.partial.png"]
        assert partial_rows(out).sum() == rows_in
        assert f"; {rows_in}/8 lines saved to {out.with_name('x.partial.png')}" in err
    else:
        assert files == [] and err.endswith(f"no lines received, {out} not written")


def test_giant_frame_leaves_the_buffer_bounded(scene_file):
    """A frame that never ends is dropped as it comes, not piled up: the receive buffer
    never holds more than the largest frame plus one read."""
    scene = load_scene(str(scene_file))
    with hostile("giant-frame") as url, open_link(url) as link:
        sess = Session(link.port, timeout=TIMEOUT, retries=RETRIES)
        sess.load_scene(scene)
        biggest = 0
        feed = sess._feed

        def watch(chunk):
            nonlocal biggest
            feed(chunk)
            biggest = max(biggest, len(sess.buf))
        sess._feed = watch
        with pytest.raises(LinkError, match="over-long frames") as ei:
            sess.render(scene)
    assert sess.stats.oversize >= RETRIES + 1
    assert sess.stats.bytes_in > 50 * sess.max_frame   # it really sent a flood
    assert biggest <= sess.max_frame + 65536
    img, have = ei.value.partial
    assert have.sum() == 7


def test_disconnect_mid_render_saves_the_lines_received(capsys, scene_file, tmp_path):
    rc, err, out, files = render(capsys, "disconnect", scene_file, tmp_path)
    assert rc == 3
    assert err.startswith("fixray: reading from the device failed: ")
    assert files == ["x.partial.png"] and partial_rows(out).sum() == 4
    assert partial_rows(out)[:4].all()


def test_slow_progress_ends_at_the_render_deadline(scene_file):
    """One new line per pass, each a little late, then chatter: every pass progresses, so
    only the render's overall deadline ends it, and the error says it was that one."""
    scene = load_scene(str(scene_file))
    # a pass lasts at least delay + timeout (the chatter does not extend it), so 8 of them
    # take 8 x 0.55 s > the budget of (8 + 2) x 0.4 s whatever the load; and the line
    # comes 0.25 s before the timeout, so load does not make a pass idle either
    timeout = 0.4
    with hostile("slow-progress", delay=0.15) as url, open_link(url) as link:
        sess = Session(link.port, timeout=timeout, retries=RETRIES)
        sess.load_scene(scene)
        with pytest.raises(LinkError, match="the render did not finish within its deadline") as ei:
            sess.render(scene)
    budget = sess.render_budget(scene)
    assert ei.value.deadline == budget
    assert budget.seconds == pytest.approx((8 + RETRIES + 1) * timeout)
    img, have = ei.value.partial
    assert 0 < have.sum() < 8 and have[:have.sum()].all()   # in order, one a pass


def test_tcp_link_reads_what_has_arrived(scene_file):
    """A TCP link is read in chunks, not byte by byte (pyserial's socket in_waiting is 0
    or 1): reads are counted against the bytes they bring."""
    scene = load_scene(str(scene_file))
    with hostile("honest") as url, open_link(url) as link:
        reads = []
        real = link.port.read

        def counted(n=1):
            data = real(n)
            reads.append(len(data))
            return data
        link.port.read = counted
        sess = Session(link.port, timeout=TIMEOUT, retries=RETRIES)
        sess.load_scene(scene)
        sess.render(scene)
    got = [n for n in reads if n]
    assert sum(got) == sess.stats.bytes_in
    assert len(got) * 8 < sum(got)   # ~10 frames of up to 100 bytes: a handful of reads


def test_first_request_ends_a_partial_frame_left_in_the_device():
    """Bytes a previous host left in the device without a delimiter would swallow the
    next request; the leading 0x00 ends them, so HELLO is answered at the first try."""
    from conftest import device_name

    if device_name() not in ("sim", "sim-tcp"):
        pytest.skip("needs the simulated device")   # the assertion is on the real firmware
    with open_link(device_name()) as link:
        Session(link.port, timeout=2.0).hello()   # takes the boot HELLO out of the way
        link.port.write(b"\x11\x22\x33" * 20)   # half a frame, no delimiter
        link.port.flush()
        sess = Session(link.port, timeout=2.0, retries=1)
        sess.hello()
        assert sess.stats.timeouts == 0 and sess.stats.retransmits == 0


@pytest.mark.parametrize("mode, want", [
    ("honest", 0), ("ack-flood-hello", 3), ("hello-coord-frac", 3), ("bad-rows", 3),
    ("giant-frame", 3)])
def test_the_same_behaviours_on_a_pty(capsys, scene_file, tmp_path, mode, want):
    """A serial port (pyserial's POSIX handler) instead of a socket: the same ends."""
    out = tmp_path / "x.png"
    with hostile(mode, pty=True) as port:
        rc, err, _ = run(capsys, "render", str(scene_file), "-o", str(out), "--device", port,
                         *OPTS)
    assert rc == want, err
    if want:
        assert err.startswith("fixray: device kept sending ")
        assert not out.exists()
