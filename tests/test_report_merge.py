"""The report writer: ``--only`` merges into an existing report, counts add up, errata are told apart."""

import json
import textwrap

import pytest
from typer.testing import CliRunner

from limbsim.cli.main import app
from limbsim.reproduce.report import SECTIONS_FILE, Comparison, Section, Tally, render_markdown, write_report

SECTION_MODULE = '''
from limbsim.reproduce.report import Comparison, Section

def _figure(ctx, name):
    (ctx.out_dir / name).write_bytes(b"png")
    return (name, name)

def first(ctx):
    return Section("First", comparisons=[Comparison("a", "1", "1", True), Comparison("b", "1", "2", False)],
                   figures=[_figure(ctx, "first_a.png"), _figure(ctx, "first_b.png")])

def first_again(ctx):
    return Section("First, again", comparisons=[Comparison("a", "1", "1", True)], figures=[_figure(ctx, "first_a.png")])

def second(ctx):
    return Section("Second", comparisons=[Comparison("c", "1", "3", False, erratum="Symbolic models, item 2"),
                                          Comparison("d", "—", "4")], figures=[_figure(ctx, "second.png")])
'''


@pytest.fixture
def sections(tmp_path, monkeypatch):
    (tmp_path / "fake_sections_for_merge.py").write_text(textwrap.dedent(SECTION_MODULE))
    monkeypatch.syspath_prepend(str(tmp_path))
    return {name: f"fake_sections_for_merge:{name}" for name in ("first", "first_again", "second")}


def quiet(message):
    pass


def test_only_replaces_its_section_and_keeps_the_others(tmp_path, sections):
    out = tmp_path / "report"
    write_report(out, {"first": sections["first"], "second": sections["second"]}, progress=quiet)
    # A later run of one section under the same key: the other section and its figure stay in the report.
    _, run = write_report(out, {"first": sections["first_again"]}, progress=quiet, merge=True,
                          order=["first", "second"])
    assert [s.title for s in run] == ["First, again"]
    text = (out / "report.md").read_text()
    assert "## First, again" in text and "## Second" in text and "## First\n" not in text
    assert text.index("## First, again") < text.index("## Second")
    assert (out / "second.png").exists() and "second.png" in text
    assert not (out / "first_b.png").exists(), "the figure the new run no longer draws is removed"
    assert [k for k in json.loads((out / SECTIONS_FILE).read_text())["sections"]] == ["first", "second"]


def test_without_merge_the_report_holds_this_run_only(tmp_path, sections):
    write_report(tmp_path, {"second": sections["second"]}, progress=quiet)
    write_report(tmp_path, {"first": sections["first"]}, progress=quiet)
    assert "## Second" not in (tmp_path / "report.md").read_text()


def test_a_tampered_sections_file_deletes_nothing_outside_the_report(tmp_path, sections):
    out = tmp_path / "report"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    tampered = {"sections": {"first": {"title": "x", "text": "", "comparisons": [], "error": "", "seconds": 0,
                                       "figures": [["../victim.txt", "c"], ["/etc/hostname", "c"]]}}}
    (out / SECTIONS_FILE).write_text(json.dumps(tampered))
    write_report(out, {"first": sections["first_again"]}, progress=quiet, merge=True)
    assert victim.read_text() == "keep me"
    (out / SECTIONS_FILE).write_text("{not json")
    _, run = write_report(out, {"second": sections["second"]}, progress=quiet, merge=True)
    assert "## Second" in (out / "report.md").read_text()


def test_summary_counts_add_up_and_tell_errata_from_differences():
    rows = [Comparison("a", "1", "1", True), Comparison("b", "1", "2", False),
            Comparison("c", "1", "3", False, erratum="Symbolic models, item 2"), Comparison("d", "—", "4"),
            Comparison("e", "1", "1", True, erratum="read only when the row differs")]
    md = render_markdown([Section("S", comparisons=rows)])
    summary = next(line for line in md.splitlines() if line.startswith("| S |"))
    assert summary.split(" | ")[1:6] == ["5", "2", "1", "1", "1"]
    assert "| c | 1 | 3 | ✘ thesis erratum | (docs/errata.md, Symbolic models, item 2) |" in md
    assert "| b | 1 | 2 | ✘ limbsim differs |" in md and "| d | — | 4 | — shown |" in md
    t = Tally.of(rows)
    assert t.total == len(rows) and (t + t).total == 2 * len(rows)


def test_numpy_verdicts_are_counted_and_written(tmp_path, sections, monkeypatch):
    """A section's `agrees` is often np.bool_ (``slip < 2e-3``): it must count and must not break report.json."""
    import numpy as np

    row = Comparison("slip", "—", "1.0", np.float64(1.0) < 2.0)
    assert row.agrees is True and Tally.of([row]).agree == 1
    (tmp_path / "numpy_section_for_report.py").write_text(
        "import numpy as np\nfrom limbsim.reproduce.report import Comparison, Section\n"
        "def run(ctx):\n    return Section('N', comparisons=[Comparison('x', '1', np.float64(2.0), np.float64(2.0) > 1)])\n")
    write_report(tmp_path / "out", {"n": "numpy_section_for_report:run"}, progress=quiet)
    assert json.loads((tmp_path / "out" / SECTIONS_FILE).read_text())["sections"]["n"]["comparisons"][0]["agrees"] is True


def test_long_cells_are_folded_and_escaped():
    formula = "<b>" + "x + " * 120
    md = render_markdown([Section("S", comparisons=[Comparison("f", formula, "y", False)])])
    row = next(line for line in md.splitlines() if line.startswith("| f |"))
    assert "<details><summary>" in row and "<b>" not in row and "&lt;b&gt;" in row
    long_name = "C loop of a design with a long name: r = 2.15 cm, friction ×1.5 " * 4
    md = render_markdown([Section("S", comparisons=[Comparison(long_name, "1", "2", True)])])
    assert f"| {long_name} |" in md   # the quantity names the row: never folded


def test_cli_only_merges_into_the_existing_report(tmp_path, sections):
    out = tmp_path / "report"
    write_report(out, {"zz_user_section": sections["second"]}, progress=quiet)
    result = CliRunner().invoke(app, ["reproduce", "--only", "geometric", "--quick", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "thesis erratum" in result.output
    text = (out / "report.md").read_text()
    assert "## Geometric models" in text and "## Second" in text and (out / "second.png").exists()
