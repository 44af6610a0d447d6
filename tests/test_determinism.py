"""One profile, five instruction sets, the same pixels: the number kernels are integer
arithmetic whose every rounding is fixed by the C code, so x86-64 (sim), ARMv6-M (micro:bit),
ARMv7-M (MPS2 AN385), the RP2040's Cortex-M0+ (Pico, under rp2040js), RV32IMAC (HiFive1) and
the 8-bit AVR (Uno, at its limits) must compute the same bytes. fx32-12 runs on all of them,
fx64 on all but the Uno (whose 2 KB it overruns).

Each device is skipped, with the reason, when its tier's tools are missing; its tier's
FIXRAY_REQUIRE_* switch (as in CI) turns that into a failure."""

from __future__ import annotations

import numpy as np
import pytest

from fixray.devices import qemu, rp2040js, simavr
from fixray.scene import load_scene, parse_scene
from conftest import render_on, require_tools, session_on

# device -> (its tier's switch, the tools that tier lacks here)
TIERS = {
    "qemu-microbit": ("FIXRAY_REQUIRE_BOARDS", lambda: qemu.missing_tools("microbit")),
    "qemu-mps2-an385": ("FIXRAY_REQUIRE_BOARDS", lambda: qemu.missing_tools("mps2-an385")),
    "qemu-hifive1": ("FIXRAY_REQUIRE_RISCV", lambda: qemu.missing_tools("hifive1")),
    "rp2040js-pico": ("FIXRAY_REQUIRE_PICO", rp2040js.missing_tools),
    "simavr-uno": ("FIXRAY_REQUIRE_AVR", simavr.missing_tools),
}
RUNS = [(dev, prof) for prof in ("fx32-12", "fx64") for dev in TIERS
        if not (dev == "simavr-uno" and prof == "fx64")]


def small_scenes() -> list:
    """uno4 and random scenes within the Uno's limits (64 wide, 4 spheres, 1 light), with
    every effect, so one set runs on every device."""
    scenes = [load_scene("uno4")]
    rng = np.random.default_rng(20261218)
    for i in range(3):
        spheres = [{"center": [float(rng.uniform(0, 64)), float(rng.uniform(0, 48)),
                               float(rng.uniform(2, 30))],
                    "radius": float(rng.uniform(3, 16)),
                    "color": [int(c) for c in rng.integers(0, 256, 3)],
                    "ks": float(rng.uniform(0, 1)), "n": int(rng.integers(1, 200))}
                   for _ in range(int(rng.integers(2, 5)))]
        scenes.append(parse_scene({"width": 64, "height": 48,
                                   "viewer": [32.0, 24.0, float(rng.uniform(60, 200))],
                                   "light": [float(rng.uniform(-40, 100)),
                                             float(rng.uniform(-40, 90)),
                                             float(rng.uniform(40, 200))],
                                   "shadow": {"background": 0.4, "sphere_diffuse": 0.2},
                                   "spheres": spheres}, f"random-{i}"))
    return scenes


SCENES = small_scenes()


@pytest.fixture(scope="module")
def sim_images():
    """The host build's images per profile: what every other instruction set must match."""
    out = {}
    for prof in ("fx32-12", "fx64"):
        dev = "sim" if prof == "fx64" else f"sim:{prof}"
        gen = session_on(dev, window_limit=255)
        sess = next(gen)
        out[prof] = [render_on(sess, s) for s in SCENES]
        gen.close()
    return out


@pytest.mark.parametrize("device,profile", RUNS, ids=[f"{d}:{p}" for d, p in RUNS])
def test_same_pixels_on_every_instruction_set(device, profile, sim_images):
    switch, missing = TIERS[device]
    require_tools(switch, missing(), device)
    gen = session_on(f"{device}:{profile}", timeout=60.0)
    sess = next(gen)
    try:
        assert sess.hello_info.profile == profile, "the image is not the profile asked for"
        for scene, want in zip(SCENES, sim_images[profile]):
            got = render_on(sess, scene)
            n = int((got != want).any(-1).sum())
            assert n == 0, f"{scene.name}: {n} pixels differ from sim:{profile}"
    finally:
        gen.close()
