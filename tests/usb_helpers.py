"""A simulated USB board wired to a fresh fixray-sim, for the USB tests."""

from contextlib import ExitStack, contextmanager

from fixray.devices.usb.connect import open_on, start_usb_sim


@contextmanager
def usb_sim(layout="cdc", faults=None):
    """Yields (backend, SimUsbDevice); stops the firmware process afterwards."""
    with ExitStack() as stack:
        yield start_usb_sim(layout, faults, "", stack)


@contextmanager
def usb_port(be, device="usb", timeout=0.2):
    port = open_on(device, be, 115200, timeout)
    try:
        yield port
    finally:
        port.close()
