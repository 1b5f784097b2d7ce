# granmix configuration: the cases of Li & McCarthy, PRE 71, 021305 (2005), Table I,
# and the fidelity profiles that scale them to what a machine can afford.
# Units here follow the paper (mm, g/cm^3, degrees); granmix/config.py converts
# everything to SI in one place. Pick a profile with:
#   snakemake -j2 all --config fidelity=smoke
fidelity: default

# The experiment the scaled scenes keep similar to (Froude number of the drum).
experiment:
  drum_diameter_mm: 140.0
  rpm: 7.5

liquids:
  water: {surface_tension_N_m: 0.072, viscosity_Pa_s: 1.0e-3}

# Contact parameters shared by all particles and the drum wall.
contact:
  poisson: 0.25
  restitution: 0.6          # particle-particle and particle-wall
  friction: 0.4             # particle-particle Coulomb coefficient
  wall_friction: 0.6        # particle-wall (a rough wall drives the bed)

# Each case: radii (mm), densities (g/cm^3), wetting angles (deg; omit for dry),
# the liquid and the dry partner for wet cases. Particle 2 need not be the larger:
# the classifier relabels. Cases with the same physics share one simulation.
cases:
  3a: {R1_mm: 0.4,  R2_mm: 0.4,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5}
  3b: {R1_mm: 0.4,  R2_mm: 0.4,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 60, liquid: water, dry_partner: 3a}
  4a: {R1_mm: 0.25, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5}
  4d: {R1_mm: 0.25, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 60, liquid: water, dry_partner: 4a}
  4g: {R1_mm: 0.25, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 20, liquid: water, dry_partner: 4a}
  4j: {R1_mm: 0.25, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 60, theta2_deg: 20, liquid: water, dry_partner: 4a}
  4b: {R1_mm: 0.4,  R2_mm: 0.75, rho1_g_cm3: 2.5, rho2_g_cm3: 2.5}
  4e: {R1_mm: 0.4,  R2_mm: 0.75, rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 60, liquid: water, dry_partner: 4b}
  4h: {R1_mm: 0.4,  R2_mm: 0.75, rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 20, liquid: water, dry_partner: 4b}
  4k: {R1_mm: 0.4,  R2_mm: 0.75, rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 60, theta2_deg: 20, liquid: water, dry_partner: 4b}
  4c: {R1_mm: 0.75, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5}
  4f: {R1_mm: 0.75, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 60, liquid: water, dry_partner: 4c}
  4i: {R1_mm: 0.75, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 20, liquid: water, dry_partner: 4c}
  4l: {R1_mm: 0.75, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 60, theta2_deg: 20, liquid: water, dry_partner: 4c}
  5a: {R1_mm: 0.9,  R2_mm: 1.0,  rho1_g_cm3: 1.4, rho2_g_cm3: 2.5}
  5b: {R1_mm: 0.9,  R2_mm: 1.0,  rho1_g_cm3: 1.4, rho2_g_cm3: 2.5, theta1_deg: 50, theta2_deg: 70, liquid: water, dry_partner: 5a}
  7a: {R1_mm: 0.75, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5}
  7b: {R1_mm: 0.75, R2_mm: 1.0,  rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 20, liquid: water, dry_partner: 7a}
  7c: {R1_mm: 0.9,  R2_mm: 1.0,  rho1_g_cm3: 1.4, rho2_g_cm3: 2.5}
  7d: {R1_mm: 0.9,  R2_mm: 1.0,  rho1_g_cm3: 1.4, rho2_g_cm3: 2.5, theta1_deg: 20, theta2_deg: 60, liquid: water, dry_partner: 7c}

# How the mixing is measured (spec section 3) and judged.
analysis:
  radial_bins: 6               # equal-area annuli about the drum axis
  sector_bins: 12              # equal angular sectors
  min_cell_particles: 8        # a cell with fewer particle centres is not "useful"
  cell_size_in_large_d: 3      # the paper's IS: square cells 3 large diameters across (README: IS)
  floor_shuffles: 8            # finite-sample floor: IS of the frame with (type, radius) shuffled
  min_window_frames: 8         # the averaging window starts at the detected plateau and holds
  min_window_fraction: 0.25    #   at least this many frames and this fraction of the run
  verdict_measure: IS_cells_corr  # floor-corrected paper's IS (README: Verdict, why this one)
  verdict_sigma: 2.0           # |IS_dry - IS_wet| must exceed this many combined sems

# Numerical health: a run that breaks one of these stops with the guard's name and
# step, and its rule fails (README: Guards).
guards:
  max_overlap_fraction: 0.25   # of the smaller radius of the pair (checked in the deck and on every frame)
  energy_factor: 1.0           # kinetic energy above M g D (bed mass x gravity x drum diameter) is a blow-up
  checks_per_revolution: 200   # in-deck guard evaluations per revolution (and while settling)
  checkpoints_per_revolution: 2  # restart files while the drum turns: a killed run resumes from the newest

# Fidelity profiles. Sizes are in diameters of the larger particle of the case;
# the drum grows beyond drum_diameter_in_large_d until the bed holds min_particles;
# the periodic slab must be at least 2 x (1 + size_spread) large diameters deep;
# the timestep is the smallest of the limits in granmix/timestep.py (README: Timestep).
# contact_style (any profile): granmix (default: the plugin's fused Hertz-Mindlin + bridge kernel),
# granular (pair granular, its reference: the same law; needed for capillary: table) or
# hertz_history (dry only) (README: What the numbers mean, Contacts).
profiles:
  smoke:                        # CI: small scenes, half a revolution; checks the plumbing, not the physics
    plumbing_only: true           # its report carries a banner saying so
    run_unresolved: true          # every smoke scene is below the resolution floor: simulated anyway, verdicts `unresolved`
    drum_diameter_in_large_d: 8
    min_particles: 300
    slab_depth_in_large_d: 2.2
    youngs_modulus_Pa: 1.0e6
    timestep_fraction: 0.25
    revolutions: 0.5
    froude: 0.02
    dumps_per_revolution: 24
    settle_s: 0.1
    packing_fraction: 0.55
    size_spread: 0.05
    cohesion_scale: 1.0
    capillary: bridge             # bridge (hysteretic plugin) | table (distance-only)
    seed: 1
  default:                      # the main job (README: Profiles, the default protocol). Every drum at the
    drum_diameter_in_large_d: 30  # resolution floor (30 large diameters): the cheapest scene that resolves a
    min_particles: 0              # case; what that saves buys replicates and revolutions. The paper's material:
    affordable_particles: 6000    # full cohesion, no scaling rule. 4a-4j need ~26,000 particles at the floor:
    slab_depth_in_large_d: 2.2    # `unresolved` here, resolved by `overnight`
    youngs_modulus_Pa: 1.0e6
    timestep_fraction: 0.25
    revolutions: 5.0
    revolutions_cap: 15.0         # a run without a plateau is lengthened by revolutions_step up to this
    revolutions_step: 2.5         #   (README: Run length; the cap is set by the 2.5 h budget of `all`)
    froude: 0.01
    dumps_per_revolution: 20
    settle_s: 0.25
    packing_fraction: 0.55
    size_spread: 0.05
    cohesion_scale: 1.0
    capillary: bridge             # bridge (hysteretic plugin) | table (distance-only)
    replicates: 2
    seed: 1
  long:                         # default run 12 revolutions: the base of the cohesion study (README: Studies);
    drum_diameter_in_large_d: 30  # raising revolutions again continues its runs
    min_particles: 0
    affordable_particles: 6000
    slab_depth_in_large_d: 2.2
    youngs_modulus_Pa: 1.0e6
    timestep_fraction: 0.25
    revolutions: 12.0
    froude: 0.01
    dumps_per_revolution: 20
    settle_s: 0.25
    packing_fraction: 0.55
    size_spread: 0.05
    cohesion_scale: 1.0
    capillary: bridge
    replicates: 2
    seed: 1
  long_bond:                    # long with the cohesion the cohesion study's `continuous` criterion picked
    drum_diameter_in_large_d: 30  # (stop 19, docs/results/cohesion_bond: the strongest cohesion at which
    min_particles: 0              # every wet bed flows continuously): surface tension lowered until the
    affordable_particles: 6000    # case's largest Bo_g is 2; runs lengthened toward their plateau up to 36
    slab_depth_in_large_d: 2.2
    youngs_modulus_Pa: 1.0e6
    timestep_fraction: 0.25
    revolutions: 12.0
    revolutions_cap: 36.0         # 20 at first (stop 19); raised for every run of the profile when a run
    revolutions_step: 4.0         #   had no plateau at the cap: 4c seed 3 at 20, the dry 3a and 5a seed 1
                                  #   at 28 (plateaus found at 25.2 and 24.6, windows under the 25 % of the
                                  #   run the plateau test asks); the stationarity test alone decides
    froude: 0.01
    dumps_per_revolution: 20
    settle_s: 0.25
    packing_fraction: 0.55
    size_spread: 0.05
    cohesion_scale: 1.0
    cohesion_rule: bond
    bond_number_cap: 2.0
    capillary: bridge
    replicates: 4                 # the K of its kept tree (docs/results/long_bond_k4): with K = 2 the seeds'
    seed: 1                       #   spread has 1 degree of freedom (a verdict needs 14x its sem); set at
                                  #   stop 19 after K = 2 left 4c/4i inconclusive, before the K = 4 runs
  overnight:                    # resolves every case of Table I on 2 cores overnight: default with nothing
    drum_diameter_in_large_d: 30  # left unresolved (4a-4j at the floor: ~26,000 particles each), two
    min_particles: 0              # packing seeds as in default (the fused kernel buys the second since
    slab_depth_in_large_d: 2.2    # stop 12); `estimate` prints its cost (README: Profiles)
    youngs_modulus_Pa: 1.0e6
    youngs_modulus_rule: bed_load # the 4:1 fines beds get 3.7 MPa: their large particles' load on the
                                  #   fines overlapped them past the guard at 1 MPa (README: Bed load)
    timestep_fraction: 0.25
    revolutions: 5.0
    froude: 0.01
    dumps_per_revolution: 20
    settle_s: 0.25
    packing_fraction: 0.55
    size_spread: 0.05
    cohesion_scale: 1.0
    capillary: bridge
    replicates: 2
    seed: 1
  cluster:                      # high fidelity, for a cluster: the experiment's 14 cm drum for 2 mm beads
    drum_diameter_in_large_d: 70  # (4c/4i); the experiment's 7.5 rpm (no froude key); 16 ranks per run
    min_particles: 0
    slab_depth_in_large_d: 4.4
    youngs_modulus_Pa: 5.0e6
    youngs_modulus_rule: bed_load # 4a-4j: 7.9 MPa (a 70 d_large drum's load on the fines; README: Bed load)
    timestep_fraction: 0.15
    revolutions: 20.0
    dumps_per_revolution: 20
    settle_s: 0.5
    packing_fraction: 0.55
    size_spread: 0.05
    cohesion_scale: 1.0
    cohesion_rule: drum           # x D_sim / D_experiment: 1 at full scale, less in smaller drums
    capillary: bridge
    mpi_ranks: 16
    seed: 1
# What accuracy costs (`snakemake -j2 accuracy`, results/accuracy/): each knob varied alone
# around the main job's protocol (`default`: same scene, seeds, window and verdict rule as
# `all`), on the paper's simulated M pair (7a/7b = 4c/4i) and an E pair; 2 seeds per point.
# About 144 core-minutes, 72 min with -j2 (`estimate --study accuracy`); a bigger machine
# lengthens the lists: a 45 d_large drum adds 48 core-min; revolutions: the cohesion study runs
# these pairs to 12 (README: Studies).
accuracy:
  base: default
  pairs: [[4c, 4i], [5a, 5b]]
  ladder:
    slab_depth_in_large_d: [3.3]
    youngs_modulus_Pa: [3.0e5, 2.0e6]
    timestep_fraction: [0.15]
    revolutions: [30.0]           # the experiment's time to its asymptotic state (README: Accuracy)

# What the DEM's deviations from the paper's model change (`snakemake -j2 switches`,
# results/switches/): each switch alone on the default protocol (same scene, seeds, window and
# verdict rule as `all`), on the paper's M pair, an E pair and a 4:1 fines pair. The base is the
# paper's model: one bridge volume (0.1 % of the largest particle), min-cosine contact angle of an
# unlike pair, no bridge viscosity. 4a/4d cost more than `default` affords: `unresolved` here,
# run with a base that affords ~26,500 particles (README: Studies).
switches:
  base: default
  pairs: [[4c, 4i], [5a, 5b], [4a, 4d]]
  ladder:
    bridge_volume: [pair]         # each bridge 0.1 % of its own pair's larger particle
    wetting_rule: [mean]          # an unlike pair wets with the mean of both cosines
    bridge_viscosity: [true]      # the Nase viscous force on (the liquid's viscosity)

# Full cohesion against the scaling rules (`snakemake -j2 cohesion`, results/cohesion/), on the
# M pair, an E pair and the most cohesive cheap pair (3b: Bo_g 26) at 12 revolutions. The rule is
# chosen by the flow alone, never by IS or a verdict (README: Studies, fixed before the runs):
# the primary is the point of strongest cohesion at which every wet run of the study rolls
# (`flow.angle_regime`, each seed; indeterminate is not rolling), as the experiment's beds did;
# ladder.md names it (`accuracy.flow_primary`), and full cohesion stays in every report.
cohesion:
  base: long
  pairs: [[4c, 4i], [5a, 5b], [3a, 3b]]
  ladder:
    cohesion_rule: [drum]         # surface tension x D_sim / D_experiment: keeps Bo_g d / D
  combos:                         # surface tension lowered until the case's largest Bo_g is the cap
    - {cohesion_rule: bond, bond_number_cap: 2.0}   # (full cohesion: 3b 26, 4i 8.4, 5b 6.2; the
    - {cohesion_rule: bond, bond_number_cap: 1.0}   #  drum rule leaves 4.4, 3.6 and 2.7, and its
    - {cohesion_rule: bond, bond_number_cap: 0.5}   #  wet 4i and 5b beds slumped at stop 11)

# The same scenes on every engine (`snakemake -j2 engines`, results/engines/): the M pair 4c/4i
# and the E pair 5a/5b on LAMMPS (granmix's kernel and bridge) and on LIGGGHTS (its own Hertz-
# Mindlin and easo/capillary/viscous bridge), same scene, timestep and seeds. Fixed before any
# LIGGGHTS run: the default protocol (window, verdict rule, 5 revolutions: the cohesion study
# found no plateau at 12 either, so no affordable length gives verdicts), with each bridge
# holding 0.1 % of its own pair's larger particle, the volume rule LIGGGHTS' one liquid content
# can express (README: Engines).
engines:
  base: default
  common:
    bridge_volume: pair
  pairs: [[4c, 4i], [5a, 5b]]
  ladder:
    engine: [liggghts]
