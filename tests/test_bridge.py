"""The granmix/bridge LAMMPS plugin: two-sphere force curves, rupture work, MPI, restart."""
import math

import numpy as np
import pytest

from granmix import config, pipeline, scene
from granmix.capillary import BridgeLaw
from granmix.engines import lammps
from granmix.engines.lammps import plugin
from conftest import sphere_deck_head, two_body_box

pytestmark = pytest.mark.engine

GAMMA = 0.072
R = {1: 0.4e-3, 2: 0.75e-3}
COS = {1: math.cos(math.radians(20)), 2: math.cos(math.radians(60))}
V_APPROACH = 0.01        # m/s


PAIR = {"bridge": "granmix/bridge", "fused": "granmix/contact"}


def _bridge_styles(plugin_path, style_args="", style="bridge"):
    """granmix/bridge alone, or the fused granmix/contact (its contact law only acts on
    overlap; these decks move the spheres and read the force)."""
    if style == "fused":
        lines = ["fix contacts all property/atom i2_contact 8 d2_shear 24 ghost no", f"plugin load {plugin_path}",
                 f"pair_style granmix/contact 8 bridge {GAMMA} {style_args}".rstrip()]
        for i, j in ((1, 1), (1, 2), (2, 2)):
            lines.append(f"pair_coeff {i} {j} 1e6 0.5 0.3 0.5 {min(COS[i], COS[j]):.10g}")
    else:
        lines = [f"fix bridges all property/atom i2_bridge 8 ghost no", f"plugin load {plugin_path}",
                 f"pair_style granmix/bridge {GAMMA} 8 {style_args}".rstrip()]
        for i, j in ((1, 1), (1, 2), (2, 2)):
            lines.append(f"pair_coeff {i} {j} {min(COS[i], COS[j]):.10g}")
    return "\n".join(lines) + "\nneighbor 0.0002 bin\nneigh_modify delay 0 every 1 check yes\n"


@pytest.fixture(params=list(PAIR))
def style(request):
    """Every closed-form bridge check runs on granmix/bridge and on the fused granmix/contact."""
    return request.param


@pytest.fixture(scope="module")
def plugin_path():
    return plugin.build()


def _two_sphere_deck(plugin_path, ti, tj, s0, steps_in, steps_out, dt, style_args="", style="bridge"):
    ri, rj = R[ti], R[tj]
    return two_body_box(2) + f"""create_atoms {ti} single 0 0 0
create_atoms {tj} single {ri + rj + s0:.12g} 0 0
set atom 1 diameter {2 * ri:.12g} density 2500
set atom 2 diameter {2 * rj:.12g} density 2500
{_bridge_styles(plugin_path, style_args, style)}
timestep {dt}
compute cap all pair {PAIR[style]}
variable S equal "sqrt((x[2]-x[1])^2+(y[2]-y[1])^2+(z[2]-z[1])^2) - {ri + rj:.12g}"
variable F equal fx[1]
group a1 id 1
group a2 id 2
fix hold a1 move linear 0 0 0
fix go a2 move linear -{V_APPROACH} 0 0
fix out all print 10 "${{S}} ${{F}} $(c_cap[1])" file approach.txt screen no
run {steps_in}
unfix go
unfix out
fix back a2 move linear {V_APPROACH} 0 0
fix out all print 10 "${{S}} ${{F}} $(c_cap[1])" file retreat.txt screen no
run {steps_out}
"""


@pytest.mark.parametrize("ti,tj,volume_radius", [(1, 1, None), (1, 2, None), (2, 2, None),
                                                   (1, 1, 1.0e-3), (1, 2, 1.0e-3)])
def test_two_spheres_force_separation(tmp_path, plugin_path, ti, tj, volume_radius, style):
    """Willett force until Lian rupture; with `volume_radius` (the paper's one volume for every
    bridge, 0.1 % of a 1 mm sphere here) a fines pair holds that volume, not its own."""
    law = BridgeLaw(R[ti], R[tj], GAMMA, min(COS[ti], COS[tj]), volume_radius)
    s0, dt = 0.5 * law.rupture_distance, 1e-7
    steps_in = int(round((s0 + 1e-7) / (V_APPROACH * dt)))         # just into contact
    steps_out = int(round(2 * law.rupture_distance / (V_APPROACH * dt)))
    keyword = f"volume_radius {volume_radius}" if volume_radius else ""
    (tmp_path / "in.two").write_text(_two_sphere_deck(plugin_path, ti, tj, s0, steps_in, steps_out, dt,
                                                      style_args=keyword, style=style))
    lammps.run(tmp_path / "in.two", tmp_path, label="two spheres")
    app = np.loadtxt(tmp_path / "approach.txt")
    ret = np.loadtxt(tmp_path / "retreat.txt")
    # approach: no force at all while the surfaces are apart (no bridge yet)
    assert np.all(app[app[:, 0] > 0, 1] == 0.0)
    assert app[-1, 0] < 0 and app[-1, 2] == 1                    # touched: one bridge
    S, F = ret[:, 0], ret[:, 1]
    inside = (S > 0) & (S < 0.999 * law.rupture_distance)
    assert inside.sum() > 50
    expect = law.force(S[inside])
    assert np.max(np.abs(F[inside] - expect) / expect) < 0.01   # atom 1 pulled towards +x
    beyond = S > 1.001 * law.rupture_distance
    assert beyond.sum() > 50 and np.all(F[beyond] == 0.0) and np.all(ret[beyond, 2] == 0)


def test_viscous_bridge_force_adds_reynolds_lubrication(tmp_path, plugin_path, style):
    """Retreat at constant speed: F = Willett + 6 pi mu R*^2 v / max(S, s_min), zero past rupture."""
    ti, tj, mu = 1, 2, 0.05
    ri, rj = R[ti], R[tj]
    law = BridgeLaw(ri, rj, GAMMA, min(COS[ti], COS[tj]))
    smin = 0.02 * law.rupture_distance
    s0, dt = 0.5 * law.rupture_distance, 1e-7
    steps_in = int(round((s0 + 1e-7) / (V_APPROACH * dt)))
    steps_out = int(round(2 * law.rupture_distance / (V_APPROACH * dt)))
    deck = _two_sphere_deck(plugin_path, ti, tj, s0, steps_in, steps_out, dt,
                            style_args=f"viscosity {mu} {smin:.10g}", style=style)
    (tmp_path / "in.two").write_text(deck)
    lammps.run(tmp_path / "in.two", tmp_path, label="viscous two spheres")
    app = np.loadtxt(tmp_path / "approach.txt")
    ret = np.loadtxt(tmp_path / "retreat.txt")
    assert np.all(app[app[:, 0] > 0, 1] == 0.0)           # no bridge, so no viscous force either
    S, F = ret[:, 0], ret[:, 1]
    inside = (S > 0) & (S < 0.999 * law.rupture_distance)
    rstar = ri * rj / (ri + rj)
    expect = law.force(S[inside]) + 6 * math.pi * mu * rstar ** 2 * V_APPROACH / np.maximum(S[inside], smin)
    viscous_share = 1 - law.force(S[inside]) / expect
    assert viscous_share.max() > 0.3                       # the test really sees the viscous term
    assert np.max(np.abs(F[inside] - expect) / expect) < 0.01
    beyond = S > 1.001 * law.rupture_distance
    assert beyond.sum() > 50 and np.all(F[beyond] == 0.0)


def test_rupture_removes_the_work_of_the_bridge(tmp_path, plugin_path, style):
    """Two free spheres flying apart: KE lost = closed-form work from contact to rupture."""
    ri, rj = R[1], R[2]
    law = BridgeLaw(ri, rj, GAMMA, min(COS[1], COS[2]))
    m1, m2 = (2500 * 4 / 3 * math.pi * r ** 3 for r in (ri, rj))
    v1 = 0.3
    v2 = -v1 * m1 / m2                                             # zero total momentum
    deck = two_body_box(2) + f"""create_atoms 1 single 0 0 0
create_atoms 2 single {ri + rj - 1e-9:.12g} 0 0
set atom 1 diameter {2 * ri:.12g} density 2500
set atom 2 diameter {2 * rj:.12g} density 2500
{_bridge_styles(plugin_path, style=style)}
timestep 1e-7
compute cap all pair {PAIR[style]}
velocity all set 0 0 0
group a1 id 1
group a2 id 2
velocity a1 set -{v1} 0 0
velocity a2 set {-v2:.12g} 0 0
fix nve all nve/sphere
thermo_style custom step ke c_cap[1] c_cap[3] c_cap[4]
thermo_modify format float %.12g
run 0
variable ke0 equal ke
print "KE0 $(ke:%.12g)"
run 60000
print "KE1 $(ke:%.12g) BROKEN $(c_cap[3]) EBROKEN $(c_cap[4]:%.12g)"
"""
    (tmp_path / "in.w").write_text(deck)
    lammps.run(tmp_path / "in.w", tmp_path, label="rupture work")
    log = (tmp_path / "log.lammps").read_text()
    ke0 = float(log.split("\nKE0 ")[1].split()[0])
    tail = log.split("\nKE1 ")[1].split()
    ke1, broken, ebroken = float(tail[0]), float(tail[2]), float(tail[4])
    W = law.rupture_work()
    assert broken == 1
    assert ke0 - ke1 == pytest.approx(W, rel=5e-3)
    assert ebroken == pytest.approx(W, rel=1e-9)


def _wet_pile(tmp_path_factory, raw_config, name):
    import json
    raw = json.loads(json.dumps(raw_config))
    raw["profiles"]["smoke"]["capillary"] = "bridge"
    # the overlay (pair granular + granmix/bridge) and its own restart; granmix/contact's ranks and
    # restart are tests/test_contact_kernel.py's
    raw["profiles"]["smoke"]["contact_style"] = "granular"
    cfg = config.parse(raw, "smoke")
    d = tmp_path_factory.mktemp(name)
    pipeline.prepare(cfg, "4i", d)
    return cfg, d


def _settled_wet_deck(d, extra_tail):
    """The smoke 4i deck up to the end of settling, then `extra_tail`."""
    deck = (d / "in.lammps").read_text()
    head = deck.split("unfix           divider1")[0]
    return head + extra_tail


def test_one_and_two_ranks_agree(tmp_path_factory, raw_config):
    cfg, d = _wet_pile(tmp_path_factory, raw_config, "mpi")
    tail = """variable nb equal c_bridges[1]
print "SETTLED $(c_bridges[1]) $(ke:%.10g)"
run 1000
print "AFTER $(c_bridges[1]) $(ke:%.10g) $(xcm(all,y):%.10g)"
"""
    out = {}
    for ranks in (1, 2):
        (d / f"in.r{ranks}").write_text(_settled_wet_deck(d, tail))
        lammps.run(d / f"in.r{ranks}", d, log_name=f"log.r{ranks}", ranks=ranks, label=f"{ranks} ranks")
        log = (d / f"log.r{ranks}").read_text()
        assert f"{ranks} by" in log
        s = log.split("\nSETTLED ")[1].split()
        a = log.split("\nAFTER ")[1].split()
        out[ranks] = [float(v) for v in s[:2]] + [float(v) for v in a[:3]]
    one, two = out[1], out[2]
    assert one[0] > 100 and one[0] == two[0]               # same bridges once settled
    assert abs(one[2] - two[2]) <= 0.01 * one[2]           # bridge count after 1000 more steps
    assert one[4] == pytest.approx(two[4], abs=1e-5)       # centre of mass height (m)


def test_restart_keeps_the_bridges(tmp_path_factory, raw_config):
    cfg, d = _wet_pile(tmp_path_factory, raw_config, "restart")
    s = scene.derive(cfg, "4i")
    first = """print "BEFORE $(c_bridges[1])"
write_restart settled.restart
run 1000
print "CONTINUED $(c_bridges[1]) $(ke:%.10g)"
"""
    (d / "in.first").write_text(_settled_wet_deck(d, first))
    lammps.run(d / "in.first", d, log_name="log.first", label="before restart")
    deck = (d / "in.lammps").read_text()
    divider_lines = "\n".join(ln for ln in deck.splitlines() if ln.startswith("fix             divider"))
    # hybrid styles keep their settings in the restart file but not their coefficients
    coeff_lines = "\n".join(ln for ln in deck.splitlines() if ln.startswith("pair_coeff"))
    plugin_line = deck[deck.index("plugin          load"):].split("\n")[0]
    second = sphere_deck_head("f f p") + f"""{plugin_line}
read_restart settled.restart
fix             bridges all property/atom i2_bridge {s.max_bridges} ghost no
{coeff_lines}
compute         bridges all pair granmix/bridge
neighbor        {s.skin:.6g} multi
neigh_modify    delay 0 every 1 check yes
timestep        {s.timestep:.10g}
variable        theta equal 0.0
region          drum cylinder z 0 0 {s.drum_radius:.10g} INF INF side in open 1 open 2 rotate v_theta 0 0 0 0 0 1
fix             wall all wall/gran/region granular hertz/material {s.youngs_modulus:.6g} {s.restitution:.6g} {s.poisson:.6g} tangential mindlin NULL 1.0 {s.wall_friction:.6g} damping coeff_restitution region drum
fix             gravity all gravity 9.81 vector 0 -1 0
fix             integrate all nve/sphere
{divider_lines}
run 0
print "AFTER $(c_bridges[1])"
run 1000
print "CONTINUED $(c_bridges[1]) $(ke:%.10g)"
"""
    (d / "in.second").write_text(second)
    lammps.run(d / "in.second", d, log_name="log.second", label="after restart")
    log1, log2 = (d / "log.first").read_text(), (d / "log.second").read_text()
    before = float(log1.split("\nBEFORE ")[1].split()[0])
    after = float(log2.split("\nAFTER ")[1].split()[0])
    assert before > 100 and after == before
    # 1000 steps on: the restarted run continues as the uninterrupted one did
    n1, ke1 = (float(v) for v in log1.split("\nCONTINUED ")[1].split()[:2])
    n2, ke2 = (float(v) for v in log2.split("\nCONTINUED ")[1].split()[:2])
    assert abs(n1 - n2) <= 0.01 * n1
    assert ke2 == pytest.approx(ke1, rel=0.05)


def test_bridge_in_a_thin_periodic_slab(tmp_path, plugin_path, style):
    """A pair stacked along a periodic axis also meets its far image in the neighbour list:
    only the nearest image carries the bridge, the far one must not rupture it."""
    r = 1.0e-3
    L = 4.4e-3                          # 2.2 diameters: the far image is 2.4 mm away
    law = BridgeLaw(r, r, GAMMA, COS[1])
    dt, v = 1e-7, V_APPROACH
    steps = int(round(1.5 * law.rupture_distance / (v * dt)))
    deck = sphere_deck_head("f f p") + f"""region box block -0.01 0.01 -0.01 0.01 0 {L}
create_box 2 box
create_atoms 1 single 0 0 0.0002
create_atoms 1 single 0 0 {0.0002 + 2 * r - 1e-9:.12g}
set atom * diameter {2 * r} density 2500
{_bridge_styles(plugin_path, style=style)}
neighbor 0.0005 bin
timestep {dt}
compute cap all pair {PAIR[style]}
variable S equal "z[2] - z[1] - {2 * r}"
variable F equal fz[1]
group a1 id 1
group a2 id 2
fix hold a1 move linear 0 0 0
fix go a2 move linear 0 0 {v}
fix out all print 10 "${{S}} ${{F}} $(c_cap[1]) $(c_cap[3])" file retreat.txt screen no
run {steps}
"""
    (tmp_path / "in.slab").write_text(deck)
    lammps.run(tmp_path / "in.slab", tmp_path, label="thin slab")
    ret = np.loadtxt(tmp_path / "retreat.txt")
    S, F = ret[:, 0], ret[:, 1]
    inside = (S > 0) & (S < 0.999 * law.rupture_distance)
    assert inside.sum() > 50
    assert np.max(np.abs(F[inside] - law.force(S[inside])) / law.force(S[inside])) < 0.01
    beyond = S > 1.001 * law.rupture_distance
    assert np.all(F[beyond] == 0.0) and ret[-1, 3] == 1      # broken once, at the rupture distance


def test_short_skin_falls_back_to_a_list_of_its_own(tmp_path, plugin_path):
    """With a skin shorter than the rupture distance the style cannot share the contact size
    list (bridges would drop out of it): it reads a plain list reaching contact + rupture, and
    the force curve is as exact as with the shared list."""
    ti, tj = 1, 2
    law = BridgeLaw(R[ti], R[tj], GAMMA, min(COS[ti], COS[tj]))
    s0, dt = 0.5 * law.rupture_distance, 1e-7
    steps_in = int(round((s0 + 1e-7) / (V_APPROACH * dt)))
    steps_out = int(round(2 * law.rupture_distance / (V_APPROACH * dt)))
    logs = {}
    for name, skin in (("shared", 1.1 * law.rupture_distance), ("own", 0.3 * law.rupture_distance)):
        d = tmp_path / name
        d.mkdir()
        deck = _two_sphere_deck(plugin_path, ti, tj, s0, steps_in, steps_out, dt)
        (d / "in.two").write_text(deck.replace("neighbor 0.0002 bin", f"neighbor {skin:.6g} bin"))
        lammps.run(d / "in.two", d, label=f"two spheres, {name} list")
        ret = np.loadtxt(d / "retreat.txt")
        S, F = ret[:, 0], ret[:, 1]
        inside = (S > 0) & (S < 0.999 * law.rupture_distance)
        assert inside.sum() > 50
        assert np.max(np.abs(F[inside] - law.force(S[inside])) / law.force(S[inside])) < 0.01, name
        assert np.all(F[S > 1.001 * law.rupture_distance] == 0.0)
        logs[name] = (d / "log.lammps").read_text()
    bridge_build = lambda log: log.split("pair granmix/bridge, perpetual")[1].split("pair build:")[1].split()[0]
    assert bridge_build(logs["shared"]).startswith("half/size/")
    assert not bridge_build(logs["own"]).startswith("half/size/")
