"""One scene on every number profile, through fixray's Python API: each profile's image
and its error map against the float64 reference, side by side, saved as one PNG.

    python examples/profiles_side_by_side.py OUT.png [--scene demo]

Each profile runs on its own host build of the firmware (`sim`, `sim:fx32-12`, ...); a
profile that cannot hold the scene refuses it, and the figure says why. Needs matplotlib.
"""

from __future__ import annotations

import argparse
import sys

import fixray
from fixray.profiles import PROFILES, sim_device   # every profile, and its host build


def render_all(scene) -> dict:
    """profile -> its Result (check=True: with the reference and the figures), or the
    SceneError it refused the scene with."""
    out = {}
    for profile in PROFILES:
        try:
            out[profile] = fixray.render(scene, device=sim_device(profile), check=True)
        except fixray.SceneError as exc:
            out[profile] = exc
    return out


def figure(scene, results: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")   # no display needed
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(results), figsize=(2.6 * len(results), 4.6),
                             squeeze=False)
    for col, (profile, res) in enumerate(results.items()):
        top, bottom = axes[0][col], axes[1][col]
        for ax in (top, bottom):
            ax.set_xticks([])
            ax.set_yticks([])
        if isinstance(res, fixray.SceneError):
            top.set_title(f"{profile}: refused", fontsize=9)
            bottom.text(0.5, 0.5, str(res), wrap=True, ha="center", va="center", fontsize=7)
            continue
        psnr = res.accuracy["psnr_db"]
        top.imshow(res.image)
        top.set_title(f"{profile}: {psnr:.1f} dB" if psnr != float("inf")
                      else f"{profile}: exact", fontsize=9)
        bottom.imshow(res.error_map())
        bottom.set_xlabel(f"max error {res.accuracy['max_err']}, "
                          f"{res.stats.ticks_per_pixel:.0f} {res.stats.tick_unit}/px",
                          fontsize=7)
    fig.suptitle(f"{scene.name} on every profile: image (top), error vs float64 "
                 f"(bottom: black exact, blue 1, green 2, yellow 3-7, red 8+)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("output", help="the PNG to write")
    p.add_argument("--scene", default="demo", help="scene file or bundled name (default demo)")
    args = p.parse_args(argv)
    try:
        scene = fixray.load_scene(args.scene)
        results = render_all(scene)
    except fixray.FixrayError as exc:
        print(f"profiles_side_by_side: {exc}", file=sys.stderr)
        return exc.exit_code
    for profile, res in results.items():
        if isinstance(res, fixray.SceneError):
            print(f"{profile}: refused: {res}")
        else:
            print(f"{profile}: PSNR {res.accuracy['psnr_db']:.2f} dB, max error "
                  f"{res.accuracy['max_err']}, {res.stats.device_ticks} {res.stats.tick_unit}")
    figure(scene, results, args.output)
    print(f"{args.output}: {len(results)} profiles side by side")
    return 0


if __name__ == "__main__":
    sys.exit(main())
