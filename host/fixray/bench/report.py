"""docs/accuracy-vs-time.md from bench rows: the table, per-effect costs, advice per target.

Every figure is formatted from a row; nothing here is typed by hand. The advice sentences
are rules applied to the rows (which profile is fastest above 50 dB, and so on).
"""

from __future__ import annotations

import math

from .run import TARGETS, pareto

UNIT_NOTE = {
    "ns-cpu": "CPU nanoseconds of the host build (noisy)",
    "insn": "instructions under QEMU -icount shift=0 (exact; not cycles)",
    "cycles": "ATmega328P cycles under simavr (cycle-accurate; seconds = cycles / 16e6)",
    "cyc-model": "RP2040 cycles as rp2040js models the Cortex-M0+ (no flash wait states or "
                 "bus contention; not measured on a chip)",
}


def _f(v, fmt="{:.1f}", none="-"):
    return none if v is None else fmt.format(v)


def _psnr(r):
    if r.error and r.ticks_per_pixel is None:
        return "-"
    return "inf" if r.psnr_db is None else f"{r.psnr_db:.2f}"


def _name(r):
    return r.profile if r.profile != "fx32" else f"fx32-{r.frac_bits}"


def _ok(r, psnr):
    return not r.error and r.ticks_per_pixel is not None and \
        (r.psnr_db is None or r.psnr_db >= psnr)


def advice(agg, target):
    rs = [r for r in agg if r.target == target and r.ticks_per_pixel is not None]
    if not rs:
        return []
    unit = rs[0].tick_unit
    out = []
    by = {(_name(r)): r for r in rs}
    good = sorted((r for r in rs if _ok(r, 50)), key=lambda r: r.ticks_per_pixel)
    fair = sorted((r for r in rs if _ok(r, 35)), key=lambda r: r.ticks_per_pixel)
    if good:
        g = good[0]
        out.append(f"For images within 50 dB of the reference, use {_name(g)}: "
                   f"{g.ticks_per_pixel:.0f} {unit} per pixel at {_psnr(g)} dB.")
    if fair and (not good or fair[0] is not good[0]):
        f = fair[0]
        out.append(f"If 35 dB will do, {_name(f)} is the fastest at {f.ticks_per_pixel:.0f} "
                   f"{unit} per pixel ({_psnr(f)} dB).")
    elif fair:
        out.append(f"No profile that stays above 35 dB is faster than {_name(fair[0])} here.")
    if "f32" in by and "fx64" in by:
        f32, fx64 = by["f32"], by["fx64"]
        ratio = f32.ticks_per_pixel / fx64.ticks_per_pixel
        if ratio >= 1:
            out.append(f"f32 costs {ratio:.1f}x the ticks of fx64 here ({_psnr(f32)} dB vs "
                       f"{_psnr(fx64)} dB).")
        else:
            why = ("fx64's 64- and 128-bit products cost an 8-bit core more than soft float does"
                   if "8-bit" in TARGETS.get(target, ("", "", ""))[2]
                   else "with a fast FPU, float is the cheaper choice")
            out.append(f"f32 is {1 / ratio:.1f}x faster than fx64 here ({_psnr(f32)} dB vs "
                       f"{_psnr(fx64)} dB): {why}.")
    # what the recommended profiles do on the hard cases (docs/accuracy-atlas.md)
    from .notes import advice_notes
    return out + advice_notes(" ".join(out))


def targets(agg, target="cortex-m0"):
    """The precision-profile issue's two targets on the Cortex-M0, as measured: met or not,
    with the numbers (never rounded into a claim)."""
    rs = {_name(r): r for r in agg if r.target == target and _ok(r, 0)}
    f32 = rs.get("f32")
    if f32 is None:
        return [f"- {target}: f32 not measured in this run, so neither ratio can be formed."]
    out = []
    fx64 = rs.get("fx64")
    if fx64 is not None:
        ratio = fx64.ticks_per_pixel / f32.ticks_per_pixel
        ok = ratio <= 0.25 and (fx64.psnr_db is None or fx64.psnr_db >= 50)
        out.append(f"- fx64 at most 1/4 of f32's ticks per pixel at >= 50 dB: "
                   f"{'met' if ok else '**not met**'}: {fx64.ticks_per_pixel:.1f} / "
                   f"{f32.ticks_per_pixel:.1f} = {ratio:.4f} at {_psnr(fx64)} dB.")
    fx32 = sorted((r for r in rs.values() if r.profile == "fx32" and _ok(r, 35)),
                  key=lambda r: r.ticks_per_pixel)
    if fx32:
        r = fx32[0]
        ratio = r.ticks_per_pixel / f32.ticks_per_pixel
        out.append(f"- the fastest fx32 at >= 35 dB at most 1/8 of f32's: "
                   f"{'met' if ratio <= 0.125 else '**not met**'}: {_name(r)}, "
                   f"{r.ticks_per_pixel:.1f} / {f32.ticks_per_pixel:.1f} = {ratio:.4f} at "
                   f"{_psnr(r)} dB.")
    else:
        best = max((r for r in rs.values() if r.profile == "fx32"),
                   key=lambda r: r.psnr_db or 0, default=None)
        out.append("- the fastest fx32 at >= 35 dB at most 1/8 of f32's: **not met**: no fx32 "
                   "width reaches 35 dB pooled" +
                   (f" (best: {_name(best)} at {_psnr(best)} dB)." if best else "."))
    return out


def target_gap(rows, agg, target="cortex-m0"):
    """Where the targets' ticks go: per scene, each profile's ticks over f32's and the
    scene's share of f32's pooled ticks, then what the pooled rows would have to lose."""
    rs = {_name(r): r for r in agg if r.target == target and _ok(r, 0)}
    f32 = rs.get("f32")
    if f32 is None:
        return []
    names = ["fx64"] + [_name(r) for r in sorted((r for r in rs.values() if r.profile == "fx32"
                                                   and _ok(r, 35)),
                                                  key=lambda r: r.ticks_per_pixel)[:1]]
    names = [n for n in names if n in rs]
    per = {}
    for r in rows:
        if r.target == target and not r.error and r.ticks and not r.scene.startswith("effects-"):
            per.setdefault(r.scene, {})[_name(r)] = r
    total = sum(v["f32"].ticks for v in per.values() if "f32" in v)
    if not names or not total:
        return []
    out = ["", f"Per scene on {target} (ticks per pixel over f32's; the share is the scene's "
           "part of f32's pooled ticks, so a scene with a large share and a high ratio is "
           "where the pooled ratio is decided):", "",
           "| scene | share of f32 ticks | " + " | ".join(f"{n} / f32" for n in names) + " |",
           "|---|---:|" + "---:|" * len(names)]
    for scene, v in per.items():
        if "f32" not in v:
            continue
        cells = [f"{v[n].ticks_per_pixel / v['f32'].ticks_per_pixel:.3f}" if n in v else "-"
                 for n in names]
        out.append(f"| {scene} | {100 * v['f32'].ticks / total:.1f}% | " + " | ".join(cells) + " |")
    out.append("")
    for n in names:
        ratios = {scene: v[n].ticks_per_pixel / v["f32"].ticks_per_pixel
                  for scene, v in per.items() if n in v and "f32" in v}
        if ratios:
            worst = max(ratios, key=ratios.get)
            gm = math.exp(sum(math.log(x) for x in ratios.values()) / len(ratios))
            out.append(f"- {n} / f32 per scene: at most {ratios[worst]:.3f} ({worst}), "
                       f"geometric mean {gm:.3f} over {len(ratios)} scenes.")
    caps = [(n, 0.25 if n == "fx64" else 0.125) for n in names]
    for n, cap in caps:
        r = rs[n]
        need = cap * f32.ticks_per_pixel
        if r.ticks_per_pixel > need:
            out.append(f"- {n} would need {need:.1f} {r.tick_unit} per pixel pooled: "
                       f"{r.ticks_per_pixel - need:.1f} fewer, "
                       f"{100 * (1 - need / r.ticks_per_pixel):.1f}% of its ticks.")
    return out


def markdown(rows, agg, notes, command, effects_target):
    front = pareto(agg)
    out = ["# What accuracy costs: precision profiles on each target", "",
           f"Generated by `{command}`; do not edit by hand.", "",
           "Each number profile (docs/numerics.md) renders the same scenes on each target; "
           "ticks are the device's own render ticks (DONE) per pixel, accuracy is against "
           "the float64 reference (`fixray compare`'s figures). A row pools a profile's "
           "scenes: ticks and squared errors summed over all their pixels. Frame time is "
           "given only where the tick is real time on that machine (the host's CPU time, "
           "the Uno's cycles at 16 MHz: simavr is cycle-accurate); QEMU counts "
           "instructions, which are not cycles of a real chip, so the Cortex-M and RV32 rows "
           "say *not derivable*, and rp2040js's cycles are a model, so the Cortex-M0+ rows "
           "do too. The avr rows pool the Uno's own scene, uno4, only: its "
           "limits refuse the suite (listed below). Flash: code + read-only + initialised "
           "data of the image.",
           "", "| profile | fraction bits | target | ticks per pixel | tick unit | "
           "PSNR dB | max err | % off by >2 | flash bytes | Pareto |",
           "|---|---:|---|---:|---|---:|---:|---:|---:|:-:|"]
    for r in agg:
        out.append(f"| {_name(r)} | {r.frac_bits} | {r.target} | {_f(r.ticks_per_pixel)} | "
                   f"{r.tick_unit or '-'} | {_psnr(r)} | {_f(r.max_err, '{}')} | "
                   f"{_f(r.over2_pct, '{:.3f}')} | {_f(r.flash_bytes, '{}')} | "
                   f"{'*' if id(r) in front else ''} |")
    out += ["", "## Targets on the Cortex-M0", "",
            "Pooled rows above, ticks per pixel of the same scenes:", ""] + targets(agg) + \
        target_gap(rows, agg)
    errs = [r for r in agg if r.error]
    limited = {}
    for r in rows:
        if r.limited:
            limited.setdefault(r.target, {}).setdefault(r.scene, r.error)
    if errs or limited:
        out += ["", "Not representable (the host refuses these before sending):", ""]
        out += [f"- {_name(r)} on {r.target}: {r.error}" for r in errs]
        for t, sc in limited.items():
            why = ", ".join(f"{n} ({e.split(': ', 1)[1]})" for n, e in sc.items())
            out.append(f"- every profile on {t}: {len(sc)} scene(s) exceed the device's "
                       f"limits: {why}")
    eff = [r for r in rows if r.scene.startswith("effects-") and r.target == effects_target]
    if eff:
        levels = [s for s in dict.fromkeys(r.scene for r in eff)]
        out += ["", f"## Per-effect cost on {effects_target}", "",
                "The 160x120 scene of `fixray.bench.effects.BASE` (four spheres, one light) at each "
                f"effect level; ticks per pixel ({eff[0].tick_unit}), PSNR in brackets.", "",
                "| profile | " + " | ".join(l[len('effects-'):] for l in levels) + " |",
                "|---|" + "---:|" * len(levels)]
        for name in dict.fromkeys(_name(r) for r in eff):
            cells = []
            for l in levels:
                r = next((x for x in eff if _name(x) == name and x.scene == l), None)
                cells.append("-" if r is None or r.ticks_per_pixel is None else
                             f"{r.ticks_per_pixel:.1f} ({_psnr(r)})")
            out.append(f"| {name} | " + " | ".join(cells) + " |")
    out += ["", "## Per scene", "", "| profile | target | scene | ticks per pixel | frame time "
            "| PSNR dB | max err | % off by >2 |", "|---|---|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        if r.scene.startswith("effects-"):
            continue
        ft = "not derivable" if r.frame_ms is None and r.ticks else _f(r.frame_ms, "{:.2f} ms")
        if r.error:
            out.append(f"| {_name(r)} | {r.target} | {r.scene} | - | - | {r.error} | | |")
        else:
            out.append(f"| {_name(r)} | {r.target} | {r.scene} | {r.ticks_per_pixel:.1f} | "
                       f"{ft} | {_psnr(r)} | {r.max_err} | {r.over2_pct:.3f} |")
    out += ["", "## Advice per target", ""]
    for t in TARGETS:
        a = advice(agg, t)
        if a:
            out.append(f"- **{t}** ({TARGETS[t][2]}): " + " ".join(a))
        else:
            out.append(f"- **{t}**: not measured in this run.")
    if notes:
        out += ["", "## Not measured", ""] + [f"- {n}" for n in notes]
    out.append("")
    return "\n".join(out)
