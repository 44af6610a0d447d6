"""Which USB device and which of its interfaces: `usb`, `usb:VID:PID`, `usb:VID:PID:SERIAL`.

A tty name changes between plugs; VID:PID and the serial number do not. `usb` alone means
"the one fixray-capable device": a board fixray knows by VID:PID, or one that names an
interface "fixray" or marks a vendor interface with FIXRAY_SUBCLASS. With VID:PID given, any
device with a CDC-ACM function or a vendor bulk interface will do: the user chose it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ...errors import LinkError, UsageError
from .simdescriptors import FIXRAY_INTERFACE_NAME, FIXRAY_SUBCLASS

# boards whose USB serial function runs fixray firmware on the target behind it
KNOWN_BOARDS = {
    (0x0D28, 0x0204): "BBC micro:bit (DAPLink interface chip, CDC-ACM)",
}

CLASS_CDC, SUBCLASS_ACM, CLASS_CDC_DATA, CLASS_VENDOR = 0x02, 0x02, 0x0A, 0xFF


class DeviceSpecError(UsageError):
    """A malformed usb:... name: a usage error, not a device failure."""


@dataclass(frozen=True)
class Spec:
    vid: int | None = None
    pid: int | None = None
    serial: str | None = None


@dataclass
class Function:
    """The interface(s) fixray talks through on one device."""

    kind: str               # "cdc-acm" or "vendor"
    data_intf: int          # interface with the bulk pair
    comm_intf: int | None   # CDC communication interface (class requests go there)
    ep_in: int
    ep_out: int
    mps_in: int
    mps_out: int


_SPEC = re.compile(r"usb(?::([0-9a-fA-F]{4}):([0-9a-fA-F]{4})(?::(.+))?)?")


def is_usb_name(device: str) -> bool:
    return device == "usb" or device.startswith("usb:")


def parse(device: str) -> Spec:
    m = _SPEC.fullmatch(device)
    if not m:
        raise DeviceSpecError(f"--device {device!r}: expected usb, usb:VID:PID or "
                              "usb:VID:PID:SERIAL with VID and PID as 4 hex digits "
                              "(e.g. usb:0d28:0204)")
    vid, pid, serial = m.groups()
    return Spec(int(vid, 16) if vid else None, int(pid, 16) if pid else None, serial)


def name_of(dev) -> str:
    serial = _string(dev, dev.iSerialNumber)
    base = f"usb:{dev.idVendor:04x}:{dev.idProduct:04x}"
    return f"{base}:{serial}" if serial else base


def _string(dev, index) -> str | None:
    """A string descriptor, or None where reading it needs permissions we lack."""
    if not index:
        return None
    import usb.core
    import usb.util

    try:
        return usb.util.get_string(dev, index)
    except (usb.core.USBError, ValueError, NotImplementedError):
        return None


def find_function(dev) -> Function | None:
    """The fixray-marked vendor interface, else the CDC-ACM data interface, else None."""
    import usb.core

    try:
        cfg = dev[0]
    except (usb.core.USBError, IndexError):
        return None
    intfs = list(cfg)
    best = None
    for intf in intfs:
        bulk = _bulk_pair(intf)
        if intf.bInterfaceClass == CLASS_VENDOR and bulk:
            named = (intf.bInterfaceSubClass == FIXRAY_SUBCLASS
                     or _string(dev, intf.iInterface) == FIXRAY_INTERFACE_NAME)
            f = Function("vendor", intf.bInterfaceNumber, None, *bulk)
            if named:
                return f
            best = best or f
    for intf in intfs:
        if intf.bInterfaceClass == CLASS_CDC and intf.bInterfaceSubClass == SUBCLASS_ACM:
            data_num = _union_slave(intf) or intf.bInterfaceNumber + 1
            for d in intfs:
                if d.bInterfaceNumber == data_num and d.bInterfaceClass == CLASS_CDC_DATA:
                    bulk = _bulk_pair(d)
                    if bulk:
                        return Function("cdc-acm", data_num, intf.bInterfaceNumber, *bulk)
    return best


def is_fixray_capable(dev, fn: Function | None) -> bool:
    if fn is None:
        return False
    if (dev.idVendor, dev.idProduct) in KNOWN_BOARDS:
        return True
    import usb.core

    try:
        for intf in dev[0]:
            if intf.bInterfaceClass == CLASS_VENDOR and intf.bInterfaceSubClass == FIXRAY_SUBCLASS:
                return True
            if _string(dev, intf.iInterface) == FIXRAY_INTERFACE_NAME:
                return True
    except usb.core.USBError:
        pass
    return False


def matches(spec: Spec, backend) -> list:
    """[(device, Function)] for every device the spec selects."""
    import usb.core

    found, unreadable = [], []
    kw = {}
    if spec.vid is not None:
        kw = {"idVendor": spec.vid, "idProduct": spec.pid}
    for dev in usb.core.find(find_all=True, backend=backend, **kw):
        fn = find_function(dev)
        if spec.vid is None and not is_fixray_capable(dev, fn):
            continue
        if fn is None:
            continue
        if spec.serial is not None:
            serial = _string(dev, dev.iSerialNumber)
            if serial is None and dev.iSerialNumber:
                unreadable.append(name_of(dev))
            if serial != spec.serial:
                continue
        found.append((dev, fn))
    if not found and unreadable:
        # reading a string descriptor needs the device opened: usually a permission problem
        raise LinkError(f"cannot read the serial number of {', '.join(unreadable)} (no "
                        "permission? see the udev rule in README.md, 'USB through libusb')")
    return found


def choose(device: str, backend):
    """The single (device, Function) `device` names, or a LinkError that says why not."""
    spec = parse(device)
    found = matches(spec, backend)
    if not found:
        what = "fixray-capable USB device" if spec.vid is None else f"USB device matching {device}"
        raise LinkError(f"cannot open {device}: no {what} found (see 'fixray ports')")
    if len(found) > 1:
        names = ", ".join(name_of(d) for d, _ in found)
        raise LinkError(f"cannot open {device}: {len(found)} USB devices match ({names}); "
                        "name one as usb:VID:PID:SERIAL")
    return found[0]


def describe(dev, fn: Function) -> dict:
    """One row of `fixray ports`."""
    product = _string(dev, dev.iProduct) or KNOWN_BOARDS.get((dev.idVendor, dev.idProduct))
    return {"kind": "usb", "device": name_of(dev), "description": product or "USB device",
            "vid_pid": f"{dev.idVendor:04x}:{dev.idProduct:04x}",
            "serial_number": _string(dev, dev.iSerialNumber), "interface": fn.kind,
            "bus_address": f"{dev.bus}:{dev.address}"}


def _bulk_pair(intf):
    import usb.util

    ins = [e for e in intf if usb.util.endpoint_type(e.bmAttributes) == usb.util.ENDPOINT_TYPE_BULK
           and usb.util.endpoint_direction(e.bEndpointAddress) == usb.util.ENDPOINT_IN]
    outs = [e for e in intf if usb.util.endpoint_type(e.bmAttributes) == usb.util.ENDPOINT_TYPE_BULK
            and usb.util.endpoint_direction(e.bEndpointAddress) == usb.util.ENDPOINT_OUT]
    if ins and outs:
        return (ins[0].bEndpointAddress, outs[0].bEndpointAddress,
                ins[0].wMaxPacketSize, outs[0].wMaxPacketSize)
    return None


def _union_slave(intf) -> int | None:
    """The data interface a CDC union functional descriptor names (CDC 1.2, 5.2.3.2)."""
    extra = bytes(intf.extra_descriptors)
    pos = 0
    while pos + 2 < len(extra):
        length = extra[pos]
        if length < 3:
            break
        if extra[pos + 1] == 0x24 and extra[pos + 2] == 0x06 and length >= 5:
            return extra[pos + 4]
        pos += length
    return None
