"""The Raspberry Pi Pico tier: the UF2 image a user copies to a Pico, run unmodified under
rp2040js (tools/rp2040js/pico.mjs boots it as the RP2040's boot ROM would), must render
exactly what the simulated device renders.

Skipped, with the reason shown, when Node, npm or the ARM toolchain is missing; with
FIXRAY_REQUIRE_PICO=1 (CI) a missing tool is a failure instead."""

from __future__ import annotations

import struct
import subprocess
import sys
import time

import numpy as np
import pytest

from fixray import hardcases
from fixray.devices import build as project
from fixray.devices import rp2040js
from fixray.devices import open_link
from fixray.scene import bundled_scenes, load_scene, parse_scene
from fixray.session import Session
from conftest import assert_burst_answered, render_result as render, require_tools, \
    session_on

require_tools("FIXRAY_REQUIRE_PICO", rp2040js.missing_tools(),
              "the Pico tier (Debian: nodejs, npm, gcc-arm-none-eabi)")

ROOT = project.root()
sys.path.insert(0, str(ROOT / "tools"))
import rp2040_image  # noqa: E402


@pytest.fixture(scope="module")
def sim():
    yield from session_on("sim", window_limit=255)


@pytest.fixture(scope="module")
def pico():
    yield from session_on("rp2040js-pico", timeout=60.0)


def test_crc_is_the_boot_roms():
    """CRC-32/MPEG-2, whose check value over "123456789" is 0x0376E6E7."""
    assert rp2040_image.crc32_mpeg2(b"123456789") == 0x0376E6E7


def test_uf2_holds_exactly_the_flash_image():
    """What the Pico's boot drive writes to flash is the image: every block in order, at
    consecutive addresses from 0x10000000, with the RP2040 family ID, and boot2 (the first
    256 bytes) carries the checksum the boot ROM requires."""
    uf2_path = rp2040js.ensure_built()
    data = uf2_path.read_bytes()
    image = uf2_path.with_suffix(".bin").read_bytes()
    assert len(data) % 512 == 0
    blocks = [data[i:i + 512] for i in range(0, len(data), 512)]
    got = bytearray()
    for n, b in enumerate(blocks):
        m0, m1, flags, addr, size, no, count, family = struct.unpack_from("<8I", b)
        assert (m0, m1, struct.unpack_from("<I", b, 508)[0]) == rp2040_image.UF2_MAGIC
        assert flags & 0x2000 and family == 0xE48BFF56
        assert (addr, no, count) == (0x10000000 + 256 * n, n, len(blocks))
        got += b[32:32 + size]
    # the RP2040's ROM takes 256-byte payloads only: the last one is padded with zeros
    assert bytes(got) == image.ljust(256 * len(blocks), b"\0")
    assert struct.unpack_from("<I", image, 252)[0] == rp2040_image.crc32_mpeg2(image[:252])


def test_harness_refuses_an_image_the_rom_would_not_boot(tmp_path):
    """A UF2 whose boot2 does not match its checksum is not run (as the boot ROM would
    not run it): the harness says why and exits 2."""
    data = bytearray(rp2040js.ensure_built().read_bytes())
    data[32 + 10] ^= 0x01   # a byte of boot2's code in the first block
    bad = tmp_path / "bad.uf2"
    bad.write_bytes(data)
    res = subprocess.run(["node", str(rp2040js.harness_dir() / "pico.mjs"), str(bad)],
                         capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert res.returncode == 2
    assert "boot2 checksum is wrong" in res.stderr


def test_hello_says_what_the_board_is(pico):
    h = pico.hello_info
    assert (h.board, h.tick_unit, h.profile) == ("pico", "systick-125MHz", "fx64")
    assert h.as_dict()["features"] == ["diffuse", "shadows", "highlights", "multilight"]


@pytest.mark.parametrize("scene_name", bundled_scenes())
def test_scene_is_bit_identical_to_sim(pico, sim, scene_name):
    scene = load_scene(scene_name)
    res = render(pico, scene)
    assert res.stats.retransmits == 0, "a lossless link needs no retransmits"
    assert res.render_ticks > 0
    want = render(sim, scene).image
    diff = np.argwhere((res.image != want).any(axis=-1))
    assert len(diff) == 0, f"{len(diff)} pixels differ from sim, first at row/col {diff[0]}"


HARD_CASES = [(k, s) for k in sorted(hardcases.KINDS) for s in hardcases.SUITE_SEEDS]


@pytest.mark.parametrize("kind,seed", HARD_CASES, ids=[f"{k}-{s}" for k, s in HARD_CASES])
def test_hard_case_is_bit_identical_to_sim(pico, sim, kind, seed):
    """The Pico announces the default limits, so every hard case renders (none refused)."""
    scene = parse_scene(hardcases.KINDS[kind](seed))
    got = render(pico, scene).image
    want = render(sim, scene).image
    assert np.array_equal(got, want), f"{int((got != want).any(-1).sum())} pixels differ from sim"


def test_ticks_repeat_exactly_across_renders_and_boots(pico):
    """rp2040js advances its clock by its cycle count of each instruction, so with the whole
    request granted up front (no CREDIT frames, so no receive interrupts, while rows are
    timed) a render counts the same ticks every time and on a fresh boot."""
    scene = load_scene("diffuse")
    pico.window_limit = 255
    try:
        first = render(pico, scene).render_ticks
        assert render(pico, scene).render_ticks == first
    finally:
        pico.window_limit = 16
    with open_link("rp2040js-pico") as link:
        fresh = Session(link.port, timeout=60.0, window_limit=255)
        assert render(fresh, scene).render_ticks == first


def test_burst_of_requests_loses_no_byte(pico):
    """Far more bytes than the UART's FIFO and the receive ring hold, sent at once: the
    harness must hold them until the FIFO has room, as the firmware masks its interrupt."""
    assert_burst_answered(pico, timeout=30.0)


def test_harness_ends_with_the_host():
    """The harness ends when its standard input closes, so a host that dies leaves no
    simulator behind."""
    proc, url = rp2040js.start()
    proc.stdin.close()
    deadline = time.monotonic() + 60
    while proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    alive = proc.poll() is None
    rp2040js.stop(proc)
    assert not alive, "the rp2040js harness outlived its standard input"


def test_readme_figures_are_current():
    """The README's Pico figures are what `make boards-report` measures now."""
    import boards_report

    size = boards_report.sizes()["pico"]
    want = boards_report.block("pico", size, boards_report.demo_ticks("pico"))
    have = boards_report.current_block((ROOT / "README.md").read_text(), "pico")
    assert have == want, "README.md Pico figures are stale: run `make boards-report`"
