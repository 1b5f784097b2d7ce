"""Do two contact kernels give the same drum? (#12: `granmix/contact` against `pair granular`)

The protocol, fixed before the candidate's runs were looked at:
- the same scene and packing seeds for both kernels (only `contact_style` differs), K
  replicates each;
- one fixed window for every run of both kernels: the frames from `from_fraction` of the run
  on (the second half by default). The detected plateau of each run would put each run's
  window elsewhere and add that scatter to the difference; here both kernels are averaged
  over the same revolutions, so a transient that both share compares alike;
- the measures a user reads off a drum: the floor-corrected IS the shipped config judges by
  (IS_cells_corr),
  the radial IS, the surface angle and the wall following (pipeline.measure's series);
- per kernel and measure: the replicate mean with the larger of the between-seed standard
  error and the propagated in-run sem (stats.replicate_mean, as a verdict's uncertainty);
- the kernels are equivalent on a measure when the difference is within z combined
  uncertainties, and on a run set when every measure is and each
  packing seed flows in the same regime under both kernels (seed by seed: a bed whose
  replicates differ in regime under one kernel must differ alike under the other).
  z keeps the verdict's false-alarm rate for the whole table, not for each line: the verdict's
  n_sigma (2) is a two-sided rate alpha = 4.6 % for one comparison; a table of M comparisons
  would show M alpha false differences between identical kernels (0.55 for M = 12), so each
  is held to alpha / M (Bonferroni): z = 2.89 for M = 12 (family_sigma).
Known weakness: with K = 2 the between-seed standard error has one degree of freedom and is
compared to a normal quantile; where it sets the uncertainty (it exceeds the in-run sem),
the false-alarm rate is higher than stated. A pass is the safe direction of that error only
for a difference test: the kernels may differ by more than the table can see.
A pass says the kernels cannot be told apart at this resolution; the resolution (the
combined uncertainty) is printed beside it so that a pass on wide error bars reads as one."""
from __future__ import annotations

import math
from pathlib import Path
from statistics import NormalDist

from . import flow, stats, verdict
from .config import split_run
from .records import read_json

MEASURES = ("IS_cells_corr", "IS_radial_corr", "surface_angle_deg", "wall_following")


def family_sigma(n_sigma: float, comparisons: int) -> float:
    """z of one comparison among M that keeps the family-wise two-sided rate of n_sigma."""
    alpha = 2.0 * (1.0 - NormalDist().cdf(n_sigma))
    return NormalDist().inv_cdf(1.0 - alpha / (2.0 * max(1, comparisons)))


def window_start(isj: dict, from_fraction: float) -> int:
    """Index of the first frame at or past from_fraction of the run's revolutions."""
    revs = isj["revolution_series"]
    edge = from_fraction * isj["revolutions"]
    return next((k for k, r in enumerate(revs) if r >= edge - 1e-9), len(revs))


def run_values(isj: dict, from_fraction: float = 0.5) -> dict:
    """One run's measures over the fixed window: {measure: (mean, sem)} and its regime."""
    t0 = window_start(isj, from_fraction)
    out = {}
    for name in MEASURES:
        if name.endswith("_corr"):
            raw = name.removesuffix("_corr")
            r = stats.asymptotic_corrected(isj[raw]["series"], isj[raw + "_floor"]["series"], t0)
        else:
            r = stats.asymptotic(isj[name][t0:], 1.0)
        out[name] = (r["mean"], r["sem"])
        if r["mean"] is None:
            raise ValueError(f"run {isj.get('run', '?')}: {name} has no finite value in the window")
    # the angle test, as this protocol was registered (stop 12): kept trees of earlier kernels have
    # no velocities' rest fraction, so the bed regime would compare two definitions
    out["regime"] = flow.angle_regime(isj["surface_angle_deg"][t0:])["angle_regime"]
    return out


def runs_of(folder, sim: str) -> list[dict]:
    """is.json of every replicate of `sim` in folder (sim, sim+r2, ...), in replicate order."""
    folder = Path(folder)
    found = [(split_run(p.name)[1], p) for p in folder.iterdir()
             if p.is_dir() and split_run(p.name)[0] == sim and (p / "is.json").is_file()]
    return [read_json(p / "is.json") for _, p in sorted(found)]


def compare_runs(reference: list[dict], candidate: list[dict], n_sigma: float,
                 from_fraction: float = 0.5) -> list[dict]:
    """One row per measure: both kernels' replicate means, the difference, its combined
    uncertainty and whether they agree; and a row for the flow regimes."""
    if not reference or not candidate:
        raise ValueError("compare_runs: need at least one run of each kernel")
    ref = [run_values(j, from_fraction) for j in reference]
    cand = [run_values(j, from_fraction) for j in candidate]
    rows = []
    for name in MEASURES:
        (m_r, u_r), (m_c, u_c) = (stats.replicate_mean([v[name][0] for v in side], [v[name][1] for v in side])
                                  for side in (ref, cand))
        comb = math.hypot(u_r or 0.0, u_c or 0.0) if (u_r is not None and u_c is not None) else None
        diff = m_c - m_r
        rows.append({"measure": name, "reference": m_r, "reference_u": u_r, "candidate": m_c,
                     "candidate_u": u_c, "difference": diff, "combined_u": comb,
                     "sigmas": (abs(diff) / comb if comb else None),
                     "equivalent": bool(comb is not None and abs(diff) <= n_sigma * comb)})
    regimes = ([v["regime"] for v in ref], [v["regime"] for v in cand])
    rows.append({"measure": "regime", "reference": ",".join(regimes[0]), "candidate": ",".join(regimes[1]),
                 "equivalent": verdict.regimes_agree(*regimes)})
    return rows


def compare_folders(reference_dir, candidate_dir, sims: list[str], n_sigma: float,
                    from_fraction: float = 0.5) -> list[dict]:
    """compare_runs for every sim at the family-wise z of all its comparisons (family_sigma),
    rows tagged with the sim, K of each side, N and the z used."""
    rows = []
    z = family_sigma(n_sigma, len(sims) * len(MEASURES))
    for sim in sims:
        ref, cand = runs_of(reference_dir, sim), runs_of(candidate_dir, sim)
        if not ref or not cand:
            side = reference_dir if not ref else candidate_dir
            raise FileNotFoundError(f"{side}: no finished run of {sim} (no {sim}/is.json)")
        tag = {"sim": sim, "K_reference": len(ref), "K_candidate": len(cand), "n_particles": ref[0]["n_particles"],
               "wall_s_reference": sum(j["wall_s"] for j in ref), "wall_s_candidate": sum(j["wall_s"] for j in cand),
               "z": z}
        rows += [tag | r for r in compare_runs(ref, cand, z, from_fraction)]
    return rows


def markdown(rows: list[dict], labels: tuple[str, str]) -> str:
    """The table a reader checks: per sim and measure, both kernels, difference and verdict."""
    f = lambda v, u: "-" if v is None else (f"{v:.4g}" if u is None else f"{v:.4g} +- {u:.2g}")  # noqa: E731
    out = [f"| sim | K | measure | {labels[0]} | {labels[1]} | difference (sigmas) | equivalent |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["measure"] == "regime":
            out.append(f"| {r['sim']} | {r['K_reference']}/{r['K_candidate']} | regime | {r['reference']} | "
                       f"{r['candidate']} | | {'yes' if r['equivalent'] else 'NO'} |")
            continue
        sig = "" if r["sigmas"] is None else f" ({r['sigmas']:.1f})"
        out.append(f"| {r['sim']} | {r['K_reference']}/{r['K_candidate']} | {r['measure']} | "
                   f"{f(r['reference'], r['reference_u'])} | {f(r['candidate'], r['candidate_u'])} | "
                   f"{f(r['difference'], r['combined_u'])}{sig} | {'yes' if r['equivalent'] else 'NO'} |")
    return "\n".join(out) + "\n"
