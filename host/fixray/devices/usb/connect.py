"""From a --device name to an open UsbPort: `usb`, `usb:VID:PID[:SERIAL]`, `usb-sim`.

`usb-sim` is the simulated firmware (fixray-sim, over TCP) behind the simulated USB device
of simbackend.py; from pyusb's core upwards it takes the same path as a real board: find,
choose, UsbPort. FIXRAY_USB_SIM_FAULTS injects faults into it (see simbackend.py).
"""

from __future__ import annotations

import os
import socket
from contextlib import ExitStack

from ...errors import LinkError


def open_usb(device: str, baudrate: int, timeout: float, stack: ExitStack):
    """The open UsbPort of a usb name; raises LinkError (or DeviceSpecError) if it cannot.
    Nothing is started, so `stack` gets nothing to stop."""
    from . import select

    select.parse(device)  # a malformed name is a usage error, even without libusb
    from .backend import load

    backend, why_not = load()
    if backend is None:
        raise LinkError(f"cannot open {device}: USB is unavailable: {why_not}")
    return open_on(device, backend, baudrate, timeout)


def open_usb_sim(baudrate: int, timeout: float, variant: str, stack: ExitStack):
    """The open UsbPort of usb-sim; what it started is stopped by `stack`."""
    from .simbackend import Faults

    try:
        faults = Faults.parse(os.environ.get("FIXRAY_USB_SIM_FAULTS", ""))
    except ValueError as exc:
        raise LinkError(str(exc)) from None
    layout = os.environ.get("FIXRAY_USB_SIM_LAYOUT", "cdc")
    backend, _ = start_usb_sim(layout, faults, variant, stack)
    return open_on("usb", backend, baudrate, timeout, shown_as="usb-sim")


def start_usb_sim(layout: str, faults, variant: str, stack: ExitStack):
    """(backend, SimUsbDevice): fixray-sim started, plugged into a SimBackend; `stack`
    stops the simulator and closes its socket."""
    from .. import sim
    from .simbackend import SimBackend, SimUsbDevice

    proc, url = sim.start_sim(variant, tcp=True)
    stack.callback(sim.stop, proc)
    host, _, port = url[len("socket://"):].rpartition(":")
    # a plain socket, not pyserial: recv() hands over whatever the firmware has written
    wire = socket.create_connection((host, int(port)))
    stack.callback(wire.close)
    wire.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    simdev = SimUsbDevice(wire, layout=layout, faults=faults)
    return SimBackend([simdev]), simdev


def open_on(device: str, backend, baudrate: int, timeout: float, shown_as: str | None = None):
    import serial

    from .select import choose, name_of
    from .transport import UsbPort

    dev, fn = choose(device, backend)
    name = shown_as or name_of(dev)
    try:
        return UsbPort(dev, fn, name, baudrate=baudrate, timeout=timeout)
    except serial.SerialException as exc:
        raise LinkError(f"cannot open {device}: {exc}") from None
