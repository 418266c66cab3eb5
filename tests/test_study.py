"""Studies on Dask (issue #15): validation, faults, resumption, determinism, an external cluster, Sobol indices.

References: the Ishigami function's closed-form Sobol indices (Ishigami & Homma 1990; Saltelli et al.
2008, *Global Sensitivity Analysis*, §4.4: S1 = 0.3139, 0.4424, 0 for a = 7, b = 0.1); for the fault
tests, an uninterrupted run of the same study and the design's point ids (every id exactly once).
The studies are tiny and use the fast ``ishigami`` task, so what is timed is Dask's own machinery.
"""

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from limbsim.study.description import StudyFileError, parse_study
from limbsim.study.runner import TIMING_COLUMNS, read_results, run_study
from limbsim.study.summarize import first_order_index, summarize_study

LIMBSIM = [sys.executable, "-m", "limbsim"]


def _study(tmp_path: Path, body: str, name: str = "s") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(f'[study]\nname = "{name}"\ntask = "ishigami"\n' + body)
    return path


FAULT_STUDY = """batch = 1
seed = 4
[design]
kind = "random"
samples = 12
[fixed]
delay = 0.1
noise = 0.5
[parameters]
x1 = {low = -3.0, high = 3.0}
x2 = {low = -3.0, high = 3.0}
x3 = {values = [0.0, 1.0]}
"""


def _table(folder) -> dict:
    t = read_results(folder)
    return {c: t.column(c).to_pylist() for c in t.column_names if c not in TIMING_COLUMNS}


@pytest.fixture(scope="module")
def cluster():
    """One LocalCluster of two single-threaded worker processes for the in-process runs."""
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=40) as c:
        yield c


@pytest.fixture(scope="module")
def reference_run(cluster, tmp_path_factory):
    """FAULT_STUDY run without interruption: the table the faulty runs must reproduce."""
    folder = tmp_path_factory.mktemp("reference")
    study = parse_study(_study(folder, FAULT_STUDY).read_text())
    fast = parse_study(_study(folder, FAULT_STUDY.replace("delay = 0.1", "delay = 0.0")).read_text())
    report = run_study(fast, folder / "out", scheduler=cluster.scheduler_address)
    assert report.complete and report.computed == 24
    return study, _table(folder / "out")


def test_validation_names_the_field(tmp_path):
    cases = {
        '[design]\nkind = "sobol"\nsamples = 10\n[parameters]\nx1 = {low = 0, high = 1}\n'
        '[fixed]\nx2 = 0.0\nx3 = 0.0': "[design] samples: a Sobol' sequence needs a power of 2",
        '[parameters]\nx1 = {values = [0.0]}\nx2 = {values = ["../etc"]}\nx3 = {values = [0.0]}':
            "[parameters] 'x2' values",
        '[fixed]\nx1 = 0.0\nx2 = 0.0\nx3 = 0.0\nrobot = "hand9"': "[fixed] 'robot': not an input of task 'ishigami'",
        '[parameters]\nx1 = {low = 0, high = 20, count = 3}\nx2 = {values = [0.0]}\nx3 = {values = [0.0]}':
            "[parameters] 'x1' high: must be within [-10, 10]",
        '[design]\nkind = "grid"\n[parameters]\nx1 = {low = 0, high = 1, count = 1001}\n'
        'x2 = {low = 0, high = 1, count = 1001}\nx3 = {low = 0, high = 1, count = 2}': "[design]: 2004002 points",
        'batch = 0\n[fixed]\nx1 = 0.0\nx2 = 0.0\nx3 = 0.0': "[study] batch: must be an integer",
    }
    for body, message in cases.items():
        with pytest.raises(StudyFileError) as err:
            parse_study(_study(tmp_path, body).read_text(), "s.toml")
        assert message in str(err.value), str(err.value)
    with pytest.raises(StudyFileError, match=r"\[study\] task: must be one of"):
        parse_study('[study]\nname = "s"\ntask = "os.system"')


def test_a_task_that_raises_is_recorded_and_the_study_goes_on(cluster, tmp_path):
    study = parse_study(_study(tmp_path, '[fixed]\nx2 = 0.0\nx3 = 0.0\n[parameters]\n'
                                         'x1 = {values = [0.0, 5.0, 1.0]}').read_text())
    report = run_study(study, tmp_path / "out", scheduler=cluster.scheduler_address)
    t = _table(tmp_path / "out")
    assert report.complete and t["status"] == ["ok", "error", "ok"] and report.failed == 1
    assert t["error"][1] == "ValueError: x1 = 5.0 is outside the Ishigami domain [-π, π]"
    assert t["y"][0] == 0.0 and t["y"][1] is None and abs(t["y"][2] - np.sin(1.0)) < 1e-15


def test_killed_worker_every_point_finishes_once(cluster, reference_run, tmp_path):
    study, reference = reference_run
    from dask.distributed import Client

    with Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(done, failed, total, rate):
        if done >= 4 and not killed:
            os.kill(pids[0], signal.SIGKILL)   # the nanny restarts it; its running task goes elsewhere
            killed.append(pids[0])

    report = run_study(study, tmp_path / "out", scheduler=cluster.scheduler_address, on_progress=kill_one)
    assert killed and report.complete and not report.lost
    t = _table(tmp_path / "out")
    assert t["point"] == list(range(24)) and set(t["status"]) == {"ok"}
    assert t == reference


def test_sigint_then_rerun_completes_only_the_missing_points(cluster, reference_run, tmp_path):
    _, reference = reference_run
    # Slower points than the other tests: a window of 7 s in which to interrupt, even on a loaded machine.
    path = _study(tmp_path, FAULT_STUDY.replace("delay = 0.1", "delay = 0.3"))
    study = parse_study(path.read_text())
    out = tmp_path / "out"
    proc = subprocess.Popen([*LIMBSIM, "study", str(path), "--out", str(out), "--workers", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=os.environ | {"COLUMNS": "200"})
    try:
        deadline = time.monotonic() + 120
        while len(list((out / "results").glob("batch-*.parquet"))) < 3 and time.monotonic() < deadline:
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        output = proc.communicate(timeout=60)[0]
    finally:
        proc.kill()
    assert proc.returncode == 130, output
    assert "run the same command to resume" in output
    saved = {p.name: p.stat().st_mtime_ns for p in (out / "results").glob("batch-*.parquet")}
    assert 3 <= len(saved) < 24, output
    report = run_study(study, out, scheduler=cluster.scheduler_address)
    assert report.existing == len(saved) and report.computed == 24 - len(saved)
    assert all((out / "results" / name).stat().st_mtime_ns == t for name, t in saved.items())
    assert _table(out) == reference    # also the determinism check: another run, identical table


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_separately_started_cluster_runs_a_study_through_scheduler(reference_run, tmp_path):
    from typer.testing import CliRunner

    from limbsim.cli.main import app

    study, reference = reference_run
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    procs = [subprocess.Popen([*dask, "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                                           "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from dask.distributed import Client

        with Client(address, timeout="60s") as client:   # both workers in before the study, so both take part
            client.wait_for_workers(2, timeout=120)
        path = _study(tmp_path, FAULT_STUDY.replace("delay = 0.1", "delay = 0.05"))
        result = CliRunner().invoke(app, ["study", str(path), "--out", str(tmp_path / "out"), "--scheduler", address])
        assert result.exit_code == 0, result.output
        assert "24 points computed" in result.output
        t = read_results(tmp_path / "out")
        assert len(set(t.column("worker").to_pylist())) == 2    # both external workers took part
        assert _table(tmp_path / "out") == reference
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


ISHIGAMI_S1 = {"x1": 0.3139, "x2": 0.4424, "x3": 0.0}


def test_sobol_indices_of_the_ishigami_function(cluster, tmp_path):
    """SALib on a Saltelli design, and the ANOVA estimator on a random sample, against the closed form."""
    ranges = "x1 = {low = -3.14159265, high = 3.14159265}\nx2 = {low = -3.14159265, high = 3.14159265}\n" \
             "x3 = {low = -3.14159265, high = 3.14159265}\n"
    study = parse_study(_study(tmp_path, f'batch = 1024\n[design]\nkind = "saltelli"\nsamples = 1024\n'
                                         f'[parameters]\n{ranges}').read_text())
    run_study(study, tmp_path / "out", scheduler=cluster.scheduler_address)
    summarize_study(tmp_path / "out")
    rows = (tmp_path / "out" / "summary" / "sensitivity.csv").read_text().splitlines()[1:]
    salib = {r.split(",")[1]: float(r.split(",")[2]) for r in rows}
    x = np.random.default_rng(0).uniform(-np.pi, np.pi, (3, 20000))
    y = np.sin(x[0]) + 7 * np.sin(x[1]) ** 2 + 0.1 * x[2] ** 4 * np.sin(x[0])
    for k, name in enumerate(ISHIGAMI_S1):
        assert abs(salib[name] - ISHIGAMI_S1[name]) < 0.05, (name, salib)
        assert abs(first_order_index(x[k], y) - ISHIGAMI_S1[name]) < 0.02, name
    for figure in ("distributions.png", "heatmap.png", "sensitivity.png"):
        assert (tmp_path / "out" / "summary" / figure).stat().st_size > 1000


def test_the_documented_example_is_a_valid_study():
    """docs/studies.md's example file parses and its design has the points the table there says."""
    from limbsim.study.design import design_points

    text = (Path(__file__).parents[1] / "docs" / "studies.md").read_text()
    block = text.split("```toml\n")[1].split("```")[0]
    study = parse_study(block, "docs/studies.md")
    points = design_points(study)
    assert len(points) == 64 * 3 and all(abs(p["x2"]) <= 3.0 for p in points)


def test_a_diverged_simulation_is_a_result_not_a_crash():
    """hand9's computed torque sampled at 100 Hz (its Table 2.2 gains need ≥ 1 kHz) blows up: status diverged."""
    from limbsim.study.tasks import TASKS, evaluate

    point = {i.name: i.default for i in TASKS["track"].inputs} | {"robot": "hand9", "rate": 100.0,
                                                                   "move_time": 0.1, "hold_time": 0.1}
    (row,) = evaluate("track", [point], [0])
    assert row["status"] == "diverged" and "diverged at t =" in row["error"] and row["max_error"] == np.inf


def test_the_shipped_studies_are_valid():
    from limbsim.study.description import read_study
    from limbsim.study.design import design_points

    folder = Path(__file__).parents[1] / "studies"
    counts = {read_study(p).name: len(design_points(read_study(p))) for p in folder.glob("*.toml")}
    assert counts == {"arm15_population_sizing": 1024, "hand9_grip_robustness": 18, "cdmit_hinf_monte_carlo": 10000}


def test_replicates_repeat_a_point_with_other_seeds():
    from limbsim.study.design import design_points, point_seed
    from limbsim.study.tasks import evaluate

    study = parse_study('[study]\nname = "r"\ntask = "ishigami"\n[fixed]\nx1 = 1.0\nx2 = 1.0\nx3 = 1.0\n'
                        'noise = 1.0\n[parameters]\nreplicate = {values = [0, 1, 2]}')
    points = [study.inputs(p) for p in design_points(study)]
    ys = [row["y"] for row in evaluate("ishigami", points, [point_seed(0, i) for i in range(3)])]
    assert len(set(ys)) == 3 and ys == [row["y"] for row in evaluate("ishigami", points, [point_seed(0, i)
                                                                                          for i in range(3)])]
