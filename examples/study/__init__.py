"""Robustness and sensitivity study of the inverse compensator, on Dask (docs/study.md).

Modules, one job each:
  cli       arguments and their checks           signals   u_d(t)
  params    nominal parameters, valid ranges      simulate  the chain through the FMU in FMPy
  designs   one row per simulation, per part      engine    serial / Dask, batches, the FMU plugin
  store     per-batch results on disk, resume     sobol     SALib sampling and analysis
  report    tables and the summary                figures   PNG figures
  run       the study from a checked Config       bench     simulations per second
"""
