"""Descriptors of the simulated USB device, as the bytes a real device returns.

The device, configuration and string descriptors are built here as wire bytes (USB 2.0
chapter 9, CDC 1.2 PSTN120) and parsed back the way libusb parses them, so the same bytes
answer GET_DESCRIPTOR on endpoint 0 and the IBackend descriptor calls; pyusb's enumeration
and descriptor walk then see exactly what they would see from a board.

Two layouts:
  cdc     an IAD-grouped CDC-ACM function: communication interface 0 (class 2/2/1, with
          header, call-management, ACM and union functional descriptors and an interrupt
          notification endpoint) and data interface 1 (class 0x0A, bulk IN 0x81, bulk OUT 0x02)
  vendor  a single vendor-specific interface (class 0xFF, subclass FIXRAY_SUBCLASS) named
          "fixray", bulk IN 0x81 and bulk OUT 0x01: a board with no serial function at all
"""

from __future__ import annotations

import struct
from types import SimpleNamespace

# pid.codes' test VID:PID, reserved for testing and never sold: no real board answers to it
SIM_VID, SIM_PID = 0x1209, 0x0001
FIXRAY_SUBCLASS = 0x46  # 'F': how a vendor-class interface says it speaks fixray frames
FIXRAY_INTERFACE_NAME = "fixray"
BULK_MPS = 64  # full-speed bulk wMaxPacketSize

DT_DEVICE, DT_CONFIG, DT_STRING, DT_INTERFACE, DT_ENDPOINT, DT_IAD = 1, 2, 3, 4, 5, 11
CS_INTERFACE = 0x24
EP_BULK, EP_INTR = 2, 3

STRINGS = {1: "fixray project", 2: "fixray simulated device", 4: FIXRAY_INTERFACE_NAME,
           5: "fixray CDC-ACM control"}
I_MANUFACTURER, I_PRODUCT, I_SERIAL, I_FIXRAY, I_CONTROL = 1, 2, 3, 4, 5


def device_descriptor(vid: int, pid: int, composite: bool) -> bytes:
    # a composite with an IAD says "miscellaneous / common class / IAD" (0xEF/2/1)
    cls = (0xEF, 0x02, 0x01) if composite else (0x00, 0x00, 0x00)
    return struct.pack("<BBHBBBBHHHBBBB", 18, DT_DEVICE, 0x0200, *cls, 64, vid, pid, 0x0100,
                       I_MANUFACTURER, I_PRODUCT, I_SERIAL, 1)


def _interface(num, neps, cls, sub, proto, istr):
    return struct.pack("<BBBBBBBBB", 9, DT_INTERFACE, num, 0, neps, cls, sub, proto, istr)


def _endpoint(addr, attrs, mps, interval):
    return struct.pack("<BBBBHB", 7, DT_ENDPOINT, addr, attrs, mps, interval)


def _config(body: bytes, ninterfaces: int) -> bytes:
    # bus-powered, 100 mA (bMaxPower counts 2 mA units)
    return struct.pack("<BBHBBBBB", 9, DT_CONFIG, 9 + len(body), ninterfaces, 1, 0, 0x80,
                       50) + body


def cdc_acm_config() -> bytes:
    body = b"".join([
        struct.pack("<BBBBBBBB", 8, DT_IAD, 0, 2, 0x02, 0x02, 0x01, 0),
        _interface(0, 1, 0x02, 0x02, 0x01, I_CONTROL),
        struct.pack("<BBBH", 5, CS_INTERFACE, 0x00, 0x0120),   # header, CDC 1.20
        struct.pack("<BBBBB", 5, CS_INTERFACE, 0x01, 0x00, 1),  # call management: data intf 1
        struct.pack("<BBBB", 4, CS_INTERFACE, 0x02, 0x02),     # ACM: line coding + state
        struct.pack("<BBBBB", 5, CS_INTERFACE, 0x06, 0, 1),     # union: master 0, slave 1
        _endpoint(0x83, EP_INTR, 8, 16),
        _interface(1, 2, 0x0A, 0x00, 0x00, I_FIXRAY),
        _endpoint(0x81, EP_BULK, BULK_MPS, 0),
        _endpoint(0x02, EP_BULK, BULK_MPS, 0),
    ])
    return _config(body, 2)


def vendor_config() -> bytes:
    body = b"".join([
        _interface(0, 2, 0xFF, FIXRAY_SUBCLASS, 0x01, I_FIXRAY),
        _endpoint(0x81, EP_BULK, BULK_MPS, 0),
        _endpoint(0x01, EP_BULK, BULK_MPS, 0),
    ])
    return _config(body, 1)


def string_descriptor(text: str) -> bytes:
    data = text.encode("utf-16-le")
    return bytes([2 + len(data), DT_STRING]) + data


LANGIDS = bytes([4, DT_STRING]) + struct.pack("<H", 0x0409)  # US English


# --- parsing, as libusb's descriptor.c does: unknown descriptors become the `extra` of the
# --- configuration, interface or endpoint they follow
_DEVICE_FIELDS = ("bLength bDescriptorType bcdUSB bDeviceClass bDeviceSubClass bDeviceProtocol "
                  "bMaxPacketSize0 idVendor idProduct bcdDevice iManufacturer iProduct "
                  "iSerialNumber bNumConfigurations").split()
_CONFIG_FIELDS = ("bLength bDescriptorType wTotalLength bNumInterfaces bConfigurationValue "
                  "iConfiguration bmAttributes bMaxPower").split()
_INTF_FIELDS = ("bLength bDescriptorType bInterfaceNumber bAlternateSetting bNumEndpoints "
                "bInterfaceClass bInterfaceSubClass bInterfaceProtocol iInterface").split()
_EP_FIELDS = "bLength bDescriptorType bEndpointAddress bmAttributes wMaxPacketSize bInterval".split()


def parse_device(raw: bytes) -> SimpleNamespace:
    return SimpleNamespace(**dict(zip(_DEVICE_FIELDS, struct.unpack("<BBHBBBBHHHBBBB", raw))))


def parse_config(raw: bytes) -> SimpleNamespace:
    """A configuration with .interfaces[i] (alt 0 only) and each interface's .endpoints."""
    cfg = SimpleNamespace(**dict(zip(_CONFIG_FIELDS, struct.unpack_from("<BBHBBBBB", raw))),
                          extra_descriptors=[], interfaces=[])
    owner = cfg
    pos = raw[0]
    while pos < len(raw):
        length, dtype = raw[pos], raw[pos + 1]
        chunk = raw[pos:pos + length]
        if dtype == DT_INTERFACE:
            owner = SimpleNamespace(**dict(zip(_INTF_FIELDS, struct.unpack("<9B", chunk))),
                                    extra_descriptors=[], endpoints=[])
            cfg.interfaces.append(owner)
        elif dtype == DT_ENDPOINT:
            owner = SimpleNamespace(**dict(zip(_EP_FIELDS, struct.unpack("<BBBBHB", chunk))),
                                    bRefresh=0, bSynchAddress=0, extra_descriptors=[])
            cfg.interfaces[-1].endpoints.append(owner)
        else:
            owner.extra_descriptors.extend(chunk)
        pos += length
    return cfg
