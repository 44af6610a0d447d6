"""The sentences the bench's advice adds for the profile it recommends: which hard cases
(fixray.hardcases) it refuses, and its stated bound where it is looser than fx64's. Host
only: the refusals are the host's own checks, nothing is rendered.
"""

from __future__ import annotations

import re

from .. import hardcases
from ..profiles import PROFILES, Bound, refusals, stated_bound  # noqa: F401

def _bound_text(b: Bound) -> str:
    over2 = "not bounded" if b.max_over2_pct is None else f"<= {b.max_over2_pct:g}%"
    return f"PSNR >= {b.min_psnr_db:g} dB, off by > 2 {over2}"


def _scene(gen, seed):
    from ..scene import parse_scene
    return parse_scene(gen(seed))


def refused_kinds(profile: str) -> list[str]:
    """The generators of which `profile` refuses some suite case (host-side, no render)."""
    return [k for k, gen in hardcases.KINDS.items()
            if any(refusals(_scene(gen, s), profile) for s in hardcases.SUITE_SEEDS)]


def hardcase_note(profile: str) -> str:
    """What the bench's advice says of `profile` on the hard cases: which it refuses, and
    its bound where it is looser than fx64's."""
    kinds = refused_kinds(profile)
    b, ref = stated_bound(profile), stated_bound("fx64")
    out = f"On the hard cases (docs/accuracy-atlas.md) {profile} refuses "
    out += (f"{len(kinds)} of {len(hardcases.KINDS)} ({', '.join(kinds)})" if kinds else "none")
    looser = b.min_psnr_db < ref.min_psnr_db or b.max_over2_pct is None or \
        b.max_over2_pct > ref.max_over2_pct
    if looser:
        return out + f"; its bound on the rest is looser than fx64's: {_bound_text(b)}."
    return out + f"; on the rest it holds fx64's bound ({_bound_text(b)})."


RECOMMENDS = (re.compile(r"use (\S+?):"), re.compile(r"If 35 dB will do, (\S+) is the fastest"))


def advice_notes(sentence_line: str) -> list[str]:
    """The hard-case notes the bench's advice line must carry: one per profile it
    recommends, in order."""
    names = []
    for rx in RECOMMENDS:
        names += [m for m in rx.findall(sentence_line) if m not in names]
    return [hardcase_note(n) for n in names]


def refresh_advice(text: str) -> str:
    """Rewrites the hard-case notes of every advice line (`- **target** ...`) in a bench
    report or README block: the bench's own advice() writes the same sentences; this keeps
    the generated text current when the limits change without re-running the bench."""
    out = []
    for line in text.split("\n"):
        if line.startswith("- **") and ("use " in line or "If 35 dB" in line):
            head = line.split(" On the hard cases (")[0]
            line = " ".join([head] + advice_notes(head))
        out.append(line)
    return "\n".join(out)
