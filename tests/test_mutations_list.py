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
