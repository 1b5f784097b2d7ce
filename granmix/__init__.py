"""granmix: cohesive binary mixing in rotating drums (Li & McCarthy 2005), DEM workflow."""
