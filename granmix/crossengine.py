"""The same scenes on every engine (`snakemake -j2 engines`, config `engines:`): IS dry and wet,
the flow, the cost and the verdict of each pair side by side, and whether the engines agree.

Each point of the study is one engine (the base runs the profile's; the ladder adds the
others), every other knob equal. Two independent codes that give one verdict for one scene
are the strongest check of the physics there is; where they differ, the table says by how
many standard errors, measure by measure (IS with the verdict's uncertainty rule,
stats.replicate_mean)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import accuracy, pipeline, verdict
from .phase import classify_case
from .records import read_json, write_csv, write_text

COLUMNS = ["pair", "engine", "predicted_phase", "replicates", "n_dry", "n_wet", "IS_dry", "IS_dry_sem",
           "IS_wet", "IS_wet_sem", "change_pct", "change_sem", "difference", "difference_sem", "verdict",
           "regime_dry", "regime_wet",
           "angle_dry_deg", "angle_dry_sem", "angle_wet_deg", "angle_wet_sem", "follow_dry", "follow_wet",
           "us_per_atom_step_dry", "us_per_atom_step_wet", "wall_s", "failed", "reason"]
AGREEMENT_COLUMNS = ["pair", "engines", "IS_dry_z", "IS_wet_z", "change_z", "difference_z", "angle_dry_z", "angle_wet_z",
                     "same_regimes", "same_verdict"]


def _mean_sem(values) -> tuple[float, float]:
    """Mean over replicates of one per-run number, and its between-seed standard error."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], float)
    if len(v) == 0:
        return math.nan, math.nan
    return float(v.mean()), (float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan)


def _side(runs: list[tuple[dict, dict]], measure: str) -> dict:
    """What one case's replicates (is.json, run.json) say: IS, surface angle, wall following, cost."""
    summaries = [pipeline.replicate_summary(i) for i, _ in runs]
    is_mean, is_sem = pipeline.replicate_mean({"replicates": summaries}, measure)
    angle = _mean_sem([i["flow"].get("angle_mean_deg") for i, _ in runs])
    follow = _mean_sem([i["flow"].get("wall_following_mean") for i, _ in runs])
    cost = _mean_sem([r.get("us_per_atom_step") for _, r in runs])
    return {"IS": is_mean, "IS_sem": is_sem, "angle": angle, "follow": follow[0], "us": cost[0],
            "n": runs[0][0]["n_particles"], "regimes": ",".join(s["flow"]["regime"] for s in summaries),
            "wall_s": sum(r["wall_s"] for _, r in runs), "summaries": summaries}


def rows(pts: dict, run_map: dict, root: Path) -> list[dict]:
    """One row per (pair, engine) of the study's points (accuracy.points)."""
    out = []
    for name, p in pts.items():
        measure = p.cfg.analysis.verdict_measure
        for dry, wet in p.pairs:
            engine = p.cfg.engine_of(wet)         # the scenes' engine (config: a pair runs on one)
            ph = classify_case(p.cfg.cases[wet])
            row = {"pair": f"{dry}/{wet}", "engine": engine, "predicted_phase": ph.phase, "failed": "", "reason": ""}
            got, missing = {}, []
            for case in (dry, wet):
                got[case] = []
                for run in p.cfg.replicates(case):
                    if (name, run) not in run_map:
                        missing.append(run)
                        continue
                    d = accuracy.sim_dir(root, *run_map[(name, run)])
                    got[case].append((read_json(d / "is.json"), read_json(d / "run.json")))
            failed = [i["failed"] for runs in got.values() for i, _ in runs if "failed" in i]
            if missing or failed:
                out.append(row | {"verdict": "unresolved" if missing else "failed",
                                  "failed": "; ".join(failed), "reason": f"not simulated: {missing}" if missing else ""})
                continue
            a, b = _side(got[dry], measure), _side(got[wet], measure)
            v = pipeline.judge(p.cfg.analysis, a["summaries"], b["summaries"], ph.phase)
            ch = v["all_measures"].get(measure, {})
            # a dry bed within verdict_sigma sems of 0: its change % is a ratio over noise, not
            # shown; IS dry - wet is (pipeline.judge's measure there)
            pct = (None, None) if ch.get("dry_unmixed") else (ch.get("change_pct"), ch.get("change_sem"))
            out.append(row | {
                "replicates": v["replicates"], "n_dry": a["n"], "n_wet": b["n"],
                "IS_dry": a["IS"], "IS_dry_sem": a["IS_sem"], "IS_wet": b["IS"], "IS_wet_sem": b["IS_sem"],
                "change_pct": pct[0], "change_sem": pct[1],
                "difference": ch.get("difference"), "difference_sem": ch.get("difference_sem"),
                "verdict": v["verdict"], "reason": v.get("reason", ""),
                "regime_dry": a["regimes"], "regime_wet": b["regimes"],
                "angle_dry_deg": a["angle"][0], "angle_dry_sem": a["angle"][1],
                "angle_wet_deg": b["angle"][0], "angle_wet_sem": b["angle"][1],
                "follow_dry": a["follow"], "follow_wet": b["follow"],
                "us_per_atom_step_dry": a["us"], "us_per_atom_step_wet": b["us"], "wall_s": a["wall_s"] + b["wall_s"]})
    return out


def _z(x, sx, y, sy) -> float:
    """(x - y) in standard errors of the difference; nan when either is unknown."""
    vals = [x, sx, y, sy]
    if any(v is None or not math.isfinite(v) for v in vals) or math.hypot(sx, sy) == 0:
        return math.nan
    return (x - y) / math.hypot(sx, sy)


def agreement(table: list[dict]) -> list[dict]:
    """Each pair, each engine against the first (the base's): differences in standard errors,
    and whether regimes and verdicts are the same."""
    out = []
    for pair in dict.fromkeys(r["pair"] for r in table):
        rs = [r for r in table if r["pair"] == pair and not r["failed"] and r["verdict"] != "unresolved"]
        for other in rs[1:]:
            ref = rs[0]
            out.append({
                "pair": pair, "engines": f"{other['engine']} - {ref['engine']}",
                "IS_dry_z": _z(other["IS_dry"], other["IS_dry_sem"], ref["IS_dry"], ref["IS_dry_sem"]),
                "IS_wet_z": _z(other["IS_wet"], other["IS_wet_sem"], ref["IS_wet"], ref["IS_wet_sem"]),
                "change_z": _z(other["change_pct"], other["change_sem"], ref["change_pct"], ref["change_sem"]),
                "difference_z": _z(other["difference"], other["difference_sem"], ref["difference"],
                                   ref["difference_sem"]),
                "angle_dry_z": _z(other["angle_dry_deg"], other["angle_dry_sem"], ref["angle_dry_deg"],
                                  ref["angle_dry_sem"]),
                "angle_wet_z": _z(other["angle_wet_deg"], other["angle_wet_sem"], ref["angle_wet_deg"],
                                  ref["angle_wet_sem"]),
                "same_regimes": all(verdict.regimes_agree(other[k].split(","), ref[k].split(","))
                                    for k in ("regime_dry", "regime_wet")),
                "same_verdict": other["verdict"] == ref["verdict"]})
    return out


def _f(v, fmt="{:.3g}") -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt.format(v)


def _pm(m, s, fmt="{:.3f}") -> str:
    return "-" if m is None or not math.isfinite(m) else f"{fmt.format(m)} +- {_f(s, fmt)}"


def _change(r: dict) -> str:
    """The change % +- sem, or IS dry - wet where the dry bed does not segregate."""
    if r["change_pct"] is None and r.get("difference") is not None:
        return f"IS {_pm(r['difference'], r['difference_sem'])}"
    return _pm(r["change_pct"], r["change_sem"], "{:.0f}")


def markdown(table: list[dict], agree: list[dict], measure: str) -> str:
    lines = ["# The same scenes on every engine", "",
             f"IS = {measure}, mean over replicates +- the verdict's uncertainty (stats.replicate_mean); "
             "angle = surface angle over the verdict window, mean over replicates +- between-seed s.e.; "
             "follow = bed speed at the wall / wall speed; cost in us per atom-step (1 core).", "",
             "| pair | engine | phase | IS dry | IS wet | change % (IS dry - wet where the dry bed is mixed) | verdict "
             "| regime dry / wet | angle dry / wet (deg) "
             "| follow dry / wet | us/atom-step dry / wet |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        if r["failed"] or r["verdict"] == "unresolved":
            lines.append(f"| {r['pair']} | {r['engine']} | {r['predicted_phase']} | | | | {r['verdict']} | "
                         f"{r['failed'] or r['reason']} | | | |")
            continue
        lines.append(
            f"| {r['pair']} | {r['engine']} | {r['predicted_phase']} | {_pm(r['IS_dry'], r['IS_dry_sem'])} | "
            f"{_pm(r['IS_wet'], r['IS_wet_sem'])} | {_change(r)} | "
            f"{r['verdict']} | {r['regime_dry']} / {r['regime_wet']} | "
            f"{_pm(r['angle_dry_deg'], r['angle_dry_sem'], '{:.1f}')} / {_pm(r['angle_wet_deg'], r['angle_wet_sem'], '{:.1f}')} | "
            f"{_f(r['follow_dry'], '{:.2f}')} / {_f(r['follow_wet'], '{:.2f}')} | "
            f"{_f(r['us_per_atom_step_dry'], '{:.3f}')} / {_f(r['us_per_atom_step_wet'], '{:.3f}')} |")
    lines += ["", "## Agreement (differences in standard errors of the difference)", "",
              "| pair | engines | IS dry z | IS wet z | change z | difference z | angle dry z | angle wet z | same regimes "
              "| same verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    for a in agree:
        lines.append(f"| {a['pair']} | {a['engines']} | {_f(a['IS_dry_z'], '{:+.1f}')} | {_f(a['IS_wet_z'], '{:+.1f}')} | "
                     f"{_f(a['change_z'], '{:+.1f}')} | {_f(a['difference_z'], '{:+.1f}')} | {_f(a['angle_dry_z'], '{:+.1f}')} | {_f(a['angle_wet_z'], '{:+.1f}')} | "
                     f"{'yes' if a['same_regimes'] else 'no'} | {'yes' if a['same_verdict'] else 'no'} |")
    return "\n".join(lines) + "\n"


def build(pts: dict, run_map: dict, root: Path, out_csv: Path, out_md: Path) -> list[dict]:
    table = rows(pts, run_map, root)
    agree = agreement(table)
    write_csv(table, out_csv, COLUMNS)
    write_csv(agree, Path(out_csv).with_name("agreement.csv"), AGREEMENT_COLUMNS)
    measure = next(iter(pts.values())).cfg.analysis.verdict_measure
    write_text(out_md, markdown(table, agree, measure))
    return table
