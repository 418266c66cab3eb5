"""Closed-loop simulation speed: limbsim against a plain SciPy loop and Robotics Toolbox ``fdyn``.

Run: ``python benchmarks/bench_sim.py`` (needs ``pip install -e '.[bench]'``).
Writes its section of ``benchmarks/RESULTS.md``. The task (issue 3): arm15 with
computed torque (seed 002 Tables 3.2–3.3 gains and set-points) at 1 kHz control
with zero-order hold, measured in simulated seconds per wall-clock second.

- limbsim: :func:`limbsim.sim.simulate` with its default fixed-step RK4 (two
  steps per control period) and with SciPy's RK45 per period.
- plain SciPy loop: what one writes by hand: per control tick one raw
  ``pin.rnea`` for the torque, then ``solve_ivp`` (RK45, rtol 1e-8, atol 1e-10)
  over the period with raw ``pin.aba``.
- Robotics Toolbox for Python: ``fdyn`` (RK45) on the URDF exported by
  limbsim, its torque callback holding RTB's own ``rne`` computed torque for
  each 1 ms period. It is run over a shorter horizon because it is slow; the
  URDF has no rotor inertia, so its plant differs slightly (speed only).
- One controller tick: ``ComputedTorque.torque`` against one raw ``pin.rnea``.

Targets: limbsim at least as fast as the plain SciPy loop, at least 10× RTB,
one tick at most 5× one RNEA call.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

import limbsim
from limbsim.control import ComputedTorque
from limbsim.control.presets import position_setup
from limbsim.sim import simulate

from _results import best_of, per_call, rtb_peer, write_section

RATE = 1000.0
HORIZON = 0.5  # simulated seconds for limbsim and the SciPy loop
RTB_HORIZON = 0.02


def plain_scipy_loop(robot, setup, trajectory, horizon: float) -> np.ndarray:
    model, data = robot.model, robot.model.createData()
    n, period = robot.n, 1.0 / RATE
    ticks = int(round(horizon * RATE))
    ref = trajectory.evaluate(np.arange(ticks) * period)
    y = np.concatenate([ref.q[0], ref.qd[0]])
    for k in range(ticks):
        q, qd = y[:n], y[n:]
        w = ref.qdd[k] + setup.kv * (ref.qd[k] - qd) + setup.kp * (ref.q[k] - q)
        tau = pin.rnea(model, data, q, qd, w).copy()
        sol = solve_ivp(lambda t, s: np.concatenate([s[n:], pin.aba(model, data, s[:n], s[n:], tau)]),
                        (k * period, (k + 1) * period), y, rtol=1e-8, atol=1e-10)
        y = sol.y[:, -1]
    return y[:n]


def rtb_fdyn(robot, setup, trajectory, horizon: float):
    peer, perm = rtb_peer(robot)
    kp, kv = np.empty(robot.n), np.empty(robot.n)
    kp[perm], kv[perm] = setup.kp, setup.kv
    held = {"tick": -1, "tau": None}

    def torque(r, t, q, qd):
        tick = int(t * RATE + 1e-9)
        if tick != held["tick"]:  # zero-order hold: one RNEA per 1 ms period
            ref = trajectory.evaluate(tick / RATE)
            qr, qdr, qddr = (np.empty(robot.n) for _ in range(3))
            qr[perm], qdr[perm], qddr[perm] = ref.q, ref.qd, ref.qdd
            held["tick"], held["tau"] = tick, r.rne(q, qd, qddr + kv * (qdr - qd) + kp * (qr - q))
        return held["tau"]

    q0 = np.empty(robot.n)
    q0[perm] = trajectory.evaluate(0.0).q

    def run():
        held["tick"] = -1
        return peer.fdyn(horizon, q0, torque, solver_args={"max_step": 1.0 / RATE})

    return run


def main() -> None:
    robot = limbsim.load("arm15")
    setup = position_setup(robot)
    trajectory = setup.trajectory(robot.q_zero)
    rows = []

    t_rk4, res = best_of(lambda: simulate(robot, ComputedTorque(robot, setup.kp, setup.kv), trajectory, HORIZON))
    t_rk45, res45 = best_of(lambda: simulate(robot, ComputedTorque(robot, setup.kp, setup.kv), trajectory, HORIZON,
                                             integrator="RK45", rtol=1e-8, atol=1e-10))
    t_plain, q_plain = best_of(lambda: plain_scipy_loop(robot, setup, trajectory, HORIZON))
    # Both end at t = HORIZON (limbsim's last row; the plain loop's state after its last period).
    agreement = float(np.abs(res.q[-1] - q_plain).max())
    rows.append(("limbsim simulate, RK4 (default: 2 steps/period)", HORIZON / t_rk4))
    rows.append(("limbsim simulate, SciPy RK45 per period", HORIZON / t_rk45))
    rows.append(("plain loop: solve_ivp + raw Pinocchio", HORIZON / t_plain))

    rtb_rate = None
    try:
        run = rtb_fdyn(robot, setup, trajectory, RTB_HORIZON)
        t_rtb, _ = best_of(run, repeat=1)
        rtb_rate = RTB_HORIZON / t_rtb
        rows.append((f"Robotics Toolbox fdyn (RK45) on the URDF, {RTB_HORIZON:g} s horizon", rtb_rate))
    except ImportError:
        print("roboticstoolbox-python is not installed: pip install -e '.[bench]'")

    ctc = ComputedTorque(robot, setup.kp, setup.kv)
    model, data = robot.model, robot.model.createData()
    q = robot.random_configuration(np.random.default_rng(0))
    qd = np.full(robot.n, 0.3)
    ref = trajectory.evaluate(0.4)
    tick = per_call(lambda: ctc.torque(0.4, q, qd, ref), number=5000)
    rnea = per_call(lambda: pin.rnea(model, data, q, qd, ref.qdd), number=5000)

    ours = HORIZON / t_rk4
    lines = [
        "## Closed-loop simulation (bench_sim.py)",
        "",
        f"arm15, computed torque with seed 002 Tables 3.2–3.3, {RATE:g} Hz zero-order hold. "
        "Speed in simulated seconds per wall-clock second (best of 3; RTB one run).",
        "",
        "| simulator | sim-s / wall-s | limbsim RK4 ÷ this |",
        "|---|---|---|",
        *(f"| {name} | {rate:.3g} | {ours / rate:.2f}× |" for name, rate in rows),
        "",
        f"One computed-torque tick: {tick * 1e6:.2f} µs; one raw `pin.rnea`: {rnea * 1e6:.2f} µs; "
        f"ratio {tick / rnea:.2f} (target ≤ 5).",
        "",
        f"limbsim RK4 and the plain SciPy loop end {agreement:.1e} rad apart after {HORIZON:g} s.",
        "",
        "Targets: ≥ 1× the plain SciPy loop: " + ("met" if ours >= HORIZON / t_plain else "**not met**") +
        "; ≥ 10× RTB: " + ("not measured" if rtb_rate is None else ("met" if ours >= 10 * rtb_rate else "**not met**"))
        + "; tick ≤ 5 RNEA: " + ("met" if tick <= 5 * rnea else "**not met**") + ".",
    ]
    print("\n".join(lines))
    write_section("bench_sim", "\n".join(lines))


if __name__ == "__main__":
    main()
