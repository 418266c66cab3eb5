"""Robust (H∞ mixed-sensitivity) position control of the CDMIT I finger (seed 001 §2.3, §4.1).

Synthesis is python-control's ``augw``/``hinfsyn`` and SLICOT's ``sb10fd`` (through
slycot); nothing here solves a Riccati equation by hand. Besides the design: a PID for
comparison, balanced-truncation reduction, discretisation, and export of the discrete
controller as JSON coefficients and as a C function.
"""

from .analysis import StepMetrics, loop_report, step_metrics
from .discrete import DiscreteController
from .hinf import THESIS_WEIGHTS, HinfDesign, Weights, load_weights, reduce_controller, synthesise
from .pid import tune_pid

__all__ = ["THESIS_WEIGHTS", "Weights", "HinfDesign", "load_weights", "synthesise", "reduce_controller",
           "tune_pid", "DiscreteController", "StepMetrics", "step_metrics", "loop_report"]
