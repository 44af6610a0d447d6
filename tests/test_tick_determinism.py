"""The README's claim, as written: under QEMU the device's tick counts are deterministic.
They count emulated instructions, so they are exact only if nothing reaches the board
while it times its rows; the host grants an emulated board the whole request's credit up
front (registry Link.exact_window), so no CREDIT arrives mid-render. This renders one scene
several times through the CLI, as a user would, on qemu-microbit while the machine is kept
busy (which moves the instants at which host bytes would arrive), and asserts identical
ticks."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from fixray.cli import main
from fixray.devices import open_link, qemu
from conftest import require_tools

require_tools("FIXRAY_REQUIRE_BOARDS", qemu.missing_tools("microbit"), "qemu-microbit")

RENDERS = 4
SCENE = "multilight"   # 240 rows: more than the default window (16), fewer than 255


@pytest.fixture
def busy_machine():
    """Keeps every core busy, so the host is slow and late as on a loaded machine."""
    burn = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
            for _ in range(os.cpu_count() or 2)]
    yield
    for p in burn:
        p.kill()
        p.wait()


def test_emulated_boards_are_granted_the_whole_window():
    with open_link("qemu-microbit") as link:
        assert link.exact_window
    with open_link("sim") as link:
        assert not link.exact_window   # a real-speed link keeps the host's buffer bound


def test_qemu_ticks_repeat_exactly_under_load(tmp_path, busy_machine):
    ticks = []
    for i in range(RENDERS):
        stats = tmp_path / f"s{i}.json"
        assert main(["render", SCENE, "--device", "qemu-microbit", "-o",
                     str(tmp_path / f"{i}.png"), "--stats-json", str(stats)]) == 0
        s = json.loads(stats.read_text())
        ticks.append(s["device_ticks"])
    assert len(set(ticks)) == 1, f"DONE's ticks differ across renders: {ticks}"
