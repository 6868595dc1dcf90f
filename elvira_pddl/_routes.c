/*
 * Shortest-route trees over a graph in compressed adjacency form (``domains/routes.py``'s compiled Dijkstra).
 *
 * ``adjacency(costs)``: the graph of a {(a, b): cost} dict in that form: (names, index, offsets, heads, weights),
 * names sorted, index name -> number; None when a cost is not an integer in 0..2**31-1.
 *
 * ``tree(offsets, heads, weights, source)``: node u's out-edges are heads[offsets[u]:offsets[u + 1]] with the
 * weights beside them, all int32 buffers (``array('i')``); nodes are numbered in the order of their names, so
 * that the queue's order, (distance, node number), is the order of routes.py's Python queue, (distance, name),
 * and the two give the same distances and the same predecessors: the same routes. Returns two bytes objects:
 * the distance of every node (int64, -1 where unreached) and its predecessor on a shortest path (int32, -1 for
 * the source and the unreached).
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    int64_t d;
    int32_t v;
} Entry;

static int before(Entry a, Entry b) { return a.d < b.d || (a.d == b.d && a.v < b.v); }

static void sift_up(Entry *heap, Py_ssize_t k) {
    Entry e = heap[k];
    while (k > 0) {
        Py_ssize_t parent = (k - 1) / 2;
        if (!before(e, heap[parent])) break;
        heap[k] = heap[parent];
        k = parent;
    }
    heap[k] = e;
}

static void sift_down(Entry *heap, Py_ssize_t n, Py_ssize_t k) {
    Entry e = heap[k];
    for (;;) {
        Py_ssize_t child = 2 * k + 1;
        if (child >= n) break;
        if (child + 1 < n && before(heap[child + 1], heap[child])) child++;
        if (!before(heap[child], e)) break;
        heap[k] = heap[child];
        k = child;
    }
    heap[k] = e;
}

static PyObject *tree(PyObject *module, PyObject *args) {
    Py_buffer off = {0}, head = {0}, weight = {0};
    int source;
    if (!PyArg_ParseTuple(args, "y*y*y*i", &off, &head, &weight, &source)) return NULL;
    PyObject *result = NULL, *dist_bytes = NULL, *back_bytes = NULL;
    Entry *heap = NULL;
    if (off.len % 4 || head.len % 4 || weight.len != head.len || off.len < 4) goto bad;
    Py_ssize_t n = off.len / 4 - 1, m = head.len / 4;
    const int32_t *offsets = off.buf, *heads = head.buf, *weights = weight.buf;
    if (source < 0 || source >= n || offsets[0] != 0 || offsets[n] != m) goto bad;
    for (Py_ssize_t u = 0; u < n; u++)
        if (offsets[u] > offsets[u + 1]) goto bad;
    for (Py_ssize_t e = 0; e < m; e++)
        if (heads[e] < 0 || heads[e] >= n || weights[e] < 0) goto bad;
    dist_bytes = PyBytes_FromStringAndSize(NULL, n * (Py_ssize_t)sizeof(int64_t));
    back_bytes = PyBytes_FromStringAndSize(NULL, n * (Py_ssize_t)sizeof(int32_t));
    heap = malloc(sizeof(Entry) * (size_t)(m + 1));
    if (!dist_bytes || !back_bytes || !heap) {
        if (!PyErr_Occurred()) PyErr_NoMemory();
        goto out;
    }
    int64_t *dist = (int64_t *)PyBytes_AS_STRING(dist_bytes);
    int32_t *back = (int32_t *)PyBytes_AS_STRING(back_bytes);
    for (Py_ssize_t u = 0; u < n; u++) { dist[u] = -1; back[u] = -1; }
    Py_BEGIN_ALLOW_THREADS
    Py_ssize_t size = 0;
    dist[source] = 0;
    heap[size++] = (Entry){0, source};
    /* every push strictly lowers a node's distance, so there are at most m + 1 entries */
    while (size > 0) {
        Entry top = heap[0];
        heap[0] = heap[--size];
        if (size > 0) sift_down(heap, size, 0);
        if (top.d > dist[top.v]) continue;
        for (int32_t e = offsets[top.v]; e < offsets[top.v + 1]; e++) {
            int32_t v = heads[e];
            int64_t nd = top.d + weights[e];
            if (dist[v] < 0 || nd < dist[v]) {
                dist[v] = nd;
                back[v] = top.v;
                heap[size] = (Entry){nd, v};
                sift_up(heap, size++);
            }
        }
    }
    Py_END_ALLOW_THREADS
    result = PyTuple_Pack(2, dist_bytes, back_bytes);
    goto out;
bad:
    PyErr_SetString(PyExc_ValueError, "tree: offsets, heads and weights are not a graph in adjacency form");
out:
    free(heap);
    Py_XDECREF(dist_bytes);
    Py_XDECREF(back_bytes);
    PyBuffer_Release(&off);
    PyBuffer_Release(&head);
    PyBuffer_Release(&weight);
    return result;
}

static PyObject *adjacency(PyObject *module, PyObject *costs) {
    if (!PyDict_Check(costs)) {
        PyErr_SetString(PyExc_TypeError, "adjacency: costs must be a dict");
        return NULL;
    }
    Py_ssize_t m = PyDict_GET_SIZE(costs), pos = 0;
    PyObject *key, *value, *names = NULL, *index = NULL, *result = NULL, *set = PySet_New(NULL);
    PyObject *off_bytes = NULL, *head_bytes = NULL, *weight_bytes = NULL;
    int32_t *src = NULL, *dst = NULL;
    if (!set) return NULL;
    while (PyDict_Next(costs, &pos, &key, &value)) {
        if (!PyTuple_Check(key) || PyTuple_GET_SIZE(key) != 2) {
            PyErr_SetString(PyExc_TypeError, "adjacency: keys must be (a, b) pairs");
            goto out;
        }
        if (!PyLong_CheckExact(value)) { result = Py_None; Py_INCREF(result); goto out; }
        int overflow;
        long long c = PyLong_AsLongLongAndOverflow(value, &overflow);
        if (overflow || c < 0 || c > INT32_MAX) { result = Py_None; Py_INCREF(result); goto out; }
        if (PySet_Add(set, PyTuple_GET_ITEM(key, 0)) < 0 || PySet_Add(set, PyTuple_GET_ITEM(key, 1)) < 0) goto out;
    }
    names = PySequence_List(set);
    if (!names || PyList_Sort(names) < 0) goto out;
    Py_ssize_t n = PyList_GET_SIZE(names);
    if (n >= INT32_MAX || m >= INT32_MAX) { PyErr_SetString(PyExc_ValueError, "adjacency: graph too large"); goto out; }
    index = PyDict_New();
    if (!index) goto out;
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *num = PyLong_FromSsize_t(k);
        if (!num) goto out;
        int rc = PyDict_SetItem(index, PyList_GET_ITEM(names, k), num);
        Py_DECREF(num);
        if (rc < 0) goto out;
    }
    off_bytes = PyBytes_FromStringAndSize(NULL, (n + 1) * (Py_ssize_t)sizeof(int32_t));
    head_bytes = PyBytes_FromStringAndSize(NULL, m * (Py_ssize_t)sizeof(int32_t));
    weight_bytes = PyBytes_FromStringAndSize(NULL, m * (Py_ssize_t)sizeof(int32_t));
    src = malloc(sizeof(int32_t) * (size_t)(m + 1));
    dst = malloc(sizeof(int32_t) * (size_t)(m + 1));
    if (!off_bytes || !head_bytes || !weight_bytes || !src || !dst) {
        if (!PyErr_Occurred()) PyErr_NoMemory();
        goto out;
    }
    int32_t *offsets = (int32_t *)PyBytes_AS_STRING(off_bytes), *heads = (int32_t *)PyBytes_AS_STRING(head_bytes);
    int32_t *weights = (int32_t *)PyBytes_AS_STRING(weight_bytes);
    memset(offsets, 0, sizeof(int32_t) * (size_t)(n + 1));
    pos = 0;
    for (Py_ssize_t e = 0; PyDict_Next(costs, &pos, &key, &value); e++) {
        src[e] = (int32_t)PyLong_AsLong(PyDict_GetItem(index, PyTuple_GET_ITEM(key, 0)));
        dst[e] = (int32_t)PyLong_AsLong(PyDict_GetItem(index, PyTuple_GET_ITEM(key, 1)));
        offsets[src[e] + 1]++;
    }
    for (Py_ssize_t u = 0; u < n; u++) offsets[u + 1] += offsets[u];
    /* counting sort by source: a node's edges in the dict's order (any order gives the same trees) */
    int32_t *fill = malloc(sizeof(int32_t) * (size_t)(n + 1));
    if (!fill) { PyErr_NoMemory(); goto out; }
    memcpy(fill, offsets, sizeof(int32_t) * (size_t)(n + 1));
    pos = 0;
    for (Py_ssize_t e = 0; PyDict_Next(costs, &pos, &key, &value); e++) {
        int32_t slot = fill[src[e]]++;
        heads[slot] = dst[e];
        weights[slot] = (int32_t)PyLong_AsLong(value);
    }
    free(fill);
    result = PyTuple_Pack(5, names, index, off_bytes, head_bytes, weight_bytes);
out:
    free(src);
    free(dst);
    Py_DECREF(set);
    Py_XDECREF(names);
    Py_XDECREF(index);
    Py_XDECREF(off_bytes);
    Py_XDECREF(head_bytes);
    Py_XDECREF(weight_bytes);
    return result;
}

static PyMethodDef module_methods[] = {
    {"adjacency", adjacency, METH_O,
     "adjacency(costs) -> (names, index, offsets, heads, weights) | None: the graph of a {(a, b): cost} dict in\n"
     "adjacency form, locations numbered in sorted order; None when a cost is not an int in 0..2**31-1."},
    {"tree", tree, METH_VARARGS,
     "tree(offsets, heads, weights, source) -> (distances, predecessors): a shortest-route tree from source\n"
     "over int32 buffers in adjacency form; int64 distances (-1: unreached) and int32 predecessors (-1: none)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef routes_module = {
    PyModuleDef_HEAD_INIT, "_routes", "Shortest-route trees (Dijkstra) over graphs in adjacency form.", -1,
    module_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__routes(void) { return PyModule_Create(&routes_module); }
