/* monoslip._core: the only file that speaks CPython and NumPy.  Each entry point checks every
 * array it receives (type, dtype, shape, contiguity, alignment, byte order, finiteness),
 * copies what a kernel overwrites, releases the GIL around the numerical work and has one
 * exit path. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <limits.h>
#include <math.h>
#include <string.h>

#include "assembly.h"
#include "band.h"
#include "contact.h"
#include "eigen.h"
#include "element.h"
#include "irregularity.h"
#include "lapack.h"
#include "pier.h"
#include "stepper.h"
#include "vehicle.h"

typedef struct {
    ms_lapack lapack;
    PyObject *singular_error; /* SingularMatrixError(ArithmeticError): matrix, pivot */
    PyObject *eigen_error;    /* EigenproblemError(ArithmeticError): mode */
    PyObject *runaway_error;  /* RunawayError(RuntimeError): step, time, quantity, ... */
} module_state;

static module_state *get_state(PyObject *module)
{
    return (module_state *)PyModule_GetState(module);
}

/* ---- argument checks ------------------------------------------------------------------ */

/* Borrowed view of obj as a float64 (or int64) array of the given ndim; dims[i] < 0 means any
 * length.  Sets an exception naming the argument and returns NULL on mismatch. */
static PyArrayObject *ms_py_checked_array(PyObject *obj, const char *name, int typenum, int ndim,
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

static int ms_py_check_finite(PyArrayObject *a, const char *name)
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
static int ms_py_check_result(PyObject *obj, const char *what)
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

/* Unpack and check the flat section description shared by several entry points. */
static int ms_py_section_from_args(PyObject *props_obj, PyObject *lines_obj, ms_section *s)
{
    npy_intp pdims[1] = {MS_SECTION_NPROP}, ldims[2] = {-1, MS_LINE_NPROP};
    PyArrayObject *props = ms_py_checked_array(props_obj, "props", NPY_FLOAT64, 1, pdims);
    if (!props || ms_py_check_finite(props, "props"))
        return -1;
    PyArrayObject *lines = ms_py_checked_array(lines_obj, "lines", NPY_FLOAT64, 2, ldims);
    if (!lines || ms_py_check_finite(lines, "lines"))
        return -1;
    int n_lines = (int)PyArray_DIM(lines, 0);
    const int status = ms_section_unpack(s, PyArray_DATA(props), PyArray_DATA(lines), n_lines);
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

static int inertia_from_int(int inertia)
{
    if (inertia < 0 || inertia > (MS_INERTIA_AXIAL | MS_INERTIA_ROTARY)) {
        PyErr_Format(PyExc_ValueError, "inertia flags must be in [0, 3], got %d", inertia);
        return -1;
    }
    return 0;
}

static PyObject *ms_py_new_array(int ndim, const npy_intp *dims)
{
    return PyArray_ZEROS(ndim, (npy_intp *)dims, NPY_FLOAT64, 0);
}

static PyObject *lapack_error(const char *what, int info)
{
    if (info < 0)
        PyErr_NoMemory();
    else
        PyErr_Format(PyExc_ArithmeticError, "%s failed: LAPACK info = %d", what, info);
    return NULL;
}

/* Raises type(msg) with the (name, value) pairs of attrs (a dict, stolen; NULL on a failed
 * build) set as attributes of the exception.  Returns -1. */
static int ms_py_raise_with_attributes(PyObject *type, const char *msg, PyObject *attrs)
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
static int ms_py_singular_error(const module_state *st, const char *matrix, const char *fault,
                                int pivot, Py_ssize_t n, const char *hint)
{
    char msg[400], of[48] = "";
    if (n > 0)
        PyOS_snprintf(of, sizeof of, " of %zd", n);
    PyOS_snprintf(msg, sizeof msg, "%s matrix is %s (pivot %d%s): %s", matrix, fault, pivot, of,
                  hint);
    return ms_py_raise_with_attributes(st->singular_error, msg,
                                       Py_BuildValue("{sssi}", "matrix", matrix, "pivot", pivot));
}

/* ---- entry points ----------------------------------------------------------------------- */

PyDoc_STRVAR(element_matrices_doc,
             "element_matrices(props, lines, length, inertia) -> (K, M)\n\n"
             "Stiffness and mass (34 x 34) of one composite element of the given length [m].");

static PyObject *py_element_matrices(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *props, *lines, *K = NULL, *M = NULL, *result = NULL;
    double length;
    int inertia;
    ms_section s;
    if (!PyArg_ParseTuple(args, "OOdi:element_matrices", &props, &lines, &length, &inertia))
        goto fail;
    if (ms_py_section_from_args(props, lines, &s) || inertia_from_int(inertia))
        goto fail;
    if (!(length > 0.0) || !isfinite(length)) {
        PyErr_SetString(PyExc_ValueError, "length must be a finite positive number of metres");
        goto fail;
    }
    npy_intp dims[2] = {MS_ELEM_NDOF, MS_ELEM_NDOF};
    K = ms_py_new_array(2, dims);
    M = ms_py_new_array(2, dims);
    if (!K || !M)
        goto fail;
    ms_element_matrices(&s, length, inertia, PyArray_DATA((PyArrayObject *)K),
                        PyArray_DATA((PyArrayObject *)M));
    if (ms_py_check_result(K, "element_matrices") || ms_py_check_result(M, "element_matrices"))
        goto fail;
    result = PyTuple_Pack(2, K, M);
fail:
    Py_XDECREF(K);
    Py_XDECREF(M);
    return result;
}

PyDoc_STRVAR(pier_matrices_doc,
             "pier_matrices(props, length) -> (K, M)\n\n"
             "Stiffness and consistent mass (12 x 12) of one vertical pier element of the given\n"
             "length [m]; props = (EA, EIz, EIx, GJ, rhoA, rhoIp) (csrc/pier.h).");

static PyObject *py_pier_matrices(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *props_obj, *K = NULL, *M = NULL, *result = NULL;
    double length;
    if (!PyArg_ParseTuple(args, "Od:pier_matrices", &props_obj, &length))
        goto fail;
    const npy_intp pdims[1] = {MS_PIER_NPROP};
    PyArrayObject *props = ms_py_checked_array(props_obj, "props", NPY_FLOAT64, 1, pdims);
    if (!props)
        goto fail;
    npy_intp dims[2] = {MS_PIER_NDOF, MS_PIER_NDOF};
    K = ms_py_new_array(2, dims);
    M = ms_py_new_array(2, dims);
    if (!K || !M)
        goto fail;
    if (ms_pier_matrices(PyArray_DATA(props), length, PyArray_DATA((PyArrayObject *)K),
                         PyArray_DATA((PyArrayObject *)M))) {
        PyErr_SetString(PyExc_ValueError, "pier_matrices: length and EA, EIz, EIx, GJ, rhoA "
                                          "must be finite and > 0, rhoIp finite and >= 0");
        goto fail;
    }
    result = PyTuple_Pack(2, K, M);
fail:
    Py_XDECREF(K);
    Py_XDECREF(M);
    return result;
}

PyDoc_STRVAR(assemble_doc,
             "assemble(props, lines, lengths, dofmap, n_free, inertia) -> (Kb, Mb)\n\n"
             "Assembled stiffness and mass in lower band storage, arrays of shape\n"
             "(n_free, kd + 1) with Kb[j, d] = K[j + d, j].");

static PyObject *py_assemble(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *props, *lines, *lengths_obj, *map_obj, *Kb = NULL, *Mb = NULL, *result = NULL;
    Py_ssize_t n_free;
    int inertia;
    ms_section s;
    if (!PyArg_ParseTuple(args, "OOOOni:assemble", &props, &lines, &lengths_obj, &map_obj, &n_free,
                          &inertia))
        goto fail;
    if (ms_py_section_from_args(props, lines, &s) || inertia_from_int(inertia))
        goto fail;
    npy_intp ldims[1] = {-1};
    PyArrayObject *lengths = ms_py_checked_array(lengths_obj, "lengths", NPY_FLOAT64, 1, ldims);
    if (!lengths || ms_py_check_finite(lengths, "lengths"))
        goto fail;
    npy_intp n_elem = PyArray_DIM(lengths, 0);
    const double *len = PyArray_DATA(lengths);
    for (npy_intp e = 0; e < n_elem; ++e) {
        if (!(len[e] > 0.0)) {
            PyErr_Format(PyExc_ValueError, "lengths[%zd] must be > 0 m", (Py_ssize_t)e);
            goto fail;
        }
    }
    npy_intp mdims[2] = {n_elem, MS_ELEM_NDOF};
    PyArrayObject *map = ms_py_checked_array(map_obj, "dofmap", NPY_INT64, 2, mdims);
    if (!map)
        goto fail;
    if (n_free < 1 || n_free > INT_MAX / (MS_ELEM_NDOF + 1)) {
        PyErr_Format(PyExc_ValueError, "n_free must be in [1, %d], got %zd",
                     INT_MAX / (MS_ELEM_NDOF + 1), n_free);
        goto fail;
    }
    int64_t kd = ms_band_kd(n_elem, PyArray_DATA(map), n_free);
    if (kd < 0) {
        PyErr_SetString(PyExc_ValueError, "dofmap holds an index outside [-1, n_free)");
        goto fail;
    }
    npy_intp bdims[2] = {n_free, (npy_intp)kd + 1};
    Kb = ms_py_new_array(2, bdims);
    Mb = ms_py_new_array(2, bdims);
    if (!Kb || !Mb)
        goto fail;
    Py_BEGIN_ALLOW_THREADS;
    ms_assemble_banded(&s, n_elem, len, PyArray_DATA(map), inertia, kd,
                       PyArray_DATA((PyArrayObject *)Kb), PyArray_DATA((PyArrayObject *)Mb));
    Py_END_ALLOW_THREADS;
    if (ms_py_check_result(Kb, "assemble") || ms_py_check_result(Mb, "assemble"))
        goto fail;
    result = PyTuple_Pack(2, Kb, Mb);
fail:
    Py_XDECREF(Kb);
    Py_XDECREF(Mb);
    return result;
}

/* A checked band matrix (n, kd + 1); copies it because LAPACK overwrites its input. */
static PyArrayObject *band_copy(PyObject *obj, const char *name, npy_intp n, npy_intp kd1)
{
    npy_intp dims[2] = {n, kd1};
    PyArrayObject *a = ms_py_checked_array(obj, name, NPY_FLOAT64, 2, dims);
    if (!a || ms_py_check_finite(a, name))
        return NULL;
    return (PyArrayObject *)PyArray_NewCopy(a, NPY_CORDER);
}

PyDoc_STRVAR(band_solve_doc, "band_solve(Kb, B) -> X\n\n"
                             "Solve K X = B, K symmetric positive definite in lower band\n"
                             "storage (n, kd + 1); B of shape (n,) or (nrhs, n) row-wise.");

static PyObject *py_band_solve(module_state *st, PyObject *args)
{
    PyObject *kb_obj, *b_obj, *result = NULL;
    PyArrayObject *ab = NULL, *x = NULL;
    if (!PyArg_ParseTuple(args, "OO:band_solve", &kb_obj, &b_obj))
        goto fail;
    if (!PyArray_Check(kb_obj) || PyArray_NDIM((PyArrayObject *)kb_obj) != 2) {
        PyErr_SetString(PyExc_ValueError, "Kb must be a 2-dimensional numpy array (n, kd + 1)");
        goto fail;
    }
    npy_intp n = PyArray_DIM((PyArrayObject *)kb_obj, 0);
    npy_intp kd1 = PyArray_DIM((PyArrayObject *)kb_obj, 1);
    if (n < 1 || kd1 < 1 || kd1 > n) {
        PyErr_SetString(PyExc_ValueError, "Kb must have shape (n, kd + 1) with 1 <= kd + 1 <= n");
        goto fail;
    }
    ab = band_copy(kb_obj, "Kb", n, kd1);
    if (!ab)
        goto fail;
    if (!PyArray_Check(b_obj)) {
        PyErr_SetString(PyExc_TypeError, "B must be a numpy array");
        goto fail;
    }
    int bnd = PyArray_NDIM((PyArrayObject *)b_obj);
    npy_intp bd1[1] = {n}, bd2[2] = {-1, n};
    PyArrayObject *b =
        ms_py_checked_array(b_obj, "B", NPY_FLOAT64, bnd == 1 ? 1 : 2, bnd == 1 ? bd1 : bd2);
    if (!b || ms_py_check_finite(b, "B"))
        goto fail;
    int nrhs = bnd == 1 ? 1 : (int)PyArray_DIM(b, 0);
    x = (PyArrayObject *)PyArray_NewCopy(b, NPY_CORDER);
    if (!x)
        goto fail;
    int info = 0;
    if (nrhs > 0) {
        Py_BEGIN_ALLOW_THREADS;
        info = ms_band_solve(&st->lapack, (int)n, (int)(kd1 - 1), PyArray_DATA(ab), nrhs,
                             PyArray_DATA(x));
        Py_END_ALLOW_THREADS;
    }
    if (info != 0) {
        if (info > 0)
            ms_py_singular_error(st, "stiffness", "not positive definite", info, (Py_ssize_t)n,
                                 "the structure is a mechanism or a support is missing");
        else
            lapack_error("dpbtrs", info);
        goto fail;
    }
    if (ms_py_check_result((PyObject *)x, "band_solve"))
        goto fail;
    result = (PyObject *)x;
    x = NULL;
fail:
    Py_XDECREF(ab);
    Py_XDECREF(x);
    return result;
}

static PyObject *py_band_solve_entry(PyObject *module, PyObject *args)
{
    return py_band_solve(get_state(module), args);
}

static int check_n_modes(Py_ssize_t n_modes, npy_intp n)
{
    if (n_modes < 1 || n_modes > n) {
        PyErr_Format(PyExc_ValueError, "n_modes must be in [1, %zd], got %zd", (Py_ssize_t)n,
                     n_modes);
        return -1;
    }
    return 0;
}

/* Builds (w, Z) with Z of shape (n_modes, n): row i is mode i. */
static PyObject *eig_common(module_state *st, PyObject *args, int banded)
{
    PyObject *k_obj, *m_obj, *w = NULL, *z = NULL, *result = NULL;
    PyArrayObject *k = NULL, *m = NULL;
    Py_ssize_t n_modes;
    if (!PyArg_ParseTuple(args, banded ? "OOn:eig_banded" : "OOn:eig_dense", &k_obj, &m_obj,
                          &n_modes))
        goto fail;
    if (!PyArray_Check(k_obj) || PyArray_NDIM((PyArrayObject *)k_obj) != 2) {
        PyErr_SetString(PyExc_ValueError, "K must be a 2-dimensional numpy array");
        goto fail;
    }
    npy_intp n = PyArray_DIM((PyArrayObject *)k_obj, 0);
    npy_intp c = PyArray_DIM((PyArrayObject *)k_obj, 1);
    if (n < 1 || c < 1 || c > n || (!banded && c != n) || n > 46340) {
        PyErr_SetString(PyExc_ValueError,
                        banded ? "K must have shape (n, kd + 1), 1 <= kd + 1 <= n <= 46340"
                               : "K must be square, n <= 46340");
        goto fail;
    }
    if (check_n_modes(n_modes, n))
        goto fail;
    k = band_copy(k_obj, "K", n, c);
    m = k ? band_copy(m_obj, "M", n, c) : NULL;
    if (!m)
        goto fail;
    npy_intp wd[1] = {n_modes}, zd[2] = {n_modes, n};
    w = ms_py_new_array(1, wd);
    z = ms_py_new_array(2, zd);
    if (!w || !z)
        goto fail;
    int info, bad_mode = 0;
    Py_BEGIN_ALLOW_THREADS;
    /* K and M are symmetric, so C order is the transposed layout LAPACK expects: dense
     * 'L' reads the upper triangle of the C array, which equals the lower. Eigenvectors come
     * back column-major (n x n_modes), i.e. C order (n_modes, n). */
    if (banded)
        info = ms_eig_banded(&st->lapack, (int)n, (int)(c - 1), PyArray_DATA(k), PyArray_DATA(m),
                             (int)n_modes, PyArray_DATA((PyArrayObject *)w),
                             PyArray_DATA((PyArrayObject *)z), &bad_mode);
    else
        info = ms_eig_dense(&st->lapack, (int)n, PyArray_DATA(k), PyArray_DATA(m), (int)n_modes,
                            PyArray_DATA((PyArrayObject *)w), PyArray_DATA((PyArrayObject *)z),
                            &bad_mode);
    Py_END_ALLOW_THREADS;
    if (info != 0) {
        const char *solver = banded ? "dsbgvx" : "dsygvx";
        char msg[200];
        if (info > (int)n) {
            ms_py_singular_error(st, "mass", "not positive definite", info - (int)n, (Py_ssize_t)n,
                                 "a DOF has no inertia");
        } else if (info > 0 || info == MS_EIG_SHORT) {
            if (info > 0)
                PyOS_snprintf(msg, sizeof msg,
                              "%s: eigenvector of mode %d (and %d in all) "
                              "failed to converge",
                              solver, bad_mode, info);
            else
                PyOS_snprintf(msg, sizeof msg, "%s found fewer than the %zd modes asked for",
                              solver, n_modes);
            ms_py_raise_with_attributes(st->eigen_error, msg,
                                        Py_BuildValue("{si}", "mode", info > 0 ? bad_mode : 0));
        } else {
            lapack_error(solver, info);
        }
        goto fail;
    }
    if (ms_py_check_result(w, "eigensolver") || ms_py_check_result(z, "eigensolver"))
        goto fail;
    result = PyTuple_Pack(2, w, z);
fail:
    Py_XDECREF(k);
    Py_XDECREF(m);
    Py_XDECREF(w);
    Py_XDECREF(z);
    return result;
}

PyDoc_STRVAR(eig_banded_doc, "eig_banded(Kb, Mb, n_modes) -> (lam, Z)\n\n"
                             "Lowest eigenpairs of K x = lam M x in band storage (LAPACK dsbgvx);\n"
                             "Z[i] is mode i, M-orthonormal.");
PyDoc_STRVAR(eig_dense_doc, "eig_dense(K, M, n_modes) -> (lam, Z)\n\n"
                            "Lowest eigenpairs of dense symmetric K x = lam M x (LAPACK dsygvx).");

static PyObject *py_eig_banded(PyObject *module, PyObject *args)
{
    return eig_common(get_state(module), args, 1);
}

static PyObject *py_eig_dense(PyObject *module, PyObject *args)
{
    return eig_common(get_state(module), args, 0);
}

PyDoc_STRVAR(element_fields_doc,
             "element_fields(props, lines, lengths, qe, xi) -> F\n\n"
             "Field values at points: lengths (p,) element length [m], qe (p, 34) element\n"
             "DOF vectors, xi (p,) local coordinates in [-1, 1].  F (p, 14 + n_lines).");

static PyObject *py_element_fields(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *props, *lines, *len_obj, *qe_obj, *xi_obj, *out = NULL;
    ms_section s;
    if (!PyArg_ParseTuple(args, "OOOOO:element_fields", &props, &lines, &len_obj, &qe_obj, &xi_obj))
        return NULL;
    if (ms_py_section_from_args(props, lines, &s))
        return NULL;
    npy_intp d1[1] = {-1};
    PyArrayObject *len = ms_py_checked_array(len_obj, "lengths", NPY_FLOAT64, 1, d1);
    if (!len || ms_py_check_finite(len, "lengths"))
        return NULL;
    npy_intp p = PyArray_DIM(len, 0);
    npy_intp dq[2] = {p, MS_ELEM_NDOF}, dx[1] = {p};
    PyArrayObject *qe = ms_py_checked_array(qe_obj, "qe", NPY_FLOAT64, 2, dq);
    if (!qe || ms_py_check_finite(qe, "qe"))
        return NULL;
    PyArrayObject *xi = ms_py_checked_array(xi_obj, "xi", NPY_FLOAT64, 1, dx);
    if (!xi || ms_py_check_finite(xi, "xi"))
        return NULL;
    const double *l = PyArray_DATA(len), *x = PyArray_DATA(xi), *q = PyArray_DATA(qe);
    for (npy_intp i = 0; i < p; ++i) {
        if (!(l[i] > 0.0) || x[i] < -1.0 || x[i] > 1.0) {
            PyErr_Format(PyExc_ValueError, "point %zd: lengths must be > 0 m and xi in [-1, 1]",
                         (Py_ssize_t)i);
            return NULL;
        }
    }
    npy_intp nf = MS_NFIELD_BASE + s.n_lines;
    npy_intp od[2] = {p, nf};
    out = ms_py_new_array(2, od);
    if (!out)
        return NULL;
    double *o = PyArray_DATA((PyArrayObject *)out);
    for (npy_intp i = 0; i < p; ++i)
        ms_element_fields(&s, l[i], q + i * MS_ELEM_NDOF, x[i], o + i * nf);
    if (ms_py_check_result(out, "element_fields"))
        Py_CLEAR(out);
    return out;
}

PyDoc_STRVAR(shape_rows_doc,
             "shape_rows(length, xi, kind) -> R\n\n"
             "Rows (6, 34) mapping element DOFs to v, v', w, w', theta_z, theta_z' at local\n"
             "coordinate xi in [-1, 1] of an element of the given length [m]; kind is the\n"
             "element kind (ELEM_PAPER or ELEM_CONFORMING), which sets theta_z's shapes.");

static PyObject *py_shape_rows(PyObject *Py_UNUSED(module), PyObject *args)
{
    double length, xi;
    int kind;
    if (!PyArg_ParseTuple(args, "ddi:shape_rows", &length, &xi, &kind))
        return NULL;
    if (!(length > 0.0) || !isfinite(length) || !(xi >= -1.0 && xi <= 1.0)) {
        PyErr_SetString(PyExc_ValueError, "length must be > 0 m and xi in [-1, 1]");
        return NULL;
    }
    if (kind != MS_ELEM_PAPER && kind != MS_ELEM_CONFORMING) {
        PyErr_Format(PyExc_ValueError, "kind must be %d (paper) or %d (conforming), got %d",
                     MS_ELEM_PAPER, MS_ELEM_CONFORMING, kind);
        return NULL;
    }
    npy_intp dims[2] = {6, MS_ELEM_NDOF};
    PyObject *out = ms_py_new_array(2, dims);
    if (!out)
        return NULL;
    double *r = PyArray_DATA((PyArrayObject *)out);
    ms_shape_v(xi, length, r, r + MS_ELEM_NDOF, NULL);
    ms_shape_w(xi, length, r + 2 * MS_ELEM_NDOF, r + 3 * MS_ELEM_NDOF, NULL);
    ms_shape_tz(kind, xi, length, r + 4 * MS_ELEM_NDOF, r + 5 * MS_ELEM_NDOF, NULL);
    if (ms_py_check_result(out, "shape_rows"))
        Py_CLEAR(out);
    return out;
}

/* ---- vehicle, contact and irregularity entry points ------------------------------------- */

static const char *vehicle_error_text(int code)
{
    switch (code) {
    case MS_VEH_BAD_MASS:
        return "body %d: mass must be > 0 kg";
    case MS_VEH_BAD_INERTIA:
        return "body %d: inertia tensor must be positive definite (kg m^2)";
    case MS_VEH_BAD_BODY:
        return "spring/tyre %d: body index out of range";
    case MS_VEH_BAD_NORMAL:
        return "spring/tyre %d: direction must be a unit vector";
    case MS_VEH_BAD_STIFF:
        return "spring/tyre %d: stiffness (N/m) and damping (N s/m) must be >= 0";
    case MS_VEH_BAD_MASK:
        return "keep[%d] must be 0 or 1";
    default:
        return "vehicle description invalid (item %d)";
    }
}

PyDoc_STRVAR(vehicle_matrices_doc,
             "vehicle_matrices(body, spring, spring_bodies, tyre, tyre_body, keep)\n"
             "    -> (M, K, C, Kt, Ct, g, rows, srows)\n\n"
             "Rigid multi-body vehicle matrices on the kept DOFs (see vehicle.h): body\n"
             "(nb, 10), spring (ns, 8), spring_bodies (ns, 2) int64, tyre (nt, 9), tyre_body\n"
             "(nt,) int64, keep (6 nb,) int64 of 0/1.  M, K, C suspension, Kt, Ct tyres on a\n"
             "rigid ground (nd, nd); g gravity per unit g (nd,); tyre rows (nt, nd), spring\n"
             "rows (ns, nd).");

static PyObject *py_vehicle_matrices(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *bo, *so, *sbo, *to, *tbo, *ko, *result = NULL;
    PyObject *out[8] = {NULL};
    double *work = NULL;
    if (!PyArg_ParseTuple(args, "OOOOOO:vehicle_matrices", &bo, &so, &sbo, &to, &tbo, &ko))
        goto fail;
    npy_intp bd[2] = {-1, MS_BODY_NPROP}, sd[2] = {-1, MS_SPRING_NPROP};
    npy_intp td[2] = {-1, MS_TYRE_NPROP};
    PyArrayObject *body = ms_py_checked_array(bo, "body", NPY_FLOAT64, 2, bd);
    if (!body || ms_py_check_finite(body, "body"))
        goto fail;
    PyArrayObject *spring = ms_py_checked_array(so, "spring", NPY_FLOAT64, 2, sd);
    if (!spring || ms_py_check_finite(spring, "spring"))
        goto fail;
    PyArrayObject *tyre = ms_py_checked_array(to, "tyre", NPY_FLOAT64, 2, td);
    if (!tyre || ms_py_check_finite(tyre, "tyre"))
        goto fail;
    npy_intp nb = PyArray_DIM(body, 0), ns = PyArray_DIM(spring, 0), nt = PyArray_DIM(tyre, 0);
    if (nb < 1 || nb > 10000) {
        PyErr_SetString(PyExc_ValueError, "body must have 1 to 10000 rows");
        goto fail;
    }
    npy_intp sbd[2] = {ns, 2}, tbd[1] = {nt}, kd[1] = {MS_BODY_NDOF * nb};
    PyArrayObject *sb = ms_py_checked_array(sbo, "spring_bodies", NPY_INT64, 2, sbd);
    if (!sb)
        goto fail;
    PyArrayObject *tb = ms_py_checked_array(tbo, "tyre_body", NPY_INT64, 1, tbd);
    if (!tb)
        goto fail;
    PyArrayObject *keep = ms_py_checked_array(ko, "keep", NPY_INT64, 1, kd);
    if (!keep)
        goto fail;
    ms_vehicle v = {.n_body = (int)nb,
                    .n_spring = (int)ns,
                    .n_tyre = (int)nt,
                    .body = PyArray_DATA(body),
                    .spring = PyArray_DATA(spring),
                    .spring_bodies = PyArray_DATA(sb),
                    .tyre = PyArray_DATA(tyre),
                    .tyre_body = PyArray_DATA(tb)};
    const int64_t *kp = PyArray_DATA(keep);
    int item, code = ms_vehicle_check(&v, kp, &item);
    if (code != MS_VEH_OK) {
        PyErr_Format(PyExc_ValueError, vehicle_error_text(code), item);
        goto fail;
    }
    npy_intp nd = ms_vehicle_ndof(&v, kp);
    if (nd < 1) {
        PyErr_SetString(PyExc_ValueError, "keep removes every DOF");
        goto fail;
    }
    npy_intp dm[2] = {nd, nd}, dg[1] = {nd}, dr[2] = {nt, nd};
    for (int i = 0; i < 5; ++i)
        if (!(out[i] = ms_py_new_array(2, dm)))
            goto fail;
    npy_intp dsr[2] = {ns, nd};
    if (!(out[5] = ms_py_new_array(1, dg)) || !(out[6] = ms_py_new_array(2, dr)) ||
        !(out[7] = ms_py_new_array(2, dsr)))
        goto fail;
    work = PyMem_Malloc(2 * (size_t)kd[0] * sizeof(double));
    if (!work) {
        PyErr_NoMemory();
        goto fail;
    }
    double *p[8];
    for (int i = 0; i < 8; ++i)
        p[i] = PyArray_DATA((PyArrayObject *)out[i]);
    Py_BEGIN_ALLOW_THREADS;
    ms_vehicle_matrices(&v, kp, work, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]);
    Py_END_ALLOW_THREADS;
    for (int i = 0; i < 8; ++i)
        if (ms_py_check_result(out[i], "vehicle_matrices"))
            goto fail;
    result = PyTuple_Pack(8, out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7]);
fail:
    PyMem_Free(work);
    for (int i = 0; i < 8; ++i)
        Py_XDECREF(out[i]);
    return result;
}

static int check_contact_point(double l, double xi, double nx, double ny, Py_ssize_t i)
{
    if (!(l > 0.0) || !isfinite(l) || !(xi >= -1.0 && xi <= 1.0)) {
        PyErr_Format(PyExc_ValueError, "point %zd: length must be > 0 m and xi in [-1, 1]", i);
        return -1;
    }
    if (!(fabs(nx * nx + ny * ny - 1.0) <= 1e-9)) {
        PyErr_Format(PyExc_ValueError, "point %zd: (nx, ny) must be a unit vector", i);
        return -1;
    }
    return 0;
}

PyDoc_STRVAR(contact_beam_rows_doc,
             "contact_beam_rows(props, lines, length, xi, x_p, y_p, nx, ny) -> (row, drow)\n\n"
             "Beam-surface displacement along the outward normal (nx, ny) at section point\n"
             "(x_p, y_p) [m] of an element of the given length [m] at xi in [-1, 1], as a row\n"
             "over the 34 element DOFs, and its z-derivative row [1/m] (see contact.h).");

static PyObject *py_contact_beam_rows(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *props, *lines, *row = NULL, *drow = NULL, *result = NULL;
    double l, xi, xp, yp, nx, ny;
    ms_section s;
    if (!PyArg_ParseTuple(args, "OOdddddd:contact_beam_rows", &props, &lines, &l, &xi, &xp, &yp,
                          &nx, &ny))
        goto fail;
    if (ms_py_section_from_args(props, lines, &s) || check_contact_point(l, xi, nx, ny, 0))
        goto fail;
    if (!isfinite(xp) || !isfinite(yp)) {
        PyErr_SetString(PyExc_ValueError, "x_p and y_p must be finite (m)");
        goto fail;
    }
    npy_intp d[1] = {MS_ELEM_NDOF};
    row = ms_py_new_array(1, d);
    drow = ms_py_new_array(1, d);
    if (!row || !drow)
        goto fail;
    ms_contact_beam_row(&s, l, xi, xp, yp, nx, ny, PyArray_DATA((PyArrayObject *)row),
                        PyArray_DATA((PyArrayObject *)drow));
    if (ms_py_check_result(row, "contact_beam_rows") ||
        ms_py_check_result(drow, "contact_beam_rows"))
        goto fail;
    result = PyTuple_Pack(2, row, drow);
fail:
    Py_XDECREF(row);
    Py_XDECREF(drow);
    return result;
}

PyDoc_STRVAR(contact_beam_rows_batch_doc,
             "contact_beam_rows_batch(props, lines, lengths, xi, x_p, y_p, nx, ny)\n"
             "    -> (rows, drows)\n\n"
             "contact_beam_rows over p points (every argument after lines of shape (p,));\n"
             "rows and drows of shape (p, 34).");

static PyObject *py_contact_beam_rows_batch(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *props, *lines, *obj[6], *rows = NULL, *drows = NULL, *result = NULL;
    static const char *names[6] = {"lengths", "xi", "x_p", "y_p", "nx", "ny"};
    const double *a[6];
    ms_section s;
    if (!PyArg_ParseTuple(args, "OOOOOOOO:contact_beam_rows_batch", &props, &lines, &obj[0],
                          &obj[1], &obj[2], &obj[3], &obj[4], &obj[5]))
        goto fail;
    if (ms_py_section_from_args(props, lines, &s))
        goto fail;
    npy_intp d[1] = {-1};
    for (int i = 0; i < 6; ++i) {
        PyArrayObject *arr = ms_py_checked_array(obj[i], names[i], NPY_FLOAT64, 1, d);
        if (!arr || ms_py_check_finite(arr, names[i]))
            goto fail;
        d[0] = PyArray_DIM(arr, 0);
        a[i] = PyArray_DATA(arr);
    }
    npy_intp p = d[0];
    for (npy_intp i = 0; i < p; ++i)
        if (check_contact_point(a[0][i], a[1][i], a[4][i], a[5][i], (Py_ssize_t)i))
            goto fail;
    npy_intp od[2] = {p, MS_ELEM_NDOF};
    rows = ms_py_new_array(2, od);
    drows = ms_py_new_array(2, od);
    if (!rows || !drows)
        goto fail;
    double *r = PyArray_DATA((PyArrayObject *)rows), *dr = PyArray_DATA((PyArrayObject *)drows);
    Py_BEGIN_ALLOW_THREADS;
    for (npy_intp i = 0; i < p; ++i)
        ms_contact_beam_row(&s, a[0][i], a[1][i], a[2][i], a[3][i], a[4][i], a[5][i],
                            r + i * MS_ELEM_NDOF, dr + i * MS_ELEM_NDOF);
    Py_END_ALLOW_THREADS;
    if (ms_py_check_result(rows, "contact_beam_rows_batch") ||
        ms_py_check_result(drows, "contact_beam_rows_batch"))
        goto fail;
    result = PyTuple_Pack(2, rows, drows);
fail:
    Py_XDECREF(rows);
    Py_XDECREF(drows);
    return result;
}

PyDoc_STRVAR(tyre_forces_doc,
             "tyre_forces(k, c, preload, unilateral, delta, ddelta) -> (f, lost)\n\n"
             "Tyre forces f = preload + k delta + c ddelta [N] (k N/m, c N s/m, delta m,\n"
             "ddelta m/s; unilateral int64 0/1); lost (int64) flags f < 0, where a unilateral\n"
             "tyre's force is set to 0.  All arrays of shape (n,).");

static PyObject *py_tyre_forces(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *obj[6], *f = NULL, *lost = NULL, *result = NULL;
    static const char *names[6] = {"k", "c", "preload", "unilateral", "delta", "ddelta"};
    void *a[6];
    if (!PyArg_ParseTuple(args, "OOOOOO:tyre_forces", &obj[0], &obj[1], &obj[2], &obj[3], &obj[4],
                          &obj[5]))
        goto fail;
    npy_intp d[1] = {-1};
    for (int i = 0; i < 6; ++i) {
        const int type = i == 3 ? NPY_INT64 : NPY_FLOAT64;
        PyArrayObject *arr = ms_py_checked_array(obj[i], names[i], type, 1, d);
        if (!arr || (type == NPY_FLOAT64 && ms_py_check_finite(arr, names[i])))
            goto fail;
        d[0] = PyArray_DIM(arr, 0);
        a[i] = PyArray_DATA(arr);
    }
    f = ms_py_new_array(1, d);
    lost = PyArray_ZEROS(1, d, NPY_INT64, 0);
    if (!f || !lost)
        goto fail;
    ms_tyre_forces((int)d[0], a[0], a[1], a[2], a[3], a[4], a[5], PyArray_DATA((PyArrayObject *)f),
                   PyArray_DATA((PyArrayObject *)lost));
    if (ms_py_check_result(f, "tyre_forces"))
        goto fail;
    result = PyTuple_Pack(2, f, lost);
fail:
    Py_XDECREF(f);
    Py_XDECREF(lost);
    return result;
}

PyDoc_STRVAR(profile_eval_doc,
             "profile_eval(z0, dz, samples, z) -> (r, dr)\n\n"
             "Cubic interpolation of profiles sampled at z0 + i dz [m] (samples (p, n), n >= 4,\n"
             "m) at stations z (m,) [m]: r (p, m) [m] and dr = dr/dz (p, m); outside the grid\n"
             "the end value is held.");

static PyObject *py_profile_eval(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *so, *zo, *r = NULL, *dr = NULL, *result = NULL;
    double *rb = NULL;
    double z0, dz;
    if (!PyArg_ParseTuple(args, "ddOO:profile_eval", &z0, &dz, &so, &zo))
        goto fail;
    if (!isfinite(z0) || !(dz > 0.0) || !isfinite(dz)) {
        PyErr_SetString(PyExc_ValueError, "z0 must be finite and dz > 0 (m)");
        goto fail;
    }
    npy_intp sd[2] = {-1, -1}, zd[1] = {-1};
    PyArrayObject *samples = ms_py_checked_array(so, "samples", NPY_FLOAT64, 2, sd);
    if (!samples || ms_py_check_finite(samples, "samples"))
        goto fail;
    PyArrayObject *z = ms_py_checked_array(zo, "z", NPY_FLOAT64, 1, zd);
    if (!z || ms_py_check_finite(z, "z"))
        goto fail;
    npy_intp np_ = PyArray_DIM(samples, 0), n = PyArray_DIM(samples, 1), m = PyArray_DIM(z, 0);
    if (np_ < 1 || n < 4) {
        PyErr_SetString(PyExc_ValueError, "samples must have >= 1 profile and >= 4 samples");
        goto fail;
    }
    npy_intp od[2] = {np_, m};
    r = ms_py_new_array(2, od);
    dr = ms_py_new_array(2, od);
    rb = PyMem_Malloc(2 * (size_t)np_ * sizeof(double));
    if (!r || !dr || !rb) {
        if (!rb)
            PyErr_NoMemory();
        goto fail;
    }
    ms_profile_grid g = {z0, dz, (int)n, (int)np_, PyArray_DATA(samples)};
    const double *zp = PyArray_DATA(z);
    double *ro = PyArray_DATA((PyArrayObject *)r), *dro = PyArray_DATA((PyArrayObject *)dr);
    Py_BEGIN_ALLOW_THREADS;
    for (npy_intp j = 0; j < m; ++j) {
        ms_profile_eval(&g, zp[j], rb, rb + np_);
        for (npy_intp p = 0; p < np_; ++p) {
            ro[p * m + j] = rb[p];
            dro[p * m + j] = rb[np_ + p];
        }
    }
    Py_END_ALLOW_THREADS;
    if (ms_py_check_result(r, "profile_eval") || ms_py_check_result(dr, "profile_eval"))
        goto fail;
    result = PyTuple_Pack(2, r, dr);
fail:
    PyMem_Free(rb);
    Py_XDECREF(r);
    Py_XDECREF(dr);
    return result;
}

/* ---- coupled time stepper ------------------------------------------------------------------ */

typedef struct {
    PyObject_HEAD ms_stepper *st;
    int nb, nv, nt, n_elem;
    int64_t n_front; /* entries of the speed profile, 0: constant speed */
    int busy;        /* set under the GIL while a run holds the stepper */
} StepperObject;

/* Every method and getter that touches the stepper's state refuses while a run holds it (the
 * run releases the GIL); Stepper.run takes the flag before anything that could run Python
 * code or release the GIL (allocations can run the garbage collector). */
static int stepper_in_use(const StepperObject *self)
{
    if (!self->busy)
        return 0;
    PyErr_SetString(PyExc_RuntimeError, "this Stepper is already running in another thread; "
                                        "use one Stepper per thread");
    return -1;
}

static const char *stepper_error_text(int status)
{
    switch (status) {
    case MS_STEP_NOMEM:
        return "out of memory";
    case MS_STEP_LAPACK:
        return "a factorisation failed (LAPACK info %d): the effective matrix is singular or "
               "not positive definite";
    case MS_STEP_BLOWUP:
        return "the solution blew up at step %d: the run is unstable (time step too large "
               "for the chosen integrator, or absurd parameters)";
    case MS_STEP_CYCLING:
        return "the set of tyres in contact did not settle at step %d";
    case MS_STEP_OUTPUT:
        return "internal error: the output is smaller than the run (%d)";
    case MS_STEP_NOT_OFF_BEAM:
        return "tyre %d is on the beam at t = 0: start the train on the approach "
               "(z < 0 for every tyre) or pass allow_on_beam=True";
    default:
        return "stepper error %d";
    }
}

static int set_stepper_error(const module_state *mst, int status, int detail)
{
    if (status == MS_STEP_NOMEM)
        PyErr_NoMemory();
    else if (status == MS_STEP_LAPACK)
        ms_py_singular_error(
            mst, "effective (coupled)", "singular or not positive definite", detail, 0,
            "the beam is a mechanism, a mass is missing or the time step is absurd");
    else
        PyErr_Format(PyExc_RuntimeError, stepper_error_text(status), detail);
    return -1;
}

/* RuntimeError naming the step, the time and the quantity that left the run guard's bounds
 * (non-finite, or a runaway past ms_blowup.bound), with the same facts as attributes step,
 * time [s], quantity (name), index, value and bound for the Python layer. */
static int set_blowup_error(const module_state *mst, const ms_stepper *st)
{
    static const char *const names[MS_Q_COUNT] = {
        "beam displacement",    "beam velocity",    "beam acceleration",
        "modal coordinate",     "modal velocity",   "modal acceleration",
        "vehicle displacement", "vehicle velocity", "vehicle acceleration"};
    static const char *const what[MS_Q_COUNT] = {"free DOF", "free DOF", "free DOF", "mode", "mode",
                                                 "mode",     "DOF",      "DOF",      "DOF"};
    ms_blowup b;
    ms_stepper_get_blowup(st, &b);
    const int q = b.quantity >= 0 && b.quantity < MS_Q_COUNT ? b.quantity : 0;
    char msg[512];
    PyOS_snprintf(msg, sizeof msg,
                  "the solution blew up at step %lld (t = %.6g s): %s (%s %d) = %.6g is %s "
                  "(guard bound |x| <= %.3g): the run is unstable (time step too large for the "
                  "chosen integrator, or absurd parameters)",
                  (long long)b.step, b.t, names[q], what[q], b.index, b.value,
                  isfinite(b.value) ? "a runaway" : "non-finite", b.bound);
    return ms_py_raise_with_attributes(mst->runaway_error, msg,
                                       Py_BuildValue("{sLsdsssisdsd}", "step", (long long)b.step,
                                                     "time", b.t, "quantity", names[q], "index",
                                                     b.index, "value", b.value, "bound", b.bound));
}

/* A checked float64 array with given dims whose values are all finite. */
static PyArrayObject *ms_py_finite_array(PyObject *obj, const char *name, int ndim,
                                         const npy_intp *dims)
{
    PyArrayObject *a = ms_py_checked_array(obj, name, NPY_FLOAT64, ndim, dims);
    if (!a || ms_py_check_finite(a, name))
        return NULL;
    return a;
}

static int positive_or_fail(double v, const char *name)
{
    if (!(v > 0.0) || !isfinite(v)) {
        PyErr_Format(PyExc_ValueError, "%s must be a finite positive number", name);
        return -1;
    }
    return 0;
}

/* ---- Stepper arguments: one table of the arrays, cross-array validators ----------------- */

/* Sizes the Stepper's arrays share, each bound by the first array that carries it. */
enum { SZ_NB, SZ_KD1, SZ_NE, SZ_NSEG, SZ_NV, SZ_NT, SZ_NL, SZ_NPROF, SZ_NSAMP, SZ_NMODE, SZ_COUNT };
#define SZ(k) (-1 - (k)) /* a dims entry naming a shared size; >= 0 is a fixed length */

/* The array arguments in keyword order of the table below (modes, omega2: modal only). */
enum {
    A_KB,
    A_MB,
    A_ES,
    A_EL,
    A_ED,
    A_ESEG,
    A_SEG,
    A_MV,
    A_KV,
    A_CV,
    A_FV,
    A_TYRE,
    A_TROW,
    A_LOAD,
    A_PROF,
    A_MODES,
    A_OMEGA2,
    A_COUNT
};

typedef struct {
    const char *name;
    int typenum; /* NPY_FLOAT64 (values must be finite) or NPY_INT64 */
    int ndim;
    npy_intp dims[2];
} array_spec;

static const array_spec stepper_arrays[A_COUNT] = {
    [A_KB] = {"Kb", NPY_FLOAT64, 2, {SZ(SZ_NB), SZ(SZ_KD1)}},
    [A_MB] = {"Mb", NPY_FLOAT64, 2, {SZ(SZ_NB), SZ(SZ_KD1)}},
    [A_ES] = {"elem_start", NPY_FLOAT64, 1, {SZ(SZ_NE)}},
    [A_EL] = {"elem_length", NPY_FLOAT64, 1, {SZ(SZ_NE)}},
    [A_ED] = {"elem_dofs", NPY_INT64, 2, {SZ(SZ_NE), MS_ELEM_NDOF}},
    [A_ESEG] = {"elem_seg", NPY_INT64, 1, {SZ(SZ_NE)}},
    [A_SEG] = {"seg_range", NPY_INT64, 2, {SZ(SZ_NSEG), 2}},
    [A_MV] = {"Mv", NPY_FLOAT64, 2, {SZ(SZ_NV), SZ(SZ_NV)}},
    [A_KV] = {"Kv", NPY_FLOAT64, 2, {SZ(SZ_NV), SZ(SZ_NV)}},
    [A_CV] = {"Cv", NPY_FLOAT64, 2, {SZ(SZ_NV), SZ(SZ_NV)}},
    [A_FV] = {"Fv", NPY_FLOAT64, 1, {SZ(SZ_NV)}},
    [A_TYRE] = {"tyre", NPY_FLOAT64, 2, {SZ(SZ_NT), MS_STEP_TYRE_NPROP}},
    [A_TROW] = {"tyre_row", NPY_FLOAT64, 2, {SZ(SZ_NT), SZ(SZ_NV)}},
    [A_LOAD] = {"load", NPY_FLOAT64, 2, {SZ(SZ_NL), MS_STEP_LOAD_NPROP}},
    [A_PROF] = {"prof", NPY_FLOAT64, 2, {SZ(SZ_NPROF), SZ(SZ_NSAMP)}},
    [A_MODES] = {"modes", NPY_FLOAT64, 2, {SZ(SZ_NMODE), SZ(SZ_NB)}},
    [A_OMEGA2] = {"omega2", NPY_FLOAT64, 1, {SZ(SZ_NMODE)}},
};

/* Converter loop over the table: arrays 0..count-1 checked (dtype, shape, contiguity,
 * finite values) into arr, the shared sizes bound on the way (size[] starts at -1). */
static int convert_arrays(PyObject *const obj[], int count, PyArrayObject *arr[],
                          npy_intp size[SZ_COUNT])
{
    for (int i = 0; i < count; ++i) {
        const array_spec *sp = &stepper_arrays[i];
        npy_intp dims[2];
        for (int a = 0; a < sp->ndim; ++a)
            dims[a] = sp->dims[a] >= 0 ? sp->dims[a] : size[-1 - sp->dims[a]];
        arr[i] = sp->typenum == NPY_FLOAT64
                     ? ms_py_finite_array(obj[i], sp->name, sp->ndim, dims)
                     : ms_py_checked_array(obj[i], sp->name, sp->typenum, sp->ndim, dims);
        if (!arr[i])
            return -1;
        for (int a = 0; a < sp->ndim; ++a)
            if (sp->dims[a] < 0 && size[-1 - sp->dims[a]] < 0)
                size[-1 - sp->dims[a]] = PyArray_DIM(arr[i], a);
    }
    return 0;
}

/* Cross-array: the band of Kb against elem_dofs, elements ordered along z without overlap. */
static int check_beam_tables(PyArrayObject *const arr[], const npy_intp size[])
{
    const npy_intp nb = size[SZ_NB], kd1 = size[SZ_KD1], ne = size[SZ_NE];
    if (nb < 1 || kd1 < 1 || kd1 > nb) {
        PyErr_SetString(PyExc_ValueError, "Kb must have shape (n, kd + 1), 1 <= kd + 1 <= n");
        return -1;
    }
    /* inside the band, not necessarily filling it: a reduced model (method window) couples
     * modal coordinates wider than any element */
    const int64_t elem_kd = ne < 1 ? -1 : ms_band_kd(ne, PyArray_DATA(arr[A_ED]), nb);
    if (elem_kd < 0 || elem_kd > kd1 - 1) {
        PyErr_SetString(PyExc_ValueError,
                        "elem_dofs must index [-1, n) and lie inside the band of Kb");
        return -1;
    }
    const double *est = PyArray_DATA(arr[A_ES]), *elen = PyArray_DATA(arr[A_EL]);
    for (npy_intp e = 0; e < ne; ++e) {
        if (!(elen[e] > 0.0) || (e > 0 && est[e] < est[e - 1] + elen[e - 1] * (1.0 - 1e-12))) {
            PyErr_Format(PyExc_ValueError,
                         "element %zd: lengths must be > 0 m and elements "
                         "ordered along z without overlap",
                         (Py_ssize_t)e);
            return -1;
        }
    }
    return 0;
}

/* Cross-array: the independent beams.  The seg_range rows tile the free DOFs [0, n) in
 * order (every DOF belongs to exactly one beam: the kernels read the per-beam blocks by
 * dof -> beam), elem_seg names a row, and each element's DOFs lie in its beam's range. */
static int check_segments(PyArrayObject *const arr[], const npy_intp size[])
{
    const npy_intp nb = size[SZ_NB], ne = size[SZ_NE], n_seg = size[SZ_NSEG];
    const int64_t *sr = PyArray_DATA(arr[A_SEG]), *es_idx = PyArray_DATA(arr[A_ESEG]);
    for (npy_intp s = 0; s < n_seg; ++s) {
        if (sr[2 * s] < 0 || sr[2 * s + 1] <= sr[2 * s] || sr[2 * s + 1] > nb) {
            PyErr_Format(PyExc_ValueError, "seg_range[%zd] must satisfy 0 <= first < end <= n",
                         (Py_ssize_t)s);
            return -1;
        }
        const int64_t expect = s == 0 ? 0 : sr[2 * s - 1];
        if (sr[2 * s] != expect || (s == n_seg - 1 && sr[2 * s + 1] != nb)) {
            PyErr_Format(PyExc_ValueError,
                         "seg_range must tile the free DOFs [0, %zd) in order: row %zd is "
                         "[%lld, %lld), expected to %s at %lld",
                         (Py_ssize_t)nb, (Py_ssize_t)s, (long long)sr[2 * s],
                         (long long)sr[2 * s + 1], sr[2 * s] != expect ? "start" : "end",
                         (long long)(sr[2 * s] != expect ? expect : nb));
            return -1;
        }
    }
    if (n_seg < 1) {
        PyErr_SetString(PyExc_ValueError, "seg_range needs at least one row");
        return -1;
    }
    for (npy_intp e = 0; e < ne; ++e) {
        if (es_idx[e] < 0 || es_idx[e] >= n_seg) {
            PyErr_Format(PyExc_ValueError, "elem_seg[%zd] must be in [0, %zd)", (Py_ssize_t)e,
                         (Py_ssize_t)n_seg);
            return -1;
        }
        const int64_t *dofs = (const int64_t *)PyArray_DATA(arr[A_ED]) + e * MS_ELEM_NDOF;
        for (int a = 0; a < MS_ELEM_NDOF; ++a) {
            if (dofs[a] >= 0 && (dofs[a] < sr[2 * es_idx[e]] || dofs[a] >= sr[2 * es_idx[e] + 1])) {
                PyErr_Format(PyExc_ValueError, "element %zd has a DOF outside its seg_range",
                             (Py_ssize_t)e);
                return -1;
            }
        }
    }
    return 0;
}

/* Cross-array: the tyre table against the profiles, the model size limits, the modes. */
static int check_train_tables(PyArrayObject *const arr[], const npy_intp size[], int modal)
{
    const npy_intp nt = size[SZ_NT], n_prof = size[SZ_NPROF];
    const double *tp = PyArray_DATA(arr[A_TYRE]);
    for (npy_intp i = 0; i < nt; ++i) {
        const double *t = tp + i * MS_STEP_TYRE_NPROP;
        if (t[MS_T_K] < 0.0 || t[MS_T_C] < 0.0 ||
            fabs(hypot(t[MS_T_NX], t[MS_T_NY]) - 1.0) > 1e-9 || t[MS_T_PROFILE] < -1.0 ||
            t[MS_T_PROFILE] >= (double)n_prof || t[MS_T_PROFILE] != floor(t[MS_T_PROFILE])) {
            PyErr_Format(PyExc_ValueError,
                         "tyre[%zd]: k, c must be >= 0, (nx, ny) a unit vector and profile an "
                         "index in [-1, %zd)",
                         (Py_ssize_t)i, (Py_ssize_t)n_prof);
            return -1;
        }
    }
    if (size[SZ_NB] > 20000 || size[SZ_NV] > 5000 || nt > 5000 || n_prof > 16) {
        PyErr_SetString(PyExc_ValueError, "model too large for the exact stepper "
                                          "(beam DOFs <= 20000, train DOFs and tyres <= 5000, "
                                          "profiles <= 16)");
        return -1;
    }
    if (!modal)
        return 0;
    const double *w2 = PyArray_DATA(arr[A_OMEGA2]);
    for (npy_intp k = 0; k < size[SZ_NMODE]; ++k)
        if (!(w2[k] > 0.0)) {
            PyErr_Format(PyExc_ValueError, "omega2[%zd] must be > 0 rad^2/s^2", (Py_ssize_t)k);
            return -1;
        }
    if (size[SZ_NMODE] < 1 || size[SZ_NMODE] > size[SZ_NB]) {
        PyErr_SetString(PyExc_ValueError, "modes must have shape (n_modes, n), 1 <= n_modes <= n");
        return -1;
    }
    return 0;
}

/* The scalar arguments of Stepper(). */
typedef struct {
    double a0, a1, prof_z0, prof_dz, dt, gamma, beta, speed, z_ref0;
    int quasi_static;
    int method, static_correction, max_iter, allow_on_beam, eager_inverse;
    double tol, alpha_m, alpha_f;
} stepper_scalars;

/* Options and integration parameters, with the profile table's sampling. */
static int check_scalars(const stepper_scalars *a, npy_intp n_prof, npy_intp n_samp, npy_intp nt)
{
    if (a->method < MS_METHOD_EXACT || a->method > MS_METHOD_PARTITIONED) {
        PyErr_SetString(PyExc_ValueError, "method must be 0 (exact), 1 (modal) or 2 (partitioned)");
        return -1;
    }
    if (!(a->tol > 0.0 && a->tol < 1.0) || a->max_iter < 1 || a->max_iter > 100000) {
        PyErr_SetString(PyExc_ValueError, "tol must be in (0, 1) and max_iter in [1, 100000]");
        return -1;
    }
    /* generalised alpha: stable for alpha_m <= alpha_f <= 1/2, gamma = 1/2 - alpha_m +
     * alpha_f, beta >= 1/4 + (alpha_f - alpha_m)/2 */
    const double am = a->alpha_m, af = a->alpha_f, gamma = a->gamma, beta = a->beta;
    const int genalpha = am != 0.0 || af != 0.0;
    if (!isfinite(am) || !isfinite(af) ||
        (genalpha &&
         !(am <= af && af <= 0.5 && am >= -1.0 && fabs(gamma - (0.5 - am + af)) < 1e-12 &&
           beta >= 0.25 + 0.5 * (af - am) - 1e-12 && beta <= 2.0))) {
        PyErr_SetString(PyExc_ValueError,
                        "generalised alpha needs -1 <= alpha_m <= alpha_f <= 1/2, gamma = 1/2 - "
                        "alpha_m + alpha_f and 1/4 + (alpha_f - alpha_m)/2 <= beta <= 2");
        return -1;
    }
    if (positive_or_fail(a->dt, "dt") || !isfinite(a->speed) || a->speed < 0.0 ||
        !isfinite(a->z_ref0) || (!genalpha && !(gamma >= 0.5 && gamma <= 1.0)) ||
        (!genalpha && !(beta >= 0.25 * (0.5 + gamma) * (0.5 + gamma) - 1e-12 && beta <= 0.5)) ||
        !isfinite(a->a0) || !isfinite(a->a1) || a->a0 < 0.0 || a->a1 < 0.0 ||
        !isfinite(a->prof_z0) ||
        (n_prof > 0 && (positive_or_fail(a->prof_dz, "prof_dz") || n_samp < 4))) {
        if (!PyErr_Occurred())
            PyErr_SetString(PyExc_ValueError,
                            "need speed >= 0 m/s, finite z_ref0 [m], Rayleigh a0, a1 >= 0, "
                            "Newmark 0.5 <= gamma <= 1 and (gamma + 1/2)^2 / 4 <= beta <= 1/2 "
                            "(unconditionally stable), and >= 4 profile samples");
        return -1;
    }
    if (a->quasi_static && nt > 0) {
        PyErr_SetString(PyExc_ValueError, "quasi_static runs take moving loads only, no tyres");
        return -1;
    }
    return 0;
}

static ms_stepper_desc stepper_desc(PyArrayObject *const arr[], const npy_intp size[],
                                    const stepper_scalars *a, const ms_section *sec)
{
    const int modal = a->method == MS_METHOD_MODAL;
    return (ms_stepper_desc){
        .nb = (int)size[SZ_NB],
        .kd = (int)(size[SZ_KD1] - 1),
        .n_elem = (int)size[SZ_NE],
        .Kb = PyArray_DATA(arr[A_KB]),
        .Mb = PyArray_DATA(arr[A_MB]),
        .a0 = a->a0,
        .a1 = a->a1,
        .elem_start = PyArray_DATA(arr[A_ES]),
        .elem_length = PyArray_DATA(arr[A_EL]),
        .elem_dofs = PyArray_DATA(arr[A_ED]),
        .elem_seg = PyArray_DATA(arr[A_ESEG]),
        .n_seg = (int)size[SZ_NSEG],
        .seg_range = PyArray_DATA(arr[A_SEG]),
        .section = sec,
        .nv = (int)size[SZ_NV],
        .Mv = PyArray_DATA(arr[A_MV]),
        .Kv = PyArray_DATA(arr[A_KV]),
        .Cv = PyArray_DATA(arr[A_CV]),
        .Fv = PyArray_DATA(arr[A_FV]),
        .nt = (int)size[SZ_NT],
        .tyre = PyArray_DATA(arr[A_TYRE]),
        .tyre_row = PyArray_DATA(arr[A_TROW]),
        .nl = (int)size[SZ_NL],
        .load = PyArray_DATA(arr[A_LOAD]),
        .profiles = {.z0 = a->prof_z0,
                     .dz = a->prof_dz,
                     .n = (int)size[SZ_NSAMP],
                     .n_prof = (int)size[SZ_NPROF],
                     .samples = PyArray_DATA(arr[A_PROF])},
        .dt = a->dt,
        .gamma = a->gamma,
        .beta = a->beta,
        .speed = a->speed,
        .z_ref0 = a->z_ref0,
        .quasi_static = a->quasi_static,
        .method = a->method,
        .n_modes = modal ? (int)size[SZ_NMODE] : 0,
        .modes = modal ? PyArray_DATA(arr[A_MODES]) : NULL,
        .omega2 = modal ? PyArray_DATA(arr[A_OMEGA2]) : NULL,
        .static_correction = a->static_correction,
        .tol = a->tol,
        .max_iter = a->max_iter,
        .alpha_m = a->alpha_m,
        .alpha_f = a->alpha_f,
        .allow_on_beam = a->allow_on_beam,
        .eager_inverse = a->eager_inverse,
    };
}

/* The optional speed profile (front travel [m] from 0, front speed [m/s] >= 0 at every
 * step, both float64 of one length >= 1, or both None) into *d (borrowed: args holds them). */
static int speed_profile(PyObject *o_front, PyObject *o_speed, ms_stepper_desc *d)
{
    if (o_front == Py_None && o_speed == Py_None)
        return 0;
    if (o_front == Py_None || o_speed == Py_None) {
        PyErr_SetString(PyExc_ValueError, "front and front_speed must be given together");
        return -1;
    }
    npy_intp any1[1] = {-1};
    PyArrayObject *fr = ms_py_finite_array(o_front, "front", 1, any1);
    if (!fr)
        return -1;
    npy_intp n[1] = {PyArray_DIM(fr, 0)};
    PyArrayObject *fs = ms_py_finite_array(o_speed, "front_speed", 1, n);
    if (!fs)
        return -1;
    const double *x = PyArray_DATA(fr), *v = PyArray_DATA(fs);
    if (n[0] < 1 || x[0] != 0.0) {
        PyErr_SetString(PyExc_ValueError, "front must have length >= 1 and start at 0 m");
        return -1;
    }
    for (npy_intp k = 0; k < n[0]; ++k)
        if (v[k] < 0.0) {
            char got[32];
            PyOS_snprintf(got, sizeof got, "%g", v[k]);
            PyErr_Format(PyExc_ValueError, "front_speed[%zd] = %s m/s must be >= 0", (Py_ssize_t)k,
                         got);
            return -1;
        }
    d->n_front = (int64_t)n[0];
    d->front = x;
    d->front_speed = v;
    return 0;
}

/* The optional bearing dashpots (cd_index int64 (n_cd, 2): row, col of the lower entries;
 * cd_val float64 (n_cd,) finite, >= 0 on the diagonal; both given or both None) into *d
 * (borrowed: args holds them).  Every entry must satisfy 0 <= col <= row < n, lie in the
 * band (row - col <= kd) and in one independent beam (seg_range row); the modal method
 * refuses a non-empty C_d (it is not diagonal in the modes). */
static int bearing_dashpots(PyObject *o_idx, PyObject *o_val, PyArrayObject *const arr[],
                            const npy_intp size[], int method, ms_stepper_desc *d)
{
    if (o_idx == Py_None && o_val == Py_None)
        return 0;
    if (o_idx == Py_None || o_val == Py_None) {
        PyErr_SetString(PyExc_ValueError, "cd_index and cd_val must be given together");
        return -1;
    }
    npy_intp any2[2] = {-1, 2};
    PyArrayObject *ix = ms_py_checked_array(o_idx, "cd_index", NPY_INT64, 2, any2);
    if (!ix)
        return -1;
    npy_intp n[1] = {PyArray_DIM(ix, 0)};
    PyArrayObject *va = ms_py_finite_array(o_val, "cd_val", 1, n);
    if (!va)
        return -1;
    const npy_intp nb = size[SZ_NB], kd = size[SZ_KD1] - 1, n_seg = size[SZ_NSEG];
    if (n[0] > nb * (kd + 1)) {
        PyErr_SetString(PyExc_ValueError, "cd_index has more rows than the band has entries");
        return -1;
    }
    if (n[0] > 0 && method == MS_METHOD_MODAL) {
        PyErr_SetString(PyExc_ValueError,
                        "bearing dashpots (cd_index, cd_val) are not supported by method 1 "
                        "(modal): they are not diagonal in the modes");
        return -1;
    }
    const int64_t *ij = PyArray_DATA(ix), *sr = PyArray_DATA(arr[A_SEG]);
    const double *v = PyArray_DATA(va);
    for (npy_intp e = 0; e < n[0]; ++e) {
        const int64_t r = ij[2 * e], c = ij[2 * e + 1];
        int64_t sr_r = -1, sr_c = -1;
        for (npy_intp s = 0; s < n_seg; ++s) {
            if (sr[2 * s] <= r && r < sr[2 * s + 1])
                sr_r = s;
            if (sr[2 * s] <= c && c < sr[2 * s + 1])
                sr_c = s;
        }
        if (c < 0 || r < c || r >= nb || r - c > kd || sr_r != sr_c || (r == c && v[e] < 0.0)) {
            PyErr_Format(PyExc_ValueError,
                         "cd_index[%zd] = (%lld, %lld) must satisfy 0 <= col <= row < %zd, "
                         "row - col <= kd = %zd and lie in one seg_range row, with cd_val >= 0 "
                         "on the diagonal",
                         (Py_ssize_t)e, (long long)r, (long long)c, (Py_ssize_t)nb, (Py_ssize_t)kd);
            return -1;
        }
    }
    d->n_cd = (int)n[0];
    d->cd_index = ij;
    d->cd_val = v;
    return 0;
}

static PyObject *Stepper_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"Kb",
                             "Mb",
                             "a0",
                             "a1",
                             "elem_start",
                             "elem_length",
                             "elem_dofs",
                             "elem_seg",
                             "seg_range",
                             "props",
                             "lines",
                             "Mv",
                             "Kv",
                             "Cv",
                             "Fv",
                             "tyre",
                             "tyre_row",
                             "load",
                             "prof_z0",
                             "prof_dz",
                             "prof",
                             "dt",
                             "gamma",
                             "beta",
                             "speed",
                             "z_ref0",
                             "quasi_static",
                             "method",
                             "modes",
                             "omega2",
                             "static_correction",
                             "tol",
                             "max_iter",
                             "alpha_m",
                             "alpha_f",
                             "allow_on_beam",
                             "front",
                             "front_speed",
                             "eager_inverse",
                             "cd_index",
                             "cd_val",
                             NULL};
    PyObject *o[A_COUNT] = {[A_MODES] = Py_None, [A_OMEGA2] = Py_None}, *o_props, *o_lines;
    PyObject *o_front = Py_None, *o_front_speed = Py_None, *o_cd_index = Py_None,
             *o_cd_val = Py_None;
    /* options (csrc/stepper.h): keyword-only, defaults give the exact Newmark stepper */
    stepper_scalars a = {
        .method = MS_METHOD_EXACT, .static_correction = 1, .max_iter = 50, .tol = 1e-10};
    PyArrayObject *arr[A_COUNT] = {NULL};
    npy_intp size[SZ_COUNT];
    ms_section sec;
    if (!PyArg_ParseTupleAndKeywords(
            args, kwds, "OOddOOOOOOOOOOOOOOddOdddddp|$iOOpdiddpOOpOO:Stepper", kwlist, &o[A_KB],
            &o[A_MB], &a.a0, &a.a1, &o[A_ES], &o[A_EL], &o[A_ED], &o[A_ESEG], &o[A_SEG], &o_props,
            &o_lines, &o[A_MV], &o[A_KV], &o[A_CV], &o[A_FV], &o[A_TYRE], &o[A_TROW], &o[A_LOAD],
            &a.prof_z0, &a.prof_dz, &o[A_PROF], &a.dt, &a.gamma, &a.beta, &a.speed, &a.z_ref0,
            &a.quasi_static, &a.method, &o[A_MODES], &o[A_OMEGA2], &a.static_correction, &a.tol,
            &a.max_iter, &a.alpha_m, &a.alpha_f, &a.allow_on_beam, &o_front, &o_front_speed,
            &a.eager_inverse, &o_cd_index, &o_cd_val))
        return NULL;
    for (int k = 0; k < SZ_COUNT; ++k)
        size[k] = -1;
    const int modal = a.method == MS_METHOD_MODAL;
    if (check_scalars(&a, 0, 0, 0) || ms_py_section_from_args(o_props, o_lines, &sec) ||
        convert_arrays(o, modal ? A_COUNT : A_MODES, arr, size) || check_beam_tables(arr, size) ||
        check_segments(arr, size) || check_train_tables(arr, size, modal) ||
        check_scalars(&a, size[SZ_NPROF], size[SZ_NSAMP], size[SZ_NT]))
        return NULL;
    ms_stepper_desc d = stepper_desc(arr, size, &a, &sec);
    if (speed_profile(o_front, o_front_speed, &d) ||
        bearing_dashpots(o_cd_index, o_cd_val, arr, size, a.method, &d))
        return NULL;
    module_state *mst = (module_state *)PyType_GetModuleState(type);
    if (!mst)
        return NULL;
    StepperObject *self = (StepperObject *)type->tp_alloc(type, 0);
    if (!self)
        return NULL;
    self->nb = d.nb;
    self->nv = d.nv;
    self->nt = d.nt;
    self->n_elem = d.n_elem;
    self->n_front = d.front ? d.n_front : 0;
    int status, detail = 0;
    Py_BEGIN_ALLOW_THREADS;
    status = ms_stepper_create(&d, &mst->lapack, &self->st, &detail);
    Py_END_ALLOW_THREADS;
    if (status != MS_STEP_OK) {
        set_stepper_error(mst, status, detail);
        Py_DECREF(self);
        return NULL;
    }
    return (PyObject *)self;
}

static void Stepper_dealloc(StepperObject *self)
{
    PyTypeObject *tp = Py_TYPE(self);
    ms_stepper_free(self->st);
    tp->tp_free((PyObject *)self);
    Py_DECREF(tp);
}

PyDoc_STRVAR(stepper_run_doc,
             "run(n_steps, decimate, beam_elem, beam_row, beam_src, veh_row, veh_src,\n"
             "    tyre_forces) -> dict\n\n"
             "Advance n_steps time steps; outputs every `decimate` steps (the entry state\n"
             "first; a beam probe with element -1 - d reads free DOF d times beam_row[0]):\n"
             "first): 'time' [s], 'beam' (n_out, n_beam), 'vehicle' (n_out, n_veh), 'forces'\n"
             "(n_out, n_tyre) [N], 'loss_count' and 'tension_count' (n_tyre,).");

/* The probe arrays of Stepper.run, checked against the stepper (borrowed: args holds them
 * for the whole call).  Fills the probe fields of *out; returns -1 with an exception. */
static int run_probes(const StepperObject *self, PyObject *const o[5], ms_stepper_output *out)
{
    npy_intp any1[1] = {-1};
    PyArrayObject *be = ms_py_checked_array(o[0], "beam_elem", NPY_INT64, 1, any1);
    if (!be)
        return -1;
    npy_intp np_b = PyArray_DIM(be, 0), brd[2] = {np_b, MS_ELEM_NDOF}, bsd[1] = {np_b};
    PyArrayObject *br = ms_py_finite_array(o[1], "beam_row", 2, brd);
    PyArrayObject *bs = br ? ms_py_checked_array(o[2], "beam_src", NPY_INT64, 1, bsd) : NULL;
    npy_intp vrd[2] = {-1, self->nv};
    PyArrayObject *vr = bs ? ms_py_finite_array(o[3], "veh_row", 2, vrd) : NULL;
    if (!vr)
        return -1;
    npy_intp np_v = PyArray_DIM(vr, 0), vsd[1] = {np_v};
    PyArrayObject *vs = ms_py_checked_array(o[4], "veh_src", NPY_INT64, 1, vsd);
    if (!vs)
        return -1;
    const int64_t *bel = PyArray_DATA(be), *bsrc = PyArray_DATA(bs), *vsrc = PyArray_DATA(vs);
    for (npy_intp p = 0; p < np_b; ++p) {
        if (bel[p] < -(int64_t)self->nb || bel[p] >= self->n_elem || bsrc[p] < 0 || bsrc[p] > 2) {
            PyErr_Format(PyExc_ValueError,
                         "beam probe %zd: element must be in [0, %d) (or -1 - dof for a free "
                         "DOF, dof < %d) and source in {0, 1, 2}",
                         (Py_ssize_t)p, self->n_elem, self->nb);
            return -1;
        }
    }
    for (npy_intp p = 0; p < np_v; ++p) {
        if (vsrc[p] < 0 || vsrc[p] > 2) {
            PyErr_Format(PyExc_ValueError, "vehicle probe %zd: source must be in {0, 1, 2}",
                         (Py_ssize_t)p);
            return -1;
        }
    }
    out->n_beam = (int)np_b;
    out->beam_elem = bel;
    out->beam_row = PyArray_DATA(br);
    out->beam_src = bsrc;
    out->n_veh = (int)np_v;
    out->veh_row = PyArray_DATA(vr);
    out->veh_src = vsrc;
    return 0;
}

static PyObject *Stepper_run(StepperObject *self, PyObject *args)
{
    Py_ssize_t n_steps, decimate;
    PyObject *o[5], *result = NULL;
    int tyre_forces;
    PyObject *time = NULL, *bout = NULL, *vout = NULL, *fout = NULL, *loss = NULL, *tens = NULL;
    const module_state *mst = PyType_GetModuleState(Py_TYPE(self));
    if (!mst || !PyArg_ParseTuple(args, "nnOOOOOp:run", &n_steps, &decimate, &o[0], &o[1], &o[2],
                                  &o[3], &o[4], &tyre_forces))
        return NULL;
    if (n_steps < 0 || n_steps > (Py_ssize_t)1 << 40 || decimate < 1) {
        PyErr_SetString(PyExc_ValueError, "n_steps must be >= 0 and decimate >= 1");
        return NULL;
    }
    if (stepper_in_use(self))
        return NULL;
    if (self->n_front > 0 && ms_stepper_steps(self->st) + n_steps > self->n_front - 1) {
        PyErr_Format(PyExc_ValueError,
                     "n_steps = %zd runs past the speed profile: front has %lld entries and "
                     "%lld steps are taken",
                     n_steps, (long long)self->n_front, (long long)ms_stepper_steps(self->st));
        return NULL;
    }
    ms_stepper_output out = {.decimate = decimate, .tyre_forces = tyre_forces};
    if (run_probes(self, o, &out))
        return NULL;
    /* one size for the arrays and the kernel: rows = n_steps / decimate + 1 */
    const npy_intp n_out = (npy_intp)ms_stepper_output_rows(n_steps, decimate);
    if ((double)n_out * (double)(out.n_beam + out.n_veh + (tyre_forces ? self->nt : 0)) > 4e9) {
        PyErr_SetString(PyExc_MemoryError, "requested output exceeds 4e9 values: decimate "
                                           "or request fewer channels");
        return NULL;
    }
    self->busy = 1; /* before the first allocation: nothing else may enter from here */
    npy_intp td[1] = {n_out}, bo[2] = {n_out, out.n_beam}, vo[2] = {n_out, out.n_veh},
             fo[2] = {n_out, tyre_forces ? self->nt : 0}, nd[1] = {self->nt};
    time = ms_py_new_array(1, td);
    bout = time ? ms_py_new_array(2, bo) : NULL;
    vout = bout ? ms_py_new_array(2, vo) : NULL;
    fout = vout ? ms_py_new_array(2, fo) : NULL;
    loss = fout ? PyArray_ZEROS(1, nd, NPY_INT64, 0) : NULL;
    tens = loss ? PyArray_ZEROS(1, nd, NPY_INT64, 0) : NULL;
    if (!tens)
        goto fail;
    out.n_out = n_out;
    out.time = PyArray_DATA((PyArrayObject *)time);
    out.beam_out = PyArray_DATA((PyArrayObject *)bout);
    out.veh_out = PyArray_DATA((PyArrayObject *)vout);
    out.force_out = PyArray_DATA((PyArrayObject *)fout);
    out.loss_count = PyArray_DATA((PyArrayObject *)loss);
    out.tension_count = PyArray_DATA((PyArrayObject *)tens);
    int status, detail = 0;
    Py_BEGIN_ALLOW_THREADS;
    status = ms_stepper_run(self->st, n_steps, &out, &detail);
    Py_END_ALLOW_THREADS;
    if (status == MS_STEP_BLOWUP) {
        set_blowup_error(mst, self->st);
        goto fail;
    }
    if (status != MS_STEP_OK) {
        set_stepper_error(mst, status, detail);
        goto fail;
    }
    if (ms_py_check_result(time, "Stepper.run") || ms_py_check_result(bout, "Stepper.run") ||
        ms_py_check_result(vout, "Stepper.run") || ms_py_check_result(fout, "Stepper.run"))
        goto fail;
    result = Py_BuildValue("{sOsOsOsOsOsO}", "time", time, "beam", bout, "vehicle", vout, "forces",
                           fout, "loss_count", loss, "tension_count", tens);
fail:
    self->busy = 0;
    Py_XDECREF(time);
    Py_XDECREF(bout);
    Py_XDECREF(vout);
    Py_XDECREF(fout);
    Py_XDECREF(loss);
    Py_XDECREF(tens);
    return result;
}

PyDoc_STRVAR(stepper_state_doc, "state() -> (qb, vb, ab, qv, vv, av, f): the current state.");

static PyObject *Stepper_state(StepperObject *self, PyObject *Py_UNUSED(ignored))
{
    npy_intp b[1] = {self->nb}, v[1] = {self->nv}, t[1] = {self->nt};
    PyObject *a[7] = {NULL}, *result = NULL;
    const npy_intp *dims[7] = {b, b, b, v, v, v, t};
    if (stepper_in_use(self))
        return NULL;
    for (int i = 0; i < 7; ++i)
        if (!(a[i] = ms_py_new_array(1, dims[i])))
            goto fail;
    /* again after the allocations (they can run the garbage collector, whose finalizers may
     * release the GIL): no Python code runs between this check and the read */
    if (stepper_in_use(self))
        goto fail;
    ms_stepper_state(self->st, PyArray_DATA((PyArrayObject *)a[0]),
                     PyArray_DATA((PyArrayObject *)a[1]), PyArray_DATA((PyArrayObject *)a[2]),
                     PyArray_DATA((PyArrayObject *)a[3]), PyArray_DATA((PyArrayObject *)a[4]),
                     PyArray_DATA((PyArrayObject *)a[5]), PyArray_DATA((PyArrayObject *)a[6]));
    result = PyTuple_Pack(7, a[0], a[1], a[2], a[3], a[4], a[5], a[6]);
fail:
    for (int i = 0; i < 7; ++i)
        Py_XDECREF(a[i]);
    return result;
}

PyDoc_STRVAR(stepper_stats_doc,
             "stats() -> dict: partitioned-iteration statistics over the steps with tyres on the\n"
             "beam: 'steps', 'iterations' (total),\n"
             "'max_iterations' (in one step), 'unconverged' (steps that hit max_iter) and\n"
             "'max_residual' (largest final relative force change); zeros for other methods.");

static PyObject *Stepper_stats(StepperObject *self, PyObject *Py_UNUSED(ignored))
{
    ms_stepper_stats s;
    if (stepper_in_use(self))
        return NULL;
    ms_stepper_get_stats(self->st, &s);
    return Py_BuildValue("{sLsLsLsLsd}", "steps", (long long)s.steps, "iterations",
                         (long long)s.iterations, "max_iterations", (long long)s.max_iterations,
                         "unconverged", (long long)s.unconverged, "max_residual", s.max_residual);
}

PyDoc_STRVAR(
    stepper_set_velocity_doc,
    "set_velocity(vb, vv): replace the beam (n,) and train (nv,) velocities [m/s, rad/s];\n"
    "displacements and accelerations stay (release from a perturbed state).");

static PyObject *Stepper_set_velocity(StepperObject *self, PyObject *args)
{
    PyObject *o_vb, *o_vv;
    if (!PyArg_ParseTuple(args, "OO:set_velocity", &o_vb, &o_vv))
        return NULL;
    if (stepper_in_use(self))
        return NULL;
    npy_intp bd[1] = {self->nb}, vd[1] = {self->nv};
    PyArrayObject *vb = ms_py_finite_array(o_vb, "vb", 1, bd);
    PyArrayObject *vv = vb ? ms_py_finite_array(o_vv, "vv", 1, vd) : NULL;
    if (!vv)
        return NULL;
    ms_stepper_set_velocity(self->st, PyArray_DATA(vb), PyArray_DATA(vv));
    Py_RETURN_NONE;
}

PyDoc_STRVAR(stepper_active_doc,
             "active() -> int64 (nt,): 1 for a tyre in contact, 0 for one that lost it.");

static PyObject *Stepper_active(StepperObject *self, PyObject *Py_UNUSED(ignored))
{
    npy_intp d[1] = {self->nt};
    if (stepper_in_use(self))
        return NULL;
    PyObject *a = PyArray_ZEROS(1, d, NPY_INT64, 0);
    if (!a)
        return NULL;
    if (stepper_in_use(self)) { /* the allocation may have run Python code */
        Py_DECREF(a);
        return NULL;
    }
    ms_stepper_active(self->st, PyArray_DATA((PyArrayObject *)a));
    return a;
}

PyDoc_STRVAR(stepper_set_state_doc,
             "set_state(t, k_done, qb, vb, ab, qv, vv, av, f, active): replace the whole state by\n"
             "that of step k_done at time t [s] of another stepper of the same run (beam q, v, a\n"
             "(n,) [m, rad, /s, /s^2], train q, v, a (nv,), tyre forces (nt,) [N], contact flags\n"
             "(nt,) int64 0/1).  Exact Newmark steppers only.");

static PyObject *Stepper_set_state(StepperObject *self, PyObject *args)
{
    double t;
    long long k_done;
    PyObject *o[8];
    PyArrayObject *a[8] = {NULL};
    static const char *names[8] = {"qb", "vb", "ab", "qv", "vv", "av", "f", "active"};
    if (!PyArg_ParseTuple(args, "dLOOOOOOOO:set_state", &t, &k_done, &o[0], &o[1], &o[2], &o[3],
                          &o[4], &o[5], &o[6], &o[7]))
        return NULL;
    if (stepper_in_use(self))
        return NULL;
    if (!ms_stepper_state_settable(self->st)) {
        PyErr_SetString(PyExc_ValueError, "set_state: only an exact Newmark stepper (method "
                                          "exact, no generalised-alpha, not quasi-static) "
                                          "takes another stepper's state");
        return NULL;
    }
    if (!isfinite(t) || t < 0.0) {
        PyErr_SetString(PyExc_ValueError, "set_state: t must be finite and >= 0 [s]");
        return NULL;
    }
    /* at most 2^62: the step counter k_done + 1 (and + n_steps <= 2^40 of a run) must not
     * overflow int64 (the constructor starts it at 0, so no run reaches that) */
    if (k_done < 0 || k_done > (1LL << 62) || (self->n_front > 0 && k_done >= self->n_front)) {
        PyErr_Format(PyExc_ValueError,
                     "set_state: k_done must be in [0, 2^62] and, under a speed profile, below "
                     "its %lld steps, got %lld",
                     (long long)self->n_front, k_done);
        return NULL;
    }
    npy_intp nb[1] = {self->nb}, nv[1] = {self->nv}, nt[1] = {self->nt};
    const npy_intp *dims[8] = {nb, nb, nb, nv, nv, nv, nt, nt};
    for (int i = 0; i < 7; ++i)
        if (!(a[i] = ms_py_finite_array(o[i], names[i], 1, dims[i])))
            return NULL;
    if (!(a[7] = ms_py_checked_array(o[7], names[7], NPY_INT64, 1, dims[7])))
        return NULL;
    const int64_t *act = PyArray_DATA(a[7]);
    for (npy_intp i = 0; i < self->nt; ++i)
        if (act[i] != 0 && act[i] != 1) {
            PyErr_Format(PyExc_ValueError, "set_state: active[%zd] must be 0 or 1, got %lld",
                         (Py_ssize_t)i, (long long)act[i]);
            return NULL;
        }
    int detail = 0;
    const int status =
        ms_stepper_set_state(self->st, t, (int64_t)k_done, PyArray_DATA(a[0]), PyArray_DATA(a[1]),
                             PyArray_DATA(a[2]), PyArray_DATA(a[3]), PyArray_DATA(a[4]),
                             PyArray_DATA(a[5]), PyArray_DATA(a[6]), act, &detail);
    if (status != MS_STEP_OK) {
        set_stepper_error(PyType_GetModuleState(Py_TYPE(self)), status, detail);
        return NULL;
    }
    Py_RETURN_NONE;
}

static PyObject *Stepper_get_time(StepperObject *self, void *Py_UNUSED(closure))
{
    if (stepper_in_use(self))
        return NULL;
    return PyFloat_FromDouble(ms_stepper_time(self->st));
}

static PyMethodDef Stepper_methods[] = {
    {"run", (PyCFunction)Stepper_run, METH_VARARGS, stepper_run_doc},
    {"state", (PyCFunction)Stepper_state, METH_NOARGS, stepper_state_doc},
    {"stats", (PyCFunction)Stepper_stats, METH_NOARGS, stepper_stats_doc},
    {"set_velocity", (PyCFunction)Stepper_set_velocity, METH_VARARGS, stepper_set_velocity_doc},
    {"active", (PyCFunction)Stepper_active, METH_NOARGS, stepper_active_doc},
    {"set_state", (PyCFunction)Stepper_set_state, METH_VARARGS, stepper_set_state_doc},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Stepper_getset[] = {
    {"time", (getter)Stepper_get_time, NULL, "current time [s]", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

PyDoc_STRVAR(stepper_doc, "Stepper(**model): coupled train-beam Newmark stepper (csrc/stepper.h).");

static PyType_Slot Stepper_slots[] = {
    {Py_tp_new, Stepper_new},         {Py_tp_dealloc, Stepper_dealloc},
    {Py_tp_methods, Stepper_methods}, {Py_tp_getset, Stepper_getset},
    {Py_tp_doc, (void *)stepper_doc}, {0, NULL},
};

static PyType_Spec Stepper_spec = {
    .name = "monoslip._core.Stepper",
    .basicsize = sizeof(StepperObject),
    .flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE,
    .slots = Stepper_slots,
};

PyDoc_STRVAR(field_rows_doc,
             "field_rows(props, lines, length, xi) -> R\n\n"
             "Rows (14 + n_lines, 34) that map element DOFs to the element_fields values at\n"
             "local coordinate xi in [-1, 1] of an element of the given length [m].");

static PyObject *py_field_rows(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *props, *lines;
    double length, xi;
    ms_section s;
    if (!PyArg_ParseTuple(args, "OOdd:field_rows", &props, &lines, &length, &xi))
        return NULL;
    if (ms_py_section_from_args(props, lines, &s))
        return NULL;
    if (!(length > 0.0) || !isfinite(length) || !(xi >= -1.0 && xi <= 1.0)) {
        PyErr_SetString(PyExc_ValueError, "length must be > 0 m and xi in [-1, 1]");
        return NULL;
    }
    npy_intp dims[2] = {MS_NFIELD_BASE + s.n_lines, MS_ELEM_NDOF};
    PyObject *out = ms_py_new_array(2, dims);
    if (!out)
        return NULL;
    ms_element_field_rows(&s, length, xi, PyArray_DATA((PyArrayObject *)out));
    if (ms_py_check_result(out, "field_rows"))
        Py_CLEAR(out);
    return out;
}

PyDoc_STRVAR(rayleigh_dd_doc,
             "rayleigh_dd(Kb, Mb, x) -> (lam, r)\n\n"
             "Rayleigh quotient x^T K x / x^T M x and residual K x - lam M x with compensated\n"
             "(double-double) products; Kb, Mb lower band storage (n, kd + 1), x (n,).");

static PyObject *py_rayleigh_dd(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *kb_obj, *mb_obj, *x_obj, *result = NULL;
    PyArrayObject *r = NULL;
    if (!PyArg_ParseTuple(args, "OOO:rayleigh_dd", &kb_obj, &mb_obj, &x_obj))
        goto fail;
    npy_intp kdims[2] = {-1, -1};
    PyArrayObject *kb = ms_py_finite_array(kb_obj, "Kb", 2, kdims);
    if (!kb)
        goto fail;
    npy_intp n = PyArray_DIM(kb, 0), kd1 = PyArray_DIM(kb, 1);
    if (n < 1 || kd1 < 1 || kd1 > n) {
        PyErr_SetString(PyExc_ValueError, "Kb must have shape (n, kd + 1) with 1 <= kd + 1 <= n");
        goto fail;
    }
    npy_intp mdims[2] = {n, kd1}, xdims[1] = {n};
    PyArrayObject *mb = ms_py_finite_array(mb_obj, "Mb", 2, mdims);
    PyArrayObject *x = mb ? ms_py_finite_array(x_obj, "x", 1, xdims) : NULL;
    if (!x)
        goto fail;
    r = (PyArrayObject *)PyArray_SimpleNew(1, xdims, NPY_FLOAT64);
    if (!r)
        goto fail;
    double lam = 0.0;
    int status;
    Py_BEGIN_ALLOW_THREADS;
    status = ms_rayleigh_dd((int)n, (int)(kd1 - 1), PyArray_DATA(kb), PyArray_DATA(mb),
                            PyArray_DATA(x), &lam, PyArray_DATA(r));
    Py_END_ALLOW_THREADS;
    if (status != 0) {
        PyErr_NoMemory();
        goto fail;
    }
    if (!isfinite(lam)) {
        PyErr_SetString(PyExc_ArithmeticError, "rayleigh_dd: x^T M x is zero or not finite");
        goto fail;
    }
    if (ms_py_check_result((PyObject *)r, "rayleigh_dd"))
        goto fail;
    result = Py_BuildValue("(dO)", lam, (PyObject *)r);
fail:
    Py_XDECREF(r);
    return result;
}

static PyMethodDef core_methods[] = {
    {"field_rows", py_field_rows, METH_VARARGS, field_rows_doc},
    {"shape_rows", py_shape_rows, METH_VARARGS, shape_rows_doc},
    {"element_matrices", py_element_matrices, METH_VARARGS, element_matrices_doc},
    {"pier_matrices", py_pier_matrices, METH_VARARGS, pier_matrices_doc},
    {"assemble", py_assemble, METH_VARARGS, assemble_doc},
    {"band_solve", py_band_solve_entry, METH_VARARGS, band_solve_doc},
    {"eig_banded", py_eig_banded, METH_VARARGS, eig_banded_doc},
    {"eig_dense", py_eig_dense, METH_VARARGS, eig_dense_doc},
    {"rayleigh_dd", py_rayleigh_dd, METH_VARARGS, rayleigh_dd_doc},
    {"element_fields", py_element_fields, METH_VARARGS, element_fields_doc},
    /* vehicle, contact, irregularity */
    {"vehicle_matrices", py_vehicle_matrices, METH_VARARGS, vehicle_matrices_doc},
    {"contact_beam_rows", py_contact_beam_rows, METH_VARARGS, contact_beam_rows_doc},
    {"contact_beam_rows_batch", py_contact_beam_rows_batch, METH_VARARGS,
     contact_beam_rows_batch_doc},
    {"tyre_forces", py_tyre_forces, METH_VARARGS, tyre_forces_doc},
    {"profile_eval", py_profile_eval, METH_VARARGS, profile_eval_doc},
    {NULL, NULL, 0, NULL},
};

/* ---- module initialisation --------------------------------------------------------------- */

/* The function pointer of routine `name` from SciPy's scipy.linalg.cython_<library>. */
static void *capsule_pointer(const char *library, const char *name)
{
    void *ptr = NULL;
    PyObject *mod = PyImport_ImportModule(library);
    PyObject *capi = mod ? PyObject_GetAttrString(mod, "__pyx_capi__") : NULL;
    if (!capi)
        goto fail;
    PyObject *cap = PyDict_GetItemString(capi, name); /* borrowed */
    if (!cap || !PyCapsule_CheckExact(cap)) {
        PyErr_Format(PyExc_ImportError, "%s lacks %s", library, name);
        goto fail;
    }
    ptr = PyCapsule_GetPointer(cap, PyCapsule_GetName(cap));
fail:
    Py_XDECREF(capi);
    Py_XDECREF(mod);
    return ptr;
}

/* The table of lapack.h, entry by entry from MS_LAPACK_TABLE. */
static int fill_lapack(ms_lapack *la)
{
    void *p;
#define MS_LAPACK_FILL(name, library)                                                              \
    if (!(p = capsule_pointer("scipy.linalg.cython_" #library, #name)))                            \
        return -1;                                                                                 \
    la->name = (ms_##name##_fn)p;
    MS_LAPACK_TABLE(MS_LAPACK_FILL)
#undef MS_LAPACK_FILL
    return 0;
}

/* _core._lapack_names: ((routine, SciPy module), ...) in table order, for the Python side. */
static int add_lapack_names(PyObject *module)
{
#define MS_LAPACK_NAME(name, library) {#name, "scipy.linalg.cython_" #library},
    static const char *const names[][2] = {MS_LAPACK_TABLE(MS_LAPACK_NAME)};
#undef MS_LAPACK_NAME
    const Py_ssize_t n = (Py_ssize_t)(sizeof(names) / sizeof(names[0]));
    PyObject *t = PyTuple_New(n);
    for (Py_ssize_t i = 0; t && i < n; ++i) {
        PyObject *pair = Py_BuildValue("(ss)", names[i][0], names[i][1]);
        if (!pair) {
            Py_CLEAR(t);
            break;
        }
        PyTuple_SET_ITEM(t, i, pair); /* steals */
    }
    if (!t)
        return -1;
    const int added = PyModule_AddObjectRef(module, "_lapack_names", t);
    Py_DECREF(t);
    return added;
}

static int core_exec(PyObject *module)
{
    if (PyArray_ImportNumPyAPI() < 0)
        return -1;
    module_state *st = get_state(module);
    memset(st, 0, sizeof(*st));
    if (fill_lapack(&st->lapack) != 0 || add_lapack_names(module) != 0)
        return -1;
    st->singular_error = PyErr_NewExceptionWithDoc(
        "monoslip._core.SingularMatrixError",
        "A matrix factorisation met a zero or negative pivot.\n\nAttributes: matrix (which "
        "matrix: 'stiffness', 'mass', 'effective (coupled)'), pivot (1-based LAPACK pivot).",
        PyExc_ArithmeticError, NULL);
    st->eigen_error = PyErr_NewExceptionWithDoc(
        "monoslip._core.EigenproblemError",
        "The generalised eigensolver did not deliver the requested modes.\n\nAttribute: mode "
        "(1-based index of the first mode whose eigenvector failed to converge; 0 when fewer "
        "modes than requested were found).",
        PyExc_ArithmeticError, NULL);
    st->runaway_error = PyErr_NewExceptionWithDoc(
        "monoslip._core.RunawayError",
        "A time-history run blew up.\n\nAttributes: step, time [s], quantity, index, value, "
        "bound (the guard's bound on |value|).",
        PyExc_RuntimeError, NULL);
    if (!st->singular_error || !st->eigen_error || !st->runaway_error ||
        PyModule_AddObjectRef(module, "SingularMatrixError", st->singular_error) < 0 ||
        PyModule_AddObjectRef(module, "EigenproblemError", st->eigen_error) < 0 ||
        PyModule_AddObjectRef(module, "RunawayError", st->runaway_error) < 0)
        return -1;
    PyObject *stepper_type = PyType_FromModuleAndSpec(module, &Stepper_spec, NULL);
    if (!stepper_type)
        return -1;
    int added = PyModule_AddObjectRef(module, "Stepper", stepper_type);
    Py_DECREF(stepper_type);
    if (added < 0)
        return -1;
    if (PyModule_AddIntConstant(module, "ELEM_NDOF", MS_ELEM_NDOF) ||
        PyModule_AddIntConstant(module, "ELEM_PAPER", MS_ELEM_PAPER) ||
        PyModule_AddIntConstant(module, "ELEM_CONFORMING", MS_ELEM_CONFORMING) ||
        PyModule_AddIntConstant(module, "SECTION_NPROP", MS_SECTION_NPROP) ||
        PyModule_AddIntConstant(module, "LAYER_NPROP", MS_LAYER_NPROP) ||
        PyModule_AddIntConstant(module, "LINE_NPROP", MS_LINE_NPROP) ||
        PyModule_AddIntConstant(module, "MAX_LINES", MS_MAX_LINES) ||
        PyModule_AddIntConstant(module, "NFIELD_BASE", MS_NFIELD_BASE) ||
        PyModule_AddIntConstant(module, "INERTIA_AXIAL", MS_INERTIA_AXIAL) ||
        PyModule_AddIntConstant(module, "INERTIA_ROTARY", MS_INERTIA_ROTARY) ||
        PyModule_AddIntConstant(module, "BODY_NPROP", MS_BODY_NPROP) ||
        PyModule_AddIntConstant(module, "SPRING_NPROP", MS_SPRING_NPROP) ||
        PyModule_AddIntConstant(module, "TYRE_NPROP", MS_TYRE_NPROP))
        return -1;
    return 0;
}

static int core_traverse(PyObject *module, visitproc visit, void *arg)
{
    module_state *st = get_state(module);
    Py_VISIT(st->singular_error);
    Py_VISIT(st->eigen_error);
    Py_VISIT(st->runaway_error);
    return 0;
}

static int core_clear(PyObject *module)
{
    module_state *st = get_state(module);
    Py_CLEAR(st->singular_error);
    Py_CLEAR(st->eigen_error);
    Py_CLEAR(st->runaway_error);
    return 0;
}

static void core_free(void *module)
{
    core_clear((PyObject *)module);
}

static PyModuleDef_Slot core_slots[] = {
    {Py_mod_exec, core_exec},
    {0, NULL},
};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "monoslip._core",
    .m_doc = "C core of monoslip: composite beam element, assembly, LAPACK-backed solvers.",
    .m_size = sizeof(module_state),
    .m_methods = core_methods,
    .m_slots = core_slots,
    .m_traverse = core_traverse,
    .m_clear = core_clear,
    .m_free = core_free,
};

PyMODINIT_FUNC PyInit__core(void)
{
    return PyModuleDef_Init(&core_module);
}
