"""Identification from what a bench measures (issue #20).

One module per job:

- :mod:`.bench` — the simulated bench: encoders behind a gear, motor currents
  (torque constant, offset, noise, transport delay), the controller in the loop;
  its configuration read from TOML.
- :mod:`.bench_file` — the bench-data file format (CSV, NPZ) for real measurements.
- :mod:`.processing` — zero-phase Butterworth filtering, central differences,
  parallel filtering and decimation of the regressor rows and the torques.
- :mod:`.estimators` — OLS, WLS and IDIM-IV on the processed rows, friction and
  current offsets identified with the inertial parameters.
- :mod:`.study` — bias and spread of the estimators over noise draws.
"""
