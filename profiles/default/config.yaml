# Snakemake's workflow profile (read automatically from profiles/default next to the Snakefile).
# A killed run leaves its outputs marked incomplete; granmix's simulate resumes them from their
# checkpoints and keeps finished runs, so rerunning incomplete jobs is always safe here.
rerun-incomplete: true
