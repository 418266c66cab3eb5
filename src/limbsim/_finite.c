/*
 * limbsim._finite: the hot-path argument check of limbsim.Robot's calls.
 *
 * checked_vector(x, n, name) returns x itself when x is a NumPy float64 array
 * of shape (n,) whose entries are all finite, and otherwise returns
 * limbsim._checks.as_vector(x, n, name), which converts x or raises a
 * ValueError naming `name`.
 *
 * Why C: Pinocchio's kinematic calls on hand9 take 0.4-0.7 us, and issue 2
 * allows limbsim 1.5x the raw call. The cheapest finiteness test written in
 * Python costs 0.3-0.4 us on this machine; this call costs about 0.05 us
 * (benchmarks/bench_model.py measures both). Where no C compiler was
 * available at install, limbsim._checks uses its Python version.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <math.h>

static PyObject *slow_path = NULL; /* limbsim._checks.as_vector, looked up on first use */

/* 1 if x is exactly an ndarray of n finite native doubles, else 0; never raises. */
static int
is_finite_vector(PyObject *x, Py_ssize_t n)
{
    /* Exactly ndarray: subclasses such as np.matrix change shape under arithmetic. */
    if (!PyArray_CheckExact(x))
        return 0;
    PyArrayObject *a = (PyArrayObject *)x;
    /* Native-endian doubles are what Pinocchio takes without a copy. */
    if (PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != n || PyArray_TYPE(a) != NPY_DOUBLE
        || !PyArray_ISNOTSWAPPED(a))
        return 0;
    const char *p = PyArray_BYTES(a);
    const npy_intp stride = PyArray_STRIDE(a, 0);
    for (Py_ssize_t i = 0; i < n; i++)
        if (!isfinite(*(const double *)(p + i * stride)))
            return 0;
    return 1;
}

static PyObject *
checked_vector(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "checked_vector(x, n, name) takes exactly 3 arguments");
        return NULL;
    }
    Py_ssize_t n = PyLong_AsSsize_t(args[1]);
    if (n == -1 && PyErr_Occurred())
        return NULL;
    if (is_finite_vector(args[0], n))
        return Py_NewRef(args[0]);
    if (slow_path == NULL) {
        PyObject *checks = PyImport_ImportModule("limbsim._checks");
        if (checks == NULL)
            return NULL;
        slow_path = PyObject_GetAttrString(checks, "as_vector");
        Py_DECREF(checks);
        if (slow_path == NULL)
            return NULL;
    }
    return PyObject_Vectorcall(slow_path, args, 3, NULL);
}

static PyMethodDef methods[] = {
    {"checked_vector", (PyCFunction)(void (*)(void))checked_vector, METH_FASTCALL,
     "checked_vector(x, n, name) -> x if x is a finite float64 ndarray of shape (n,), "
     "else limbsim._checks.as_vector(x, n, name)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "limbsim._finite",
    "Hot-path argument check of limbsim.Robot (see limbsim._checks.checked_vector).", -1, methods,
};

PyMODINIT_FUNC
PyInit__finite(void)
{
    import_array();
    return PyModule_Create(&module);
}
