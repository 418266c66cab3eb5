"""Studies at scale: parameter sweeps, populations and Monte Carlo runs on Dask (``docs/studies.md``).

- :mod:`.description` reads and validates a study file (TOML);
- :mod:`.design` turns it into points (grid, random, Sobol', Latin hypercube, Saltelli);
- :mod:`.tasks` computes one point: a pure function of its inputs and seed;
- :mod:`.runner` runs the points on a Dask cluster and appends each finished batch to a Parquet dataset;
- :mod:`.summarize` writes the tables and figures of a finished study.
"""
