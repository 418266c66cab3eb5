"""The hot-path argument check: the C extension and its Python fallback accept and reject alike."""

import importlib.util
import shutil
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from limbsim import _checks

N = 5

_entries = st.one_of(
    st.floats(-10, 10),
    st.sampled_from([np.nan, np.inf, -np.inf, 1e300, -1e300, 0.0]),
)


def _layouts(x: np.ndarray):
    """The same numbers as arrays Pinocchio sees differently: strided, read-only, swapped, other dtypes."""
    padded = np.repeat(x, 2)
    readonly = x.copy()
    readonly.flags.writeable = False
    with np.errstate(over="ignore"):  # 1e300 becomes inf in float32, which both versions must reject
        single = x.astype(np.float32)
    return [
        x, padded[::2], readonly, x.astype(">f8"), single, x.reshape(-1, 1),
        np.asmatrix(x), x.tolist(), np.clip(np.nan_to_num(x), -1e6, 1e6).round().astype(np.int64),
    ]


def _outcome(check, value):
    try:
        out = check(value, N, "qd")
    except ValueError as e:
        return "error", str(e), None
    return "ok", out.tolist(), out


CAN_COMPILE = shutil.which("cc") is not None and Path(sysconfig.get_paths()["include"], "Python.h").is_file()


@pytest.mark.skipif(not CAN_COMPILE, reason="no C compiler or Python headers: the Python fallback is in use")
def test_extension_is_built_and_used():
    """Where the install could compile, Robot's calls use the C check (benchmarks/RESULTS.md times both)."""
    assert importlib.util.find_spec("limbsim._finite") is not None
    assert _checks.checked_vector is not _checks._checked_vector_python


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")  # np.matrix, on purpose
@settings(max_examples=200, deadline=None)
@given(hnp.arrays(np.float64, st.sampled_from([N - 1, N, N + 1]), elements=_entries))
def test_c_and_python_checks_agree(x):
    for value in _layouts(x):
        c_kind, c_result, c_out = _outcome(_checks.checked_vector, value)
        py_kind, py_result, _ = _outcome(_checks._checked_vector_python, value)
        assert (c_kind, c_result) == (py_kind, py_result)
        if c_kind == "ok":
            assert c_out.shape == (N,) and c_out.dtype == np.float64 and np.isfinite(c_out).all()
            # A finite native float64 vector is passed through, not copied.
            if type(value) is np.ndarray and value.dtype == np.float64 and value.dtype.isnative and value.ndim == 1:
                assert c_out is value


def test_non_numeric_input_is_named():
    with pytest.raises(ValueError, match="tau must be an array of numbers"):
        _checks.checked_vector(["a"] * N, N, "tau")
    with pytest.raises(ValueError, match="tau must be an array of numbers"):
        _checks.as_array(object(), (3,), "tau")


CALLS = {
    "frame_pose": (lambda r, q: r.frame_pose(q, "index_tip"), ["q"]),
    "frame_poses": (lambda r, q: r.frame_poses(q), ["q"]),
    "jacobian": (lambda r, q: r.jacobian(q, "index_tip"), ["q"]),
    "point_jacobian": (lambda r, q: r.point_jacobian(q, "index_dip", [0, 0, 0.01]), ["q"]),
    "mass_matrix": (lambda r, q: r.mass_matrix(q), ["q"]),
    "gravity": (lambda r, q: r.gravity(q), ["q"]),
    "nonlinear_effects": (lambda r, q, qd: r.nonlinear_effects(q, qd), ["q", "qd"]),
    "coriolis_matrix": (lambda r, q, qd: r.coriolis_matrix(q, qd), ["q", "qd"]),
    "inverse_dynamics": (lambda r, q, qd, qdd: r.inverse_dynamics(q, qd, qdd), ["q", "qd", "qdd"]),
    "forward_dynamics": (lambda r, q, qd, tau: r.forward_dynamics(q, qd, tau), ["q", "qd", "tau"]),
}


@pytest.mark.parametrize("call", sorted(CALLS))
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_every_call_rejects_a_non_finite_entry_in_any_argument(hand9, call, bad):
    fn, names = CALLS[call]
    # The thumb joint is not on index_tip's path: strictness must not depend on which frame is asked for.
    thumb = hand9.joint_index("thumb_cmc")
    for k, name in enumerate(names):
        args = [np.full(hand9.n, 0.1) for _ in names]
        args[k][thumb] = bad
        with pytest.raises(ValueError, match=f"^{name} contains NaN or infinite entries"):
            fn(hand9, *args)
        args[k] = np.zeros(hand9.n - 1)
        with pytest.raises(ValueError, match=rf"^{name} must have shape \({hand9.n},\)"):
            fn(hand9, *args)
