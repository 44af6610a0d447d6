"""Whole renders through the device against the float64 reference, and the CLI around them."""

import json

import numpy as np
import pytest

from conftest import device_name, render_on
from fixray import reference
from fixray.ambiguity import band
from fixray.cli import main
from fixray.compare import load_rgb, metrics
from fixray.scene import bundled_scenes, load_scene, parse_scene

import measured
import pinned

SCENES = bundled_scenes()


def test_suite_covers_what_it_should():
    scenes = [load_scene(n) for n in SCENES]
    assert len(scenes) >= 8
    assert any(s.effects == () for s in scenes)
    for e in ("diffuse", "shadows", "highlights"):
        assert any(e in s.effects for s in scenes)
    assert any(len(s.lights) > 1 for s in scenes)


@pytest.mark.parametrize("name", SCENES)
def test_bundled_scene_matches_reference(session, name):
    scene = load_scene(name)
    img = render_on(session, scene)
    ref = reference.render(scene)
    m = metrics(img, ref)
    if not scene.effects:
        assert m["max_err"] == 0, "flat scenes must match exactly"
    assert m["psnr_db"] >= 50, m
    assert m["over2_pct"] <= 0.05, m
    bad = np.abs(img.astype(int) - ref).max(axis=-1) > 2
    assert not (bad & ~band(scene)).any(), "misclassified pixel outside the band"


@pytest.mark.parametrize("name", sorted(pinned.SCENES))
def test_pinned_scene_matches_reference(session, name):
    """The pinned-semantics scenes (tests/pinned.py: eps at a segment's end, a grazed
    neighbour, ties, inner surfaces, lit counts, clamping): off by at most 2 outside the
    band, exact where flat."""
    scene = parse_scene(pinned.SCENES[name](), name)
    img = render_on(session, scene)
    ref = reference.render(scene)
    err = np.abs(img.astype(int) - ref).max(axis=-1)
    if not scene.effects:
        assert err.max() == 0, "flat scenes must match exactly"
    bad = (err > 2) & ~band(scene)
    assert not bad.any(), f"{int(bad.sum())} pixels off by > 2 outside the band, first {np.argwhere(bad)[0]}"


def test_masked_render_returns_exactly_the_rows_asked_for(session):
    """A RENDER with a row mask on a clean link: exactly the rows whose bit is set, in
    order, each identical to the full render, then DONE; and the device's frames come
    with consecutive sequence numbers."""
    from fixray import protocol as P

    scene = load_scene("demo")
    full = render_on(session, scene)
    gaps = session.stats.seq_gaps
    for row0, rows in ((0, {0, 2, 3, 9, 17}), (100, {100, 107, 108, 115, 116, 139}),
                       (230, {237, 239})):
        count = max(rows) - row0 + 1
        session.send(P.RENDER, P.render_request(row0, count, P.PIX_RGB888, P.COMP_RLE,
                                                window=64, rows=rows))
        got = []
        while True:
            f = session.read_frame()
            assert f is not None, "the device went silent"
            if f.type == P.DONE:
                break
            assert f.type == P.LINE
            line = P.parse_line(f.body)
            got.append(line.row)
            assert np.array_equal(P.decode_pixels(line, scene.width), full[line.row])
        assert got == sorted(rows)
    assert session.stats.seq_gaps == gaps, "the device skipped or repeated a sequence number"


def test_small_window_streams_without_a_stall():
    """A window of 4 lines for 240 rows on a clean link: the host's credit keeps the device
    streaming, so nothing times out and nothing is asked for twice."""
    from conftest import session_on

    scene = load_scene("demo")
    gen = session_on(device_name(), window_limit=4, timeout=3.0)
    sess = next(gen)
    def no_stall(_lines):   # fail at the first stall, not after 60 passes of 3 s
        assert sess.stats.timeouts == 0, "the device ran out of credit and went quiet"

    try:
        assert sess.window(scene.width) == 4
        sess.load_scene(scene)
        res = sess.render(scene, progress=no_stall)
    finally:
        gen.close()
    st = res.stats
    assert (st.timeouts, st.retransmits, st.lines_rerequested) == (0, 0, 0), st
    # the device is never more than the window ahead of the credit it was given, so the
    # credit for all but the first window's rows came in at least this many CREDITs
    assert st.credits_sent >= (scene.height - 4) // 4, st
    assert metrics(res.image, reference.render(scene))["psnr_db"] >= 50


def test_a_host_that_falls_behind_returns_credit_in_one_frame(session):
    """A host busy elsewhere finds the device's whole window of lines waiting: it returns
    their credit in one CREDIT, not one per window // 4 lines back to back (two at once
    overrun a small board's receive ring while it renders a row: the Uno's holds 16 bytes,
    a CREDIT is 11)."""
    import time

    from conftest import session_on
    from fixray import protocol as P

    scene = load_scene("demo")
    gen = session_on(device_name(), window_limit=8, timeout=3.0)
    sess = next(gen)
    port, events = sess.port, []
    real_read, real_send = port.read, sess.send

    def behind(n=1):
        # read only once the device has stopped at its window (its bytes stop growing)
        waiting, t0 = -1, time.monotonic()
        while port.in_waiting != waiting and time.monotonic() - t0 < 2.0:
            waiting = port.in_waiting
            time.sleep(0.02)
        data = real_read(max(n, waiting))
        if data:
            events.append("read")
        return data

    def send(msg_type, body=b""):
        events.append(msg_type)
        return real_send(msg_type, body)

    try:
        assert sess.window(scene.width) == 8
        sess.load_scene(scene)
        port.read, sess.send = behind, send
        res = sess.render(scene)
    finally:
        port.read, sess.send = real_read, real_send
        gen.close()
    assert np.array_equal(res.image, render_on(session, scene))   # every line, intact
    runs = "".join("c" if e == P.CREDIT else "r" if e == "read" else "" for e in events)
    assert res.stats.credits_sent == runs.count("c") > 0, res.stats
    assert "cc" not in runs, "two CREDIT frames with no read between them"


def test_rows_in_any_order_are_identical(session):
    scene = load_scene("demo")
    full = render_on(session, scene)
    sess = session
    from fixray import protocol as P

    for row0, count, comp in ((200, 7, P.COMP_NONE), (0, 1, P.COMP_RLE), (119, 2, P.COMP_RLE)):
        sess.send(P.RENDER, P.render_request(row0, count, P.PIX_RGB888, comp, window=16))
        got = {}
        while True:
            f = sess.read_frame()
            assert f is not None
            if f.type == P.LINE:
                line = P.parse_line(f.body)
                assert line.compress == comp
                got[line.row] = P.decode_pixels(line, scene.width)
            elif f.type == P.DONE:
                break
        assert sorted(got) == list(range(row0, row0 + count))
        for r, px in got.items():
            assert np.array_equal(px, full[r])


def test_cli_render_writes_image_and_stats(tmp_path, capsys):
    out, stats = tmp_path / "demo.png", tmp_path / "stats.json"
    rc = main(["render", "demo", "-o", str(out), "--device", device_name(), "--check",
               "--diff", str(tmp_path / "diff.png"), "--stats-json", str(stats)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "PSNR" in text and "device" in text
    s = json.loads(stats.read_text())
    for key in ("device", "profile", "width", "height", "lines", "link_bytes", "retransmits",
                "device_ticks", "tick_unit", "ticks_per_pixel", "wall_s"):
        assert key in s
    assert (s["width"], s["height"], s["lines"]) == (320, 240, 240)
    # compressed (rle, the default) well below raw RGB888, and every line counted
    assert s["device_ticks"] > 0 and 320 * 240 < s["link_bytes"] < 320 * 240 * 3 / 2
    if device_name() == "sim":   # within 2% of what was measured (make floors)
        assert s["link_bytes"] <= measured.ceiling(measured.get("link_bytes")["demo_sim_rle"])
    img = load_rgb(out)
    assert metrics(img, reference.render(load_scene("demo")))["psnr_db"] >= 50
    assert load_rgb(tmp_path / "diff.png").shape == img.shape


def test_cli_compare_json(tmp_path, capsys):
    scene = load_scene("flat")
    ref_png = tmp_path / "ref.png"
    assert main(["reference", "flat", "-o", str(ref_png)]) == 0
    capsys.readouterr()
    assert main(["compare", str(ref_png), str(ref_png), "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["max_err"] == 0 and m["exact_pct"] == 100.0 and m["psnr_db"] is None
    assert load_rgb(ref_png).shape == (scene.height, scene.width, 3)


def test_cli_info(capsys):
    assert main(["info", "--device", device_name(), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["profile"] == "fx64" and info["limits"]["max_spheres"] >= 8
    assert "rgb888" in info["pixel_formats"]


def test_missing_device_is_exit_3(capsys):
    assert main(["info", "--device", "/dev/fixray-no-such-port"]) == 3
    err = capsys.readouterr().err
    assert "fixray-no-such-port" in err and "Traceback" not in err


def test_silent_device_is_exit_3_and_no_image(tmp_path, capsys):
    out = tmp_path / "x.png"
    # loop:// echoes our own requests back and never answers: a silent device
    rc = main(["render", "flat", "-o", str(out), "--device", "loop://", "--timeout", "0.2",
               "--retries", "2"])
    assert rc == 3
    err = capsys.readouterr().err.strip()
    assert "no reply from device after 2 retries" in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_device_refuses_what_it_cannot_hold(session):
    from fixray.errors import SceneError
    from fixray.scene import parse_scene

    too_many = {"width": 8, "height": 8, "viewer": [4, 4, 10], "light": [0, 0, 10],
                "spheres": [{"center": [i, 0, 1], "radius": 1, "color": [1, 1, 1]}
                            for i in range(session.hello_info.max_spheres + 1)]}
    with pytest.raises(SceneError, match="spheres"):
        session.load_scene(parse_scene(too_many))
    # the width: on this device if it announces less than the format's 4096, and always
    # on the Uno's limits (sim:uno announces 64), so the refusal runs in every CI
    from conftest import session_on
    devices = ["sim:uno"] + ([None] if session.hello_info.max_width < 4096 else [])
    for dev in devices:
        gen = session_on(dev) if dev else None
        sess = next(gen) if gen else session
        try:
            wide = {"width": sess.hello_info.max_width + 1, "height": 1, "viewer": [0, 0, 1],
                    "light": [0, 0, 1]}
            with pytest.raises(SceneError, match="width"):
                sess.load_scene(parse_scene(wide))
        finally:
            if gen:
                gen.close()


def test_device_checks_values_itself(session):
    """Bypassing the host's checks, the device still refuses and names the field."""
    from fixray import protocol as P
    from fixray.errors import DeviceError
    from fixray.scene import compile_scene

    comp = compile_scene(load_scene("demo"))
    session.request(P.SCENE_HEADER, comp.header, P.ACK, "header")
    chunks = comp.sphere_chunks(session.hello_info.rx_max)  # fit any device's buffer
    bad = bytearray(chunks[0])
    bad[2 + 12:2 + 16] = (0).to_bytes(4, "little")  # spheres[0].radius = 0
    with pytest.raises(DeviceError, match=r"spheres\[0\]\.radius"):
        # the device checks the whole scene when its last sphere arrives
        for chunk in [bytes(bad)] + chunks[1:]:
            session.request(P.SCENE_SPHERES, chunk, P.ACK, "spheres")
