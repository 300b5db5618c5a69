/* monoslip._core: module initialisation (the LAPACK table from SciPy's capsules, the
 * exceptions, the Stepper type, the constants).  The entry points are in module_model.c and
 * module_stepper.c; module.h says what the glue files share. */
#define MS_PY_IMPORT_NUMPY /* this file defines and imports the NumPy API table */
#include "module.h"

#include <string.h>

#include "element.h"
#include "lapack.h"
#include "stepper.h"
#include "vehicle.h"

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
    PyObject *stepper_type = PyType_FromModuleAndSpec(module, &ms_py_stepper_spec, NULL);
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
        PyModule_AddIntConstant(module, "TYRE_NPROP", MS_TYRE_NPROP) ||
        PyModule_AddIntConstant(module, "STEP_MAX_BEAM_DOF", MS_STEP_MAX_BEAM_DOF) ||
        PyModule_AddIntConstant(module, "STEP_MAX_VEHICLE_DOF", MS_STEP_MAX_VEHICLE_DOF) ||
        PyModule_AddIntConstant(module, "STEP_MAX_TYRES", MS_STEP_MAX_TYRES) ||
        PyModule_AddIntConstant(module, "STEP_CYCLE", MS_STEP_CYCLE))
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
    .m_methods = ms_py_model_methods,
    .m_slots = core_slots,
    .m_traverse = core_traverse,
    .m_clear = core_clear,
    .m_free = core_free,
};

PyMODINIT_FUNC PyInit__core(void)
{
    return PyModuleDef_Init(&core_module);
}
