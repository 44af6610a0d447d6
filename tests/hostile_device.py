"""A hostile device: a small program that speaks the real protocol (docs/protocol.md, the
frames of fixray.protocol) over TCP or a pty and misbehaves in one chosen way. It is not
the simulator and renders nothing real: its lines are solid colours, row by row, so a
test can tell which rows the host kept.

    python tests/hostile_device.py MODE [--delay S] [--pty]

prints "hostile: socket://127.0.0.1:PORT" (or "hostile: /dev/pts/N"), serves one
connection, and exits when the host closes it (a pty: when it is killed). MODES lists the
behaviours; "honest" misbehaves not at all (the control).
"""

from __future__ import annotations

import argparse
import errno
import os
import queue
import socket
import struct
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "host"))

from fixray import protocol as P  # noqa: E402

TICK = 0.002   # a flood's pace: fast enough to beat any timeout, slow enough to be cheap


def hello_body(**over) -> bytes:
    f = dict(version=2, profile=1, coord_frac=12, coef_frac=16, max_spheres=16, max_lights=4,
             max_width=256, features=15, pixel_formats=3, rx_max=256, compressions=3,
             strings=(b"fx64", b"hostile", b"ticks"), boot=0)
    f.update(over)
    body = struct.pack("<BBBBHBHBBHB", f["version"], f["profile"], f["coord_frac"],
                       f["coef_frac"], f["max_spheres"], f["max_lights"], f["max_width"],
                       f["features"], f["pixel_formats"], f["rx_max"], f["compressions"])
    for s in f["strings"]:
        body += bytes([len(s)]) + s
    return body + bytes([f["boot"]])


def row_color(row: int) -> tuple[int, int, int]:
    return (row * 37) & 0xFF, 100, 200


def line_body(row: int, fmt: int, comp: int, width: int) -> bytes:
    r, g, b = row_color(row)
    px = bytes([r, g, b]) if fmt == P.PIX_RGB888 else \
        struct.pack("<H", (r >> 3) << 11 | (g >> 2) << 5 | b >> 3)
    if comp == P.COMP_NONE:
        data = px * width
    else:
        data, left = b"", width
        while left:
            n = min(128, left)
            data += bytes([0x80 | (n - 1)]) + px
            left -= n
    return struct.pack("<HBB", row, fmt, comp) + data


def done_body(row0: int, count: int) -> bytes:
    return struct.pack("<QQHH", 1000 * count, 2000 * count, row0, count) + b"\x05ticks"


class Device:
    def __init__(self, conn: socket.socket, mode: str, delay: float):
        self.conn, self.mode, self.delay = conn, mode, delay
        self.seq = 0
        self.width = 0
        self.renders = 0

    def frame(self, msg_type: int, body: bytes = b"") -> bytes:
        f = P.encode_frame(msg_type, self.seq, body)
        self.seq = (self.seq + 1) & 0xFF
        return f

    # --- behaviours: each answer is a generator of byte strings (None: a pause) ---------
    def answer(self, req: P.Frame):
        m = self.mode
        if req.type == P.HELLO_REQ:
            yield from self.on_hello()
        elif req.type == P.SCENE_HEADER:
            self.width, _height = struct.unpack_from("<HH", req.body)
            if m == "ack-flood-upload":
                yield from self.flood(P.ACK, struct.pack("<BH", P.SCENE_SPHERES, 0))
            elif m == "ack-short":
                yield self.frame(P.ACK, b"\x10")
            elif m == "error-short":
                yield self.frame(P.ERROR, b"\xea\xff")
            else:
                yield self.frame(P.ACK, struct.pack("<BH", P.SCENE_HEADER, 0))
        elif req.type == P.SCENE_SPHERES:
            (first,) = struct.unpack_from("<H", req.body)
            n = (len(req.body) - 2) // P.SPHERE_BYTES
            yield self.frame(P.ACK, struct.pack("<BH", P.SCENE_SPHERES, first + n))
        elif req.type == P.RENDER:
            yield from self.on_render(req.body)

    def on_hello(self):
        m = self.mode
        bad = {"hello-short": b"\x02\x01",
               "hello-strlen": hello_body()[:14] + b"\xc8abc",
               "hello-coord-frac": hello_body(coord_frac=255),
               "hello-coef-frac": hello_body(coef_frac=200),
               "hello-rx-max": hello_body(rx_max=10),
               "hello-max-width": hello_body(max_width=0),
               "hello-escape": hello_body(strings=(b"fx64", b"\x1b[2J\x1b]0;pwned\x07", b"ticks"))}
        if m in ("ack-flood-hello", "ack-trickle"):
            yield from self.flood(P.ACK, struct.pack("<BH", P.HELLO_REQ, 0),
                                  pause=self.delay if m == "ack-trickle" else TICK)
        elif m == "garbage-hello":
            while True:   # bytes without a delimiter, for ever
                yield b"\x55" * 4096
                yield None
        elif m in bad:
            yield self.frame(P.HELLO, bad[m])
        else:
            yield self.frame(P.HELLO, hello_body())

    def on_render(self, body: bytes):
        row0, count, fmt, comp, _window = struct.unpack_from("<HHBBB", body)
        mask = body[P.RENDER_FIXED:]
        rows = [row0 + k for k in range(count) if not mask or mask[k >> 3] >> (k & 7) & 1]
        self.renders += 1
        m = self.mode
        if m == "ack-flood-render":
            yield from self.flood(P.ACK, struct.pack("<BH", P.RENDER, 0))
        elif m == "bad-rows":
            yield from self.flood(P.LINE, line_body(60000, fmt, comp, self.width))
        elif m == "same-row":   # row 0, over and over, whatever was asked
            yield from self.flood(P.LINE, line_body(0, fmt, comp, self.width))
        elif m == "done-short":
            yield from self.flood(P.DONE, b"\x01\x02\x03")
        elif m == "reset-loop":
            yield b"\x00" + self.frame(P.HELLO, hello_body(boot=1))
        elif m in ("giant-frame", "disconnect"):
            yield b"\x00"   # ends the last pass's endless frame, as a device's boot does
            for r in rows[:len(rows) // 2]:
                yield self.frame(P.LINE, line_body(r, fmt, comp, self.width))
            if m == "disconnect":
                self.conn.close()
                raise SystemExit(0)
            # a frame without end, as far as the host can tell: 1 MiB a pass, then silence
            # (unbounded, the pass's stale bytes would still be in the socket when the
            # next pass begins, and how much the host had read would depend on the load)
            for _ in range(16):
                yield b"\x55" * 65536
        elif m == "slow-progress":
            # one missing line a pass, late, then chatter: every pass progresses, but the
            # render as a whole never gets done in time
            t = time.monotonic() + self.delay
            while time.monotonic() < t:
                yield None
            yield self.frame(P.LINE, line_body(rows[0], fmt, comp, self.width))
            yield from self.flood(P.ACK, struct.pack("<BH", P.RENDER, 0))
        else:
            for r in rows:
                yield self.frame(P.LINE, line_body(r, fmt, comp, self.width))
            yield self.frame(P.DONE, done_body(row0, count))

    def flood(self, msg_type: int, body: bytes, pause: float = TICK):
        while True:
            yield self.frame(msg_type, body)
            t = time.monotonic() + pause
            while time.monotonic() < t:
                yield None

    # --- the loop: requests interrupt whatever the device is doing -----------------
    def run(self) -> None:
        requests: queue.Queue = queue.Queue()
        threading.Thread(target=self.reader, args=(requests,), daemon=True).start()
        current = None
        while True:
            try:
                req = requests.get(timeout=0 if current else None)
            except queue.Empty:
                req = None
            if req is False:
                return   # the host closed the link
            if req is not None:
                current = self.answer(req)
                continue
            try:
                data = next(current)
            except StopIteration:
                current = None
                continue
            if data is None:
                time.sleep(TICK / 4)
                continue
            try:
                self.conn.sendall(data)
            except OSError:
                return

    def reader(self, requests: queue.Queue) -> None:
        buf = b""
        while True:
            try:
                chunk = self.conn.recv(4096)
            except OSError:
                chunk = b""
            if not chunk:
                requests.put(False)
                return
            buf += chunk
            *frames, buf = buf.split(b"\x00")
            for raw in frames:
                try:
                    req = P.decode_frame(raw) if raw else None
                except P.FrameError:
                    continue
                if req is not None and req.type != P.CREDIT:
                    requests.put(req)


class PtyConn:
    """The master side of a pty with the few socket methods Device uses. The slave stays
    open here too (as the simulator keeps it), so reads never fail between host opens."""

    def __init__(self):
        import tty

        self.fd, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.name = os.ttyname(self.slave)

    def recv(self, n: int) -> bytes:
        while True:
            try:
                return os.read(self.fd, n)
            except OSError as exc:
                if exc.errno != errno.EIO:
                    return b""
                time.sleep(0.01)   # no one has the slave open: wait for the host

    def sendall(self, data: bytes) -> None:
        while data:
            data = data[os.write(self.fd, data):]

    def close(self) -> None:
        for fd in (self.fd, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass


MODES = ["honest", "ack-flood-hello", "ack-trickle", "garbage-hello", "hello-short",
         "hello-strlen", "hello-coord-frac", "hello-coef-frac", "hello-rx-max",
         "hello-max-width", "hello-escape", "ack-flood-upload", "ack-short", "error-short",
         "ack-flood-render", "bad-rows", "same-row", "done-short", "reset-loop",
         "giant-frame", "disconnect", "slow-progress"]


def tcp_conn() -> socket.socket:
    """Listens on a free port of 127.0.0.1, says where, and takes one connection."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    print(f"hostile: socket://127.0.0.1:{srv.getsockname()[1]}", flush=True)
    conn, _ = srv.accept()
    srv.close()
    conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return conn


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=MODES)
    ap.add_argument("--delay", type=float, default=0.05,
                    help="seconds: ack-trickle's pause, slow-progress's wait per pass")
    ap.add_argument("--pty", action="store_true", help="serve on a pty, not TCP")
    args = ap.parse_args()
    conn = PtyConn() if args.pty else tcp_conn()
    if args.pty:
        print(f"hostile: {conn.name}", flush=True)
    try:
        Device(conn, args.mode, args.delay).run()
    except (SystemExit, KeyboardInterrupt):
        pass
    finally:
        conn.close()
    return 0

if __name__ == "__main__":
    sys.exit(main())
