"""H∞ mixed-sensitivity synthesis (seed 001 eqs 2.3.19–2.3.27, weights 4.1.2–4.1.4).

The generalised plant is ``control.augw(G, W_S, W_U, W_T)``: exogenous input r, outputs
z = (W_S·e, W_U·u, W_T·y), measurement e = r − y. ``control.hinfsyn`` (SLICOT sb10ad)
finds the optimal γ; the controller is then computed at a slightly sub-optimal
γ = (1 + margin)·γ_opt with SLICOT ``sb10fd``. Right at γ_opt the formulas divide by
(I − γ⁻²·Y∞X∞), which is nearly singular, and the controller carries a spurious pole
near −1e10; a few per cent above γ_opt it does not.

Why γ ≥ 10 with the thesis's weights: at ω → 0 the loop must track (T(0) ≈ 1) and
|W_T(0)| = 10, so ‖W_T·T‖∞ ≥ 10·|T(0)| ≈ 10. The thesis's specification
‖[W_S S; W_T T]‖∞ ≤ 1 (eq 2.3.22) therefore cannot hold with these weights; the design
only guarantees |S(jω)| ≤ γ/|W_S(jω)| and |T(jω)| ≤ γ/|W_T(jω)|.
"""

from __future__ import annotations

import json
import math
import tomllib
import warnings
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np

__all__ = ["Weights", "THESIS_WEIGHTS", "load_weights", "HinfDesign", "generalised_plant", "synthesise",
           "reduce_controller"]


@dataclass(frozen=True)
class Weights:
    """The three weights as transfer-function coefficients, highest power first.

    W_S weighs the error e [m] (z1 = W_S·e), W_U the voltage u [V], W_T the position y [m].
    """

    ws: tuple[tuple[float, ...], tuple[float, ...]]
    wu: tuple[tuple[float, ...], tuple[float, ...]]
    wt: tuple[tuple[float, ...], tuple[float, ...]]
    name: str = ""

    def tf(self) -> tuple[control.TransferFunction, control.TransferFunction, control.TransferFunction]:
        """(W_S, W_U, W_T) as python-control transfer functions."""
        return tuple(control.tf(list(num), list(den)) for num, den in (self.ws, self.wu, self.wt))

    def describe(self) -> str:
        def poly(c):
            n = len(c) - 1
            return " + ".join(f"{v:g}" + (f"s^{n - i}" if n - i > 1 else "s" if n - i == 1 else "")
                              for i, v in enumerate(c) if v != 0) or "0"
        return "; ".join(f"{k} = ({poly(num)})/({poly(den)})" for k, (num, den) in
                         (("W_S", self.ws), ("W_U", self.wu), ("W_T", self.wt)))


#: The thesis's weights, eqs 4.1.2–4.1.4.
THESIS_WEIGHTS = Weights(ws=((8.0, 800.0), (8.5, 1.0)), wu=((1.0,), (1.0,)), wt=((1.0, 10.0), (0.9, 1.0)),
                         name="thesis eqs 4.1.2-4.1.4")


def _coeffs(value, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if not (isinstance(value, dict) and "num" in value and "den" in value):
        raise ValueError(f"{where}: expected a table with 'num' and 'den' coefficient lists")
    out = []
    for key in ("num", "den"):
        c = value[key]
        if (not isinstance(c, list) or not c
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in c)):
            raise ValueError(f"{where}.{key}: expected a non-empty list of finite numbers, got {c!r}")
        out.append(tuple(float(v) for v in c))
    if all(v == 0 for v in out[1]):
        raise ValueError(f"{where}.den: all coefficients are zero")
    if len(out[0]) > len(out[1]):
        raise ValueError(f"{where}: improper weight (numerator degree above denominator degree)")
    return out[0], out[1]


def load_weights(path: str | Path) -> Weights:
    """Read weights from a TOML or JSON file with tables WS, WU, WT, each ``{num = [...], den = [...]}``.

    Raises
    ------
    ValueError
        Naming the file and the field.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "w.toml"
    >>> _ = f.write_text('WS = {num = [8, 800], den = [8.5, 1]}\\nWU = {num = [1], den = [1]}\\n'
    ...                  'WT = {num = [1, 10], den = [0.9, 1]}\\n')
    >>> load_weights(f).ws
    ((8.0, 800.0), (8.5, 1.0))
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such weights file")
    text = path.read_text(encoding="utf-8")
    try:
        doc = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(f"{path}: cannot parse: {exc}") from None
    for key in ("WS", "WU", "WT"):
        if key not in doc:
            raise ValueError(f"{path}: missing weight '{key}'")
    return Weights(ws=_coeffs(doc["WS"], f"{path}: WS"), wu=_coeffs(doc["WU"], f"{path}: WU"),
                   wt=_coeffs(doc["WT"], f"{path}: WT"), name=str(doc.get("name", path.stem)))


@dataclass
class HinfDesign:
    """Result of :func:`synthesise`.

    Attributes
    ----------
    K : control.StateSpace
        Controller from error e [m] to voltage u [V].
    gamma_opt : float
        Optimal γ found by sb10ad (hinfsyn).
    gamma : float
        γ at which K was computed (sb10fd).
    P : control.StateSpace
        The generalised plant (augw).
    G : control.StateSpace
        The plant used for synthesis.
    weights : Weights
    fastest_pole : float
        Largest |pole| of K [rad/s] (a value near 1e10 flags the near-optimal artefact).
    """

    K: control.StateSpace
    gamma_opt: float
    gamma: float
    P: control.StateSpace
    G: control.StateSpace
    weights: Weights
    fastest_pole: float

    @property
    def order(self) -> int:
        return self.K.nstates


def generalised_plant(G, weights: Weights, input_disturbance: float | None = None) -> control.StateSpace:
    """The generalised plant of the mixed-sensitivity problem.

    Without `input_disturbance` this is ``control.augw(G, W_S, W_U, W_T)`` (w = r, the
    thesis's formulation, eq 2.3.19). With it, a second exogenous input d enters at the
    plant input scaled by `input_disturbance` [V]: w = (r, d), z = (W_S·e, W_U·u, W_T·y),
    measurement e = r − y, y = G·(u + w_d·d). The extra channel keeps the controller from
    cancelling the plant's integrator (which the S/KS/T problem alone does when that pole is
    shifted off the axis), satisfies assumption A4 with the integrator on the axis, and asks
    for rejection of input disturbances such as Coulomb friction and gravity — so integral
    action comes from a W_S with a near-zero pole.
    """
    G = control.ss(G)
    WS, WU, WT = (control.ss(w) for w in weights.tf())
    if input_disturbance is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)  # augw uses python-control's deprecated connect()
            return control.augw(G, WS, WU, WT)
    if not (math.isfinite(input_disturbance) and input_disturbance > 0):
        raise ValueError(f"input_disturbance must be a positive weight, got {input_disturbance!r}")
    wd = float(input_disturbance)
    blocks = [G, WS, WU, WT]
    sizes = [b.nstates for b in blocks]
    n = sum(sizes)
    o = np.cumsum([0] + sizes)
    A = np.zeros((n, n))
    B = np.zeros((n, 3))      # inputs r, d, u
    C = np.zeros((4, n))      # outputs z1, z2, z3, e
    D = np.zeros((4, 3))
    g, s_, u_, t_ = (slice(o[i], o[i + 1]) for i in range(4))
    for blk, sl in zip(blocks, (g, s_, u_, t_)):
        A[sl, sl] = blk.A
    Cg = G.C
    # plant: x' = Ag x + Bg (u + wd d);  y = Cg x
    B[g, 1:2], B[g, 2:3] = G.B * wd, G.B
    # W_S driven by e = r − y
    A[s_, g] = -WS.B @ Cg
    B[s_, 0:1] = WS.B
    C[0, s_], C[0, g], D[0, 0] = WS.C, -WS.D @ Cg, WS.D[0, 0]
    # W_U driven by u
    B[u_, 2:3] = WU.B
    C[1, u_], D[1, 2] = WU.C, WU.D[0, 0]
    # W_T driven by y
    A[t_, g] = WT.B @ Cg
    C[2, t_], C[2, g] = WT.C, WT.D @ Cg
    # measurement e = r − y
    C[3, g], D[3, 0] = -Cg, 1.0
    return control.ss(A, B, C, D)


def synthesise(G: control.StateSpace, weights: Weights = THESIS_WEIGHTS, margin: float = 0.05,
               input_disturbance: float | None = None) -> HinfDesign:
    """Mixed-sensitivity H∞ controller for the SISO plant G (input V, output m).

    Parameters
    ----------
    G : control.StateSpace or TransferFunction
        Plant. With the thesis's formulation (no input disturbance) poles on the imaginary
        axis violate the synthesis assumptions (A3–A4 of sb10ad): shift them slightly into
        the left half-plane before calling.
    weights : Weights
    margin : float
        Relative sub-optimality: the controller is computed at (1 + margin)·γ_opt, > 0.
    input_disturbance : float, optional
        Weight of an input-disturbance channel (see :func:`generalised_plant`).

    Raises
    ------
    ValueError
        For a margin ≤ 0, or when the synthesis fails (message from SLICOT).

    Examples
    --------
    >>> G = control.ss(control.tf([19.509], [1, 9.75, 2.409]))
    >>> d = synthesise(G)
    >>> d.gamma_opt > 10 - 1e-6   # W_T(0) = 10 forces γ ≥ 10
    True
    """
    from slycot import sb10fd

    if not (math.isfinite(margin) and margin > 0):
        raise ValueError(f"margin must be a positive number, got {margin!r}")
    G = control.ss(G)
    P = generalised_plant(G, weights, input_disturbance)
    try:
        _, _, gamma_opt, _ = control.hinfsyn(P, 1, 1)
    except Exception as exc:  # slycot raises its own error types
        raise ValueError(f"H-infinity synthesis failed (hinfsyn/sb10ad): {exc}") from None
    gamma = (1.0 + margin) * float(gamma_opt)
    n, m = P.A.shape[0], P.B.shape[1]
    npo = P.C.shape[0]
    try:
        Ak, Bk, Ck, Dk, _ = sb10fd(n, m, npo, 1, 1, gamma, P.A, P.B, P.C, P.D)
    except Exception as exc:
        raise ValueError(f"H-infinity synthesis failed (sb10fd at gamma={gamma:.6g}): {exc}") from None
    K = control.ss(Ak, Bk, Ck, Dk)
    poles = np.linalg.eigvals(K.A) if K.nstates else np.array([0.0])
    return HinfDesign(K=K, gamma_opt=float(gamma_opt), gamma=gamma, P=P, G=G, weights=weights,
                      fastest_pole=float(np.max(np.abs(poles))))


def reduce_controller(K: control.StateSpace, order: int) -> tuple[control.StateSpace, float]:
    """Balanced truncation of a stable controller to `order` states.

    Returns
    -------
    (Kr, relative_error) : reduced controller and max over a frequency grid of
    |K − Kr| / max |K| (the cost of the reduction in the controller itself).

    Raises
    ------
    ValueError
        For an order outside 1..K.nstates or an unstable K.
    """
    if not (isinstance(order, int) and 1 <= order <= K.nstates):
        raise ValueError(f"order must be an integer in 1..{K.nstates}, got {order!r}")
    if np.any(np.linalg.eigvals(K.A).real >= 0):
        raise ValueError("reduce_controller: K has poles in the closed right half-plane; balanced truncation "
                         "needs a stable controller")
    if order == K.nstates:
        return K, 0.0
    Kr = control.balred(K, order, method="truncate")
    w = np.logspace(-4, 5, 2000)
    full = np.abs(control.frequency_response(K, w).complex).ravel()
    diff = np.abs(control.frequency_response(K - Kr, w).complex).ravel()
    return Kr, float(np.max(diff) / np.max(full))
