"""The simulated device: the firmware's own C, built for this machine, behind a pty.

`start_sim()` builds out/sim/fixray-sim (or the variant's binary) with make when it is
missing or older than its sources (build.py: in the checkout's out/ or the user's cache),
starts it, and returns the process and the URL pyserial should open. Nothing here imitates
the device; it only starts it.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
from functools import lru_cache
from pathlib import Path

from . import build
from .needs import Needs
from ..errors import LinkError


NEEDS = Needs(tools=("make", os.environ.get("CC", "cc")), debian="make, gcc (build-essential)")


def sim_binary(variant: str = "") -> Path:
    name = "fixray-sim" + (f"-{variant}" if variant else "")
    return build.out_dir() / "sim" / name


@lru_cache(maxsize=None)
def variants() -> tuple:
    """The names `sim:VARIANT` accepts: the Makefile's SIM_FLAGS_* (firmware/build.mk)."""
    return tuple(sorted(build.make_list("sim-variants")))


def ensure_built(variant: str = "") -> Path:
    """Runs make for the simulator; make itself decides whether anything is stale."""
    exe = sim_binary(variant)
    if shutil.which("make") is None and exe.exists():
        return exe
    build.make([build.target(exe)], f"the simulated device ({variant or 'fx64'})")
    return exe


def start_sim(variant: str = "", tcp: bool = False,
              baud: int | None = None) -> tuple[subprocess.Popen, str]:
    """`baud` paces the device's output to a real UART at that rate (None: unpaced)."""
    exe = ensure_built(variant)
    args = [str(exe)] + (["--tcp", "0"] if tcp else []) + (["--baud", str(baud)] if baud else [])
    proc = build.start_device(args, stdout=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
    line = proc.stdout.readline().strip()
    if not line.startswith("fixray-sim: "):
        proc.kill()
        raise LinkError(f"the simulated device did not start (said {line!r})")
    kind, where = line.split()[1:3]
    url = where if kind == "pty" else f"socket://{where}"
    return proc, url


def reset(proc: subprocess.Popen) -> None:
    """Resets the simulated device as its reset pin would (SIGUSR1, see its main.c)."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGUSR1)


def stop(proc: subprocess.Popen) -> None:
    build.stop_process(proc)
