fidelity: default8
profiles:
  default8:
    capillary: bridge
    cohesion_rule: drum
    cohesion_scale: 1.0
    drum_diameter_in_large_d: 12
    dumps_per_revolution: 20
    froude: 0.01
    min_particles: 3100
    packing_fraction: 0.55
    revolutions: 8.0
    seed: 1
    settle_s: 0.25
    size_spread: 0.05
    slab_depth_in_large_d: 2.2
    timestep_fraction: 0.25
    youngs_modulus_Pa: 1000000.0
