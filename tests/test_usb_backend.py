"""The real libusb-1.0 backend loads in the project's environment (from libusb-package)."""

import usb.backend.libusb1
import usb.core

from fixray.usb import backend


def test_libusb1_backend_loads_from_the_environment():
    be, why_not = backend.load()
    assert why_not is None
    assert isinstance(be, usb.backend.libusb1._LibUSB)
    # enumeration through it works, with or without devices on this machine
    assert isinstance(list(usb.core.find(find_all=True, backend=be)), list)
