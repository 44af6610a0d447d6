#!/usr/bin/env python3
"""Writes docs/accuracy-atlas.md and docs/accuracy-atlas.png (`make atlas`): every hard case
of fixray.hardcases on the suite's seeds x every number profile on its host build, scored
against the float64 reference, or the host's refusal. Also refreshes the hard-case notes of
the bench's advice (README.md's bench block, docs/accuracy-vs-time.md) for the limits as
they are now.

    .venv/bin/python tools/accuracy_atlas.py
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))
sys.path.insert(0, str(ROOT / "tests"))

import pinned  # noqa: E402
from fixray import reference  # noqa: E402
from fixraydev import atlas, matrix  # noqa: E402
from fixray.compare import save_rgb  # noqa: E402


def main(argv=None) -> int:
    cases = matrix.suite_cases()
    refs = {n: reference.render(s) for n, s in cases}
    cells = matrix.run(cases, keep_images=True, refs=refs,
                       progress=lambda c: print(f"  {c.profile:8} {c.case}", file=sys.stderr))
    pins = matrix.run(pinned.cases(),
                      progress=lambda c: print(f"  {c.profile:8} {c.case}", file=sys.stderr))
    (ROOT / "docs" / "accuracy-atlas.md").write_text(atlas.markdown(cells, pins))
    save_rgb(atlas.grid(cells, refs), ROOT / "docs" / "accuracy-atlas.png")
    for doc in ("README.md", "docs/accuracy-vs-time.md"):
        p = ROOT / doc
        p.write_text(atlas.refresh_advice(p.read_text()))
    print("wrote docs/accuracy-atlas.md, docs/accuracy-atlas.png; refreshed the advice notes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
