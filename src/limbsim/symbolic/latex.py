"""LaTeX output of symbolic models, in the theses' notation (C12 = cos(q1 + q2), S1 = sin q1).

Small models (one finger, a hand of independent fingers) are printed in closed
form, as seed 000 prints eqs 1.19–1.28 and 1.39–1.44; larger ones as the
program of intermediate variables, as SYMORO+ prints its Newton–Euler models.
"""

from __future__ import annotations

import re

import sympy as sp

from .program import Program, closed_form

__all__ = ["trig_shorthand", "latex_program", "CLOSED_FORM_LIMIT"]

#: Programs with more assignments than this are printed as programs, not closed forms.
CLOSED_FORM_LIMIT = 150


def _angle_indices(arg: sp.Expr) -> str | None:
    """``q1 + q2 + q3`` -> ``"123"``; None when the angle is not a plain sum of joint variables."""
    terms = sp.Add.make_args(arg)
    indices = []
    for t in terms:
        if not (t.is_Symbol and t.name.startswith("q") and t.name[1:].isdigit()):
            return None
        indices.append(int(t.name[1:]))
    indices.sort()
    if any(i >= 10 for i in indices) and len(indices) > 1:
        return ",".join(map(str, indices))
    return "".join(map(str, indices))


def trig_shorthand(expr: sp.Expr) -> sp.Expr:
    """Replace cos/sin of sums of joint variables by symbols ``C_{12}``, ``S_{12}``.

    Examples
    --------
    >>> import sympy as sp
    >>> q1, q2 = sp.symbols("q1 q2")
    >>> trig_shorthand(sp.cos(q1 + q2) * sp.Symbol("D3") - sp.sin(q1))
    C_{12}*D3 - S_{1}
    """
    def swap(fn, letter):
        def rule(arg):
            idx = _angle_indices(arg)
            return sp.Symbol(f"{letter}_{{{idx}}}") if idx else fn(arg)
        return rule

    return expr.replace(sp.cos, swap(sp.cos, "C")).replace(sp.sin, swap(sp.sin, "S"))


_NAMES = {"G1": "G_{1}", "G2": "G_{2}", "G3": "G_{3}"}


def _symbol_names(expressions) -> dict:
    names = {}
    for e in expressions:
        for s in e.free_symbols:
            n = s.name
            for prefix, fmt in (("qdd", r"\ddot{{q}}_{{{}}}"), ("qd", r"\dot{{q}}_{{{}}}")):
                if n.startswith(prefix) and n[len(prefix):].isdigit():
                    names[s] = fmt.format(n[len(prefix):])
                    break
            else:
                if n in _NAMES:
                    names[s] = _NAMES[n]
                elif m := re.fullmatch(r"([A-Za-z]+)(\d+)_(\d+)((?:_\d+)?)", n):
                    # Intermediates: T16_32 -> T_{16,32} (frame 16, entry 3,2); a repeat pass gets a prime.
                    names[s] = f"{m[1]}_{{{m[2]},{m[3]}}}" + ("'" * (len(m[4]) > 0))
    return names


def latex_program(program: Program, trig: dict | None = None, labels: list[str] | None = None,
                  closed: bool | None = None) -> str:
    """LaTeX ``align*`` of a program's outputs.

    Parameters
    ----------
    program : Program
    trig : dict, optional
        ``{C_j: cos(q_j), S_j: sin(q_j)}`` (:meth:`SymbolicModel.trig_values`), needed for the closed form.
    labels : list of str, optional
        Left-hand side of each output (default ``y_{k}``).
    closed : bool, optional
        Force the closed form (True) or the program form (False); by default
        the closed form when the program has at most :data:`CLOSED_FORM_LIMIT` assignments.

    Returns
    -------
    str

    Examples
    --------
    >>> import limbsim
    >>> from limbsim.symbolic import SymbolicModel
    >>> model = SymbolicModel(limbsim.load("hand9").description, geometry="symbolic")
    >>> text = latex_program(model.fk_program(["middle_tip"]), model.trig_values())
    >>> "- D_{2} S_{1} - D_{3} S_{12} - D_{4} S_{123}" in text
    True
    """
    if closed is None:
        closed = trig is not None and len(program.assignments) <= CLOSED_FORM_LIMIT
    labels = labels or [f"y_{{{k + 1}}}" for k in range(len(program.outputs))]
    lines = []
    if closed:
        outputs = [trig_shorthand(e) for e in closed_form(program, trig)]
        body = []
    else:
        outputs = program.outputs
        body = [(sp.Symbol(str(s)), e) for s, e in program.assignments]
    names = _symbol_names(outputs + [e for _, e in body])
    for sym, expr in body:
        lines.append(f"{sp.latex(sym, symbol_names=names)} &= {sp.latex(expr, symbol_names=names)}")
    for label, expr in zip(labels, outputs):
        if expr != 0:
            lines.append(f"{label} &= {sp.latex(expr, symbol_names=names)}")
    return "\\begin{align*}\n" + " \\\\\n".join(lines) + "\n\\end{align*}\n"
