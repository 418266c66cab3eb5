"""The "Geometric models" report section and the report writer."""

from limbsim.reproduce import write_report
from limbsim.reproduce.report import Comparison, Section, render_markdown


def test_geometric_section_compares_and_draws(tmp_path):
    report, (section,) = write_report(tmp_path, {"geometric": "limbsim.reproduce.geometric:run"},
                                      progress=lambda m: None, quick=True)
    assert not section.error, section.error
    by_quantity = {c.quantity: c for c in section.comparisons}
    closed_forms = [c for q, c in by_quantity.items() if "max abs(model − thesis)" in q]
    assert len(closed_forms) == 3 and all(c.agrees for c in closed_forms)
    printed = [c for q, c in by_quantity.items() if "as printed" in q]
    assert printed and printed[0].agrees is False  # erratum 2 is reported, not hidden
    for name, _ in section.figures:
        assert (tmp_path / name).stat().st_size > 10_000
    text = report.read_text()
    assert "## Geometric models" in text and "geometric_arm15_hand.png" in text
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")], "no temporary files left behind"


def test_failing_section_is_reported_not_fatal(tmp_path):
    report, sections = write_report(tmp_path, {"broken": "limbsim.reproduce.no_such_module:run"},
                                    progress=lambda m: None)
    assert sections[0].error and "failed to run" in report.read_text()


def test_pipes_in_cells_do_not_break_the_table():
    md = render_markdown([Section("s", comparisons=[Comparison("max |e|", "1", "2", True)])])
    row = next(line for line in md.splitlines() if line.startswith("| max"))
    assert row.count(" | ") == 4
