"""Classifier against Re values worked out by hand from the spec's closed forms.

cos 20 = 0.9396926, cos 50 = 0.6427876, cos 60 = 0.5, cos 70 = 0.3420201.
Re1 = (b+1)/2 * l/min(l,1) * min(ab^3,1)/(ab^3), Re2 = (b+1)/(2b) / min(l,1) * min(ab^3,1).
"""
import math

import pytest

from granmix import config, phase
from granmix.config import DEG, MM, G_CM3

L_20_60 = 0.9396926 / 0.5          # 1.879385
L_60_20 = 0.5 / 0.9396926          # 0.532089

# case: (Re1, Re2, phase), each worked by hand:
HAND = {
    # b = 1, a = 1: Re1 = l = 1.879385, Re2 = 1/min(l,1) = 1
    "3b": (1.879385, 1.0, "E"),
    # b = 0.25, ab^3 = 0.015625: Re1 = 0.625 l / min(l,1), Re2 = 2.5 * 0.015625 / min(l,1)
    "4d": (0.625 * L_20_60, 0.0390625, "E"),
    "4g": (0.625, 0.0390625, "M"),
    "4j": (0.625, 0.0390625 / L_60_20, "M"),
    # b = 0.4/0.75 = 0.533333, ab^3 = 0.151704: (b+1)/2 = 0.766667, (b+1)/(2b) = 1.4375
    "4e": (0.766667 * L_20_60, 1.4375 * 0.151704, "E"),
    "4h": (0.766667, 1.4375 * 0.151704, "M"),
    "4k": (0.766667, 1.4375 * 0.151704 / L_60_20, "M"),
    # b = 0.75, ab^3 = 0.421875: (b+1)/2 = 0.875, (b+1)/(2b) = 1.166667
    "4f": (0.875 * L_20_60, 1.166667 * 0.421875, "E"),
    "4i": (0.875, 1.166667 * 0.421875, "M"),
    "7b": (0.875, 1.166667 * 0.421875, "M"),
    "4l": (0.875, 1.166667 * 0.421875 / L_60_20, "M"),
    # a = 0.56, b = 0.9, ab^3 = 0.40824; l = cos50/cos70 = 1.879385 for 5b; 7d has 20/60
    "5b": (0.95 * 0.6427876 / 0.3420201, 1.9 / 1.8 * 0.40824, "E"),
    "7d": (0.95 * L_20_60, 1.9 / 1.8 * 0.40824, "E"),
}


def _classify_case(cfg, name):
    c = cfg.cases[name]
    p1, p2 = c.particles
    return phase.classify(p1.radius, p2.radius, p1.density, p2.density, p1.contact_angle,
                          p2.contact_angle, gamma=c.liquid.surface_tension)


@pytest.mark.parametrize("case", sorted(HAND))
def test_every_wet_case_of_table_one(raw, case):
    cfg = config.parse(raw)
    res = _classify_case(cfg, case)
    re1, re2, ph = HAND[case]
    assert res.Re1 == pytest.approx(re1, rel=2e-6)
    assert res.Re2 == pytest.approx(re2, rel=2e-6)
    assert res.phase == ph
    assert res.critical_Re == pytest.approx(max(re1, re2) if ph == "E" else min(re1, re2), rel=2e-6)


def test_all_wet_cases_are_covered(raw):
    assert set(config.parse(raw).wet_cases()) == set(HAND)


def test_bond_numbers_by_hand_for_4d():
    # Bo11 = 3 g R cos / (2 g R^2 rho) with R = 0.25 mm: 3*0.072*cos20 / (2*9.81*(0.25e-3)^2*2500)
    res = phase.classify(0.25 * MM, 1.0 * MM, 2500, 2500, 20 * DEG, 60 * DEG)
    assert res.Bo11 == pytest.approx(3 * 0.072 * 0.9396926 / (2 * 9.81 * 0.25e-3 ** 2 * 2500), rel=1e-6)
    # Bo22 uses R = 1 mm, cos 60
    assert res.Bo22 == pytest.approx(3 * 0.072 * 0.5 / (2 * 9.81 * 1e-3 ** 2 * 2500), rel=1e-6)
    # Bo12: R_e = 2*0.25*1/1.25 = 0.4 mm, min cos = 0.5, lighter = small: R^3 rho = (0.25e-3)^3 * 2500
    assert res.Bo12 == pytest.approx(3 * 0.072 * 0.4e-3 * 0.5 / (2 * 9.81 * 0.25e-3 ** 3 * 2500), rel=1e-6)
    assert res.Re1 == pytest.approx(res.Bo11 / res.Bo12)


def test_relabels_when_particle_one_is_larger():
    a = phase.classify(0.25e-3, 1e-3, 2500, 1400, 20 * DEG, 60 * DEG)
    b = phase.classify(1e-3, 0.25e-3, 1400, 2500, 60 * DEG, 20 * DEG)
    assert b.relabelled and not a.relabelled
    assert b.Re1 == pytest.approx(a.Re1) and b.Re2 == pytest.approx(a.Re2) and b.phase == a.phase


def test_equal_sizes_do_not_depend_on_labelling():
    """beta = 1: swapping the labels maps lambda -> 1/lambda and swaps Re1, Re2."""
    a = phase.classify(0.4e-3, 0.4e-3, 2500, 2500, 20 * DEG, 60 * DEG)
    b = phase.classify(0.4e-3, 0.4e-3, 2500, 2500, 60 * DEG, 20 * DEG)
    assert a.lam == pytest.approx(1 / b.lam)
    assert (a.Re1, a.Re2) == pytest.approx((b.Re2, b.Re1))
    assert a.phase == b.phase == "E"


def test_closed_form_matches_bond_ratios_on_a_grid():
    for alpha in (0.3, 0.56, 1.0, 1.78, 4.0):
        for beta in (0.2, 0.5, 0.8, 1.0):
            for th1 in (0, 20, 45, 70, 85):
                for th2 in (0, 30, 60, 80):
                    res = phase.classify(beta * 1e-3, 1e-3, alpha * 2500, 2500, th1 * DEG, th2 * DEG)
                    re1, re2 = phase.re_closed_form(alpha, beta, res.lam)
                    assert res.Re1 == pytest.approx(re1, rel=1e-9)
                    assert res.Re2 == pytest.approx(re2, rel=1e-9)


def test_boundaries_of_the_m_band():
    """alpha*beta^3 < 1: M exactly when alpha(b^3+b^2)/2 < lambda < 2/(1+b)."""
    alpha, beta = 1.0, 0.5
    lo, hi = alpha * (beta ** 3 + beta ** 2) / 2, 2 / (1 + beta)
    for lam, expect in ((lo * 0.98, "E"), (lo * 1.02, "M"), (hi * 0.98, "M"), (hi * 1.02, "E")):
        assert phase.phase_of(*phase.re_closed_form(alpha, beta, lam)) == expect
    # alpha*beta^3 > 1: always E
    for lam in (0.1, 1.0, 3.0):
        assert phase.phase_of(*phase.re_closed_form(10.0, 0.9, lam)) == "E"


def test_rejects_non_wetting_angles():
    with pytest.raises(ValueError):
        phase.classify(1e-3, 1e-3, 2500, 2500, math.pi / 2, 0.1)


def test_report_phase_grid_matches_the_classifier():
    from granmix.report import phase_grid
    for alpha in (0.56, 1.0, 1.78):
        B, L, remax, m_mask = phase_grid(alpha, n=40)
        for k in range(0, 40, 7):
            for m in range(0, 40, 5):
                re1, re2 = phase.re_closed_form(alpha, B[k, m], L[k, m])
                assert remax[k, m] == pytest.approx(max(re1, re2))
                assert m_mask[k, m] == (phase.phase_of(re1, re2) == "M")
