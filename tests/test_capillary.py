"""Willett bridge force, Lian rupture distance and the generated LAMMPS tables."""
import math

import numpy as np
import pytest

from granmix.capillary import BridgeLaw
from granmix.engines.lammps.deck import table_section


def law(Ri=0.4e-3, Rj=0.75e-3, th=20.0):
    return BridgeLaw(Ri, Rj, 0.072, math.cos(math.radians(th)))


def test_contact_force_is_bond_number_force():
    b = law()
    R = 2 * 0.4e-3 * 0.75e-3 / (1.15e-3)                     # 0.5217 mm
    assert b.R_eff == pytest.approx(R)
    assert b.contact_force == pytest.approx(2 * math.pi * R * 0.072 * math.cos(math.radians(20)))
    assert b.force(0.0) == pytest.approx(b.contact_force)
    assert b.force(-1e-5) == pytest.approx(b.contact_force)   # constant in overlap


def test_volume_and_rupture_by_hand():
    b = law()
    V = 1e-3 * 4 / 3 * math.pi * 0.75e-3 ** 3                  # 0.1 % of the larger sphere
    assert b.volume == pytest.approx(V)
    assert b.rupture_distance == pytest.approx((1 + math.radians(20) / 2) * V ** (1 / 3))


def test_willett_at_a_separation_by_hand():
    b = law()
    S = 20e-6
    Sp = S / 2 * math.sqrt(b.R_eff / b.volume)
    expect = b.contact_force / (1 + 2.1 * Sp + 10 * Sp * Sp)
    assert b.force(S) == pytest.approx(expect)
    assert b.force(b.rupture_distance * 1.0001) == 0.0


def test_rupture_work_matches_numerical_integral():
    b = law(0.25e-3, 1e-3, 60)
    S = np.linspace(0, b.rupture_distance, 200001)
    num = np.trapezoid(b.force(S), S)
    assert b.rupture_work() == pytest.approx(num, rel=1e-6)


def test_table_section_is_consistent():
    b = law()
    text, cut = table_section(b, "CAP_1_2", 500)
    lines = text.splitlines()
    assert lines[1] == "CAP_1_2"
    assert lines[2].startswith("N 500 R ")
    rows = np.array([[float(v) for v in ln.split()] for ln in lines[4:]])
    assert rows.shape == (500, 4)
    r, e, f = rows[:, 1], rows[:, 2], rows[:, 3]
    contact = 0.4e-3 + 0.75e-3
    assert cut == pytest.approx(contact + b.rupture_distance)
    assert r[-1] == pytest.approx(cut)
    inside = r < contact
    assert np.allclose(f[inside], -b.contact_force)           # attractive: negative in LAMMPS
    assert np.all(f <= 0)
    # F = -dE/dr along the table (central differences where F is smooth)
    mid = (r > contact + 0.1 * b.rupture_distance) & (r < contact + 0.9 * b.rupture_distance)
    assert mid.sum() > 20
    dEdr = np.gradient(e, r)
    assert np.allclose(-dEdr[mid], f[mid], rtol=2e-3)
    # depth of the well at contact equals the work to rupture
    assert -np.interp(contact, r, e) == pytest.approx(b.rupture_work(), rel=0.01)
