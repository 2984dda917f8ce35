"""Analysis of runs and bags: the report, Tables II/III, plots, the fin-authority bound,
provenance and the parameter reference."""
