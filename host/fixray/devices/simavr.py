"""The simulated Arduino Uno: the Uno's firmware ELF, unmodified, under simavr.

`start()` builds the image (`make firmware BOARD=uno`) and the harness (`tools/simavr_uno.c`,
linked with Debian's libsimavr) with make, which decides what is stale, starts the harness
on the ELF and returns the process and the pty pyserial opens, as it would open a real Uno's
/dev/ttyACM0. `stop()` ends it; with `stats=PATH` the harness then writes the cycles it
simulated and the lowest stack pointer it saw (`read_stats`).

`simavr-uno` is the image of the build's UNO_PROFILE (default fx32-12, out/fw/uno/);
`simavr-uno:PROFILE` one built with that number profile (out/fw/uno-PROFILE/), as
`fixray bench` uses them.

simavr is cycle-accurate, and the firmware's ticks are Timer1 at the CPU clock, so DONE's
tick counts are ATmega328P cycles at 16 MHz: real, not emulated time.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

from . import build
from .needs import Needs
from ..errors import LinkError

CLOCK_HZ = 16_000_000    # the Uno's crystal; the harness and the firmware's F_CPU agree
RAM_BYTES = 2048
FLASH_BYTES = 32 * 1024
BOOTLOADER_BYTES = 512   # Optiboot, which avrdude -c arduino talks to
RAMEND = 0x8FF           # the ATmega328P's last SRAM address: the stack starts here


def harness() -> Path:
    return build.out_dir() / "tools" / "simavr-uno"


def image_dir(profile: str = "") -> Path:
    return build.out_dir() / "fw" / (f"uno-{profile}" if profile else "uno")


def image(profile: str = "") -> Path:
    return image_dir(profile) / "fixray.elf"


NEEDS = Needs(tools=("make", os.environ.get("CC", "cc"), "avr-gcc", "avr-objcopy", "avr-size",
                     "avr-nm"),
              files=("/usr/include/simavr/sim_avr.h", "/usr/lib/avr/include/avr/io.h"),
              debian="gcc-avr, binutils-avr, avr-libc, libsimavr-dev")


def missing_tools() -> list[str]:
    """What this tier needs that is not installed: the AVR toolchain, avr-libc, libsimavr."""
    return NEEDS.missing()


def ensure_built(profile: str = "") -> tuple[Path, Path]:
    if shutil.which("make") is None and harness().exists() and image(profile).exists():
        return harness(), image(profile)
    extra = {"UNO_PROFILE": profile, "UNO_FW": str(image_dir(profile))} if profile else {}
    shown = profile or os.environ.get("UNO_PROFILE", "fx32-12")   # uno.mk's default
    build.make(["simavr-uno"], f"the Uno firmware ({shown}) and the simavr harness", **extra)
    return harness(), image(profile)


def start(stats: Path | None = None, profile: str = "",
          wire: bool = False, timing: Path | None = None) -> tuple[subprocess.Popen, str]:
    """Boots the Uno image (of `profile`, default the build's) under simavr; returns
    (process, pty path). With `wire` the host's bytes reach the USART as over a real
    Uno's bridge: paced at the baud rate, no flow control, overruns lost (and counted in
    the stats' `overruns`). With `timing` the harness logs each byte through the USART with
    its cycle (tools/simavr_uno.c, --timing)."""
    exe, elf = ensure_built(profile)
    args = [str(exe)] + (["--stats", str(stats)] if stats else []) + \
        (["--wire"] if wire else []) + (["--timing", str(timing)] if timing else []) + [str(elf)]
    proc = build.start_device(args, stdout=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
    said = []
    for line in proc.stdout:   # libsimavr's loader talks first ("Loaded ... .text")
        line = line.strip()
        if line.startswith("fixray-simavr: pty "):
            return proc, line.split()[2]
        said.append(line)
    proc.wait()
    raise LinkError(f"the simavr Uno did not start: {' '.join(said) or 'no message'}")


def stop(proc: subprocess.Popen) -> None:
    build.stop_process(proc)


def read_stats(path: Path) -> dict:
    """The harness's exit record, plus the stack depths it implies: `stack_bytes`, the
    deepest seen; `stack_worst`, the main line's deepest plus the deepest any interrupt
    went (what the stack needs wherever the interrupts come)."""
    st = json.loads(Path(path).read_text())
    st["stack_bytes"] = st["ramend"] - st["min_sp"]
    st["stack_worst"] = st["ramend"] - st["main_min_sp"] + st["isr_depth"]
    return st


def tick_note() -> str:
    return (f"ATmega328P cycles counted by Timer1 under simavr (cycle-accurate); "
            f"seconds at {CLOCK_HZ / 1e6:g} MHz = ticks / {CLOCK_HZ}")
