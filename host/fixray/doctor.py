"""`fixray doctor`: every device kind of the registry, whether it works on this machine,
and what to install for the ones that do not.

A kind is available when every program it needs is on PATH, every Python package it needs
imports, every file it needs exists and its last check (libusb loads) passes: the same
Needs the device launchers and the tests' tier switches read (devices/needs.py). Real
boards (PATH, COMn, usb) can be available without a board plugged in: `fixray ports` lists
those that are.
"""

from __future__ import annotations

import json
import sys

from .devices import build
from .devices.registry import KINDS


def report() -> dict:
    kinds = []
    for k in KINDS:
        missing = k.needs.missing()
        kinds.append({"kind": k.name, "summary": k.summary, "pattern": k.pattern,
                      "available": not missing, "missing": missing,
                      "needs": k.needs.report(),
                      "install": k.needs.debian if missing else "",
                      "env": dict(k.env)})
    top = build.checkout()
    try:
        out = str(build.out_dir())
    except Exception as exc:   # noqa: BLE001 (a broken install is what doctor reports)
        out = f"unavailable: {exc}"
    return {"builds": {"from": "checkout" if top else "installed package",
                       "sources": str(top or build.SHIPPED), "into": out},
            "kinds": kinds}


def cmd_doctor(args) -> int:
    rep = report()
    if args.json:
        json.dump(rep, sys.stdout, indent=2)
        print()
        return 0
    b = rep["builds"]
    print(f"builds: {b['from']} {b['sources']} -> {b['into']}")
    width = max(len(k["kind"]) for k in rep["kinds"])
    print(f"{'KIND':<{width}}  {'HERE':<4}  DESCRIPTION")
    for k in rep["kinds"]:
        print(f"{k['kind']:<{width}}  {'yes' if k['available'] else 'no':<4}  {k['summary']}")
        pad = " " * (width + 8)
        if k["missing"]:
            print(f"{pad}missing: {', '.join(k['missing'])}")
            print(f"{pad}install (Debian): {k['install']}")
        for var, what in k["env"].items():
            print(f"{pad}{var}: {what}")
    return 0


def add_parser(sub) -> None:
    d = sub.add_parser("doctor", help="list every device kind and whether it works here",
                       description="List every kind of --device, whether what it needs is "
                                   "installed here (compilers, QEMU, simavr, Node and "
                                   "rp2040js, libusb), and the Debian packages that bring "
                                   "what is missing.",
                       epilog="Exit status: 0 (the report is the answer).")
    d.add_argument("--json", action="store_true", help="print the report as JSON")
    d.set_defaults(fn=cmd_doctor)
