"""Fault injection on any transport: a wrapper around an open pyserial port.

    --inject ber=1e-4,drop=1e-3,garbage=1e-3,reset=0.5,seed=7

corrupts the real byte stream in both directions: every bit flips with probability
`ber`, every byte is dropped with probability `drop`, and after every byte a random
garbage byte is inserted with probability `garbage`. `reset=F` resets the device once,
after it has sent fraction F of the image's lines; the reset is real (the simulated
device is signalled and loses its RAM and every byte it had not sent, see
firmware/ports/posix/main.c), so it needs a device that can be reset. Faults are drawn
from a seeded generator: the same seed gives the same fault pattern for the same bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FixrayError


class InjectSpecError(FixrayError):
    exit_code = 1


@dataclass(frozen=True)
class FaultSpec:
    ber: float = 0.0
    drop: float = 0.0
    garbage: float = 0.0
    reset: float | None = None
    seed: int = 0

    @classmethod
    def parse(cls, text: str) -> "FaultSpec":
        vals: dict = {}
        for item in filter(None, text.split(",")):
            key, eq, val = item.partition("=")
            key = key.strip()
            if not eq or key not in ("ber", "drop", "garbage", "reset", "seed"):
                raise InjectSpecError(f"--inject: '{item}' is not one of ber=P, drop=P, "
                                      f"garbage=P, reset=F, seed=N")
            try:
                v = int(val) if key == "seed" else float(val)
            except ValueError:
                raise InjectSpecError(f"--inject: {key}={val!r} is not a number") from None
            if key != "seed" and not 0.0 <= v <= 1.0:
                raise InjectSpecError(f"--inject: {key} must be in [0, 1], not {val}")
            vals[key] = v
        return cls(**vals)


@dataclass
class FaultCounts:
    bits_flipped: int = 0
    bytes_dropped: int = 0
    garbage_inserted: int = 0
    resets: int = 0


class FaultyPort:
    """Looks like the pyserial port it wraps; corrupts what passes through it.

    `reset_device` is called (once) when the device has sent `reset * lines` LINE
    frames, counted on the clean stream before any fault is applied."""

    def __init__(self, port, spec: FaultSpec, reset_device=None, lines: int = 0):
        if spec.reset is not None and reset_device is None:
            raise InjectSpecError("--inject reset=F needs a device this tool can reset "
                                  "(--device sim or sim-tcp)")
        self.port = port
        self.spec = spec
        self.rng = np.random.default_rng(spec.seed)
        self.counts = FaultCounts()
        self._reset_device = reset_device
        self._reset_after = None if spec.reset is None else max(1, round(spec.reset * lines))
        self._lines_seen = 0
        self._tail = b""   # the clean stream's unfinished frame, for counting LINEs

    def expect_lines(self, lines: int) -> None:
        """The image about to be rendered has `lines` lines: reset=F counts from them."""
        if self.spec.reset is not None:
            self._reset_after = max(1, round(self.spec.reset * lines))

    # --- the faults ----------------------------------------------------------------
    def _corrupt(self, data: bytes) -> bytes:
        if not data:
            return data
        s, rng = self.spec, self.rng
        a = np.frombuffer(data, dtype=np.uint8).copy()
        if s.ber:
            nbits = rng.binomial(8 * len(a), s.ber)
            if nbits:
                pos = rng.integers(0, 8 * len(a), nbits)
                np.bitwise_xor.at(a, pos // 8, (1 << (pos % 8)).astype(np.uint8))
                self.counts.bits_flipped += int(nbits)
        if s.drop:
            keep = rng.random(len(a)) >= s.drop
            self.counts.bytes_dropped += int((~keep).sum())
            a = a[keep]
        if s.garbage and len(a):
            after = np.flatnonzero(rng.random(len(a)) < s.garbage)
            if len(after):
                junk = rng.integers(0, 256, len(after), dtype=np.uint8)
                a = np.insert(a, after + 1, junk)
                self.counts.garbage_inserted += len(after)
        return a.tobytes()

    def _watch_lines(self, data: bytes) -> None:
        if self._reset_after is None or self.counts.resets:
            return
        from cobs import cobs

        from .. import protocol as P

        frames = (self._tail + data).split(b"\x00")
        self._tail = frames.pop()
        for raw in frames:
            try:
                if raw and cobs.decode(raw)[0] == P.LINE:
                    self._lines_seen += 1
            except (cobs.DecodeError, IndexError):
                pass
        if self._lines_seen >= self._reset_after:
            self.counts.resets += 1
            self._reset_device()

    # --- the pyserial surface the session uses -------------------------------------
    def read(self, n: int = 1) -> bytes:
        data = self.port.read(n)
        self._watch_lines(data)
        return self._corrupt(data)

    def write(self, data: bytes) -> int:
        self.port.write(self._corrupt(bytes(data)))
        return len(data)

    @property
    def in_waiting(self) -> int:
        return self.port.in_waiting

    def flush(self) -> None:
        self.port.flush()

    def close(self) -> None:
        self.port.close()

    def __getattr__(self, name):
        return getattr(self.port, name)
