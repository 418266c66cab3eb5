"""Generated inverse dynamics (C and NumPy) against Pinocchio's RNEA, per call, in one run.

Run: ``python benchmarks/bench_symbolic.py``. Writes its section of
``benchmarks/RESULTS.md``. For each robot: the time to derive the Newton–Euler
program and to compile it, its size, and the time per state of

- Pinocchio's ``rnea`` (raw, the reference),
- the generated C function called once per state through ctypes, and in its own
  ``_batch`` loop over 1000 states (per state),
- the generated NumPy function called once per state, and vectorised over 1000
  states (per state),

with the largest difference from Pinocchio over the batch.
"""

from __future__ import annotations

import tempfile
import time

import numpy as np
import pinocchio as pin

import limbsim
from limbsim.dynamics.base_parameters import standard_parameters
from limbsim.symbolic import SymbolicModel, compile_c, inverse_dynamics_program, python_function

from _results import per_call, write_section

BATCH = 1000


def bench_robot(name: str, rng: np.random.Generator, workdir: str) -> dict:
    robot = limbsim.load(name)
    start = time.perf_counter()
    program = inverse_dynamics_program(SymbolicModel(robot.description)).with_cse()
    derive = time.perf_counter() - start
    start = time.perf_counter()
    c_fn = compile_c(program, workdir)
    compile_time = time.perf_counter() - start
    np_fn = python_function(program)
    p, g = standard_parameters(robot), np.asarray(robot.description.gravity, float)
    q = np.array([robot.random_configuration(rng) for _ in range(BATCH)])
    qd, qdd = rng.normal(size=q.shape), rng.normal(size=q.shape)
    model, data = robot.model, robot.model.createData()

    def pin_one():
        return pin.rnea(model, data, q[0], qd[0], qdd[0])

    reference = np.array([pin.rnea(model, data, a, b, c) for a, b, c in zip(q, qd, qdd)])
    worst = float(np.abs(c_fn(q, qd, qdd, p, g) - reference).max())  # no friction in the shipped robots
    return {
        "robot": name,
        "assignments": len(program.assignments),
        "operations": program.operation_count,
        "derive": derive,
        "compile": compile_time,
        "pinocchio": per_call(pin_one),
        "c_single": per_call(lambda: c_fn(q[0], qd[0], qdd[0], p, g)),
        "c_batch": per_call(lambda: c_fn(q, qd, qdd, p, g), number=20) / BATCH,
        "numpy_single": per_call(lambda: np_fn(q[0], qd[0], qdd[0], p, g), number=200),
        "numpy_batch": per_call(lambda: np_fn(q, qd, qdd, p, g), number=10) / BATCH,
        "worst": worst,
    }


def main() -> None:
    rng = np.random.default_rng(0)
    rows = []
    with tempfile.TemporaryDirectory() as workdir:
        for name in ("hand9", "arm15"):
            if name in limbsim.shipped_robots():
                rows.append(bench_robot(name, rng, workdir))
                print(rows[-1])
    us = lambda s: f"{s * 1e6:.2f}"  # noqa: E731
    lines = [
        "## bench_symbolic: generated inverse dynamics (`python benchmarks/bench_symbolic.py`)",
        "",
        f"Per state, best of 7 repeats. *C batch* and *NumPy batch* evaluate {BATCH} states in one call. "
        "The generated code takes the 13 standard parameters per joint as an input (it serves identification "
        "too), Pinocchio has them compiled into its model.",
        "",
        "| robot | program (assignments / ops) | derive [s] | cc -O2 [s] | Pinocchio RNEA [µs] | C per call [µs] | "
        "C batch [µs] | NumPy per call [µs] | NumPy batch [µs] | C batch / RNEA | C per call / RNEA | "
        "NumPy batch / RNEA | max abs(C − RNEA) [N·m] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['robot']} | {r['assignments']} / {r['operations']} | {r['derive']:.2f} | {r['compile']:.2f} | "
            f"{us(r['pinocchio'])} | {us(r['c_single'])} | {us(r['c_batch'])} | {us(r['numpy_single'])} | "
            f"{us(r['numpy_batch'])} | {r['c_batch'] / r['pinocchio']:.2f} | {r['c_single'] / r['pinocchio']:.2f} | "
            f"{r['numpy_batch'] / r['pinocchio']:.2f} | {r['worst']:.1e} |")
    lines += ["", "Every time is measured from Python: Pinocchio's includes its binding's call overhead (about 1 µs), "
              "and a single C call is dominated by the ctypes and array-conversion overhead; "
              "the batch column is the cost of the generated code itself."]
    write_section("bench_symbolic", "\n".join(lines))


if __name__ == "__main__":
    main()
