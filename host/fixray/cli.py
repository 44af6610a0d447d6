"""The fixray command line. `main(argv)` is what tests call; exit codes are fixed:

    0  success
    1  usage error or a failed comparison threshold
    2  bad input: an invalid scene, a scene the device cannot hold, an unreadable image
    2  ... or an output path that cannot be written (checked before the render)
    3  the device or link failed: no reply, retries exhausted, device refused a request,
       a device that talks without progress, a malformed message
  130  interrupted (Ctrl-C); 143 terminated (SIGTERM): both save the lines received
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
from pathlib import Path

from . import __version__
from . import outputs
from .devices.registry import device_help
from .errors import FixrayError, UsageError

EXIT_OK, EXIT_USAGE, EXIT_INPUT, EXIT_DEVICE = 0, 1, 2, 3

DEVICE_HELP = device_help()   # generated from the device registry (devices/registry.py)


def _progress(total: int, desc: str):
    """A tqdm bar on a terminal; silent when stderr is a pipe or a log."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="line", leave=False,
                disable=not sys.stderr.isatty(), file=sys.stderr)


def _write_image(arr, path) -> None:
    outputs.write_png(path, arr)


def _save_partial(exc: BaseException, out: Path) -> str:
    """Writes the lines a failed or interrupted render received to OUT.partial.png
    (missing lines magenta); returns what to add to its one line of message."""
    partial = getattr(exc, "partial", None)
    if partial is None:
        return ""
    img, have = partial
    if not have.any():
        return f"; no lines received, {out} not written"
    img = img.copy()
    img[~have] = (255, 0, 255)
    where = outputs.partial_path(out)
    try:
        _write_image(img, where)
    except outputs.OutputError as err:
        return f"; {int(have.sum())}/{len(have)} lines received but not saved ({err}), " \
               f"{out} not written"
    return (f"; {int(have.sum())}/{len(have)} lines saved to {where} (missing lines "
            f"magenta), {out} not written")


def cmd_render(args) -> int:
    from . import reference
    from .compare import format_metrics, heatmap, metrics
    from .devices import open_link
    from .scene import load_scene
    from .session import MAX_WINDOW, Session

    from . import protocol as P
    from .devices.inject import FaultSpec, FaultyPort

    scene = load_scene(args.scene)
    out = Path(args.output or f"{scene.name}.png")
    spec = FaultSpec.parse(args.inject) if args.inject else None
    # every output is checked before the device is asked for anything
    outputs.check(out)
    for path in filter(None, (outputs.partial_path(out), args.stats_json, args.diff)):
        outputs.check(path)
    devices = args.device or ["sim"]
    if len(devices) > 1:
        from .multi_cli import render_many_cmd

        if spec:
            raise UsageError("--inject works on one device only")
        return render_many_cmd(args, scene, out, devices)
    args.device = devices[0]
    with open_link(args.device, baudrate=args.baud) as link:
        port = link.port
        if spec:
            port = FaultyPort(port, spec, link.reset, lines=scene.height)
        sess = Session(port, timeout=args.timeout, retries=args.retries,
                       pixel_format={v: k for k, v in P.PIXEL_FORMATS.items()}[args.format],
                       compress={v: k for k, v in P.COMPRESSIONS.items()}[args.compress],
                       baud=args.baud, window_limit=255 if link.exact_window else MAX_WINDOW)
        hello = sess.hello()
        sess.load_scene(scene)
        bar = _progress(scene.height, f"{scene.name} on {args.device}")
        try:
            res = sess.render(scene, progress=bar.update)
            tick_note = link.note
        except FixrayError as exc:
            exc.args = (f"{exc}{_save_partial(exc, out)}",)
            raise
        except KeyboardInterrupt as exc:
            exc.note = _save_partial(exc, out)
            raise
        finally:
            bar.close()
    _write_image(res.image, out)
    pixels = scene.width * scene.height
    tpp = res.render_ticks / pixels
    print(f"{out}: {scene.width}x{scene.height} from {args.device} ({hello.profile} on "
          f"{hello.board}) in {res.wall_s:.2f} s, {res.stats.link_bytes} link bytes, "
          f"{scene.height / max(res.wall_s, 1e-9):.0f} lines/s, device {res.render_ticks} "
          f"{res.tick_unit} ({tpp:.1f} per pixel), {res.stats.retransmits} retransmits")
    if tick_note:
        print(f"device ticks are {tick_note}")
    rc = EXIT_OK
    if args.check or args.diff:
        ref = reference.render(scene)
        m = metrics(res.image, ref)
        print(f"accuracy vs float64 reference: {format_metrics(m)}")
        if args.diff:
            _write_image(heatmap(res.image, ref), Path(args.diff))
        if args.min_psnr is not None and m["psnr_db"] < args.min_psnr:
            print(f"fixray: PSNR {m['psnr_db']:.2f} dB is below --min-psnr {args.min_psnr}",
                  file=sys.stderr)
            rc = EXIT_USAGE
    if args.stats_json:
        stats = {
            "device": args.device, "profile": hello.profile, "board": hello.board,
            "width": scene.width, "height": scene.height, "lines": scene.height,
            "link_bytes": res.stats.link_bytes, "retransmits": res.stats.retransmits,
            "crc_errors": res.stats.crc_errors, "timeouts": res.stats.timeouts,
            "device_ticks": res.render_ticks, "tick_unit": res.tick_unit,
            "ticks_per_pixel": tpp, "wall_s": res.wall_s,
            "format": args.format, "compress": args.compress, "baud": args.baud,
            "resyncs": res.stats.resyncs, "resets": res.stats.resets,
            "render_bytes_in": res.render_bytes_in, "link": res.stats.as_dict(),
            "injected": vars(port.counts) if spec else None,
        }
        if tick_note:
            stats["tick_note"] = tick_note
        if args.baud:  # what a UART at this rate needs for the render's bytes (8N1)
            stats["link_s"] = res.render_bytes_in * 10 / args.baud
            stats["wall_over_link"] = res.wall_s / stats["link_s"]
        outputs.write_text(args.stats_json, json.dumps(stats, indent=2) + "\n")
    return rc


def cmd_reference(args) -> int:
    from . import reference
    from .scene import load_scene

    scene = load_scene(args.scene)
    out = Path(args.output or f"{scene.name}.ref.png")
    outputs.check(out)
    bar = _progress(scene.height, f"reference {scene.name}")
    try:
        img = reference.render(scene, progress=bar.update)
    finally:
        bar.close()
    _write_image(img, out)
    print(f"{out}: {scene.width}x{scene.height} float64 reference")
    return EXIT_OK


def cmd_compare(args) -> int:
    from .compare import format_metrics, heatmap, load_rgb, metrics

    try:
        img, ref = load_rgb(args.image), load_rgb(args.reference)
    except OSError as exc:
        print(f"fixray: cannot read image: {exc}", file=sys.stderr)
        return EXIT_INPUT
    try:
        m = metrics(img, ref)
    except ValueError as exc:
        print(f"fixray: {exc}", file=sys.stderr)
        return EXIT_INPUT
    if args.diff:
        _write_image(heatmap(img, ref), args.diff)
    if args.json:
        print(json.dumps({k: (None if isinstance(v, float) and math.isinf(v) else v)
                          for k, v in m.items()}))
    else:
        print(format_metrics(m))
    return EXIT_OK


def cmd_info(args) -> int:
    from .devices import open_link
    from .session import Session

    with open_link(args.device, baudrate=args.baud) as link:
        info = Session(link.port, timeout=args.timeout, retries=args.retries,
                       baud=args.baud).hello()
    d = info.as_dict()
    if args.json:
        print(json.dumps(d, indent=2))
    else:
        for k, v in d.items():
            if isinstance(v, dict):
                v = ", ".join(f"{a}={b}" for a, b in v.items())
            elif isinstance(v, list):
                v = ", ".join(v) or "-"
            print(f"{k:14} {v}")
    return EXIT_OK


def cmd_ports(args) -> int:
    from serial.tools import list_ports

    from .devices.usb.listing import usb_rows

    rows = []
    for p in sorted(list_ports.comports(), key=lambda p: p.device):
        rows.append({"kind": "serial", "device": p.device, "description": p.description,
                     "vid_pid": f"{p.vid:04x}:{p.pid:04x}" if p.vid is not None else None,
                     "serial_number": p.serial_number})
    usb, why_not = usb_rows()
    rows += usb
    if why_not:  # once, on stderr, so --json output stays parseable
        print(f"fixray: USB devices not listed: {why_not}", file=sys.stderr)
    if args.json:
        print(json.dumps(rows, indent=2))
    elif not rows:
        print("no serial ports or USB devices found (the simulated device needs none: "
              "--device sim)")
    else:
        for r in rows:
            kind = f" ({r['interface']})" if r["kind"] == "usb" else ""
            print(f"{r['device']:20} {r['vid_pid'] or '-':10} {r['serial_number'] or '-':16} "
                  f"{r['description']}{kind}")
    return EXIT_OK


def cmd_scenes(args) -> int:
    from .scene import bundled_scenes, load_scene

    for name in bundled_scenes():
        s = load_scene(name)
        print(f"{name:16} {s.width}x{s.height}, {len(s.spheres)} spheres, "
              f"{len(s.lights)} light(s), effects: {', '.join(s.effects) or 'flat'}")
    return EXIT_OK


class _Parser(argparse.ArgumentParser):
    """argparse with its error as one line (status 1 in main), not usage plus error."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {message} (see --help)\n")


def _ranged(kind, lo, hi, what):
    """An argparse type: a finite `kind` in lo..hi, else one line naming the option."""
    def parse(text):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text[:40]!r} is not {what}") from None
        if not (math.isfinite(v) and lo <= v <= hi):
            raise argparse.ArgumentTypeError(f"{text[:40]} is not {what} in {lo}..{hi}")
        return v
    parse.__name__ = what
    return parse


TIMEOUT = _ranged(float, 0.001, 3600, "a number of seconds")
RETRIES = _ranged(int, 0, 100, "a whole number")
BAUD = _ranged(int, 50, 20_000_000, "a baud rate")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="fixray",
        description="Render sphere scenes on a fixed-point device over a serial link, "
                    "and check them against a float64 reference.",
        epilog="Exit status: 0 ok, 1 usage or threshold, 2 bad input or unwritable output, "
               "3 device or link failure, 130 Ctrl-C, 143 SIGTERM.")
    p.add_argument("--version", action="version", version=f"fixray {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    def device_opts(sp, many=False):
        if many:   # render: several devices share out the frame's rows (fixray.multi)
            sp.add_argument("--device", "-d", action="append", default=None,
                            help=DEVICE_HELP + "; repeat --device to deal the rows across "
                                 "several devices of one number profile")
        else:
            sp.add_argument("--device", "-d", default="sim", help=DEVICE_HELP)
        sp.add_argument("--timeout", type=TIMEOUT, default=3.0,
                        help="seconds of silence before a request is retried (default 3)")
        sp.add_argument("--retries", type=RETRIES, default=3,
                        help="retries per request before giving up with status 3 (default 3)")
        sp.add_argument("--baud", type=BAUD,
                        help="a serial port's baud rate (default 115200); for sim, paces "
                             "the device's output to a UART at this rate (default unpaced)")

    r = sub.add_parser("render", help="render a scene on a device",
                       description="Render SCENE (a .json path or a bundled name such as "
                                   "'demo') on a device and save the image.")
    r.add_argument("scene", help="scene file or bundled scene name (see 'fixray scenes')")
    r.add_argument("-o", "--output", help="output PNG (default: SCENE.png)")
    device_opts(r, many=True)
    r.add_argument("--check", action="store_true",
                   help="also render the float64 reference and print the accuracy")
    r.add_argument("--diff", metavar="DIFF.png", help="write an error heatmap (implies --check)")
    r.add_argument("--min-psnr", type=float, help="with --check: exit 1 below this PSNR")
    r.add_argument("--stats-json", metavar="PATH", help="write link and device statistics as JSON")
    r.add_argument("--format", choices=["rgb888", "rgb565"], default="rgb888",
                   help="pixel format on the link (default rgb888; rgb565 is lossy)")
    r.add_argument("--compress", choices=["none", "rle"], default="rle",
                   help="per-line compression on the link (default rle, lossless)")
    r.add_argument("--inject", metavar="SPEC",
                   help="inject faults: ber=P,drop=P,garbage=P,reset=F,seed=N "
                        "(bit errors, dropped and garbage bytes, one device reset)")
    r.set_defaults(fn=cmd_render)

    ref = sub.add_parser("reference", help="render a scene with the float64 reference")
    ref.add_argument("scene")
    ref.add_argument("-o", "--output", help="output PNG (default: SCENE.ref.png)")
    ref.set_defaults(fn=cmd_reference)

    c = sub.add_parser("compare", help="compare an image against a reference image")
    c.add_argument("image")
    c.add_argument("reference")
    c.add_argument("--json", action="store_true", help="print the figures as JSON")
    c.add_argument("--diff", metavar="DIFF.png", help="write an error heatmap")
    c.set_defaults(fn=cmd_compare)

    i = sub.add_parser("info", help="show what a device reports in HELLO")
    device_opts(i)
    i.add_argument("--json", action="store_true")
    i.set_defaults(fn=cmd_info)

    po = sub.add_parser("ports", help="list serial ports and fixray-capable USB devices")
    po.add_argument("--json", action="store_true")
    po.set_defaults(fn=cmd_ports)

    sc = sub.add_parser("scenes", help="list the bundled example scenes")
    sc.set_defaults(fn=cmd_scenes)

    from .bench.cli import add_parser as add_bench  # accuracy vs time (bench/)
    add_bench(sub)
    from .advise import add_parser as add_advise  # which profile for my scene (advise.py)
    add_advise(sub)
    from .doctor import add_parser as add_doctor  # which devices work here (doctor.py)
    add_doctor(sub)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help is 0, a usage error 2 -> ours is 1
        return EXIT_OK if exc.code == 0 else EXIT_USAGE
    if not getattr(args, "fn", None):
        parser.print_help()
        return EXIT_USAGE
    previous = _catch_sigterm()
    try:
        return args.fn(args)
    except FixrayError as exc:
        print(f"fixray: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"fixray: {'terminated' if signum == signal.SIGTERM else 'interrupted'}"
              f"{getattr(exc, 'note', '')}", file=sys.stderr)
        return 128 + signum
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is: the device is stopped, the lines received saved."""

    signum = signal.SIGTERM


def _on_sigterm(signum, frame):
    raise Terminated()


def _catch_sigterm():
    """Makes SIGTERM unwind like Ctrl-C (Python's default skips every cleanup); returns
    the handler to restore, or None off the main thread, where signals cannot be set."""
    try:
        return signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:
        return None
