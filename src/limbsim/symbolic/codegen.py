"""Code generation from a :class:`Program`: vectorised NumPy functions and C compiled with the system compiler.

Both take the program's input groups in order (``q``, ``qd``, ``qdd``, ``p``,
``g`` as the program has them). The NumPy function broadcasts over leading
axes: ``q`` of shape (N, n) gives outputs (N, *shape). The C source has one
function per state and a ``_batch`` loop over N states (the parameters ``p``
and gravity ``g`` shared), which :func:`compile_c` loads with ctypes.

The program's name and doc come from a description file, which may be hostile
even though validation restricts names: the code is named from
:func:`~limbsim.models.names.safe_stem` of the name only, the Python docstring
is a ``repr`` literal and the C comment keeps only harmless characters
(:func:`~limbsim.models.names.comment_text`), so no generated text can run
anything or leave its folder.
"""

from __future__ import annotations

import ctypes
import subprocess
import tempfile
from pathlib import Path
from typing import Callable

import numpy as np
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

from ..io import atomic_path, atomic_write_text
from ..models.names import comment_text, safe_stem
from .program import Program

__all__ = ["python_source", "python_function", "c_source", "compile_c", "build_shared_library", "CompilerError"]

#: Input groups shared by every state of a batch (not per state).
_SHARED = ("p", "g")


class CompilerError(RuntimeError):
    """The system C compiler is missing or rejected the generated code."""


class _NumPyPrinter(NumPyPrinter):
    """Plain ``np.`` prefixes, and sign() as numpy's."""

    def _module_format(self, fqn, register=True):
        return super()._module_format(fqn, register).replace("numpy.", "np.")


class _CPrinter(C99CodePrinter):
    """C99, with sign(x) as a branch-free expression."""

    def _print_sign(self, expr):
        x = self._print(expr.args[0])
        return f"(double)(({x} > 0) - ({x} < 0))"


def python_source(program: Program) -> str:
    """Source text of a NumPy function computing `program`.

    Examples
    --------
    >>> import sympy as sp
    >>> from limbsim.symbolic.program import Program
    >>> q1 = sp.Symbol("q1")
    >>> prog = Program("demo", {"q": [q1]}, [], [sp.cos(q1)], (1,))
    >>> print(python_source(prog).splitlines()[0])
    def demo(q):
    """
    printer = _NumPyPrinter()
    groups = list(program.inputs)
    doc = f'{program.doc or program.name}; outputs (..., {", ".join(map(str, program.shape))}).'
    lines = [f"def {safe_stem(program.name)}({', '.join(groups)}):", f"    {doc!r}"]
    for group in groups:
        lines.append(f"    {group} = np.asarray({group}, dtype=float)")
    for group, symbols in program.inputs.items():
        for k, sym in enumerate(symbols):
            lines.append(f"    {sym} = {group}[..., {k}]")
    firsts = ", ".join(f"{g}[..., 0]" for g in groups)
    lines.append(f"    batch = np.broadcast({firsts}).shape" if len(groups) > 1 else f"    batch = {groups[0]}[..., 0].shape")
    for sym, expr in program.assignments:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    size = len(program.outputs)
    lines.append(f"    out = np.zeros(batch + ({size},))")
    for k, expr in enumerate(program.outputs):
        if expr != 0:
            lines.append(f"    out[..., {k}] = {printer.doprint(expr)}")
    lines.append(f"    return out.reshape(batch + {tuple(program.shape)!r})")
    return "\n".join(lines) + "\n"


def python_function(program: Program) -> Callable[..., np.ndarray]:
    """Compile :func:`python_source` into a callable."""
    namespace: dict = {"np": np}
    name = safe_stem(program.name)
    exec(compile(python_source(program), f"<limbsim generated {name}>", "exec"), namespace)
    return namespace[name]


def c_source(program: Program) -> str:
    """C99 source: ``void NAME(inputs..., double *out)`` and ``void NAME_batch(int count, ...)``.

    Per-state inputs (q, qd, qdd) advance by their length in the batch loop;
    ``p`` and ``g`` are shared. Outputs are row-major, `program.shape` per state.

    Examples
    --------
    >>> import sympy as sp
    >>> from limbsim.symbolic.program import Program
    >>> q1 = sp.Symbol("q1")
    >>> print(c_source(Program("demo", {"q": [q1]}, [], [sp.cos(q1)], (1,))).splitlines()[3])
    void demo(const double *q, double *out) {
    """
    printer = _CPrinter()
    groups = list(program.inputs)
    name = safe_stem(program.name)
    args = ", ".join(f"const double *{g}" for g in groups)
    lines = ["#include <math.h>", "", f"/* {comment_text(program.doc or program.name)} */",
             f"void {name}({args}, double *out) {{"]
    for group, symbols in program.inputs.items():
        for k, sym in enumerate(symbols):
            lines.append(f"    const double {sym} = {group}[{k}];")
    for sym, expr in program.assignments:
        lines.append(f"    const double {sym} = {printer.doprint(expr)};")
    for k, expr in enumerate(program.outputs):
        lines.append(f"    out[{k}] = {printer.doprint(expr)};")
    lines += ["}", ""]
    size = len(program.outputs)
    calls = ", ".join(g if g in _SHARED else f"{g} + k * {len(program.inputs[g])}" for g in groups)
    lines += [f"void {name}_batch(int count, {args}, double *out) {{",
              "    for (int k = 0; k < count; ++k) {",
              f"        {name}({calls}, out + k * {size});",
              "    }", "}", ""]
    return "\n".join(lines)


def build_shared_library(source: Path, library: Path, compiler: str = "cc", flags: tuple[str, ...] = ("-O2",)) -> Path:
    """Compile the C file `source` into the shared library `library` (through a temporary name).

    Raises
    ------
    CompilerError
        If the compiler is missing or fails (its message is included).
    """
    with atomic_path(library) as tmp:
        cmd = [compiler, *flags, "-shared", "-fPIC", "-o", str(tmp), str(source), "-lm"]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True)
        except FileNotFoundError:
            raise CompilerError(f"C compiler {compiler!r} not found") from None
        if done.returncode != 0:
            raise CompilerError(f"{' '.join(cmd)} failed:\n{done.stderr}")
    return library


def compile_c(program: Program, directory: str | Path | None = None, compiler: str = "cc",
              flags: tuple[str, ...] = ("-O2",)) -> Callable[..., np.ndarray]:
    """Compile :func:`c_source` into a shared library and return a batched NumPy wrapper.

    Parameters
    ----------
    program : Program
    directory : path, optional
        Where the source and library go (default: a new temporary directory, left in
        place because the process keeps the library loaded).
    compiler : str
        The C compiler command (the system ``cc``).
    flags : tuple of str
        Optimisation flags.

    Returns
    -------
    callable
        ``f(*inputs)`` with per-state inputs of shape (n,) or (N, n) and shared
        inputs (p, g) of shape (len,); returns (*shape) or (N, *shape).

    Raises
    ------
    CompilerError
        If the compiler is missing or fails (its message is included).

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> from limbsim.symbolic.program import Program
    >>> q1 = sp.Symbol("q1")
    >>> f = compile_c(Program("demo_cos", {"q": [q1]}, [], [sp.cos(q1)], (1,)))
    >>> f(np.array([[0.0], [np.pi]]))
    array([[ 1.],
           [-1.]])
    """
    directory = Path(tempfile.mkdtemp(prefix="limbsim_c_") if directory is None else directory)
    directory.mkdir(parents=True, exist_ok=True)
    name = safe_stem(program.name)  # never a path: the files stay in `directory`
    source = directory / f"{name}.c"
    library = directory / f"lib{name}.so"
    atomic_write_text(source, c_source(program))
    build_shared_library(source, library, compiler, flags)
    lib = ctypes.CDLL(str(library))
    batch = getattr(lib, f"{name}_batch")
    groups = list(program.inputs)
    # Raw addresses (c_void_p) instead of ndpointer: its per-argument checks cost more than the call.
    batch.argtypes = [ctypes.c_int] + [ctypes.c_void_p] * (len(groups) + 1)
    batch.restype = None
    sizes = {g: len(program.inputs[g]) for g in groups}
    shape = tuple(program.shape)

    def call(*inputs):
        if len(inputs) != len(groups):
            raise ValueError(f"{name} takes {len(groups)} inputs ({', '.join(groups)}), got {len(inputs)}")
        arrays, counts = [], set()
        for group, value in zip(groups, inputs):
            a = np.ascontiguousarray(value, dtype=np.float64)
            if a.shape[-1:] != (sizes[group],) or a.ndim > (1 if group in _SHARED else 2):
                raise ValueError(f"{group} must have shape ({sizes[group]},)"
                                 + ("" if group in _SHARED else f" or (N, {sizes[group]})") + f", got {a.shape}")
            if group not in _SHARED and a.ndim == 2:
                counts.add(a.shape[0])
            arrays.append(a)
        if len(counts) > 1:
            raise ValueError(f"per-state inputs have different numbers of states: {sorted(counts)}")
        count = counts.pop() if counts else 1
        if count > 1 or any(a.ndim == 2 for a in arrays):
            arrays = [a if g in _SHARED or a.ndim == 2 else np.ascontiguousarray(np.broadcast_to(a, (count, sizes[g])))
                      for g, a in zip(groups, arrays)]
            out = np.empty((count,) + shape)
        else:
            out = np.empty(shape)
        batch(count, *(a.ctypes.data for a in arrays), out.ctypes.data)
        return out

    call.library = library
    call.__doc__ = program.doc
    return call
