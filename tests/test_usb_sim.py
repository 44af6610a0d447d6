"""The USB transport through pyusb's real core on the simulated CDC-ACM / vendor device,
whose bulk endpoints carry the simulated firmware's bytes."""

import struct

import numpy as np
import pytest
import usb.core
import usb.util

from fixray.cli import main
from fixray.compare import load_rgb
from fixray.session import Session
from fixray.scene import load_scene
from fixray.devices.usb.simbackend import Faults
from usb_helpers import usb_port, usb_sim


def test_pyusb_sees_a_cdc_acm_function_in_the_descriptors():
    with usb_sim() as (be, _):
        dev = usb.core.find(backend=be, idVendor=0x1209, idProduct=0x0001)
        assert dev is not None and dev.serial_number == "FXSIM0001"
        comm, data = dev[0][(0, 0)], dev[0][(1, 0)]
        assert (comm.bInterfaceClass, comm.bInterfaceSubClass) == (0x02, 0x02)
        assert data.bInterfaceClass == 0x0A
        assert usb.util.get_string(dev, data.iInterface) == "fixray"
        eps = {e.bEndpointAddress: e.wMaxPacketSize for e in data}
        assert eps == {0x81: 64, 0x02: 64}
        # the configuration descriptor on endpoint 0 is the one pyusb parsed
        raw = dev.ctrl_transfer(0x80, 6, 0x0200, 0, 255)
        assert struct.unpack_from("<H", raw, 2)[0] == len(raw) == dev[0].wTotalLength


def test_opening_claims_the_function_and_sets_line_coding_and_dtr():
    with usb_sim() as (be, simdev):
        assert simdev.kernel_bound == {0, 1}  # cdc_acm holds it until we detach
        with usb_port(be) as port:
            assert simdev.claimed == {0, 1} and not simdev.kernel_bound
            assert simdev.line_coding == struct.pack("<IBBB", 115200, 0, 0, 8)
            assert simdev.line_state == 3
            port.baudrate = 1000000
            assert struct.unpack_from("<I", simdev.line_coding)[0] == 1000000
            port.dtr = False
            assert simdev.line_state == 2
        assert simdev.line_state == 0 and not simdev.claimed
        assert simdev.kernel_bound == {0, 1}  # handed back to the OS driver


def test_usb_sim_render_is_bit_identical_to_sim(tmp_path):
    a, b = tmp_path / "sim.png", tmp_path / "usb.png"
    assert main(["render", "demo", "-o", str(a), "--device", "sim"]) == 0
    assert main(["render", "demo", "-o", str(b), "--device", "usb-sim"]) == 0
    assert np.array_equal(load_rgb(a), load_rgb(b))


def test_vendor_bulk_interface_renders(tmp_path, monkeypatch):
    monkeypatch.setenv("FIXRAY_USB_SIM_LAYOUT", "vendor")
    a, b = tmp_path / "sim.png", tmp_path / "usb.png"
    assert main(["render", "many", "-o", str(a), "--device", "sim"]) == 0
    assert main(["render", "many", "-o", str(b), "--device", "usb-sim"]) == 0
    assert np.array_equal(load_rgb(a), load_rgb(b))


def test_an_endpoint_stays_halted_until_clear_halt():
    # what makes the transport's stall handling necessary: the device keeps stalling
    with usb_sim(faults=Faults(stall={0x02})) as (be, _):
        dev = usb.core.find(backend=be)
        dev.detach_kernel_driver(1)
        usb.util.claim_interface(dev, 1)
        for _ in range(2):
            with pytest.raises(usb.core.USBError) as exc:
                dev.write(0x02, b"\x00", timeout=100)
            assert exc.value.backend_error_code == -9
        dev.clear_halt(0x02)
        assert dev.write(0x02, b"\x00", timeout=100) == 1
        usb.util.dispose_resources(dev)


@pytest.mark.parametrize("ep", [0x81, 0x02])
def test_stalls_are_cleared_and_the_render_is_unchanged(ep):
    scene = load_scene("flat")
    with usb_sim() as (be, _):
        with usb_port(be) as port:
            want = _render(port, scene)
    with usb_sim(faults=Faults(stall={ep})) as (be, _):
        with usb_port(be) as port:
            got = _render(port, scene)
            assert port.usb_stats["stalls_cleared"] == 1
    assert np.array_equal(got, want)


def test_read_times_out_with_a_short_read():
    with usb_sim() as (be, _):
        with usb_port(be, timeout=0.05) as port:
            while port.read(4096):  # the boot HELLO, if the firmware's was still queued
                pass
            assert port.read(10) == b""  # nothing asked, nothing sent
            assert port.usb_stats["in_timeouts"] >= 2


def test_unplug_mid_render_exits_3_with_only_the_partial_image(tmp_path, monkeypatch, capsys):
    # 50 000 bytes is inside line 51 or so of demo: the device vanishes mid-frame
    monkeypatch.setenv("FIXRAY_USB_SIM_FAULTS", "unplug_after=50000")
    out = tmp_path / "demo.png"
    rc = main(["render", "demo", "-o", str(out), "--device", "usb-sim", "--timeout", "0.5"])
    err = capsys.readouterr().err.strip()
    assert rc == 3
    assert len(err.splitlines()) == 1 and "unplugged" in err, err
    assert not out.exists()
    # the lines that came before the unplug are saved (README), and nothing else is left
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.partial.png"]
    assert "lines saved to" in err


def test_a_device_that_stops_answering_exits_3(monkeypatch, capsys):
    monkeypatch.setenv("FIXRAY_USB_SIM_FAULTS", "mute")
    rc = main(["info", "--device", "usb-sim", "--timeout", "0.2", "--retries", "1"])
    assert rc == 3
    assert "no reply from device after 1 retries at HELLO" in capsys.readouterr().err


def _render(port, scene):
    sess = Session(port, timeout=2.0)
    sess.hello()
    sess.load_scene(scene)
    return sess.render(scene).image
