"""Layer 4: files and people. Scene files and their JSON Schema, the run pipeline and
load_result, output files, plots, progress, the command line, `ancf compile` and parameter
sweeps."""
