"""Verdicts: a wet bed is judged against its dry partner only when both flow alike."""
import pytest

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


def test_a_sem_from_few_seeds_is_scaled_by_students_t():
    """The coverage of n normal sigmas, for a sem with dof degrees of freedom: with one (K = 2
    seeds) t's quantile is tan(pi (p - 1/2)), p = Phi(n) (the Cauchy distribution); many degrees
    approach n; an in-run sem (dof None) keeps n."""
    import math
    phi2 = 0.5 * (1 + math.erf(2 / math.sqrt(2)))                # Phi(2) = 0.97725
    assert verdict.student_sigmas(2.0, 1) == pytest.approx(math.tan(math.pi * (phi2 - 0.5)), rel=1e-9)
    assert verdict.student_sigmas(2.0, 1) == pytest.approx(13.97, abs=0.01)
    assert verdict.student_sigmas(2.0, 2) == pytest.approx(
        # t with 2 dof: quantile q = (2p - 1) sqrt(2 / (1 - (2p - 1)^2)) ... for p = Phi(2)
        (2 * phi2 - 1) * math.sqrt(2 / (4 * phi2 * (1 - phi2))), rel=1e-9)
    assert verdict.student_sigmas(2.0, 10 ** 6) == pytest.approx(2.0, abs=1e-4)
    assert verdict.student_sigmas(2.0, None) == 2.0
    # 45 +- 5 from two seeds' spread: 9 sigmas, short of 13.97; from in-run sems: agree
    assert verdict.verdict_from_change(45.0, 5.0, "M", 2.0, dof=1)["verdict"] == "inconclusive"
    assert verdict.verdict_from_change(45.0, 5.0, "M", 2.0)["verdict"] == "agree"
    assert verdict.verdict_from_change(75.0, 5.0, "M", 2.0, dof=1)["verdict"] == "agree"


def test_more_uncertainty_never_makes_a_verdict():
    """A verdict clears both thresholds: t(K - 1) x the seeds' spread and 2 x the in-run sem.
    Two seeds with changes 5 and 6 % (spread 0.5): whatever the in-run sem, 5.5 % never clears
    13.97 x 0.5 = 6.98, so a larger in-run sem (larger than the spread) cannot turn it into agree."""
    for prop in (0.05, 0.49, 0.535, 1.0, 2.0, 3.0):
        sem, dof = verdict.decisive_term(0.5, 1, prop, 2.0)
        v = verdict.verdict_from_change(5.5, max(0.5, prop), "M", 2.0, dof, sem)
        assert v["verdict"] == "inconclusive", (prop, v)
        assert v["threshold_pct"] == pytest.approx(max(13.97 * 0.5, 2 * prop), rel=1e-3)
    assert verdict.decisive_term(None, 0, 0.3, 2.0) == (0.3, None)                   # K = 1: in-run only
    assert verdict.decisive_term(0.5, 1, 4.0, 2.0) == (4.0, None)                    # 8.0 > 6.98
    assert verdict.decisive_term(None, 0, None, 2.0) == (None, None)


def test_the_regime_is_graded_by_the_spread_of_its_own_estimate():
    """flow.angle_regime claims rolling or slumping only when the threshold lies outside the 10-90 %
    angle range +- 2 of its bootstrap errors. For iid normal angles of sd s the range is
    2 z_0.9 s = 2.563 s, and its standard error 0.4 / (sqrt(n) phi(z_0.9)) s = 2.279 s / sqrt(n)
    (the asymptotic variance of two sample quantiles, derived in the comment below)."""
    # var(q_p) = p(1-p) / (n f^2), cov(q_.1, q_.9) = .1 x .1 / (n f^2): var(range) = .16 / (n f^2)
    import math
    import numpy as np
    from granmix import flow
    rng = np.random.default_rng(7)
    z90 = 1.2815515655446004
    phi = math.exp(-z90 ** 2 / 2) / math.sqrt(2 * math.pi)
    n = 4000
    a = 30.0 + rng.normal(size=n)
    assert flow.spread_error(a) == pytest.approx(0.4 / (math.sqrt(n) * phi), rel=0.2)
    t = flow.SLUMPING_SPREAD_DEG
    assert flow.angle_regime(30 + 0.5 * t / (2 * z90) * rng.normal(size=80))["angle_regime"] == "rolling"
    assert flow.angle_regime(30 + 2.0 * t / (2 * z90) * rng.normal(size=80))["angle_regime"] == "slumping"
    on = flow.angle_regime(30 + t / (2 * z90) * rng.normal(size=80))      # spread about the threshold
    assert on["angle_regime"] == "indeterminate"
    assert on["angle_spread_deg"] - 2 * on["angle_spread_err_deg"] <= t < on["angle_spread_deg"] + 2 * on["angle_spread_err_deg"]
    assert flow.angle_regime([30.0, 31.0, float("nan")])["angle_regime"] == "unknown"
    # a bed on the threshold is compatible with both regimes: no regime_mismatch hinges on it
    assert verdict.regimes_differ("rolling", "slumping") and not verdict.regimes_differ("unknown", "rolling")
    assert verdict.regimes_agree(["rolling", "indeterminate"], ["rolling", "slumping"])
    assert not verdict.regimes_agree(["rolling", "rolling"], ["rolling", "slumping"])
    assert not verdict.regimes_agree(["rolling"], ["rolling", "rolling"])
    assert not verdict.regimes_differ("indeterminate", "slumping") and not verdict.regimes_differ("rolling", "rolling")
    assert verdict.verdict(0.25, 0.01, 0.10, 0.01, "M", 2.0, ("indeterminate", "slumping"))["verdict"] == "agree"


def test_flowing_fraction_sees_a_bed_turning_with_the_drum_as_resting():
    """A bed in rigid rotation with the drum (v = omega (-y, x)) has no particle flowing,
    whatever omega; particles given an extra speed of twice the flowing threshold
    (FLOWING_SPEED sqrt(g d_large)) flow, those given half of it do not."""
    import math
    import numpy as np
    from granmix import flow
    rng = np.random.default_rng(3)
    n, omega, r = 400, 1.8, np.full(400, 1e-3)
    x, y = rng.uniform(-0.03, 0.03, n), rng.uniform(-0.03, 0.0, n)
    vx, vy = -omega * y, omega * x
    assert flow.flowing_fraction(x, y, vx, vy, r, omega) == 0.0
    u = flow.FLOWING_SPEED * math.sqrt(9.81 * 2e-3)          # the threshold speed, d_large = 2 mm
    angle = rng.uniform(0, 2 * math.pi, n)
    boost = np.where(np.arange(n) < 100, 2.0, 0.5) * u          # a quarter of the bed flows
    assert flow.flowing_fraction(x, y, vx + boost * np.cos(angle), vy + boost * np.sin(angle), r,
                                 omega) == pytest.approx(0.25)
    # the same bed judged against a drum turning the other way moves at 2 omega r: all flow
    assert flow.flowing_fraction(x, y, vx, vy, r, -omega) == pytest.approx(np.mean(2 * omega * np.hypot(x, y) > u))
    # rest fraction: frames below REST_FLOWING, unreadable frames ignored
    assert flow.rest_fraction([0.3, 0.0, 0.01, 0.25, None, float("nan")]) == pytest.approx(0.5)
    assert flow.rest_fraction([]) is None


def test_the_bed_regime_is_the_rest_fraction_with_the_angle_test_as_a_veto():
    """flow.bed_regime: a bed resting with the drum in more than REST_ROLLING of its frames
    slumps whatever the angle test says; one that never rests rolls unless the angle test is
    sure it slumps; without velocities the angle test's answer stands. flow.regime builds it
    from the series: 100 frames of which 6 (0.06 > 0.05) or 5 (0.05) have no flowing layer."""
    import numpy as np
    from granmix import flow
    assert flow.bed_regime("indeterminate", 0.30) == "slumping"     # wet 4i at full cohesion (stop 18)
    assert flow.bed_regime("indeterminate", 0.0) == "rolling"       # wet 5b under long_bond
    assert flow.bed_regime("rolling", 0.13) == "slumping"
    assert flow.bed_regime("slumping", 0.01) == "slumping"          # large avalanches without rest
    assert flow.bed_regime("indeterminate", None) == "indeterminate"
    t = flow.SLUMPING_SPREAD_DEG
    steady = list(30 + 0.1 * t * np.random.default_rng(1).normal(size=100))
    for resting, name in ((6, "slumping"), (5, "rolling")):
        flowing = [0.0] * resting + [0.3] * (100 - resting)
        r = flow.regime(steady, flowing)
        assert (r["regime"], r["angle_regime"], r["rest_fraction"]) == (name, "rolling", resting / 100)
    # a record kept from before stop 20 held the angle test under `regime`: read as such
    old = {"regime": "indeterminate", "rest_fraction": 0.30}
    assert flow.regime_of(old) == {"regime": "slumping", "angle_regime": "indeterminate", "rest_fraction": 0.30}
    new = {"regime": "rolling", "angle_regime": "indeterminate", "rest_fraction": 0.0}
    assert flow.regime_of(new) == new
