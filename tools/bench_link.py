#!/usr/bin/env python3
"""Link-bound benchmark: renders the demo on the simulated device paced to a UART at
--baud (8N1: 10 bit times per byte) and writes wall time against link time.

    link_s         = device->host bytes of the render phase x 10 / baud
    wall_over_link = render wall time / link_s        (target: <= 1.1)

Also records link bytes per format/compression against raw RGB888 (target: >= 3x fewer).
Writes JSON to --out; asserts nothing (timings on shared machines are noisy).
"""

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from fixray.api import open_device  # noqa: E402
from fixray.scene import load_scene  # noqa: E402

CONFIGS = [("rgb888", "none"), ("rgb888", "rle"), ("rgb565", "none"), ("rgb565", "rle")]


def run(scene, baud, fmt, comp):
    with open_device("sim", baud=baud, timeout=5.0, format=fmt, compress=comp) as dev:
        dev.session.load_scene(scene)   # the upload's bytes are not the render's
        out0 = dev.session.stats.link_bytes
        res = dev.render(scene).stats
    row = {"format": fmt, "compress": comp, "link_bytes": res.link_bytes - out0,
           "render_bytes_in": res.render_bytes_in, "wall_s": res.wall_s}
    if baud:
        row["link_s"] = res.render_bytes_in * 10 / baud
        row["wall_over_link"] = res.wall_s / row["link_s"]
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baud", type=int, default=460800)
    ap.add_argument("--scene", default="demo")
    ap.add_argument("--out", default=str(ROOT / "out" / "bench" / "link.json"))
    args = ap.parse_args()
    scene = load_scene(args.scene)
    rows = [run(scene, args.baud, f, c) for f, c in CONFIGS]
    raw = next(r for r in rows if (r["format"], r["compress"]) == ("rgb888", "none"))
    for r in rows:
        r["x_fewer_than_raw_rgb888"] = raw["link_bytes"] / r["link_bytes"]
    result = {"scene": args.scene, "baud": args.baud, "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
              "runs": rows}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    for r in rows:
        print(f"{r['format']}+{r['compress']:4}: {r['link_bytes']:7d} link bytes "
              f"({r['x_fewer_than_raw_rgb888']:.2f}x fewer than raw rgb888), "
              f"wall {r['wall_s']:.3f} s, link {r.get('link_s', 0):.3f} s, "
              f"wall/link {r.get('wall_over_link', float('nan')):.3f}")
    print(f"-> {args.out}")


if __name__ == "__main__":
    main()
