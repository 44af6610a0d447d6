"""`fixray advise`: every profile renders the user's scene on the simulated device, and the
choice is the cheapest on the target that meets the accuracy asked, with the table behind
it; its costs are the bench's rows (docs/accuracy-vs-time.md) or renders on the target."""

import json
import math
import os
import re
from pathlib import Path

import pytest

from fixray import advise, hardcases
from fixray.bench import run as bench
from fixray.cli import main
from fixray.profiles import PROFILES

ROOT = Path(__file__).resolve().parents[1]


def bench_rows(target, scene):
    """{profile: (ticks per pixel, PSNR or inf)} of the report's per-scene table, read here
    independently of advise.py."""
    out = {}
    for line in (ROOT / "docs" / "accuracy-vs-time.md").read_text().splitlines():
        m = re.fullmatch(r"\| (\S+) \| (\S+) \| (\S+) \| ([\d.]+) \| [^|]+ \| (\S+) \| \d+ \| [\d.]+ \|",
                         line.strip())
        if m and m[2] == target and m[3] == scene:
            out[m[1]] = (float(m[4]), math.inf if m[5] == "inf" else float(m[5]))
    return out


def run_json(capsys, *argv):
    capsys.readouterr()
    rc = main(["advise", *argv, "--json"])
    out = capsys.readouterr()
    return rc, (json.loads(out.out) if out.out.strip() else None), out.err


def test_demo_on_cortex_m0_agrees_with_the_bench(capsys):
    """`fixray advise demo --target cortex-m0 --json` (costs from the bench's rows): it names
    a profile, gives every profile's row, and its choice is the cheapest of the bench's
    demo rows on the M0 among the profiles whose image meets 50 dB."""
    rc, a, _ = run_json(capsys, "demo", "--target", "cortex-m0", "--cost", "bench")
    assert rc == 0 and a["choice"] in PROFILES, a
    assert [r["profile"] for r in a["rows"]] == list(PROFILES)
    assert "the bench's rows for demo on cortex-m0" in a["cost_source"]
    rows = bench_rows("cortex-m0", "demo")
    assert set(rows) == set(PROFILES), rows
    for r in a["rows"]:
        assert r["accepted"] and r["cost"] == pytest.approx(rows[r["profile"]][0]), r
        assert r["cost_unit"] == "insn"
        if r["profile"] != "f32":   # integer profiles: the host build renders the board's image
            want = rows[r["profile"]][1]
            got = math.inf if r["psnr_db"] is None else r["psnr_db"]
            assert got == pytest.approx(want, abs=0.006), (r, want)
    meeting = [p for p in PROFILES if next(r for r in a["rows"] if r["profile"] == p)["meets"]]
    assert meeting and a["choice"] == min(meeting, key=lambda p: rows[p][0])
    for r in a["rows"]:
        assert r["meets"] == (r["psnr_db"] is None or r["psnr_db"] >= 50.0)


def test_text_table_and_a_stricter_ask(capsys):
    capsys.readouterr()
    assert main(["advise", "demo", "--target", "cortex-m0", "--cost", "bench",
                 "--min-psnr", "70"]) == 0
    out = capsys.readouterr().out
    assert "choice: fx32-14" in out or "choice: fx64" in out, out
    for p in PROFILES:
        assert re.search(rf"^{re.escape(p)} ", out, re.M), out


def test_a_scene_some_profiles_refuse(tmp_path, capsys):
    """A 4096-pixel-wide view: every fx32 width (its frame format's silhouette) and f32 (its
    significand at 2000 units) are refused with the host's reason; fx64, the one that holds
    it, is the choice."""
    path = tmp_path / "wide.json"
    path.write_text(json.dumps(hardcases.wide_image(1)))
    rc, a, _ = run_json(capsys, str(path), "--target", "cortex-m3", "--cost", "bench")
    assert rc == 0 and a["choice"] == "fx64", a
    for r in a["rows"]:
        if r["profile"] != "fx64":
            assert not r["accepted"] and "holds it" in r["refused"], r
    assert "pooled rows" in a["cost_source"]   # wide is not a bench scene


def test_none_meets_is_status_1(capsys):
    capsys.readouterr()
    assert main(["advise", "demo", "--target", "host", "--min-psnr", "1000"]) == 1
    assert "no profile meets 1000 dB" in capsys.readouterr().out


@pytest.mark.parametrize("argv,rc,msg", [
    (["advise", "demo", "--target", "z80"], 1, "unknown target 'z80'"),
    (["advise", "demo", "--min-psnr", "nan"], 1, "--min-psnr must be a finite"),
    (["advise", "no-such-scene"], 2, "no scene file 'no-such-scene'"),
])
def test_errors_are_one_line(capsys, argv, rc, msg):
    capsys.readouterr()
    assert main(argv) == rc
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and msg in err[0], err


def test_help_explains(capsys):
    assert main(["advise", "--help"]) == 0
    out = capsys.readouterr().out
    for word in ("--target", "--min-psnr", "--json", "cheapest", "bench",
                 "QEMU"):
        assert word in out, word


def test_cost_rendered_on_the_board(tmp_path, capsys):
    """Where QEMU is here, the cost is the scene rendered on the target itself: the costs are
    the board's own instruction counts, and the choice is the cheapest that meets."""
    missing = advise.tier_missing("cortex-m0")
    if missing:
        if os.environ.get("FIXRAY_REQUIRE_BOARDS") == "1":
            pytest.fail(f"FIXRAY_REQUIRE_BOARDS=1 but {', '.join(missing)} missing")
        pytest.skip(f"rendering on cortex-m0 needs {', '.join(missing)}")
    path = tmp_path / "small.json"
    path.write_text(json.dumps({"width": 40, "height": 30, "viewer": [20, 15, 120],
                                "light": [60, -20, 150],
                                "spheres": [{"center": [14, 12, 10], "radius": 8,
                                             "color": [200, 80, 60], "ks": 0.5, "n": 20},
                                            {"center": [28, 18, 4], "radius": 6,
                                             "color": [60, 180, 90]}]}))
    rc, a, _ = run_json(capsys, str(path), "--target", "cortex-m0", "--min-psnr", "45")
    assert rc == 0, a
    assert a["cost_source"].startswith("rendering on qemu-microbit"), a["cost_source"]
    costs = {r["profile"]: r["cost"] for r in a["rows"]}
    assert all(c and c > 0 for c in costs.values()) and {r["cost_unit"] for r in a["rows"]} == {"insn"}
    meeting = [r["profile"] for r in a["rows"] if r["meets"]]
    assert a["choice"] == min(meeting, key=costs.get)
    assert costs["f32"] > costs["fx64"] > costs["fx32-12"]   # soft float; 64-bit products
