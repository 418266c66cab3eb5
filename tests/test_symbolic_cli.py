"""`limbsim symbolic`, `limbsim baseparams`, `limbsim identify` from the command line."""

import json
import shutil

import numpy as np
import pytest
from typer.testing import CliRunner

import limbsim
from limbsim.cli.main import app
from limbsim.dynamics.base_parameters import standard_parameters

runner = CliRunner()


def test_symbolic_latex_prints_the_middle_finger_tip():
    res = runner.invoke(app, ["symbolic", "hand9", "--what", "fk", "--format", "latex"])
    assert res.exit_code == 0, res.output
    assert "D_{2} S_{1}" in res.output and "S_{123}" in res.output


def test_symbolic_python_file_runs_and_agrees(tmp_path):
    out = tmp_path / "gravity.py"
    res = runner.invoke(app, ["symbolic", "hand9", "--what", "gravity", "--format", "python", "--out", str(out)])
    assert res.exit_code == 0, res.output
    namespace = {}
    exec(out.read_text(), namespace)
    hand = limbsim.load("hand9")
    q = hand.random_configuration(np.random.default_rng(3))
    got = namespace["hand9_gravity"](q, standard_parameters(hand), hand.description.gravity)
    assert np.allclose(got, hand.gravity(q), rtol=1e-10, atol=1e-14)


@pytest.mark.skipif(shutil.which("cc") is None, reason="no system C compiler")
def test_symbolic_c_file_compiles(tmp_path):
    out = tmp_path / "id.c"
    res = runner.invoke(app, ["symbolic", "hand9", "--what", "dynamics", "--format", "c", "--out", str(out)])
    assert res.exit_code == 0, res.output
    import subprocess
    done = subprocess.run(["cc", "-c", "-Wall", "-o", str(tmp_path / "id.o"), str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("args, word", [
    (["symbolic", "hand9", "--what", "torque"], "--what"),
    (["symbolic", "hand9", "--format", "fortran"], "--format"),
    (["symbolic", "no_such_robot"], "no_such_robot"),
    (["baseparams", "hand9", "--states", "0"], "--states"),
    (["identify", "hand9", "--out", "x", "--noise", "-1"], "--noise"),
    (["identify", "hand9", "--out", "x", "--noise", "nan"], "--noise"),
    (["identify", "hand9", "--out", "x", "--prior-scale", "nan"], "--prior-scale"),
])
def test_bad_arguments_are_named(args, word):
    res = runner.invoke(app, args)
    assert res.exit_code != 0
    assert word in res.output
    assert "Traceback" not in res.output


def test_baseparams_reports_count_and_check():
    res = runner.invoke(app, ["baseparams", "hand9", "--states", "60"])
    assert res.exit_code == 0, res.output
    assert "40 base parameters" in res.output and "(agrees)" in res.output


def test_identify_writes_its_outputs(tmp_path):
    res = runner.invoke(app, ["identify", "hand9", "--out", str(tmp_path), "--samples", "150", "--iterations", "40"])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["validation_relative_rms_vs_measured"] < 0.05
    assert (tmp_path / "validation.png").stat().st_size > 0
    assert len((tmp_path / "estimate.csv").read_text().splitlines()) == summary["base_parameters"] + 1


def test_bad_out_is_a_clean_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "adir").mkdir()
    (tmp_path / "taken").write_text("")
    for args, message in ((["symbolic", "hand9", "--out", "adir"], "--out adir: Is a directory"),
                          (["identify", "hand9", "--out", "taken", "--samples", "150", "--iterations", "40"],
                           "--out taken: ")):
        res = runner.invoke(app, args)
        assert res.exit_code == 2 and message in res.output, (args, res.output)
