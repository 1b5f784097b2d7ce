"""Verdicts: a wet bed is judged against its dry partner only when both flow alike."""
from granmix import verdict


def test_regime_mismatch_is_no_verdict_whatever_the_numbers():
    # clearly more mixed wet (15 sems apart), predicted M: it would "agree" if both rolled
    assert verdict.verdict(0.25, 0.01, 0.10, 0.01, "M", 2.0, ("rolling", "rolling"))["verdict"] == "agree"
    v = verdict.verdict(0.25, 0.01, 0.10, 0.01, "M", 2.0, ("rolling", "slumping"))
    assert v["verdict"] == "regime_mismatch" and v["observed"] is None
    assert "dry bed is rolling, the wet one slumping" in v["reason"]
    assert v["change_pct"] == 60.0                      # the change is still reported
    # and the other way round
    assert verdict.verdict(0.1, 0.005, 0.2, 0.005, "E", 2.0, ("slumping", "rolling"))["verdict"] == \
        "regime_mismatch"
    assert set(verdict.VERDICTS) == {"agree", "disagree", "inconclusive", "regime_mismatch", "not_stationary",
                                    "unresolved"}


def test_previous_protocol_is_radial_over_the_last_half():
    """Stop 8's rule, recomputed from stored series: only the last half counts, no regime gate."""
    import numpy as np
    rng = np.random.default_rng(3)
    dry = {"IS_radial": {"series": list(0.9 - 0.0 * np.arange(20) + rng.normal(0, 0.01, 20))}}
    dry["IS_radial"]["series"][:10] = [0.0] * 10                  # the first half is ignored
    wet = {"IS_radial": {"series": list(0.45 + rng.normal(0, 0.01, 20))}}
    v = verdict.previous_protocol(dry, wet, "M")
    assert v["verdict"] == "agree" and abs(v["change_pct"] - 50.0) < 3.0
    assert verdict.previous_protocol({"IS_radial": {"series": [None] * 4}}, wet, "M")["verdict"] == "inconclusive"
