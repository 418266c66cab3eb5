"""Report section "Symbolic models": seed 000 eqs 1.24–1.28 and 1.39–1.44 regenerated, base-parameter counts.

The thesis's equations are transcribed below as printed (its numbering of joints,
lengths and parameters), mapped onto the description's frame numbers, and
compared term by term with the closed forms limbsim derives from hand9.toml.
limbsim's inertia matrix and gravity vector are written in its own base
parameters: the standard parameters that the numerical grouping
(:func:`limbsim.dynamics.base_parameters.base_parameters`) makes dependent are set
to zero and the others renamed (ZZ1 -> ZZR1), which is exact because
``W χ = W_b (χ_b + β χ_d)``.
"""

from __future__ import annotations

import re
from collections import Counter

import numpy as np
import sympy as sp

from .. import load
from ..dynamics.base_parameters import base_parameters, khalil_rule_count, standard_parameters
from ..dynamics.identification import identify_simulated, plot_validation
from ..symbolic import SymbolicModel, closed_form, gravity_program, group_trig, mass_matrix_program
from .report import Comparison, ReportContext, Section

# -- transcriptions of seed 000 (as printed; C(1,2) = cos(q1 + q2), S(3) = sin(q3), r = √2/2) -------------

FK = {  # eq: (finger tip, index shift thesis -> description, {coordinate: expression})
    "1.24": ("middle_tip", 0, {"x": "0", "y": "-S(1,2,3)*D4 - S(1,2)*D3 - S(1)*D2",
                               "z": "C(1,2,3)*D4 + C(1,2)*D3 + C(1)*D2"}),
    "1.26": ("index_tip", 0, {"x": "R5", "y": "-S(5,6,7)*D8 - S(5,6)*D7 - S(5)*D6",
                              "z": "C(5,6,7)*D8 + C(5,6)*D7 + C(5)*D6"}),
    "1.28": ("thumb_tip", 1, {
        "x": "r*D12*sin(q10 - q11) + r/2*D12*cos(q11 + q9 + q10) + r/2*D12*cos(-q11 + q9 - q10)"
             " + r*D11*sin(q10) + r/2*D11*cos(q9 - q10) + r/2*D11*cos(q9 + q10) + r*cos(q9)*D10",
        "y": "-D12/2*sin(-q11 + q9 - q10) - D12/2*sin(q11 + q9 + q10) - D11/2*sin(q9 + q10)"
             " - D11/2*sin(q9 - q10) - sin(q9)*D10",
        "z": "r*D12*sin(q10 - q11) + r/2*D12*cos(q11 + q9 + q10) + r/2*D12*cos(-q11 + q9 - q10)"
             " + r*D11*sin(q10) + r/2*D11*cos(q9 - q10) + r/2*D11*cos(q9 + q10) + r*cos(q9)*D10"}),
}

INERTIA = {  # eq: (index shift, {(i, j) thesis joints: expression})
    "1.39": (0, {
        (1, 1): "XXR2 + 2*MY2*D2*S(2) + XXR3 + 2*MY3*D2*C(2)*S(3) + 2*MY3*D3*S(3) + 2*MY3*D2*S(2)*C(3)",
        (2, 2): "XXR2 + XXR3 + 2*MY3*D3*S(3) + IA2",
        (3, 3): "XXR3 + IA3",
        (1, 2): "XXR2 + MY2*D2*S(2) + XXR3 + MY3*D2*C(2)*S(3) + 2*MY3*D3*S(3) + MY3*D2*S(2)*C(3)",
        (1, 3): "XXR3 + MY3*D2*C(2)*S(3) + MY3*D3*S(3) + MY3*D2*S(2)*C(3)",
        (2, 3): "XXR3 + MY3*D3*S(3)"}),
    "1.40": (1, {
        (4, 4): "XXR5 + 2*MY5*D5*S(5) + XXR6 + 2*MY6*D5*C(5)*S(6) + 2*MY6*D6*S(6) + 2*MY6*D5*S(5)*C(6)",
        (5, 5): "XXR5 + XXR6 + 2*MY6*D6*S(6) + IA5",
        (6, 6): "XXR6 + IA6",
        (4, 5): "XXR5 + MY5*D5*S(5) + XXR6 + MY6*D5*C(5)*S(6) + 2*MY6*D6*S(6) + MY6*D5*S(5)*C(6)",
        (4, 6): "XXR6 + MY6*D5*C(5)*S(6) + MY6*D6*S(6) + MY6*D5*S(5)*C(6)",
        (5, 6): "XXR6 + MY6*D6*S(6)"}),
    "1.41": (1, {
        (9, 9): "ZZR10*S(10,11) + 2*MY10*D10*S(10) + 2*MY11*D10*S(10,11) + 2*MY11*D11*C(10)*S(10,11)",
        (10, 10): "XXR10 + XXR11 + 2*MY11*D11*S(11)",
        (11, 11): "XXR11",
        (9, 11): "0", (9, 10): "0",
        (10, 11): "XXR11 + MY11*D11*S(11)"}),
}

GRAVITY = {  # eq: (index shift, {thesis joint: expression}); eq 1.43 prints its last line as "Q3"
    "1.42": (0, {1: "-G3*MY1*C(1) - G3*MY2*C(1,2) - G3*MY3*C(3)*C(1,2) + G3*MY3*S(3)*S(1,2)",
                 2: "-G3*MY2*C(1,2) - G3*MY3*C(3)*C(1,2) + G3*MY3*S(3)*S(1,2)",
                 3: "G3*MY3*S(1,2)*S(3) - G3*MY3*C(1,2)*C(3)"}),
    "1.43": (1, {4: "-G3*MY4*C(4) - G3*MY5*C(4,5) - G3*MY6*C(6)*C(4,5) + G3*MY6*S(6)*S(4,5)",
                 5: "-G3*MY5*C(4,5) - G3*MY6*C(6)*C(4,5) + G3*MY6*S(6)*S(4,5)",
                 6: "G3*MY6*S(4,5)*S(6) - G3*MY6*C(4,5)*C(6)"}),
    "1.44": (1, {9: "-r*G3*MY9*C(9) + r*G3*MY10*S(9)*S(10) + r*G3*MY11*S(9)*S(10)*C(11)"
                    " + r*G3*MY11*S(9)*C(10)*S(11)",
                 10: "r*G3*MY10*S(10) - r*G3*MY10*C(9)*C(10) + r*G3*MY11*S(10)*C(11)"
                     " - r*G3*MY11*C(9)*C(10)*C(11) + r*G3*MY11*C(10)*S(11) + G3*MY11*C(9)*S(10)*S(11)",
                 11: "r*G3*MY11*C(11)*S(11) + r*G3*MY11*C(9)*S(10)*S(11) + r*G3*MY11*S(10)*C(11)"
                     " - r*G3*MY11*C(9)*C(10)*C(11)"}),
}

# Seed 000 Table 1.2: the 10 base parameters of each finger (30 in all).
TABLE_1_2 = {"middle": 10, "index": 10, "thumb": 10}

# Seed 002 Table 3.1 as printed: per row, the entries that are not 0 (XX XY XZ YY YZ ZZ MX MY MZ M Ia).
TABLE_3_1 = """
1 0 0 0 0 0 ZZ1R MX1R MY1R 0 0 0
2 XX2R XY2R XZ2R 0 YZ2R ZZ2R MX2R MY2R 0 0 IA2
3 XX3R XY3 XZ3 0 YZ3R ZZ3R MX3 MY3R 0 0 IA3
4 XX4R XY4 XZ4 0 YZ4R ZZ4R MX4 MY4R 0 0 IA4
5 XX5R XY5R XZ5R 0 YZ5R ZZ5R MX5R MY5R 0 0 IA5
6 XX6R XY6R XZ6R 0 YZ6R ZZ6R MX6R MY6R 0 0 IA6
7 XX7R XY7 XZ7R 0 YZ7 ZZ7R MX7R MY7 0 0 IA7
8 XX8R XY8 XZ8R 0 YZ8 ZZ8R MX8R MY8 0 0 IA8
9 XX9R XY9 XZ9R 0 YZ9 ZZ9R MX9R MY9 0 0 IA9
10 XX10R XY10 XZ10 0 YZ10 ZZ10 MX10 MY10 0 0 0
11 XX11R XY11 XZ11R 0 YZ11 ZZ11R MX11R MY11 0 0 IA11
12 XX12R XY12 XZ12R 0 YZ12 ZZ12R MX12R MY12 0 0 IA12
13 XX13R XY13 XZ13R 0 YZ13 ZZ13R MX13R MY13 0 0 IA13
14 XX14R XY14 XZ14 0 YZ14 ZZ14 MX14 MY14 0 0 IA14
15 XX15R XY15R XZ15R 0 YZ15R ZZ15R MX15R MY15R 0 0 0
16 XX16R XY16 XZ16R 0 YZ16 ZZ16R MX16R MY16 0 0 IA16
17 XX17R XY17 XZ17R 0 YZ17 ZZ17R MX17R MY17 0 0 IA17
18 XX18R XY18 XZ18 0 YZ18 ZZ18 MX18 MY18 0 0 IA18
"""

_LOCALS = {"r": sp.sqrt(2) / 2}


def _thesis(text: str, shift: int) -> sp.Expr:
    """Parse a transcription and renumber its indexed symbols by `shift` (thesis -> description frames)."""
    def trig(fn):
        return lambda *idx: fn(sum(sp.Symbol(f"q{i}") for i in idx))

    expr = sp.sympify(text, locals={**_LOCALS, "C": trig(sp.cos), "S": trig(sp.sin)})
    mapping = {}
    for s in expr.free_symbols:
        m = re.fullmatch(r"([A-Za-z]+?)(R?)(\d+)", s.name)
        if m and m.group(1) != "G":
            mapping[s] = sp.Symbol(f"{m.group(1)}{m.group(2)}{int(m.group(3)) + shift}")
    return group_trig(expr.xreplace(mapping))


def _in_base_parameters(expr: sp.Expr, base) -> sp.Expr:
    """Standard-parameter expression rewritten in base parameters (dependent ones zeroed, base ones renamed)."""
    rename = {sp.Symbol(base.names[i]): sp.Symbol(name) for i, name in zip(base.base_indices, base.base_names)}
    zero = {sp.Symbol(base.names[i]): 0 for i in list(base.dependent_indices) + list(base.zero_indices)}
    return group_trig(expr.xreplace(zero).xreplace(rename))


def _frame_numbers(base) -> list[int]:
    """Frame number of each base parameter (the digits its name ends with)."""
    return [int(re.search(r"\d+$", name).group()) for name in base.base_names]


def _terms(expr: sp.Expr) -> set:
    return set(sp.Add.make_args(expr)) - {sp.Integer(0)}


#: docs/errata.md entries that show the printed closed forms wrong, by equation and coordinate.
ERRATA = {("1.28", "x"): "hand9 (seed 000), item 2", ("1.28", "z"): "hand9 (seed 000), item 1",
          "dynamics": "Symbolic models (seed 000), item 2", "hand9 count": "Symbolic models (seed 000), item 3",
          "arm15 count": "Symbolic models (seed 000), item 4"}


def _term_comparison(quantity: str, source: str, ours: sp.Expr, thesis: sp.Expr, erratum: str = "") -> Comparison:
    """A row saying which terms the thesis and limbsim share, and which only one of them has.

    `erratum` names the docs/errata.md entry that explains a difference (read only if they differ).
    """
    agrees = group_trig(ours - thesis) == 0
    mine, theirs = _terms(ours), _terms(thesis)
    common = mine & theirs
    show = lambda terms: ", ".join(sorted(map(str, terms))[:4]) + (" …" if len(terms) > 4 else "")  # noqa: E731
    note = ""
    if not agrees:
        note = (f"{len(common)} terms in common; only in the thesis: {show(theirs - mine) or '—'}; "
                f"only in limbsim: {show(mine - theirs) or '—'}")
    return Comparison(quantity, f"{source}: {sp.sstr(thesis)}"[:160], sp.sstr(ours)[:160], agrees, note, erratum)


def run(ctx: ReportContext) -> Section:
    """Regenerate seed 000's closed forms and compare them; count base parameters of hand9 and arm15."""
    hand = load("hand9")
    states = 60 if ctx.quick else 200
    model = SymbolicModel(hand.description, geometry="symbolic")
    trig = model.trig_values()
    comparisons = []

    ctx.progress("symbolic: fingertip positions (eqs 1.24-1.28)")
    leaves = model.leaf_frames()
    tips = closed_form(model.fk_program(leaves), trig)
    # Eq 1.28 is written from the thumb's own base: remove the thumb_base offset (B9, D9).
    offsets = {s: 0 for s in model.lengths if s.name in ("B9", "D9")}
    for eq, (tip, shift, coords) in FK.items():
        k = leaves.index(tip)
        for c, axis in enumerate("xyz"):
            ours = group_trig(tips[12 * k + 4 * c + 3].xreplace(offsets))
            comparisons.append(_term_comparison(f"hand9 {tip} P_{axis}", f"eq {eq}", ours,
                                                _thesis(coords[axis], shift), ERRATA.get((eq, axis), "")))

    ctx.progress("symbolic: inertia matrix and gravity (eqs 1.39-1.44)")
    base = base_parameters(hand, states=states)
    A = closed_form(mass_matrix_program(model), trig)
    Q = closed_form(gravity_program(model), trig)
    no_lateral_gravity = {model.gravity[0]: 0, model.gravity[1]: 0}  # the thesis's G3 only
    joints = model.joint_numbers
    n = len(joints)
    for eq, (shift, entries) in INERTIA.items():
        for (i, j), text in entries.items():
            a, b = joints.index(i + shift), joints.index(j + shift)
            ours = _in_base_parameters(A[a * n + b], base)
            comparisons.append(_term_comparison(f"hand9 A({i + shift},{j + shift})", f"eq {eq} A{i}{j}",
                                                ours, _thesis(text, shift), ERRATA["dynamics"]))
    for eq, (shift, entries) in GRAVITY.items():
        for i, text in entries.items():
            ours = _in_base_parameters(Q[joints.index(i + shift)].xreplace(no_lateral_gravity), base)
            comparisons.append(_term_comparison(f"hand9 Q({i + shift})", f"eq {eq} Q{i}", ours,
                                                _thesis(text, shift), ERRATA["dynamics"]))

    ctx.progress("symbolic: base-parameter counts")
    per_finger = Counter(hand.description.frames[j - 1].name.split("_")[0] for j in _frame_numbers(base))
    for finger, count in TABLE_1_2.items():
        comparisons.append(Comparison(f"hand9 {finger} finger: number of base parameters", f"Table 1.2: {count}",
                                      str(per_finger.get(finger, 0)), per_finger.get(finger, 0) == count,
                                      erratum=ERRATA["hand9 count"]))
    comparisons.append(Comparison("hand9: number of base parameters (11 standard per joint, 99 in all)",
                                  "§1.5.3 / Table 1.2: 30", f"{base.rank} (Khalil's rules: {khalil_rule_count(hand)})",
                                  base.rank == 30, "see the explanation below", ERRATA["hand9 count"]))

    arm_text = ""
    try:
        arm = load("arm15")
    except FileNotFoundError:
        arm = None
    if arm is not None:
        arm_base = base_parameters(arm, states=states)
        rows = [line.split() for line in TABLE_3_1.strip().splitlines()]
        thesis_rows = {int(r[0]): sum(v != "0" for v in r[1:]) for r in rows}
        ours_rows = Counter(_frame_numbers(arm_base))
        thesis_total = sum(thesis_rows.values())
        comparisons.append(Comparison("arm15: number of base parameters", f"Table 3.1: {thesis_total} entries",
                                      f"{arm_base.rank} (Khalil's rules: {khalil_rule_count(arm)})",
                                      arm_base.rank == thesis_total, "row by row below", ERRATA["arm15 count"]))
        # The description inserts a fixed frame thumb_base (15), so thesis rows 15-18 are frames 16-19.
        frame_of_row = {j: j if j <= 14 else j + 1 for j in thesis_rows}
        lines = ["| Table 3.1 row | arm15 frame | thesis entries | limbsim base parameters |", "|---|---|---|---|"]
        for j, count in thesis_rows.items():
            f = frame_of_row[j]
            lines.append(f"| {j} | {f} {arm.description.frames[f - 1].name} | {count} | {ours_rows.get(f, 0)} |")
        arm_text = "\n".join(lines)

    ctx.progress("symbolic: identification of hand9 with 1 % torque noise")
    id_rows, figure = _identification(hand, base, ctx)
    comparisons += id_rows

    text = (
        "Closed forms are derived from `hand9.toml` with symbolic lengths (D2 … named after their rows) and "
        "compared term by term with the thesis's equations as printed, after renumbering the thesis's joints "
        "(index dynamics 4–6 and thumb 9–11 are frames 5–7 and 10–12 of the description). Agreement means the "
        "difference groups to zero exactly. Eqs 1.24 and 1.26 are reproduced exactly; eq 1.28's P_y too, while "
        "P_x differs only in the sign inside sin(q10 − q11) (erratum 2) and P_z, printed equal to P_x, differs "
        "in two signs (erratum 1). In eqs 1.39–1.44 every MY_j term of the thesis is limbsim's with the opposite "
        "sign, the MX_j terms are missing (Table 1.2 sets MX_j = 0) and XXR_j stands where the flexion axes "
        "make ZZR_j act; the thumb's A has products of inertia coupling CMC and MCP that eq 1.41 sets to 0.\n\n"
        "**Why 40 and not 30 for hand9.** The thesis counts 10 per finger. For a planar finger (middle, index) "
        "Khalil's rules and the regressor's rank both give 11: ZZR1, MXR1, MY1, ZZR2, MXR2, MY2, IA2, ZZ3, MX3, "
        "MY3, IA3. Table 1.2 lists XXR2, XXR3 where the planar finger has ZZ terms (the flexion axes are z in "
        "Khalil–Kleinfinger frames, so XX cannot act), and sets every MX_j to zero although MXR_j = MX_j + "
        "D_{j+1}·(masses beyond) is non-zero for any finger with mass. The thumb is not planar (CMC ⟂ MCP): its "
        "MCP and IP links keep XX, XY, XZ, YZ (7 and 8 parameters: IA of the MCP is grouped into ZZR because its "
        "axis is perpendicular to the fixed CMC axis), 18 in all, where the table repeats the planar pattern. "
        "Dropping friction (as the thesis does) removes FV, FS, which are not counted here either; dropping "
        "Coriolis terms changes no parameter, since the same parameters enter the inertia matrix.\n\n"
        "**arm15.** Table 3.1 lists parameters for the fingertip frames 10, 14 and 18, which carry no joint: "
        "their inertia belongs to the distal phalanx and groups entirely into it, so limbsim has none for them. "
        "It lists IA2 separately from ZZ2R although axis 2 is perpendicular to the fixed axis 1, so both act only "
        "through q̈2 in Γ2 (the regressor columns are equal), and it has no IA for the thumb's first joint "
        "(row 15), which is actuated. Per joint the pattern XXR, XY, XZ, YZ, ZZR, MXR, MY, IA otherwise matches; "
        "limbsim's arm15 inserts a fixed frame thumb_base (15), so thesis rows 15–18 are its frames 16–19.\n\n" + arm_text
    )
    return Section(title="Symbolic models and base parameters (seed 000 §1.5, seed 002 Table 3.1)",
                   text=text, comparisons=comparisons, figures=[figure])


def _identification(robot, base, ctx: ReportContext):
    """Identify the base parameters from simulated torques with 1 % noise; validate on a fresh trajectory."""
    quick = ctx.quick
    run = identify_simulated(robot, base, noise=0.01, samples=200 if quick else 500, rng=np.random.default_rng(2010),
                             excitation_samples=30 if quick else 60, iterations=60 if quick else 300,
                             restarts=1 if quick else 3)
    truth = base.values(standard_parameters(robot, friction=False))
    lo, hi = run.estimate.interval(0.95)
    inside = int(np.sum((truth >= lo) & (truth <= hi)))
    none = "— (seed 002 §3.1 names identification as a use of the base parameters; no result)"
    rows = [
        Comparison("hand9 excitation: condition number of the scaled base regressor", none, f"{run.condition:.3g}"),
        Comparison("hand9, 1 % noise: true base parameters inside their 95 % intervals", none,
                   f"{inside} of {base.rank}", None, "about 1 in 20 falls outside by chance"),
        Comparison("hand9, 1 % noise: validation relative RMS torque error (fresh trajectory)", none,
                   f"{100 * run.validation_error:.2f} %", None, "target below 5 %"),
    ]
    name = "symbolic_identification_hand9.png"
    plot_validation(ctx.out_dir / name, robot, run.t, run.measured, run.predicted)
    return rows, (name, "hand9: measured (1 % noise) and identified-model torques on a fresh excitation")
