"""Judge a wet case against its dry partner and the classifier's prediction."""
from __future__ import annotations

import math


def change_pct(is_dry: float, sem_dry: float | None, is_wet: float, sem_wet: float | None):
    """(IS_dry - IS_wet) / IS_dry * 100 and its propagated standard error."""
    change = (is_dry - is_wet) / is_dry * 100.0
    if sem_dry is None or sem_wet is None:
        return change, None
    rel = math.hypot(sem_wet / is_dry, is_wet * sem_dry / is_dry ** 2)
    return change, 100.0 * rel


VERDICTS = ("agree", "disagree", "inconclusive", "regime_mismatch", "not_stationary", "unresolved")


UNCLAIMED_REGIMES = ("indeterminate", "unknown")   # flow.regime claims no regime: on the threshold, or too few frames


def regimes_differ(a: str, b: str) -> bool:
    """Two beds flow differently: distinct regimes, neither unclaimed (flow.regime: a bed on
    the threshold, or with too few frames, is compatible with both)."""
    return a != b and a not in UNCLAIMED_REGIMES and b not in UNCLAIMED_REGIMES


def regimes_agree(a: list[str], b: list[str]) -> bool:
    """Two sets of runs flow alike seed by seed: as many, and no pair that differs."""
    return len(a) == len(b) and not any(regimes_differ(x, y) for x, y in zip(a, b))


def verdict(is_dry: float, sem_dry: float | None, is_wet: float, sem_wet: float | None,
            predicted: str, n_sigma: float, regimes: tuple[str, str] | None = None) -> dict:
    """agree / disagree only when dry and wet differ beyond n_sigma combined sems and both
    beds flow alike: the theory and the experiment are about rolling beds, and a wet bed that
    slumps against a dry one that rolls measures the change of regime, not of cohesion
    (`regime_mismatch`, whatever the numbers say). regimes = (dry, wet)."""
    change, change_sem = change_pct(is_dry, sem_dry, is_wet, sem_wet)
    out = {"change_pct": change, "change_sem": change_sem, "predicted_phase": predicted,
           "n_sigma": n_sigma}
    if regimes is not None and regimes_differ(*regimes):
        return out | {"observed": None, "verdict": "regime_mismatch",
                      "reason": f"the dry bed is {regimes[0]}, the wet one {regimes[1]}"}
    combined = None if sem_dry is None or sem_wet is None else math.hypot(sem_dry, sem_wet)
    return _decide(out, is_dry - is_wet, combined, predicted, n_sigma, "|IS_dry - IS_wet|", "combined sems")


def student_sigmas(n_sigma: float, dof: int | None) -> float:
    """The multiple of a standard error estimated with `dof` degrees of freedom that has the
    two-sided coverage of n_sigma normal sigmas (Student's t); n_sigma itself for dof None (a
    standard error known well: the in-run estimate from many frames). K = 2 seeds give one
    degree of freedom: 2 normal sigmas (95.4 %) are 14.0 of them."""
    if dof is None:
        return n_sigma
    from scipy.stats import norm, t
    return float(t.ppf(norm.cdf(n_sigma), dof))


def verdict_from_change(change: float, change_sem: float | None, predicted: str | None,
                        n_sigma: float, dof: int | None = None, decisive_sem: float | None = None,
                        what: str = "|change %|") -> dict:
    """agree / disagree when the change % (over paired replicates) excludes zero at the
    coverage of n_sigma normal sigmas of `decisive_sem` (default change_sem); a sem with dof
    degrees of freedom (the spread of K seeds: K - 1) is scaled by Student's t
    (student_sigmas); the sign says what the wet bed did."""
    k_sigma = student_sigmas(n_sigma, dof)
    noise = change_sem if decisive_sem is None else decisive_sem
    out = {"change_pct": change, "change_sem": change_sem, "predicted_phase": predicted, "n_sigma": n_sigma,
           "sem_dof": dof, "threshold_sigmas": k_sigma,
           "threshold_pct": None if noise is None else k_sigma * noise}
    return _decide(out, change, noise, predicted, k_sigma, what, "sigma of the change")


def decisive_term(spread: float | None, dof: int, propagated: float | None, n_sigma: float) -> tuple:
    """(sem, dof) whose threshold is the larger: the seeds' spread times Student's t with dof,
    or the propagated in-run sem times n_sigma. A verdict must clear both, so more uncertainty
    in either term can never turn an inconclusive pair into a verdict."""
    terms = [(student_sigmas(n_sigma, dof) * spread, spread, dof)] if spread is not None else []
    terms += [(n_sigma * propagated, propagated, None)] if propagated is not None else []
    if not terms:
        return None, None
    _, sem, d = max(terms, key=lambda t: t[0])
    return sem, d


def _decide(out: dict, signal: float, noise: float | None, predicted: str | None, n_sigma: float,
            what: str, unit: str) -> dict:
    """The shared rule: signal > 0 means more mixed wet (M), < 0 more segregated (E); no
    verdict within n_sigma of the noise, none without a noise estimate or a prediction."""
    if noise is None:
        return out | {"observed": None, "verdict": "inconclusive",
                      "reason": "no uncertainty: too few frames in the averaging window"}
    out["difference_sigmas"] = abs(signal) / noise if noise > 0 else math.inf
    if abs(signal) <= n_sigma * noise:
        return out | {"observed": None, "verdict": "inconclusive",
                      "reason": f"{what} = {abs(signal):.3g} <= {n_sigma:g} x {noise:.3g}"}
    observed = "M" if signal > 0 else "E"
    if predicted not in ("M", "E"):
        return out | {"observed": observed, "verdict": "inconclusive",
                      "reason": "the pair sits on the phase boundary: no prediction"}
    return out | {"observed": observed, "verdict": "agree" if observed == predicted else "disagree",
                  "reason": f"wet is {'more mixed' if signal > 0 else 'more segregated'} than dry "
                            f"by {abs(signal) / noise:.1f} {unit}"}


def previous_protocol(dry: dict, wet: dict, predicted: str | None, n_sigma: float = 2.0) -> dict:
    """The verdict of stop 8's protocol from the same runs, for the side-by-side table:
    IS_radial, mean over the last half of the frames (sem from its autocorrelation), no
    plateau test, no regime check, replicate 1 only."""
    from .stats import asymptotic
    d, w = (asymptotic(j["IS_radial"]["series"], 0.5) for j in (dry, wet))
    if d["mean"] in (None, 0) or w["mean"] is None:
        return {"verdict": "inconclusive", "change_pct": None, "change_sem": None}
    return verdict(d["mean"], d["sem"], w["mean"], w["sem"], predicted, n_sigma)
