"""`fixray render SCENE --device A --device B ...`: one frame dealt across several devices
(fixray.multi). One progress bar for the frame; the summary gives each device's rows and
lines/s, and says which device was dropped and why; --stats-json gets one block per device.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from . import outputs
from . import protocol as P
from .errors import FixrayError
from .multi import render_many


def render_many_cmd(args, scene, out: Path, devices: list[str]) -> int:
    from . import reference
    from .cli import EXIT_OK, EXIT_USAGE, _progress, _save_partial, _write_image
    from .compare import format_metrics, heatmap, metrics

    bar = _progress(scene.height, f"{scene.name} on {len(devices)} devices")
    try:
        res = render_many(scene, devices, timeout=args.timeout, retries=args.retries,
                          baud=args.baud, progress=bar.update,
                          pixel_format={v: k for k, v in P.PIXEL_FORMATS.items()}[args.format],
                          compress={v: k for k, v in P.COMPRESSIONS.items()}[args.compress])
    except FixrayError as exc:
        exc.args = (f"{exc}{_save_partial(exc, out)}",)
        _stats(args, scene, out, getattr(exc, "result", None), str(exc))
        raise
    except KeyboardInterrupt as exc:
        exc.note = _save_partial(exc, out)
        raise
    finally:
        bar.close()
    _write_image(res.image, out)
    print(f"{out}: {scene.width}x{scene.height} from {len(devices)} devices "
          f"({res.shares[0].profile}) in {res.wall_s:.2f} s, {res.link_bytes} link bytes, "
          f"{scene.height / max(res.wall_s, 1e-9):.0f} lines/s")
    for s in res.shares:
        state = f"dropped: {s.dropped}" if s.dropped else f"{s.retransmits} retransmits"
        print(f"  {s.device} ({s.board}): {s.rows} rows, {s.lines_per_s:.0f} lines/s, "
              f"{s.link_bytes} link bytes, device {s.device_ticks} {s.tick_unit}, {state}")
    rc = EXIT_OK
    accuracy = None
    if args.check or args.diff or args.min_psnr is not None:
        ref = reference.render(scene)
        accuracy = metrics(res.image, ref)
        print(f"accuracy vs float64 reference: {format_metrics(accuracy)}")
        if args.diff:
            _write_image(heatmap(res.image, ref), Path(args.diff))
        if args.min_psnr is not None and accuracy["psnr_db"] < args.min_psnr:
            print(f"fixray: PSNR {accuracy['psnr_db']:.2f} dB is below --min-psnr "
                  f"{args.min_psnr}", file=sys.stderr)
            rc = EXIT_USAGE
    _stats(args, scene, out, res, None, accuracy)
    return rc


def _stats(args, scene, out, res, error, accuracy=None) -> None:
    if not args.stats_json:
        return
    from . import __version__

    stats = {
        "version": __version__, "scene": scene.name, "output": str(out),
        "width": scene.width, "height": scene.height, "devices": args.device,
        "ok": error is None, "error": error,
        "wall_s": res.wall_s if res else None,
        "link_bytes": res.link_bytes if res else None,
        "per_device": [s.as_dict() for s in res.shares] if res else [],
        "accuracy": accuracy,
        "format": args.format, "compress": args.compress, "baud": args.baud,
    }
    if accuracy:   # JSON has no infinity: an exact image's PSNR is written as "inf"
        stats["accuracy"] = {k: (v if not isinstance(v, float) or math.isfinite(v) else str(v))
                             for k, v in accuracy.items()}
    outputs.write_text(args.stats_json, json.dumps(stats, indent=2) + "\n")
