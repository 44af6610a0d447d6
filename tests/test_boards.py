"""The board tier: the firmware images for real boards, built with arm-none-eabi-gcc (the
Cortex-M boards) or riscv64-unknown-elf-gcc (the HiFive1) and run unmodified under
qemu-system-arm or qemu-system-riscv32, must render exactly what the simulated device renders.

A board is skipped, with the reason shown, when its toolchain or QEMU is missing; with
FIXRAY_REQUIRE_BOARDS=1 (Cortex-M) or FIXRAY_REQUIRE_RISCV=1 (RISC-V), as in CI, a missing
tool is a failure instead."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import serial

from fixray.devices import build as project
from fixray.devices import qemu
from fixray.cli import main
from fixray.devices import open_link
from fixray import hardcases
from fixray.errors import SceneError
from fixray.scene import bundled_scenes, load_scene, parse_scene
from fixray.session import Session
from conftest import assert_burst_answered, render_result as render, require_tools, \
    session_on

ROOT = project.root()
BOARDS = ("microbit", "mps2-an385", "hifive1")
# per architecture: the switch that makes a missing tool a failure, and the binutils prefix
ARCH = {"arm": ("FIXRAY_REQUIRE_BOARDS", "arm-none-eabi-"),
        "riscv": ("FIXRAY_REQUIRE_RISCV", "riscv64-unknown-elf-")}


def need(board: str) -> str:
    """Skips (or, under the arch's FIXRAY_REQUIRE_* switch, fails) when `board`'s tools are
    missing; returns its binutils prefix."""
    switch, prefix = ARCH[qemu.BOARDS[board].arch]
    missing = qemu.missing_tools(board) + [t for t in (prefix + "nm", prefix + "size")
                                           if not shutil.which(t)]
    require_tools(switch, missing, f"{board} (Debian: {qemu.install_hint(board)})")
    return prefix
SCENES = bundled_scenes()
# every soft-float and double helper libgcc could link in (ARM RTABI names and GCC's own)
FLOAT_SYMBOL = re.compile(r"^(__aeabi_[fd](add|sub|rsub|mul|div|neg|cmp\w*|2\w+)|__aeabi_[uil]+2[fd]"
                          r"|__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|un)[sdt]f[23]"
                          r"|__(fix|fixuns)[sdt]f\w+|__float\w+|__extend\w+|__trunc\w+)$")


@pytest.fixture(scope="module")
def sim():
    yield from session_on("sim", window_limit=255)


@pytest.fixture(scope="module", params=BOARDS)
def board(request):
    need(request.param)
    link = open_link(f"qemu-{request.param}")
    sess = Session(link.port, timeout=30.0)
    sess.hello()
    yield request.param, sess
    link.close()


@pytest.fixture(scope="module")
def sim_images(sim):
    return {}


def test_float_pattern_would_catch_float_helpers():
    for name in ("__aeabi_dadd", "__aeabi_fmul", "__aeabi_i2d", "__aeabi_d2iz", "__divdf3",
                 "__floatsidf", "__extendsfdf2", "__aeabi_dcmplt"):
        assert FLOAT_SYMBOL.match(name), name
    for name in ("__aeabi_lmul", "__aeabi_uldivmod", "__aeabi_idiv", "fr_render_row"):
        assert not FLOAT_SYMBOL.match(name), name


@pytest.mark.parametrize("name", BOARDS)
def test_no_float_routine_is_linked(name):
    nm = need(name) + "nm"
    qemu.ensure_built(name)
    elf = ROOT / "out" / "fw" / name / "fixray.elf"
    syms = subprocess.run([nm, str(elf)], check=True, capture_output=True,
                          text=True).stdout.split("\n")
    names = [s.split()[-1] for s in syms if s.strip()]
    assert "fr_render_row" in names, "not the image we think"
    if name == "microbit":   # a Cortex-M0 build has no 64-bit multiply instruction
        assert "__aeabi_lmul" in names
    floats = [n for n in names if FLOAT_SYMBOL.match(n)]
    assert floats == [], f"float routines linked into the fx64 image: {floats}"


def _sizes() -> dict[str, tuple[int, int]]:
    out = subprocess.run(["make", "-s", "-C", str(ROOT), "size"], check=True,
                         capture_output=True, text=True).stdout
    return {m[1]: (int(m[2]), int(m[3]))
            for m in re.finditer(r"^(\S+) flash=(\d+) ram=(\d+)$", out, re.M)}


def test_microbit_fits_its_budget():
    need("microbit")
    sizes = _sizes()
    flash, ram = sizes["microbit"]
    assert 0 < flash <= 32 * 1024, f"micro:bit flash {flash} > 32 KB"
    assert 0 < ram <= 8 * 1024, f"micro:bit static RAM {ram} > 8 KB"


def test_hifive1_fits_its_ram():
    """The FE310-G002 has 16 KB of data RAM: .data + .bss + the reserved stack must fit
    (the linker refuses otherwise; this says by how much it fits)."""
    need("hifive1")
    flash, ram = _sizes()["hifive1"]
    assert 0 < ram <= 16 * 1024, f"HiFive1 static RAM {ram} > 16 KB"
    assert 0 < flash <= 4 * 1024 * 1024 - 64 * 1024


@pytest.mark.parametrize("name", [b for b in BOARDS if qemu.BOARDS[b].arch == "arm"])
def test_deepest_stack_fits_the_reserved_stack(name):
    """The deepest call chain gcc's call graph gives for the image (tools/stack_depth.py,
    `make stack`), with an interrupt arriving at its bottom, fits the .stack section the
    linker reserved: on the micro:bit that is what is left of 8 KB, so a frame that grows
    must show up here before it overruns .bss on a board."""
    need(name)
    subprocess.run(["make", "-s", "-C", str(ROOT), "stack", f"BOARD={name}"], check=True,
                   capture_output=True)
    r = json.loads((ROOT / "out" / "fw" / name / "stack.json").read_text())
    assert any(f.startswith("fr_render_row ") for f in r["chain"]), r["chain"]
    assert r["interrupt_bytes"] > 32, "an interrupt's frame on top of the exception frame"
    out = subprocess.run(["arm-none-eabi-size", "-A", str(ROOT / "out" / "fw" / name / "fixray.elf")],
                         check=True, capture_output=True, text=True).stdout
    reserved = int(re.search(r"^\.stack\s+(\d+)", out, re.M)[1])
    assert r["bytes"] <= reserved, f"deepest stack {r['bytes']} B > reserved {reserved} B: {r['chain']}"


def test_hello_says_what_the_board_is(board):
    name, sess = board
    h = sess.hello_info
    assert h.board == name
    assert h.tick_unit == {"microbit": "nrf51-timer0-16MHz", "mps2-an385": "systick-25MHz",
                           "hifive1": "rv32-minstret"}[name]
    assert h.as_dict()["features"] == ["diffuse", "shadows", "highlights", "multilight"]
    if name in ("microbit", "hifive1"):
        assert (h.max_spheres, h.max_width, h.max_lights) == (32, 320, 3)


@pytest.mark.parametrize("scene_name", SCENES)
def test_scene_is_bit_identical_to_sim(board, sim, sim_images, scene_name):
    """The fixed-point core is deterministic across architectures: a Cortex-M0 without a
    64-bit multiply, a Cortex-M3 and the host all compute the same bytes."""
    name, sess = board
    scene = load_scene(scene_name)
    if scene_name not in sim_images:
        sim_images[scene_name] = render(sim, scene).image
    res = render(sess, scene)
    assert res.stats.retransmits == 0, "a lossless link needs no retransmits"
    assert res.render_ticks > 0
    diff = np.argwhere((res.image != sim_images[scene_name]).any(axis=-1))
    assert len(diff) == 0, f"{len(diff)} pixels differ from sim, first at row/col {diff[0]}"


def test_thumb1_assembly_matches_its_c_form():
    """fr_fixed.h's ARMv6-M assembly (fr_umul32_asm, fr_i128_add_to) against the C form the
    other targets and FR_NO_ASM take, on a Cortex-M0 under QEMU (tests/c/thumb1_tests.c):
    the host build never takes these paths. QEMU exits 1 on any failure."""
    need("microbit")
    subprocess.run(["make", "-s", "-C", str(ROOT), "thumb1-arith"], check=True,
                   capture_output=True)
    elf = ROOT / "out" / "fw" / "thumb1" / "thumb1_tests.elf"
    run = subprocess.run([qemu.QEMU, "-M", "microbit", "-nographic", "-monitor", "none",
                          "-serial", "none", "-semihosting-config", "enable=on,target=native",
                          "-kernel", str(elf)], capture_output=True, text=True, timeout=300)
    said = run.stdout + run.stderr
    m = re.search(r"thumb1: (\d+) checks, (\d+) failures", said)
    assert m, said
    assert int(m[1]) > 100_000 and int(m[2]) == 0 and run.returncode == 0, said


def test_microbit_suite_within_measured_ticks():
    """fx64 on the Cortex-M0 costs no more on any suite scene than was measured (`make
    floors`; -icount makes the count exact): a change that slows sphere pixels or the row
    loop there fails here, not in a bench run nobody reads."""
    need("microbit")
    import measured as measured_file
    from fixray.bench.run import SCENES_FULL
    want = measured_file.get("microbit_render_ticks")
    assert sorted(want) == sorted(SCENES_FULL), "re-measure with `make floors`"
    with open_link("qemu-microbit") as link:
        sess = Session(link.port, timeout=60.0, window_limit=255)
        over = {}
        for name in SCENES_FULL:
            ticks = render(sess, load_scene(name)).render_ticks
            if ticks > measured_file.ceiling(want[name]):
                over[name] = (ticks, want[name])
    assert not over, f"render ticks above the measured ceiling (ticks, measured): {over}"


def test_closeup_sphere_pixels_meet_their_target():
    """The sphere-pixel target: closeup, a frame at least 80% sphere with every effect,
    costs fx64 at most 2200 instructions a pixel on the Cortex-M0 (qemu-microbit's render
    ticks, exact under -icount, times its instructions a tick) at a PSNR of at least 80 dB
    against the float64 reference."""
    need("microbit")
    import fixray
    scene = load_scene("closeup")
    # at least 80% of the frame is sphere: pixels whose ray (pixel - viewer) meets one
    jj, ii = np.mgrid[0:scene.height, 0:scene.width]
    vp = np.asarray(scene.viewer, float)
    d = np.stack([ii - vp[0], jj - vp[1], np.full(ii.shape, -vp[2])], axis=-1)
    hit = np.zeros(ii.shape, bool)
    for sp in scene.spheres:
        m = vp - np.asarray(sp.center, float)
        a, b = (d * d).sum(-1), (d * m).sum(-1)
        disc = b * b - a * (m @ m - sp.radius ** 2)
        hit |= (disc >= 0) & (-b + np.sqrt(np.maximum(disc, 0)) > 0)
    assert hit.mean() >= 0.8, f"closeup is {100 * hit.mean():.1f}% sphere"
    ref = fixray.reference(scene)
    with open_link("qemu-microbit") as link:
        res = render(Session(link.port, timeout=60.0, window_limit=255), scene)
    per_px = res.render_ticks * qemu.BOARDS["microbit"].insn_per_tick / (scene.width * scene.height)
    psnr = fixray.metrics(res.image, ref)["psnr_db"]
    assert per_px <= 2200 and psnr >= 80, f"closeup: {per_px:.1f} insn/px at {psnr:.2f} dB"


def test_ticks_repeat_exactly_across_boots(board):
    """-icount shift=0 makes the count a function of the instructions executed; the port
    re-phases its counter at each request, so a fresh boot counts the same."""
    name, sess = board
    scene = load_scene("diffuse")
    sess.window_limit = 255   # no CREDIT (and its RX interrupts) while rows are timed
    try:
        first = render(sess, scene).render_ticks
        assert render(sess, scene).render_ticks == first
    finally:
        sess.window_limit = 16
    with open_link(f"qemu-{name}") as link:
        fresh = Session(link.port, timeout=30.0, window_limit=255)
        assert render(fresh, scene).render_ticks == first


def test_burst_of_requests_loses_no_byte(board):
    """Far more bytes than the receive ring and the UART hold, sent at once: the UART's
    backpressure must make the sender wait rather than drop any."""
    name, sess = board
    assert_burst_answered(sess, timeout=10.0)


def test_cli_render_and_info_on_qemu(tmp_path, capsys):
    need("microbit")
    need("mps2-an385")
    stats = tmp_path / "s.json"
    assert main(["render", "flat", "-o", str(tmp_path / "f.png"), "--device", "qemu-microbit",
                 "--stats-json", str(stats)]) == 0
    out = capsys.readouterr().out
    assert "emulated" in out and "not Cortex-M0 (nRF51822) hardware cycles" in out
    s = json.loads(stats.read_text())
    assert s["board"] == "microbit" and "instructions" in s["tick_note"]
    assert main(["info", "--device", "qemu-mps2-an385", "--json"]) == 0
    assert '"board": "mps2-an385"' in capsys.readouterr().out


def test_qemu_is_stopped_after_use():
    need("mps2-an385")
    proc, url = qemu.start("mps2-an385")
    port = serial.serial_for_url(url, timeout=0.2)
    try:
        assert Session(port, timeout=10.0).hello().board == "mps2-an385"
    finally:
        port.close()
        qemu.stop(proc)
    assert proc.poll() is not None, "QEMU still running after stop()"


def test_readme_figures_are_current(board):
    """The README's per-board figures are what `make boards-report` measures now."""
    name, sess = board
    sys.path.insert(0, str(ROOT / "tools"))
    import boards_report

    size = boards_report.sizes()[name]
    # measured exactly as the report measures: a fresh boot, the whole request granted
    want = boards_report.block(name, size, boards_report.demo_ticks(name))
    have = boards_report.current_block((ROOT / "README.md").read_text(), name)
    assert have == want, "README.md board figures are stale: run `make boards-report`"


HARD_CASES = [(k, s) for k in sorted(hardcases.KINDS) for s in hardcases.SUITE_SEEDS]
# what each board refuses by its limits (README, "Boards"): the micro:bit's width 320,
# 32 spheres and 3 lights leave out the 4096-wide strip, the 60 sub-pixel spheres and the
# four saturating lights; the M3 holds every hard case
REFUSED = {"microbit": {"wide_image", "sub_pixel", "saturation"}, "mps2-an385": set(),
           "hifive1": {"wide_image", "sub_pixel", "saturation"}}   # the micro:bit's limits


def test_refusals_are_few():
    """Most hard cases render on every board: the bit-identity test checks pixels, not
    refusals, for all but these."""
    for name, kinds in REFUSED.items():
        assert len(kinds) * len(hardcases.SUITE_SEEDS) <= len(HARD_CASES) // 3, name


@pytest.mark.parametrize("kind,seed", HARD_CASES, ids=[f"{k}-{s}" for k, s in HARD_CASES])
def test_hard_case_is_bit_identical_to_sim(board, sim, kind, seed):
    """The stability suite on the boards: the core is the same integer arithmetic there, so
    a hard case renders to the same pixels, or the host refuses it by name (limits)."""
    name, sess = board
    scene = parse_scene(hardcases.KINDS[kind](seed))
    h = sess.hello_info
    too_big = scene.width > h.max_width or len(scene.spheres) > h.max_spheres \
        or len(scene.lights) > h.max_lights
    # the refusals are the board's announced limits at work, counted, not a way to pass
    assert too_big == (kind in REFUSED[name]), (name, kind, "refusal not as expected")
    if too_big:
        with pytest.raises(SceneError):
            sess.load_scene(scene)
        return
    got = render(sess, scene).image
    want = render(sim, scene).image
    assert np.array_equal(got, want), f"{int((got != want).any(-1).sum())} pixels differ from sim"
