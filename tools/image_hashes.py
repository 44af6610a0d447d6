"""Records, or checks, the SHA-256 of every image the devices render: every bundled scene,
every hard case (fixray.hardcases on its suite seeds) and a set of seeded random scenes, on
every number profile of the simulated device and on the boards.

A refactoring of firmware/ that must not change a pixel is checked against the file this
writes from the code before it (tests/image_hashes.json; tests/test_image_hashes.py):

    python tools/image_hashes.py record [--devices sim,sim:fx32-8,...]   rewrite the file
    python tools/image_hashes.py check  [--devices ...] [--scenes ...]    exit 1 on a change

Each scene is cut to the device's announced limits and features first (fit), so a small or
feature-reduced build renders all of them. A scene the device still refuses is recorded as `refused: FIELD` (the field the host names), so a
refusal that comes or goes is a change too. Exit status: 0 same, 1 differ, 2 bad input,
3 device/link failure.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from fixray import hardcases  # noqa: E402
from fixray.errors import DeviceError, FixrayError, SceneError  # noqa: E402
from fixray.api import open_device  # noqa: E402
from fixray.scene import bundled_scenes, load_scene, parse_scene  # noqa: E402

HASHES = ROOT / "tests" / "image_hashes.json"
SIM_DEVICES = ("sim", "sim:fx32-8", "sim:fx32-10", "sim:fx32-12", "sim:fx32-14", "sim:f32",
               "sim:f32-softsqrt", "sim:nocull", "sim:flat", "sim:noshadows",
               "sim:nohighlights", "sim:onelight", "sim:uno")
BOARD_DEVICES = ("qemu-microbit", "qemu-microbit:fx32-8", "qemu-microbit:f32",
                 "qemu-mps2-an385", "qemu-mps2-an386", "qemu-mps2-an386:f32", "simavr-uno")
RANDOM_SEEDS = range(1, 13)


def random_scene(seed: int) -> dict:
    """A small scene with every effect at random: 1-3 lights, 1-6 spheres that overlap,
    touch the plane or float, shiny or not, and an effects list that may drop some."""
    rnd = random.Random(seed)
    w, h = rnd.randrange(24, 64), rnd.randrange(16, 48)
    effects = ["diffuse"] + [e for e in ("shadows", "highlights") if rnd.random() < 0.8]
    spheres = []
    for _ in range(rnd.randrange(1, 7)):
        r = rnd.uniform(1, 20)
        spheres.append({"center": [rnd.uniform(-10, w + 10), rnd.uniform(-10, h + 10),
                                   rnd.choice([r, rnd.uniform(-r, 3 * r)])],
                        "radius": r, "color": [rnd.randrange(256) for _ in range(3)],
                        "ks": rnd.choice([0, 0.3, 1.0]), "n": rnd.choice([1, 8, 60, 500])})
    lights = [{"position": [rnd.uniform(-300, 300), rnd.uniform(-300, 300),
                            rnd.uniform(30, 900)]} for _ in range(rnd.randrange(1, 4))]
    return {"width": w, "height": h, "viewer": [w / 2 + rnd.uniform(-8, 8), h / 2,
                                                rnd.uniform(60, 600)],
            "background": [rnd.randrange(256) for _ in range(3)], "lights": lights,
            "effects": effects, "shadow": {"background": rnd.uniform(0, 1),
                                           "sphere_diffuse": rnd.uniform(0, 1)},
            "spheres": spheres}


def scenes() -> dict:
    """name -> parsed scene, in a fixed order."""
    out = {f"bundled/{n}": load_scene(n) for n in bundled_scenes()}
    for kind in sorted(hardcases.KINDS):
        for seed in hardcases.SUITE_SEEDS:
            out[f"hard/{kind}-{seed}"] = parse_scene(hardcases.KINDS[kind](seed), f"{kind}-{seed}")
    for seed in RANDOM_SEEDS:
        out[f"random/{seed}"] = parse_scene(random_scene(seed), f"random-{seed}")
    return out


def fit(scene, hello):
    """The scene cut to what the device has (HELLO's limits and features): its first
    lights and spheres, its left columns, the effects it has, so that a feature-reduced
    or small build is checked on every scene rather than refusing most of them."""
    names = set(hello.feature_names)
    lights = scene.lights[:hello.max_lights if "multilight" in names else 1]
    return dataclasses.replace(scene, width=min(scene.width, hello.max_width), lights=lights,
                               spheres=scene.spheres[:hello.max_spheres],
                               effects=tuple(e for e in scene.effects if e in names))


def image_hash(img) -> str:
    return hashlib.sha256(img.tobytes()).hexdigest()[:32]


def render_all(device: str, wanted: dict, progress=None) -> dict:
    """scene name -> hash (or `refused: FIELD`) on `device`."""
    out = {}
    with open_device(device, timeout=120.0, window=255) as dev:
        for name, scene in wanted.items():
            scene = fit(scene, dev.hello)
            try:
                img = dev.render(scene).image
            except SceneError as exc:
                out[name] = f"refused: {exc.field}"
                continue
            except DeviceError as exc:
                out[name] = f"device refused: {exc.what} ({exc.code})"
                continue
            out[name] = image_hash(img)
            if progress:
                progress(device, name)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mode", choices=("record", "check"))
    ap.add_argument("--devices", help="comma-separated (default: every sim profile and board)")
    ap.add_argument("--scenes", help="comma-separated name prefixes, e.g. bundled/,hard/tangent")
    ap.add_argument("--file", type=Path, default=HASHES)
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args(argv)
    devices = args.devices.split(",") if args.devices else list(SIM_DEVICES + BOARD_DEVICES)
    all_scenes = scenes()
    wanted = all_scenes
    if args.scenes:
        prefixes = tuple(args.scenes.split(","))
        wanted = {k: v for k, v in all_scenes.items() if k.startswith(prefixes)}
        if not wanted:
            print(f"image_hashes: no scene matches --scenes {args.scenes!r}", file=sys.stderr)
            return 2
    recorded = {}
    if args.mode == "check" or args.file.exists():
        try:
            recorded = json.loads(args.file.read_text())["devices"]
        except (OSError, ValueError, KeyError) as exc:
            print(f"image_hashes: {args.file}: {exc}", file=sys.stderr)
            return 2
    progress = (lambda d, n: print(f"{d} {n}", file=sys.stderr)) if args.verbose else None
    changed = []
    for dev in devices:
        try:
            got = render_all(dev, wanted, progress)
        except FixrayError as exc:
            print(f"image_hashes: {dev}: {exc}", file=sys.stderr)
            return 3
        if args.mode == "record":
            recorded.setdefault(dev, {}).update(got)
            continue
        want = recorded.get(dev)
        if want is None:
            print(f"image_hashes: {dev} has no recorded hashes in {args.file}", file=sys.stderr)
            return 2
        for name, h in got.items():
            if want.get(name) != h:
                changed.append(f"{dev} {name}: recorded {want.get(name)}, now {h}")
        print(f"{dev}: {len(got)} images checked", file=sys.stderr)
    if args.mode == "record":
        args.file.write_text(json.dumps({
            "about": "SHA-256 (first 128 bits) of each image's RGB bytes, per device; "
                     "written by `python tools/image_hashes.py record`, checked by "
                     "tests/test_image_hashes.py",
            "devices": recorded}, indent=1, sort_keys=True) + "\n")
        return 0
    for line in changed:
        print(line)
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
