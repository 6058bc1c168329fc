/* Batched calls of EnergyPlus API functions for the zone-step callback (optional C extension).
 *
 * The callback reads about 15 values and writes up to 15 actuators per zone step. Through
 * ctypes each is one foreign call (argument conversion, the GIL released and taken back); here
 * one Python call makes them all. The functions are the EnergyPlus C API's own (datatransfer.h,
 * runtime.h), passed by address from the ctypes library object, so this module links against
 * nothing but Python. The GIL stays held: the API getters and setters are a few array look-ups.
 *
 * read(get, state, handles) -> list[float]    get: double getVariableValue(state, int)
 * write(put, state, handles, values) -> None  put: void setActuatorValue(state, int, double)
 * ints(state, fns) -> list[int]                fns: int f(state) each (hour, zoneTimeStepNum)
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>

typedef double (*get_fn)(void *, int);
typedef void (*put_fn)(void *, int, double);
typedef int (*int_fn)(void *);

static void *as_pointer(PyObject *obj) {
    return PyLong_AsVoidPtr(obj);
}

static PyObject *batch_read(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 3 || !PyList_Check(args[2])) {
        PyErr_SetString(PyExc_TypeError, "read(get, state, handles): handles must be a list of int");
        return NULL;
    }
    get_fn get = (get_fn)as_pointer(args[0]);
    void *state = as_pointer(args[1]);
    if (PyErr_Occurred()) return NULL;
    if (get == NULL || state == NULL) {
        PyErr_SetString(PyExc_ValueError, "read(): null function or state pointer");
        return NULL;
    }
    PyObject *handles = args[2];
    Py_ssize_t n = PyList_GET_SIZE(handles);
    PyObject *out = PyList_New(n);
    if (out == NULL) return NULL;
    for (Py_ssize_t i = 0; i < n; i++) {
        long h = PyLong_AsLong(PyList_GET_ITEM(handles, i));
        if (h == -1 && PyErr_Occurred()) {
            Py_DECREF(out);
            return NULL;
        }
        PyObject *v = PyFloat_FromDouble(get(state, (int)h));
        if (v == NULL) {
            Py_DECREF(out);
            return NULL;
        }
        PyList_SET_ITEM(out, i, v);
    }
    return out;
}

static PyObject *batch_write(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 4 || !PyList_Check(args[2]) || !PyList_Check(args[3])) {
        PyErr_SetString(PyExc_TypeError, "write(put, state, handles, values): two lists expected");
        return NULL;
    }
    put_fn put = (put_fn)as_pointer(args[0]);
    void *state = as_pointer(args[1]);
    if (PyErr_Occurred()) return NULL;
    if (put == NULL || state == NULL) {
        PyErr_SetString(PyExc_ValueError, "write(): null function or state pointer");
        return NULL;
    }
    PyObject *handles = args[2], *values = args[3];
    Py_ssize_t n = PyList_GET_SIZE(handles);
    if (PyList_GET_SIZE(values) != n) {
        PyErr_SetString(PyExc_ValueError, "write(): handles and values differ in length");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        long h = PyLong_AsLong(PyList_GET_ITEM(handles, i));
        if (h == -1 && PyErr_Occurred()) return NULL;
        double v = PyFloat_AsDouble(PyList_GET_ITEM(values, i));
        if (v == -1.0 && PyErr_Occurred()) return NULL;
        put(state, (int)h, v);
    }
    Py_RETURN_NONE;
}

static PyObject *batch_ints(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 2 || !PyList_Check(args[1])) {
        PyErr_SetString(PyExc_TypeError, "ints(state, fns): fns must be a list of function addresses");
        return NULL;
    }
    void *state = as_pointer(args[0]);
    if (PyErr_Occurred()) return NULL;
    if (state == NULL) {
        PyErr_SetString(PyExc_ValueError, "ints(): null state pointer");
        return NULL;
    }
    PyObject *fns = args[1];
    Py_ssize_t n = PyList_GET_SIZE(fns);
    PyObject *out = PyList_New(n);
    if (out == NULL) return NULL;
    for (Py_ssize_t i = 0; i < n; i++) {
        int_fn f = (int_fn)as_pointer(PyList_GET_ITEM(fns, i));
        if (f == NULL) {
            Py_DECREF(out);
            if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "ints(): null function pointer");
            return NULL;
        }
        PyObject *v = PyLong_FromLong(f(state));
        if (v == NULL) {
            Py_DECREF(out);
            return NULL;
        }
        PyList_SET_ITEM(out, i, v);
    }
    return out;
}

static PyMethodDef methods[] = {
    {"read", (PyCFunction)(void (*)(void))batch_read, METH_FASTCALL, "read(get, state, handles) -> list of float"},
    {"write", (PyCFunction)(void (*)(void))batch_write, METH_FASTCALL, "write(put, state, handles, values)"},
    {"ints", (PyCFunction)(void (*)(void))batch_ints, METH_FASTCALL, "ints(state, fns) -> list of int"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_batch", "Batched EnergyPlus API calls.", -1, methods};

PyMODINIT_FUNC PyInit__batch(void) {
    return PyModule_Create(&module);
}
