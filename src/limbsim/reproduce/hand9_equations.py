"""Seed 000's closed-form direct geometric model of hand9, written out as printed.

These are the thesis's equations, kept independent of limbsim's model so the
two can be compared (tests and the report): eqs 1.24 and 1.26 as printed, the
thumb by eq 2.30 with errata 1–2 applied, and the thumb's eq 1.28 as printed to
show what is wrong with it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["LENGTHS", "fingertips", "thumb_eq_1_28_printed"]

#: Seed 000 eq 1.29 and Table 1.1 [m]; x1, x2 place the thumb base (eq 2.30).
LENGTHS = dict(D2=0.057, D3=0.039, D4=0.027, R5=0.021, D6=0.052, D7=0.036, D8=0.025,
               D10=0.032, D11=0.039, D12=0.044, x1=0.062, x2=0.011)

_A = np.sqrt(2) / 2


def fingertips(q) -> dict[str, np.ndarray]:
    """Fingertip positions in the thesis's world frame [m].

    Parameters
    ----------
    q : (9,) array_like
        (q1, q2, q3) middle, (q5, q6, q7) index, (q9, q10, q11) thumb, in the
        numbering of Table 1.1 [rad].

    Returns
    -------
    dict
        ``{"middle_tip": (3,), "index_tip": (3,), "thumb_tip": (3,)}`` by eqs 1.24,
        1.26 and 2.30 (corrected: +sin(q10 + q11), −S9 in φ_y).

    Examples
    --------
    >>> float(fingertips([0.0] * 9)["middle_tip"][2])  # D2 + D3 + D4, straight up
    0.123
    """
    L = LENGTHS
    q1, q2, q3, q5, q6, q7, q9, q10, q11 = np.asarray(q, dtype=float)
    S, C = np.sin, np.cos
    middle = [0.0, -S(q1) * L["D2"] - S(q1 + q2) * L["D3"] - S(q1 + q2 + q3) * L["D4"],
              C(q1) * L["D2"] + C(q1 + q2) * L["D3"] + C(q1 + q2 + q3) * L["D4"]]
    index = [L["R5"], -S(q5) * L["D6"] - S(q5 + q6) * L["D7"] - S(q5 + q6 + q7) * L["D8"],
             C(q5) * L["D6"] + C(q5 + q6) * L["D7"] + C(q5 + q6 + q7) * L["D8"]]
    rho = L["D10"] + L["D11"] * C(q10) + L["D12"] * C(q10 + q11)
    u = L["D11"] * S(q10) + L["D12"] * S(q10 + q11)
    thumb = [_A * (u + rho * C(q9)) - L["x2"], -rho * S(q9), _A * (rho * C(q9) - u) - L["x1"]]
    return {"middle_tip": np.array(middle), "index_tip": np.array(index), "thumb_tip": np.array(thumb)}


def thumb_eq_1_28_printed(q9: float, q10: float, q11: float) -> np.ndarray:
    """The thumb tip exactly as eq 1.28 prints it (no base offset; P_z printed equal to P_x) [m]."""
    L = LENGTHS
    S, C = np.sin, np.cos
    D10, D11, D12 = L["D10"], L["D11"], L["D12"]
    px = (_A * D12 * S(-q11 + q10) + _A / 2 * D12 * C(q11 + q9 + q10) + _A / 2 * D12 * C(-q11 + q9 - q10)
          + _A * D11 * S(q10) + _A / 2 * D11 * C(q9 - q10) + _A / 2 * D11 * C(q9 + q10) + _A * C(q9) * D10)
    py = (-D12 / 2 * S(-q11 + q9 - q10) - D12 / 2 * S(q11 + q9 + q10) - D11 / 2 * S(q9 + q10)
          - D11 / 2 * S(q9 - q10) - S(q9) * D10)
    return np.array([px, py, px])
