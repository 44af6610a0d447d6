"""What each piece of work costs: the measurements behind docs/performance.md.

Every figure is a device's own tick count (DONE's render ticks) divided by the pixels, for
scenes built here so that only one thing changes at a time: the effect level on one
geometry, highlights asked for but with every ks = 0, builds with features compiled out,
and the number of small spheres. On a device whose ticks are deterministic (QEMU with
-icount) one run is exact; on the host build (CPU time) each figure is the minimum of
`repeats` runs, and stays noisy.

    python -m fixray.perf --device qemu-mps2-an385 -o docs/performance.md
"""

from __future__ import annotations

import argparse
import copy
import random
import sys
from dataclasses import dataclass

from .link import open_link
from .scene import parse_scene
from .session import Session

BASE = {
    "width": 160, "height": 120, "viewer": [80, 60, 400], "background": [40, 60, 90],
    "light": [260, -60, 500],
    "spheres": [
        {"center": [55, 65, 40], "radius": 30, "color": [220, 60, 50], "ks": 0.6, "n": 40},
        {"center": [105, 50, 60], "radius": 24, "color": [60, 200, 90], "ks": 0.4, "n": 12},
        {"center": [125, 95, 20], "radius": 18, "color": [70, 90, 230], "ks": 0.8, "n": 120},
        {"center": [80, 100, 70], "radius": 10, "color": [240, 220, 80], "ks": 0.5, "n": 8},
    ],
}

LEVELS = [("flat", []), ("diffuse", ["diffuse"]), ("shadows", ["diffuse", "shadows"]),
          ("highlights", ["diffuse", "shadows", "highlights"])]


def effect_scene(effects, ks_zero=False):
    s = copy.deepcopy(BASE)
    s["effects"] = list(effects)
    if ks_zero:
        for sp in s["spheres"]:
            sp["ks"] = 0
    return s


def small_spheres(n: int, seed: int = 1) -> dict:
    """n small spheres spread over a 320x240 image, all effects, one light."""
    rnd = random.Random(seed)
    sph = [{"center": [rnd.uniform(8, 312), rnd.uniform(8, 232), rnd.uniform(2, 40)],
            "radius": rnd.uniform(3, 6),
            "color": [rnd.randrange(60, 256), rnd.randrange(60, 256), rnd.randrange(60, 256)],
            "ks": 0.4, "n": 20} for _ in range(n)]
    return {"width": 320, "height": 240, "viewer": [160, 120, 500], "background": [20, 25, 30],
            "light": [420, -100, 700], "spheres": sph}


@dataclass
class Row:
    what: str
    device: str
    ticks_per_pixel: float
    unit: str


def measure(device: str, spec: dict, repeats: int, sess_cache: dict) -> tuple[float, str]:
    if device not in sess_cache:
        link = open_link(device)
        sess = Session(link.port, timeout=30.0, window_limit=255)
        sess.hello()
        sess_cache[device] = (link, sess)
    _, sess = sess_cache[device]
    scene = parse_scene(spec)
    sess.load_scene(scene)
    best = None
    for _ in range(repeats):
        res = sess.render(scene)
        best = res.render_ticks if best is None else min(best, res.render_ticks)
    return best / (scene.width * scene.height), res.tick_unit


def run(device: str, variant_prefix: str | None, repeats: int, sphere_counts, progress=print):
    rows, cache = [], {}
    try:
        def add(what, dev, spec):
            tpp, unit = measure(dev, spec, repeats, cache)
            rows.append(Row(what, dev, tpp, unit))
            progress(f"  {what:45} {dev:22} {tpp:12.1f} {unit}")

        for name, fx in LEVELS:
            add(f"effects: {name}", device, effect_scene(fx))
        add("highlights on, every ks = 0", device, effect_scene(LEVELS[3][1], ks_zero=True))
        if variant_prefix:
            for name, fx, variant in (("flat", [], "flat"), ("diffuse", ["diffuse"], "noshadows"),
                                      ("shadows", ["diffuse", "shadows"], "nohighlights")):
                add(f"effects: {name}, build without the rest", f"{variant_prefix}{variant}",
                    effect_scene(fx))
        for n in sphere_counts:
            add(f"{n} small spheres, all effects", device, small_spheres(n))
    finally:
        for link, _ in cache.values():
            link.close()
    return rows


def verdicts(rows) -> list[tuple[str, str, bool]]:
    """The effects issue's targets, computed from the rows: (target, measured, met)."""
    by = {r.what: r.ticks_per_pixel for r in rows}
    out = []
    levels = [by.get(f"effects: {n}") for n, _ in LEVELS]
    if None not in levels:
        rising = all(a < b for a, b in zip(levels, levels[1:]))
        out.append(("ticks per pixel rise strictly flat < diffuse < shadows < highlights",
                    " < ".join(f"{v:.1f}" for v in levels), rising))
    ks0, off = by.get("highlights on, every ks = 0"), by.get("effects: shadows")
    if ks0 and off:
        d = 100 * (ks0 - off) / off
        out.append(("every ks = 0 costs within 3% of highlights off", f"{d:+.1f}%", abs(d) <= 3))
    full, small = by.get("effects: flat"), by.get("effects: flat, build without the rest")
    if full and small:
        d = 100 * (full - small) / small
        out.append(("flat scene on a full build within 5% of a flat-only build", f"{d:+.1f}%",
                    abs(d) <= 5))
    n8, n256 = by.get("8 small spheres, all effects"), by.get("256 small spheres, all effects")
    if n8 and n256:
        out.append(("256 small spheres cost at most 4x the ticks per pixel of 8",
                    f"{n256 / n8:.2f}x", n256 / n8 <= 4))
    return out


def markdown(rows, command: str) -> str:
    out = ["# Performance: what each piece of work costs", "",
           f"Generated by `{command}`; do not edit by hand.", "",
           "Ticks are the device's own count of the time spent computing rows (DONE's "
           "render ticks), divided by the pixels of the frame. Scenes: a 160x120 frame of "
           "four spheres under one light at each effect level (`fixray.perf.BASE`), and "
           "320x240 frames of N small spheres with every effect (`fixray.perf.small_spheres`).",
           "", "| measurement | device | ticks per pixel | tick unit |", "|---|---|---:|---|"]
    for r in rows:
        out.append(f"| {r.what} | `{r.device}` | {r.ticks_per_pixel:.1f} | {r.unit} |")
    out += ["", "Targets, from the rows above:", "", "| target | measured | met |", "|---|---|---|"]
    for target, measured, met in verdicts(rows):
        out.append(f"| {target} | {measured} | {'yes' if met else '**no**'} |")
    out.append("")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m fixray.perf", description=__doc__.split("\n")[0])
    p.add_argument("--device", default="sim")
    p.add_argument("--variants", default=None,
                   help="device name prefix for feature-reduced builds, e.g. 'sim:'")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--spheres", default="8,32,128,256")
    p.add_argument("-o", "--output")
    args = p.parse_args(argv)
    counts = [int(x) for x in args.spheres.split(",") if x]
    rows = run(args.device, args.variants, args.repeats, counts,
               progress=lambda s: print(s, file=sys.stderr))
    text = markdown(rows, "python -m fixray.perf " + " ".join(argv if argv is not None else sys.argv[1:]))
    if args.output:
        with open(args.output, "w") as f:
            f.write(text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
