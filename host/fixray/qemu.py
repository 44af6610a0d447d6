"""Emulated boards: the firmware images of `make firmware`, run unmodified under QEMU.

`start(board)` builds the board's image with make (make decides whether it is stale),
boots it in qemu-system-arm with the board's UART on a TCP socket on 127.0.0.1, waits until
QEMU listens, and returns the process and the pyserial URL (`socket://...`) the host opens,
as it would open a board's USB serial port. `stop()` ends QEMU.

QEMU runs with `-icount shift=0`: every instruction advances virtual time by exactly 1 ns,
so the device's tick counts are deterministic. They are emulated time, not cycles of a real
chip; `tick_note()` says so and how many instructions one tick is.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
from dataclasses import dataclass
from pathlib import Path

from . import project
from .errors import LinkError

QEMU = os.environ.get("FIXRAY_QEMU", "qemu-system-arm")


@dataclass(frozen=True)
class Board:
    machine: str       # qemu-system-arm -M
    cpu: str           # for people
    tick_hz: int       # the tick source's clock, as the firmware programs it


BOARDS = {
    "microbit": Board("microbit", "Cortex-M0 (nRF51822)", 16_000_000),
    "mps2-an385": Board("mps2-an385", "Cortex-M3", 25_000_000),
    "mps2-an386": Board("mps2-an386", "Cortex-M4", 25_000_000),
    # feature-reduced M3 builds (firmware/ports/boards.mk VARIANT_BOARDS), for fixray.perf
    "mps2-an385-flat": Board("mps2-an385", "Cortex-M3, flat only", 25_000_000),
    "mps2-an385-noshadows": Board("mps2-an385", "Cortex-M3, no shadows", 25_000_000),
    "mps2-an385-nohighlights": Board("mps2-an385", "Cortex-M3, no highlights", 25_000_000),
}


def image(board: str, profile: str = "") -> Path:
    """The Intel HEX image, the same file that is copied to a board."""
    return project.out_dir() / "fw" / (board + (f"-{profile}" if profile else "")) / "fixray.hex"


def elf(board: str, profile: str = "") -> Path:
    return image(board, profile).with_suffix(".elf")


def missing_tools() -> list[str]:
    """The programs this tier needs that are not on PATH."""
    return [t for t in ("make", "arm-none-eabi-gcc", "arm-none-eabi-objcopy", QEMU)
            if shutil.which(t) is None]


def ensure_built(board: str, profile: str = "") -> Path:
    img = image(board, profile)
    if shutil.which("make") is None and img.exists():
        return img
    res = subprocess.run(["make", "-s", "-C", str(project.root()), "firmware", f"BOARD={board}",
                          f"PROFILE={profile}"],
                         capture_output=True, text=True)
    if res.returncode != 0:
        raise LinkError(f"building the {board} firmware failed:\n{res.stderr.strip()}")
    return img


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def command(board: str, img: Path, port: int) -> list[str]:
    return [QEMU, "-M", BOARDS[board].machine, "-nodefaults", "-display", "none",
            "-icount", "shift=0",
            "-device", f"loader,file={img}",
            "-chardev", f"socket,id=uart,host=127.0.0.1,port={port},server=on,wait=on",
            "-serial", "chardev:uart"]


def start(board: str, attempts: int = 3, profile: str = "") -> tuple[subprocess.Popen, str]:
    """Boots `board` under QEMU; returns (process, pyserial URL). The guest starts when
    the host connects (wait=on), so its boot HELLO is not lost."""
    if board not in BOARDS:
        raise LinkError(f"unknown emulated board {board!r} (known: {', '.join(BOARDS)})")
    if shutil.which(QEMU) is None:
        raise LinkError(f"{QEMU} not found: install Debian's qemu-system-arm")
    img = ensure_built(board, profile)
    for _ in range(attempts):
        port = _free_port()   # another process may take it first: then try another
        proc = project.start_device(command(board, img, port), stdin=subprocess.DEVNULL,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                    text=True)
        said = []
        for line in proc.stderr:   # QEMU says where it listens before it blocks in accept
            said.append(line.strip())
            if "waiting for connection" in line:
                return proc, f"socket://127.0.0.1:{port}"
        proc.wait()
        if not any("Address already in use" in s for s in said):
            raise LinkError(f"QEMU did not start {board}: {' '.join(said) or 'no message'}")
    raise LinkError(f"QEMU could not listen on a free port for {board}")


def stop(proc: subprocess.Popen) -> None:
    project.stop_process(proc)


def tick_note(board: str) -> str:
    b = BOARDS[board]
    per_tick = 1e9 / b.tick_hz
    return (f"emulated: QEMU -icount shift=0 virtual time, 1 tick = {per_tick:g} instructions, "
            f"not {b.cpu} hardware cycles")
