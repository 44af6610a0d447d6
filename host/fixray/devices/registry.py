"""Opening a device: every device is a pyserial URL or a named device, resolved here.

    sim            the firmware built for this machine, on a pty (started and stopped here)
    sim-tcp        the same behind a TCP socket (socket://)
    qemu-microbit, qemu-mps2-an385, qemu-mps2-an386, qemu-hifive1
                   the board's firmware image under QEMU, its UART on a socket (qemu.py)
    simavr-uno, simavr-uno:PROFILE
                   the Arduino Uno's firmware ELF under simavr, its USART on a pty (simavr.py)
    rp2040js-pico, rp2040js-pico:PROFILE
                   the Raspberry Pi Pico's UF2 image under rp2040js, UART0 on a socket
    /dev/ttyACM0   a real board on a serial port
    socket://h:p, loop://, rfc2217://...   any pyserial URL
    usb, usb:VID:PID[:SERIAL]   a board over libusb (host/fixray/devices/usb), no serial driver
    usb-sim        the simulated firmware behind a simulated USB device (pyusb IBackend)

so every test and command can run against every device by changing only --device.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import serial

from . import qemu, rp2040js, sim, simavr
from ..errors import LinkError

NAMED = {
    "sim": "the firmware's protocol loop and core built for this machine, on a pty",
    "sim-tcp": "the same, behind a TCP socket on 127.0.0.1",
    "sim:VARIANT": "a variant build of the simulated device (Makefile SIM_FLAGS_*: asan, "
                   "nocull, flat, noshadows, nohighlights, onelight, uno)",
    "usb-sim": "the simulated device behind a simulated CDC-ACM USB device driven through pyusb",
    **{f"qemu-{b}": f"the {b} firmware image ({q.cpu}) under QEMU"
       for b, q in qemu.BOARDS.items()},
    "simavr-uno": "the Arduino Uno firmware image (ATmega328P, 16 MHz) under simavr, cycle-exact",
    "simavr-uno:PROFILE": "the same, built with number profile PROFILE (fx64, fx32-F, f32)",
    "rp2040js-pico": "the Raspberry Pi Pico UF2 image (RP2040, Cortex-M0+) under rp2040js",
    "rp2040js-pico:PROFILE": "the same, built with number profile PROFILE",
}


@dataclass
class Link:
    port: serial.SerialBase
    name: str
    note: str = ""   # how to read the device's ticks, when it is not self-evident
    _cleanup: list = field(default_factory=list)
    reset: object = None   # resets the device, where this tool can (the simulator)
    proc: object = None    # the simulator's process, when the device is one
    # An emulated board's ticks count emulated instructions or cycles, so they are exact
    # only if nothing reaches it while it times its rows: the host then grants the whole
    # request's credit up front (Session.window_limit, README "Boards").
    exact_window: bool = False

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
    note = ""
    emulated = False   # an emulated board (QEMU, rp2040js, simavr): exact ticks
    if device == "usb-sim" or device == "usb" or device.startswith("usb:"):
        from .usb.connect import open_usb, open_usb_sim  # pyusb only when USB is asked for

        if device == "usb-sim":
            port, cleanup = open_usb_sim(baudrate or 115200, timeout,
                                         os.environ.get("FIXRAY_SIM_VARIANT", ""))
        else:
            port, cleanup = open_usb(device, baudrate or 115200, timeout)
        return Link(port=port, name=device, _cleanup=cleanup)
    if device.startswith("qemu-") and device.partition(":")[0] in NAMED:
        board, _, profile = device[len("qemu-"):].partition(":")   # qemu-BOARD[:PROFILE]
        qproc, url = qemu.start(board, profile=profile)
        cleanup.append(lambda: qemu.stop(qproc))
        note, emulated = qemu.tick_note(board), True
    elif device == "rp2040js-pico" or device.startswith("rp2040js-pico:"):
        rproc, url = rp2040js.start(profile=device.partition(":")[2])
        cleanup.append(lambda: rp2040js.stop(rproc))
        note, emulated = rp2040js.tick_note(), True
    elif device == "simavr-uno" or device.startswith("simavr-uno:"):
        proc, url = simavr.start(profile=device.partition(":")[2])
        cleanup.append(lambda: simavr.stop(proc))
        note, emulated = simavr.tick_note(), True
    elif device in ("sim", "sim-tcp") or device.startswith("sim:"):
        variant = device[4:] if device.startswith("sim:") else os.environ.get("FIXRAY_SIM_VARIANT", "")
        proc, url = sim.start_sim(variant, tcp=device == "sim-tcp", baud=baudrate)
        cleanup.append(lambda: sim.stop(proc))
        reset = lambda: sim.reset(proc)  # noqa: E731
    else:
        url = device
    try:
        if url.startswith("socket://"):
            from .tcp import TcpSerial

            port = TcpSerial(url, baudrate=baudrate or 115200, timeout=timeout)
        else:
            port = serial.serial_for_url(url, baudrate=baudrate or 115200, timeout=timeout)
    except (serial.SerialException, ValueError, OSError) as exc:
        for fn in cleanup:
            fn()
        raise LinkError(f"cannot open {device}: {exc}") from None
    return Link(port=port, name=device, note=note, _cleanup=cleanup, reset=reset, proc=proc,
                exact_window=emulated)
