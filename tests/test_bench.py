"""fixray bench: every profile x target row is produced, and its accuracy figures are
those `fixray compare` gives for the same images."""

import json
import os

import pytest

from fixray.bench import run as bench
from fixray.cli import main
from conftest import huge_close_sphere
import measured


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    d = tmp_path_factory.mktemp("bench")
    import contextlib
    import io
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(["bench", "--quick", "--json", "--targets", "host", "--images", str(d / "img")])
    assert rc == 0
    return json.loads(out.getvalue()), d / "img"


def test_quick_json_has_every_row(quick):
    rows, _ = quick
    keys = {"profile", "frac_bits", "target", "scene", "ticks_per_pixel", "tick_unit",
            "psnr_db", "max_err", "over2_pct"}
    for r in rows:
        assert keys <= set(r), r
    scenes = bench.SCENES_QUICK + [f"effects-{n}" for n, _ in __import__("fixray.bench.effects").bench.effects.LEVELS]
    for prof, frac, _ in bench.PROFILES:
        for sc in scenes + ["all"]:
            got = [r for r in rows if (r["profile"], r["frac_bits"], r["target"], r["scene"]) ==
                   (prof, frac, "host", sc)]
            assert len(got) == 1, (prof, frac, sc)
            r = got[0]
            if r["error"] is None:
                assert r["ticks_per_pixel"] > 0 and r["tick_unit"] == "ns-cpu"
    fracs = {r["frac_bits"] for r in rows if r["profile"] == "fx32"}
    assert len(fracs) >= 3, "fx32 must be measured at three widths at least"


def test_accuracy_agrees_with_compare(quick, capsys):
    rows, img = quick
    checked = 0
    for r in rows:
        if r["scene"] == "all" or r["error"]:
            continue
        dev = r["device"].replace(":", "_")
        capsys.readouterr()
        assert main(["compare", str(img / f"host_{dev}_{r['scene']}.png"),
                     str(img / f"ref_{r['scene']}.png"), "--json"]) == 0
        m = json.loads(capsys.readouterr().out)
        assert m["max_err"] == r["max_err"]
        assert m["over2_pct"] == pytest.approx(r["over2_pct"])
        assert (m["psnr_db"] is None) == (r["psnr_db"] is None)
        if m["psnr_db"] is not None:
            assert m["psnr_db"] == pytest.approx(r["psnr_db"])
        checked += 1
    assert checked >= len(bench.PROFILES) * len(bench.SCENES_QUICK)


def test_pooled_rows_and_pareto(quick):
    rows, _ = quick
    objs = []
    for r in rows:
        if r["scene"] == "all":
            objs.append(bench.Row(**{k: r[k] for k in ("profile", "frac_bits", "target",
                                                        "scene", "device")},
                                  ticks_per_pixel=r["ticks_per_pixel"], psnr_db=r["psnr_db"],
                                  error=r["error"]))
    front = [o for o in objs if id(o) in bench.pareto(objs)]
    assert front, "some row is always on the front"
    for f in front:
        for o in objs:
            if o is f or o.ticks_per_pixel is None:
                continue
            beats = o.ticks_per_pixel < f.ticks_per_pixel and \
                (o.psnr_db is None or (f.psnr_db is not None and o.psnr_db > f.psnr_db))
            assert not beats


def test_missing_board_is_noted_or_an_error(monkeypatch, capsys):
    monkeypatch.setitem(bench.TARGETS, "cortex-m0", ("qemu-no-such-board", "nosuch", "none"))
    rows, notes = bench.run(["cortex-m0"], quick=True, repeats=1)
    assert rows == [] and any("cortex-m0: no device" in n for n in notes)
    with pytest.raises(Exception, match="cannot start"):
        bench.run(["cortex-m0"], quick=True, repeats=1, require_boards=True)


def test_unrepresentable_scene_is_refused_before_sending():
    """A sphere too large for fx32's frame format with the viewer this close: a clear
    error, no upload."""
    from fixray.errors import SceneError
    from fixray.devices import open_link
    from fixray.session import Session

    scene = huge_close_sphere()
    with open_link("sim:fx32-8") as link:
        s = Session(link.port, timeout=10.0)
        assert s.hello().profile == "fx32-8"
        sent = []
        s.send = lambda *a, **k: sent.append(a)
        with pytest.raises(SceneError, match=r"spheres\[1\]\.radius.*too large for fx32-8"):
            s.load_scene(scene)
        assert sent == []


def _avr_missing():
    from fixray.devices import simavr
    missing = simavr.missing_tools()
    if missing and os.environ.get("FIXRAY_REQUIRE_AVR") != "1":
        pytest.skip(f"the avr rows need {', '.join(missing)} (Debian: gcc-avr avr-libc "
                    f"libsimavr-dev)")


def test_quick_avr_rows_are_the_uno_on_uno4():
    """The avr target: fx64 and fx32-12 on simavr-uno, measured on uno4 in cycles (exact:
    simavr is cycle-accurate), the suite's scenes refused by the Uno's limits, said in the
    report rather than dropped."""
    from fixray.bench.report import markdown

    _avr_missing()
    rows, notes = bench.run(["avr"], quick=True, repeats=1, effects_target="host")
    assert notes == [], notes
    got = {(r.profile, r.frac_bits, r.scene): r for r in rows}
    for prof, frac in (("fx64", 12), ("fx32", 12)):
        r = got[(prof, frac, "uno4")]
        assert r.error is None and r.target == "avr" and r.tick_unit == "cycles", r
        assert r.device == ("simavr-uno:fx64" if prof == "fx64" else "simavr-uno:fx32-12")
        assert r.ticks_per_pixel > 1000 and r.pixels == 64 * 64
        assert r.frame_ms == pytest.approx(r.ticks / 16e3)
        assert r.psnr_db is None or r.psnr_db >= 35.0, r
        uno = measured.get("uno").get(prof if prof == "fx64" else f"{prof}-{frac}")   # make floors
        if uno:
            assert r.psnr_db is None or r.psnr_db >= measured.floor_db(uno["psnr_db"]), \
                (r.psnr_db, uno)   # None: identical to the reference
            assert r.ticks <= measured.ceiling(uno["render_cycles"]), (r.ticks, uno)
        assert 0 < r.flash_bytes <= 32 * 1024 - 512
        for sc in bench.SCENES_QUICK:
            lim = got[(prof, frac, sc)]
            assert lim.limited and "exceeds the device's limits" in lim.error, lim
    agg = bench.suite_rows(rows)
    pooled = [a for a in agg if a.target == "avr"]
    assert len(pooled) == 2 and all(a.error is None and a.pixels == 64 * 64 for a in pooled)
    md = markdown(rows, agg, notes, "fixray bench --quick --targets avr", "host")
    assert "fx64 on avr: " not in md
    assert "every profile on avr: 2 scene(s) exceed the device's limits" in md, md
    assert "| fx32-12 | 12 | avr |" in md and "| fx64 | 12 | avr |" in md, md


def test_target_gap_is_formed_from_the_rows():
    """The per-scene gap table under the Cortex-M0 targets: each ratio is the scene's ticks
    per pixel over f32's on the same scene, the shares are of f32's pooled ticks, and a
    missed target says how many ticks per pixel it is short by."""
    from fixray.bench.report import target_gap

    def row(profile, frac, scene, tpp, pixels):
        return bench.Row(profile=profile, frac_bits=frac, target="cortex-m0", scene=scene,
                         device="qemu-microbit", ticks_per_pixel=tpp, tick_unit="insn",
                         psnr_db=60.0, max_err=1, over2_pct=0.0, pixels=pixels,
                         ticks=round(tpp * pixels))

    rows = [row("f32", 23, "a", 8000.0, 100), row("f32", 23, "b", 2000.0, 300),
            row("fx64", 12, "a", 2400.0, 100), row("fx64", 12, "b", 400.0, 300),
            row("fx32", 10, "a", 800.0, 100), row("fx32", 10, "b", 300.0, 300)]
    agg = bench.suite_rows(rows)
    text = "\n".join(target_gap(rows, agg))
    # f32: 800000 + 600000 ticks, so a holds 57.1%; fx64 pooled (240000 + 120000) / 400 = 900
    # against f32's 3500: 0.257, above a quarter, short by 900 - 875 = 25
    assert "| a | 57.1% | 0.300 | 0.100 |" in text, text
    assert "| b | 42.9% | 0.200 | 0.150 |" in text, text
    assert "fx64 would need 875.0 insn per pixel pooled: 25.0 fewer" in text, text
    assert "fx32-10 would need" not in text   # (80000 + 90000) / 400 = 425 <= 437.5
