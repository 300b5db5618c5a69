/* The argument checks and exceptions the entry points of module_model.c and module_stepper.c
 * share (module.h). */
#include "module.h"

#include <limits.h>
#include <math.h>

#include "element.h"

/* ---- argument checks ------------------------------------------------------------------ */

/* Borrowed view of obj as a float64 (or int64) array of the given ndim; dims[i] < 0 means any
 * length.  Sets an exception naming the argument and returns NULL on mismatch. */
PyArrayObject *ms_py_checked_array(PyObject *obj, const char *name, int typenum, int ndim,
                                   const npy_intp *dims)
{
    if (!PyArray_Check(obj)) {
        PyErr_Format(PyExc_TypeError, "%s must be a numpy array, not %.100s", name,
                     Py_TYPE(obj)->tp_name);
        return NULL;
    }
    PyArrayObject *a = (PyArrayObject *)obj;
    if (PyArray_TYPE(a) != typenum || !PyArray_ISNOTSWAPPED(a)) {
        PyErr_Format(PyExc_TypeError, "%s must have native-endian dtype %s", name,
                     typenum == NPY_FLOAT64 ? "float64" : "int64");
        return NULL;
    }
    if (PyArray_NDIM(a) != ndim) {
        PyErr_Format(PyExc_ValueError, "%s must be %d-dimensional, got %d dimensions", name, ndim,
                     PyArray_NDIM(a));
        return NULL;
    }
    for (int i = 0; i < ndim; ++i) {
        if (dims[i] >= 0 && PyArray_DIM(a, i) != dims[i]) {
            PyErr_Format(PyExc_ValueError, "%s has length %zd along axis %d, expected %zd", name,
                         (Py_ssize_t)PyArray_DIM(a, i), i, (Py_ssize_t)dims[i]);
            return NULL;
        }
    }
    if (!PyArray_IS_C_CONTIGUOUS(a) || !PyArray_ISALIGNED(a)) {
        PyErr_Format(PyExc_ValueError, "%s must be C-contiguous and aligned", name);
        return NULL;
    }
    if (PyArray_SIZE(a) > (npy_intp)INT_MAX) {
        PyErr_Format(PyExc_ValueError, "%s is too large (more than %d elements)", name, INT_MAX);
        return NULL;
    }
    return a;
}

int ms_py_check_finite(PyArrayObject *a, const char *name)
{
    const double *p = (const double *)PyArray_DATA(a);
    npy_intp n = PyArray_SIZE(a);
    for (npy_intp i = 0; i < n; ++i) {
        if (!isfinite(p[i])) {
            PyErr_Format(PyExc_ValueError, "%s[%zd] is not finite", name, (Py_ssize_t)i);
            return -1;
        }
    }
    return 0;
}

/* 0, or -1 with ArithmeticError when a float64 result holds inf or NaN: finite but extreme
 * inputs (lengths of 1e-300 m, stiffnesses of 1e300) overflow instead of returning silently. */
int ms_py_check_result(PyObject *obj, const char *what)
{
    PyArrayObject *a = (PyArrayObject *)obj;
    const double *p = (const double *)PyArray_DATA(a);
    npy_intp n = PyArray_SIZE(a);
    for (npy_intp i = 0; i < n; ++i) {
        if (!isfinite(p[i])) {
            PyErr_Format(PyExc_ArithmeticError,
                         "%s: the result is not finite (an input is outside the range the "
                         "computation can represent)",
                         what);
            return -1;
        }
    }
    return 0;
}

/* Unpack and check the flat section description shared by several entry points; lines_obj
 * NULL: no stud lines (the Stepper, whose connection is in its band matrices). */
int ms_py_section_from_args(PyObject *props_obj, PyObject *lines_obj, ms_section *s)
{
    npy_intp pdims[1] = {MS_SECTION_NPROP}, ldims[2] = {-1, MS_LINE_NPROP};
    PyArrayObject *props = ms_py_checked_array(props_obj, "props", NPY_FLOAT64, 1, pdims);
    if (!props || ms_py_check_finite(props, "props"))
        return -1;
    PyArrayObject *lines = NULL;
    if (lines_obj) {
        lines = ms_py_checked_array(lines_obj, "lines", NPY_FLOAT64, 2, ldims);
        if (!lines || ms_py_check_finite(lines, "lines"))
            return -1;
    }
    int n_lines = lines ? (int)PyArray_DIM(lines, 0) : 0;
    const int status =
        ms_section_unpack(s, PyArray_DATA(props), lines ? PyArray_DATA(lines) : NULL, n_lines);
    if (status == -1) {
        PyErr_Format(PyExc_ValueError, "lines must have 0 to %d rows, got %d", MS_MAX_LINES,
                     n_lines);
        return -1;
    }
    if (status == -2) {
        /* PyErr_Format has no %g: the value is formatted here */
        char got[32];
        PyOS_snprintf(got, sizeof got, "%g",
                      ((const double *)PyArray_DATA(props))[MS_SECTION_NPROP - 1]);
        PyErr_Format(PyExc_ValueError,
                     "props[%d] (element kind) must be %d (paper) or %d (conforming), got %s",
                     MS_SECTION_NPROP - 1, MS_ELEM_PAPER, MS_ELEM_CONFORMING, got);
        return -1;
    }
    return 0;
}

PyObject *ms_py_new_array(int ndim, const npy_intp *dims)
{
    return PyArray_ZEROS(ndim, (npy_intp *)dims, NPY_FLOAT64, 0);
}

/* Raises type(msg) with the (name, value) pairs of attrs (a dict, stolen; NULL on a failed
 * build) set as attributes of the exception.  Returns -1. */
int ms_py_raise_with_attributes(PyObject *type, const char *msg, PyObject *attrs)
{
    PyObject *exc = attrs ? PyObject_CallFunction(type, "s", msg) : NULL;
    PyObject *key, *value;
    Py_ssize_t pos = 0;
    int err = exc == NULL;
    while (!err && PyDict_Next(attrs, &pos, &key, &value))
        err = PyObject_SetAttr(exc, key, value);
    if (!err)
        PyErr_SetObject(type, exc);
    Py_XDECREF(exc);
    Py_XDECREF(attrs);
    return -1;
}

/* SingularMatrixError: the factorisation of `matrix` (order n; 0: not stated) stopped at
 * pivot `pivot` (1-based) with the given fault. */
int ms_py_singular_error(const module_state *st, const char *matrix, const char *fault, int pivot,
                         Py_ssize_t n, const char *hint)
{
    char msg[400], of[48] = "";
    if (n > 0)
        PyOS_snprintf(of, sizeof of, " of %zd", n);
    PyOS_snprintf(msg, sizeof msg, "%s matrix is %s (pivot %d%s): %s", matrix, fault, pivot, of,
                  hint);
    return ms_py_raise_with_attributes(st->singular_error, msg,
                                       Py_BuildValue("{sssi}", "matrix", matrix, "pivot", pivot));
}

/* A checked float64 array with given dims whose values are all finite. */
PyArrayObject *ms_py_finite_array(PyObject *obj, const char *name, int ndim, const npy_intp *dims)
{
    PyArrayObject *a = ms_py_checked_array(obj, name, NPY_FLOAT64, ndim, dims);
    if (!a || ms_py_check_finite(a, name))
        return NULL;
    return a;
}
