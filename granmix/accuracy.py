"""The studies around a base profile: `accuracy` (what each fidelity knob costs in time and
what it changes) and `switches` (what each of the DEM's deviations from the paper's model
changes). One machinery, one rule for verdicts (pipeline.judge).

Every knob of a study's `ladder` is varied alone around its `base` profile; each point runs
the dry and wet case of every `pairs` entry, once per replicate of the point's profile
(packing seeds, paired by seed as in `all`). A point's error is measured against the finest
point of its own knob (largest drum, deepest slab, stiffest particles, smallest timestep,
most revolutions, the bridge model); knobs without an order of fineness (cohesion, seed, the
model switches) are measured against the base. Another seed changes nothing but the random
packing: its difference from the base is the noise floor any other error must beat.
`combos` adds points that change several knobs at once (drum size together with the cohesion
rule answers the accuracy study's question); they are measured against the base too. Runs
whose scene is identical to another point's (a dry case under a capillary knob) are simulated
once; a run the point's profile cannot afford (scene.not_simulated) is never built, and its
pair is reported `unresolved`.
"""
from __future__ import annotations

import copy
import gzip
import json
import math
from dataclasses import dataclass
from pathlib import Path

from . import config, flow, pipeline
from .config import Config
from .engines import GuardTripped
from .phase import classify_case
from .records import read_json, write_csv, write_json
from .scene import derive, not_simulated

# which way is finer for each ordered knob: +1 larger is finer, -1 smaller is finer
FINER = {"drum_diameter_in_large_d": +1, "min_particles": +1, "slab_depth_in_large_d": +1,
         "youngs_modulus_Pa": +1, "timestep_fraction": -1, "steps_per_collision": +1,
         "revolutions": +1, "dumps_per_revolution": +1, "capillary": {"bridge": 1, "table": 0}}
BASE = "base"
COMBO = "combo"
NO_NUMBERS = ("failed", "unresolved")     # rows that carry no measurement


@dataclass
class Point:
    name: str
    knob: str | None          # None for the base
    value: object
    cfg: Config
    study: str = "accuracy"   # config.STUDIES: whose pairs it runs
    combo: dict | None = None  # a combo point's knobs and values

    def value_knobs(self) -> list[str]:
        return list(self.combo or ({self.knob: self.value} if self.knob not in (None, COMBO) else {}))

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        return self.cfg.studies[self.study].pairs

    def runs(self) -> list[str]:
        """Every run of the point: each case of its pairs, once per replicate (seed order)."""
        return list(dict.fromkeys(run for pair in self.pairs for case in pair
                                  for run in self.cfg.replicates(case)))


def _label(v) -> str:
    return format(v, "g") if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def points(raw: dict, cfg: Config, study: str = "accuracy") -> dict[str, Point]:
    """Base and ladder points, each a Config whose profile is the base with one knob changed
    (profiles named '{study}-{point}'); the study's `common` knobs are set on every point.
    Every point runs exactly `revolutions`: a study compares knobs at one length (the length
    is a knob of its own), so the base's lengthening toward a plateau is off unless the
    study's `common` or a ladder value sets revolutions_cap."""
    st = cfg.studies[study]
    base_d = {str(k): v for k, v in raw["profiles"].items()}[st.base]     # parse names keys as strings
    base_d = {k: v for k, v in base_d.items() if k not in ("revolutions_cap", "revolutions_step")}

    def build(name, over):
        r = copy.deepcopy(raw)
        r["profiles"][name] = dict(base_d) | st.common | over
        return config.parse(r, name)

    out = {BASE: Point(BASE, None, None, build(f"{study}-{BASE}", {}), study)}
    for knob, values in st.ladder.items():
        for v in values:
            name = f"{knob}-{_label(v)}"
            out[name] = Point(name, knob, v, build(f"{study}-{name}", {knob: v}), study)
    for combo in st.combos:
        name = "+".join(f"{k}-{_label(v)}" for k, v in combo.items())
        value = " ".join(f"{k}={_label(v)}" for k, v in combo.items())
        out[name] = Point(name, COMBO, value, build(f"{study}-{name}", combo), study, dict(combo))
    return out


def scenes(pts: dict[str, Point]) -> dict[tuple[str, str], object]:
    """(point, run) -> its Scene, derived once for planning, packing checks and digests."""
    return {(name, run): derive(p.cfg, run) for name, p in pts.items() for run in p.runs()}


def runs(pts: dict[str, Point], scns: dict | None = None) -> dict[tuple[str, str], tuple[str, str]]:
    """(point, run) -> the (point, run) that really runs it: identical scenes run once. Runs
    the point's profile does not simulate (unresolved, scene.not_simulated) are left out."""
    first: dict[str, tuple[str, str]] = {}
    out = {}
    for key_ps, s in (scns or scenes(pts)).items():
        if not_simulated(pts[key_ps[0]].cfg, s):
            continue
        d = s.as_dict() | {"profile": None, "youngs_modulus_why": None}   # names and words are not physics
        key = json.dumps(d, sort_keys=True, default=str)
        out[key_ps] = first.setdefault(key, key_ps)
    return out


def sim_dir(root: Path, point: str, sim: str) -> Path:
    return Path(root) / point / "sims" / sim


def _finest(knob: str, candidates: list[Point], base: Point) -> Point:
    order = FINER.get(knob)
    if order is None:
        return base
    base_value = getattr(base.cfg.profile, _attr(knob))
    pool = [(p.value, p) for p in candidates] + [(base_value, base)]
    if isinstance(order, dict):
        return max(pool, key=lambda vp: order.get(vp[0], -1))[1]
    return max(pool, key=lambda vp: order * float(vp[0]))[1]


def _attr(knob: str) -> str:
    return {"youngs_modulus_Pa": "youngs_modulus"}.get(knob, knob)


def simulate_or_record(sim_dir, label: str, ranks: int | None = None, cfg=None) -> None:
    """A ladder point whose scene trips a guard is a finding (that scaling is not admissible),
    not a crash of the study: the guard's message is recorded in run.json instead of a result,
    and dump.txt.gz holds no frame. Any other engine error still fails the rule."""
    sim_dir = Path(sim_dir)
    try:
        pipeline.simulate(sim_dir, label, ranks, cfg)   # cfg: lengthened toward its plateau, if its profile caps
    except GuardTripped as err:
        scene = read_json(sim_dir / "scene.json")
        (sim_dir / pipeline.DUMP).unlink(missing_ok=True)     # may be a link to a finished run's frames
        (sim_dir / pipeline.DUMP).write_bytes(gzip.compress(b"", mtime=0))     # no frame, valid gzip
        write_json(sim_dir / "run.json", {"failed": str(err), "n_particles": scene["n_particles"],
                                      "digest": scene.get("digest"),
                                      "steps": scene["settle_steps"] + scene["rotate_steps"],
                                      "wall_s": None})        # the engine stopped early


def measure_or_record(cfg: Config, sim_dir, out) -> None:
    """is.json of a ladder point: the measurement, or the guard that refused the run."""
    sim_dir = Path(sim_dir)
    run = read_json(sim_dir / "run.json")
    if "failed" in run:
        write_json(out, {"failed": run["failed"], "n_particles": run["n_particles"]})
        return
    try:
        pipeline.measure(cfg, sim_dir, out)
    except GuardTripped as err:
        write_json(out, {"failed": str(err), "n_particles": run["n_particles"]})


def build(pts: dict[str, Point], run_map: dict, root: Path, out_csv: Path, out_md: Path,
          out_png: Path, scns: dict | None = None) -> list[dict]:
    """ladder.csv, ladder.md and the Pareto plot from finished runs (scns: the scenes the
    workflow already derived, to avoid deriving them again)."""
    scns = scns or scenes(pts)
    base = pts[BASE]
    measure = base.cfg.analysis.verdict_measure
    nan_numbers = dict.fromkeys(("IS_dry", "IS_dry_sem", "IS_wet", "IS_wet_sem", "change_pct", "change_sem",
                                 "difference", "difference_sem"), math.nan)

    def result(point, run):
        rp, rs = run_map[(point, run)]
        d = sim_dir(root, rp, rs)
        return read_json(d / "is.json"), read_json(d / "run.json")

    rows = []
    runs_of = {}          # (point, pair) -> the runs its row is made of
    for name, p in pts.items():
        for dry, wet in p.pairs:
            ph = classify_case(p.cfg.cases[wet])
            wet_scene = scns[(name, wet)]
            dry_runs, wet_runs = p.cfg.replicates(dry), p.cfg.replicates(wet)
            runs_of[(name, f"{dry}/{wet}")] = tuple(run_map.get((name, run)) for run in dry_runs + wet_runs)
            row = {
                "point": name, "knob": p.knob or BASE, "value": _label(p.value) if p.knob else "",
                "pair": f"{dry}/{wet}", "predicted_phase": ph.phase, "replicates": min(len(dry_runs), len(wet_runs)),
                # particles the scenes would hold (before packing, or when never built)
                "n_dry": round(config.estimated_particles(p.cfg.cases[dry], p.cfg.profile)),
                "n_wet": round(config.estimated_particles(p.cfg.cases[wet], p.cfg.profile)),
                "steps_dry": math.nan, "steps_wet": math.nan, "wall_s": math.nan,
                "cohesion_factor": wet_scene.cohesion_scale,
                "drum_diameter_mm": 2e3 * wet_scene.drum_radius, "failed": "", "reason": "",
                "observed": "", "regime_dry": "", "regime_wet": "", "angle_regime_dry": "",
                "angle_regime_wet": "", "rest_dry": "", "rest_wet": "", "continuous_wet": "",
            }
            unresolved = [f"{run}: {scns[(name, run)].unresolved}" for run in dry_runs + wet_runs
                          if (name, run) not in run_map]
            if unresolved:
                rows.append(row | nan_numbers | {"verdict": "unresolved", "reason": "; ".join(unresolved)})
                continue
            got = {run: result(name, run) for run in dry_runs + wet_runs}
            failed = [f"{run}: {i['failed']}" for run, (i, _) in got.items() if "failed" in i]
            if failed:
                rows.append(row | nan_numbers | {"verdict": "failed", "failed": "; ".join(failed)})
                continue
            walls = [r["wall_s"] for _, r in got.values()]
            dry_reps = [pipeline.replicate_summary(got[run][0]) for run in dry_runs]
            wet_reps = [pipeline.replicate_summary(got[run][0]) for run in wet_runs]
            # the protocol of `all` decides the verdict; the numbers stay whatever it says (the
            # error budget below is made of them)
            v = pipeline.judge(p.cfg.analysis, dry_reps, wet_reps, ph.phase)
            change = v["all_measures"].get(measure, {"change_pct": math.nan, "change_sem": math.nan})
            if v.get("difference") is None and change.get("dry_unmixed"):     # unjudged, dry bed mixed
                v = v | {"difference": change["difference"], "difference_sem": change["difference_sem"]}
            if v.get("difference") is not None:     # IS_dry - IS_wet: the change % is a ratio over noise
                change = {"change_pct": math.nan, "change_sem": math.nan}
            is_dry = pipeline.replicate_mean({"replicates": dry_reps}, measure)
            is_wet = pipeline.replicate_mean({"replicates": wet_reps}, measure)
            rows.append(row | {
                "n_dry": got[dry][0]["n_particles"], "n_wet": got[wet][0]["n_particles"],
                "steps_dry": got[dry][1]["steps"], "steps_wet": got[wet][1]["steps"],
                "wall_s": math.nan if None in walls else sum(walls),
                "IS_dry": _num(is_dry[0]), "IS_dry_sem": _num(is_dry[1]),
                "IS_wet": _num(is_wet[0]), "IS_wet_sem": _num(is_wet[1]),
                "change_pct": _num(change["change_pct"]), "change_sem": _num(change["change_sem"]),
                "observed": v.get("observed") or "", "verdict": v["verdict"], "reason": v.get("reason", ""),
                # the verdict's measure where the dry bed does not segregate (pipeline.judge)
                "difference": _num(v.get("difference")), "difference_sem": _num(v.get("difference_sem")),
                # the bed regime a verdict compares (flow.bed_regime), and its two pieces of evidence
                "regime_dry": _joined(dry_reps, "regime"), "regime_wet": _joined(wet_reps, "regime"),
                "angle_regime_dry": _joined(dry_reps, "angle_regime"),
                "angle_regime_wet": _joined(wet_reps, "angle_regime"),
                "rest_dry": ",".join(flow.rest_label(r["flow"].get("rest_fraction")) for r in dry_reps),
                "rest_wet": ",".join(flow.rest_label(r["flow"].get("rest_fraction")) for r in wet_reps),
                # each wet run by flow.flows_continuously, from the unrounded rest fraction
                "continuous_wet": ",".join("yes" if flow.flows_continuously(flow.regime_of(r["flow"])["angle_regime"],
                                                                            r["flow"].get("rest_fraction")) else "no"
                                           for r in wet_reps),
            })
    # error against the finest point of each knob that ran, pair by pair
    by = {(r["point"], r["pair"]): r for r in rows}
    for r in rows:
        ref = _reference(pts, pts[r["point"]].knob, by, r["pair"])
        ref_row = by[(ref.name, r["pair"])]
        r["reference"] = ref.name
        if r["verdict"] in NO_NUMBERS or ref_row["verdict"] in NO_NUMBERS:
            r |= dict.fromkeys(("err_change_pct", "err_change_sem", "err_IS_wet_rel", "err_IS_dry_rel"), math.nan)
            continue
        r["err_change_pct"] = abs(r["change_pct"] - ref_row["change_pct"])
        # the error is itself a difference of two noisy estimates: its sem says whether it is resolved
        # (zero when both rows are the same runs: a switch this pair cannot see, e.g. the wetting
        # rule of equal angles; otherwise the larger, unpaired, hypot of both sems)
        same = ref.name == r["point"] or runs_of[(r["point"], r["pair"])] == runs_of[(ref.name, r["pair"])]
        r["err_change_sem"] = 0.0 if same else math.hypot(r["change_sem"], ref_row["change_sem"])
        r["err_IS_wet_rel"] = abs(r["IS_wet"] - ref_row["IS_wet"]) / ref_row["IS_wet"]
        r["err_IS_dry_rel"] = abs(r["IS_dry"] - ref_row["IS_dry"]) / ref_row["IS_dry"]
    write_csv(rows, out_csv)
    _write_md(rows, pts, out_md, base_error_budget(rows, pts))
    _plot(rows, out_png)
    return rows


def _num(v) -> float:
    return math.nan if v is None else float(v)


def _reference(pts: dict[str, Point], knob: str | None, by: dict, pair: str) -> Point:
    """The finest point of the knob whose pair ran (a failed point cannot be a reference)."""
    base = pts[BASE]
    if knob in (None, COMBO):
        return base
    ran = [q for q in pts.values() if q.knob == knob and by[(q.name, pair)]["verdict"] not in NO_NUMBERS]
    return _finest(knob, ran, base)


def base_error_budget(rows, pts) -> list[dict]:
    """What the base profile carries, knob by knob: its change % against each knob's finest
    point, and the quadrature sum over knobs (the knobs are varied alone, so this assumes
    their errors add independently)."""
    base = pts[BASE]
    by = {(r["point"], r["pair"]): r for r in rows}
    out = []
    for pair in dict.fromkeys(r["pair"] for r in rows):
        b = by[(BASE, pair)]
        parts = []
        if b["verdict"] in NO_NUMBERS:
            out.append({"pair": pair, "knob": "all (quadrature)", "finest": "", "change_base": math.nan,
                        "change_finest": math.nan, "err": math.nan, "err_sem": math.nan})
            continue
        for knob in dict.fromkeys(p.knob for p in pts.values() if p.knob not in (None, COMBO)):
            ref = _reference(pts, knob, by, pair)
            if ref.name == BASE:
                continue
            f = by[(ref.name, pair)]
            parts.append({"pair": pair, "knob": knob, "finest": ref.name,
                          "change_base": b["change_pct"], "change_finest": f["change_pct"],
                          "err": abs(b["change_pct"] - f["change_pct"]),
                          "err_sem": math.hypot(b["change_sem"], f["change_sem"])})
        total = math.sqrt(sum(p["err"] ** 2 for p in parts))
        out += parts + [{"pair": pair, "knob": "all (quadrature)", "finest": "", "change_base": b["change_pct"],
                         "change_finest": math.nan, "err": total, "err_sem": math.nan}]
    return out


def _joined(reps: list[dict], key: str) -> str:
    """One flow field (flow.regime_of: regime or angle_regime) of every replicate, comma-joined."""
    return ",".join(flow.regime_of(r["flow"])[key] for r in reps)


def answer_right(point_rows) -> bool:
    """The paper's claim at this point: the E pair more segregated, the M pair more mixed, both
    beyond uncertainty."""
    ok = [r["verdict"] == "agree" for r in point_rows if r["predicted_phase"] in ("M", "E")]
    return bool(ok) and all(ok) and {r["predicted_phase"] for r in point_rows} >= {"M", "E"}


COHESION_KNOBS = {"cohesion_rule", "cohesion_scale", "bond_number_cap"}


PRIMARY_CRITERIA = {
    # fixed and committed (b7ab163) before the study's runs: every wet run `rolling` by the angle test
    "angle": "every wet run rolling by the surface-angle test (flow.angle_regime)",
    # fixed at stop 19 after the angle test's answer (none: 5b is indeterminate at every point)
    # and before any rest fraction of the study's runs was computed
    "continuous": "every wet run flowing continuously (flow.flows_continuously: never at rest, not slumping)",
}


def _rolls(r: dict, criterion: str) -> bool:
    if r["verdict"] in NO_NUMBERS or not r["regime_wet"]:
        return False                       # a pair without numbers has no regime to read
    if criterion == "angle":
        return set(r["angle_regime_wet"].split(",")) == {"rolling"}
    return set(r["continuous_wet"].split(",")) == {"yes"}


def flow_primary(rows, pts, criterion: str = "angle") -> str | None:
    """The cohesion study's selection, blind to IS and verdicts: of the points that vary
    cohesion (and the base, full cohesion), the one of strongest cohesion at which every wet
    run of every pair rolls by `criterion` (PRIMARY_CRITERIA; a pair without numbers
    disqualifies its point); None when no point qualifies. Cohesion is compared by the
    geometric mean of the points' surface-tension factors over the pairs."""
    best = None
    for name, p in pts.items():
        mine = [r for r in rows if r["point"] == name]
        if not mine or not (p.knob is None or set(p.value_knobs()) & COHESION_KNOBS):
            continue
        if not all(_rolls(r, criterion) for r in mine):
            continue
        if min(r["cohesion_factor"] for r in mine) <= 0:
            continue                       # no cohesion at all is no candidate for a cohesion rule
        strength = math.exp(sum(math.log(r["cohesion_factor"]) for r in mine) / len(mine))
        if best is None or strength > best[0]:
            best = (strength, name)
    return best and best[1]


def _write_md(rows, pts, path, budget):
    lines = ["| point | pair | phase | K | N wet | wall s | IS dry | IS wet | change % | verdict | regime dry/wet | "
             "rest fraction dry/wet | err change % |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["verdict"] in NO_NUMBERS:
            why = r["failed"] or r["reason"]
            lines.append(f"| {r['point']} | {r['pair']} | {r['predicted_phase']} | {r['replicates']} | {r['n_wet']} | "
                         f"{r['wall_s']:.0f} | | | | **{r['verdict']}**: {why} | | | |")
            continue
        lines.append(f"| {r['point']} | {r['pair']} | {r['predicted_phase']} | {r['replicates']} | {r['n_wet']} | "
                     f"{r['wall_s']:.0f} | "
                     f"{r['IS_dry']:.3f} +- {r['IS_dry_sem']:.3f} | {r['IS_wet']:.3f} +- {r['IS_wet_sem']:.3f} | "
                     + (f"{r['change_pct']:+.1f} +- {r['change_sem']:.1f}"
                        if math.isnan(r.get("difference", math.nan)) else
                        f"IS dry - wet: {r['difference']:+.3f} +- {r['difference_sem']:.3f} (the dry bed is mixed)")
                     + f" | {r['verdict']} | "
                     f"{r['regime_dry']}/{r['regime_wet']} | {r.get('rest_dry', '')}/{r.get('rest_wet', '')} | "
                     f"{r['err_change_pct']:.1f} +- {r['err_change_sem']:.1f} |")
    right = [name for name in pts if answer_right([r for r in rows if r["point"] == name])]
    lines += ["", "Points where the E pair comes out more segregated wet AND the M pair more mixed, "
              f"both beyond {pts[BASE].cfg.analysis.verdict_sigma:g} combined sems: "
              + (", ".join(right) if right else "none")]
    if any(set(p.value_knobs()) & COHESION_KNOBS for p in pts.values()):
        for criterion, what in PRIMARY_CRITERIA.items():
            primary = flow_primary(rows, pts, criterion)
            lines += ["", f"Primary cohesion by the flow criterion `{criterion}` (reads only the wet runs' "
                      f"flow, never IS): the strongest cohesion with {what}: "
                      + (f"**{primary}**" if primary else "**none** (full cohesion stays the primary)")]
    floor = [r for r in rows if r["knob"] == "seed"]
    if floor:
        lines += ["", "Noise floor (the base with another seed, nothing else changed): "
                  + "; ".join(f"{r['point']} {r['pair']} differs by {r['err_change_pct']:.1f} "
                              f"+- {r['err_change_sem']:.1f} points of change %" for r in floor)
                  + ". Errors below this are not resolved by the study."]
    if not any(p.knob in FINER for p in pts.values()):      # switches: each is its own reference's change
        Path(path).write_text("\n".join(lines + ["", "No knob here has a finer end: `err change %` is each "
                                                  "point's change against the base's, with its sem."]) + "\n")
        return
    lines += ["", "Error the base profile carries, knob by knob (change % at the base against the knob's "
              "finest point; the error's own sem says whether it is resolved):", "",
              "| pair | knob | finest point | change % base | change % finest | error % |", "|---|---|---|---|---|---|"]
    for b in budget:
        fin = "" if math.isnan(b["change_finest"]) else f"{b['change_finest']:+.1f}"
        err = f"{b['err']:.1f}" + ("" if math.isnan(b["err_sem"]) else f" +- {b['err_sem']:.1f}")
        lines.append(f"| {b['pair']} | {b['knob']} | {b['finest']} | {b['change_base']:+.1f} | {fin} | {err} |")
    Path(path).write_text("\n".join(lines) + "\n")


def _plot(rows, path):
    from .report import figure
    fig, ax = figure(figsize=(7.0, 4.5))
    markers = "osD^v<>pP*X"
    knobs = list(dict.fromkeys(r["knob"] for r in rows))
    pairs = list(dict.fromkeys(r["pair"] for r in rows))
    for k, knob in enumerate(knobs):
        colour = f"C{k % 10}"
        for j, pair in enumerate(pairs):
            sel = [r for r in rows if r["knob"] == knob and r["pair"] == pair]
            ax.errorbar([r["wall_s"] for r in sel], [r["err_change_pct"] for r in sel],
                        yerr=[r["err_change_sem"] for r in sel], fmt=markers[k % len(markers)],
                        color=colour, mfc=colour if j == 0 else "white", ms=6, capsize=2, lw=0.8,
                        label=f"{knob} ({pair})")
    ax.set_xscale("log")
    ax.set_xlabel("wall time of the dry + wet pair (s, one core each)")
    ax.set_ylabel("|change % - change % at the knob's finest point|")
    ax.set_title("error against cost, one marker per knob (filled: first pair, open: second)", fontsize=9)
    ax.legend(fontsize=6, frameon=False, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
