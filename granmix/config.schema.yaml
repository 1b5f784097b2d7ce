# JSON Schema of config.yaml: structure, types, ranges and defaults, in one place.
#
# granmix.config reads its ranges, defaults and choices from this file and checks them itself,
# with one line naming the case and key; the Snakefile then runs Snakemake's validate() on the
# same config against it (the convention Snakemake users know); editors can use it too
# (`# yaml-language-server: $schema=granmix/config.schema.yaml`). What no schema can say (a wet
# case's dry partner, the particle budget, froude or rpm) stays in granmix/config.py.
# `x-reason`: appended to the message when a value is out of range.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: granmix config.yaml
type: object
additionalProperties: false
required: [experiment, contact, cases, analysis, profiles]
properties:
  fidelity:
    description: the profile `snakemake all` runs (--config fidelity=NAME)
    type: [string, integer]
    pattern: "^[A-Za-z0-9_.+-]+$"
    default: default
  experiment: {$ref: "#/$defs/experiment"}
  liquids:
    type: object
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties: {$ref: "#/$defs/liquid"}
  contact: {$ref: "#/$defs/contact"}
  cases:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties: {$ref: "#/$defs/case"}
  analysis: {$ref: "#/$defs/analysis"}
  guards: {$ref: "#/$defs/guards"}
  profiles:
    type: object
    propertyNames: {$ref: "#/$defs/profile_name"}
    additionalProperties: {$ref: "#/$defs/profile"}
  accuracy: {$ref: "#/$defs/study"}
  switches: {$ref: "#/$defs/study"}
  cohesion: {$ref: "#/$defs/study"}
  engines: {$ref: "#/$defs/study"}

$defs:
  name:
    description: a case or liquid name (a YAML integer such as `3:` is read as its digits)
    type: [string, integer]
    pattern: "^[A-Za-z0-9_.-]+$"
  profile_name:
    type: [string, integer]
    pattern: "^[A-Za-z0-9_.+-]+$"

  experiment:
    description: the paper's drum, for profiles that give no froude or rpm
    type: object
    additionalProperties: false
    required: [drum_diameter_mm, rpm]
    properties:
      drum_diameter_mm: {type: number, exclusiveMinimum: 1.0, maximum: 10000.0}
      rpm: {type: number, exclusiveMinimum: 0.0, maximum: 600.0}

  liquid:
    type: [object]
    additionalProperties: false
    required: [surface_tension_N_m, viscosity_Pa_s]
    properties:
      surface_tension_N_m:
        description: N/m, from liquid helium (about 1e-4) to molten metals (about 1)
        type: number
        minimum: 1.0e-4
        maximum: 1.0
      viscosity_Pa_s: {type: number, minimum: 0.0, maximum: 1000.0}

  contact:
    type: object
    additionalProperties: false
    required: [poisson, restitution, friction, wall_friction]
    properties:
      poisson: {type: number, minimum: 0.0, maximum: 0.49}
      restitution: {type: number, minimum: 0.01, maximum: 1.0}
      friction: {type: number, minimum: 0.0, maximum: 2.0}
      wall_friction: {type: number, minimum: 0.0, maximum: 2.0}

  case:
    description: one row of Table I, in the paper's units
    type: object
    additionalProperties: false
    required: [R1_mm, R2_mm, rho1_g_cm3, rho2_g_cm3]
    properties:
      R1_mm: {description: radius of component 1 (mm), type: number, minimum: 0.01, maximum: 50.0}
      R2_mm: {description: radius of component 2 (mm), type: number, minimum: 0.01, maximum: 50.0}
      rho1_g_cm3: {description: density of component 1 (g/cm^3), type: number, minimum: 0.1, maximum: 25.0}
      rho2_g_cm3: {description: density of component 2 (g/cm^3), type: number, minimum: 0.1, maximum: 25.0}
      theta1_deg: &theta
        description: wetting angle of component 1 (degrees); wet cases only
        type: [number, "null"]
        minimum: 0.0
        exclusiveMaximum: 90.0
        x-reason: a non-wetting surface forms no pendular bridge; leave the case dry
      theta2_deg:
        <<: *theta
        description: wetting angle of component 2 (degrees); wet cases only
      liquid: {description: a name under liquids; wet cases only, type: [string, integer, "null"]}
      dry_partner: {description: the dry case a wet one is judged against, type: [string, integer, "null"]}
      capillary: {description: overrides the profile's capillary model (wet cases), enum: [bridge, table]}
      engine: {description: overrides the profile's engine, enum: [lammps, liggghts]}

  profile:
    description: one fidelity level (README, Profiles)
    type: object
    additionalProperties: false
    required: [drum_diameter_in_large_d, slab_depth_in_large_d, youngs_modulus_Pa, timestep_fraction,
               revolutions, dumps_per_revolution, settle_s, packing_fraction]
    properties:
      drum_diameter_in_large_d: {type: number, minimum: 6.0, maximum: 1000.0}
      min_particles: {type: integer, minimum: 0, maximum: 10000000, default: 0}
      slab_depth_in_large_d: {description: periodic slab depth (large diameters), type: number, minimum: 1.0, maximum: 100.0}
      youngs_modulus_Pa: {type: number, minimum: 1.0e+4, maximum: 1.0e+12}
      youngs_modulus_rule: {description: "fixed: youngs_modulus_Pa for every case; bed_load: the softest E at or above it at which the bed's load keeps overlaps inside the guard", enum: [fixed, bed_load], default: fixed}
      timestep_fraction: {description: timestep / Rayleigh time, type: number, exclusiveMinimum: 0.0, maximum: 1.0}
      steps_per_collision: {type: number, minimum: 1.0, maximum: 1000.0, default: 10.0}
      revolutions: {type: number, exclusiveMinimum: 0.0, maximum: 1000.0}
      revolutions_cap: {description: "a run without a plateau is lengthened up to this (0: exactly `revolutions`)", type: number, minimum: 0.0, maximum: 1000.0, default: 0.0}
      revolutions_step: {description: how much longer each lengthening makes a run without a plateau, type: number, minimum: 0.0, maximum: 1000.0, default: 0.0}
      froude: {description: "omega^2 R / g; with rpm absent too: the experiment's", type: [number, "null"], minimum: 1.0e-5, maximum: 0.5}
      rpm: {type: [number, "null"], minimum: 0.01, maximum: 600.0}
      dumps_per_revolution: {type: integer, minimum: 1, maximum: 10000}
      settle_s: {type: number, exclusiveMinimum: 0.0, maximum: 100.0}
      packing_fraction: {type: number, minimum: 0.3, maximum: 0.64}
      size_spread: {description: relative half-width of each component's uniform radius spread, type: number, minimum: 0.0, maximum: 0.3, default: 0.0}
      cohesion_scale: {type: number, minimum: 0.0, maximum: 100.0, default: 1.0}
      cohesion_rule: {description: "none: full cohesion; drum: surface tension x D_sim / D_experiment; bond: surface tension lowered so that the case's largest Bond number is at most bond_number_cap", enum: [none, drum, bond], default: none}
      bond_number_cap: {description: "with cohesion_rule bond: the largest Bo_g of any pair of the case (the classifier's Bond numbers); never raises cohesion", type: [number, "null"], exclusiveMinimum: 0.0, maximum: 1000.0, default: null}
      contact_style: {description: "granmix (fused kernel), granular (pair granular, the reference), hertz_history", enum: [granmix, granular, hertz_history], default: granmix}
      capillary: {enum: [bridge, table], default: bridge}
      seed: {type: integer, minimum: 1, maximum: 2147483647, default: 1}
      mpi_ranks: {type: integer, minimum: 1, maximum: 4096, default: 1}
      engine: {enum: [lammps, liggghts], default: lammps}
      plumbing_only: {description: its report carries a banner, type: boolean, default: false}
      max_particles: {type: integer, minimum: 1, maximum: 100000000, default: 2000000}
      bridge_volume: {description: "system: 0.1 % of the largest particle for every bridge; pair: of each pair's larger", enum: [system, pair], default: system}
      bridge_viscosity: {description: the viscous bridge force (the paper has none), type: boolean, default: false}
      wetting_rule: {description: "an unlike pair's wetting angle: min (the classifier's cosine rule) or mean cosine", enum: [min, mean], default: min}
      replicates: {description: packing seeds per simulation, type: integer, minimum: 1, maximum: 100, default: 1}
      run_unresolved: {description: simulate scenes below the resolution floor anyway (verdicts unresolved), type: boolean, default: false}
      affordable_particles: {description: "larger scenes are `unresolved`, never built (0: no limit)", type: integer, minimum: 0, maximum: 100000000, default: 0}

  analysis:
    type: object
    additionalProperties: false
    required: [radial_bins, sector_bins, min_cell_particles, verdict_sigma]
    properties:
      radial_bins: {type: integer, minimum: 2, maximum: 100}
      sector_bins: {type: integer, minimum: 2, maximum: 360}
      min_cell_particles: {type: integer, minimum: 1, maximum: 10000}
      verdict_measure:
        description: the IS a verdict is taken on (granmix.mixing's registry, floors excluded)
        enum: [IS_radial, IS_sector, IS_polar, IS_cells, IS_radial_corr, IS_sector_corr, IS_polar_corr, IS_cells_corr]
        default: IS_cells_corr
      verdict_sigma: {type: number, exclusiveMinimum: 0.0, maximum: 10.0}
      cell_size_in_large_d: {type: number, minimum: 1.0, maximum: 100.0, default: 3.0}
      floor_shuffles: {type: integer, minimum: 1, maximum: 1000, default: 8}
      min_window_frames: {type: integer, minimum: 4, maximum: 100000, default: 8}
      min_window_fraction: {type: number, minimum: 0.05, maximum: 1.0, default: 0.25}
      resolution_min_drum_in_large_d: {type: number, minimum: 0.0, maximum: 1000.0, default: 30.0}
      resolution_min_large_particles: {type: integer, minimum: 0, maximum: 10000000, default: 300}

  guards:
    type: object
    additionalProperties: false
    properties:
      max_overlap_fraction: {type: number, minimum: 0.001, maximum: 0.5, default: 0.25}
      energy_factor: {type: number, minimum: 0.01, maximum: 1.0e+6, default: 1.0}
      checks_per_revolution: {type: integer, minimum: 1, maximum: 100000, default: 200}
      checkpoints_per_revolution: {type: number, minimum: 0.0, maximum: 1000.0, default: 2.0}

  study:
    description: knobs varied one at a time around a base profile, on dry/wet pairs (README, Studies)
    type: [object, "null"]
    additionalProperties: false
    required: [base, pairs]
    properties:
      base: {type: [string, integer]}
      pairs:
        type: array
        minItems: 1
        items: {type: array, minItems: 2, maxItems: 2, items: {type: [string, integer]}}
      ladder:
        type: object
        additionalProperties: {type: array, minItems: 1}
      combos:
        type: [array, "null"]
        items: {type: object, minProperties: 2}
      common: {type: object}
