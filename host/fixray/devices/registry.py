"""Every device fixray can open, one entry each: its name pattern, what it is, what it needs
here, and how it is started and stopped. `--device` help (cli.py) and `fixray doctor`
(doctor.py) are generated from KINDS; `open_link(name)` resolves a name to its entry.

The rule for a name: a registered kind (`sim`, `qemu-microbit:f32`, `usb:0d28:0204`, ...),
a serial port path (anything with a `/`, or COMn), or a pyserial URL (`scheme://...`).
Anything else, such as `qemu-nosuch` or a misspelt `simavr-mega`, is refused as a usage
error (exit 1) with the list of kinds, never opened as a serial port path.

Adding a board is adding an entry: a launcher module that builds and boots its image
(qemu.py's BOARDS, simavr.py, rp2040js.py), its Needs, and a Kind here.
"""

from __future__ import annotations

import os
import re
from contextlib import ExitStack
from dataclasses import dataclass, field
from typing import Callable, Optional

import serial

from . import qemu, rp2040js, sim, simavr
from .needs import Needs
from ..errors import LinkError, UsageError
from ..profiles import PROFILES

PYSERIAL = Needs(modules=("serial",), debian="python3-serial (a dependency of fixray)")
USB = Needs(modules=("usb", "libusb_package"), debian="libusb-1.0-0 (pyusb and libusb-package "
            "are dependencies of fixray)", check=lambda: _usb_why_not())


def _usb_why_not() -> Optional[str]:
    from .usb.backend import load

    return load()[1]


@dataclass
class Started:
    """What a kind's `start` hands back: the URL (or an open port) and what to know."""
    url: str = ""
    port: object = None     # an open serial-like port, for kinds that make their own (usb)
    note: str = ""          # how to read the device's ticks, when it is not self-evident
    reset: object = None    # resets the device, where this tool can (the simulator)
    proc: object = None     # the device's process, when it is one


@dataclass(frozen=True)
class Kind:
    name: str           # as --device writes it, with its parameters: qemu-microbit[:PROFILE]
    summary: str        # one line, for --device's help and fixray doctor
    pattern: str        # a regular expression the whole name matches; groups go to start
    start: Callable     # start(match, baudrate, timeout, stack) -> Started; stops go on stack
    needs: Needs = Needs()
    env: tuple = ()     # (variable, what it does): the environment switches it reads
    emulated: bool = False   # an emulated board: its ticks are exact (Link.exact_window)

    def match(self, device: str):
        return re.fullmatch(self.pattern, device)


def _profile(kind: str, profile: str) -> str:
    if profile and profile not in PROFILES:
        raise UsageError(f"--device {kind}:{profile}: unknown number profile (known: "
                         f"{', '.join(PROFILES)})")
    return profile


def _start_sim(m, baudrate, timeout, stack, tcp=False) -> Started:
    variant = m.group("variant") if "variant" in m.re.groupindex else None
    if variant is None:
        variant = os.environ.get("FIXRAY_SIM_VARIANT", "")
    variant = _sim_variant(variant)
    proc, url = sim.start_sim(variant, tcp=tcp, baud=baudrate)
    stack.callback(sim.stop, proc)
    return Started(url=url, reset=lambda: sim.reset(proc), proc=proc)


def _sim_variant(variant: str) -> str:
    """'' for the default build (fx64, also written sim:fx64), else a known variant."""
    if variant in ("", "fx64"):
        return ""
    known = sim.variants()
    if known and variant not in known:
        raise UsageError(f"--device sim:{variant}: unknown variant of the simulated device "
                         f"(known: {', '.join(known)}; firmware/build.mk's SIM_FLAGS_*)")
    return variant


def _start_qemu(m, baudrate, timeout, stack) -> Started:
    board, profile = m.group("board"), m.group("profile") or ""
    proc, url = qemu.start(board, profile=_profile(f"qemu-{board}", profile))
    stack.callback(qemu.stop, proc)
    return Started(url=url, note=qemu.tick_note(board))


def _start_simavr(m, baudrate, timeout, stack) -> Started:
    proc, url = simavr.start(profile=_profile("simavr-uno", m.group("profile") or ""))
    stack.callback(simavr.stop, proc)
    return Started(url=url, note=simavr.tick_note(), proc=proc)


def _start_pico(m, baudrate, timeout, stack) -> Started:
    proc, url = rp2040js.start(profile=_profile("rp2040js-pico", m.group("profile") or ""))
    stack.callback(rp2040js.stop, proc)
    return Started(url=url, note=rp2040js.tick_note())


def _start_usb(m, baudrate, timeout, stack) -> Started:
    from .usb.connect import open_usb  # pyusb only when USB is asked for

    return Started(port=open_usb(m.group(0), baudrate or 115200, timeout, stack))


def _start_usb_sim(m, baudrate, timeout, stack) -> Started:
    from .usb.connect import open_usb_sim

    variant = m.group("variant")
    variant = _sim_variant(os.environ.get("FIXRAY_SIM_VARIANT", "") if variant is None
                           else variant)
    return Started(port=open_usb_sim(baudrate or 115200, timeout, variant, stack))


def _as_is(m, baudrate, timeout, stack) -> Started:
    return Started(url=m.group(0))


_PROFILE = r"(?::(?P<profile>[^:]+))?"
_SIM_ENV = (("FIXRAY_SIM_VARIANT", "builds plain 'sim' (and 'usb-sim') as that variant, so a "
             "whole suite runs on it: make sanitize sets asan"),)

KINDS: list[Kind] = [
    Kind("sim", "the firmware's protocol loop and core built for this machine, on a pty "
         "(built on first use)", r"sim", _start_sim, sim.NEEDS, _SIM_ENV),
    Kind("sim:VARIANT", "a variant build of it: a number profile (f32, fx32-8/10/12/14; fx64 "
         "is plain sim), asan, nocull, flat, noshadows, nohighlights, onelight, uno "
         "(firmware/build.mk's SIM_FLAGS_*)", r"sim:(?P<variant>.+)", _start_sim, sim.NEEDS),
    Kind("sim-tcp", "the simulated device behind a TCP socket on 127.0.0.1", r"sim-tcp",
         lambda *a: _start_sim(*a, tcp=True), sim.NEEDS, _SIM_ENV),
    Kind("usb-sim[:VARIANT]", "the simulated device behind a simulated CDC-ACM USB device, "
         "driven through pyusb", r"usb-sim(?::(?P<variant>.+))?", _start_usb_sim,
         sim.NEEDS + Needs(modules=("usb",)),
         _SIM_ENV + (("FIXRAY_USB_SIM_FAULTS", "faults of the simulated USB device "
                      "(devices/usb/simbackend.py)"),
                     ("FIXRAY_USB_SIM_LAYOUT", "its interface layout: cdc (default) or "
                      "vendor"))),
    *[Kind(f"qemu-{b}[:PROFILE]", f"the {b} firmware image under QEMU, its UART on a socket: "
           f"{q.cpu}", rf"qemu-(?P<board>{re.escape(b)}){_PROFILE}", _start_qemu,
           qemu.needs(b), emulated=True) for b, q in qemu.BOARDS.items()],
    Kind("simavr-uno[:PROFILE]", "the Arduino Uno firmware image (ATmega328P, 16 MHz) under "
         "simavr, cycle-exact; default profile fx32-12", rf"simavr-uno{_PROFILE}",
         _start_simavr, simavr.NEEDS,
         (("UNO_PROFILE", "the profile of plain simavr-uno and sim:uno (default fx32-12)"),),
         emulated=True),
    Kind("rp2040js-pico[:PROFILE]", "the Raspberry Pi Pico UF2 image (RP2040, Cortex-M0+) "
         "under rp2040js (npm installs rp2040js on first use)", rf"rp2040js-pico{_PROFILE}",
         _start_pico, rp2040js.NEEDS, emulated=True),
    Kind("usb, usb:VID:PID[:SERIAL]", "a board over libusb (CDC-ACM or vendor bulk), no "
         "serial driver", r"usb(?::.*)?", _start_usb, USB),
    Kind("SCHEME://...", "any pyserial URL: socket://HOST:PORT, rfc2217://..., loop://",
         r"[A-Za-z][A-Za-z0-9+.-]*://.*", _as_is, PYSERIAL),
    Kind("PATH, COMn", "a board on a serial port: a path such as /dev/ttyACM0, or COMn",
         r"(?:.*/.*|COM\d+)", _as_is, PYSERIAL),
]
# the one-line summary of every name, for callers that only show them
NAMED = {k.name: k.summary for k in KINDS}


def kinds_list() -> str:
    return ", ".join(k.name for k in KINDS)


def resolve(device: str):
    """(Kind, match) for `device`; a name no kind takes is a usage error."""
    for kind in KINDS:
        m = kind.match(device)
        if m:
            return kind, m
    raise UsageError(f"--device {device!r}: not a device fixray knows (kinds: {kinds_list()}; "
                     f"see 'fixray doctor')")


def device_help() -> str:
    """The --device help, from KINDS."""
    return ("device to use (default sim): " + ", ".join(k.name for k in KINDS) +
            ". PROFILE is a number profile (" + ", ".join(PROFILES) + "). A name that is not "
            "one of these, a path (/dev/ttyACM0), COMn or a URL (scheme://) is refused "
            "(exit 1). 'fixray doctor' describes each kind and which work here")


@dataclass
class Link:
    port: serial.SerialBase
    name: str
    note: str = ""   # how to read the device's ticks, when it is not self-evident
    _stack: ExitStack = field(default_factory=ExitStack)   # stops what open_link started
    reset: object = None   # resets the device, where this tool can (the simulator)
    proc: object = None    # the simulator's process, when the device is one
    # An emulated board's ticks count emulated instructions or cycles, so they are exact
    # only if nothing reaches it while it times its rows: the host then grants the whole
    # request's credit up front (Session.window_limit, README "Boards").
    exact_window: bool = False

    def close(self) -> None:
        self._stack.close()   # the port first (pushed last), then the device

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _open_url(device: str, url: str, baudrate: int | None, timeout: float):
    try:
        if url.startswith("socket://"):
            from .tcp import TcpSerial

            return TcpSerial(url, baudrate=baudrate or 115200, timeout=timeout)
        return serial.serial_for_url(url, baudrate=baudrate or 115200, timeout=timeout)
    except (serial.SerialException, ValueError, OSError) as exc:
        raise LinkError(f"cannot open {device}: {exc}") from None


def open_link(device: str, baudrate: int | None = None, timeout: float = 0.02) -> Link:
    """Opens `device` (see module docs). `timeout` is the per-read poll interval.
    `baudrate` sets a serial port's rate (default 115200), and paces the simulator's
    output to a UART at that rate (default: unpaced)."""
    kind, m = resolve(device)
    with ExitStack() as stack:
        got = kind.start(m, baudrate, timeout, stack)
        port = got.port if got.port is not None else _open_url(device, got.url, baudrate,
                                                                 timeout)
        stack.callback(port.close)
        return Link(port=port, name=device, note=got.note, _stack=stack.pop_all(),
                    reset=got.reset, proc=got.proc, exact_window=kind.emulated)
