/*
 * The boxnav domain's steps applied to a state held as a Python set of atom tuples (``domains/semantics.py``'s
 * compiled twin, for plan improvement's hot loops).
 *
 * Every function works on the same sets and tuples as the Python code, with the same checks and the same set
 * operations in the same order, so that the two give the same states; the Python code stays the reference and
 * the fallback when this extension is not built, and raises the errors with their messages (a step that does
 * not apply is reported here only as such).
 *
 * ``apply(atoms, action, edges) -> bool``: apply ``action`` to ``atoms`` in place when it is applicable (True);
 *     False, ``atoms`` unchanged, when it is not (or is no action of the domain). ``edges``: the pairs a move
 *     may take (both directions of every edge).
 * ``run(atoms, here, steps, edges) -> place | None``: each step in turn, the robot first driven to the step's
 *     place (its last argument) without moves (``semantics.drive``); the robot's place after the last step, or
 *     None when a step does not apply (``atoms`` then holds the state reached before it).
 * ``prefixes(atoms, here, steps, edges) -> (states, empty) | int``: as ``run``, recording after each step a
 *     copy of the atoms with the robot's place, and whether the hand is empty; the index of the first step that
 *     does not apply, if one does not.
 * ``scan(atoms, here, steps, edges) -> (kept, here)``: the steps that apply, in order, each manipulation driven
 *     to as in ``run`` (even when it does not apply) and skipped when it does not apply; moves are kept without
 *     being applied (greedy action elimination's check, ``improve.eliminate_actions``).
 * ``cost(plan, costs, manipulation) -> int``: the plan's cost, ``costs[(a, b)]`` for each move and
 *     ``manipulation`` for each other step.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>

enum { MOVE, PICK_UP, PUT_DOWN, STACK, UNSTACK, OTHER };

static PyObject *robot_at, *box_at, *on_floor, *clear, *holding, *on, *hand_empty;

static int kind_of(PyObject *action) {
    Py_ssize_t n = PyTuple_GET_SIZE(action);
    if (n == 0) return OTHER;
    PyObject *name = PyTuple_GET_ITEM(action, 0);
    if (!PyUnicode_Check(name)) return OTHER;
    if (n == 3) {
        if (PyUnicode_CompareWithASCIIString(name, "move") == 0) return MOVE;
        if (PyUnicode_CompareWithASCIIString(name, "pick-up") == 0) return PICK_UP;
        if (PyUnicode_CompareWithASCIIString(name, "put-down") == 0) return PUT_DOWN;
    } else if (n == 4) {
        if (PyUnicode_CompareWithASCIIString(name, "stack") == 0) return STACK;
        if (PyUnicode_CompareWithASCIIString(name, "unstack") == 0) return UNSTACK;
    }
    return OTHER;
}

static int is_move(PyObject *action) {
    PyObject *name = PyTuple_GET_SIZE(action) ? PyTuple_GET_ITEM(action, 0) : NULL;
    return name != NULL && PyUnicode_Check(name) && PyUnicode_CompareWithASCIIString(name, "move") == 0;
}

#define MAX_ATOMS 6

typedef struct {
    PyObject *atoms[MAX_ATOMS];
    int n;
} Atoms;

static int push(Atoms *list, PyObject *atom) {
    if (atom == NULL) return -1;
    list->atoms[list->n++] = atom;
    return 0;
}

static void release(Atoms *list) {
    for (int k = 0; k < list->n; k++) Py_DECREF(list->atoms[k]);
    list->n = 0;
}

/* 1 when every atom of ``list`` is in ``s``, 0 when one is not, -1 on error. */
static int all_in(PyObject *s, Atoms *list) {
    for (int k = 0; k < list->n; k++) {
        int in = PySet_Contains(s, list->atoms[k]);
        if (in <= 0) return in;
    }
    return 1;
}

static int discard_all(PyObject *s, Atoms *list) {
    for (int k = 0; k < list->n; k++)
        if (PySet_Discard(s, list->atoms[k]) < 0) return -1;
    return 0;
}

static int add_all(PyObject *s, Atoms *list) {
    for (int k = 0; k < list->n; k++)
        if (PySet_Add(s, list->atoms[k]) < 0) return -1;
    return 0;
}

static PyObject *pair(PyObject *a, PyObject *b) { return PyTuple_Pack(2, a, b); }
static PyObject *triple(PyObject *a, PyObject *b, PyObject *c) { return PyTuple_Pack(3, a, b, c); }

static int apply_move(PyObject *s, PyObject *action, PyObject *edges) {
    PyObject *a = PyTuple_GET_ITEM(action, 1), *b = PyTuple_GET_ITEM(action, 2);
    PyObject *here = pair(robot_at, a);
    if (here == NULL) return -1;
    int ok = PySet_Contains(s, here);
    if (ok > 0) {
        PyObject *edge = pair(a, b);
        ok = edge == NULL ? -1 : PySequence_Contains(edges, edge);
        Py_XDECREF(edge);
    }
    if (ok > 0) {
        PyObject *there = pair(robot_at, b);
        ok = there == NULL || PySet_Discard(s, here) < 0 || PySet_Add(s, there) < 0 ? -1 : 1;
        Py_XDECREF(there);
    }
    Py_DECREF(here);
    return ok;
}

/* ``action`` (a tuple) applied to the set ``s``: 1 applied, 0 not applicable (``s`` unchanged), -1 error. The
 * checks and set operations of ``semantics.apply_step``, in its order. */
static int apply_one(PyObject *s, PyObject *action, PyObject *edges) {
    if (!PyTuple_Check(action)) {
        PyErr_SetString(PyExc_TypeError, "a step must be a tuple");
        return -1;
    }
    int kind = kind_of(action);
    if (kind == OTHER) return 0;
    if (kind == MOVE) return apply_move(s, action, edges);
    Atoms check = {{0}, 0}, gone = {{0}, 0}, made = {{0}, 0};
    int result = -1;
    PyObject *b = PyTuple_GET_ITEM(action, 1), *loc = PyTuple_GET_ITEM(action, kind <= PUT_DOWN ? 2 : 3);
    PyObject *u = kind <= PUT_DOWN ? NULL : PyTuple_GET_ITEM(action, 2);
    if (push(&check, pair(robot_at, loc)) < 0) goto out;
    switch (kind) {
    case PICK_UP:  /* taken: box-at, on-floor, clear, hand-empty */
        if (push(&gone, triple(box_at, b, loc)) < 0 || push(&gone, pair(on_floor, b)) < 0 ||
            push(&gone, pair(clear, b)) < 0)
            goto out;
        Py_INCREF(hand_empty);
        push(&gone, hand_empty);
        for (int k = 0; k < gone.n; k++) {
            Py_INCREF(gone.atoms[k]);
            push(&check, gone.atoms[k]);
        }
        if (push(&made, pair(holding, b)) < 0) goto out;
        break;
    case PUT_DOWN:
        if (push(&check, pair(holding, b)) < 0 || push(&gone, pair(holding, b)) < 0 ||
            push(&made, triple(box_at, b, loc)) < 0 || push(&made, pair(on_floor, b)) < 0 ||
            push(&made, pair(clear, b)) < 0)
            goto out;
        Py_INCREF(hand_empty);
        push(&made, hand_empty);
        break;
    case STACK:
        if (push(&check, pair(holding, b)) < 0 || push(&check, pair(clear, u)) < 0 ||
            push(&check, triple(box_at, u, loc)) < 0 || push(&gone, pair(holding, b)) < 0 ||
            push(&gone, pair(clear, u)) < 0 || push(&made, triple(on, b, u)) < 0 ||
            push(&made, triple(box_at, b, loc)) < 0 || push(&made, pair(clear, b)) < 0)
            goto out;
        Py_INCREF(hand_empty);
        push(&made, hand_empty);
        break;
    default:  /* UNSTACK */
        if (push(&gone, triple(on, b, u)) < 0 || push(&gone, triple(box_at, b, loc)) < 0 ||
            push(&gone, pair(clear, b)) < 0)
            goto out;
        Py_INCREF(hand_empty);
        push(&gone, hand_empty);
        for (int k = 0; k < gone.n; k++) {
            Py_INCREF(gone.atoms[k]);
            push(&check, gone.atoms[k]);
        }
        if (push(&made, pair(holding, b)) < 0 || push(&made, pair(clear, u)) < 0) goto out;
        break;
    }
    result = all_in(s, &check);
    if (result == 1 && (discard_all(s, &gone) < 0 || add_all(s, &made) < 0)) result = -1;
out:
    release(&check);
    release(&gone);
    release(&made);
    return result;
}

/* The robot taken from ``*here`` to ``place`` in ``s`` (``semantics.drive``); ``*here`` becomes ``place`` (a
 * borrowed reference). 0, or -1 on error. */
static int drive(PyObject *s, PyObject **here, PyObject *place) {
    int differ = PyObject_RichCompareBool(place, *here, Py_NE);
    if (differ < 0) return -1;
    if (differ) {
        PyObject *from = pair(robot_at, *here), *to = pair(robot_at, place);
        int bad = from == NULL || to == NULL || PySet_Discard(s, from) < 0 || PySet_Add(s, to) < 0;
        Py_XDECREF(from);
        Py_XDECREF(to);
        if (bad) return -1;
    }
    *here = place;
    return 0;
}

static PyObject *place_of(PyObject *step) {
    if (!PyTuple_Check(step) || PyTuple_GET_SIZE(step) == 0) {
        PyErr_SetString(PyExc_TypeError, "a step must be a non-empty tuple");
        return NULL;
    }
    return PyTuple_GET_ITEM(step, PyTuple_GET_SIZE(step) - 1);
}

/* The arguments (atoms, here, steps, edges) of run, prefixes and scan; ``*steps`` a new reference to the steps as
 * a fast sequence, ``*items`` and ``*n`` its items. 0, or -1 on error. */
static int parse(PyObject *args, PyObject **atoms, PyObject **here, PyObject **steps, PyObject **edges,
                 PyObject ***items, Py_ssize_t *n) {
    PyObject *sequence;
    if (!PyArg_ParseTuple(args, "O!OOO", &PySet_Type, atoms, here, &sequence, edges)) return -1;
    *steps = PySequence_Fast(sequence, "steps must be a sequence");
    if (*steps == NULL) return -1;
    *items = PySequence_Fast_ITEMS(*steps);
    *n = PySequence_Fast_GET_SIZE(*steps);
    return 0;
}

static PyObject *py_apply(PyObject *module, PyObject *args) {
    PyObject *atoms, *action, *edges;
    if (!PyArg_ParseTuple(args, "O!OO", &PySet_Type, &atoms, &action, &edges)) return NULL;
    int applied = apply_one(atoms, action, edges);
    if (applied < 0) return NULL;
    return PyBool_FromLong(applied);
}

/* The steps ``items[0..n)`` in turn, the robot first driven from ``*here`` to each step's place; with ``states``
 * and ``empty`` (lists of length n), the state after each step recorded (a copy of the atoms with the robot's
 * place; whether the hand is empty). The index of the first step that does not apply, n when every one does, -1
 * on error; ``*here`` is then the robot's place (borrowed from the steps). */
static Py_ssize_t walk(PyObject *atoms, PyObject **here, PyObject **items, Py_ssize_t n, PyObject *edges,
                       PyObject *states, PyObject *empty) {
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *place = place_of(items[k]);
        if (place == NULL || drive(atoms, here, place) < 0) return -1;
        int applied = apply_one(atoms, items[k], edges);
        if (applied <= 0) return applied < 0 ? -1 : k;
        if (states == NULL) continue;
        PyObject *copy = PySet_New(atoms);
        if (copy == NULL) return -1;
        PyObject *state = PyTuple_Pack(2, copy, *here);
        Py_DECREF(copy);
        if (state == NULL) return -1;
        PyList_SET_ITEM(states, k, state);
        int hand = PySet_Contains(atoms, hand_empty);
        if (hand < 0) return -1;
        PyList_SET_ITEM(empty, k, PyBool_FromLong(hand));
    }
    return n;
}

static PyObject *py_run(PyObject *module, PyObject *args) {
    PyObject *atoms, *here, *steps, *edges, **items;
    Py_ssize_t n;
    if (parse(args, &atoms, &here, &steps, &edges, &items, &n) < 0) return NULL;
    Py_ssize_t done = walk(atoms, &here, items, n, edges, NULL, NULL);
    PyObject *result = done < 0 ? NULL : Py_NewRef(done < n ? Py_None : here);
    Py_DECREF(steps);
    return result;
}

static PyObject *py_prefixes(PyObject *module, PyObject *args) {
    PyObject *atoms, *here, *steps, *edges, **items;
    Py_ssize_t n;
    if (parse(args, &atoms, &here, &steps, &edges, &items, &n) < 0) return NULL;
    PyObject *states = PyList_New(n), *empty = PyList_New(n), *result = NULL;
    if (states != NULL && empty != NULL) {
        Py_ssize_t done = walk(atoms, &here, items, n, edges, states, empty);
        if (done >= 0) result = done < n ? PyLong_FromSsize_t(done) : PyTuple_Pack(2, states, empty);
    }
    Py_XDECREF(states);
    Py_XDECREF(empty);
    Py_DECREF(steps);
    return result;
}

static PyObject *py_scan(PyObject *module, PyObject *args) {
    PyObject *atoms, *here, *steps, *edges, **items;
    Py_ssize_t n;
    if (parse(args, &atoms, &here, &steps, &edges, &items, &n) < 0) return NULL;
    PyObject *kept = PyList_New(0), *result = NULL;
    if (kept == NULL) goto out;
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *step = items[k];
        if (!PyTuple_Check(step)) {
            PyErr_SetString(PyExc_TypeError, "a step must be a tuple");
            goto out;
        }
        if (!is_move(step)) {
            PyObject *place = place_of(step);
            if (place == NULL || drive(atoms, &here, place) < 0) goto out;
            int applied = apply_one(atoms, step, edges);
            if (applied < 0) goto out;
            if (!applied) continue;
        }
        if (PyList_Append(kept, step) < 0) goto out;
    }
    result = PyTuple_Pack(2, kept, here);
out:
    Py_XDECREF(kept);
    Py_DECREF(steps);
    return result;
}

static PyObject *py_cost(PyObject *module, PyObject *args) {
    PyObject *sequence, *costs, *manipulation;
    if (!PyArg_ParseTuple(args, "OO!O!", &sequence, &PyDict_Type, &costs, &PyLong_Type, &manipulation)) return NULL;
    long long each = PyLong_AsLongLong(manipulation);
    if (each == -1 && PyErr_Occurred()) return NULL;
    PyObject *plan = PySequence_Fast(sequence, "the plan must be a sequence");
    if (plan == NULL) return NULL;
    PyObject *result = NULL;
    long long total = 0;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(plan);
    PyObject **items = PySequence_Fast_ITEMS(plan);
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *step = items[k];
        if (!PyTuple_Check(step)) {
            PyErr_SetString(PyExc_TypeError, "a step must be a tuple");
            goto out;
        }
        if (!is_move(step)) {
            total += each;
            continue;
        }
        if (PyTuple_GET_SIZE(step) < 3) {
            PyErr_SetString(PyExc_ValueError, "a move needs two places");
            goto out;
        }
        PyObject *edge = pair(PyTuple_GET_ITEM(step, 1), PyTuple_GET_ITEM(step, 2));
        if (edge == NULL) goto out;
        PyObject *value = PyDict_GetItemWithError(costs, edge);
        if (value == NULL) {
            if (!PyErr_Occurred()) PyErr_SetObject(PyExc_KeyError, edge);
            Py_DECREF(edge);
            goto out;
        }
        Py_DECREF(edge);
        long long c = PyLong_AsLongLong(value);
        if (c == -1 && PyErr_Occurred()) goto out;
        total += c;
    }
    result = PyLong_FromLongLong(total);
out:
    Py_DECREF(plan);
    return result;
}

static PyMethodDef module_methods[] = {
    {"apply", py_apply, METH_VARARGS,
     "apply(atoms, action, edges) -> bool: action applied to the set atoms in place when applicable."},
    {"run", py_run, METH_VARARGS,
     "run(atoms, here, steps, edges) -> place | None: the steps in turn, the robot driven to each one's place;\n"
     "the robot's last place, or None when a step does not apply."},
    {"prefixes", py_prefixes, METH_VARARGS,
     "prefixes(atoms, here, steps, edges) -> ([(atoms, place)], [hand empty]) | int: as run, the state after\n"
     "each step recorded; the index of the first step that does not apply, if one does not."},
    {"scan", py_scan, METH_VARARGS,
     "scan(atoms, here, steps, edges) -> (kept, place): the steps that apply, manipulations that do not skipped,\n"
     "moves kept unapplied."},
    {"cost", py_cost, METH_VARARGS,
     "cost(plan, costs, manipulation) -> int: costs[(a, b)] per move, manipulation per other step."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef steps_module = {
    PyModuleDef_HEAD_INIT, "_steps", "The boxnav domain's steps applied to sets of atoms (compiled).", -1,
    module_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__steps(void) {
    robot_at = PyUnicode_InternFromString("robot-at");
    box_at = PyUnicode_InternFromString("box-at");
    on_floor = PyUnicode_InternFromString("on-floor");
    clear = PyUnicode_InternFromString("clear");
    holding = PyUnicode_InternFromString("holding");
    on = PyUnicode_InternFromString("on");
    PyObject *name = PyUnicode_InternFromString("hand-empty");
    hand_empty = name == NULL ? NULL : PyTuple_Pack(1, name);
    Py_XDECREF(name);
    if (!robot_at || !box_at || !on_floor || !clear || !holding || !on || !hand_empty) return NULL;
    return PyModule_Create(&steps_module);
}
