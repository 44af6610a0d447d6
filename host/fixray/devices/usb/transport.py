"""UsbPort: a pyserial-compatible port whose bytes travel over USB bulk endpoints.

Session and everything above it see a serial.SerialBase (read with timeout, write,
in_waiting, flush, close, reset_input_buffer), so the protocol code is the same for a tty,
a socket and USB. Underneath:

  * CDC-ACM: detaches the OS driver (cdc_acm) from both interfaces, claims them, sends
    SET_LINE_CODING (the pyserial baudrate/bytesize/parity/stopbits; a USB-UART bridge
    needs them, a native CDC device ignores them) and SET_CONTROL_LINE_STATE with DTR and
    RTS raised (many CDC firmwares only send while DTR is high), then moves data on the
    data interface's bulk pair. Closing drops DTR, releases and re-attaches the OS driver.
  * vendor bulk: claims the one interface; no class requests.

Transfer sizes are whole multiples of wMaxPacketSize (a smaller IN buffer overflows when a
full packet arrives) and large (16 KiB), which is the point of bypassing the tty layer.

Failures map onto pyserial's: an IN timeout is a short read; an OUT timeout is
SerialTimeoutException; a stall is cleared with CLEAR_FEATURE(ENDPOINT_HALT) and the
transfer retried, up to MAX_STALLS in a row; a vanished device (unplugged, reset) is a
SerialException that says so, which Session turns into exit status 3.
"""

from __future__ import annotations

import errno
import struct
import time

import serial
import usb.core
import usb.util

from .select import Function

TRANSFER_BYTES = 16384
MAX_STALLS = 3
LIBUSB_ERROR_NO_DEVICE, LIBUSB_ERROR_PIPE, LIBUSB_ERROR_ACCESS = -4, -9, -3

# CDC PSTN class requests (CDC PSTN120, 6.3)
SET_LINE_CODING, SET_CONTROL_LINE_STATE = 0x20, 0x22
DTR, RTS = 1, 2
_STOPBITS = {serial.STOPBITS_ONE: 0, serial.STOPBITS_ONE_POINT_FIVE: 1, serial.STOPBITS_TWO: 2}
_PARITY = {serial.PARITY_NONE: 0, serial.PARITY_ODD: 1, serial.PARITY_EVEN: 2,
           serial.PARITY_MARK: 3, serial.PARITY_SPACE: 4}


def _is_gone(exc: usb.core.USBError) -> bool:
    return exc.backend_error_code == LIBUSB_ERROR_NO_DEVICE or exc.errno == errno.ENODEV


def _is_stall(exc: usb.core.USBError) -> bool:
    return exc.backend_error_code == LIBUSB_ERROR_PIPE or exc.errno == errno.EPIPE


class UsbPort(serial.SerialBase):
    def __init__(self, dev, fn: Function, name: str, **kwargs):
        self._dev, self._fn = dev, fn
        self._rx = bytearray()
        self._detached: list[int] = []
        self._claimed: list[int] = []
        self.usb_stats = {"transfers_in": 0, "transfers_out": 0, "stalls_cleared": 0,
                          "in_timeouts": 0}
        kwargs.setdefault("write_timeout", 2.0)
        super().__init__(**kwargs)
        self._port = self.name = name
        self._in_size = max(fn.mps_in, TRANSFER_BYTES // fn.mps_in * fn.mps_in)
        self._out_size = max(fn.mps_out, TRANSFER_BYTES // fn.mps_out * fn.mps_out)
        self.open()

    # --- opening and closing --------------------------------------------------------
    def open(self):
        if self.is_open:
            raise serial.SerialException("port already open")
        intfs = [i for i in (self._fn.comm_intf, self._fn.data_intf) if i is not None]
        try:
            try:
                self._dev.get_active_configuration()
            except usb.core.USBError:
                self._dev.set_configuration()  # only when unconfigured: it resets interfaces
            for i in intfs:
                if self._kernel_driver_active(i):
                    self._dev.detach_kernel_driver(i)
                    self._detached.append(i)
                usb.util.claim_interface(self._dev, i)
                self._claimed.append(i)
            self.is_open = True
            if self._fn.kind == "cdc-acm":
                self._reconfigure_port()
                self._set_line_state(DTR | RTS)
        except usb.core.USBError as exc:
            self.is_open = True  # so close() releases what was claimed
            self.close()
            raise self._error(exc, "opening") from None

    def close(self):
        if not self.is_open:
            return
        self.is_open = False
        # best effort from here on: after an unplug every call fails, and that is fine
        if self._fn.kind == "cdc-acm":
            try:
                self._set_line_state(0)
            except usb.core.USBError:
                pass
        for i in reversed(self._claimed):
            try:
                usb.util.release_interface(self._dev, i)
            except usb.core.USBError:
                pass
        for i in self._detached:
            try:
                self._dev.attach_kernel_driver(i)
            except (usb.core.USBError, NotImplementedError):
                pass
        self._claimed.clear()
        self._detached.clear()
        usb.util.dispose_resources(self._dev)

    def _kernel_driver_active(self, intf: int) -> bool:
        try:
            return self._dev.is_kernel_driver_active(intf)
        except NotImplementedError:  # Windows and macOS have no detach
            return False

    # --- CDC-ACM class requests -------------------------------------------------------
    def _reconfigure_port(self, force_update=False):
        if not self.is_open or self._fn.kind != "cdc-acm":
            return
        coding = struct.pack("<IBBB", self._baudrate, _STOPBITS[self._stopbits],
                             _PARITY[self._parity], self._bytesize)
        self._class_out(SET_LINE_CODING, 0, coding)

    def _set_line_state(self, bits: int) -> None:
        self._class_out(SET_CONTROL_LINE_STATE, bits, None)

    def _update_dtr_state(self):
        if self.is_open and self._fn.kind == "cdc-acm":
            self._set_line_state((DTR if self._dtr_state else 0) | (RTS if self._rts_state else 0))

    _update_rts_state = _update_dtr_state

    def _class_out(self, request: int, value: int, data) -> None:
        # bmRequestType 0x21: host-to-device, class, recipient interface
        self._dev.ctrl_transfer(0x21, request, value, self._fn.comm_intf, data,
                                timeout=self._ms(self._write_timeout, 1.0))

    # --- data -------------------------------------------------------------------------
    @property
    def in_waiting(self) -> int:
        return len(self._rx)

    def read(self, size: int = 1) -> bytes:
        if not self.is_open:
            raise serial.PortNotOpenError()
        timeout = serial.Timeout(self._timeout)
        while len(self._rx) < size:
            if self._timeout == 0:
                ms = 1  # libusb has no non-blocking bulk read; 1 ms is the shortest wait
            elif timeout.expired():
                break
            else:
                ms = 0 if self._timeout is None else max(1, int(timeout.time_left() * 1000))
            self._bulk_in(ms)
            if self._timeout == 0:
                break
        out = bytes(self._rx[:size])
        del self._rx[:size]
        return out

    def _bulk_in(self, ms: int) -> None:
        stalls = 0
        while True:
            try:
                self._rx += self._dev.read(self._fn.ep_in, self._in_size, timeout=ms)
                self.usb_stats["transfers_in"] += 1
                return
            except usb.core.USBTimeoutError:
                self.usb_stats["in_timeouts"] += 1
                return
            except usb.core.USBError as exc:
                if not _is_stall(exc) or stalls >= MAX_STALLS:
                    raise self._error(exc, "reading from") from None
                stalls += 1
                self._clear_halt(self._fn.ep_in, exc)

    def write(self, data) -> int:
        if not self.is_open:
            raise serial.PortNotOpenError()
        data = bytes(data)
        deadline = serial.Timeout(self._write_timeout)
        pos = 0
        # a frame ends with 0x00, so no zero-length packet is needed to mark its end
        while pos < len(data):
            chunk = data[pos:pos + self._out_size]
            pos += self._write_chunk(chunk, deadline)
        return len(data)

    def _write_chunk(self, chunk: bytes, deadline) -> int:
        stalls = 0
        while True:
            if self._write_timeout is not None and deadline.expired():
                raise serial.SerialTimeoutException("Write timeout")
            ms = 0 if self._write_timeout is None else max(1, int(deadline.time_left() * 1000))
            try:
                n = self._dev.write(self._fn.ep_out, chunk, timeout=ms)
                self.usb_stats["transfers_out"] += 1
                return n
            except usb.core.USBTimeoutError:
                raise serial.SerialTimeoutException("Write timeout") from None
            except usb.core.USBError as exc:
                if not _is_stall(exc) or stalls >= MAX_STALLS:
                    raise self._error(exc, "writing to") from None
                stalls += 1
                self._clear_halt(self._fn.ep_out, exc)

    def _clear_halt(self, ep: int, cause) -> None:
        try:
            self._dev.clear_halt(ep)
        except usb.core.USBError as exc:
            raise self._error(exc, "clearing a stall on") from None
        self.usb_stats["stalls_cleared"] += 1

    def flush(self):
        pass  # bulk writes return once the device has taken the data

    def reset_input_buffer(self):
        self._rx.clear()

    def reset_output_buffer(self):
        pass

    # --- helpers ----------------------------------------------------------------------
    @staticmethod
    def _ms(seconds, default: float) -> int:
        return max(1, int(1000 * (default if seconds is None else seconds)))

    def _error(self, exc: usb.core.USBError, doing: str) -> serial.SerialException:
        if _is_gone(exc):
            return serial.SerialException(f"USB device {self.name} is gone (unplugged or "
                                          f"reset) while {doing.split()[0]}")
        if exc.backend_error_code == LIBUSB_ERROR_ACCESS or exc.errno == errno.EACCES:
            return serial.SerialException(f"no permission to use {self.name}; on Linux "
                                          "install the udev rule in README.md, 'USB through libusb'")
        if _is_stall(exc):
            return serial.SerialException(f"{self.name} keeps stalling while {doing.split()[0]} "
                                          f"({MAX_STALLS} clear-halts did not help)")
        return serial.SerialException(f"USB error {doing} {self.name}: {exc.strerror or exc}")
