"""fix granmix/drum, the rotating drum wall, against its reference: fix wall/gran/region on a
rotating region cylinder (the wall of contact_style granular), step by step in a turning drum
of a 1.33:1 and a 4:1 mixture, on 1 and 2 ranks, across a restart, and the restitution of a
sphere hitting the wall in closed form."""
import math

import numpy as np
import pytest

from granmix.engines import lammps

from granmix.engines.lammps import plugin
from conftest import sphere_deck_head
from test_contact_kernel import _frames, _worst, restart_head, DT, E, MIXTURES, MU, NU

pytestmark = pytest.mark.engine

R_DRUM, OMEGA, WALL_MU = 0.003, 6.0, 0.6        # 3 mm drum at 6 rad/s: the wall moves at 18 mm/s
SLOTS = 40


@pytest.fixture(scope="module")
def plugin_path():
    return plugin.build()


def _wall(kind, e, omega=OMEGA, t0=0.0):
    """The drum wall: the region reference ("ref") or fix granmix/drum ("drum"), turning at
    omega from time t0 on."""
    if kind == "ref":
        return (f'variable theta equal "{omega}*(time-{t0})*(time>{t0})"\n'
                f"region drum cylinder z 0 0 {R_DRUM} INF INF side in open 1 open 2 rotate v_theta 0 0 0 0 0 1\n"
                f"fix wall all wall/gran/region granular hertz/material {E} {e} {NU} tangential mindlin NULL 1.0 "
                f"{WALL_MU} damping coeff_restitution region drum\n")
    return f"fix wall all granmix/drum {R_DRUM} {E} {e} {NU} {WALL_MU} rotate {omega} {t0}\n"


def _place_in_drum(r1, r2, n1, n2, depth, seed=5):
    """create_atoms lines for n1 + n2 non-overlapping spheres inside the drum (periodic in z)."""
    rng = np.random.default_rng(seed)
    placed, lines = [], []
    for t, r, n in ((1, r1, n1), (2, r2, n2)):
        while sum(1 for q in placed if q[0] == t) < n:
            p = rng.uniform([-R_DRUM, -R_DRUM, 0.0], [R_DRUM, R_DRUM, depth])
            if math.hypot(p[0], p[1]) > R_DRUM - r:
                continue
            gap = [p - q[1] for q in placed]
            for g in gap:
                g[2] -= depth * np.round(g[2] / depth)
            if any(np.linalg.norm(g) < r + q[2] for g, q in zip(gap, placed)):
                continue
            placed.append((t, p, r))
            lines.append(f"create_atoms {t} single {p[0]:.9g} {p[1]:.9g} {p[2]:.9g}")
    return "\n".join(lines)


def _drum_body(kind, plugin_path, radii, e, depth, atoms):
    """A drum deck up to its output: box, atoms of two sizes, granmix/contact, the wall of
    `kind`, gravity and integration."""
    return sphere_deck_head("f f p") + f"""region box block {-1.1 * R_DRUM} {1.1 * R_DRUM} {-1.1 * R_DRUM} {1.1 * R_DRUM} 0 {depth}
create_box 2 box
{atoms}
set type 1 diameter {2 * radii[0]}
set type 2 diameter {2 * radii[1]}
set type 1 density 2500
set type 2 density 2500
fix contacts all property/atom i2_contact {SLOTS} d2_shear {3 * SLOTS} ghost no
plugin load {plugin_path}
pair_style granmix/contact {SLOTS}
pair_coeff * * {E} {e} {NU} {MU}
neighbor 0.00012 bin
neigh_modify delay 0 every 1 check yes
{_wall(kind, e)}fix g all gravity 9.81 vector 0 -1 0
fix nve all nve/sphere
timestep {DT}
"""


def _drum(kind, plugin_path, radii, steps, e=0.5, extra="", dump_every=500):
    """A loose 1.33:1 or 4:1 mixture falls to the bottom of a turning drum and is carried up the
    wall: contacts with the wall start, slide, stick and end while the wall turns."""
    r1, r2 = radii
    depth = 4 * r1
    n2 = 30 if r2 > 0.00015 else 90
    return f"""{_drum_body(kind, plugin_path, (r1, r2), e, depth, _place_in_drum(r1, r2, 30, n2, depth))}thermo 5000
{extra}dump d all custom {dump_every} forces.txt id fx fy fz tqx tqy tqz
dump_modify d sort id format float %.15g
run {steps}
"""


def _run(tmp_path, name, deck, ranks=1):
    d = tmp_path / name
    d.mkdir()
    (d / "in.x").write_text(deck)
    lammps.run(d / "in.x", d, ranks=ranks, label=name)
    return d


def _on_the_wall(kind, plugin_path, radii, steps, e=0.5):
    """Twelve spheres of both sizes, each in its own layer of a periodic slab (they never touch
    each other), released 20 um above the wall of the turning drum at angles from -60 to +60
    degrees about its bottom: they land, are carried up the wall while static friction holds,
    then slide and roll back, each on its own. One sphere and a wall make no chaotic system, so
    two codes that agree stay together to rounding over the whole run."""
    lines, z = [], 0.0
    for k in range(12):
        r = radii[k % 2]
        z += 2.5 * max(radii)
        phi = math.radians(-60 + 120 * k / 11)
        rho = R_DRUM - r - 2e-5
        lines.append(f"create_atoms {k % 2 + 1} single {rho * math.sin(phi):.12g} {-rho * math.cos(phi):.12g} {z:.12g}")
    depth = z + 2.5 * max(radii)
    atoms = "\n".join(lines)
    return f"""{_drum_body(kind, plugin_path, radii, e, depth, atoms)}dump d all custom 1000 forces.txt id fx fy fz tqx tqy tqz
dump_modify d sort id format float %.15g
run {steps}
"""


@pytest.mark.parametrize("mixture", list(MIXTURES))
def test_drum_wall_gives_the_forces_of_the_turning_region(tmp_path, plugin_path, mixture):
    """Step by step the forces and torques of fix wall/gran/region on a rotating region cylinder
    with the same contact law, to 1e-9 of the largest, over 40,000 steps in which every sphere
    lands, sticks, is carried, slides and rolls on the turning wall. (The region's wall
    velocity is its finite-difference angular velocity, omega to rounding; its -2R radius
    enters R*; its lever arm of the tangential force is the sphere's radius.)"""
    steps = 40000
    ref = _frames(_run(tmp_path, "ref", _on_the_wall("ref", plugin_path, MIXTURES[mixture], steps)) / "forces.txt")
    new = _frames(_run(tmp_path, "drum", _on_the_wall("drum", plugin_path, MIXTURES[mixture], steps)) / "forces.txt")
    assert sorted(ref) == sorted(new) == list(range(0, steps + 1, 1000))
    for step in (steps // 2, steps):                # every sphere on the wall, with friction
        assert np.count_nonzero(np.abs(ref[step][:, 4:7]).max(axis=1) > 0) == 12
    for step in ref:
        f, t = _worst(ref[step], new[step])
        assert f < 1e-9 and t < 1e-9, f"step {step}: force error {f:.2e}, torque error {t:.2e}"


def test_the_wall_drags_the_bed_the_way_it_turns(tmp_path, plugin_path):
    """Counter-clockwise about +z (as the region's rotate): the bed's centre of mass moves to
    +x, up the rising side, and the atoms at the wall move with it (v . (-y, x) > 0)."""
    deck = _drum("drum", plugin_path, MIXTURES["1.33:1"], 30000, dump_every=30000).replace(
        "dump d all custom 30000 forces.txt id fx fy fz tqx tqy tqz",
        "dump d all custom 30000 forces.txt id x y vx vy")
    pos = _frames(_run(tmp_path, "turn", deck) / "forces.txt")[30000]
    x, y, vx, vy = pos[:, 1], pos[:, 2], pos[:, 3], pos[:, 4]
    assert x.mean() > 0.1 * R_DRUM
    at_wall = np.hypot(x, y) > 0.8 * R_DRUM
    assert (vx * -y + vy * x)[at_wall].mean() > 0


@pytest.mark.parametrize("e", [0.3, 0.6, 0.9])
def test_a_sphere_hitting_the_wall_rebounds_with_the_configured_restitution(tmp_path, plugin_path, e):
    """A free sphere (0.4 mm) flies at 0.05 m/s onto the wall of a drum at rest, no gravity: its
    rebound speed over its approach speed is the configured restitution within 2 % (the
    Hertz damping d(e) of the pair law, with the wall's infinite mass), and the same as the
    region wall's to rounding."""
    r, v = 0.0004, 0.05
    got = {}
    for kind in ("ref", "drum"):
        deck = sphere_deck_head("f f p") + f"""region box block {-1.1 * R_DRUM} {1.1 * R_DRUM} {-1.1 * R_DRUM} {1.1 * R_DRUM} 0 0.002
create_box 1 box
create_atoms 1 single {R_DRUM - r - 2e-6} 0 0.001
set atom 1 diameter {2 * r} density 2500
velocity all set {v} 0 0
plugin load {plugin_path}
pair_style zero 0.001
pair_coeff * *
{_wall(kind, e, omega=0.0)}fix nve all nve/sphere
timestep 1e-7
variable vx equal vx[1]
run 20000
print "RESULT ${{vx}}"
"""
        d = _run(tmp_path, kind, deck)
        line = [w for w in (d / "log.lammps").read_text().splitlines() if w.startswith("RESULT")][-1]
        got[kind] = -float(line.split()[1]) / v
    assert got["drum"] == pytest.approx(e, rel=0.02)
    assert got["drum"] == pytest.approx(got["ref"], rel=1e-9)


def test_two_ranks_give_the_wall_forces_of_one(tmp_path, plugin_path):
    """The drum split in x on 2 ranks: atoms carry their wall history when they change rank;
    the forces are the serial run's to rounding."""
    one = _frames(_run(tmp_path, "one", _drum("drum", plugin_path, MIXTURES["4:1"], 8000)) / "forces.txt")
    two = _frames(_run(tmp_path, "two", "processors 2 1 1\n" + _drum("drum", plugin_path, MIXTURES["4:1"], 8000),
                       ranks=2) / "forces.txt")
    assert sorted(one) == sorted(two)
    for step in one:
        f, t = _worst(one[step], two[step])
        assert f < 1e-9 and t < 1e-9, f"step {step}: force error {f:.2e}, torque error {t:.2e}"


def test_a_restart_brings_back_every_wall_contact(tmp_path, plugin_path):
    """Stop at step 8000 with the bed on the turning wall and write a restart; the forces of that
    state (run 0) before and after reading it back agree to rounding: the tangential
    displacements against the wall return with the atoms (fix granmix/drum re-stated with the
    same ID), and so does the wall's turning (omega, from t0 on)."""
    setup_dump = ("undump d\ndump s all custom 1 setup.txt id fx fy fz tqx tqy tqz\n"
                  "dump_modify s sort id format float %.15g\nrun 0\n")
    radii = MIXTURES["1.33:1"]
    d1 = _run(tmp_path, "first", _drum("drum", plugin_path, radii, 8000) + "write_restart half.restart\n" + setup_dump)
    second = restart_head(plugin_path, "../first/half.restart", SLOTS) + f"""{_wall("drum", 0.5)}fix g all gravity 9.81 vector 0 -1 0
fix nve all nve/sphere
timestep {DT}
dump d all custom 1 forces.txt id fx fy fz tqx tqy tqz
dump_modify d sort id format float %.15g
{setup_dump}"""
    d2 = _run(tmp_path, "second", second)
    before, after = _frames(d1 / "setup.txt")[8000], _frames(d2 / "setup.txt")[8000]
    f, t = _worst(before, after)
    assert f < 1e-12 and t < 1e-12, f"force error {f:.2e}, torque error {t:.2e}"
    # and it was a state with wall contacts that carry tangential history
    without = _run(tmp_path, "fresh", second.replace(_wall("drum", 0.5), _wall("drum", 0.5).replace("fix wall", "fix wall2")))
    fresh = _frames(without / "setup.txt")[8000]
    assert _worst(before, fresh)[1] > 1e-6
