"""``limbsim symbolic``, ``limbsim baseparams``, ``limbsim identify``: symbolic models, base parameters, identification."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import typer
from rich.table import Table

from ..io import atomic_write_text
from ..models.names import comment_text
from .common import console, fail, load_robot, markup_escape, output_errors, progress_bar, require_choice
from .main import app

_WHAT = ("fk", "jacobian", "dynamics", "mass", "gravity")
_FORMATS = ("latex", "python", "c")


def build_program(robot, what: str, symbolic_lengths: bool):
    """The program for `what`, and the model it came from."""
    from ..symbolic import SymbolicModel, gravity_program, inverse_dynamics_program, mass_matrix_program

    model = SymbolicModel(robot.description, geometry="symbolic" if symbolic_lengths else "numeric")
    makers = {
        "fk": model.fk_program, "jacobian": model.jacobian_program,
        "dynamics": lambda: inverse_dynamics_program(model),
        "mass": lambda: mass_matrix_program(model), "gravity": lambda: gravity_program(model),
    }
    return makers[what](), model


@app.command()
def symbolic(
    robot: str = typer.Argument(..., help="Shipped robot name or a .toml file."),
    what: str = typer.Option("fk", "--what", help="fk | jacobian | dynamics | mass | gravity."),
    fmt: str = typer.Option("latex", "--format", help="latex | python | c."),
    out: Path = typer.Option(None, "--out", help="Write to this file instead of printing."),
    cse: bool = typer.Option(True, "--cse/--no-cse", help="Extract common subexpressions (python, c)."),
) -> None:
    """Closed-form model of ROBOT from its description: LaTeX, NumPy code or C code.

    LaTeX uses symbolic lengths (D2, R5, …) and the C12 = cos(q1+q2) notation, in
    closed form for small models and as a program of intermediates otherwise;
    Python and C use the description's numbers. Inputs: q, qd, qdd (per joint,
    frame-numbered), p (13 standard parameters per joint), g (gravity, world).
    """
    require_choice("--what", what, _WHAT)
    require_choice("--format", fmt, _FORMATS)
    r = load_robot(robot)
    from ..symbolic import c_source, python_source
    from ..symbolic.latex import latex_program

    with console.status(f"generating {what} of {markup_escape(r.name)}"):
        program, model = build_program(r, what, symbolic_lengths=(fmt == "latex"))
        if fmt == "latex":
            text = latex_program(program, model.trig_values(), labels=_labels(model, what))
        else:
            program = program.with_cse() if cse else program
            text = ("import numpy as np\n\n\n" + python_source(program)) if fmt == "python" else c_source(program)
    if out is None:
        console.print(text, markup=False, highlight=False, soft_wrap=True)
    else:
        with output_errors("--out", out):
            atomic_write_text(out, text)
        console.print(f"wrote {out} ({len(program.assignments)} intermediates)")


def _tex(name: str) -> str:
    """A frame name as LaTeX subscript text: TeX's special characters dropped (names come from the file)."""
    return comment_text(name).replace("_", " ")


def _labels(model, what: str) -> list[str]:
    """Left-hand sides in the theses' notation: ⁰T_j(r, c), Γ_j, A_ij, Q_j."""
    joints = model.joint_numbers
    if what == "fk":
        return [f"{{}}^{{0}}T_{{{_tex(name)}}}({r}, {c})"
                for name in model.leaf_frames() for r in range(1, 4) for c in range(1, 5)]
    if what == "jacobian":
        return [f"J_{{{_tex(name)}}}({r}, {j})"
                for name in model.leaf_frames() for r in range(1, 7) for j in joints]
    if what == "mass":
        return [f"A_{{{i},{j}}}" for i in joints for j in joints]
    letter = "Q" if what == "gravity" else r"\Gamma"
    return [f"{letter}_{{{j}}}" for j in joints]


@app.command()
def baseparams(
    robot: str = typer.Argument(..., help="Shipped robot name or a .toml file."),
    states: int = typer.Option(200, "--states", help="Random states stacked into the regressor."),
    friction: bool = typer.Option(False, "--friction/--no-friction", help="Include FV_j, FS_j."),
    seed: int = typer.Option(0, "--seed", help="Random seed of the states."),
) -> None:
    """Base dynamic parameters of ROBOT: count, names and grouping (seed 000 Table 1.2, seed 002 Table 3.1)."""
    if states < 1:
        fail(f"--states must be >= 1, got {states}")
    r = load_robot(robot)
    from ..dynamics.base_parameters import base_parameters, regressor_rank, stacked_regressor, standard_parameters

    with console.status("stacking the regressor and factorising"):
        base = base_parameters(r, states=states, friction=friction, rng=np.random.default_rng(seed))
        svd_rank = regressor_rank(stacked_regressor(r, states, np.random.default_rng(seed + 1), friction))
    values = base.values(standard_parameters(r, friction=friction))
    table = Table(title=f"{r.name}: {base.rank} base parameters of {len(base.names)} standard")
    for col in ("base parameter", "value", "combination of standard parameters"):
        table.add_column(col)
    for name, value, combo in zip(base.base_names, values, base.combinations(5)):
        table.add_row(name, f"{value:.6g}", combo.split(" = ", 1)[1])
    console.print(table)
    console.print(f"{len(base.zero_indices)} standard parameters have no effect: "
                  + ", ".join(base.names[i] for i in base.zero_indices))
    check = "agrees" if svd_rank == base.rank else "DISAGREES"
    console.print(f"independent count: SVD rank of the regressor over {states} other states = {svd_rank} ({check})")


@app.command()
def identify(
    robot: str = typer.Argument(..., help="Shipped robot name or a .toml file."),
    out: Path = typer.Option(..., "--out", help="Output directory."),
    noise: float = typer.Option(0.01, "--noise", help="Torque noise, fraction of each joint's RMS torque."),
    samples: int = typer.Option(500, "--samples", help="Measurements along one period of the excitation."),
    iterations: int = typer.Option(300, "--iterations", help="Excitation optimiser evaluations per restart."),
    physical: bool = typer.Option(False, "--physical", help="Also a physically consistent estimate."),
    prior_scale: float = typer.Option(1.3, "--prior-scale",
                                      help="Prior of --physical: the description's parameters times this "
                                           "(1.3 emulates a CAD model 30 % off; 1 is the simulation's truth)."),
    seed: int = typer.Option(0, "--seed", help="Random seed."),
    bench: Path = typer.Option(None, "--bench", help="Bench TOML (docs/identification.md): identify from encoder "
                                                     "counts and motor currents, closed loop, with IDIM-IV."),
    data: Path = typer.Option(None, "--data", help="With --bench: a recorded CSV/NPZ instead of a simulated one."),
    excitation: Path = typer.Option(None, "--excitation", help="With --data: the excitation JSON the bench tracked."),
) -> None:
    """Identify ROBOT's base parameters from simulated noisy torques and validate on a fresh trajectory."""
    if not noise >= 0:  # written so that NaN fails too
        fail(f"--noise must be >= 0, got {noise}")
    if not prior_scale > 0:
        fail(f"--prior-scale must be > 0, got {prior_scale}")
    if samples < 10:
        fail(f"--samples must be >= 10, got {samples}")
    if iterations < 1:  # 0 evaluations left the condition number infinite
        fail(f"--iterations must be >= 1, got {iterations}")
    r = load_robot(robot)
    if bench is not None:
        from .identify_bench import identify_on_bench

        return identify_on_bench(r, bench, data, excitation, out, seed, iterations, physical, prior_scale)
    if data is not None or excitation is not None:
        fail("--data and --excitation need --bench FILE.toml")
    from ..dynamics.base_parameters import base_parameters, standard_parameters
    from ..dynamics.identification import (
        identify_simulated, physically_consistent_estimate, plot_validation, predict, relative_rms_error,
    )

    friction = r.has_friction
    if physical and friction:
        fail("--physical: the physically consistent estimate does not handle friction, and this robot has some")
    rng = np.random.default_rng(seed)
    with progress_bar() as progress:
        task = progress.add_task("identification", total=5 + physical)
        base = base_parameters(r, rng=rng, friction=friction)
        run = identify_simulated(r, base, noise, samples, rng, iterations=iterations,
                                 step=lambda name: progress.update(task, advance=1, description=name))
        progress.update(task, advance=1)
        estimate = run.estimate
        physical_values = None
        if physical:
            progress.update(task, description="physically consistent estimate")
            prior = prior_scale * standard_parameters(r, friction=False)
            physical_values = base.values(physically_consistent_estimate(base, estimate, prior))
            progress.update(task, advance=1)
    truth = base.values(standard_parameters(r, friction=friction))
    lo, hi = estimate.interval(0.95)
    inside = (truth >= lo) & (truth <= hi)
    summary = {
        "robot": r.name, "noise": noise, "samples": samples, "base_parameters": base.rank,
        **({"physical_prior_scale": prior_scale} if physical else {}),
        "condition_number": run.condition, "inside_95_percent": float(inside.mean()),
        "validation_relative_rms_vs_measured": run.validation_error,
        "validation_relative_rms_vs_noise_free": relative_rms_error(run.predicted, run.true),
    }
    if physical:
        summary["physical_validation_relative_rms_vs_noise_free"] = relative_rms_error(
            predict(r, base, physical_values, run.q, run.qd, run.qdd), run.true)
    rows = ["name,true,estimate,std,ci_low,ci_high,inside" + (",physical" if physical else "")]
    for k, name in enumerate(base.base_names):
        row = f"{name},{truth[k]:.10g},{estimate.values[k]:.10g},{estimate.std[k]:.4g},{lo[k]:.10g},{hi[k]:.10g},{int(inside[k])}"
        rows.append(row + (f",{physical_values[k]:.10g}" if physical else ""))
    with output_errors("--out", out):
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "estimate.csv", "\n".join(rows) + "\n")
        # Strict JSON: a non-finite number (which json writes as Infinity/NaN) is written null.
        finite = {k: (v if not isinstance(v, float) or np.isfinite(v) else None) for k, v in summary.items()}
        atomic_write_text(out / "summary.json", json.dumps(finite, indent=2, allow_nan=False) + "\n")
        plot_validation(out / "validation.png", r, run.t, run.measured, run.predicted)
    table = Table(title=f"identification of {r.name}")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key, value in summary.items():
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    console.print(table)
    console.print(f"wrote {out / 'estimate.csv'}, {out / 'summary.json'}, {out / 'validation.png'}")
