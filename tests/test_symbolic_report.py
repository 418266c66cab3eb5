"""The "symbolic" report section: regenerated eqs against the thesis and its errata."""

from pathlib import Path

import numpy as np

from limbsim.reproduce import SECTIONS
from limbsim.reproduce.report import ReportContext, run_section


def test_symbolic_section_reproduces_eqs_1_24_1_26_and_finds_errata(tmp_path):
    section = run_section(SECTIONS["symbolic"], ReportContext(out_dir=tmp_path, quick=True))
    assert not section.error
    rows = {c.quantity: c for c in section.comparisons}
    for tip in ("middle_tip", "index_tip"):
        for axis in "xyz":
            assert rows[f"hand9 {tip} P_{axis}"].agrees is True
    # SPEC errata 1-2: eq 1.28 prints sin(q10 - q11) in P_x and P_z = P_x; P_y is right.
    assert rows["hand9 thumb_tip P_x"].agrees is False
    assert rows["hand9 thumb_tip P_z"].agrees is False
    assert rows["hand9 thumb_tip P_y"].agrees is True
    counts = [c for c in section.comparisons if "number of base parameters" in c.quantity]
    assert counts and all(c.agrees is not None for c in counts)
    # Every difference in this section is a thesis erratum that docs/errata.md shows, and says which.
    errata = (Path(__file__).parents[1] / "docs" / "errata.md").read_text()
    for c in section.comparisons:
        if c.agrees is False:
            heading, _, item = c.erratum.partition(", item ")
            assert f"## {heading}" in errata and item.isdigit(), (c.quantity, c.erratum)
    for name, _ in section.figures:
        assert (tmp_path / name).stat().st_size > 0


def test_transcription_renumbering():
    from limbsim.reproduce.symbolic import _thesis
    import sympy as sp

    expr = _thesis("XXR5 + MY5*D5*S(5,6)", 1)
    assert expr == sp.Symbol("XXR6") + sp.Symbol("MY6") * sp.Symbol("D6") * sp.sin(sp.Symbol("q6") + sp.Symbol("q7"))
    assert np.isclose(float(_thesis("r", 0)), np.sqrt(2) / 2)
