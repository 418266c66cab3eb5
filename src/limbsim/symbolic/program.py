"""A straight-line program: the form SYMORO+ prints its models in, and what code is generated from.

A model is a list of assignments ``x_k = expression`` over the inputs (joint
variables, parameters, gravity) and earlier intermediates, followed by the
outputs. Recording an intermediate whenever a vector component is not a plain
symbol or number keeps the size of a recursive algorithm (Newton–Euler over a
15-joint tree) linear in the number of joints, where full expansion grows
exponentially; the program is the common-subexpression form of the model.
:func:`closed_form` substitutes the intermediates back for small models (one
finger), which is how the theses print their equations.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

__all__ = ["Program", "Recorder", "closed_form", "group_trig"]


@dataclass
class Program:
    """Assignments followed by outputs.

    Attributes
    ----------
    name : str
        Function name used by the code generators (a C identifier).
    inputs : dict of str -> list of sympy.Symbol
        Named input groups in call order, e.g. ``{"q": [...], "p": [...]}``.
    assignments : list of (sympy.Symbol, sympy.Expr)
        In evaluation order; each right-hand side uses inputs and earlier symbols.
    outputs : list of sympy.Expr
        Flat list of output expressions.
    shape : tuple of int
        Shape the flat outputs are reshaped to (per state).
    """

    name: str
    inputs: dict[str, list[sp.Symbol]]
    assignments: list[tuple[sp.Symbol, sp.Expr]]
    outputs: list[sp.Expr]
    shape: tuple[int, ...]
    doc: str = ""

    def __post_init__(self):
        self.outputs = [sp.sympify(e) for e in self.outputs]

    def pruned(self) -> "Program":
        """The same program without the assignments no output depends on."""
        needed: set[sp.Symbol] = set()
        for expr in self.outputs:
            needed |= expr.free_symbols
        kept = []
        for sym, expr in reversed(self.assignments):
            if sym in needed:
                kept.append((sym, expr))
                needed |= expr.free_symbols
        return Program(self.name, self.inputs, kept[::-1], self.outputs, self.shape, self.doc)

    def with_cse(self) -> "Program":
        """Extract common subexpressions (``sympy.cse``) across assignments and outputs.

        Each extracted subexpression is placed right after the last assignment it
        depends on, so the program stays in evaluation order.
        """
        exprs = [e for _, e in self.assignments] + list(self.outputs)
        taken = {str(s) for s, _ in self.assignments} | {str(s) for group in self.inputs.values() for s in group}
        symbols = (sp.Symbol(f"w{k}") for k in range(10**9) if f"w{k}" not in taken)
        replacements, reduced = sp.cse(exprs, symbols=symbols, order="none")
        position = {s: k for k, (s, _) in enumerate(self.assignments)}
        # Where each extracted symbol may go: after the latest assignment it reads.
        slots: dict[int, list[tuple[sp.Symbol, sp.Expr]]] = {}
        for sym, expr in replacements:
            deps = [position[s] for s in expr.free_symbols if s in position]
            slot = max(deps, default=-1)
            position[sym] = slot
            slots.setdefault(slot, []).append((sym, expr))
        assignments = list(slots.get(-1, []))
        for k, (sym, _) in enumerate(self.assignments):
            assignments.append((sym, reduced[k]))
            assignments.extend(slots.get(k, []))
        outputs = reduced[len(self.assignments):]
        return Program(self.name, self.inputs, assignments, outputs, self.shape, self.doc)

    @property
    def operation_count(self) -> int:
        """Arithmetic operations of the program (sympy's ``count_ops``)."""
        return int(sum(sp.count_ops(e) for _, e in self.assignments) + sum(sp.count_ops(e) for e in self.outputs))


@dataclass
class Recorder:
    """Collects assignments; :meth:`record` names an expression unless it is trivial."""

    prefix: str = "x"
    assignments: list[tuple[sp.Symbol, sp.Expr]] = field(default_factory=list)
    _cache: dict = field(default_factory=dict)
    _used: dict = field(default_factory=dict)

    def record(self, expr: sp.Expr, label: str | None = None) -> sp.Expr:
        """Expand `expr`; return it if it is a number or ±symbol, else a new symbol for it.

        Identical expressions get the same symbol, so repeated computations are
        shared (a first level of common-subexpression elimination).
        """
        expr = sp.expand(expr)
        if expr.is_Number or expr.is_Symbol or (-expr).is_Symbol:
            return expr
        if expr in self._cache:
            return self._cache[expr]
        if (-expr) in self._cache:
            return -self._cache[-expr]
        name = label or f"{self.prefix}{len(self.assignments) + 1}"
        # The same label in a second pass (a column of the inertia matrix) gets a suffix.
        count = self._used.get(name, 0)
        self._used[name] = count + 1
        sym = sp.Symbol(name if count == 0 else f"{name}_{count}")
        self.assignments.append((sym, expr))
        self._cache[expr] = sym
        return sym

    def vector(self, exprs, label: str) -> sp.Matrix:
        """Record each component of a 3-vector as ``label_1, label_2, label_3``."""
        return sp.Matrix([self.record(e, f"{label}{k + 1}") for k, e in enumerate(exprs)])


def closed_form(program: Program, trig: dict[sp.Symbol, sp.Expr] | None = None) -> list[sp.Expr]:
    """Substitute every intermediate back into the outputs and group the trigonometry.

    Parameters
    ----------
    program : Program
    trig : dict, optional
        Map from the program's ``C_j``/``S_j`` symbols to ``cos(q_j)``/``sin(q_j)``;
        given, the result is grouped into sums of angles (C12 = cos(q1 + q2)).

    Returns
    -------
    list of sympy.Expr
        The outputs as expressions of the inputs only. Only for small models:
        the size grows exponentially with the depth of the tree.

    Examples
    --------
    >>> import sympy as sp
    >>> q1, c1, x1 = sp.symbols("q1 C1 x1")
    >>> prog = Program("demo", {"q": [q1]}, [(c1, sp.cos(q1)), (x1, 2 * c1)], [x1 + 1], (1,))
    >>> closed_form(prog)
    [2*cos(q1) + 1]
    """
    values: dict[sp.Symbol, sp.Expr] = {}
    for sym, expr in program.assignments:
        values[sym] = sp.expand(expr.xreplace(values))
    outs = [sp.expand(e.xreplace(values)) for e in program.outputs]
    if trig:
        outs = [group_trig(e.xreplace(trig)) for e in outs]
    return outs


def group_trig(expr: sp.Expr) -> sp.Expr:
    """Rewrite products of sines and cosines as functions of sums of angles.

    Products become sums (Fu's rule TR8): ``cos(a)cos(b) − sin(a)sin(b)`` becomes
    ``cos(a + b)``, the C12 = cos(q1 + q2) form of the theses. The result is
    canonical, so two models agree exactly when their difference groups to 0.

    Examples
    --------
    >>> import sympy as sp
    >>> a, b = sp.symbols("q1 q2")
    >>> group_trig(sp.cos(a) * sp.cos(b) - sp.sin(a) * sp.sin(b))
    cos(q1 + q2)
    """
    from sympy.simplify.fu import TR8

    return sp.expand(TR8(sp.expand(expr)))
