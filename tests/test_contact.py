"""gran/hertz/history matched to the configured restitution: closed relation and a LAMMPS collision."""
import math

import numpy as np
import pytest

from granmix import contact
from granmix.engines import lammps
from conftest import two_body_box


def test_undamped_collision_is_elastic_and_damping_lowers_restitution():
    assert contact.restitution_of_G(1e-9) == pytest.approx(1.0, abs=1e-4)
    es = [contact.restitution_of_G(G) for G in (0.1, 0.3, 0.6, 1.0)]
    assert all(a > b for a, b in zip(es, es[1:]))
    assert contact.restitution_of_G(contact.G_for_restitution(0.6)) == pytest.approx(0.6, abs=1e-6)


def test_constants_are_hertz_mindlin_equivalents():
    E, nu = 1e6, 0.25
    h = contact.hertz_history_constants(E, nu, 0.6, 0.38e-3, 2500, 0.3)
    assert h["kn"] == pytest.approx(4 / 3 * E / (2 * (1 - nu ** 2)))          # 4/3 E*
    assert h["kt"] == pytest.approx(8 * (E / (2 * (1 + nu))) / (2 * (2 - nu)))  # 8 G*
    assert h["gamma_t"] == pytest.approx(0.5 * h["gamma_n"])


def _collide(tmp_path, pair_lines, r, rho, v):
    deck = two_body_box(1) + f"""create_atoms 1 single {-r - 1e-6:.10g} 0 0
create_atoms 1 single {r + 1e-6:.10g} 0 0
set type 1 diameter {2 * r:.10g} density {rho}
{pair_lines}
neighbor {0.5 * r:.6g} bin
velocity all set 0 0 0
group a id 1
group b id 2
velocity a set {v / 2} 0 0
velocity b set {-v / 2} 0 0
fix nve all nve/sphere
timestep 1e-7
variable vrel equal vx[2]-vx[1]
run 6000
print "VREL $(v_vrel:%.10g)"
"""
    (tmp_path / "in.c").write_text(deck)
    lammps.run(tmp_path / "in.c", tmp_path, label="collision")
    return float((tmp_path / "log.lammps").read_text().split("\nVREL ")[1].split()[0]) / v


@pytest.mark.engine
def test_hertz_history_collision_restitution_matches_granular(tmp_path):
    r, rho, E, nu, e, v = 0.38e-3, 2500.0, 1e6, 0.25, 0.6, 0.3
    h = contact.hertz_history_constants(E, nu, e, r, rho, v)
    old = (f"pair_style gran/hertz/history {h['kn']:.8g} {h['kt']:.8g} {h['gamma_n']:.8g} "
           f"{h['gamma_t']:.8g} 0.4 1\npair_coeff * *")
    new = (f"pair_style granular\npair_coeff * * hertz/material {E} {e} {nu} tangential mindlin NULL 1.0 0.4 "
           "damping coeff_restitution")
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    e_old = _collide(tmp_path / "a", old, r, rho, v)
    e_new = _collide(tmp_path / "b", new, r, rho, v)
    assert e_old == pytest.approx(e, abs=0.01)
    assert e_new == pytest.approx(e, abs=0.02)
