"""`fixray render SCENE --device A --device B ...`: one frame dealt across several devices
(fixray.multi, through fixray.render with a list). One progress bar for the frame; the
summary gives each device's rows and lines/s and says which device was dropped and why;
--stats-json gets one block per device under `per_device`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from . import api, outputs
from .errors import FixrayError


def render_shared(args, scene, out: Path, spec, check: bool, report: dict, say) -> int:
    """cli._render's counterpart for several devices: the same report, summary and exits."""
    from .cli import EXIT_OK, EXIT_USAGE, _rendering
    from .compare import format_metrics

    try:
        with _rendering(scene, f"{scene.name} on {len(args.device)} devices", out) as bar:
            res = api.render(scene, args.device, check=check, progress=bar.update,
                             timeout=args.timeout, retries=args.retries, baud=args.baud,
                             format=args.format, compress=args.compress)
    except FixrayError as exc:
        got = getattr(exc, "result", None)
        if got is not None:   # every device failed: what each did goes in the stats
            report["per_device"] = [s.as_dict() for s in got.shares]
        raise
    res.save(out)
    print(f"{out}: {scene.width}x{scene.height} from {len(res.shares)} devices "
          f"({res.shares[0].profile or '?'}) in {res.wall_s:.2f} s, {res.link_bytes} link bytes, "
          f"{scene.height / max(res.wall_s, 1e-9):.0f} lines/s", file=say)
    for s in res.shares:
        state = f"dropped: {s.dropped}" if s.dropped else f"{s.retransmits} retransmits"
        print(f"  {s.device} ({s.board or '?'}): {s.rows} rows, {s.lines_per_s:.0f} lines/s, "
              f"{s.link_bytes} link bytes, device {s.device_ticks} {s.tick_unit}, {state}",
              file=say)
    rc = EXIT_OK
    if check:
        print(f"accuracy vs float64 reference: {format_metrics(res.accuracy)}", file=say)
        if args.diff:
            outputs.write_image(Path(args.diff), res.error_map())
        if args.min_psnr is not None and res.accuracy["psnr_db"] < args.min_psnr:
            print(f"fixray: PSNR {res.accuracy['psnr_db']:.2f} dB is below --min-psnr "
                  f"{args.min_psnr}", file=sys.stderr)
            rc = EXIT_USAGE
    if args.stats_json:
        live = [s for s in res.shares if not s.dropped]
        report.update(profile=live[0].profile, width=scene.width, height=scene.height,
                      wall_s=res.wall_s, link_bytes=res.link_bytes,
                      per_device=[s.as_dict() for s in res.shares],
                      format=args.format, compress=args.compress, baud=args.baud,
                      accuracy=api.json_safe(res.accuracy) if check else None,
                      exit_status=rc, error=None)
        outputs.write_text(args.stats_json, json.dumps(report, indent=2) + "\n")
    return rc
