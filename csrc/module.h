/* Internal to the CPython glue (module*.c, the only files that speak CPython and NumPy):
 * the module state and the argument checks and exceptions the entry points share.  The
 * numerical C files include none of this.  Each entry point checks every array it receives
 * (type, dtype, shape, contiguity, alignment, byte order, finiteness), copies what a kernel
 * overwrites, releases the GIL around the numerical work and has one exit path.
 *
 *   module.c          module initialisation: LAPACK capsules, exceptions, PyInit__core
 *   module_common.c   the shared argument checks and exceptions declared here
 *   module_model.c    the model kernels' entry points and their method table
 *   module_stepper.c  the Stepper type */
#ifndef MONOSLIP_MODULE_H
#define MONOSLIP_MODULE_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
/* One NumPy API table for all the glue files; module.c (MS_PY_IMPORT_NUMPY) defines it and
 * imports it in core_exec. */
#define PY_ARRAY_UNIQUE_SYMBOL ms_py_numpy_api
#ifndef MS_PY_IMPORT_NUMPY
#define NO_IMPORT_ARRAY
#endif
#include <numpy/arrayobject.h>

#include "element.h"
#include "lapack.h"

typedef struct {
    ms_lapack lapack;
    PyObject *singular_error; /* SingularMatrixError(ArithmeticError): matrix, pivot */
    PyObject *eigen_error;    /* EigenproblemError(ArithmeticError): mode */
    PyObject *runaway_error;  /* RunawayError(RuntimeError): step, time, quantity, ... */
} module_state;

static inline module_state *get_state(PyObject *module)
{
    return (module_state *)PyModule_GetState(module);
}

/* ---- shared argument checks and exceptions (module_common.c) ---------------------------- */

PyArrayObject *ms_py_checked_array(PyObject *obj, const char *name, int typenum, int ndim,
                                   const npy_intp *dims);
int ms_py_check_finite(PyArrayObject *a, const char *name);
PyArrayObject *ms_py_finite_array(PyObject *obj, const char *name, int ndim, const npy_intp *dims);
int ms_py_check_result(PyObject *obj, const char *what);
int ms_py_section_from_args(PyObject *props_obj, PyObject *lines_obj, ms_section *s);
PyObject *ms_py_new_array(int ndim, const npy_intp *dims);
int ms_py_raise_with_attributes(PyObject *type, const char *msg, PyObject *attrs);
int ms_py_singular_error(const module_state *st, const char *matrix, const char *fault, int pivot,
                         Py_ssize_t n, const char *hint);

/* ---- what module.c installs ------------------------------------------------------------- */

extern PyMethodDef ms_py_model_methods[]; /* module_model.c: the module-level functions */
extern PyType_Spec ms_py_stepper_spec;    /* module_stepper.c: monoslip._core.Stepper */

#endif
