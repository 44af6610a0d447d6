"""The link never loses a line: renders through injected faults are bit-identical to a
clean render, a device that resets mid-render is recovered, and a silent or vanished
device fails with status 3 and one line naming where. Runs against the simulated device
(the reset is the firmware's own reboot, so it needs a device this tool can reset)."""

import json
import os
import signal

import numpy as np
import pytest

from conftest import device_name
from fixray import protocol as P
from fixray.cli import main
from fixray.compare import load_rgb
from fixray.errors import LinkError
from fixray.devices.inject import FaultSpec, FaultyPort, InjectSpecError
from fixray.devices import open_link
from fixray.scene import load_scene
from fixray.session import Session

FAULTS = "ber=1e-4,drop=1e-3,garbage=1e-3"
RUNS = int(os.environ.get("FIXRAY_FAULT_RUNS", "50"))
# rgb565 + rle: the compact format (5x fewer bytes than raw), so 2 x 50 renders stay quick
FMT = dict(pixel_format=P.PIX_RGB565, compress=P.COMP_RLE)


@pytest.fixture(scope="module")
def sim_link():
    if device_name() not in ("sim", "sim-tcp"):
        if os.environ.get("FIXRAY_REQUIRE_FAULTS"):
            pytest.fail("fault tests need a device this tool can reset (sim)")
        pytest.skip("fault injection with resets needs the simulated device")
    link = open_link(device_name())
    yield link
    link.close()


@pytest.fixture(scope="module")
def clean(sim_link):
    scene = load_scene("demo")
    sess = Session(sim_link.port, timeout=5.0, **FMT)
    sess.load_scene(scene)
    res = sess.render(scene)
    assert res.stats.retransmits == 0 and res.stats.resyncs == 0
    return scene, res.image


def faulty_render(link, scene, spec):
    port = FaultyPort(link.port, FaultSpec.parse(spec), link.reset, lines=scene.height)
    # a 142-byte upload frame is lost 1 time in 3 at these rates, so 4 losses in a row
    # (the CLI's default 3 retries) happen 1 upload in ~80, and 6 (5 retries) 1 in ~700:
    # over the ~300 upload frames of a test's 50 renders that still failed now and then
    # (one run in about 14 here, in a clean clone's CI run). 11 in a row, 1 in ~177000.
    sess = Session(port, timeout=0.3, retries=10, **FMT)
    sess.load_scene(scene)
    return sess.render(scene), port.counts


def test_faulty_links_give_identical_images(sim_link, clean):
    scene, want = clean
    total_faults = 0
    for seed in range(RUNS):
        res, counts = faulty_render(sim_link, scene, f"{FAULTS},seed={seed}")
        assert np.array_equal(res.image, want), f"seed {seed}: image differs"
        total_faults += counts.bits_flipped + counts.bytes_dropped + counts.garbage_inserted
        assert res.stats.resyncs > 0 and res.stats.lines_rerequested > 0, f"seed {seed}"
    assert total_faults > RUNS * 100  # the faults really happened


def test_device_reset_mid_render_is_recovered(sim_link, clean):
    scene, want = clean
    for seed in range(RUNS):
        res, counts = faulty_render(sim_link, scene, f"{FAULTS},reset=0.5,seed={seed}")
        assert counts.resets == 1
        assert res.stats.resets >= 1, f"seed {seed}: the reset went unnoticed"
        assert np.array_equal(res.image, want), f"seed {seed}: image differs"


def test_reset_fetches_only_missing_lines(sim_link, clean):
    """Without other faults, a reset after half the lines costs about half a frame."""
    scene, want = clean
    res, counts = faulty_render(sim_link, scene, "reset=0.5,seed=1")
    assert counts.resets == 1 and res.stats.resets == 1  # seen once, and only once
    assert np.array_equal(res.image, want)
    assert 0 < res.stats.lines_rerequested <= scene.height * 0.6


def test_device_honours_credit(sim_link, clean):
    """With a window of 5 and no CREDIT, exactly 5 lines come; each CREDIT frees more."""
    scene, want = clean
    sess = Session(sim_link.port, timeout=0.5, **FMT)
    sess.load_scene(scene)

    def lines_until_quiet():
        rows = []
        while (f := sess.read_frame()) is not None:
            if f.type == P.LINE:
                line = P.parse_line(f.body)
                assert np.array_equal(P.decode_pixels(line, scene.width), want[line.row])
                rows.append(line.row)
            else:
                assert f.type != P.DONE, "the device finished without credit"
        return rows

    seq = sess.send(P.RENDER, P.render_request(10, 100, P.PIX_RGB565, P.COMP_RLE, window=5))
    assert lines_until_quiet() == list(range(10, 15))
    sess.send(P.CREDIT, P.credit(seq, 3))
    assert lines_until_quiet() == list(range(15, 18))
    sess.send(P.CREDIT, P.credit(seq ^ 1, 8))  # another render's credit is ignored
    assert lines_until_quiet() == []
    # a new request ends the stalled render and is served at once
    assert sess.hello().version == P.VERSION


def test_silent_device_mid_render_is_exit_3_with_partial(sim_link, clean, tmp_path):
    scene, _ = clean
    proc_pid = sim_link.proc.pid
    stop = lambda: os.kill(proc_pid, signal.SIGSTOP)  # noqa: E731  the device hangs
    port = FaultyPort(sim_link.port, FaultSpec(reset=0.5), stop, lines=scene.height)
    sess = Session(port, timeout=0.2, retries=2, **FMT)
    sess.load_scene(scene)
    try:
        with pytest.raises(LinkError, match=r"^no reply from device after 2 retries at line \d+$") as ei:
            sess.render(scene)
    finally:
        os.kill(proc_pid, signal.SIGCONT)
    img, have = ei.value.partial
    assert 0.4 * scene.height <= have.sum() < scene.height


@pytest.mark.parametrize("attempt", range(5))
def test_silent_device_is_exit_3_every_time(tmp_path, capsys, attempt):
    from fixray.devices import sim

    proc, url = sim.start_sim()
    try:
        os.kill(proc.pid, signal.SIGSTOP)  # a board that is powered but hung
        out = tmp_path / "x.png"
        rc = main(["render", "demo", "-o", str(out), "--device", url, "--timeout", "0.1",
                   "--retries", "2"])
        err = capsys.readouterr().err.strip()
        assert rc == 3 and err == "fixray: no reply from device after 2 retries at HELLO"
        assert not out.exists()
    finally:
        os.kill(proc.pid, signal.SIGCONT)
        sim.stop(proc)


def test_unplugged_device_is_exit_3(capsys):
    assert main(["render", "demo", "--device", "socket://127.0.0.1:9", "--timeout", "0.2"]) == 3
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot open socket://127.0.0.1:9" in err


def test_cli_inject_and_stats(tmp_path, capsys):
    if device_name() != "sim":
        pytest.skip("resets need the simulated device")
    out, stats = tmp_path / "d.png", tmp_path / "s.json"
    rc = main(["render", "demo", "-o", str(out), "--format", "rgb565", "--timeout", "0.3",
               "--retries", "5",
               "--inject", f"{FAULTS},reset=0.5,seed=3", "--stats-json", str(stats)])
    assert rc == 0, capsys.readouterr().err
    s = json.loads(stats.read_text())
    assert s["resets"] >= 1 and s["injected"]["resets"] == 1
    assert s["retransmits"] > 0 and s["resyncs"] > 0 and s["crc_errors"] + s["link"]["cobs_errors"] > 0
    clean = tmp_path / "c.png"
    assert main(["render", "demo", "-o", str(clean), "--format", "rgb565"]) == 0
    assert np.array_equal(load_rgb(out), load_rgb(clean))


def test_compression_cuts_link_bytes_3x(tmp_path):
    """Deterministic byte counts on a clean link: rgb565+rle vs raw RGB888."""
    def link_bytes(*opts):
        stats = tmp_path / "s.json"
        assert main(["render", "demo", "-o", str(tmp_path / "x.png"), "--device", device_name(),
                     "--stats-json", str(stats), *opts]) == 0
        return json.loads(stats.read_text())["link_bytes"]

    raw = link_bytes("--format", "rgb888", "--compress", "none")
    assert raw >= 320 * 240 * 3
    assert link_bytes("--format", "rgb565", "--compress", "rle") * 3 <= raw


def test_inject_spec_errors_name_the_culprit():
    with pytest.raises(InjectSpecError, match="ber must be in"):
        FaultSpec.parse("ber=2")
    with pytest.raises(InjectSpecError, match="'flip=1'"):
        FaultSpec.parse("flip=1")
    with pytest.raises(InjectSpecError, match="seed='x'"):
        FaultSpec.parse("seed=x")
    assert main(["render", "demo", "--inject", "drop=-1"]) == 1


def test_injector_is_seeded_and_hits_its_rates():
    class Sink:
        def __init__(self):
            self.data = b""

        def write(self, d):
            self.data += d

    data = bytes(range(256)) * 400
    outs = []
    for _ in range(2):
        sink = Sink()
        port = FaultyPort(sink, FaultSpec(ber=1e-3, drop=1e-2, garbage=1e-2, seed=9))
        port.write(data)
        outs.append((sink.data, port.counts))
    assert outs[0] == outs[1] and outs[0][0] != data
    c = outs[0][1]
    n = len(data)
    assert 0.5 * 8 * n * 1e-3 < c.bits_flipped < 1.5 * 8 * n * 1e-3
    assert 0.5 * n * 1e-2 < c.bytes_dropped < 1.5 * n * 1e-2
    assert 0.5 * n * 1e-2 < c.garbage_inserted < 1.5 * n * 1e-2
    assert len(outs[0][0]) == n - c.bytes_dropped + c.garbage_inserted
