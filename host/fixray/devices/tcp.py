"""`socket://` links that read what has arrived, not one byte at a time.

pyserial's socket handler answers `in_waiting` with 0 or 1 (it only asks select whether
the socket is readable), so a host that reads `in_waiting` bytes took a TCP link's
stream byte by byte, 40-70x slower than a pty. Here `in_waiting` is the kernel's count of
received bytes (FIONREAD), as the POSIX serial handler's is.
"""

from __future__ import annotations

import array
import fcntl
import termios

from serial.urlhandler.protocol_socket import Serial as _SocketSerial


class TcpSerial(_SocketSerial):
    @property
    def in_waiting(self) -> int:
        ready = super().in_waiting   # raises on a closed port, as pyserial's does
        if not ready:
            return 0
        n = array.array("i", [0])
        try:
            fcntl.ioctl(self._socket.fileno(), termios.FIONREAD, n, True)
        except OSError:
            return ready
        # readable with nothing queued is the peer's close: read() then reports it
        return max(ready, n[0])
