"""LIGGGHTS as granmix's second engine: its capillary force on two spheres against the closed
form it implements, the wetting-angle workaround, the STL drum, and a short drum run through
the pipeline. Engine-marked tests skip with the reason when LIGGGHTS is not installed."""
import copy
import dataclasses
import json
import math
import re

import numpy as np
import pytest

from granmix import config, dump, engines, flow, pipeline, scene
from granmix.engines.liggghts import deck as lig_deck, mesh

LIG = engines.get("liggghts")
needs_liggghts = pytest.mark.skipif(LIG.missing() is not None, reason=str(LIG.missing()))


@pytest.fixture(scope="module")
def cfg(raw_config):
    """The smoke profile on LIGGGHTS, with the bridge volume rule it can express."""
    raw = copy.deepcopy(raw_config)
    raw["profiles"]["smoke"] |= {"engine": "liggghts", "bridge_volume": "pair"}
    return config.parse(raw, "smoke")


def lig_scene(cfg, sim: str):
    s = scene.derive(cfg, sim)
    assert s.engine == "liggghts"
    return s


# ---- the closed form LIGGGHTS 3.8 implements (cohesion_model_easo_capillary_viscous.h):
# Soulie et al. (2006) at gap d between spheres r_i, r_j with bridge volume V and angle theta:
#   F = pi gamma sqrt(r_i r_j) (exp(A d / R2 + B) + C),   R2 = max(r_i, r_j),  V* = V / R2^3,
#   A = -1.1 V*^-0.53,  B = (-0.148 ln V* - 0.96) theta^2 - 0.0082 ln V* + 0.48,  C = 0.0018 ln V* + 0.078
# each sphere brings its film 4/3 pi r^3 c (content c) into the bridge in the share
#   V = c/2 (V_i (1 - sqrt(1 - r_j^2/(r_i+r_j)^2)) + V_j (1 - sqrt(1 - r_i^2/(r_i+r_j)^2))),
# and the bridge breaks at d = (1 + theta/2) V^(1/3) (Lian).
def bridge_volume(ri, rj, content):
    rs = ri + rj
    vi, vj = 4 / 3 * math.pi * ri ** 3 * content, 4 / 3 * math.pi * rj ** 3 * content
    return 0.5 * vi * (1 - math.sqrt(1 - rj ** 2 / rs ** 2)) + 0.5 * vj * (1 - math.sqrt(1 - ri ** 2 / rs ** 2))


def soulie_force(d, ri, rj, gamma, theta, volume):
    r2 = max(ri, rj)
    v = volume / r2 ** 3
    lv = math.log(v)
    a = -1.1 * v ** -0.53
    b = (-0.148 * lv - 0.96) * theta ** 2 - 0.0082 * lv + 0.48
    c = 0.0018 * lv + 0.078
    return math.pi * gamma * math.sqrt(ri * rj) * (math.exp(a * d / r2 + b) + c)


def material_lines(deck: str) -> str:
    """The material, bridge and pair lines of a rendered granmix drum deck: what the two-sphere
    deck must share with it so that the check is of the deck granmix really runs."""
    keep = [ln for ln in deck.splitlines()
            if re.match(r"(soft_particles|fix\s+m\d+ |pair_style|pair_coeff)", ln)]
    return "\n".join(keep) + "\n"


def two_sphere_forces(tmp_path, deck_lines, ti, tj, ri, rj, gaps):
    """Force on sphere 1 (types ti, tj) at each gap, in ascending order, after they touched
    (a third sphere of type 1 far off: LIGGGHTS wants the types present from 1 on)."""
    lines = [f"""atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box {lig_deck.NTYPES} box
{deck_lines}neighbor 0.0002 bin
neigh_modify delay 0
timestep 1e-8
create_atoms {ti} single 0 0 0 units box
create_atoms {tj} single {ri + rj - 1e-8:.12g} 0 0 units box
create_atoms 1 single -0.009 -0.009 -0.009 units box
set atom 1 diameter {2 * ri:.12g} density 2500
set atom 2 diameter {2 * rj:.12g} density 2500
set atom 3 diameter {2 * ri:.12g} density 2500
fix integrate all nve/sphere
run 1
variable f1 equal fx[1]
"""]
    for g in gaps:
        lines.append(f"set atom 1 x 0 y 0 z 0\nset atom 2 x {ri + rj + g:.15g} y 0 z 0\n"
                     f"velocity all set 0 0 0\nrun 0\nprint \"GAP {g:.15g} F ${{f1}}\"\n")
    lines.append('print "granmix: done"\n')
    (tmp_path / "in.two").write_text("".join(lines))
    LIG.run(tmp_path / "in.two", tmp_path, log_name="log.two")
    text = (tmp_path / "log.two").read_text()
    return [float(m[1]) for m in re.finditer(r"^GAP \S+ F (\S+)", text, re.M)]


@needs_liggghts
@pytest.mark.engine
@pytest.mark.parametrize("sim", ["4i", "5b"])
def test_two_sphere_capillary_force_is_the_closed_form_at_the_intended_angle(cfg, tmp_path, sim):
    """Each pair of a wet scene's deck (like pairs at their own wetting angle through the
    sqrt(2 theta) workaround; the unlike pair at the geometric mean LIGGGHTS' rule gives it)
    pulls with Soulie's force from touching to just before the Lian rupture, and not after."""
    s = lig_scene(cfg, sim)
    deck_lines = material_lines(lig_deck.render(s))
    content = lig_deck.liquid_content(s)
    gamma = s.gamma
    theta = {(b.i, b.j): math.acos(b.law.cos_theta) for b in s.bridges}
    for (i, j), want in theta.items():
        ri, rj = s.radius[i - 1], s.radius[j - 1]
        # LIGGGHTS' pair angle: theta_ii exact, theta_12 = sqrt(theta_11 theta_22) (radians)
        got_theta = want if i == j else math.sqrt(theta[(1, 1)] * theta[(2, 2)])
        v = bridge_volume(ri, rj, content)
        rupture = (1 + 0.5 * got_theta) * v ** (1 / 3)
        gaps = [1e-9, 0.05 * rupture, 0.2 * rupture, 0.5 * rupture, 0.9 * rupture, 0.99 * rupture, 1.02 * rupture]
        forces = two_sphere_forces(tmp_path, deck_lines, i, j, ri, rj, gaps)
        expected = [soulie_force(g, ri, rj, gamma, got_theta, v) for g in gaps[:-1]]
        assert forces[:-1] == pytest.approx(expected, rel=1e-6), (i, j)
        assert forces[-1] == 0.0, f"pair {i}-{j}: still pulled beyond the rupture distance"
        if i == j and want > 0.1:
            # the check can fail: the angle LIGGGHTS would use without the workaround (the
            # per-type value in radians, read as degrees: ~0) gives another force
            wrong = soulie_force(gaps[0], ri, rj, gamma, 0.0, v)
            assert abs(wrong - forces[0]) > 1e-3 * forces[0]


def test_the_unlike_pair_angle_is_stated_in_the_deck(cfg):
    """5b (50/70 deg): LIGGGHTS cannot give the 1-2 pair granmix's min-cosine angle; the deck says
    which it gets. 4i (20/20): every pair at its own angle."""
    angles, note = lig_deck.contact_angles_deg(lig_scene(cfg, "5b"))
    geo = math.degrees(math.sqrt(math.radians(50) * math.radians(70)))
    assert f"1-2 pair at {geo:.4g} deg (granmix's rule: 70 deg)" == note
    for t, deg in ((0, 50), (1, 70)):
        assert 0.5 * math.radians(angles[t]) ** 2 == pytest.approx(math.radians(deg), rel=1e-12)
    assert lig_deck.contact_angles_deg(lig_scene(cfg, "4i"))[1] == "every pair at its own angle"
    deck = lig_deck.render(lig_scene(cfg, "5b"))
    assert "1-2 pair at" in deck and "cohesion easo/capillary/viscous" in deck


def test_a_large_pair_bridge_holds_granmix_volume(cfg):
    """One liquid content for every sphere, set so that a large-large bridge starts with 0.1 %
    of a large sphere (and a small-small one with 0.1 % of a small one: the `pair` volume rule)."""
    s = lig_scene(cfg, "4i")
    c = lig_deck.liquid_content(s)
    for r in s.radius:
        assert bridge_volume(r, r, c) == pytest.approx(1e-3 * 4 / 3 * math.pi * r ** 3, rel=1e-12)


def test_drum_mesh_is_a_closed_ring_of_inward_facets():
    r, z1 = 0.02, 0.004
    n = mesh.segments(r, 0.0005)
    # the facets' sagitta stays below 1 % of the smallest radius
    assert r * (1 - math.cos(math.pi / n)) <= 0.01 * 0.0005 < r * (1 - math.cos(math.pi / (n - 4)))
    text = mesh.drum_stl(r, 0.0, z1, n)
    facets = re.findall(r"facet normal (\S+) (\S+) (\S+)\n    outer loop\n((?:      vertex .*\n){3})", text)
    assert len(facets) == 2 * n
    for nx, ny, nz, verts in facets:
        v = np.array([[float(w) for w in ln.split()[1:]] for ln in verts.strip().splitlines()])
        assert np.hypot(v[:, 0], v[:, 1]) == pytest.approx(r, rel=1e-12)
        assert set(np.round(v[:, 2], 12)) <= {0.0, z1}
        centre = v.mean(axis=0)
        normal = np.array([float(nx), float(ny), float(nz)])
        assert np.dot(normal[:2], centre[:2]) < 0                     # points into the drum
        # the winding agrees with the stated normal (STL: counter-clockwise seen from outside)
        assert np.dot(np.cross(v[1] - v[0], v[2] - v[0]), normal) > 0


def test_what_liggghts_cannot_run_is_refused_with_the_case_and_key(raw):
    raw["profiles"]["smoke"]["engine"] = "liggghts"
    with pytest.raises(config.ConfigError, match=r"^config.yaml: case 4i: profile smoke: engine = 'liggghts': "
                       r"LIGGGHTS' one liquid content .*: set bridge_volume: pair$"):
        scene.derive(config.parse(raw, "smoke"), "4i")
    raw["profiles"]["smoke"]["engine"] = "liggghts"
    raw["profiles"]["smoke"]["capillary"] = "table"
    raw["profiles"]["smoke"]["contact_style"] = "granular"
    cfg = config.parse(raw, "smoke")
    with pytest.raises(config.ConfigError) as e:
        scene.derive(cfg, "4i")
    assert str(e.value).startswith("config.yaml: case 4i: profile smoke: engine = 'liggghts': LIGGGHTS has no")
    assert "\n" not in str(e.value)
    raw.pop("engines")                                   # (that study sets the engine itself)
    raw["cases"]["4c"]["engine"] = "lammps"             # a case overrides the profile's engine...
    with pytest.raises(config.ConfigError, match=r"^config.yaml: case 4f: engine = None: its dry partner 4c has "
                       r"engine = 'lammps'; a wet case runs on its partner's engine"):
        config.parse(raw, "smoke")
    for c in ("4f", "4i", "4l"):                         # ...and its wet cases with it
        raw["cases"][c]["engine"] = "lammps"
    assert scene.derive(config.parse(raw, "smoke"), "4c").engine == "lammps"
    raw["cases"]["4c"]["engine"] = "gromacs"
    with pytest.raises(config.ConfigError, match=r"^config.yaml: case 4c: engine = 'gromacs': must be one of"):
        config.parse(raw, "smoke")


def test_engines_never_share_a_simulation_folder(raw):
    raw.pop("engines")
    for c in ("4c", "4f", "4i", "4l"):
        raw["cases"][c]["engine"] = "liggghts"
    raw["profiles"]["smoke"]["bridge_volume"] = "pair"
    cfg = config.parse(raw, "smoke")
    assert pipeline.sim_dir("results", cfg, "4i").parts[-3:] == ("smoke", "liggghts", "4i")
    assert pipeline.sim_dir("results", cfg, "5a+r2").parts[-3:] == ("smoke", "lammps", "5a+r2")
    # another engine is another deck: the digest differs, the lineage too
    a = scene.derive(cfg, "4i")
    b = dataclasses.replace(a, engine="lammps")
    assert a.digest() != b.digest() and a.lineage() != b.lineage()


@needs_liggghts
@pytest.mark.engine
def test_a_drum_on_liggghts_runs_through_the_pipeline(raw, tmp_path):
    """prepare, simulate and measure a smoke 4i on LIGGGHTS: every frame, a bed the turning mesh
    carries counter-clockwise (as the LAMMPS wall), the engine and no resume in run.json."""
    raw["profiles"]["smoke"] |= {"engine": "liggghts", "bridge_volume": "pair", "revolutions": 0.5}
    cfg = config.parse(raw, "smoke")
    d = tmp_path / "4i"
    pipeline.prepare(cfg, "4i", d)
    assert (d / "in.liggghts").exists() and (d / "drum.stl").exists() and not (d / "in.lammps").exists()
    pipeline.simulate(d, label="liggghts smoke")
    run = json.loads((d / "run.json").read_text())
    assert run["engine"].startswith("liggghts ") and [c["deck"] for c in run["engine_calls"]] == ["in.liggghts"]
    pipeline.measure(cfg, d, d / "is.json")
    isj = json.loads((d / "is.json").read_text())
    late = [f for f in isj["wall_following"][len(isj["wall_following"]) // 2:] if f is not None]
    assert np.mean(late) > 0.5, "the mesh does not carry the bed the way the LAMMPS wall turns"
    frames = dump.read(d / pipeline.DUMP)
    assert all(np.isfinite(f["x"]).all() for f in frames) and frames[-1].n == run["n_particles"]


@needs_liggghts
@pytest.mark.engine
def test_a_broken_liggghts_deck_fails_with_its_own_message(tmp_path):
    (tmp_path / "in.bad").write_text("units si\natom_style granular\nfrobnicate all\n")
    with pytest.raises(engines.EngineError, match=r"LIGGGHTS failed for a broken deck .*ERROR: Unknown command"):
        LIG.run(tmp_path / "in.bad", tmp_path, log_name="log.bad", label="a broken deck")


@needs_liggghts
@pytest.mark.engine
def test_a_finished_liggghts_run_is_kept_and_two_ranks_run(raw, tmp_path):
    """A rerun of prepare (the same deck) keeps a finished LIGGGHTS run: Snakemake's deleting
    dump.txt.gz/run.json restores them without an engine call. The deck runs on 2 ranks as well
    (processors * 1 1), with every frame."""
    raw["profiles"]["smoke"] |= {"engine": "liggghts", "bridge_volume": "pair", "revolutions": 0.25}
    cfg = config.parse(raw, "smoke")
    d = tmp_path / "4c"
    pipeline.prepare(cfg, "4c", d)
    pipeline.simulate(d, label="liggghts smoke", ranks=2)
    first = json.loads((d / "run.json").read_text())
    assert first["mpi_ranks"] == 2 and first["wall_s"] == first["wall_s_all_calls"] > 0
    pipeline.prepare(cfg, "4c", d)                       # the rule reran: same digest, state kept
    for out in (pipeline.DUMP, "run.json"):
        (d / out).unlink()
    pipeline.simulate(d, label="liggghts smoke")
    again = json.loads((d / "run.json").read_text())
    assert again.get("restored") and again["engine_calls"] == first["engine_calls"]
    steps = [f.step for f in dump.read(d / pipeline.DUMP)]
    assert steps == pipeline.expected_steps(json.loads((d / "scene.json").read_text()))
