"""Overall deadlines for a request and for a render, derived from the work and the options.

`--timeout` alone counts only silence, so a device that keeps talking without answering
would hold the host forever. Every request and every render therefore also gets a budget:
the time its bytes need on the link at the baud rate (10 bit times per byte, 8N1), plus
one silence timeout per try (a request) or per line and per retry (a render). A device
that answers as the protocol says finishes well inside it; the budget's figure and how it
was computed go into the error, so a test can check which bound ended the session.
"""

from __future__ import annotations

import time
from dataclasses import dataclass


def link_seconds(nbytes: int, baud: int | None) -> float:
    """What `nbytes` need on a UART at `baud` (8N1); 0 when the link has no rate."""
    return nbytes * 10 / baud if baud else 0.0


@dataclass(frozen=True)
class Budget:
    seconds: float
    how: str       # the computation, for people: "4 tries x 3 s"

    def __str__(self) -> str:
        return f"{self.seconds:.3g} s ({self.how})"


def request_budget(timeout: float, retries: int, nbytes: int,
                   baud: int | None) -> Budget:
    """A request: each of its retries + 1 tries may take one silence timeout and its
    bytes' time on the link."""
    tries = retries + 1
    link = link_seconds(nbytes, baud)
    how = f"{tries} tries x {timeout:g} s" + (f" + {link:.3g} s of link" if link else "")
    return Budget(tries * (timeout + link), how)


def render_budget(lines: int, line_bytes: int, timeout: float, retries: int,
                  baud: int | None) -> Budget:
    """A render: one silence timeout per line (a device may take that long to compute
    one) and per retry, plus twice its bytes' time on the link (room for re-requests)."""
    link = 2 * link_seconds(lines * line_bytes, baud)
    how = (f"({lines} lines + {retries + 1} tries) x {timeout:g} s"
           + (f" + {link:.3g} s of link" if link else ""))
    return Budget((lines + retries + 1) * timeout + link, how)


class Deadline:
    """A point in monotonic time; `left()` never goes below 0."""

    def __init__(self, seconds: float):
        self.end = time.monotonic() + seconds

    def left(self) -> float:
        return max(0.0, self.end - time.monotonic())

    def expired(self) -> bool:
        return time.monotonic() >= self.end
