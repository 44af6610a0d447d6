"""The real libusb-1.0 backend loads in the project's environment (from libusb-package)."""

import usb.backend.libusb1
import usb.core

from fixray.devices.usb import backend


def test_libusb1_backend_loads_from_the_environment():
    be, why_not = backend.load()
    assert why_not is None
    assert isinstance(be, usb.backend.libusb1._LibUSB)
    # enumeration through it works (it raises when libusb cannot), with or without devices
    # on this machine, and what it finds are devices with their descriptors read
    found = list(usb.core.find(find_all=True, backend=be))
    assert all(isinstance(d, usb.core.Device) and 0 <= d.idVendor <= 0xFFFF for d in found)
    # the library behind it is libusb-1.0 itself, not a stand-in
    assert hasattr(be.lib, "libusb_init") and hasattr(be.lib, "libusb_get_device_list")
