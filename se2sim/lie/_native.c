/* se2sim.lie._native: the single-pose SE3 compose and SO3 log, compiled.
 *
 * SE3 stores a single pose as three slots: _a, _b (the unit quaternion as a complex pair,
 * q = a + b j with a = w + x i, b = y + z i) and _t (a tuple of three floats). In CPython
 * 3.11 that compose costs about 0.7 us, and at least as much in any other Python formula
 * tried (se3.py's module docstring); here it is one C call.
 *
 * compose(T1, T2) gives the bits of se3._compose_single, the Python formulas, operation for
 * operation: the same products and sums in the same order, each rounded once (no product is
 * fused into an FMA; see below). A nan result may differ in its sign or payload. It returns None
 * when either argument is not a single pose of the bound class, and the caller goes on with
 * its batched path.
 *
 * bind(SE3) records the class and the offsets of its three slots, read from the slots'
 * member descriptors; se3.py calls it once at import.
 *
 * log_into(a, b, out) writes SO3's single log into a fresh (3,) array, as
 * so3._log_single_into does: 0.46 us in Python, most of it the arithmetic and packing.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

#include <math.h>
#include <string.h>

/* The bits must be the Python formulas': no fast-math (the build then fails and the install
 * falls back to Python), and no fused multiply-add, which GCC's SLP vectoriser emits under
 * -march flags with FMA (x86-64-v3, native) even with -ffp-contract=off. se3.py also checks
 * a set of composes against the Python formulas at import and uses Python on a mismatch. */
#if defined(__FAST_MATH__)
#error "se2sim/lie/_native.c is not built with -ffast-math: it changes the bits of SE3 @ SE3"
#endif
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off", "no-tree-vectorize", "no-tree-slp-vectorize")
#endif

static PyTypeObject *bound_type = NULL;
static Py_ssize_t offset_a, offset_b, offset_t;

static int
slot_offset(PyObject *type, const char *name, Py_ssize_t *offset)
{
    PyObject *descr = PyObject_GetAttrString(type, name);
    if (descr == NULL) {
        return -1;
    }
    /* A slot of this class or of a base: a descriptor borrowed from another class would
     * give offsets into someone else's layout. */
    if (Py_TYPE(descr) != &PyMemberDescr_Type
        || ((PyMemberDescrObject *)descr)->d_member->type != T_OBJECT_EX
        || !PyType_IsSubtype((PyTypeObject *)type, PyDescr_TYPE(descr))) {
        PyErr_Format(PyExc_TypeError, "bind: %R.%s is not a __slots__ slot", type, name);
        Py_DECREF(descr);
        return -1;
    }
    *offset = ((PyMemberDescrObject *)descr)->d_member->offset;
    Py_DECREF(descr);
    return 0;
}

static PyObject *
bind(PyObject *module, PyObject *type)
{
    Py_ssize_t a, b, t;
    if (!PyType_Check(type)) {
        PyErr_Format(PyExc_TypeError, "bind: expected a class, got %R", type);
        return NULL;
    }
    if (slot_offset(type, "_a", &a) < 0 || slot_offset(type, "_b", &b) < 0
        || slot_offset(type, "_t", &t) < 0) {
        return NULL;
    }
    Py_INCREF(type);
    Py_XSETREF(bound_type, (PyTypeObject *)type);
    offset_a = a;
    offset_b = b;
    offset_t = t;
    Py_RETURN_NONE;
}

#define SLOT(obj, offset) (*(PyObject **)((char *)(obj) + (offset)))

/* The slot offsets of the bound class, as compose read them at its entry. */
typedef struct {
    Py_ssize_t a, b, t;
} Offsets;

/* The parts of a single pose, or 0 when obj is a batch (or a half-built object). */
static int
single_parts(PyObject *obj, Offsets o, Py_complex *a, Py_complex *b, double t[3])
{
    PyObject *pa = SLOT(obj, o.a), *pb = SLOT(obj, o.b), *pt = SLOT(obj, o.t);
    if (pa == NULL || pb == NULL || pt == NULL || !PyComplex_CheckExact(pa)
        || !PyComplex_CheckExact(pb) || !PyTuple_CheckExact(pt) || PyTuple_GET_SIZE(pt) != 3) {
        return 0;
    }
    for (int i = 0; i < 3; i++) {
        PyObject *ti = PyTuple_GET_ITEM(pt, i);
        if (!PyFloat_CheckExact(ti)) {
            return 0;
        }
        t[i] = PyFloat_AS_DOUBLE(ti);
    }
    *a = ((PyComplexObject *)pa)->cval;
    *b = ((PyComplexObject *)pb)->cval;
    return 1;
}

/* CPython's complex product, _Py_c_prod: (ar br - ai bi) + (ar bi + ai br) i. */
static Py_complex
cmul(Py_complex x, Py_complex y)
{
    Py_complex r;
    r.real = x.real * y.real - x.imag * y.imag;
    r.imag = x.real * y.imag + x.imag * y.real;
    return r;
}

static Py_complex
conjugate(Py_complex x)
{
    x.imag = -x.imag;
    return x;
}

static PyObject *
compose(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 2) {
        PyErr_Format(PyExc_TypeError, "compose takes 2 arguments (%zd given)", nargs);
        return NULL;
    }
    PyObject *left = args[0], *right = args[1];
    /* The class and its offsets are read once, here: making the result can run the cyclic
     * GC (CPython 3.11), and a __del__ there could bind another class. */
    PyTypeObject *type = bound_type;
    const Offsets o = {offset_a, offset_b, offset_t};
    Py_complex a1, b1, a2, b2;
    double t1[3], p[3];
    if (type == NULL || Py_TYPE(left) != type || Py_TYPE(right) != type
        || !single_parts(left, o, &a1, &b1, t1) || !single_parts(right, o, &a2, &b2, p)) {
        Py_RETURN_NONE;
    }
    Py_INCREF(type);
    /* Rotate p by q1, as se3._compose_single: c = 2 u x p, p + w c + u x c. */
    const double w = a1.real, ux = a1.imag, uy = b1.real, uz = b1.imag;
    double cx = uy * p[2] - uz * p[1];
    double cy = uz * p[0] - ux * p[2];
    double cz = ux * p[1] - uy * p[0];
    cx += cx;
    cy += cy;
    cz += cz;
    const double x = t1[0] + (p[0] + w * cx + (uy * cz - uz * cy));
    const double y = t1[1] + (p[1] + w * cy + (uz * cx - ux * cz));
    const double z = t1[2] + (p[2] + w * cz + (ux * cy - uy * cx));
    /* q1 q2 for complex pairs: (a1 a2 - b1 conj(b2), a1 b2 + b1 conj(a2)). */
    Py_complex m = cmul(a1, a2), n = cmul(b1, conjugate(b2));
    const Py_complex a = {m.real - n.real, m.imag - n.imag};
    m = cmul(a1, b2);
    n = cmul(b1, conjugate(a2));
    const Py_complex b = {m.real + n.real, m.imag + n.imag};

    PyObject *oa = PyComplex_FromCComplex(a);
    PyObject *ob = PyComplex_FromCComplex(b);
    PyObject *ot = Py_BuildValue("(ddd)", x, y, z);
    PyObject *out = NULL;
    if (oa != NULL && ob != NULL && ot != NULL) {
        out = type->tp_alloc(type, 0);
    }
    Py_DECREF(type);  /* out holds its own reference to its (heap) class */
    if (out == NULL) {
        Py_XDECREF(oa);
        Py_XDECREF(ob);
        Py_XDECREF(ot);
        return NULL;
    }
    SLOT(out, o.a) = oa;
    SLOT(out, o.b) = ob;
    SLOT(out, o.t) = ot;
    return out;
}

/* log_into(a, b, out): the rotation vector of the unit quaternion (a, b), q = a + b j, into
 * out (a writable C-contiguous buffer of three float64), with so3._log_single_into's
 * operations in its order (its sqrt, atan2 and copysign are libm's, as Python's math
 * module's are for finite numbers). True when written; False, nothing written, unless a
 * and b are exact complex numbers whose parts and |u| are finite and q is not 0 (Python
 * then does it, or raises). */
static PyObject *
log_into(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 3) {
        PyErr_Format(PyExc_TypeError, "log_into takes 3 arguments (%zd given)", nargs);
        return NULL;
    }
    if (!PyComplex_CheckExact(args[0]) || !PyComplex_CheckExact(args[1])) {
        Py_RETURN_FALSE;
    }
    const Py_complex a = ((PyComplexObject *)args[0])->cval;
    const Py_complex b = ((PyComplexObject *)args[1])->cval;
    const double x = a.imag, y = b.real, z = b.imag, w = a.real;
    const double s = sqrt(x * x + y * y + z * z);
    if (!isfinite(w) || !isfinite(s) || (s == 0.0 && w == 0.0)) {
        Py_RETURN_FALSE;  /* (q = 0: Python's 2 / |w| raises ZeroDivisionError) */
    }
    double r;
    if (s == 0.0) {
        r = copysign(2.0 / fabs(w), w);
    }
    else if (w > 0.0) {
        r = 2.0 * atan2(s, w) / s;
    }
    else if (w < 0.0) {
        r = -2.0 * atan2(s, -w) / s;
    }
    else {
        r = copysign(2.0 * atan2(s, 0.0) / s, w);
    }
    Py_buffer view;
    if (PyObject_GetBuffer(args[2], &view, PyBUF_WRITABLE | PyBUF_FORMAT | PyBUF_C_CONTIGUOUS)
        < 0) {
        return NULL;
    }
    if (view.len != 3 * (Py_ssize_t)sizeof(double) || view.format == NULL
        || strcmp(view.format, "d") != 0) {
        PyBuffer_Release(&view);
        PyErr_SetString(PyExc_TypeError, "log_into: out must be a float64 array of 3");
        return NULL;
    }
    double *out = (double *)view.buf;
    out[0] = r * x;
    out[1] = r * y;
    out[2] = r * z;
    PyBuffer_Release(&view);
    Py_RETURN_TRUE;
}

static PyMethodDef methods[] = {
    {"bind", bind, METH_O,
     "bind(cls): the class whose single poses compose() composes (reads its slot offsets)."},
    {"compose", (PyCFunction)(void (*)(void))compose, METH_FASTCALL,
     "compose(T1, T2): T1 @ T2 for two single poses of the bound class, else None."},
    {"log_into", (PyCFunction)(void (*)(void))log_into, METH_FASTCALL,
     "log_into(a, b, out): the rotation vector of (a, b) into out (3 float64); False where "
     "it leaves that to Python."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "_native",
    "The single-pose SE3 compose and SO3 log, compiled (bit for bit their Python formulas).",
    -1, methods,
};

PyMODINIT_FUNC
PyInit__native(void)
{
    return PyModule_Create(&module_def);
}
