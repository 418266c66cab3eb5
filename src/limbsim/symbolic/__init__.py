"""Symbolic models from the robot description: what SYMORO+ gave the theses, in Python 3.

:class:`SymbolicModel` holds the symbols and transforms of a description;
:mod:`.dynamics` builds the Newton–Euler inverse dynamic model, the inertia
matrix and the gravity torques as straight-line :class:`Program` objects;
:mod:`.codegen` turns a program into NumPy or C code; :mod:`.latex` prints it.
"""

from .codegen import CompilerError, c_source, compile_c, python_function, python_source
from .dynamics import gravity_program, inverse_dynamics_program, mass_matrix_program
from .model import PARAMETER_KINDS, SymbolicModel
from .program import Program, closed_form, group_trig

__all__ = [
    "SymbolicModel", "PARAMETER_KINDS", "Program", "closed_form", "group_trig",
    "inverse_dynamics_program", "mass_matrix_program", "gravity_program",
    "python_source", "python_function", "c_source", "compile_c", "CompilerError",
]
