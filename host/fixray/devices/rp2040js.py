"""The simulated Raspberry Pi Pico: the Pico's UF2 image, unmodified, under rp2040js.

rp2040js is the RP2040 simulator of the Wokwi project, an npm package (pinned in
tools/rp2040js/package-lock.json, installed there by `make rp2040js`). `start()` builds the
image (`make firmware BOARD=pico`, which writes the .uf2 a user copies to the Pico's boot
drive) and the harness's packages with make, starts `tools/rp2040js/pico.mjs` on the UF2,
which boots it as the boot ROM would (boot2's checksum checked, boot2 run), and returns the
process and the pyserial URL of its UART0 (`socket://`, as the QEMU boards). The harness ends
when its connection or its standard input closes, and is started as every device process
is (build.start_device: it dies with the host), so it never outlives the host.

Ticks are SysTick on the 125 MHz clk_sys. Under rp2040js the clock advances by the
simulator's cycle count of each instruction (its model of the Cortex-M0+: no flash wait
states, no bus contention), so they are modelled cycles, deterministic for the same bytes
in, not cycles measured on a chip; `tick_note()` says so.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

from . import build
from .needs import Needs
from ..errors import LinkError

CLOCK_HZ = 125_000_000


def harness_dir() -> Path:
    return build.rp2040js_dir()


def image(profile: str = "") -> Path:
    """The UF2 file, the one copied to a Pico."""
    return build.out_dir() / "fw" / ("pico" + (f"-{profile}" if profile else "")) / "fixray.uf2"


def elf(profile: str = "") -> Path:
    return image(profile).with_suffix(".elf")


NEEDS = Needs(tools=("make", "node", "npm", "arm-none-eabi-gcc", "arm-none-eabi-objcopy"),
              debian="nodejs, npm, gcc-arm-none-eabi, libnewlib-arm-none-eabi")


def missing_tools() -> list[str]:
    """What this tier needs that is not installed: Node and npm, the ARM toolchain."""
    return NEEDS.missing()


def ensure_built(profile: str = "") -> Path:
    build.make(["rp2040js", "firmware"], f"the Pico firmware ({profile or 'fx64'}) and "
               f"rp2040js", BOARD="pico", PROFILE=profile)
    return image(profile)


def start(profile: str = "") -> tuple[subprocess.Popen, str]:
    """Boots the Pico image (of `profile`, default fx64) under rp2040js; returns
    (process, pyserial URL). The chip starts when the host connects."""
    missing = missing_tools()
    if missing:
        raise LinkError(f"rp2040js-pico needs {', '.join(missing)} (Debian: {NEEDS.debian})")
    uf2 = ensure_built(profile)
    proc = build.start_device(["node", str(harness_dir() / "pico.mjs"), str(uf2),
                                 "--port", "0"], stdin=subprocess.PIPE,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    said = []
    for line in proc.stderr:
        line = line.strip()
        if line.startswith("listening on "):
            return proc, f"socket://127.0.0.1:{int(line.split()[2])}"
        said.append(line)
    proc.wait()
    raise LinkError(f"rp2040js did not start the Pico: {' '.join(said) or 'no message'}")


def stop(proc: subprocess.Popen) -> None:
    if proc.stdin:
        proc.stdin.close()   # the harness ends when its standard input closes
    build.stop_process(proc)


def tick_note() -> str:
    return (f"simulated: rp2040js's cycle model of the Cortex-M0+ (RP2040) at "
            f"{CLOCK_HZ / 1e6:g} MHz, SysTick = 1 modelled cycle; not measured on a chip "
            f"(no flash wait states or bus contention)")
