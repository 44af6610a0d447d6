"""A simulated USB device at pyusb's backend interface (usb.backend.IBackend).

pyusb's core (find, descriptor walk, set_configuration, claim/release, control and bulk
transfers, timeouts) runs unchanged on top of this; only the layer libusb would occupy is
replaced. The device's descriptors are real CDC-ACM (or vendor-bulk) bytes
(simdescriptors.py), and its bulk endpoints are a wire to the simulated firmware: OUT
transfers are written to the fixray-sim process's TCP link, IN transfers return what the
firmware wrote. Nothing here interprets frames, so every pixel still comes from the firmware.

It behaves as a device behind libusb does, because the transport must cope with that:
  * errors are usb.core.USBError / USBTimeoutError carrying libusb's error codes and errnos,
    as usb.backend.libusb1._check raises them;
  * a kernel driver (cdc_acm) starts bound to a CDC function, so claiming needs a detach;
  * the CDC function holds its IN data until SET_CONTROL_LINE_STATE raises DTR, as many
    CDC firmwares do, and stalls a malformed class request;
  * IN transfers move whole packets of wMaxPacketSize; a buffer that cannot take the next
    packet is an overflow, as on a real bus;
  * a halted endpoint stays halted until CLEAR_FEATURE(ENDPOINT_HALT) (clear_halt).

Fault hooks, set on SimUsbDevice.faults or through FIXRAY_USB_SIM_FAULTS
("stall=0x81", "unplug_after=5000", "mute", comma separated):
  stall         endpoint addresses whose next transfer stalls (the endpoint halts)
  unplug_after  the device disappears after delivering this many IN bytes, mid-frame
  mute          the firmware stops answering: OUT is accepted and lost, IN times out
"""

from __future__ import annotations

import errno
import socket
import time
from dataclasses import dataclass, field

import usb.backend
import usb.core

from . import simdescriptors as D

# libusb's error codes (libusb.h), with the errnos pyusb's libusb1 backend attaches
_ERR = {
    "io": (-1, errno.EIO, "Input/output error"),
    "param": (-2, errno.EINVAL, "Invalid parameter"),
    "nodev": (-4, errno.ENODEV, "No such device (it may have been disconnected)"),
    "notfound": (-5, errno.ENOENT, "Entity not found"),
    "busy": (-6, errno.EBUSY, "Resource busy"),
    "timeout": (-7, errno.ETIMEDOUT, "Operation timed out"),
    "overflow": (-8, errno.EOVERFLOW, "Overflow"),
    "pipe": (-9, errno.EPIPE, "Pipe error"),
}


def _fail(kind: str):
    code, err, text = _ERR[kind]
    cls = usb.core.USBTimeoutError if kind == "timeout" else usb.core.USBError
    raise cls(text, code, err)


@dataclass
class Faults:
    stall: set = field(default_factory=set)
    unplug_after: int | None = None
    mute: bool = False

    @classmethod
    def parse(cls, text: str) -> "Faults":
        f = cls()
        for item in filter(None, (s.strip() for s in text.split(","))):
            key, _, value = item.partition("=")
            if key == "stall":
                f.stall.add(int(value, 0))
            elif key == "unplug_after":
                f.unplug_after = int(value, 0)
            elif key == "mute":
                f.mute = True
            else:
                raise ValueError(f"FIXRAY_USB_SIM_FAULTS: unknown fault {key!r} "
                                 "(stall=EP, unplug_after=N, mute)")
        return f


class SimUsbDevice:
    """One simulated board. `wire` is a connected socket to the firmware (None: silent)."""

    def __init__(self, wire=None, serial: str = "FXSIM0001", layout: str = "cdc",
                 vid: int = D.SIM_VID, pid: int = D.SIM_PID, address: int = 7,
                 faults: Faults | None = None, interface_name: str = D.FIXRAY_INTERFACE_NAME):
        self.wire, self.layout, self.serial = wire, layout, serial
        self.faults = faults or Faults()
        self.raw_device = D.device_descriptor(vid, pid, composite=layout == "cdc")
        self.raw_config = D.cdc_acm_config() if layout == "cdc" else D.vendor_config()
        self.desc = D.parse_device(self.raw_device)
        self.desc.bus, self.desc.address = 1, address
        self.desc.port_number, self.desc.port_numbers, self.desc.speed = address, (address,), 2
        self.config = D.parse_config(self.raw_config)
        self.strings = {**D.STRINGS, D.I_SERIAL: serial, D.I_FIXRAY: interface_name}
        self.plugged = True
        self.configuration = 1  # the OS configures a device when it enumerates it
        self.kernel_bound = {0, 1} if layout == "cdc" else set()  # cdc_acm took the function
        self.claimed: set = set()
        self.halted: set = set()
        self.line_coding: bytes | None = None
        self.line_state = 0  # bit 0 DTR, bit 1 RTS
        self.in_bytes = self.out_bytes = 0
        self.pending = bytearray()  # what the firmware wrote and the host has not read yet

    def endpoint(self, addr: int):
        for intf in self.config.interfaces:
            for ep in intf.endpoints:
                if ep.bEndpointAddress == addr:
                    return intf, ep
        _fail("notfound")

    def unplug(self) -> None:
        self.plugged = False
        self.claimed.clear()


class _Handle:
    def __init__(self, dev: SimUsbDevice):
        self.dev = dev


class SimBackend(usb.backend.IBackend):
    def __init__(self, devices=()):
        self.devices = list(devices)

    # --- enumeration and descriptors ----------------------------------------------
    def enumerate_devices(self):
        return [d for d in self.devices if d.plugged]

    def get_device_descriptor(self, dev):
        return dev.desc

    def get_configuration_descriptor(self, dev, config):
        if config != 0:
            _fail("notfound")
        return dev.config

    def get_interface_descriptor(self, dev, intf, alt, config):
        if config != 0 or alt != 0 or not 0 <= intf < len(dev.config.interfaces):
            _fail("notfound")
        return dev.config.interfaces[intf]

    def get_endpoint_descriptor(self, dev, ep, intf, alt, config):
        return self.get_interface_descriptor(dev, intf, alt, config).endpoints[ep]

    # --- handles, configuration, interfaces ---------------------------------------
    def open_device(self, dev):
        self._live(dev)
        return _Handle(dev)

    def close_device(self, dev_handle):
        pass

    def set_configuration(self, dev_handle, config_value):
        dev = self._live(dev_handle.dev)
        if config_value not in (0, 1):
            _fail("notfound")
        dev.configuration = config_value

    def get_configuration(self, dev_handle):
        return self._live(dev_handle.dev).configuration

    def set_interface_altsetting(self, dev_handle, intf, altsetting):
        if altsetting != 0:
            _fail("notfound")

    def claim_interface(self, dev_handle, intf):
        dev = self._live(dev_handle.dev)
        if intf in dev.kernel_bound:
            _fail("busy")  # what libusb says while cdc_acm still owns the interface
        dev.claimed.add(intf)

    def release_interface(self, dev_handle, intf):
        self._live(dev_handle.dev).claimed.discard(intf)

    def is_kernel_driver_active(self, dev_handle, intf):
        return intf in self._live(dev_handle.dev).kernel_bound

    def detach_kernel_driver(self, dev_handle, intf):
        self._live(dev_handle.dev).kernel_bound.discard(intf)

    def attach_kernel_driver(self, dev_handle, intf):
        self._live(dev_handle.dev).kernel_bound.add(intf)

    def clear_halt(self, dev_handle, ep):
        self._live(dev_handle.dev).halted.discard(ep)

    def reset_device(self, dev_handle):
        dev = self._live(dev_handle.dev)
        dev.halted.clear()
        dev.line_state = 0

    # --- transfers ------------------------------------------------------------------
    def ctrl_transfer(self, dev_handle, bmRequestType, bRequest, wValue, wIndex, data, timeout):
        dev = self._live(dev_handle.dev)
        if (bmRequestType, bRequest) == (0x80, 6):  # GET_DESCRIPTOR
            kind, index = wValue >> 8, wValue & 0xFF
            if kind == D.DT_DEVICE:
                raw = dev.raw_device
            elif kind == D.DT_CONFIG and index == 0:
                raw = dev.raw_config
            elif kind == D.DT_STRING and index == 0:
                raw = D.LANGIDS
            elif kind == D.DT_STRING and index in dev.strings:
                raw = D.string_descriptor(dev.strings[index])
            else:
                _fail("pipe")  # a device stalls endpoint 0 for a descriptor it lacks
            n = min(len(data), len(raw))
            data[:n] = type(data)(data.typecode, raw[:n])
            return n
        if dev.layout == "cdc" and bmRequestType & 0x7F == 0x21 and wIndex == 0:
            return self._cdc_request(dev, bmRequestType, bRequest, wValue, data)
        _fail("pipe")

    def _cdc_request(self, dev, bmRequestType, bRequest, wValue, data):
        if 0 not in dev.claimed:
            _fail("busy")
        if bmRequestType == 0x21 and bRequest == 0x20:  # SET_LINE_CODING
            if len(data) != 7 or data[6] not in (5, 6, 7, 8, 16):
                _fail("pipe")
            dev.line_coding = bytes(data)
            return 7
        if bmRequestType == 0xA1 and bRequest == 0x21 and dev.line_coding:  # GET_LINE_CODING
            n = min(len(data), 7)
            data[:n] = type(data)(data.typecode, dev.line_coding[:n])
            return n
        if bmRequestType == 0x21 and bRequest == 0x22:  # SET_CONTROL_LINE_STATE
            dev.line_state = wValue & 3
            return 0
        _fail("pipe")

    def bulk_write(self, dev_handle, ep, intf, data, timeout):
        dev = self._live(dev_handle.dev)
        self._check_endpoint(dev, ep, intf)
        if dev.faults.mute:
            return len(data)
        dev.wire.sendall(bytes(data))
        dev.out_bytes += len(data)
        return len(data)

    def bulk_read(self, dev_handle, ep, intf, buff, timeout):
        dev = self._live(dev_handle.dev)
        self._check_endpoint(dev, ep, intf)
        holding = dev.faults.mute or dev.wire is None or (
            dev.layout == "cdc" and not dev.line_state & 1)
        if holding or not self._wait_for_data(dev, timeout):
            if holding:
                # a held IN transfer takes its whole timeout, as a NAKed one does on a bus
                # (timeout 0, "forever", is cut to 50 ms so a misuse cannot hang a test)
                time.sleep(timeout / 1000 if timeout else 0.05)
            _fail("timeout")
        limit = len(buff)
        if dev.faults.unplug_after is not None:
            left = dev.faults.unplug_after - dev.in_bytes
            if left <= 0:
                dev.unplug()
                _fail("nodev")
            limit = min(limit, left)
        mps = dev.endpoint(ep)[1].wMaxPacketSize
        n = 0
        while dev.pending and n < limit:
            pkt = min(mps, len(dev.pending))
            if pkt > len(buff) - n:
                del dev.pending[:pkt]  # the packet arrived and did not fit: it is lost
                _fail("overflow")
            pkt = min(pkt, limit - n)
            buff[n:n + pkt] = type(buff)(buff.typecode, dev.pending[:pkt])
            del dev.pending[:pkt]
            n += pkt
            if pkt < mps:
                break  # a short packet ends the transfer
        dev.in_bytes += n
        return n

    # --- helpers --------------------------------------------------------------------
    def _live(self, dev: SimUsbDevice) -> SimUsbDevice:
        if not dev.plugged:
            _fail("nodev")
        return dev

    def _check_endpoint(self, dev, ep, intf):
        if dev.configuration == 0:
            _fail("io")
        owner, _ = dev.endpoint(ep)
        if owner.bInterfaceNumber not in dev.claimed:
            _fail("busy")
        if ep in dev.faults.stall:
            dev.faults.stall.discard(ep)
            dev.halted.add(ep)
        if ep in dev.halted:
            _fail("pipe")

    def _wait_for_data(self, dev, timeout_ms: int) -> bool:
        """Pulls what the firmware wrote into dev.pending; timeout 0 waits forever (libusb)."""
        if dev.pending:
            return True
        dev.wire.settimeout(timeout_ms / 1000 if timeout_ms else None)
        try:
            chunk = dev.wire.recv(65536)
        except socket.timeout:
            return False
        if not chunk:  # the firmware process went away: to the host the device is gone
            dev.unplug()
            _fail("nodev")
        dev.pending += chunk
        return True
