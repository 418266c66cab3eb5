"""MuJoCo co-simulation: the hand scene with the limbsim controller in the loop against MuJoCo alone.

Run: ``python benchmarks/bench_mujoco.py``. Writes its section of
``benchmarks/RESULTS.md``. Target (issue 6): the controller costs no more than
the physics step, i.e. (co-simulation time per step) ≤ 2 × (physics time per step).

All runs start from the same state of ``hand9_grasp``: 2.2 s into the scene,
fingers squeezing the cylinder (contacts active), and advance the same number
of 0.2 ms steps:

- *co-simulation*: :class:`limbsim.sim.mujoco_sim.CoSimulation` with the scene's
  PD + gravity controller at every step (state read, torque computed and written,
  the record kept);
- *MuJoCo, constant control, one call*: ``mj_step(model, data, nstep)`` with
  the torques frozen at the start state (the physics alone);
- *MuJoCo, constant control, Python loop*: one ``mj_step`` per Python call.
"""

from __future__ import annotations

import copy

import mujoco

from limbsim.sim.mujoco_scenes import make_scene

from _results import best_of, write_section

STEPS = 5000
REPEATS = 3


def main() -> None:
    scene = make_scene("hand9_grasp", quick=True)
    scene.simulation().run(2.2)  # to the squeeze
    model, plant = scene.plant.model, scene.plant
    start = copy.copy(plant.data)
    contacts = start.ncon
    sim = scene.simulation()
    duration = STEPS * model.opt.timestep

    def reset():
        mujoco.mj_copyData(plant.data, model, start)

    def cosim():
        reset()
        sim.run(duration)

    def physics_one_call():
        reset()
        mujoco.mj_step(model, plant.data, nstep=STEPS)

    def physics_loop():
        reset()
        data = plant.data
        for _ in range(STEPS):
            mujoco.mj_step(model, data)

    t_cosim, t_one, t_loop = (best_of(fn, REPEATS)[0] for fn in (cosim, physics_one_call, physics_loop))
    per = {k: v / STEPS * 1e6 for k, v in (("cosim", t_cosim), ("one", t_one), ("loop", t_loop))}
    ratio = per["cosim"] / per["one"]
    controller = per["cosim"] - per["loop"]
    met = "met" if controller <= per["one"] else "not met"
    body = f"""## bench_mujoco: hand9 grasp co-simulation (`python benchmarks/bench_mujoco.py`)

{STEPS} steps of {model.opt.timestep * 1e3:g} ms from the squeeze of `hand9_grasp` ({contacts} contacts, {model.nv} DOF
with the carriage and the free cylinder), best of {REPEATS}. The controller (PD + gravity from Pinocchio) runs at
every step (5 kHz).

| run | steps / s | µs / step |
|---|---|---|
| co-simulation, limbsim controller in the loop | {1e6 / per['cosim']:.0f} | {per['cosim']:.1f} |
| MuJoCo alone, constant control, `mj_step(nstep)` | {1e6 / per['one']:.0f} | {per['one']:.1f} |
| MuJoCo alone, constant control, Python loop of `mj_step` | {1e6 / per['loop']:.0f} | {per['loop']:.1f} |

Co-simulation / MuJoCo alone: **{ratio:.2f}×**. Controller and loop overhead per step (co-simulation − Python loop):
{controller:.1f} µs against {per['one']:.1f} µs of physics: target "controller ≤ physics step" {met}.
"""
    write_section("bench_mujoco", body)
    print(body)


if __name__ == "__main__":
    main()
