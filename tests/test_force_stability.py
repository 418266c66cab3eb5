"""The stable gain range of the sampled explicit P force loop (issue #19: K_fp = 2 lost the contact).

References: the nonlinear closed loop itself (RK4 plant, the compliant contact model with its
unilateral normal law and stick–slip friction, the controller at 10 kHz), which does not run
through the linear sampled-data analysis under test; and the scalar closed form
``K_fp* = coth(c Δt / 2 m) − K_v / c`` of a mass m on a damper c with sampled feedback, typed in here.
"""

import numpy as np
import pytest

import limbsim
from limbsim.contact.scenarios import run_explicit
from limbsim.control.force_stability import explicit_force_poles, force_gain_limit

HAND = limbsim.load("hand9")
#: The report's posture of the index finger (seed 000 §3.2.1): MCP, PIP, DIP = 30°, 40°, 20°.
Q0 = np.radians([0, 0, 0, 30, 40, 20, 0, 0, 0])
CONTACT = dict(stiffness=5e3, damping=5.0, stick_damping=5.0)   # ContactModel's defaults


def _run(kfp):
    return run_explicit(HAND, duration=0.08, kfp=kfp, finger="index", q0=Q0)


@pytest.fixture(scope="module")
def limit():
    return _run(1.0).meta["kfp_limit"]


def test_the_bound_separates_the_stable_from_the_unstable_runs(limit):
    """Just below K_fp* the tip settles on 1 N; just above it the force rings at the Nyquist frequency."""
    assert 1.5 < limit < 2.0     # why K_fp = 1 (the thesis's) works and 2 loses the contact
    below, above = _run(0.9 * limit), _run(1.1 * limit)
    tail = slice(-100, None)     # the last 10 ms
    f_below = np.linalg.norm(below.force_true[tail, 0], axis=1)
    f_above = np.linalg.norm(above.force_true[tail, 0], axis=1)
    assert np.abs(f_below - 1.0).max() < 0.01
    assert np.degrees(np.abs(below.result.q[-1] - Q0)).max() < 1.0
    assert np.ptp(f_above) > 0.5 or f_above[-1] < 0.5    # a bouncing limit cycle, or off the plane
    assert max(abs(p) for p in above.meta["poles"]) > 1.0 > max(abs(p) for p in below.meta["poles"])


def test_the_bound_follows_the_closed_form_of_the_lightest_tip_mass():
    """K_fp* ≈ coth(cΔt/2m) − K_v/c with m the lightest principal mass of (J A⁻¹ Jᵀ)⁻¹, at any rate."""
    J = HAND.point_jacobian(Q0, "index_tip", (0, 0, 0))
    press = J[:, 3:6].sum(axis=1) / np.linalg.norm(J[:, 3:6].sum(axis=1))
    plane = J[1:, 3:6] @ np.linalg.inv(HAND.mass_matrix(Q0))[3:6, 3:6] @ J[1:, 3:6].T   # the finger moves in y-z
    m = 1.0 / np.linalg.eigvalsh(plane).max()
    for dt in (1e-4, 2e-4, 5e-5):
        closed_form = 1.0 / np.tanh(5.0 * dt / (2 * m)) - 1.0 / 5.0
        exact = force_gain_limit(HAND, Q0, "index_tip", (0, 0, 0), -press, kv=1.0, dt=dt, **CONTACT)
        assert exact == pytest.approx(closed_form, rel=0.05)   # the pad stiffness moves it by 1–4 %


def test_bad_loop_arguments_are_named():
    for name, kwargs in (("kfp", dict(kfp=-1.0)), ("dt", dict(dt=0.0)), ("kv", dict(kv=np.nan))):
        args = dict(kfp=1.0, kv=1.0, dt=1e-4) | kwargs
        with pytest.raises(ValueError, match=f"^{name} must"):
            explicit_force_poles(HAND, Q0, "index_tip", (0, 0, 0), (0, 1, 0), args["kfp"], args["kv"], args["dt"],
                                 **CONTACT)
