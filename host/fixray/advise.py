"""`fixray advise SCENE`: how many bits does my scene need on my chip?

Renders the scene with every number profile on its simulated device (`sim:PROFILE`, the
firmware's own host build), scores each image against the float64 reference (or records
the host's refusal and why), and names the cheapest profile on the target that meets the
accuracy asked. The cost of a profile on the target comes from rendering the scene there
when the target's tier is available on this machine (QEMU for the Cortex-M boards, simavr
for the Uno; the host build for `host`), and otherwise from the bench's measured rows in
docs/accuracy-vs-time.md: the scene's own row when the bench renders it, else the
profile's pooled row over the bench's scenes. The result says which.
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass, field

from . import reference
from .bench import run as bench
from .compare import metrics
from .devices import build as project
from .errors import FixrayError, SceneError
from .api import open_device
from .profiles import PROFILES, sim_device

DEFAULT_MIN_PSNR = 50.0    # the bench's "within 50 dB of the reference"


@dataclass
class Row:
    profile: str
    accepted: bool
    refused: str | None = None
    psnr_db: float | None = None      # None: identical to the reference
    over2_pct: float | None = None
    max_err: int | None = None
    cost: float | None = None         # ticks per pixel on the target
    cost_unit: str | None = None
    cost_note: str | None = None      # why there is no cost, if there is none
    meets: bool = False


@dataclass
class Advice:
    scene: str
    width: int
    height: int
    target: str
    min_psnr: float
    cost_source: str
    choice: str | None
    rows: list[Row] = field(default_factory=list)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["rows"] = [asdict(r) for r in self.rows]
        return d


def _variant(profile: str) -> str:
    return "" if profile == "fx64" else profile


def tier_missing(target: str) -> list[str]:
    """What rendering on `target` needs that this machine lacks ([] if it can)."""
    if target == "host":
        return []
    if target == "avr":
        from .devices import simavr
        return simavr.missing_tools()
    from .devices import qemu
    return qemu.missing_tools()


def _bench_doc():
    return project.root() / "docs" / "accuracy-vs-time.md"


def bench_costs(target: str, scene_name: str) -> tuple[dict[str, tuple[float, str]], str]:
    """({profile: (ticks per pixel, unit)}, where they come from) from the bench's report."""
    path = _bench_doc()
    try:
        text = path.read_text()
    except OSError as exc:
        raise FixrayError(f"no bench data to cost the profiles: cannot read {path} "
                          f"({exc.strerror}); run `make bench`") from None
    pooled, per = {}, {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        # pooled: profile | fraction bits | target | ticks per pixel | tick unit | ...
        if len(cells) == 10 and cells[2] == target and re.fullmatch(r"[\d.]+", cells[3]):
            pooled[cells[0]] = (float(cells[3]), cells[4])
        # per scene: profile | target | scene | ticks per pixel | frame time | ...
        if len(cells) == 8 and cells[1] == target and cells[2] == scene_name and \
                re.fullmatch(r"[\d.]+", cells[3]):
            per[cells[0]] = float(cells[3])
    unit = next(iter(pooled.values()), (0, None))[1]
    if per:
        return ({p: (v, unit) for p, v in per.items()},
                f"the bench's rows for {scene_name} on {target} (docs/accuracy-vs-time.md)")
    if pooled:
        return (pooled, f"the bench's pooled rows on {target} over its suite "
                        f"(docs/accuracy-vs-time.md; {scene_name} is not one of its scenes)")
    raise FixrayError(f"docs/accuracy-vs-time.md has no rows for target {target!r}; run "
                      f"`make bench`")


def _accuracy(scene, ref, profile, row: Row, on_tick):
    with open_device(sim_device(profile), timeout=30.0) as dev:
        try:
            res = dev.render(scene, progress=on_tick)
        except SceneError as exc:   # the profile refuses the scene, naming why
            row.accepted, row.refused = False, str(exc)
            return None
    m = metrics(res.image, ref)
    row.psnr_db = None if math.isinf(m["psnr_db"]) else m["psnr_db"]
    row.over2_pct, row.max_err = m["over2_pct"], m["max_err"]
    return res


def _render_cost(scene, target, profile, row: Row, on_tick) -> None:
    if (target, profile) in bench.CANNOT_RUN:
        row.cost_note = bench.CANNOT_RUN[(target, profile)]
        return
    dev = bench.device_for(target, _variant(profile))
    with open_device(dev, timeout=60.0, window=255 if target == "avr" else None) as d:
        try:
            res = d.render(scene, progress=on_tick)
        except SceneError as exc:
            row.cost_note = f"{dev} refuses it: {exc}"
            return
    scale, unit = bench.tick_scale(target, res.stats.tick_unit)
    row.cost, row.cost_unit = res.stats.device_ticks * scale / (scene.width * scene.height), unit


def advise(scene, target: str, min_psnr: float = DEFAULT_MIN_PSNR, cost: str = "auto",
           progress=None) -> Advice:
    """`cost`: 'render' (on the target), 'bench' (docs/accuracy-vs-time.md) or 'auto'
    (render where the target's tier is available here, else the bench). `progress(n)` is
    called with the lines rendered."""
    if target not in bench.TARGETS:
        raise FixrayError(f"unknown target {target!r} (known: {', '.join(bench.TARGETS)})")
    tick = progress or (lambda n: None)
    missing = tier_missing(target)
    if cost == "auto":
        cost = "bench" if missing else "render"
    if cost == "render" and missing:
        raise FixrayError(f"cannot render on {target} here: {', '.join(missing)} missing "
                          f"(use --cost bench for the bench's measured rows)")
    ref = reference.render(scene)
    rows = []
    for p in PROFILES:
        row = Row(p, accepted=True)
        res = _accuracy(scene, ref, p, row, tick)
        if res is None:
            tick(scene.height * (2 if cost == "render" and target != "host" else 1))
        elif cost == "render" and target == "host":
            row.cost, row.cost_unit = res.stats.ticks_per_pixel, res.stats.tick_unit
        elif cost == "render":
            _render_cost(scene, target, p, row, tick)
        rows.append(row)
    if cost == "render":
        where = TIER_NAMES.get(target, target)
        source = f"rendering on {where} here" + (" (CPU time: noisy)" if target == "host" else "")
    else:
        table, source = bench_costs(target, scene.name)
        if missing:
            source += f"; not rendered here ({', '.join(missing)} missing)"
        for r in rows:
            if r.profile in table:
                r.cost, r.cost_unit = table[r.profile]
            else:
                r.cost_note = bench.CANNOT_RUN.get((target, r.profile),
                                                   f"no bench row for {r.profile} on {target}")
    for r in rows:
        r.meets = r.accepted and r.cost is not None and \
            (r.psnr_db is None or r.psnr_db >= min_psnr)
    ok = sorted((r for r in rows if r.meets), key=lambda r: r.cost)
    return Advice(scene.name, scene.width, scene.height, target, min_psnr, source,
                  ok[0].profile if ok else None, rows)


TIER_NAMES = {"host": "this machine (sim:PROFILE)",
              "cortex-m0": "qemu-microbit:PROFILE (QEMU -icount: instructions)",
              "cortex-m3": "qemu-mps2-an385:PROFILE (QEMU -icount: instructions)",
              "cortex-m4f": "qemu-mps2-an386:PROFILE (QEMU -icount: instructions)",
              "avr": "simavr-uno:PROFILE (cycles)"}


def format_text(a: Advice) -> str:
    out = [f"{a.scene} ({a.width}x{a.height}) on {a.target}: accuracy from sim:PROFILE "
           f"against the float64 reference; cost from {a.cost_source}.", "",
           f"{'profile':8} {'PSNR dB':>8} {'off>2 %':>8} {'max err':>7} "
           f"{'ticks/px':>10} {'unit':6} meets {a.min_psnr:g} dB"]
    for r in a.rows:
        if not r.accepted:
            out.append(f"{r.profile:8} refused: {r.refused}")
            continue
        psnr = "inf" if r.psnr_db is None else f"{r.psnr_db:.2f}"
        c = "-" if r.cost is None else f"{r.cost:.1f}"
        line = (f"{r.profile:8} {psnr:>8} {r.over2_pct:>8.3f} {r.max_err:>7} {c:>10} "
                f"{r.cost_unit or '-':6} {'yes' if r.meets else 'no'}")
        if r.cost_note:
            line += f"  ({r.cost_note})"
        out.append(line)
    out.append("")
    if a.choice:
        r = next(x for x in a.rows if x.profile == a.choice)
        psnr = "identical" if r.psnr_db is None else f"{r.psnr_db:.2f} dB"
        out.append(f"choice: {a.choice}, the cheapest profile on {a.target} that meets "
                   f"{a.min_psnr:g} dB ({r.cost:.1f} {r.cost_unit} per pixel, {psnr}).")
    else:
        out.append(f"no profile meets {a.min_psnr:g} dB on {a.target} for this scene.")
    return "\n".join(out)


# --- the command line (cli.py adds it as `fixray advise`) ---------------------------------

def add_parser(sub) -> None:
    a = sub.add_parser(
        "advise", help="which number profile does my scene need on my chip?",
        description="Render SCENE with every number profile (fx64, fx32-8/10/12/14, f32) on "
                    "the simulated device, score each against the float64 reference, and "
                    "name the cheapest profile on the target that meets --min-psnr, with "
                    "the table behind the choice. A profile that cannot hold the scene is "
                    "listed with the host's reason. The cost is the device's render ticks "
                    "per pixel on the target: rendered there when its tier is available "
                    "on this machine (QEMU for cortex-*, simavr for avr), otherwise the "
                    "bench's measured rows (docs/accuracy-vs-time.md); the output says which.",
        epilog="Exit status: 0 a profile meets the accuracy, 1 none does (or a usage "
               "error), 2 bad scene, 3 device or link failure.")
    a.add_argument("scene", help="scene file or bundled scene name (see 'fixray scenes')")
    a.add_argument("--target", "-t", default="cortex-m0",
                   help="the chip to cost on: " + ", ".join(f"{t} ({v[2]})" for t, v in
                                                           bench.TARGETS.items()) +
                        " (default cortex-m0)")
    a.add_argument("--min-psnr", type=float, default=DEFAULT_MIN_PSNR,
                   help=f"the accuracy asked, in dB against the reference (default "
                        f"{DEFAULT_MIN_PSNR:g})")
    a.add_argument("--cost", choices=["auto", "render", "bench"], default="auto",
                   help="where the cost comes from: render on the target, the bench's rows, "
                        "or auto (render when the target's tier is here; default)")
    a.add_argument("--json", action="store_true", help="print the choice and table as JSON")
    a.set_defaults(fn=cmd_advise)


def cmd_advise(args) -> int:
    import json
    import sys

    from .cli import EXIT_OK, EXIT_USAGE, _progress
    from .scene import load_scene

    if not math.isfinite(args.min_psnr):
        print("fixray: --min-psnr must be a finite number of dB", file=sys.stderr)
        return EXIT_USAGE
    if args.target not in bench.TARGETS:
        print(f"fixray: unknown target {args.target!r} (known: {', '.join(bench.TARGETS)})",
              file=sys.stderr)
        return EXIT_USAGE
    scene = load_scene(args.scene)
    renders = len(PROFILES) * (2 if args.cost != "bench" and args.target != "host" and
                               not tier_missing(args.target) else 1)
    bar = _progress(scene.height * renders, f"advise {scene.name} for {args.target}")
    try:
        a = advise(scene, args.target, args.min_psnr, args.cost, progress=bar.update)
    finally:
        bar.close()
    if args.json:
        print(json.dumps(a.as_dict(), indent=2))
    else:
        print(format_text(a))
    return EXIT_OK if a.choice else EXIT_USAGE
