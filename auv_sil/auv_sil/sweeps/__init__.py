"""Studies: Monte Carlo sweeps on a Dask cluster (specs, tables, plots) and the paper's
experiment grid in-process."""
