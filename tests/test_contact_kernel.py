"""granmix/contact, the fused Hertz-Mindlin + bridge kernel, against its references: pair
granular (contact) and hybrid/overlay granular granmix/bridge (wet), on a settling pile of a
1.33:1 and a 4:1 mixture, on 1 and 2 ranks, across a restart, and in closed-form collisions."""
import math

import numpy as np
import pytest

from granmix.engines import lammps

from granmix.engines.lammps import plugin
from conftest import sphere_deck_head, two_body_box

pytestmark = pytest.mark.engine

E, NU, MU = 1.0e6, 0.3, 0.5
GAMMA, COS = 0.072, math.cos(math.radians(20))
DT = 2e-6
MIXTURES = {"1.33:1": (0.0004, 0.0003), "4:1": (0.0004, 0.0001)}


@pytest.fixture(scope="module")
def plugin_path():
    return plugin.build()


def _granular(e):
    return f"hertz/material {E} {e} {NU} tangential mindlin NULL 1.0 {MU} damping coeff_restitution"


def _styles(kind, plugin_path, e, wet, slots=40):
    """pair styles of the reference ("ref") or of the fused kernel ("fused")."""
    if kind == "ref" and not wet:
        return f"pair_style granular\npair_coeff * * {_granular(e)}\n"
    if kind == "ref":
        return (f"fix bridges all property/atom i2_bridge {slots} ghost no\nplugin load {plugin_path}\n"
                f"pair_style hybrid/overlay granular granmix/bridge {GAMMA} {slots}\n"
                f"pair_coeff * * granular {_granular(e)}\npair_coeff * * granmix/bridge {COS}\n")
    return (f"fix contacts all property/atom i2_contact {slots} d2_shear {3 * slots} ghost no\n"
            f"plugin load {plugin_path}\npair_style granmix/contact {slots}" + (f" bridge {GAMMA}" if wet else "")
            + f"\npair_coeff * * {E} {e} {NU} {MU}" + (f" {COS}" if wet else "") + "\n")


def _pile(kind, plugin_path, radii, wet, steps, e=0.5, extra=""):
    """Two sizes (equal numbers) dropped into a periodic box with a frictional floor: by the
    end most particles touch several others, sliding and rolling."""
    r1, r2 = radii
    n2 = 40 if r2 > 0.00015 else 120
    return f"""units si
atom_style sphere
atom_modify map array
boundary p p f
newton off
comm_modify vel yes
region box block -0.002 0.002 -0.002 0.002 0 0.012
create_box 2 box
{_place(r1, r2, 40, n2)}
set type 1 diameter {2 * r1}
set type 2 diameter {2 * r2}
set type 1 density 2500
set type 2 density 2500
velocity all create 1e-6 1 loop geom
{_styles(kind, plugin_path, e, wet)}neighbor 0.00012 bin
neigh_modify delay 0 every 1 check yes
fix w all wall/gran granular {_granular(e)} zplane 0 NULL
fix g all gravity 9.81 vector 0 0 -1
fix nve all nve/sphere
timestep {DT}
thermo 5000
{extra}dump d all custom 500 forces.txt id fx fy fz tqx tqy tqz
dump_modify d sort id format float %.15g
run {steps}
"""


def _place(r1, r2, n1, n2, seed=11):
    """create_atoms lines for n1 + n2 non-overlapping spheres above the floor, drawn here (the
    engine's random placement depends on the number of ranks)."""
    rng = np.random.default_rng(seed)
    placed, lines = [], []
    for t, r, n in ((1, r1, n1), (2, r2, n2)):
        while sum(1 for q in placed if q[0] == t) < n:
            p = rng.uniform([-0.002, -0.002, 0.0003], [0.002, 0.002, 0.004])
            gap = [p - q[1] for q in placed]
            for g in gap:                                  # nearest periodic image in x and y
                g[:2] -= 0.004 * np.round(g[:2] / 0.004)
            if p[2] < r or any(np.linalg.norm(g) < r + q[2] for g, q in zip(gap, placed)):
                continue
            placed.append((t, p, r))
            lines.append(f"create_atoms {t} single {p[0]:.9g} {p[1]:.9g} {p[2]:.9g}")
    return "\n".join(lines)


def restart_head(plugin_path, restart, slots):
    """First lines of a deck that reads a granmix/contact restart back: the plugin before the
    file, the contact state re-declared after it, the neighbour settings of these tests."""
    return f"""units si
atom_style sphere
newton off
comm_modify vel yes
plugin load {plugin_path}
read_restart {restart}
fix contacts all property/atom i2_contact {slots} d2_shear {3 * slots} ghost no
neighbor 0.00012 bin
neigh_modify delay 0 every 1 check yes
"""


def _frames(path):
    out = {}
    for block in path.read_text().split("ITEM: TIMESTEP\n")[1:]:
        lines = block.splitlines()
        k = next(n for n, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
        out[int(lines[0])] = np.array([[float(v) for v in line.split()] for line in lines[k + 1:]])
    return out


def _run(tmp_path, name, deck, ranks=1):
    d = tmp_path / name
    d.mkdir()
    (d / "in.x").write_text(deck)
    lammps.run(d / "in.x", d, ranks=ranks, label=name)
    return _frames(d / "forces.txt")


def _worst(a, b):
    """Largest force and torque error over every atom, relative to the frame's largest value."""
    f = np.abs(a[:, 1:4] - b[:, 1:4]).max() / np.abs(a[:, 1:4]).max()
    t = np.abs(a[:, 4:7]).max()
    return f, (np.abs(a[:, 4:7] - b[:, 4:7]).max() / t if t > 0 else 0.0)


@pytest.mark.parametrize("mixture", list(MIXTURES))
@pytest.mark.parametrize("wet", [False, True], ids=["dry", "wet"])
def test_fused_kernel_gives_the_forces_of_its_reference(tmp_path, plugin_path, mixture, wet):
    """The same trajectory, step by step: forces and torques agree with pair granular (and,
    wet, with the overlay of granular and granmix/bridge) to 1e-9 of the largest while the
    pile forms and collides. The two codes sum in another order, so the trajectories part at
    the last digits and grow apart chaotically (about 1000x per 2,000 steps of collisions):
    over these 7,000 steps that stays below about 1e-10; a wrong term would show at once."""
    steps = 7000
    ref = _run(tmp_path, "ref", _pile("ref", plugin_path, MIXTURES[mixture], wet, steps))
    new = _run(tmp_path, "fused", _pile("fused", plugin_path, MIXTURES[mixture], wet, steps))
    assert sorted(ref) == sorted(new) == list(range(0, steps + 1, 500))
    touching = np.count_nonzero(np.abs(ref[steps][:, 4:7]).max(axis=1) > 0)
    assert touching >= 10                              # the pile is in contact: torques act
    for step in ref:
        f, t = _worst(ref[step], new[step])
        assert f < 1e-9 and t < 1e-9, f"step {step}: force error {f:.2e}, torque error {t:.2e}"


def test_two_ranks_give_the_forces_of_one(tmp_path, plugin_path):
    """The box split through the wet 4:1 pile (2 ranks along x): contacts and bridges across
    the boundary are computed on both ranks, each from its own copy of the history; the forces
    agree with the serial run's to rounding, as the reference styles do."""
    one = _run(tmp_path, "one", _pile("fused", plugin_path, MIXTURES["4:1"], True, 7000))
    two = _run(tmp_path, "two", "processors 2 1 1\n" + _pile("fused", plugin_path, MIXTURES["4:1"], True, 7000),
               ranks=2)
    assert sorted(one) == sorted(two)
    for step in one:
        f, t = _worst(one[step], two[step])
        assert f < 1e-9 and t < 1e-9, f"step {step}: force error {f:.2e}, torque error {t:.2e}"


def _setup_forces(tmp_path, name, plugin_path, restart):
    """The forces and torques of a restart file's state (run 0), read back as a resumed
    checkpoint is."""
    deck = restart_head(plugin_path, restart, 40) + f"""fix w all wall/gran granular {_granular(0.5)} zplane 0 NULL
fix g all gravity 9.81 vector 0 0 -1
fix nve all nve/sphere
timestep {DT}
dump s all custom 1 setup.txt id fx fy fz tqx tqy tqz
dump_modify s sort id format float %.15g
run 0
"""
    d = tmp_path / name
    d.mkdir()
    (d / "in.x").write_text(deck)
    lammps.run(d / "in.x", d, label=name)
    return next(iter(_frames(d / "setup.txt").values()))


@pytest.mark.parametrize("wet", [False, True], ids=["dry", "wet"])
def test_a_restart_in_the_middle_of_contacts_brings_back_every_contact(tmp_path, plugin_path, wet):
    """Stop at step 8000 with the pile in contact and write a restart; evaluate the forces of
    that state (run 0) before and after reading it back: partners and tangential displacements
    return from fix property/atom, so every force and torque is the same to rounding. (A
    restart is not a bitwise continuation of any velocity-dependent contact law: setup uses
    full-step velocities where the step used half-step ones; the comparison is setup to setup.)"""
    radii = MIXTURES["1.33:1"]
    setup_dump = ("undump d\ndump s all custom 1 setup.txt id fx fy fz tqx tqy tqz\n"
                  "dump_modify s sort id format float %.15g\nrun 0\n")
    first = _pile("fused", plugin_path, radii, wet, 8000) + "write_restart half.restart\n" + setup_dump
    d1 = tmp_path / "first"
    d1.mkdir()
    (d1 / "in.x").write_text(first)
    lammps.run(d1 / "in.x", d1, label="first")
    before = _frames(d1 / "setup.txt")[8000]
    after = _setup_forces(tmp_path, "second", plugin_path, "../first/half.restart")
    assert np.count_nonzero(np.abs(before[:, 4:7]).max(axis=1) > 0) >= 15     # tangential contacts
    f, t = _worst(before, after)
    assert f < 1e-12 and t < 1e-12, f"force error {f:.2e}, torque error {t:.2e}"


@pytest.mark.parametrize("wet", [False, True], ids=["dry", "wet"])
def test_a_checkpoint_written_mid_run_holds_the_history_of_its_step(tmp_path, plugin_path, wet):
    """Between neighbour-list builds each list entry holds its contact's history; a checkpoint
    (`restart N`) written in the middle of a run must still carry the history of the step it
    is written at, not of the last build. The same pile is checkpointed at step 8000 of a
    10000-step run and written with write_restart after a run of exactly 8000 steps: read
    back, both give the same forces and torques to rounding."""
    radii = MIXTURES["1.33:1"]
    mid = tmp_path / "mid"
    mid.mkdir()
    (mid / "in.x").write_text(_pile("fused", plugin_path, radii, wet, 10000, extra="restart 8000 ck.*\n"))
    lammps.run(mid / "in.x", mid, label="mid")
    end = tmp_path / "end"
    end.mkdir()
    (end / "in.x").write_text(_pile("fused", plugin_path, radii, wet, 8000) + "write_restart end.restart\n")
    lammps.run(end / "in.x", end, label="end")
    from_mid = _setup_forces(tmp_path, "read_mid", plugin_path, "../mid/ck.8000")
    from_end = _setup_forces(tmp_path, "read_end", plugin_path, "../end/end.restart")
    assert np.count_nonzero(np.abs(from_end[:, 4:7]).max(axis=1) > 0) >= 15     # tangential contacts
    f, t = _worst(from_end, from_mid)
    assert f < 1e-12 and t < 1e-12, f"force error {f:.2e}, torque error {t:.2e}"


def _two_spheres(style, r1, r2, vn, vt, e, steps, dt=1e-7, omega=False, x1=0.0):
    """Sphere 2 hits sphere 1 (both free, no gravity) with normal speed vn and tangential vt.
    x1 != 0: sphere 1 at x1 in a box periodic along x, 2 cm wide, sphere 2 where the gap puts
    it, wrapped into the box (x1 near the edge: the pair meets across the boundary)."""
    x2 = x1 + r1 + r2 + 2e-6
    if x1 == 0.0:
        head = two_body_box(2)
    else:
        head = sphere_deck_head("p f f") + "region box block -0.01 0.01 -0.01 0.01 -0.01 0.01\ncreate_box 2 box\n"
        x2 -= 0.02 if x2 >= 0.01 else 0.0
    return head + f"""create_atoms 1 single {x1:.15g} 0 0
create_atoms 2 single {x2:.15g} 0 0
set atom 1 diameter {2 * r1} density 2500
set atom 2 diameter {2 * r2} density 2500
velocity all set 0 0 0
group a2 id 2
velocity a2 set {-vn} {vt} 0
{style}neighbor 0.0001 bin
neigh_modify delay 0 every 1 check yes
fix nve all {'nve/sphere' if omega else 'nve'}
timestep {dt}
variable vx1 equal vx[1]
variable vx2 equal vx[2]
variable vy1 equal vy[1]
variable vy2 equal vy[2]
run {steps}
print "RESULT ${{vx1}} ${{vx2}} ${{vy1}} ${{vy2}}"
"""


def _result(tmp_path, name, deck):
    d = tmp_path / name
    d.mkdir()
    (d / "in.x").write_text(deck)
    lammps.run(d / "in.x", d, label=name)
    line = [w for w in (d / "log.lammps").read_text().splitlines() if w.startswith("RESULT")][-1]
    return [float(v) for v in line.split()[1:]]


@pytest.mark.parametrize("mixture", list(MIXTURES))
@pytest.mark.parametrize("pair", [(1, 1), (1, 2), (2, 2)])
def test_every_type_pair_gets_the_configured_restitution(tmp_path, plugin_path, mixture, pair):
    """Head-on collisions at the drum's impact speed (0.05 m/s): the restitution is the
    configured 0.6 within 2 % for every type pair of a 4:1 and a 1.33:1 mixture (the damping
    scales with each pair's own m* and stiffness), and the same as pair granular's."""
    e, vn = 0.6, 0.05
    r = {1: MIXTURES[mixture][0], 2: MIXTURES[mixture][1]}
    r1, r2 = r[pair[0]], r[pair[1]]
    got = {}
    for kind in ("ref", "fused"):
        style = _styles(kind, plugin_path, e, False).replace("pair_coeff * *", "pair_coeff * *")
        res = _result(tmp_path, kind, _two_spheres(style, r1, r2, vn, 0.0, e, 20000))
        got[kind] = (res[1] - res[0]) / vn                   # separation speed over approach speed
    assert got["fused"] == pytest.approx(e, rel=0.02)
    assert got["fused"] == pytest.approx(got["ref"], rel=1e-9)


@pytest.mark.parametrize("vt", [0.002, 0.02, 0.1])
def test_oblique_collision_gives_the_impulses_of_pair_granular(tmp_path, plugin_path, vt):
    """Oblique impacts of free, rotating spheres, from mostly sticking to mostly sliding: the
    normal and tangential impulses and the spin-up are pair granular's (the sliding limit
    itself is checked on the incline below)."""
    e, vn, r1, r2 = 0.6, 0.05, 0.0004, 0.0003
    got = {}
    for kind in ("ref", "fused"):
        got[kind] = _result(tmp_path, kind, _two_spheres(_styles(kind, plugin_path, e, False), r1, r2, vn, vt, e,
                                                         20000, omega=True))
    assert got["fused"][3] != vt                              # the contact did act tangentially
    assert got["fused"] == pytest.approx(got["ref"], rel=1e-7, abs=1e-12)


@pytest.mark.parametrize("wet", [False, True], ids=["dry", "wet"])
def test_a_contact_across_the_periodic_boundary_acts_once_as_inside_the_box(tmp_path, plugin_path, wet):
    """An oblique, spinning collision whose pair straddles a periodic boundary (sphere 1's
    centre 0.1 mm inside one face, sphere 2 beyond the other): newton off lists the pair once
    from each side, the kernel computes it once for both atoms. The velocities after it are
    those of the same collision in the middle of the box (translation changes only rounding);
    computing it from both sides, or losing the history of one, would double or change them.
    Wet, the bridge forms at contact and holds the pair (no rebound at this speed) alike."""
    e, vn, vt, r1, r2 = 0.6, 0.05, 0.02, 0.0004, 0.0003
    style = _styles("fused", plugin_path, e, wet)
    inside = _result(tmp_path, "inside", _two_spheres(style, r1, r2, vn, vt, e, 20000, omega=True))
    across = _result(tmp_path, "across", _two_spheres(style, r1, r2, vn, vt, e, 20000, omega=True,
                                                      x1=0.0099))
    assert inside[3] != vt                                    # the contact acted tangentially
    assert (inside[1] - inside[0] > 0) != wet                 # dry: rebound; wet: the bridge holds
    assert across == pytest.approx(inside, rel=1e-7, abs=1e-12)


@pytest.mark.parametrize("slope", [0.8, 2.0])
def test_static_friction_holds_a_sphere_on_a_sphere_below_the_coulomb_angle(tmp_path, plugin_path, slope):
    """A non-rotating sphere (0.4 mm) resting on a fixed large one (5 mm: nearly a plane) at the
    angle phi from its top, tan(phi) = slope x mu: the block on an incline. Below the Coulomb
    angle the tangential spring holds it (it creeps by far less than a micron); above it, it
    slides with a = g (sin phi - mu cos phi): measured from the speed gained between 2 and 4 ms
    (the start-up transient is over), within 2 %."""
    r, rb = 0.0004, 0.005
    phi = math.atan(slope * MU)
    d = r + rb - 1e-7
    x0, z0 = d * math.sin(phi), d * math.cos(phi)
    deck = two_body_box(2) + f"""create_atoms 2 single 0 0 0
create_atoms 1 single {x0:.15g} 0 {z0:.15g}
set type 1 diameter {2 * r} density 2500
set type 2 diameter {2 * rb} density 2500
{_styles("fused", plugin_path, 0.3, False)}neighbor 0.0001 bin
neigh_modify delay 0 every 1 check yes
group bottom id 1
group top id 2
fix hold bottom move linear 0 0 0
fix nve top nve
fix g top gravity 9.81 vector 0 0 -1
timestep 1e-7
variable slid equal "(x[2]-{x0:.15g})*{math.cos(phi):.15g} - (z[2]-{z0:.15g})*{math.sin(phi):.15g}"
variable vt equal "vx[2]*{math.cos(phi):.15g} - vz[2]*{math.sin(phi):.15g}"
run 20000
variable v1 equal $(v_vt:%.15g)
run 20000
print "RESULT ${{slid}} ${{v1}} $(v_vt:%.15g)"
"""
    slid, v1, v2 = _result(tmp_path, "incline", deck)
    if slope < 1:
        assert abs(slid) < 2e-3 * r and abs(v2) < 1e-4
    else:
        a = 9.81 * (math.sin(phi) - MU * math.cos(phi))
        assert (v2 - v1) / 2e-3 == pytest.approx(a, rel=0.02)
