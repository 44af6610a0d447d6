"""Opening a device: every device is a pyserial URL or a named device, resolved here.

    sim            the firmware built for this machine, on a pty (started and stopped here)
    sim-tcp        the same behind a TCP socket (socket://)
    /dev/ttyACM0   a real board on a serial port
    socket://h:p, loop://, rfc2217://...   any pyserial URL

so every test and command can run against every device by changing only --device.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import serial

from . import sim
from .errors import LinkError

NAMED = {
    "sim": "the firmware's protocol loop and core built for this machine, on a pty",
    "sim-tcp": "the same, behind a TCP socket on 127.0.0.1",
}


@dataclass
class Link:
    port: serial.SerialBase
    name: str
    _cleanup: list = field(default_factory=list)
    reset: object = None   # resets the device, where this tool can (the simulator)
    proc: object = None    # the simulator's process, when the device is one

    def close(self) -> None:
        try:
            self.port.close()
        finally:
            for fn in reversed(self._cleanup):
                fn()
            self._cleanup.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def open_link(device: str, baudrate: int | None = None, timeout: float = 0.02) -> Link:
    """Opens `device` (see module docs). `timeout` is the per-read poll interval.
    `baudrate` sets a serial port's rate (default 115200), and paces the simulator's
    output to a UART at that rate (default: unpaced)."""
    cleanup, reset, proc = [], None, None
    if device in ("sim", "sim-tcp"):
        proc, url = sim.start_sim(os.environ.get("FIXRAY_SIM_VARIANT", ""),
                                  tcp=device == "sim-tcp", baud=baudrate)
        cleanup.append(lambda: sim.stop(proc))
        reset = lambda: sim.reset(proc)  # noqa: E731
    else:
        url = device
    try:
        port = serial.serial_for_url(url, baudrate=baudrate or 115200, timeout=timeout)
    except (serial.SerialException, ValueError, OSError) as exc:
        for fn in cleanup:
            fn()
        raise LinkError(f"cannot open {device}: {exc}") from None
    return Link(port, device, cleanup, reset, proc)
