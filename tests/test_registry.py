"""The device registry (host/fixray/devices/registry.py): every kind a user can name resolves
to its entry, a name no kind takes is a usage error listing the kinds, the --device help
and `fixray doctor` show every entry, and doctor's availability is what is installed."""

from __future__ import annotations

import json
import os
import re
import shutil

import pytest

from fixray.cli import DEVICE_HELP, main
from fixray.devices import KINDS, open_link
from fixray.devices import registry

# names as the README, --device help and docs write them, with the entry each belongs to
EXAMPLES = {
    "sim": "sim", "sim:asan": "sim:VARIANT", "sim:fx32-12": "sim:VARIANT",
    "sim:fx64": "sim:VARIANT", "sim-tcp": "sim-tcp",
    "usb-sim": "usb-sim[:VARIANT]", "usb-sim:asan": "usb-sim[:VARIANT]",
    "qemu-microbit": "qemu-microbit[:PROFILE]", "qemu-microbit:f32": "qemu-microbit[:PROFILE]",
    "qemu-mps2-an385": "qemu-mps2-an385[:PROFILE]",
    "qemu-mps2-an386:fx32-12": "qemu-mps2-an386[:PROFILE]",
    "qemu-hifive1": "qemu-hifive1[:PROFILE]",
    "qemu-mps2-an385-flat": "qemu-mps2-an385-flat[:PROFILE]",
    "qemu-mps2-an385-noshadows": "qemu-mps2-an385-noshadows[:PROFILE]",
    "qemu-mps2-an385-nohighlights": "qemu-mps2-an385-nohighlights[:PROFILE]",
    "simavr-uno": "simavr-uno[:PROFILE]", "simavr-uno:fx64": "simavr-uno[:PROFILE]",
    "rp2040js-pico": "rp2040js-pico[:PROFILE]", "rp2040js-pico:fx32-8": "rp2040js-pico[:PROFILE]",
    "usb": "usb, usb:VID:PID[:SERIAL]", "usb:0d28:0204": "usb, usb:VID:PID[:SERIAL]",
    "usb:0d28:0204:9900000": "usb, usb:VID:PID[:SERIAL]",
    "/dev/ttyACM0": "PATH, COMn", "COM3": "PATH, COMn", "./pty": "PATH, COMn",
    "socket://127.0.0.1:9": "SCHEME://...", "loop://": "SCHEME://...",
    "rfc2217://host:2217": "SCHEME://...",
}


@pytest.mark.parametrize("name", EXAMPLES)
def test_every_documented_name_resolves_to_its_kind(name):
    kind, _ = registry.resolve(name)
    assert kind.name == EXAMPLES[name]


def test_every_kind_has_an_example_and_a_summary():
    assert {k.name for k in KINDS} == set(EXAMPLES.values())
    assert all(k.summary and "\n" not in k.summary for k in KINDS)


UNKNOWN = ["qemu-nosuch", "simavr-mega", "rp2040js-pico2", "foo", "sim-udp", "usbx",
           "qemu-microbit:fx99", "simavr-uno:nosuch", "sim:nosuch"]


@pytest.mark.parametrize("name", UNKNOWN)
def test_an_unknown_name_is_a_usage_error_that_lists_the_kinds(name, capsys):
    assert main(["info", "--device", name]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and name.partition(":")[0] in err
    if ":" in name and not name.startswith("sim:"):
        assert "fx32-12" in err                         # the profiles it would take
    elif name.startswith("sim:"):
        assert "asan" in err and "fx32-8" in err        # the variants it would take
    else:
        assert all(k.name in err for k in KINDS)        # every kind


def test_device_help_lists_every_entry(capsys):
    assert main(["render", "--help"]) == 0
    shown = re.sub(r"\s+", "", capsys.readouterr().out)   # argparse wraps at hyphens
    for k in KINDS:
        assert k.name in DEVICE_HELP
        assert re.sub(r"\s+", "", k.name) in shown


def test_doctor_json_lists_every_kind_with_what_is_installed(capsys):
    assert main(["doctor", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert [k["kind"] for k in rep["kinds"]] == [k.name for k in KINDS]
    for k in rep["kinds"]:
        tools = k["needs"]["tools"]
        assert tools == {t: shutil.which(t) is not None for t in tools}
        if not all(tools.values()):
            assert not k["available"] and k["install"]
            assert set(t for t, ok in tools.items() if not ok) <= set(k["missing"])
        assert k["available"] == (not k["missing"])
    sim = next(k for k in rep["kinds"] if k["kind"] == "sim")
    assert set(sim["needs"]["tools"]) >= {"make"} and sim["env"]   # FIXRAY_SIM_VARIANT, said


def test_doctor_without_the_tools_says_what_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("PATH", str(tmp_path))   # nothing on PATH: nothing that builds works
    assert main(["doctor"]) == 0
    out = capsys.readouterr().out
    sim_line = next(i for i, ln in enumerate(out.splitlines()) if ln.startswith("sim "))
    assert " no " in out.splitlines()[sim_line]
    assert "missing: make" in out and "install (Debian): make" in out
    assert "gcc-arm-none-eabi" in out and "qemu-system-arm" in out and "gcc-avr" in out
    assert "nodejs" in out


def test_sim_fx64_is_the_default_build_and_closing_stops_it():
    with open_link("sim:fx64") as link:
        proc = link.proc
        assert proc.poll() is None
    assert proc.wait(timeout=10) is not None   # the ExitStack stopped the device


def test_the_sim_variant_switch_applies_to_plain_sim(monkeypatch):
    """FIXRAY_SIM_VARIANT (documented in the sim entry, used by make sanitize) opens plain
    'sim' as the variant."""
    from fixray.devices import sim

    monkeypatch.setenv("FIXRAY_SIM_VARIANT", "fx32-12")
    with open_link("sim") as link:
        assert os.path.basename(link.proc.args[0]) == sim.sim_binary("fx32-12").name
