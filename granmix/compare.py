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


def verdict(is_dry: float, sem_dry: float | None, is_wet: float, sem_wet: float | None,
            predicted: str, n_sigma: float) -> dict:
    """agree / disagree only when dry and wet differ beyond n_sigma combined sems."""
    change, change_sem = change_pct(is_dry, sem_dry, is_wet, sem_wet)
    out = {"change_pct": change, "change_sem": change_sem, "predicted_phase": predicted,
           "n_sigma": n_sigma}
    if sem_dry is None or sem_wet is None:
        return out | {"observed": None, "verdict": "inconclusive",
                      "reason": "no uncertainty: too few frames in the averaging window"}
    combined = math.hypot(sem_dry, sem_wet)
    diff = is_dry - is_wet
    out["difference_sigmas"] = abs(diff) / combined if combined > 0 else math.inf
    if abs(diff) <= n_sigma * combined:
        return out | {"observed": None, "verdict": "inconclusive",
                      "reason": f"|IS_dry - IS_wet| = {abs(diff):.3g} <= {n_sigma:g} x {combined:.3g}"}
    observed = "M" if diff > 0 else "E"
    if predicted not in ("M", "E"):
        return out | {"observed": observed, "verdict": "inconclusive",
                      "reason": "the pair sits on the phase boundary: no prediction"}
    return out | {"observed": observed, "verdict": "agree" if observed == predicted else "disagree",
                  "reason": f"wet is {'more mixed' if diff > 0 else 'more segregated'} than dry "
                            f"by {abs(diff) / combined:.1f} combined sems"}
