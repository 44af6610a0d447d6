"""Every image is the one recorded before a refactoring of firmware/: the bundled scenes, the
hard cases and seeded random scenes (tools/image_hashes.py), on every number profile and
build variant of the simulated device, and on the boards. A change to the firmware that
is meant to change no pixel fails here if it changes one; one that is meant to change
images re-records the file (`python tools/image_hashes.py record`) in the same commit.

The boards run a subset that fits CI time (the bundled scenes and the hard cases on the
micro:bit's fx64 and fx32-8, the Cortex-M4F's f32 and the Uno); `tools/image_hashes.py
check` runs all of them. Skipped, with the reason, where QEMU or simavr is missing; under
FIXRAY_REQUIRE_BOARDS=1 / FIXRAY_REQUIRE_AVR=1 that is a failure."""

from __future__ import annotations

import json
import os
import sys

import pytest

from fixray.devices import build as project
from fixray.devices import qemu, simavr

ROOT = project.root()
sys.path.insert(0, str(ROOT / "tools"))
import image_hashes  # noqa: E402

RECORDED = json.loads(image_hashes.HASHES.read_text())["devices"]
SCENES = image_hashes.scenes()
BOARD_SUBSET = {"qemu-microbit": ("bundled/", "hard/"), "qemu-microbit:fx32-8": ("bundled/",),
                "qemu-mps2-an386:f32": ("bundled/",), "simavr-uno": ("bundled/", "hard/")}


def _changed(device, prefixes=("",)):
    wanted = {k: v for k, v in SCENES.items() if k.startswith(prefixes)}
    got = image_hashes.render_all(device, wanted)
    want = RECORDED[device]
    return [f"{n}: recorded {want.get(n)}, now {h}" for n, h in got.items() if want.get(n) != h]


def test_every_scene_of_the_set_is_recorded():
    for dev in image_hashes.SIM_DEVICES + image_hashes.BOARD_DEVICES:
        assert set(RECORDED[dev]) == set(SCENES), dev
    # the set is not trivially uniform: every profile tells its scenes apart
    assert len(set(RECORDED["sim"].values())) == len(SCENES)


def test_fit_cuts_a_scene_to_what_the_device_announces():
    from fixray.protocol import Hello

    hello = Hello(version=1, profile="fx32-12", coord_frac=12, coef_frac=16, max_spheres=4,
                  max_lights=1, max_width=64, features=0x01, pixel_formats=1, rx_max=52,
                  compressions=1, board="uno", tick_unit="cycles")
    fitted = image_hashes.fit(SCENES["bundled/many"], hello)
    assert fitted.width == 64 and len(fitted.spheres) == 4 and len(fitted.lights) == 1
    assert fitted.effects == ("diffuse",)


@pytest.mark.parametrize("device", image_hashes.SIM_DEVICES)
def test_sim_images_are_as_recorded(device):
    assert _changed(device) == []


def _board_missing(device):
    if device.startswith("simavr"):
        return simavr.missing_tools(), "FIXRAY_REQUIRE_AVR"
    return qemu.missing_tools(), "FIXRAY_REQUIRE_BOARDS"


@pytest.mark.parametrize("device", sorted(BOARD_SUBSET))
def test_board_images_are_as_recorded(device):
    missing, require = _board_missing(device)
    if missing:
        if os.environ.get(require) == "1":
            pytest.fail(f"{require}=1 but {', '.join(missing)} is missing")
        pytest.skip(f"{device} needs {', '.join(missing)}")
    assert _changed(device, BOARD_SUBSET[device]) == []
