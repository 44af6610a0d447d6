"""The Uno tier: the ATmega328P image (gcc-avr, avr-libc) under simavr, the same ELF that
avrdude flashes, against the host build with the Uno's limits (`sim:uno`).

Skipped, with the reason shown, when gcc-avr, avr-libc or libsimavr-dev is missing; with
FIXRAY_REQUIRE_AVR=1 (CI) a missing tool is a failure instead.

The figures come from tools/uno_report.py's measurement, the one README.md shows
(`make uno-report`): flash and static RAM from avr-size, the peak stack from the harness's
lowest stack pointer while uno4 renders, DONE's cycles (simavr is cycle-accurate, so they
are asserted exactly equal across boots). UNO_PROFILE picks the image's number
profile (default fx32-12); fx64, the default profile elsewhere, is measured beside it
(simavr-uno:fx64 against sim:uno-fx64) by the test_fx64_* tests.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from fixray.devices import build as project
from fixray.devices import simavr
from fixray.cli import main
from fixray.devices import open_link
from fixray.scene import load_scene
from fixray.session import Session
from conftest import session_on

_missing = simavr.missing_tools()
if _missing:
    why = f"Uno tier needs {', '.join(_missing)} (Debian: gcc-avr avr-libc libsimavr-dev)"
    if os.environ.get("FIXRAY_REQUIRE_AVR") == "1":
        pytest.fail(f"FIXRAY_REQUIRE_AVR=1 but the {why}", pytrace=False)
    pytest.skip(why, allow_module_level=True)

ROOT = project.root()
sys.path.insert(0, str(ROOT / "tools"))
import uno_report  # noqa: E402

PROFILE = uno_report.profile()
# uno4's render cycles and PSNR at what was measured (tests/measured.json, `make floors`):
# cycles within measured.CEILING_PCT above, PSNR within measured.FLOOR_DB below. The issue
# asks for 2.5 s (40e6 cycles); README's generated block says how far the image is from it.
sys.path.insert(0, str(ROOT / "tests"))
import measured as measured_file  # noqa: E402
UNO_MEASURED = measured_file.get("uno")


def _sizes() -> tuple[int, int]:
    out = subprocess.run(["make", "-s", "-C", str(ROOT), "size-uno"], check=True,
                         capture_output=True, text=True).stdout
    m = re.search(r"^uno flash=(\d+) ram=(\d+)$", out, re.M)
    assert m, out
    return int(m[1]), int(m[2])


@pytest.fixture(scope="module")
def measured():
    """uno4 on a fresh simavr Uno (twice on that boot), the harness's record of its
    stack, the image's sizes, and sim:uno's image of the same scene."""
    return uno_report.measure()


@pytest.fixture(scope="module")
def measured_fx64(measured):
    """fx64's image (simavr-uno:fx64) on uno4 against sim:uno-fx64, the host build with the
    Uno's limits at fx64, as README's block shows it beside the build's (the same
    measurement, without the --wire frame); the build's own when UNO_PROFILE is fx64."""
    m = uno_report.measure_fx64()
    return measured if m is None else m


@pytest.fixture(scope="module")
def uno():
    yield from session_on("simavr-uno", timeout=60.0, retries=1)


def test_hello_announces_the_uno_and_its_limits(uno):
    h = uno.hello_info
    assert (h.board, h.tick_unit, h.profile) == ("uno", "cycles", PROFILE)
    assert (h.max_spheres, h.max_width, h.max_lights, h.rx_max) == (4, 64, 1, 51)
    assert h.as_dict()["features"] == ["diffuse", "shadows", "highlights"]


def test_sim_uno_announces_the_same_limits(uno):
    with open_link("sim:uno") as link:
        h = Session(link.port).hello()
    u = uno.hello_info
    assert (h.max_spheres, h.max_width, h.max_lights, h.rx_max, h.features, h.profile) == \
           (u.max_spheres, u.max_width, u.max_lights, u.rx_max, u.features, u.profile)


@pytest.mark.parametrize("change, message", [
    (lambda s: s["spheres"].append(dict(s["spheres"][0])),
     "spheres: 5 spheres exceed this device's limit of 4"),
    (lambda s: s.update(width=65), "width: 65 exceeds this device's limit of 64"),
    (lambda s: s.update(lights=[{"position": [84, -8, 140]}, {"position": [0, 0, 50]}]),
     "lights: more than one light needs the 'multilight' feature"),
])
def test_host_refuses_scenes_over_the_uno_limits(tmp_path, capsys, change, message):
    """The host reads the limits from the Uno's HELLO and refuses, naming the field, before
    the upload: exit 2 and no image."""
    spec = json.loads((ROOT / "host" / "fixray" / "scenes" / "uno4.json").read_text())
    spec.pop("light")
    spec["lights"] = [{"position": [84, -8, 140]}]
    change(spec)
    path = tmp_path / "big.json"
    path.write_text(json.dumps(spec))
    assert main(["render", str(path), "-o", str(tmp_path / "x.png"),
                 "--device", "simavr-uno"]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert not (tmp_path / "x.png").exists()


def test_image_fits_flash_beside_the_bootloader(measured):
    """avrdude -c arduino writes below the 512-byte Optiboot; make size-uno says the same."""
    assert 0 < measured.flash <= simavr.FLASH_BYTES - simavr.BOOTLOADER_BYTES, measured.flash
    assert _sizes() == (measured.flash, measured.static)


@pytest.mark.skipif(PROFILE == "f32", reason="f32 is float: its image links the float routines")
def test_no_float_routine_is_linked():
    simavr.ensure_built()
    names = subprocess.run(["avr-nm", str(simavr.image())], check=True, capture_output=True,
                           text=True).stdout.split()
    assert "fr_render_row" in names
    floats = [n for n in names if re.fullmatch(r"__(add|sub|mul|div|cmp|fix\w*|float\w*)sf3?\w*", n)]
    assert floats == [], floats


def test_avr_only_arithmetic_is_exact_on_the_chip():
    """fr_fixed.h's AVR paths (libgcc's 16x16 routines called by hand, the MULS product,
    the in-line product, the unrolled shifts) against avr-gcc's plain C, run on the
    simulated ATmega328P (tests/c/avr_arith_tests.c): the host build never takes them."""
    import serial

    subprocess.run(["make", "-s", "-C", str(ROOT), "uno-arith"], check=True, capture_output=True)
    simavr.ensure_built()
    proc = project.start_device([str(simavr.harness()), str(simavr.image_dir() / "avr-arith.elf")],
                                stdout=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
    try:
        url = next(line.split()[2] for line in proc.stdout if line.startswith("fixray-simavr: pty "))
        port = serial.serial_for_url(url, timeout=120)
        try:
            said = port.readline().decode()
        finally:
            port.close()
    finally:
        simavr.stop(proc)
    m = re.fullmatch(r"avr-arith: (\d+) checks, (\d+) failures\n", said)
    assert m, said
    assert int(m[1]) > 100_000 and int(m[2]) == 0, said


def test_uno4_is_bit_identical_to_sim_uno(measured):
    assert not measured.stats["crashed"]
    diff = np.argwhere((measured.image != measured.sim_image).any(axis=-1))
    assert len(diff) == 0, f"{len(diff)} pixels differ from sim:uno, first at {diff[0]}"


def test_uno4_cycles_are_exact_across_renders_and_boots(measured):
    """simavr is cycle-accurate and Timer1 restarts at every read: the same scene takes
    the same cycles after a new boot. A second render on the same boot sends its lines with
    other sequence numbers, which COBS codes into other bytes, so a transmit interrupt or
    two falls into another row's timing: a few tens of cycles, never 0.01%."""
    assert measured.render_ticks > 0
    assert abs(measured.again_ticks - measured.render_ticks) <= 1e-4 * measured.render_ticks, \
        (measured.again_ticks, measured.render_ticks)
    (res,), _ = uno_report.render_on_uno()
    assert res.render_ticks == measured.render_ticks
    assert res.tick_unit == "cycles"


@pytest.mark.skipif(PROFILE not in UNO_MEASURED, reason=f"nothing measured for {PROFILE} (make floors)")
def test_uno4_over_a_real_link_loses_no_byte(measured):
    """As over a real Uno's USB bridge (harness --wire: bytes paced at the baud rate, no
    flow control, a byte that finds the USART's two-byte buffer full is lost) and with the
    host's default window, so CREDIT frames arrive while rows render: the device takes
    them between lines, nothing overruns, nothing is asked for twice."""
    from fixray.session import MAX_WINDOW

    (res,), st = uno_report.render_on_uno(wire=True, window_limit=MAX_WINDOW)
    assert st["overruns"] == 0
    assert res.stats.retransmits == 0 and res.stats.crc_errors == 0, res.stats
    assert np.array_equal(res.image, measured.image)


def test_the_real_link_model_does_lose_what_the_device_cannot_take():
    """The --wire model bites: 64 bytes sent while the Uno renders a row overrun
    its 16-byte ring and the USART's two bytes (the host never does this: one request at
    a time, one 11-byte CREDIT per 4 lines)."""
    import serial
    import tempfile
    from pathlib import Path

    from fixray import protocol as P

    scene = load_scene("uno4")
    with tempfile.TemporaryDirectory() as d:
        stats = Path(d) / "stats.json"
        proc, url = simavr.start(stats=stats, wire=True)
        port = serial.serial_for_url(url, timeout=0.2)
        try:
            sess = Session(port, timeout=60.0, retries=1)
            sess.hello()
            sess.load_scene(scene)
            # row 32 crosses the spheres: it renders for longer than the burst takes
            port.write(P.encode_frame(P.RENDER, 9, P.render_request(32, 1)) +
                       bytes(range(1, 65)))
            port.flush()
            port.read(4096)   # the row takes ~1.3 M cycles; the burst needs ~90 k
        finally:
            port.close()
            simavr.stop(proc)
        st = simavr.read_stats(stats)
    assert st["overruns"] >= 40, st["overruns"]   # 64 - 16 - 2, bar what it read first


@pytest.mark.skipif(PROFILE not in UNO_MEASURED, reason=f"nothing measured for {PROFILE} (make floors)")
def test_uno4_render_cycles_do_not_grow(measured):
    ceiling = measured_file.ceiling(UNO_MEASURED[PROFILE]["render_cycles"])
    assert measured.render_ticks <= ceiling, \
        f"{measured.render_ticks} cycles ({measured.seconds:.2f} s at 16 MHz) > {ceiling:.0f}"


@pytest.mark.skipif(PROFILE != "fx32-12", reason="the 1.5 s target is fx32-12's")
def test_uno4_fx32_12_renders_within_one_and_a_half_seconds(measured):
    """The performance issue's target: uno4's render cycles at fx32-12 within 1.5 s at
    16 MHz (24e6 cycles)."""
    assert measured.render_ticks <= uno_report.TARGET_FX32_12_S * simavr.CLOCK_HZ, \
        f"{measured.render_ticks} cycles = {measured.seconds:.3f} s"


@pytest.mark.skipif("wire_cycles" not in UNO_MEASURED.get(PROFILE, {}),
                    reason=f"no wire cycles measured for {PROFILE} (make floors)")
def test_uno4_frame_on_a_real_link_overlaps_transmit_with_rendering(measured):
    """What a user on a real 115200-baud link waits, in simulated cycles from the RENDER
    request's first bit to DONE's last (harness --wire, its byte log): within 1.1x the
    larger of the render and the link alone, as when each line leaves by interrupt while
    the next renders, and no more than was measured. Deterministic but for where the
    request's bits land against the timer's and the UART's phase (a few hundred cycles
    from boot to boot), far inside the ceiling."""
    w = measured.wire
    assert w.cycles_per_byte == simavr.CLOCK_HZ * 10 // 117647   # 8N1 at the Uno's 115200
    assert w.render == measured.render_ticks and w.bytes_out > 64 * 10
    assert w.total <= uno_report.TARGET_WIRE * max(w.render, w.link), \
        f"{w.total} cycles on the link = {w.ratio:.3f} x max(render {w.render}, link {w.link})"
    ceiling = measured_file.ceiling(UNO_MEASURED[PROFILE]["wire_cycles"])
    assert w.total <= ceiling, f"{w.total} cycles > {ceiling:.0f}"


@pytest.mark.skipif(PROFILE not in UNO_MEASURED, reason=f"nothing measured for {PROFILE} (make floors)")
def test_uno4_psnr_at_what_was_measured(measured):
    floor = measured_file.floor_db(UNO_MEASURED[PROFILE]["psnr_db"])
    assert measured.psnr_db >= max(35.0, floor), (measured.psnr_db, floor)


@pytest.mark.skipif(PROFILE == uno_report.FX64, reason="fx64's target is a fifth "
                    "(test_fx64_leaves_a_fifth_of_the_ram_free)")
def test_a_quarter_of_the_ram_stays_free(measured):
    """.data + .bss plus the deepest stack simavr saw while rendering uno4 (every effect,
    four spheres: the announced limits): the main line's plus the deepest interrupt's."""
    st = measured.stats
    assert not st["crashed"] and 0 < st["stack_bytes"] <= st["stack_worst"] < simavr.RAM_BYTES
    assert 0 < st["isr_depth"] < 40, st["isr_depth"]
    assert measured.used <= 0.75 * simavr.RAM_BYTES, \
        f"{measured.static} static + {measured.stack} stack = {measured.used} bytes, " \
        f"{measured.free_pct:.1f}% free"


def test_fx64_image_fits_flash_beside_the_bootloader(measured_fx64):
    m = measured_fx64
    assert m.profile == uno_report.FX64
    assert 0 < m.flash <= simavr.FLASH_BYTES - simavr.BOOTLOADER_BYTES, m.flash


def test_fx64_uno4_is_bit_identical_to_sim_uno_fx64(measured_fx64):
    """Every effect, four spheres: the 64- and 128-bit arithmetic the AVR does its own way
    (fr_fixed.h's AVR sections) gives the host build's integers."""
    m = measured_fx64
    assert not m.stats["crashed"]
    diff = np.argwhere((m.image != m.sim_image).any(axis=-1))
    assert len(diff) == 0, f"{len(diff)} pixels differ from sim:uno-fx64, first at {diff[0]}"
    assert abs(m.again_ticks - m.render_ticks) <= 1e-4 * m.render_ticks


@pytest.mark.skipif(uno_report.FX64 not in UNO_MEASURED, reason="nothing measured for fx64 (make floors)")
def test_fx64_uno4_cycles_and_ram_do_not_grow(measured_fx64):
    """At most what was measured (tests/measured.json): render cycles and RAM (static and
    the harness's deepest stack), each within measured.CEILING_PCT."""
    m, was = measured_fx64, UNO_MEASURED[uno_report.FX64]
    assert m.render_ticks <= measured_file.ceiling(was["render_cycles"]), (m.render_ticks, was)
    assert m.used <= measured_file.ceiling(was["ram_bytes"]), (m.static, m.stack, was)
    assert m.flash <= measured_file.ceiling(was["flash_bytes"]), (m.flash, was)


def _fx32_12_cycles(measured) -> int:
    return measured.render_ticks if PROFILE == "fx32-12" else UNO_MEASURED["fx32-12"]["render_cycles"]


def test_fx64_uno4_within_one_and_a_half_times_fx32_12(measured, measured_fx64):
    """The performance issue's target: fx64 on uno4 within 1.5x fx32-12's render cycles."""
    ratio = measured_fx64.render_ticks / _fx32_12_cycles(measured)
    assert ratio <= uno_report.TARGET_FX64_RATIO, f"{ratio:.2f} x fx32-12"


def test_fx64_leaves_a_fifth_of_the_ram_free(measured_fx64):
    """The issue's target: static plus the deepest stack (interrupts included) leaves 20%."""
    m = measured_fx64
    assert m.used <= (1 - uno_report.TARGET_FX64_FREE) * simavr.RAM_BYTES, \
        f"{m.static} static + {m.stack} stack = {m.used} bytes, {m.free_pct:.1f}% free"


@pytest.mark.skipif(PROFILE != "fx32-12", reason="README's Uno block is measured with the "
                    "default UNO_PROFILE (make uno-report)")
def test_readme_uno_figures_are_current(measured, measured_fx64):
    text = (ROOT / "README.md").read_text()
    fx64 = None if measured_fx64 is measured else measured_fx64
    assert uno_report.current_block(text) == uno_report.block(measured, fx64), \
        "README.md's Uno figures are stale: run `make uno-report`"
