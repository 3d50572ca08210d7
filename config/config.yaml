# Sweep configuration (rules arrive with the pipeline issue).
sweeps: {}
