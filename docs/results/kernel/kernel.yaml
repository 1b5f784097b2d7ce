profiles:
  kernel_granmix:
    drum_diameter_in_large_d: 30
    min_particles: 0
    affordable_particles: 6000
    slab_depth_in_large_d: 2.2
    youngs_modulus_Pa: 1.0e6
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
    contact_style: granmix
