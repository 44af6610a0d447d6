"""The fixray command line. `main(argv)` is what tests call; exit codes are fixed:

    0  success
    1  usage error or a failed comparison threshold
    2  bad input: an invalid scene, a scene the device cannot hold, an unreadable image
    2  ... or an output path that cannot be written (checked before the render)
    3  the device or link failed: no reply, retries exhausted, device refused a request,
       a device that talks without progress, a malformed message
  130  interrupted (Ctrl-C); 143 terminated (SIGTERM): both save the lines received
  141  stdout was closed by its reader (a pipe into head)
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
from contextlib import contextmanager
from pathlib import Path

from . import __version__
from . import outputs
from .devices.registry import device_help
from .errors import FixrayError, UsageError

EXIT_OK, EXIT_USAGE, EXIT_INPUT, EXIT_DEVICE = 0, 1, 2, 3

DEVICE_HELP = device_help()   # generated from the device registry (devices/registry.py)


OUTPUT_HELP = ("output image; the extension picks the format (.png, .ppm, .bmp, .tif; none "
               "is PNG), '-' writes PNG to stdout")


def _progress(total: int, desc: str):
    """A tqdm bar on a terminal; silent when stderr is a pipe or a log."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="line", leave=False,
                disable=not sys.stderr.isatty(), file=sys.stderr)


def _write_image(arr, path) -> None:
    outputs.write_image(path, arr)


def _save_partial(exc: BaseException, out: Path) -> str:
    """Writes the lines a failed or interrupted render received to OUT.partial.png
    (missing lines magenta); returns what to add to its one line of message."""
    partial = getattr(exc, "partial", None)
    if partial is None:
        return ""
    img, have = partial
    if not have.any():
        return f"; no lines received, {out} not written"
    if str(out) == outputs.STDOUT:
        return f"; {int(have.sum())}/{len(have)} lines received, nothing written to stdout"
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


@contextmanager
def _rendering(scene, desc: str, out: Path):
    """The frame's progress bar; a render that fails or is interrupted inside it saves the
    lines it received (OUT.partial.png) and says so in its one line."""
    bar = _progress(scene.height, desc)
    try:
        yield bar
    except FixrayError as exc:
        exc.args = (f"{exc}{_save_partial(exc, out)}",)
        raise
    except KeyboardInterrupt as exc:
        exc.note = _save_partial(exc, out)
        raise
    finally:
        bar.close()


def _check_outputs(args, out: Path) -> None:
    """Every output's format and path, before the device is asked for anything."""
    outputs.check_image(out)
    if str(out) != outputs.STDOUT:
        outputs.check(outputs.partial_path(out))
    if args.diff:
        outputs.check_image(args.diff)
    if args.stats_json:
        outputs.check(args.stats_json)


def _scene_facts(spec: str, scene) -> dict:
    """What --stats-json says of the scene: its name, its file and size when it has one."""
    path = Path(spec)
    on_disk = path.is_file()
    return {"name": scene.name, "path": str(path.resolve()) if on_disk else None,
            "bytes": path.stat().st_size if on_disk else None,
            "width": scene.width, "height": scene.height, "spheres": len(scene.spheres),
            "lights": len(scene.lights), "effects": list(scene.effects)}


def cmd_render(args) -> int:
    from . import api
    from .devices.inject import FaultSpec

    scene = api.as_scene(args.scene)
    out = Path(args.output or f"{scene.name}.png")
    spec = FaultSpec.parse(args.inject) if args.inject else None
    _check_outputs(args, out)   # every output is checked before the device is asked
    devices = args.device or ["sim"]
    if len(devices) > 1 and spec:
        raise UsageError("--inject works on one device only")
    args.device = devices if len(devices) > 1 else devices[0]
    check = args.check or args.diff or args.min_psnr is not None
    report = {"version": __version__, "device": args.device,
              "scene": _scene_facts(args.scene, scene), "output": str(out)}
    # the summary goes to stderr when the image itself goes to stdout
    say = sys.stderr if str(out) == outputs.STDOUT else sys.stdout
    run = _render
    if len(devices) > 1:   # the rows dealt across the devices (multi_cli.py)
        from .multi_cli import render_shared as run
    try:
        rc = run(args, scene, out, spec, check, report, say)
    except FixrayError as exc:
        _failed_stats(args, report, str(exc), exc.exit_code)
        raise
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        _failed_stats(args, report, "terminated" if signum == signal.SIGTERM else
                      "interrupted", 128 + signum)
        raise
    return rc


def _failed_stats(args, report: dict, message: str, status: int) -> None:
    """--stats-json of a failed render: what is known, the one-line error and the exit
    status. A stats file that cannot be written then is not a second error."""
    if not args.stats_json:
        return
    report.update(error=message, exit_status=status)
    try:
        outputs.write_text(args.stats_json, json.dumps(report, indent=2) + "\n")
    except outputs.OutputError:
        pass


def _render(args, scene, out: Path, spec, check: bool, report: dict, say) -> int:
    """The render itself, its summary on `say`, the image and its figures written."""
    from . import api
    from .compare import format_metrics

    dev = api.Device(args.device, timeout=args.timeout, retries=args.retries, baud=args.baud,
                     format=args.format, compress=args.compress, inject=spec)
    with dev.open():
        report.update(profile=dev.hello.profile, board=dev.hello.board)
        with _rendering(scene, f"{scene.name} on {args.device}", out) as bar:
            res = dev.render(scene, check=check, progress=bar.update)
    res.save(out)
    st = res.stats
    print(f"{out}: {scene.width}x{scene.height} from {args.device} ({st.profile} on "
          f"{st.board}) in {st.wall_s:.2f} s, {st.link_bytes} link bytes, "
          f"{scene.height / max(st.wall_s, 1e-9):.0f} lines/s, device {st.device_ticks} "
          f"{st.tick_unit} ({st.ticks_per_pixel:.1f} per pixel), {st.retransmits} retransmits",
          file=say)
    if st.tick_note:
        print(f"device ticks are {st.tick_note}", file=say)
    rc = EXIT_OK
    if check:
        print(f"accuracy vs float64 reference: {format_metrics(res.accuracy)}", file=say)
        if args.diff:
            _write_image(res.error_map(), Path(args.diff))
        if args.min_psnr is not None and res.accuracy["psnr_db"] < args.min_psnr:
            print(f"fixray: PSNR {res.accuracy['psnr_db']:.2f} dB is below --min-psnr "
                  f"{args.min_psnr}", file=sys.stderr)
            rc = EXIT_USAGE
    if args.stats_json:
        stats = st.as_dict()
        stats["injected"] = vars(dev.faults.counts) if spec else None
        stats.update(report, accuracy=api.json_safe(res.accuracy) if check else None,
                     exit_status=rc, error=None)
        outputs.write_text(args.stats_json, json.dumps(stats, indent=2) + "\n")
    return rc


def cmd_reference(args) -> int:
    from . import api

    scene = api.as_scene(args.scene)
    out = Path(args.output or f"{scene.name}.ref.png")
    outputs.check_image(out)
    bar = _progress(scene.height, f"reference {scene.name}")
    try:
        ref = api.reference(scene, progress=bar.update)
    finally:
        bar.close()
    ref.save(out)
    print(f"{out}: {scene.width}x{scene.height} float64 reference",
          file=sys.stderr if str(out) == outputs.STDOUT else sys.stdout)
    return EXIT_OK


def cmd_compare(args) -> int:
    from .compare import format_metrics, heatmap, load_rgb, metrics

    if args.diff:
        outputs.check_image(args.diff)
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
        from .api import json_safe

        print(json.dumps(json_safe(m)))
    else:
        print(format_metrics(m))
    return EXIT_OK


def cmd_info(args) -> int:
    from .api import open_device

    with open_device(args.device, timeout=args.timeout, retries=args.retries,
                     baud=args.baud) as dev:
        d = dev.hello.as_dict()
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
        print(f"{'DEVICE':20} {'VID:PID':10} {'SERIAL':16} DESCRIPTION")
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
               "3 device or link failure, 130 Ctrl-C, 143 SIGTERM, 141 stdout closed by its "
               "reader.")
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
    r.add_argument("-o", "--output", help=OUTPUT_HELP + " (default: SCENE.png)")
    device_opts(r, many=True)
    r.add_argument("--check", action="store_true",
                   help="also render the float64 reference and print the accuracy")
    r.add_argument("--diff", metavar="DIFF.png", help="write an error heatmap (implies --check)")
    r.add_argument("--min-psnr", type=float,
                   help="exit 1 when the PSNR against the reference is below this (implies "
                        "--check)")
    r.add_argument("--stats-json", metavar="PATH",
                   help="write link and device statistics, the accuracy (with --check), the "
                        "scene, the output and the version as JSON; on failure, what is "
                        "known with the error and the exit status")
    r.add_argument("--format", choices=["rgb888", "rgb565"], default="rgb888",
                   help="pixel format on the link (default rgb888; rgb565 is lossy)")
    r.add_argument("--compress", choices=["none", "rle"], default="rle",
                   help="per-line compression on the link (default rle, lossless)")
    r.add_argument("--inject", metavar="SPEC",
                   help="inject faults: ber=P,drop=P,garbage=P,reset=F,seed=N "
                        "(bit errors, dropped and garbage bytes, one device reset)")
    r.set_defaults(fn=cmd_render)

    ref = sub.add_parser("reference", help="render a scene with the float64 reference",
                         description="Render SCENE with the float64 reference (numpy, on "
                                     "this machine: no device), the image every device is "
                                     "scored against, and save it.")
    ref.add_argument("scene", help="scene file or bundled scene name (see 'fixray scenes')")
    ref.add_argument("-o", "--output", help=OUTPUT_HELP + " (default: SCENE.ref.png)")
    ref.set_defaults(fn=cmd_reference)

    c = sub.add_parser("compare", help="compare an image against a reference image",
                       description="Compare IMAGE against REFERENCE (any two images of one "
                                   "size): PSNR, the largest channel error, and the share of "
                                   "pixels exact, within 1 and off by more than 2.")
    c.add_argument("image", help="the image to score (a device's render)")
    c.add_argument("reference", help="the image to score it against ('fixray reference')")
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
    except BrokenPipeError:
        # the reader of stdout went away (`fixray info | head`): end as a shell tool does,
        # quietly, and keep the interpreter's last flush from raising again
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 128 + signal.SIGPIPE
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
