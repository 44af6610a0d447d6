"""Choosing a USB device by usb / usb:VID:PID / usb:VID:PID:SERIAL, and `fixray ports`."""

import json
import sys

import pytest
import usb.backend.libusb1
import usb.core

from fixray.cli import main
from fixray.errors import LinkError
from fixray.devices.usb import backend as usb_backend
from fixray.devices.usb import select
from fixray.devices.usb.simbackend import SimBackend, SimUsbDevice

# descriptors and strings only: no firmware behind these, nothing is transferred
BOARD_A = dict(serial="FXA", address=3)
BOARD_B = dict(serial="FXB", address=4)
OTHER_CDC = dict(serial="ARDU", vid=0x2341, pid=0x8036, interface_name="CDC Data", address=5)
VENDOR = dict(serial="VND", vid=0x1209, pid=0x0002, layout="vendor", address=6)


def _backend(*boards):
    return SimBackend([SimUsbDevice(**b) for b in boards])


def test_parse_names():
    assert select.parse("usb") == select.Spec()
    assert select.parse("usb:0d28:0204") == select.Spec(0x0D28, 0x0204, None)
    assert select.parse("usb:0D28:0204:9900ab:cd") == select.Spec(0x0D28, 0x0204, "9900ab:cd")
    for bad in ("usb:", "usb:d28:204", "usb:0d28", "usb:0d28:02041", "usbx"):
        with pytest.raises(select.DeviceSpecError, match=repr(bad)):
            select.parse(bad)


def test_bare_usb_takes_the_one_fixray_device_and_ignores_other_cdc():
    dev, fn = select.choose("usb", _backend(BOARD_A, OTHER_CDC))
    assert dev.serial_number == "FXA" and fn.kind == "cdc-acm"
    assert (fn.comm_intf, fn.data_intf, fn.ep_in, fn.ep_out) == (0, 1, 0x81, 0x02)


def test_bare_usb_refuses_to_guess_between_two_boards():
    with pytest.raises(LinkError, match="2 USB devices match.*usb:1209:0001:FXA.*FXB"):
        select.choose("usb", _backend(BOARD_A, BOARD_B))


def test_serial_number_picks_one_board():
    dev, _ = select.choose("usb:1209:0001:FXB", _backend(BOARD_A, BOARD_B))
    assert dev.serial_number == "FXB" and dev.address == 4


def test_vid_pid_reaches_a_plain_cdc_device_the_bare_name_skips():
    be = _backend(OTHER_CDC)
    with pytest.raises(LinkError, match="no fixray-capable USB device"):
        select.choose("usb", be)
    dev, fn = select.choose("usb:2341:8036", be)
    assert fn.kind == "cdc-acm" and dev.serial_number == "ARDU"


def test_vendor_interface_found_by_class_and_subclass():
    _, fn = select.choose("usb", _backend(VENDOR))
    assert (fn.kind, fn.comm_intf, fn.data_intf, fn.ep_out) == ("vendor", None, 0, 0x01)


def test_malformed_name_is_a_usage_error(capsys):
    assert main(["info", "--device", "usb:zz:0204"]) == 1
    assert "usb:zz:0204" in capsys.readouterr().err


def _ports_json(capsys):
    rc = main(["ports", "--json"])
    out, err = capsys.readouterr()
    assert rc == 0
    return json.loads(out), err


def test_ports_lists_usb_devices_when_present(monkeypatch, capsys):
    monkeypatch.setattr(usb_backend, "load", lambda: (_backend(BOARD_A, OTHER_CDC, VENDOR), None))
    rows, err = _ports_json(capsys)
    usb_rows = {r["device"]: r for r in rows if r["kind"] == "usb"}
    assert set(usb_rows) == {"usb:1209:0001:FXA", "usb:1209:0002:VND"}
    a = usb_rows["usb:1209:0001:FXA"]
    assert (a["vid_pid"], a["serial_number"], a["interface"]) == ("1209:0001", "FXA", "cdc-acm")
    assert a["description"] == "fixray simulated device"
    assert err == ""


def test_ports_with_no_usb_devices(monkeypatch, capsys):
    monkeypatch.setattr(usb_backend, "load", lambda: (_backend(), None))
    rows, err = _ports_json(capsys)
    assert all(r["kind"] == "serial" for r in rows) and err == ""


def _serial_ports():
    from serial.tools import list_ports

    return sorted(p.device for p in list_ports.comports())


@pytest.mark.parametrize("missing", ["pyusb", "libusb"])
def test_ports_without_libusb_says_so_once_and_lists_serial(monkeypatch, capsys, missing):
    usb_backend.load.cache_clear()
    if missing == "pyusb":
        monkeypatch.setitem(sys.modules, "usb.backend.libusb1", None)  # import fails
    else:
        import libusb_package

        monkeypatch.setattr(libusb_package, "find_library", lambda name: None)
        monkeypatch.setattr(usb.backend.libusb1, "_lib_object", None)
        monkeypatch.setattr(usb.backend.libusb1, "_lib", None)
    try:
        rows, err = _ports_json(capsys)
    finally:
        usb_backend.load.cache_clear()
    assert [r["device"] for r in rows] == _serial_ports()
    assert len(err.strip().splitlines()) == 1
    assert "USB devices not listed" in err
    assert {"pyusb": "pyusb is not installed", "libusb": "could not be loaded"}[missing] in err


def test_usb_device_without_libusb_is_a_link_failure(monkeypatch, capsys):
    monkeypatch.setattr(usb_backend, "load", lambda: (None, "pyusb is not installed (test)"))
    assert main(["info", "--device", "usb"]) == 3
    assert "USB is unavailable: pyusb is not installed" in capsys.readouterr().err


def test_unreadable_serial_number_is_reported_not_mistaken_for_absence(monkeypatch):
    # without permission to open a device, libusb cannot read its string descriptors
    be = _backend(BOARD_A)

    def denied(dev_handle, *args):
        raise usb.core.USBError("Access denied (insufficient permissions)", -3, 13)

    monkeypatch.setattr(be, "ctrl_transfer", denied)
    with pytest.raises(LinkError, match="cannot read the serial number of usb:1209:0001"):
        select.choose("usb:1209:0001:FXA", be)


def test_no_permission_to_open_points_at_the_udev_rule(monkeypatch):
    from fixray.devices.usb.connect import open_on

    be = _backend(BOARD_A)

    def denied(dev):
        raise usb.core.USBError("Access denied (insufficient permissions)", -3, 13)

    monkeypatch.setattr(be, "open_device", denied)
    with pytest.raises(LinkError, match="no permission to use usb:1209:0001.*udev rule"):
        open_on("usb:1209:0001", be, 115200, 0.2)
