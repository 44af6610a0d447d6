#!/usr/bin/env python3
"""Measures what the tests' floors and ceilings are held to and writes tests/measured.json
(`make floors`); tests/measured.py reads it. Sections (all by default, or --only NAME):

    pinned_psnr_db   each profile's PSNR on each pinned scene (tests/pinned.py), null if refused
    profile_psnr_db  each profile's PSNR per bundled scene and pooled (tests/test_profiles.py)
    uno              uno4 under simavr (UNO_PROFILE): render cycles, PSNR, flash, the frame's
                     cycles on the --wire link (tests/test_uno.py)
    link_bytes       link bytes of `fixray render demo` on sim (tests/test_end_to_end.py)
    microbit_render_ticks  fx64's render ticks on qemu-microbit per suite scene
                     (fixray.bench.run.SCENES_FULL; tests/test_boards.py)

Run it after a change that moves a figure on purpose; the diff shows by how much.
"""

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tools"))

import measured  # noqa: E402  (tests/measured.py: the file's path and PSNR cap)
import numpy as np  # noqa: E402
from fixray import reference  # noqa: E402
from fixray.errors import SceneError  # noqa: E402
from fixray.api import open_device  # noqa: E402
from fixray.scene import bundled_scenes, load_scene, parse_scene  # noqa: E402

PROFILES = ["fx64", "f32", "fx32-8", "fx32-10", "fx32-12", "fx32-14"]


def _renders(profile, scenes):
    """{name: PSNR or None (refused)} and the pooled PSNR of one profile's sim build."""
    out, sq, n = {}, 0.0, 0
    with open_device("sim" if profile == "fx64" else f"sim:{profile}", timeout=30.0) as dev:
        assert dev.hello.profile == profile
        for name, scene in scenes:
            try:
                img = dev.render(scene).image
            except SceneError:
                out[name] = None
                continue
            ref = reference.render(scene)
            out[name] = round(measured.psnr_db(img, ref), 2)
            d = img.astype(float) - ref
            sq, n = sq + float((d ** 2).sum()), n + d.size
    pooled = measured.EXACT_DB if sq == 0 else min(measured.EXACT_DB, 10 * np.log10(255 ** 2 * n / sq))
    return out, round(float(pooled), 2)


def pinned_psnr_db(old):
    import pinned
    scenes = [(n, parse_scene(f(), n)) for n, f in sorted(pinned.SCENES.items())]
    return {p: _renders(p, scenes)[0] for p in PROFILES}


def profile_psnr_db(old):
    scenes = [(n, load_scene(n)) for n in bundled_scenes()]
    out = {}
    for p in PROFILES:
        per, pooled = _renders(p, scenes)
        out[p] = {"scenes": per, "pooled": pooled}
    return out


def uno(old):
    """Per Uno profile (UNO_PROFILE, default fx32-12) and fx64 (measured beside it): the
    others measured before stay."""
    import uno_report
    out = dict(old or {})
    for m in (uno_report.measure(), uno_report.measure_fx64()):
        if m is None:
            continue
        out[m.profile] = {"render_cycles": m.render_ticks, "psnr_db": round(min(m.psnr_db, measured.EXACT_DB), 2),
                          "flash_bytes": m.flash, "ram_bytes": m.used}
        if m.wire is not None:
            out[m.profile]["wire_cycles"] = m.wire.total
    return out


def link_bytes(old):
    """Bytes both ways for `fixray render demo` on sim with the defaults (RLE, RGB888), as
    tests/test_end_to_end.py's CLI test renders it: deterministic on a clean link."""
    import tempfile
    from fixray.cli import main as cli
    with tempfile.TemporaryDirectory() as d:
        stats = Path(d) / "s.json"
        assert cli(["render", "demo", "-o", str(Path(d) / "x.png"), "--device", "sim",
                    "--stats-json", str(stats)]) == 0
        return {"demo_sim_rle": json.loads(stats.read_text())["link_bytes"]}


def microbit_render_ticks(old):
    """fx64's render ticks per suite scene on qemu-microbit: -icount shift=0 makes them a
    count of instructions (62.5 a tick), the same on every boot."""
    from fixray.bench.run import SCENES_FULL
    with open_device("qemu-microbit", timeout=120.0) as dev:
        assert dev.hello.profile == "fx64"
        return {n: dev.render(load_scene(n)).stats.device_ticks for n in SCENES_FULL}


SECTIONS = {"pinned_psnr_db": pinned_psnr_db, "profile_psnr_db": profile_psnr_db, "uno": uno,
            "link_bytes": link_bytes, "microbit_render_ticks": microbit_render_ticks}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", choices=sorted(SECTIONS))
    args = ap.parse_args(argv)
    data = json.loads(measured.PATH.read_text()) if measured.PATH.exists() else {}
    for name in args.only or SECTIONS:
        print(f"measuring {name} ...", flush=True)
        data[name] = SECTIONS[name](data.get(name))
    data["_generated_by"] = "make floors (tools/floors.py)"
    measured.PATH.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    print(f"wrote {measured.PATH.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
