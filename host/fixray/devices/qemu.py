"""Emulated boards: the firmware images of `make firmware`, run unmodified under QEMU.

`start(board)` builds the board's image with make (make decides whether it is stale),
boots it in qemu-system-arm (or qemu-system-riscv32) with the board's UART on a TCP socket on
127.0.0.1, waits until QEMU listens, and returns the process and the pyserial URL
(`socket://...`) the host opens, as it would open a board's USB serial port. `stop()` ends
QEMU.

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

from . import build
from .needs import Needs
from ..errors import LinkError

QEMU = os.environ.get("FIXRAY_QEMU", "qemu-system-arm")
QEMU_RISCV = os.environ.get("FIXRAY_QEMU_RISCV", "qemu-system-riscv32")

# per architecture: the emulator, the tools that build an image, and what to install
ARCHS = {
    "arm": (QEMU, ("arm-none-eabi-gcc", "arm-none-eabi-objcopy"),
            "gcc-arm-none-eabi, libnewlib-arm-none-eabi, qemu-system-arm"),
    "riscv": (QEMU_RISCV, ("riscv64-unknown-elf-gcc", "riscv64-unknown-elf-objcopy"),
              "gcc-riscv64-unknown-elf, qemu-system-misc"),
}


@dataclass(frozen=True)
class Board:
    machine: str          # QEMU -M, with its options
    cpu: str              # for people
    insn_per_tick: float  # emulated instructions per device tick under -icount shift=0
    tick_is: str          # what one tick counts on the real chip
    arch: str = "arm"     # a key of ARCHS


def _timer(hz: int) -> tuple[float, str]:
    # a timer at hz counts 1e9/hz ns of virtual time, one instruction each
    return 1e9 / hz, f"a {hz / 1e6:g} MHz clock"


BOARDS = {
    "microbit": Board("microbit", "Cortex-M0 (nRF51822)", *_timer(16_000_000)),
    "mps2-an385": Board("mps2-an385", "Cortex-M3", *_timer(25_000_000)),
    "mps2-an386": Board("mps2-an386", "Cortex-M4", *_timer(25_000_000)),
    # minstret counts instructions retired on the FE310 as under QEMU
    "hifive1": Board("sifive_e,revb=true", "RV32IMAC (FE310-G002)", 1.0,
                     "instructions retired", arch="riscv"),
    # feature-reduced M3 builds (firmware/ports/boards.mk VARIANT_BOARDS), for tools/fixraydev/perf.py
    "mps2-an385-flat": Board("mps2-an385", "Cortex-M3, flat only", *_timer(25_000_000)),
    "mps2-an385-noshadows": Board("mps2-an385", "Cortex-M3, no shadows", *_timer(25_000_000)),
    "mps2-an385-nohighlights": Board("mps2-an385", "Cortex-M3, no highlights",
                                     *_timer(25_000_000)),
}


def image(board: str, profile: str = "") -> Path:
    """The Intel HEX image, the same file that is copied to a board."""
    return build.out_dir() / "fw" / (board + (f"-{profile}" if profile else "")) / "fixray.hex"


def elf(board: str, profile: str = "") -> Path:
    return image(board, profile).with_suffix(".elf")


def needs(board: str) -> Needs:
    """What `board`'s tier (its architecture) needs: make, its toolchain, its QEMU."""
    emulator, tools, debian = ARCHS[BOARDS[board].arch]
    return Needs(tools=("make", *tools, emulator), debian=debian)


def missing_tools(board: str = "microbit") -> list[str]:
    """The programs `board`'s tier needs that are not on PATH."""
    return needs(board).missing()


def install_hint(board: str) -> str:
    """The Debian packages that bring `board`'s tier."""
    return ARCHS[BOARDS[board].arch][2]


def ensure_built(board: str, profile: str = "") -> Path:
    img = image(board, profile)
    if shutil.which("make") is None and img.exists():
        return img
    build.make(["firmware"], f"the {board} firmware ({profile or 'fx64'})",
               BOARD=board, PROFILE=profile)
    return img


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def command(board: str, img: Path, port: int) -> list[str]:
    return [ARCHS[BOARDS[board].arch][0], "-M", BOARDS[board].machine, "-nodefaults",
            "-display", "none",
            "-icount", "shift=0",
            "-device", f"loader,file={img}",
            "-chardev", f"socket,id=uart,host=127.0.0.1,port={port},server=on,wait=on",
            "-serial", "chardev:uart"]


def start(board: str, attempts: int = 3, profile: str = "") -> tuple[subprocess.Popen, str]:
    """Boots `board` under QEMU; returns (process, pyserial URL). The guest starts when
    the host connects (wait=on), so its boot HELLO is not lost."""
    if board not in BOARDS:
        raise LinkError(f"unknown emulated board {board!r} (known: {', '.join(BOARDS)})")
    emulator = ARCHS[BOARDS[board].arch][0]
    if shutil.which(emulator) is None:
        raise LinkError(f"{emulator} not found: install Debian's {install_hint(board)}")
    img = ensure_built(board, profile)
    for _ in range(attempts):
        port = _free_port()   # another process may take it first: then try another
        proc = build.start_device(command(board, img, port), stdin=subprocess.DEVNULL,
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
    build.stop_process(proc)


def tick_note(board: str) -> str:
    b = BOARDS[board]
    return (f"emulated: QEMU -icount shift=0 virtual time, 1 tick = {b.insn_per_tick:g} "
            f"instructions, not {b.cpu} hardware cycles (on the chip a tick is "
            f"{b.tick_is})")
