"""The Uno tier: the ATmega328P image (gcc-avr, avr-libc) under simavr, the same ELF that
avrdude flashes, against the host build with the Uno's limits (`sim:uno`).

Skipped, with the reason shown, when gcc-avr, avr-libc or libsimavr-dev is missing; with
FIXRAY_REQUIRE_AVR=1 (CI) a missing tool is a failure instead.

The render-dependent checks are the issue's Done-when targets. With the fx64 profile (the
only one on main) they are expected to fail, and are marked so with the measured reason:
strict, so the day they pass (PROFILE=fx32 once the profiles branch lands) the mark must go.
"""

from __future__ import annotations

import os
import re
import subprocess

import numpy as np
import pytest

from fixray import project, simavr
from fixray.cli import main
from fixray.compare import metrics
from fixray.link import open_link
from fixray.reference import render as render_reference
from fixray.scene import load_scene, parse_scene
from fixray.session import Session

_missing = simavr.missing_tools()
if _missing:
    why = f"Uno tier needs {', '.join(_missing)} (Debian: gcc-avr avr-libc simavr libsimavr-dev)"
    if os.environ.get("FIXRAY_REQUIRE_AVR") == "1":
        pytest.fail(f"FIXRAY_REQUIRE_AVR=1 but the {why}", pytrace=False)
    pytest.skip(why, allow_module_level=True)

ROOT = project.root()
PROFILE = os.environ.get("UNO_PROFILE", "fx32-12")
# Measured with fx64 on main (README, "Arduino Uno"): .data + .bss alone are 1473 of the
# 2048 bytes, and simavr saw the render stack reach 766 (flat) to 993 (every effect) bytes, so
# the stack runs into .bss and the AVR resets mid-render.
FX64_DOES_NOT_FIT = pytest.mark.xfail(
    PROFILE == "fx64", strict=True,
    reason="fx64 does not fit 2 KB: 1473 B static leaves 575 B, the render stack reached 766-993 B; "
           "needs fx32 (profiles branch)")


def _sizes() -> tuple[int, int]:
    out = subprocess.run(["make", "-s", "-C", str(ROOT), "size-uno"], check=True,
                         capture_output=True, text=True).stdout
    m = re.search(r"^uno flash=(\d+) ram=(\d+)$", out, re.M)
    assert m, out
    return int(m[1]), int(m[2])


@pytest.fixture(scope="module")
def uno():
    link = open_link("simavr-uno")
    sess = Session(link.port, timeout=60.0, retries=1)
    sess.hello()
    yield sess
    link.close()


@pytest.fixture(scope="module")
def uno4_run(tmp_path_factory):
    """uno4 on a fresh simavr Uno, with the harness's record of cycles and stack."""
    stats = tmp_path_factory.mktemp("uno") / "stats.json"
    proc, url = simavr.start(stats=stats)
    import serial
    port = serial.serial_for_url(url, timeout=0.2)
    try:
        sess = Session(port, timeout=60.0, retries=1)
        sess.hello()
        scene = load_scene("uno4")
        sess.load_scene(scene)
        res = sess.render(scene)
    finally:
        port.close()
        simavr.stop(proc)
    return res, simavr.read_stats(stats)


def test_hello_announces_the_uno_and_its_limits(uno):
    h = uno.hello_info
    assert (h.board, h.tick_unit, h.profile) == ("uno", "cycles", PROFILE)
    assert (h.max_spheres, h.max_width, h.max_lights, h.rx_max) == (4, 64, 1, 63)
    assert h.as_dict()["features"] == ["diffuse", "shadows", "highlights"]


def test_sim_uno_announces_the_same_limits(uno):
    with open_link("sim:uno") as link:
        h = Session(link.port).hello()
    u = uno.hello_info
    assert (h.max_spheres, h.max_width, h.max_lights, h.rx_max, h.features, h.profile) == \
           (u.max_spheres, u.max_width, u.max_lights, u.rx_max, u.features, u.profile)


@pytest.mark.parametrize("change, field", [
    (lambda s: s["spheres"].append(dict(s["spheres"][0])), "spheres"),
    (lambda s: s.update(width=65), "width"),
    (lambda s: s.update(lights=[{"position": [84, -8, 140]}, {"position": [0, 0, 50]}]), "lights"),
])
def test_host_refuses_scenes_over_the_uno_limits(tmp_path, capsys, change, field):
    """check_for_device reads the limits from the Uno's HELLO: nothing is sent, exit 2."""
    import json
    spec = json.loads((ROOT / "host" / "fixray" / "scenes" / "uno4.json").read_text())
    spec.pop("light")
    spec["lights"] = [{"position": [84, -8, 140]}]
    change(spec)
    path = tmp_path / "big.json"
    path.write_text(json.dumps(spec))
    assert main(["render", str(path), "-o", str(tmp_path / "x.png"),
                 "--device", "simavr-uno"]) == 2
    err = capsys.readouterr().err
    assert field in err, err
    assert not (tmp_path / "x.png").exists()


def test_image_fits_flash_beside_the_bootloader():
    flash, ram = _sizes()
    assert 0 < flash <= simavr.FLASH_BYTES - simavr.BOOTLOADER_BYTES, flash
    assert 0 < ram < simavr.RAM_BYTES, ram


def test_no_float_routine_is_linked():
    simavr.ensure_built()
    names = subprocess.run(["avr-nm", str(simavr.image())], check=True, capture_output=True,
                           text=True).stdout.split()
    assert "fr_render_row" in names
    floats = [n for n in names if re.fullmatch(r"__(add|sub|mul|div|cmp|fix\w*|float\w*)sf3?\w*", n)]
    assert floats == [], floats


@FX64_DOES_NOT_FIT
def test_uno4_is_bit_identical_to_sim_uno(uno4_run):
    res, st = uno4_run
    assert not st["crashed"]
    with open_link("sim:uno") as link:
        sess = Session(link.port, timeout=10.0)
        scene = load_scene("uno4")
        sess.load_scene(scene)
        ref = sess.render(scene).image
    diff = np.argwhere((res.image != ref).any(axis=-1))
    assert len(diff) == 0, f"{len(diff)} pixels differ from sim:uno, first at {diff[0]}"
    assert res.tick_unit == "cycles" and res.render_ticks > 0


@FX64_DOES_NOT_FIT
def test_uno4_renders_within_2_5_s_at_16_mhz(uno4_run):
    res, _ = uno4_run
    seconds = res.render_ticks / simavr.CLOCK_HZ
    assert seconds <= 2.5, f"{res.render_ticks} cycles = {seconds:.2f} s at 16 MHz"


@FX64_DOES_NOT_FIT
def test_uno4_psnr_at_least_35_db(uno4_run):
    res, _ = uno4_run
    m = metrics(res.image, render_reference(load_scene("uno4")))
    assert m["psnr_db"] >= 35.0, m


@FX64_DOES_NOT_FIT
def test_a_quarter_of_the_ram_stays_free(uno4_run):
    """.data + .bss plus the deepest stack simavr saw while rendering uno4 (every effect,
    four spheres, the announced limits)."""
    _, st = uno4_run
    _, static = _sizes()
    used = static + st["stack_bytes"]
    assert not st["crashed"]
    assert used <= 0.75 * simavr.RAM_BYTES, f"{static} static + {st['stack_bytes']} stack"
