"""Every mutation of tests/mutations.json still names code that exists: its snippet occurs
exactly once in its file. The mutation run (tools/mutate.py, last in make test) counts a
stale snippet as a survivor; this finds one in seconds, when the code it names has moved,
rather than at the end of a twenty-minute CI run."""

from __future__ import annotations

import sys

import pytest

from fixray.devices import build as project

ROOT = project.root()
sys.path.insert(0, str(ROOT / "tools"))
import mutate  # noqa: E402

MUTATIONS = mutate.load()


@pytest.mark.parametrize("m", MUTATIONS, ids=[m["id"] for m in MUTATIONS])
def test_snippet_occurs_once(m):
    text = (ROOT / m["file"]).read_text()
    assert text.count(m["old"]) == 1, (
        f"{m['id']}: snippet found {text.count(m['old'])} times in {m['file']}; re-point it")
    assert m["new"] != m["old"], f"{m['id']}: the mutation changes nothing"
    for t in m["tests"]:
        if not t.startswith("make:"):
            path = t.split("::")[0].split()[0]
            assert (ROOT / path).is_file(), f"{m['id']}: test {path} does not exist"


# Code that only one target compiles, and the tests that run that target: a mutation there
# is killed only by those (the host build never sees the mutated line).
TARGET_ONLY = {"__AVR__": ("tests/test_uno.py",),
               "__ARM_ARCH_6M__": ("tests/test_boards.py", "tests/test_pico.py")}


def _targets_at(text: str, pos: int) -> set[str]:
    """The target macros that the #if/#elif/#else branches around `pos` require: a branch
    under `defined(M)` (or the #else of `!defined(M)`) compiles for target M alone."""
    stack: list[list] = []   # per open #if: [conditions so far, the current branch's]
    for line in text[:pos].splitlines():
        s = line.strip()
        if s.startswith("#if"):
            cond = s[3:] if not s.startswith(("#ifdef", "#ifndef")) else \
                ("defined(" + s.split()[1] + ")" if s.startswith("#ifdef") else
                 "!defined(" + s.split()[1] + ")")
            stack.append([[cond], cond])
        elif s.startswith("#elif") and stack:
            stack[-1][0].append(s[5:])
            stack[-1][1] = s[5:]
        elif s.startswith("#else") and stack:
            stack[-1][1] = None   # not any of the conditions so far
        elif s.startswith("#endif") and stack:
            stack.pop()
    need = set()
    for conds, cur in stack:
        for m in TARGET_ONLY:
            d = f"defined({m})"
            if cur is not None and d in cur.replace(" ", "") and f"!{d}" not in cur.replace(" ", ""):
                need.add(m)
            elif cur is None and any(c.replace(" ", "").startswith(f"!{d}") for c in conds[:1]):
                need.add(m)
    return need


@pytest.mark.parametrize("m", MUTATIONS, ids=[m["id"] for m in MUTATIONS])
def test_a_target_only_mutation_runs_that_target(m):
    """fx64-sphere-shadow-strength and three of fk_classify_step's pointed at the AVR's form
    of code that had grown a second form elsewhere: they survived every host test."""
    text = (ROOT / m["file"]).read_text()
    if text.count(m["old"]) != 1:
        pytest.fail(f"{m['id']}: see test_snippet_occurs_once")
    for target in _targets_at(text, text.index(m["old"])):
        assert any(t.startswith(TARGET_ONLY[target]) for t in m["tests"]), (
            f"{m['id']}: its snippet is compiled for {target} only, and no test of "
            f"{' or '.join(TARGET_ONLY[target])} is among its tests")
