#!/usr/bin/env python3
"""Mutation check: each single-line change of tests/mutations.json must make a test fail.

For every mutation (one at a time) the tracked tree is copied to a temporary directory
(never the work tree), the mutation's `old` snippet, which must occur exactly once in its
file, is replaced by `new`, and the mutation's tests run there until one fails (that one
killed it). A mutation no test kills survived; so did one whose snippet is not found once
(the code it names has moved: re-point it). Either makes the run fail.

    tools/mutate.py                 every mutation (make mutate)
    tools/mutate.py --set ci        those marked "ci": true (make test runs them)
    tools/mutate.py --id ID ...     some by name; --list shows them
    tools/mutate.py --rev main --id ID --tests tests/test_x.py   another commit's tree and tests

A test is a pytest node id or file (run with -x and a timeout, so a hang counts as a
kill: a test that hangs would fail in CI) or `make:TARGET`.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LIST = ROOT / "tests" / "mutations.json"
# A single test slower than TEST_TIMEOUT_S fails (pytest-timeout: a hang is a failure, as
# in make test); a whole command slower than COMMAND_TIMEOUT_S decides nothing, and the
# mutation counts as not killed
TEST_TIMEOUT_S = 120
COMMAND_TIMEOUT_S = 1200
# what a firmware mutant must build before its tests count: the simulator of the profile
# whose kernel it changes (the default's for the shared core and the protocol)
BUILDS = {"fr_num_f32.h": "out/sim/fixray-sim-f32", "fr_num_fx32.h": "out/sim/fixray-sim-fx32-12"}


VERBOSE = False


def load(path: Path = LIST) -> list[dict]:
    items = json.loads(path.read_text())
    seen = set()
    for m in items:
        missing = {"id", "file", "old", "new", "tests", "why"} - set(m)
        if missing:
            raise SystemExit(f"{path.name}: mutation {m.get('id', '?')} lacks {sorted(missing)}")
        if m["id"] in seen:
            raise SystemExit(f"{path.name}: mutation id {m['id']} twice")
        seen.add(m["id"])
    return items


def tracked_files() -> list[str]:
    out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-co", "--exclude-standard", "-z"],
                         check=True, capture_output=True, text=True).stdout
    return [f for f in out.split("\0") if f and (ROOT / f).is_file()]


def copy_tree(dest: Path, files: list[str]) -> None:
    for f in files:
        (dest / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, dest / f)
    # the venv is shared (read-only use); build outputs are not: make rebuilds them there.
    # pyproject.toml is dated back so no make target ever re-installs the venv from here
    (dest / ".venv").symlink_to(ROOT / ".venv")
    os.utime(dest / "pyproject.toml", (0, 0))


def apply(tree: Path, m: dict) -> str | None:
    """Applies m in tree; returns why it cannot be applied, or None."""
    path = tree / m["file"]
    if not path.is_file():
        return f"{m['file']} does not exist"
    text = path.read_text()
    n = text.count(m["old"])
    if n != 1:
        return f"snippet found {n} times in {m['file']} (must be exactly once): {m['old']!r}"
    path.write_text(text.replace(m["old"], m["new"]))
    return None


def run_test(tree: Path, test: str, env: dict) -> tuple[bool, str]:
    """(failed, what it said) of one test command in the mutated tree; failed is None when
    the command ran out of time."""
    if test.startswith("make:"):
        cmd = ["make", "-s", test[5:]]
    else:
        cmd = [str(ROOT / ".venv" / "bin" / "python"), "-m", "pytest", "-x", "-q",
               "-p", "no:cacheprovider", f"--timeout={TEST_TIMEOUT_S}", *shlex.split(test)]
    try:
        res = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True,
                             timeout=COMMAND_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return None, f"{test} ran out of time ({COMMAND_TIMEOUT_S} s): undecided"
    lines = (res.stdout + res.stderr).strip().splitlines()
    # what failed and why: pytest's FAILED lines and first error line, else the last lines
    said = [ln for ln in lines if ln.startswith("FAILED")][:1] + \
        [ln for ln in lines if ln.startswith("E ")][:1]
    return res.returncode != 0, " | ".join(said or lines[-3:])


def export_rev(dest: Path, rev: str) -> None:
    """The tree of commit `rev` (e.g. main, to see which mutants its tests missed)."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    (dest / ".venv").symlink_to(ROOT / ".venv")
    os.utime(dest / "pyproject.toml", (0, 0))


def mutate_one(m: dict, files: list[str], rev: str | None = None) -> tuple[str, str]:
    """('killed', by whom) or ('survived' / 'stale' / 'broken' / 'undecided', why)."""
    with tempfile.TemporaryDirectory(prefix="fixray-mutant-") as d:
        tree = Path(d)
        if rev:
            export_rev(tree, rev)
        else:
            copy_tree(tree, files)
        why = apply(tree, m)
        if why:
            return "stale", why
        env = dict(os.environ, PYTHONPATH=str(tree / "host"),
                   HYPOTHESIS_STORAGE_DIRECTORY=str(tree / ".hypothesis"))
        env.pop("FIXRAY_TEST_DEVICE", None)
        if m["file"].startswith("firmware/"):
            # a mutant that does not build would "fail" every test: it must build first
            target = BUILDS.get(Path(m["file"]).name, "out/sim/fixray-sim")
            res = subprocess.run(["make", "-s", target], cwd=tree, env=env,
                                 capture_output=True, text=True)
            if res.returncode != 0:
                return "broken", "does not build: " + " | ".join(res.stderr.strip().splitlines()[-2:])
        for test in m["tests"]:
            failed, tail = run_test(tree, test, env)
            if failed is None:
                return "undecided", tail
            if failed:
                return "killed", f"{test}  [{tail[-160:]}]" if VERBOSE else test
        return "survived", f"all of {m['tests']} passed"


def main(argv=None) -> int:
    # a stopped run still removes its temporary tree (and subprocess.run kills the test)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    ap = argparse.ArgumentParser(description="apply each mutation, run the tests that should fail")
    ap.add_argument("--set", choices=["all", "ci"], default="all")
    ap.add_argument("--id", nargs="+", help="only these mutations")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("-v", action="store_true", help="show the killing test's last output")
    ap.add_argument("--rev", help="mutate the tree of this commit instead of the work tree")
    ap.add_argument("--tests", nargs="+", help="run these tests instead of each mutation's")
    args = ap.parse_args(argv)
    global VERBOSE
    VERBOSE = args.v
    items = load()
    if args.set == "ci":
        items = [m for m in items if m.get("ci")]
    if args.id:
        unknown = set(args.id) - {m["id"] for m in items}
        if unknown:
            print(f"unknown mutation ids: {sorted(unknown)}", file=sys.stderr)
            return 1
        items = [m for m in items if m["id"] in args.id]
    if args.list:
        for m in items:
            print(f"{m['id']:28} {m['file']}: {m['why']}")
        return 0
    files = tracked_files()
    bad = 0
    t0 = time.monotonic()
    for n, m in enumerate(items, 1):
        t = time.monotonic()
        if args.tests:
            m = dict(m, tests=args.tests)
        verdict, by = mutate_one(m, files, args.rev)
        bad += verdict != "killed"
        print(f"[{n}/{len(items)}] {m['id']:28} {verdict.upper():8} "
              f"{'by ' + by if verdict == 'killed' else by} ({time.monotonic() - t:.0f} s)",
              flush=True)
    print(f"{len(items) - bad} of {len(items)} mutations killed in {time.monotonic() - t0:.0f} s")
    if bad:
        print(f"FAILED: {bad} mutation(s) survived or could not be applied", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
