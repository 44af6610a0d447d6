"""What accuracy costs in time: every number profile on every target, timed on the device
and scored against the float64 reference (docs/accuracy-vs-time.md is this module's output).

A target is a list of device names, one per profile: the host build is `sim` / `sim:VARIANT`
(Makefile SIM_FLAGS_*), a board is `qemu-BOARD` / `qemu-BOARD:PROFILE` (its image built
with that profile), the Arduino Uno `simavr-uno:PROFILE`. A device that cannot start is
reported and skipped; with FIXRAY_REQUIRE_BOARDS=1 a Cortex-M board that cannot start is an
error, with FIXRAY_REQUIRE_AVR=1 the Uno.

Ticks are the device's own render ticks (DONE) per pixel: CPU nanoseconds on the host
(noisy: the minimum of `repeats` runs), instructions under QEMU `-icount shift=0` (exact,
one run), ATmega328P cycles under simavr (cycle-accurate, one run). Frame time is derived
only where the tick is a time on the real machine: the host's CPU time, and the Uno's
cycles at its 16 MHz.

The Uno's limits (4 spheres, 1 light, width 64) refuse every scene of the suite; the host
says so before sending, and those rows record it (`limited`). Its rows are the tier's own
scene, uno4 (64x64, four spheres, every effect), so they compare profiles on the Uno with
each other, not with the other targets' suite.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .. import reference
from . import effects
from ..compare import metrics, save_rgb
from ..errors import FixrayError, LinkError, SceneError
from ..api import Device
from ..scene import check_limits, load_scene, parse_scene

# (profile, fraction bits, variant suffix); fraction bits: fx64 coordinates are Q.12 and
# exact, fx32 its F, f32 the 23 stored significand bits
PROFILES = [("fx64", 12, ""), ("fx32", 8, "fx32-8"), ("fx32", 10, "fx32-10"),
            ("fx32", 12, "fx32-12"), ("fx32", 14, "fx32-14"), ("f32", 23, "f32")]

# target -> (device name prefix, board or None, CPU); qemu-* devices come with the
# Cortex-M tier (host/fixray/devices/qemu.py)
TARGETS = {
    "host": ("sim", None, "this machine"),
    "cortex-m0": ("qemu-microbit", "microbit", "Cortex-M0, soft-float"),
    "cortex-m3": ("qemu-mps2-an385", "mps2-an385", "Cortex-M3, soft-float"),
    "cortex-m4f": ("qemu-mps2-an386", "mps2-an386", "Cortex-M4F, hardware float"),
    "avr": ("simavr-uno", "uno", "ATmega328P at 16 MHz, 8-bit, soft-float, simavr"),
    "rv32imac": ("qemu-hifive1", "hifive1", "RV32IMAC (FE310), soft-float"),
    "cortex-m0plus": ("rp2040js-pico", "pico", "Cortex-M0+ (RP2040), soft-float, rp2040js"),
}
# targets whose tier has a FIXRAY_REQUIRE_* switch of its own (the others: _BOARDS, _AVR)
TIER_SWITCH = {"rv32imac": "FIXRAY_REQUIRE_RISCV", "cortex-m0plus": "FIXRAY_REQUIRE_PICO"}

# scenes a target renders besides the suite (which its limits may refuse), and the
# profiles it is measured with in a quick run (each is an image of its own to build)
TARGET_SCENES = {"avr": ["uno4"]}
QUICK_PROFILES = {"avr": ["fx64", "fx32-12"]}
# profiles a target cannot run, and why (said in the report's notes, never dropped silently)
CANNOT_RUN: dict[tuple[str, str], str] = {}
AVR_HZ = 16_000_000

# closeup: two spheres filling 94% of the frame with every effect (issue 21: where fx64
# was slowest against f32, sphere pixels)
SCENES_FULL = ["closeup", "demo", "diffuse", "flat", "highlights", "inside", "many",
               "multilight", "overlap", "shadows"]
SCENES_QUICK = ["diffuse", "shadows"]


def device_for(target: str, variant: str) -> str:
    prefix = TARGETS[target][0]
    if target == "avr":   # simavr-uno alone is the build's default profile, not fx64
        return f"{prefix}:{variant or 'fx64'}"
    return f"{prefix}:{variant}" if variant else prefix


@dataclass
class Row:
    profile: str
    frac_bits: int
    target: str
    scene: str
    device: str
    ticks_per_pixel: float | None = None
    tick_unit: str | None = None
    psnr_db: float | None = None      # None: identical to the reference (infinite)
    max_err: int | None = None
    over2_pct: float | None = None
    pixels: int = 0
    ticks: int | None = None
    frame_ms: float | None = None     # None: not derivable
    flash_bytes: int | None = None
    error: str | None = None
    limited: bool = False             # refused by the device's limits, not the profile
    sq_err: float = field(default=0.0, repr=False)   # for pooling "all" rows
    over2_px: int = field(default=0, repr=False)

    def public(self) -> dict:
        d = asdict(self)
        d.pop("sq_err")
        d.pop("over2_px")
        return d


def _psnr(sq_err: float, n_values: int) -> float | None:
    if n_values == 0:
        return None
    mse = sq_err / n_values
    return None if mse == 0 else 10 * math.log10(255.0 ** 2 / mse)


def _frame_ms(unit: str, ticks: float | None) -> float | None:
    # only a CPU-time tick is a time on the machine that ran it, and the Uno's cycles
    # (simavr is cycle-accurate, the chip runs at 16 MHz); instructions under icount are
    # not cycles (no honest CPI), so the Cortex-M rows say "not derivable"
    if ticks is None:
        return None
    if unit == "ns-cpu":
        return ticks / 1e6
    if unit == "cycles":
        return ticks / AVR_HZ * 1e3
    return None


def tick_scale(target: str, unit: str) -> tuple[float, str]:
    """Board ticks -> instructions: under -icount shift=0 one instruction is 1 ns of
    virtual time, so a timer at tick_hz counts 1e9/tick_hz instructions per tick."""
    board = TARGETS[target][1]
    if target == "avr":
        return 1.0, unit   # cycles already
    if target == "cortex-m0plus":
        return 1.0, "cyc-model"   # SysTick at clk_sys: rp2040js's modelled cycles
    if board:
        try:
            from ..devices import qemu
            return qemu.BOARDS[board].insn_per_tick, "insn"
        except (ImportError, AttributeError, KeyError):
            pass
    return 1.0, unit


def flash_bytes(device: str) -> int | None:
    """Code + initialised data of the device's image, when there is an image to measure."""
    path = None
    if device.startswith("simavr-uno"):
        from ..devices import simavr
        path = simavr.image(device.partition(":")[2])
        if not path.exists() or shutil.which("avr-size") is None:
            return None
        out = subprocess.run(["avr-size", "-A", str(path)], capture_output=True, text=True).stdout
        sizes = {p[0]: int(p[1]) for p in (l.split() for l in out.splitlines())
                 if len(p) >= 2 and p[1].isdigit()}
        return (sizes.get(".text", 0) + sizes.get(".data", 0)) or None
    tool = "arm-none-eabi-size"
    if device.startswith("sim"):
        from ..devices import sim
        variant = device[4:] if device.startswith("sim:") else ""
        path, tool = sim.sim_binary(variant), "size"
    elif device.startswith("rp2040js-pico"):
        from ..devices import rp2040js
        path = rp2040js.elf(device.partition(":")[2])
    else:
        try:
            from ..devices import qemu  # the Cortex-M tier
            board, _, variant = device[len("qemu-"):].partition(":")
            elf = getattr(qemu, "elf", None)
            path = elf(board, variant) if elf else None
            if board in qemu.BOARDS and qemu.BOARDS[board].arch == "riscv":
                tool = "riscv64-unknown-elf-size"
        except ImportError:
            return None
    if path is None or not Path(path).exists() or shutil.which(tool) is None:
        return None
    out = subprocess.run([tool, "-A", str(path)], capture_output=True, text=True).stdout
    sizes = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    keys = (".text", ".rodata", ".data") if device.startswith("sim") else \
        (".boot2", ".text", ".data")
    return sum(sizes.get(k, 0) for k in keys) or None


def _effect_scenes():
    return [(f"effects-{name}", parse_scene(effects.effect_scene(fx), f"effects-{name}"))
            for name, fx in effects.LEVELS]


def run(targets, quick: bool, repeats: int, image_dir: Path | None = None, progress=None,
        require_boards: bool = False, effects_target: str | None = None,
        require_avr: bool | None = None):
    """Returns (rows, notes). rows: one per profile x target x scene, plus per-effect rows."""
    progress = progress or (lambda s: None)
    scenes = [(n, load_scene(n)) for n in (SCENES_QUICK if quick else SCENES_FULL)]
    refs = {n: reference.render(s) for n, s in scenes}
    extra = {t: [(n, load_scene(n)) for n in TARGET_SCENES.get(t, [])] for t in targets}
    for t in targets:
        refs.update({n: reference.render(s) for n, s in extra[t] if n not in refs})
    effects = _effect_scenes()
    refs.update({n: reference.render(s) for n, s in effects})
    rows, notes = [], []
    eff_target = effects_target or targets[0]
    if require_avr is None:
        require_avr = os.environ.get("FIXRAY_REQUIRE_AVR") == "1"
    for target in targets:
        started = False
        if target in TIER_SWITCH:
            required = os.environ.get(TIER_SWITCH[target]) == "1"
        else:
            required = require_avr if target == "avr" else (require_boards and TARGETS[target][1])
        for prof, frac, variant in PROFILES:
            if quick and target in QUICK_PROFILES and (variant or prof) not in QUICK_PROFILES[target]:
                continue
            if (target, variant or prof) in CANNOT_RUN:
                notes.append(CANNOT_RUN[(target, variant or prof)])
                progress(f"  skipped {notes[-1]}")
                continue
            dev = device_for(target, variant)
            todo = scenes + extra[target] + (effects if target == eff_target else [])
            # the Uno's cycles are exact only without CREDIT frames mid-render (their
            # receive interrupt would land in a row's timing): one grant for all rows
            device = Device(dev, timeout=60.0, window=255 if target == "avr" else None)
            try:
                device.connect()
            except FixrayError as exc:
                msg = f"{dev}: cannot start ({str(exc).splitlines()[0]})"
                if required:
                    raise LinkError(msg) from None
                if not started and (not variant or target == "avr"):   # the target is absent
                    msg = f"{target}: no device ({msg}); its rows are missing"
                    notes.append(msg)
                    progress(f"  skipped {msg}")
                    break
                notes.append(msg)
                progress(f"  skipped {msg}")
                continue
            started = True
            flash = flash_bytes(dev)
            try:
                hello = device.open().hello
                reps = 1 if (TARGETS[target][1] or quick) else repeats
                for name, scene in todo:
                    row = Row(prof, frac, target, name, dev, flash_bytes=flash,
                              pixels=scene.width * scene.height)
                    try:
                        check_limits(scene, hello)
                    except SceneError as exc:
                        row.error = f"exceeds the device's limits: {exc}"
                        row.limited = True
                        rows.append(row)
                        progress(f"  {dev:24} {name:20} {row.error}")
                        continue
                    best = None
                    try:
                        for _ in range(reps):   # the scene is sent once, rendered reps times
                            res = device.render(scene)
                            if best is None or res.stats.device_ticks < best.stats.device_ticks:
                                best = res
                    except SceneError as exc:
                        row.error = f"cannot represent: {exc}"
                        rows.append(row)
                        progress(f"  {dev:24} {name:20} {row.error}")
                        continue
                    m = metrics(best.image, refs[name])
                    diff = best.image.astype(float) - refs[name].astype(float)
                    scale, row.tick_unit = tick_scale(target, best.stats.tick_unit)
                    row.ticks = int(round(best.stats.device_ticks * scale))
                    row.ticks_per_pixel = row.ticks / row.pixels
                    row.psnr_db = None if math.isinf(m["psnr_db"]) else m["psnr_db"]
                    row.max_err = m["max_err"]
                    row.over2_pct = m["over2_pct"]
                    row.sq_err = float((diff ** 2).sum())
                    row.over2_px = int(round(m["over2_pct"] * row.pixels / 100))
                    row.frame_ms = _frame_ms(row.tick_unit, row.ticks)
                    rows.append(row)
                    if image_dir is not None:
                        image_dir.mkdir(parents=True, exist_ok=True)
                        save_rgb(best.image, image_dir / f"{target}_{dev.replace(':', '_')}_{name}.png")
                        ref_png = image_dir / f"ref_{name}.png"
                        if not ref_png.exists():
                            save_rgb(refs[name], ref_png)
                    progress(f"  {dev:24} {name:20} {row.ticks_per_pixel:10.1f} {row.tick_unit:8} "
                             f"PSNR {row.psnr_db if row.psnr_db is not None else math.inf:6.2f}")
            finally:
                device.close()
    return rows, notes


def suite_rows(rows):
    """One pooled row per profile x target over the suite's scenes (not the effect scenes):
    ticks and squared errors summed, so PSNR is that of all the suite's pixels together.
    A profile that cannot represent some scene gets no pooled row, only the error."""
    out = []
    keys = []
    for r in rows:
        k = (r.profile, r.frac_bits, r.target, r.device)
        if k not in keys:
            keys.append(k)
    for k in keys:
        rs = [r for r in rows if (r.profile, r.frac_bits, r.target, r.device) == k
              and not r.scene.startswith("effects-")]
        if not rs:
            continue
        # a scene the device's limits refuse is the target's, not the profile's: the
        # pooled row is then over the others (the report lists what each target refused)
        bad = [r for r in rs if r.error and not r.limited]
        agg = Row(k[0], k[1], k[2], "all", k[3], flash_bytes=rs[0].flash_bytes)
        ok = [r for r in rs if not r.error]
        if bad:
            agg.error = f"{len(bad)} scene(s) not representable: " + ", ".join(r.scene for r in bad)
        if ok:
            agg.pixels = sum(r.pixels for r in ok)
            agg.ticks = sum(r.ticks for r in ok)
            agg.tick_unit = ok[0].tick_unit
            agg.ticks_per_pixel = agg.ticks / agg.pixels
            agg.sq_err = sum(r.sq_err for r in ok)
            agg.over2_px = sum(r.over2_px for r in ok)
            agg.psnr_db = _psnr(agg.sq_err, agg.pixels * 3)
            agg.max_err = max(r.max_err for r in ok)
            agg.over2_pct = 100.0 * agg.over2_px / agg.pixels
            agg.frame_ms = None  # a suite has no single frame; see the per-scene rows
        out.append(agg)
    return out


def pareto(rows):
    """Per target: the rows no other row beats on both ticks per pixel and PSNR."""
    front = set()
    ok = [r for r in rows if r.ticks_per_pixel is not None and not r.error]
    for r in ok:
        pr = math.inf if r.psnr_db is None else r.psnr_db
        dominated = any(o is not r and o.target == r.target and
                        o.ticks_per_pixel <= r.ticks_per_pixel and
                        (math.inf if o.psnr_db is None else o.psnr_db) >= pr and
                        (o.ticks_per_pixel < r.ticks_per_pixel or
                         (math.inf if o.psnr_db is None else o.psnr_db) > pr)
                        for o in ok)
        if not dominated:
            front.add(id(r))
    return front
