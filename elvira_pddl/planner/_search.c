/*
 * In-process heuristic search over a finite-domain (SAS+) task.
 *
 * The module compiles a task's operators once (``Task``), then runs searches from any initial state to any goal
 * on it (``Task.search``), with the GIL released. The search is the lazy best-first search of Fast Downward's
 * ``lazy_wastar`` / ``lazy_greedy`` with the FF heuristic and preferred operators: an alternation of a queue
 * of all successors and a queue of preferred successors (boosted by 1000 on progress), successors queued with
 * their parent's heuristic value, a successor generator that lists applicable operators in the order of their
 * sorted preconditions, and FF's best supporters from h^add with the same queue discipline, so that the plans
 * found are those Fast Downward finds on the same task. Unless asked for Fast Downward's search alone (``exact``),
 * the weighted A* races a blind uniform-cost search (see blind_step): the first to end gives the plan.
 *
 * Bounds: a wall-clock deadline checked inside the search loop, a cap on registered states and on the bytes
 * the search allocates; each ends the search with its own status. Signals (Ctrl-C) are checked every 50 ms.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- statuses and algorithms (mirrored in planner/native.py) ---- */
enum { ST_SOLVED = 0, ST_UNSOLVABLE = 1, ST_TIMEOUT = 2, ST_LIMIT = 3, ST_ERROR = 4 };
enum { ALG_WASTAR = 0, ALG_GREEDY = 1 };
enum { COST_NORMAL = 0, COST_ONE = 1, COST_PLUSONE = 2 };

#define NO_OP (-1)
#define MAX_COST_VALUE 100000000
#define BOOST 1000
#define SIGNAL_CHECK_S 0.05
#define CLOCK_STRIDE 16
#define CLOCK_STRIDE_MAX_OPS 2048
#define MAX_SIMPLIFY_PRECONDITIONS 5

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ------------------------------------------------------------------------------------------------------------
 * Compiled task
 * ---------------------------------------------------------------------------------------------------------- */

typedef struct {
    int32_t var, val;
} Fact;

/* Successor generator node: operators applicable once the tests above hold, then switches on further vars. */
typedef struct {
    int32_t leaf_start, leaf_count;
    int32_t sw_start, sw_count;
} GenNode;

typedef struct {
    int32_t var;
    int32_t dense;       /* 1: table indexed by value; 0: sorted (value, child) pairs */
    int32_t table_start; /* into gen_table */
    int32_t count;       /* dense: domain size; sparse: number of pairs */
} GenSwitch;

/* an offer of a group: unary operator u makes fact e */
typedef struct { int32_t u, e; } Offer;

/* Unary operators of the relaxation for one cost view (by cost, or unit). The unary operators left of one
 * operator share its preconditions and have consecutive ids: they form a group, whose preconditions are counted
 * once (the exploration then enqueues the group's effects in id order, as it would one by one). */
typedef struct {
    int built;
    int32_t n;
    int32_t *pre_start; /* n + 1 */
    int32_t *pre;       /* prop ids, sorted, unique */
    int32_t *eff;       /* prop id */
    int32_t *opno;      /* operator index */
    int32_t ngroups;
    int32_t *group_first;   /* ngroups + 1: unary ops group_first[g] .. group_first[g + 1] - 1 */
    int32_t *prec_of_start; /* nfacts + 1 */
    int32_t *prec_of;       /* group ids */
    Offer *offers;          /* n: (u, eff[u]) side by side, as the exploration reads them */
} Relaxation;

typedef struct {
    PyObject_HEAD
    int32_t nvars, nfacts, nops, nwords;
    int32_t *dom, *offset;
    int32_t *word, *shift; /* packing */
    uint64_t *mask;
    int32_t *pre_start; Fact *pre;   /* sorted preconditions (prevail and effect conditions) */
    int32_t *eff_start; Fact *eff;   /* (var, post) */
    int64_t *cost;
    int unit_cost;
    /* successor generator */
    GenNode *gen_nodes; int32_t n_gen_nodes;
    GenSwitch *gen_sw; int32_t n_gen_sw;
    int32_t *gen_ops; int32_t n_gen_ops;
    int32_t *gen_table; int32_t n_gen_table;
    Relaxation relax[2]; /* 0: by cost, 1: unit */
} TaskObject;

/* growable int32 buffer */
typedef struct { int32_t *a; int64_t n, cap; } IVec;

static int ivec_push(IVec *v, int32_t x) {
    if (v->n == v->cap) {
        int64_t cap = v->cap ? 2 * v->cap : 64;
        int32_t *a = realloc(v->a, (size_t)cap * sizeof(int32_t));
        if (!a) return -1;
        v->a = a; v->cap = cap;
    }
    v->a[v->n++] = x;
    return 0;
}

static void relaxation_free(Relaxation *r) {
    free(r->pre_start); free(r->pre); free(r->eff); free(r->opno); free(r->prec_of_start); free(r->prec_of);
    free(r->group_first); free(r->offers);
    memset(r, 0, sizeof(*r));
}

static void task_dealloc(TaskObject *self) {
    free(self->dom); free(self->offset); free(self->word); free(self->shift); free(self->mask);
    free(self->pre_start); free(self->pre); free(self->eff_start); free(self->eff); free(self->cost);
    free(self->gen_nodes); free(self->gen_sw); free(self->gen_ops); free(self->gen_table);
    relaxation_free(&self->relax[0]);
    relaxation_free(&self->relax[1]);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int fact_cmp(const Fact *a, const Fact *b) {
    if (a->var != b->var) return a->var < b->var ? -1 : 1;
    if (a->val != b->val) return a->val < b->val ? -1 : 1;
    return 0;
}

static int fact_qcmp(const void *a, const void *b) { return fact_cmp(a, b); }

/* ---- successor generator construction (operators sorted by precondition list, stable by index) ---- */

typedef struct {
    TaskObject *t;
    int32_t *order; /* operators in sorted order */
    IVec nodes, sws, ops, table; /* nodes/sws stored as flat int32 quadruples */
} GenBuilder;

/* Whether operator a comes before b in the successor generator's order: their sorted preconditions compared
 * lexicographically, a prefix first, ties by operator index (a total order). */
static inline int op_before(const TaskObject *t, int32_t a, int32_t b) {
    int32_t sa = t->pre_start[a], sb = t->pre_start[b];
    int32_t na = t->pre_start[a + 1] - sa, nb = t->pre_start[b + 1] - sb;
    const Fact *fa = t->pre + sa, *fb = t->pre + sb;
    int32_t n = na < nb ? na : nb;
    for (int32_t i = 0; i < n; i++) {
        if (fa[i].var != fb[i].var) return fa[i].var < fb[i].var;
        if (fa[i].val != fb[i].val) return fa[i].val < fb[i].val;
    }
    if (na != nb) return na < nb;
    return a < b;
}

/* Sorts ops[0:n] by op_before (a total order: any sort gives this order); tmp has room for n. */
static void sort_ops(const TaskObject *t, int32_t *ops, int32_t *tmp, int32_t n) {
    for (int32_t lo = 0; lo < n; lo += 8) { /* runs of 8 by insertion */
        int32_t hi = lo + 8 < n ? lo + 8 : n;
        for (int32_t x = lo + 1; x < hi; x++) {
            int32_t v = ops[x], y = x;
            while (y > lo && op_before(t, v, ops[y - 1])) { ops[y] = ops[y - 1]; y--; }
            ops[y] = v;
        }
    }
    int32_t *src = ops, *dst = tmp;
    for (int32_t width = 8; width < n; width *= 2) {
        for (int32_t lo = 0; lo < n; lo += 2 * width) {
            int32_t mid = lo + width < n ? lo + width : n, hi = lo + 2 * width < n ? lo + 2 * width : n;
            int32_t i = lo, j = mid, k = lo;
            while (i < mid && j < hi) dst[k++] = op_before(t, src[j], src[i]) ? src[j++] : src[i++];
            while (i < mid) dst[k++] = src[i++];
            while (j < hi) dst[k++] = src[j++];
        }
        int32_t *sw = src; src = dst; dst = sw;
    }
    if (src != ops) memcpy(ops, src, sizeof(int32_t) * (size_t)n);
}

static int32_t pre_count(const TaskObject *t, int32_t op) { return t->pre_start[op + 1] - t->pre_start[op]; }
static const Fact *pre_at(const TaskObject *t, int32_t op, int32_t depth) { return t->pre + t->pre_start[op] + depth; }

/* var of the depth-th condition, or -1 past the end */
static int32_t op_var(const TaskObject *t, int32_t op, int32_t depth) {
    return depth == pre_count(t, op) ? -1 : pre_at(t, op, depth)->var;
}

/* Builds the node for operators order[begin:end] having passed ``depth`` tests; returns its index or -1. */
static int32_t gen_build(GenBuilder *b, int32_t depth, int32_t begin, int32_t end) {
    TaskObject *t = b->t;
    int32_t node = (int32_t)(b->nodes.n / 4);
    for (int k = 0; k < 4; k++)
        if (ivec_push(&b->nodes, 0) < 0) return -1;
    int32_t i = begin;
    /* leaf: operators with no further conditions come first in sorted order */
    int32_t leaf_start = (int32_t)b->ops.n, leaf_count = 0;
    while (i < end && op_var(t, b->order[i], depth) == -1) {
        if (ivec_push(&b->ops, b->order[i]) < 0) return -1;
        leaf_count++; i++;
    }
    /* groups by variable, each a switch over values; children built after this node's switch list */
    int32_t n_groups = 0;
    int32_t j = i;
    while (j < end) {
        int32_t var = op_var(t, b->order[j], depth);
        while (j < end && op_var(t, b->order[j], depth) == var) j++;
        n_groups++;
    }
    int32_t sw_start = (int32_t)(b->sws.n / 4);
    for (int32_t g = 0; g < n_groups; g++)
        for (int k = 0; k < 4; k++)
            if (ivec_push(&b->sws, 0) < 0) return -1;
    int32_t g = 0;
    while (i < end) {
        int32_t var = op_var(t, b->order[i], depth);
        int32_t gend = i;
        while (gend < end && op_var(t, b->order[gend], depth) == var) gend++;
        /* count distinct values */
        int32_t nvals = 0;
        for (int32_t k = i; k < gend; ) {
            int32_t val = pre_at(t, b->order[k], depth)->val;
            while (k < gend && pre_at(t, b->order[k], depth)->val == val) k++;
            nvals++;
        }
        int32_t dom = t->dom[var];
        int dense = dom <= 4 * nvals + 8;
        int32_t table_start = (int32_t)b->table.n;
        int32_t size = dense ? dom : 2 * nvals;
        for (int32_t k = 0; k < size; k++)
            if (ivec_push(&b->table, -1) < 0) return -1;
        int32_t slot = 0;
        for (int32_t k = i; k < gend; ) {
            int32_t val = pre_at(t, b->order[k], depth)->val;
            int32_t vend = k;
            while (vend < gend && pre_at(t, b->order[vend], depth)->val == val) vend++;
            int32_t child = gen_build(b, depth + 1, k, vend);
            if (child < 0) return -1;
            if (dense) {
                b->table.a[table_start + val] = child;
            } else {
                b->table.a[table_start + 2 * slot] = val;
                b->table.a[table_start + 2 * slot + 1] = child;
            }
            slot++;
            k = vend;
        }
        int32_t *sw = b->sws.a + 4 * (sw_start + g);
        sw[0] = var; sw[1] = dense; sw[2] = table_start; sw[3] = dense ? dom : nvals;
        g++;
        i = gend;
    }
    int32_t *nd = b->nodes.a + 4 * node;
    nd[0] = leaf_start; nd[1] = leaf_count; nd[2] = sw_start; nd[3] = n_groups;
    return node;
}

static int build_successor_generator(TaskObject *t) {
    GenBuilder b;
    memset(&b, 0, sizeof(b));
    b.t = t;
    b.order = malloc(sizeof(int32_t) * (size_t)(t->nops ? t->nops : 1));
    if (!b.order) return -1;
    for (int32_t i = 0; i < t->nops; i++) b.order[i] = i;
    int32_t *tmp = malloc(sizeof(int32_t) * (size_t)(t->nops ? t->nops : 1));
    if (!tmp) { free(b.order); return -1; }
    sort_ops(t, b.order, tmp, t->nops);
    free(tmp);
    int32_t root = gen_build(&b, 0, 0, t->nops);
    free(b.order);
    if (root != 0) {
        free(b.nodes.a); free(b.sws.a); free(b.ops.a); free(b.table.a);
        return -1;
    }
    t->gen_nodes = (GenNode *)b.nodes.a; t->n_gen_nodes = (int32_t)(b.nodes.n / 4);
    t->gen_sw = (GenSwitch *)b.sws.a; t->n_gen_sw = (int32_t)(b.sws.n / 4);
    t->gen_ops = b.ops.a; t->n_gen_ops = (int32_t)b.ops.n;
    t->gen_table = b.table.a; t->n_gen_table = (int32_t)b.table.n;
    return 0;
}

/* Appends the operators applicable in ``state`` below ``node`` to out (room for every operator: each is in one
 * leaf), in the generator's order; *n counts them. */
static void generate(const TaskObject *t, int32_t node, const int32_t *state, int32_t *restrict out, int64_t *n) {
    const GenNode *nd = &t->gen_nodes[node];
    const int32_t *leaf = t->gen_ops + nd->leaf_start;
    int64_t m = *n;
    for (int32_t k = 0; k < nd->leaf_count; k++) out[m++] = leaf[k];
    *n = m;
    for (int32_t s = 0; s < nd->sw_count; s++) {
        const GenSwitch *sw = &t->gen_sw[nd->sw_start + s];
        int32_t val = state[sw->var], child = -1;
        const int32_t *table = t->gen_table + sw->table_start;
        if (sw->dense) {
            child = table[val];
        } else {
            int32_t lo = 0, hi = sw->count - 1;
            while (lo <= hi) {
                int32_t mid = (lo + hi) / 2, v = table[2 * mid];
                if (v == val) { child = table[2 * mid + 1]; break; }
                if (v < val) lo = mid + 1; else hi = mid - 1;
            }
        }
        if (child >= 0) generate(t, child, state, out, n);
    }
}

/* ---- relaxation: unary operators, dominated ones removed, cross-referenced by precondition ---- */

static int int_qcmp(const void *a, const void *b) {
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

static uint64_t mix64(uint64_t h) {
    h ^= h >> 33; h *= 0xff51afd7ed558ccdULL; h ^= h >> 33; h *= 0xc4ceb9fe1a85ec53ULL; h ^= h >> 33;
    return h;
}

static uint64_t key_hash(const int32_t *pre, int32_t n, int32_t eff) {
    uint64_t h = mix64((uint64_t)(uint32_t)eff * 0x9E3779B97F4A7C15ULL + (uint64_t)n);
    for (int32_t i = 0; i < n; i++) h = mix64(h ^ ((uint64_t)(uint32_t)pre[i] + 0x9E3779B97F4A7C15ULL * (i + 1)));
    return h;
}

typedef struct {
    int32_t *slots; /* unary op id of the best entry, -1 empty */
    uint64_t mask;
} KeyTable;

static int64_t unary_cost(const TaskObject *t, int32_t opno, int unit) { return unit ? 1 : t->cost[opno]; }

static int32_t keytable_find(const KeyTable *kt, const int32_t *pre_start, const int32_t *pres, const int32_t *effs,
                             const int32_t *key, int32_t n, int32_t eff, uint64_t *slot_out) {
    uint64_t i = key_hash(key, n, eff) & kt->mask;
    for (;;) {
        int32_t u = kt->slots[i];
        if (u < 0) { if (slot_out) *slot_out = i; return -1; }
        int32_t m = pre_start[u + 1] - pre_start[u];
        if (effs[u] == eff && m == n && memcmp(pres + pre_start[u], key, sizeof(int32_t) * (size_t)n) == 0) {
            if (slot_out) *slot_out = i;
            return u;
        }
        i = (i + 1) & kt->mask;
    }
}

/* Builds the relaxation; 0 ok, -1 out of memory, -2 when the clock passes ``deadline`` (< 0: none). Dominated
 * unary operators are removed as Fast Downward does: o1 dominates o2 with the same effect if pre(o1) is a subset
 * of pre(o2) (tested for up to MAX_SIMPLIFY_PRECONDITIONS preconditions), cost(o1) <= cost(o2), and one of the two
 * is strict or o1 comes first. Only subsets of a size some unary operator with the same effect has are looked up. */
static int build_relaxation(TaskObject *t, int unit, double deadline) {
    Relaxation *r = &t->relax[unit];
    IVec ps = {0}, pr = {0}, ef = {0}, on = {0};
    int32_t *tmp = NULL, *keep = NULL, *sub = NULL;
    uint8_t *sizes = NULL; /* per fact: bit k set if a unary operator producing it has k preconditions (k < 8) */
    KeyTable kt = {0};
    int rc = -1;
    if (ivec_push(&ps, 0) < 0) goto done;
    /* one unary operator per effect: preconditions = all preconditions of the operator, sorted and unique */
    int32_t maxpre = 0;
    for (int32_t o = 0; o < t->nops; o++) {
        int32_t n = pre_count(t, o);
        if (n > maxpre) maxpre = n;
    }
    tmp = malloc(sizeof(int32_t) * (size_t)(maxpre + 1));
    sub = malloc(sizeof(int32_t) * (size_t)(maxpre + 1));
    if (!tmp || !sub) goto done;
    sizes = calloc((size_t)(t->nfacts ? t->nfacts : 1), 1);
    if (!sizes) goto done;
    for (int32_t o = 0; o < t->nops; o++) {
        if ((o & 4095) == 4095 && deadline >= 0 && now_s() >= deadline) { rc = -2; goto done; }
        int32_t n = pre_count(t, o);
        for (int32_t k = 0; k < n; k++) {
            const Fact *f = pre_at(t, o, k);
            tmp[k] = t->offset[f->var] + f->val;
        }
        if (n > 16) {
            qsort(tmp, (size_t)n, sizeof(int32_t), int_qcmp);
        } else { /* a handful: insertion sort (the same order) */
            for (int32_t x = 1; x < n; x++) {
                int32_t v = tmp[x], y = x;
                while (y > 0 && tmp[y - 1] > v) { tmp[y] = tmp[y - 1]; y--; }
                tmp[y] = v;
            }
        }
        int32_t m = 0;
        for (int32_t k = 0; k < n; k++)
            if (m == 0 || tmp[m - 1] != tmp[k]) tmp[m++] = tmp[k];
        for (int32_t e = t->eff_start[o]; e < t->eff_start[o + 1]; e++) {
            for (int32_t k = 0; k < m; k++)
                if (ivec_push(&pr, tmp[k]) < 0) goto done;
            if (ivec_push(&ps, (int32_t)pr.n) < 0) goto done;
            int32_t prop = t->offset[t->eff[e].var] + t->eff[e].val;
            if (ivec_push(&ef, prop) < 0) goto done;
            if (ivec_push(&on, o) < 0) goto done;
            if (m < 8) sizes[prop] |= (uint8_t)(1u << m);
        }
    }
    int32_t nu = (int32_t)ef.n;
    /* best (cost, id) per (preconditions, effect) key */
    uint64_t cap = 16;
    while (cap < 2 * (uint64_t)nu + 16) cap <<= 1;
    kt.slots = malloc(sizeof(int32_t) * cap);
    keep = malloc(sizeof(int32_t) * (size_t)(nu ? nu : 1));
    if (!kt.slots || !keep) goto done;
    memset(kt.slots, 0xff, sizeof(int32_t) * cap);
    kt.mask = cap - 1;
    for (int32_t u = 0; u < nu; u++) {
        if ((u & 4095) == 4095 && deadline >= 0 && now_s() >= deadline) { rc = -2; goto done; }
        uint64_t slot;
        int32_t n = ps.a[u + 1] - ps.a[u];
        int32_t found = keytable_find(&kt, ps.a, pr.a, ef.a, pr.a + ps.a[u], n, ef.a[u], &slot);
        if (found < 0) {
            kt.slots[slot] = u;
        } else if (unary_cost(t, on.a[u], unit) < unary_cost(t, on.a[found], unit)) {
            kt.slots[slot] = u; /* lower cost wins; ties keep the lower id */
        }
    }
    int32_t kept = 0;
    for (int32_t u = 0; u < nu; u++) {
        if ((u & 4095) == 4095 && deadline >= 0 && now_s() >= deadline) { rc = -2; goto done; }
        int32_t n = ps.a[u + 1] - ps.a[u];
        const int32_t *pre = pr.a + ps.a[u];
        int dominated = keytable_find(&kt, ps.a, pr.a, ef.a, pre, n, ef.a[u], NULL) != u;
        uint8_t present = sizes[ef.a[u]];
        if (!dominated && n <= MAX_SIMPLIFY_PRECONDITIONS && (present & ((1u << n) - 1))) {
            int64_t c = unary_cost(t, on.a[u], unit);
            int32_t full = (1 << n) - 1;
            for (int32_t mask = 0; mask < full && !dominated; mask++) {
                if (!(present & (1u << __builtin_popcount((unsigned)mask)))) continue;
                int32_t m = 0;
                for (int32_t k = 0; k < n; k++)
                    if (mask & (1 << k)) sub[m++] = pre[k];
                int32_t d = keytable_find(&kt, ps.a, pr.a, ef.a, sub, m, ef.a[u], NULL);
                if (d >= 0 && unary_cost(t, on.a[d], unit) <= c) dominated = 1;
            }
        }
        if (!dominated) keep[kept++] = u;
    }
    /* compact the kept unary operators */
    r->n = kept;
    r->pre_start = malloc(sizeof(int32_t) * (size_t)(kept + 1));
    r->eff = malloc(sizeof(int32_t) * (size_t)(kept ? kept : 1));
    r->opno = malloc(sizeof(int32_t) * (size_t)(kept ? kept : 1));
    int64_t npre = 0;
    for (int32_t k = 0; k < kept; k++) npre += ps.a[keep[k] + 1] - ps.a[keep[k]];
    r->pre = malloc(sizeof(int32_t) * (size_t)(npre ? npre : 1));
    r->prec_of_start = calloc((size_t)t->nfacts + 1, sizeof(int32_t));
    r->prec_of = malloc(sizeof(int32_t) * (size_t)(npre ? npre : 1));
    if (!r->pre_start || !r->eff || !r->opno || !r->pre || !r->prec_of_start || !r->prec_of) goto done;
    int32_t pos = 0;
    for (int32_t k = 0; k < kept; k++) {
        int32_t u = keep[k];
        r->pre_start[k] = pos;
        for (int32_t q = ps.a[u]; q < ps.a[u + 1]; q++) r->pre[pos++] = pr.a[q];
        r->eff[k] = ef.a[u];
        r->opno[k] = on.a[u];
    }
    r->pre_start[kept] = pos;
    /* groups: consecutive unary operators of one operator */
    r->group_first = malloc(sizeof(int32_t) * (size_t)(kept + 1));
    if (!r->group_first) goto done;
    int32_t ng = 0;
    for (int32_t k = 0; k < kept; k++)
        if (k == 0 || r->opno[k] != r->opno[k - 1]) r->group_first[ng++] = k;
    r->group_first[ng] = kept;
    r->ngroups = ng;
    /* precondition_of: groups in id order (counting sort) */
    for (int32_t gi = 0; gi < ng; gi++) {
        int32_t u = r->group_first[gi];
        for (int32_t q = r->pre_start[u]; q < r->pre_start[u + 1]; q++) r->prec_of_start[r->pre[q] + 1]++;
    }
    for (int32_t p = 0; p < t->nfacts; p++) r->prec_of_start[p + 1] += r->prec_of_start[p];
    {
        int32_t *fill = malloc(sizeof(int32_t) * (size_t)(t->nfacts ? t->nfacts : 1));
        if (!fill) goto done;
        memcpy(fill, r->prec_of_start, sizeof(int32_t) * (size_t)t->nfacts);
        for (int32_t gi = 0; gi < ng; gi++) {
            int32_t u = r->group_first[gi];
            for (int32_t q = r->pre_start[u]; q < r->pre_start[u + 1]; q++) r->prec_of[fill[r->pre[q]]++] = gi;
        }
        free(fill);
    }
    r->offers = malloc(sizeof(Offer) * (size_t)(kept ? kept : 1));
    if (!r->offers) goto done;
    for (int32_t k = 0; k < kept; k++) { r->offers[k].u = k; r->offers[k].e = r->eff[k]; }
    r->built = 1;
    rc = 0;
done:
    if (rc < 0) relaxation_free(r);
    free(ps.a); free(pr.a); free(ef.a); free(on.a); free(tmp); free(sub); free(kt.slots); free(keep); free(sizes);
    return rc;
}

/* ---- Task construction from Python ---- */

static int get_int(PyObject *o, int64_t *out, const char *what) {
    long long v = PyLong_AsLongLong(o);
    if (v == -1 && PyErr_Occurred()) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: not an integer", what);
        return -1;
    }
    *out = v;
    return 0;
}

/* Reads a sequence of int tuples of the given arity into out (n x arity). */
static int read_tuples(PyObject *seq, int arity, IVec *out, const char *what) {
    PyObject *fast = PySequence_Fast(seq, what);
    if (!fast) return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *item = PySequence_Fast_GET_ITEM(fast, i);
        PyObject *tf = PySequence_Fast(item, what);
        if (!tf) { Py_DECREF(fast); return -1; }
        if (PySequence_Fast_GET_SIZE(tf) != arity) {
            Py_DECREF(tf); Py_DECREF(fast);
            PyErr_Format(PyExc_ValueError, "%s: expected tuples of %d integers", what, arity);
            return -1;
        }
        for (int k = 0; k < arity; k++) {
            int64_t v;
            if (get_int(PySequence_Fast_GET_ITEM(tf, k), &v, what) < 0 || v < INT32_MIN || v > INT32_MAX) {
                if (!PyErr_Occurred()) PyErr_Format(PyExc_ValueError, "%s: integer out of range", what);
                Py_DECREF(tf); Py_DECREF(fast);
                return -1;
            }
            if (ivec_push(out, (int32_t)v) < 0) { Py_DECREF(tf); Py_DECREF(fast); PyErr_NoMemory(); return -1; }
        }
        Py_DECREF(tf);
    }
    Py_DECREF(fast);
    return 0;
}

static int check_fact(TaskObject *t, int32_t var, int32_t val, int any_ok, const char *what, Py_ssize_t op) {
    if (var < 0 || var >= t->nvars || val < (any_ok ? -1 : 0) || val >= t->dom[var]) {
        PyErr_Format(PyExc_ValueError, "%s %zd: fact (%d, %d) out of range", what, op, (int)var, (int)val);
        return -1;
    }
    return 0;
}

static PyObject *s_prevail, *s_effects, *s_cost; /* interned attribute names */
static PyTypeObject *TaskType_ptr; /* the Task type (defined below) */

/* Sets the variables' domain sizes and the state packing; -1 with an exception set on bad sizes or no memory. */
static int task_set_domains(TaskObject *t, const int64_t *doms, int32_t nvars) {
    t->nvars = nvars;
    t->dom = malloc(sizeof(int32_t) * (size_t)(t->nvars + 1));
    t->offset = malloc(sizeof(int32_t) * (size_t)(t->nvars + 1));
    t->word = malloc(sizeof(int32_t) * (size_t)(t->nvars + 1));
    t->shift = malloc(sizeof(int32_t) * (size_t)(t->nvars + 1));
    t->mask = malloc(sizeof(uint64_t) * (size_t)(t->nvars + 1));
    if (!t->dom || !t->offset || !t->word || !t->shift || !t->mask) { PyErr_NoMemory(); return -1; }
    int64_t nfacts = 0;
    int32_t w = 0, used = 0;
    for (int32_t v = 0; v < t->nvars; v++) {
        int64_t d = doms[v];
        if (d < 1 || d > INT32_MAX / 2) { PyErr_SetString(PyExc_ValueError, "domain sizes must be >= 1"); return -1; }
        t->dom[v] = (int32_t)d;
        t->offset[v] = (int32_t)nfacts;
        nfacts += d;
        if (nfacts > INT32_MAX / 2) { PyErr_SetString(PyExc_ValueError, "too many facts"); return -1; }
        int bits = 1;
        while (bits < 63 && ((int64_t)1 << bits) < d) bits++;
        if (used + bits > 64) { w++; used = 0; }
        t->word[v] = w; t->shift[v] = used; t->mask[v] = (((uint64_t)1 << bits) - 1) << used;
        used += bits;
    }
    t->nfacts = (int32_t)nfacts;
    t->nwords = t->nvars ? w + 1 : 1;
    return 0;
}

/* The operators of a task being built, in the arrays TaskObject keeps (see ops_add, ops_finish). */
typedef struct { IVec pre, eff, pstart, estart; int unit; } OpsBuilder;

static void ops_free(OpsBuilder *b) { free(b->pre.a); free(b->eff.a); free(b->pstart.a); free(b->estart.a); }

/* Allocates the costs of nops operators; -1 with an exception set. */
static int ops_start(TaskObject *t, OpsBuilder *b, Py_ssize_t nops) {
    if (nops > INT32_MAX / 4) { PyErr_SetString(PyExc_ValueError, "too many operators"); return -1; }
    t->nops = (int32_t)nops;
    t->cost = malloc(sizeof(int64_t) * (size_t)(nops ? nops : 1));
    if (!t->cost) { PyErr_NoMemory(); return -1; }
    b->unit = 1;
    if (ivec_push(&b->pstart, 0) < 0 || ivec_push(&b->estart, 0) < 0) { PyErr_NoMemory(); return -1; }
    return 0;
}

/* Adds operator i: nprev prevail conditions (var, val), neff effects (var, pre, post) with pre -1 for any, cost c;
 * -1 with an exception set. */
static int ops_add(TaskObject *t, OpsBuilder *b, Py_ssize_t i, const int32_t *prev, int64_t nprev,
                   const int32_t *effs, int64_t neff, int64_t c, int use_costs) {
    if (c < 0) { PyErr_Format(PyExc_ValueError, "operator %zd: negative cost", i); return -1; }
    if (c > MAX_COST_VALUE) {
        PyErr_Format(PyExc_ValueError, "operator %zd: cost above %d", i, MAX_COST_VALUE);
        return -1;
    }
    t->cost[i] = use_costs ? c : 1;
    if (t->cost[i] != 1) b->unit = 0;
    for (int64_t k = 0; k < nprev; k++) {
        int32_t var = prev[2 * k], val = prev[2 * k + 1];
        if (check_fact(t, var, val, 0, "operator", i) < 0) return -1;
        if (ivec_push(&b->pre, var) < 0 || ivec_push(&b->pre, val) < 0) { PyErr_NoMemory(); return -1; }
    }
    for (int64_t k = 0; k < neff; k++) {
        const int32_t *e = effs + 3 * k;
        if (check_fact(t, e[0], e[1], 1, "operator", i) < 0 || check_fact(t, e[0], e[2], 0, "operator", i) < 0) {
            return -1;
        }
        if (e[1] >= 0 && (ivec_push(&b->pre, e[0]) < 0 || ivec_push(&b->pre, e[1]) < 0)) {
            PyErr_NoMemory(); return -1;
        }
        if (ivec_push(&b->eff, e[0]) < 0 || ivec_push(&b->eff, e[2]) < 0) { PyErr_NoMemory(); return -1; }
    }
    /* sort this operator's preconditions (a handful: insertion sort; facts are totally ordered, so any sort
     * gives the same order) */
    int64_t start = b->pstart.a[b->pstart.n - 1];
    Fact *facts = (Fact *)(b->pre.a + 2 * start);
    int64_t nfacts = b->pre.n / 2 - start;
    if (nfacts > 16) {
        qsort(facts, (size_t)nfacts, sizeof(Fact), fact_qcmp);
    } else {
        for (int64_t x = 1; x < nfacts; x++) {
            Fact f = facts[x];
            int64_t y = x;
            while (y > 0 && fact_cmp(&facts[y - 1], &f) > 0) { facts[y] = facts[y - 1]; y--; }
            facts[y] = f;
        }
    }
    if (ivec_push(&b->pstart, (int32_t)(b->pre.n / 2)) < 0 || ivec_push(&b->estart, (int32_t)(b->eff.n / 2)) < 0) {
        PyErr_NoMemory(); return -1;
    }
    return 0;
}

/* Hands the operators to the task and builds its successor generator; -1 with an exception set. */
static int ops_finish(TaskObject *t, OpsBuilder *b) {
    t->unit_cost = b->unit;
    t->pre_start = b->pstart.a; b->pstart.a = NULL;
    t->eff_start = b->estart.a; b->estart.a = NULL;
    t->pre = (Fact *)b->pre.a; b->pre.a = NULL;
    t->eff = (Fact *)b->eff.a; b->eff.a = NULL;
    if (!t->pre) { t->pre = malloc(sizeof(Fact)); if (!t->pre) { PyErr_NoMemory(); return -1; } }
    if (!t->eff) { t->eff = malloc(sizeof(Fact)); if (!t->eff) { PyErr_NoMemory(); return -1; } }
    if (build_successor_generator(t) < 0) { PyErr_NoMemory(); return -1; }
    return 0;
}

static int past_deadline(Py_ssize_t i, double deadline) {
    if ((i & 1023) == 1023 && deadline >= 0 && now_s() >= deadline) {
        PyErr_SetString(PyExc_TimeoutError, "time limit reached while compiling the task");
        return 1;
    }
    return 0;
}

static PyObject *task_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"domains", "operators", "use_costs", "timeout", NULL};
    PyObject *domains, *operators;
    int use_costs = 1;
    double timeout = -1.0;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OO|pd", kwlist, &domains, &operators, &use_costs, &timeout))
        return NULL;
    double deadline = timeout >= 0 ? now_s() + timeout : -1.0;
    TaskObject *t = (TaskObject *)type->tp_alloc(type, 0);
    if (!t) return NULL;
    PyObject *dfast = NULL, *ofast = NULL;
    IVec tup = {0};
    OpsBuilder ob = {0};
    int64_t *doms = NULL;

    dfast = PySequence_Fast(domains, "domains must be a sequence");
    if (!dfast) goto fail;
    Py_ssize_t nvars = PySequence_Fast_GET_SIZE(dfast);
    if (nvars > INT32_MAX / 4) { PyErr_SetString(PyExc_ValueError, "too many variables"); goto fail; }
    doms = malloc(sizeof(int64_t) * (size_t)(nvars + 1));
    if (!doms) { PyErr_NoMemory(); goto fail; }
    for (Py_ssize_t v = 0; v < nvars; v++) {
        if (get_int(PySequence_Fast_GET_ITEM(dfast, v), &doms[v], "domain size") < 0) goto fail;
    }
    if (task_set_domains(t, doms, (int32_t)nvars) < 0) goto fail;

    ofast = PySequence_Fast(operators, "operators must be a sequence");
    if (!ofast) goto fail;
    Py_ssize_t nops = PySequence_Fast_GET_SIZE(ofast);
    if (ops_start(t, &ob, nops) < 0) goto fail;
    for (Py_ssize_t i = 0; i < nops; i++) {
        if (past_deadline(i, deadline)) goto fail;
        PyObject *op = PySequence_Fast_GET_ITEM(ofast, i);
        PyObject *prevail, *effects, *costobj;
        if (PyTuple_Check(op) && PyTuple_GET_SIZE(op) == 4) { /* a SasOperator (a named tuple): by position */
            prevail = PyTuple_GET_ITEM(op, 1); effects = PyTuple_GET_ITEM(op, 2); costobj = PyTuple_GET_ITEM(op, 3);
            Py_INCREF(prevail); Py_INCREF(effects); Py_INCREF(costobj);
        } else {
            prevail = PyObject_GetAttr(op, s_prevail);
            effects = prevail ? PyObject_GetAttr(op, s_effects) : NULL;
            costobj = effects ? PyObject_GetAttr(op, s_cost) : NULL;
        }
        int ok = costobj != NULL;
        tup.n = 0;
        int64_t c = 1;
        if (ok) ok = get_int(costobj, &c, "operator cost") == 0;
        if (ok) ok = read_tuples(prevail, 2, &tup, "prevail conditions") == 0;
        int64_t nprev = tup.n / 2;
        if (ok) ok = read_tuples(effects, 3, &tup, "effects") == 0;
        Py_XDECREF(prevail); Py_XDECREF(effects); Py_XDECREF(costobj);
        if (!ok) goto fail;
        int64_t neff = (tup.n - 2 * nprev) / 3;
        if (ops_add(t, &ob, i, tup.a, nprev, tup.a + 2 * nprev, neff, c, use_costs) < 0) goto fail;
    }
    if (ops_finish(t, &ob) < 0) goto fail;
    Py_DECREF(dfast); Py_DECREF(ofast);
    free(tup.a); free(doms);
    return (PyObject *)t;
fail:
    Py_XDECREF(dfast); Py_XDECREF(ofast);
    ops_free(&ob); free(tup.a); free(doms);
    Py_DECREF(t);
    return NULL;
}

/* Reads a sequence of ints in [0, bound) into out; -1 with an exception set. */
static int read_indices(PyObject *seq, IVec *out, int64_t bound, const char *what) {
    PyObject *fast = PySequence_Fast(seq, what);
    if (!fast) return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    for (Py_ssize_t i = 0; i < n; i++) {
        int64_t v;
        if (get_int(PySequence_Fast_GET_ITEM(fast, i), &v, what) < 0) { Py_DECREF(fast); return -1; }
        if (v < 0 || v >= bound) {
            Py_DECREF(fast);
            PyErr_Format(PyExc_ValueError, "%s: index %lld out of range", what, (long long)v);
            return -1;
        }
        if (ivec_push(out, (int32_t)v) < 0) { Py_DECREF(fast); PyErr_NoMemory(); return -1; }
    }
    Py_DECREF(fast);
    return 0;
}

/* The box domain's task (planner/sas.py's variables and operators, in its operators' order) built from its
 * numbers, without a Python object per operator. */
static PyObject *box_task(PyObject *module, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"locations", "boxes", "moves", "places", "movable", "manipulation_cost", "impossible",
                             "use_costs", "timeout", NULL};
    long long nloc_ll, nbox_ll, mcost;
    PyObject *moves, *places, *movable;
    int impossible = 0, use_costs = 1;
    double timeout = -1.0;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "LLOOOLp|pd", kwlist, &nloc_ll, &nbox_ll, &moves, &places, &movable,
                                     &mcost, &impossible, &use_costs, &timeout))
        return NULL;
    if (nloc_ll < 1 || nbox_ll < 0 || nloc_ll > INT32_MAX / 4 || nbox_ll > 100000) {
        PyErr_SetString(PyExc_ValueError, "box task: bad numbers of locations or boxes");
        return NULL;
    }
    int32_t nloc = (int32_t)nloc_ll, nbox = (int32_t)nbox_ll;
    double deadline = timeout >= 0 ? now_s() + timeout : -1.0;
    TaskObject *t = (TaskObject *)TaskType_ptr->tp_alloc(TaskType_ptr, 0);
    if (!t) return NULL;
    IVec mv = {0}, pl = {0}, bx = {0};
    OpsBuilder ob = {0};
    int64_t *doms = NULL;
    int32_t nvars = 2 + 3 * nbox + (impossible ? 1 : 0);
    doms = malloc(sizeof(int64_t) * (size_t)nvars);
    if (!doms) { PyErr_NoMemory(); goto fail; }
    doms[0] = nloc;
    for (int32_t i = 0; i < nbox; i++) { doms[1 + 3 * i] = nloc + 1; doms[2 + 3 * i] = 2; doms[3 + 3 * i] = nbox + 1; }
    doms[1 + 3 * nbox] = 2;
    if (impossible) doms[2 + 3 * nbox] = 2;
    if (task_set_domains(t, doms, nvars) < 0) goto fail;
    {
        PyObject *fast = PySequence_Fast(moves, "moves");
        if (!fast) goto fail;
        Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
        if (n % 3) { Py_DECREF(fast); PyErr_SetString(PyExc_ValueError, "moves: (a, b, cost) triples"); goto fail; }
        for (Py_ssize_t i = 0; i < n; i++) {
            int64_t v;
            if (get_int(PySequence_Fast_GET_ITEM(fast, i), &v, "moves") < 0) { Py_DECREF(fast); goto fail; }
            if (i % 3 != 2 && (v < 0 || v >= nloc)) {
                Py_DECREF(fast);
                PyErr_Format(PyExc_ValueError, "moves: location %lld out of range", (long long)v);
                goto fail;
            }
            if (v < INT32_MIN || v > INT32_MAX || ivec_push(&mv, (int32_t)v) < 0) {
                Py_DECREF(fast);
                if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "moves: integer out of range");
                goto fail;
            }
        }
        Py_DECREF(fast);
    }
    if (read_indices(places, &pl, nloc, "places") < 0 || read_indices(movable, &bx, nbox, "movable") < 0) goto fail;
    int64_t nmoves = mv.n / 3, k = bx.n;
    int64_t nops = nmoves + pl.n * 2 * k * k;
    if (ops_start(t, &ob, (Py_ssize_t)nops) < 0) goto fail;
    Py_ssize_t i = 0;
    for (int64_t m = 0; m < nmoves; m++, i++) {
        if (past_deadline(i, deadline)) goto fail;
        int32_t eff[3] = {0, mv.a[3 * m], mv.a[3 * m + 1]};
        if (ops_add(t, &ob, i, NULL, 0, eff, 1, mv.a[3 * m + 2], use_costs) < 0) goto fail;
    }
    const int32_t held = nloc, none = nbox, hand = 1 + 3 * nbox, T = 0, F = 1, CLR = 0;
    for (int64_t p = 0; p < pl.n; p++) {
        int32_t il = pl.a[p];
        int32_t at[2] = {0, il};
        for (int64_t x = 0; x < k; x++) {
            int32_t bi = bx.a[x], lv = 1 + 3 * bi, fv = 2 + 3 * bi, tv = 3 + 3 * bi;
            if (past_deadline(i, deadline)) goto fail;
            int32_t pick[12] = {lv, il, held, fv, T, F, tv, CLR, none, hand, T, F};
            if (ops_add(t, &ob, i++, at, 1, pick, 4, mcost, use_costs) < 0) goto fail;
            int32_t put[12] = {lv, held, il, fv, -1, T, tv, -1, CLR, hand, -1, T};
            if (ops_add(t, &ob, i++, at, 1, put, 4, mcost, use_costs) < 0) goto fail;
            for (int64_t y = 0; y < k; y++) {
                int32_t ui = bx.a[y];
                if (ui == bi) continue;
                int32_t lu = 1 + 3 * ui, tu = 3 + 3 * ui, on = 1 + bi - (bi > ui);
                int32_t both[4] = {0, il, lu, il};
                int32_t stack[12] = {lv, held, il, tu, CLR, on, tv, -1, CLR, hand, -1, T};
                if (ops_add(t, &ob, i++, both, 2, stack, 4, mcost, use_costs) < 0) goto fail;
                int32_t unstack[12] = {lv, il, held, tu, on, CLR, tv, CLR, none, hand, T, F};
                if (ops_add(t, &ob, i++, at, 1, unstack, 4, mcost, use_costs) < 0) goto fail;
            }
        }
    }
    if (i != nops) { PyErr_SetString(PyExc_ValueError, "movable boxes must be distinct"); goto fail; }
    if (ops_finish(t, &ob) < 0) goto fail;
    free(mv.a); free(pl.a); free(bx.a); free(doms);
    return (PyObject *)t;
fail:
    ops_free(&ob); free(mv.a); free(pl.a); free(bx.a); free(doms);
    Py_DECREF(t);
    return NULL;
}

/* A map's numbers: (loc_index, moves, labels, components). loc_index maps each location to its position; moves
 * are the directed moves, flat (from, to, cost) location indices, in the order a dict keyed by (from, to) gets
 * them from the edges, (a, b) then (b, a) for each edge a != b, a later duplicate keeping the first one's place
 * and setting its cost (the cost is 1 each without use_costs); labels is None when the locations are connected,
 * else each location's component id, ids numbered in the order of each component's first location. */
static PyObject *map_numbers(PyObject *module, PyObject *args) {
    PyObject *locations, *edges;
    int use_costs = 1;
    if (!PyArg_ParseTuple(args, "O!O!p", &PyTuple_Type, &locations, &PyTuple_Type, &edges, &use_costs)) return NULL;
    Py_ssize_t nloc = PyTuple_GET_SIZE(locations), nedge = PyTuple_GET_SIZE(edges);
    if (nloc > INT32_MAX / 4 || nedge > INT32_MAX / 8) { PyErr_SetString(PyExc_ValueError, "map too large"); return NULL; }
    PyObject *index = PyDict_New(), *moves = NULL, *labels = NULL, *result = NULL;
    int32_t *root = NULL, *slot = NULL, *flat = NULL;
    int64_t nmoves = 0;
    if (!index) return NULL;
    for (Py_ssize_t i = 0; i < nloc; i++) {
        PyObject *num = PyLong_FromSsize_t(i);
        if (!num) goto out;
        int rc = PyDict_SetDefault(index, PyTuple_GET_ITEM(locations, i), num) != NULL ? 0 : -1;
        Py_DECREF(num);
        if (rc < 0) goto out;
        if (PyDict_GET_SIZE(index) != i + 1) {
            PyErr_SetString(PyExc_KeyError, "duplicate location");
            goto out;
        }
    }
    root = malloc(sizeof(int32_t) * (size_t)(nloc + 1));
    int64_t cap = 4; /* open addressing over (from, to) pairs: at most 2 * nedge keys, load below one half */
    while (cap < 4 * nedge + 4) cap *= 2;
    slot = malloc(sizeof(int32_t) * (size_t)cap);
    flat = malloc(sizeof(int32_t) * (size_t)(6 * nedge + 1));
    if (!root || !slot || !flat) { PyErr_NoMemory(); goto out; }
    memset(slot, 0xff, sizeof(int32_t) * (size_t)cap);
    for (Py_ssize_t i = 0; i < nloc; i++) root[i] = (int32_t)i;
    for (Py_ssize_t e = 0; e < nedge; e++) {
        PyObject *edge = PyTuple_GET_ITEM(edges, e);
        if (!PyTuple_Check(edge) || PyTuple_GET_SIZE(edge) != 3) {
            PyErr_SetString(PyExc_TypeError, "edges must be (a, b, cost) tuples");
            goto out;
        }
        PyObject *a = PyTuple_GET_ITEM(edge, 0), *b = PyTuple_GET_ITEM(edge, 1);
        PyObject *ia = PyDict_GetItemWithError(index, a), *ib = ia ? PyDict_GetItemWithError(index, b) : NULL;
        if (!ia || !ib) {
            if (!PyErr_Occurred()) PyErr_Format(PyExc_LookupError, "edge (%S, %S) has an unknown location", a, b);
            goto out;
        }
        int64_t cost;
        if (get_int(PyTuple_GET_ITEM(edge, 2), &cost, "edge cost") < 0) goto out;
        if (cost < INT32_MIN || cost > INT32_MAX) { PyErr_SetString(PyExc_ValueError, "edge cost out of range"); goto out; }
        int32_t x = (int32_t)PyLong_AsLong(ia), y = (int32_t)PyLong_AsLong(ib);
        /* union-find with path halving, as graphs.component_labels */
        int32_t ra = x, rb = y;
        while (root[ra] != ra) { root[ra] = root[root[ra]]; ra = root[ra]; }
        while (root[rb] != rb) { root[rb] = root[root[rb]]; rb = root[rb]; }
        if (ra != rb) root[ra] = rb;
        if (x == y) continue;
        int32_t c = use_costs ? (int32_t)cost : 1;
        for (int dir = 0; dir < 2; dir++) {
            int32_t from = dir ? y : x, to = dir ? x : y;
            uint64_t h = mix64(((uint64_t)(uint32_t)from << 32) | (uint32_t)to) & (uint64_t)(cap - 1);
            for (;;) {
                int32_t m = slot[h];
                if (m < 0) {
                    slot[h] = (int32_t)nmoves;
                    flat[3 * nmoves] = from; flat[3 * nmoves + 1] = to; flat[3 * nmoves + 2] = c;
                    nmoves++;
                    break;
                }
                if (flat[3 * m] == from && flat[3 * m + 1] == to) { flat[3 * m + 2] = c; break; }
                h = (h + 1) & (uint64_t)(cap - 1);
            }
        }
    }
    moves = PyTuple_New((Py_ssize_t)(3 * nmoves));
    if (!moves) goto out;
    for (int64_t k = 0; k < 3 * nmoves; k++) {
        PyObject *num = PyLong_FromLong(flat[k]);
        if (!num) goto out;
        PyTuple_SET_ITEM(moves, (Py_ssize_t)k, num);
    }
    int connected = 1;
    for (Py_ssize_t i = 0; i < nloc; i++) {
        int32_t r = root[i];
        while (root[r] != r) r = root[r];
        root[i] = r;
        if (r != root[0]) connected = 0;
    }
    int32_t count = 1;
    if (connected) {
        labels = Py_None; Py_INCREF(labels);
    } else {
        /* ids in the order of each component's first location: flat[] reused as root -> id */
        free(flat);
        flat = malloc(sizeof(int32_t) * (size_t)(nloc + 1));
        if (!flat) { PyErr_NoMemory(); goto out; }
        int32_t *id = flat;
        for (Py_ssize_t i = 0; i < nloc; i++) id[i] = -1;
        count = 0;
        labels = PyList_New(nloc);
        if (!labels) goto out;
        for (Py_ssize_t i = 0; i < nloc; i++) {
            int32_t r = root[i];
            if (id[r] < 0) id[r] = count++;
            PyObject *num = PyLong_FromLong(id[r]);
            if (!num) goto out;
            PyList_SET_ITEM(labels, i, num);
        }
    }
    result = Py_BuildValue("(OOOi)", index, moves, labels, (int)count);
out:
    Py_XDECREF(index); Py_XDECREF(moves); Py_XDECREF(labels);
    free(root); free(slot); free(flat);
    return result;
}

/* The compiled operators as lists, for tests: (domains, pre_start, pre (var, val) flat, eff_start, eff flat,
 * costs). */
static PyObject *task_arrays(TaskObject *t, PyObject *unused) {
    PyObject *dom = PyList_New(t->nvars), *ps = PyList_New(t->nops + 1), *es = PyList_New(t->nops + 1);
    PyObject *cost = PyList_New(t->nops);
    int32_t npre = t->pre_start[t->nops], neff = t->eff_start[t->nops];
    PyObject *pre = PyList_New(2 * npre), *eff = PyList_New(2 * neff);
    if (!dom || !ps || !es || !cost || !pre || !eff) goto fail;
    for (int32_t v = 0; v < t->nvars; v++) PyList_SET_ITEM(dom, v, PyLong_FromLong(t->dom[v]));
    for (int32_t o = 0; o <= t->nops; o++) {
        PyList_SET_ITEM(ps, o, PyLong_FromLong(t->pre_start[o]));
        PyList_SET_ITEM(es, o, PyLong_FromLong(t->eff_start[o]));
    }
    for (int32_t o = 0; o < t->nops; o++) PyList_SET_ITEM(cost, o, PyLong_FromLongLong(t->cost[o]));
    for (int32_t f = 0; f < npre; f++) {
        PyList_SET_ITEM(pre, 2 * f, PyLong_FromLong(t->pre[f].var));
        PyList_SET_ITEM(pre, 2 * f + 1, PyLong_FromLong(t->pre[f].val));
    }
    for (int32_t f = 0; f < neff; f++) {
        PyList_SET_ITEM(eff, 2 * f, PyLong_FromLong(t->eff[f].var));
        PyList_SET_ITEM(eff, 2 * f + 1, PyLong_FromLong(t->eff[f].val));
    }
    return Py_BuildValue("(NNNNNN)", dom, ps, pre, es, eff, cost);
fail:
    Py_XDECREF(dom); Py_XDECREF(ps); Py_XDECREF(es); Py_XDECREF(cost); Py_XDECREF(pre); Py_XDECREF(eff);
    return PyErr_NoMemory();
}

/* ------------------------------------------------------------------------------------------------------------
 * Search
 * ---------------------------------------------------------------------------------------------------------- */

/* h^add exploration queue: a bucket queue (LIFO buckets) that turns into a binary heap on large keys, as in
 * Fast Downward's AdaptiveQueue; the heap follows the standard library's push/pop discipline. */
typedef struct { int32_t key, val; } QEntry; /* keys are h^add costs, at most 2 * MAX_COST_VALUE + 1 */

typedef struct {
    int heap_mode;
    /* bucket mode */
    IVec *buckets; int64_t nbuckets, bcap;
    int64_t current, num_entries, num_pushes;
    /* heap mode */
    QEntry *heap; int64_t hn, hcap;
} PropQueue;

static void pq_free(PropQueue *q) {
    for (int64_t i = 0; i < q->bcap; i++) free(q->buckets[i].a);
    free(q->buckets); free(q->heap);
    memset(q, 0, sizeof(*q));
}

static int heap_reserve(PropQueue *q, int64_t n) {
    if (n <= q->hcap) return 0;
    int64_t cap = q->hcap ? q->hcap : 64;
    while (cap < n) cap *= 2;
    QEntry *h = realloc(q->heap, sizeof(QEntry) * (size_t)cap);
    if (!h) return -1;
    q->heap = h; q->hcap = cap;
    return 0;
}

/* "a comes after b" in the min-heap on keys (the heap's comparison: greater key) */
#define QAFTER(a, b) ((a).key > (b).key)

static inline void heap_sift_up(QEntry *h, int64_t hole, int64_t top, QEntry value) {
    int64_t parent = (hole - 1) / 2;
    while (hole > top && QAFTER(h[parent], value)) {
        h[hole] = h[parent];
        hole = parent;
        parent = (hole - 1) / 2;
    }
    h[hole] = value;
}

/* libstdc++'s __adjust_heap: the hole goes down to a leaf along the first of the smaller children (chosen
 * without a branch), then ``value`` sifts up from there. */
static inline void heap_adjust(QEntry *h, int64_t hole, int64_t len, QEntry value) {
    int64_t top = hole, second = hole, inner = (len - 1) / 2;
    while (second < inner) {
        second = 2 * (second + 1);
        second -= h[second].key > h[second - 1].key;
        h[hole] = h[second];
        hole = second;
    }
    if ((len & 1) == 0 && second == (len - 2) / 2) {
        second = 2 * (second + 1);
        h[hole] = h[second - 1];
        hole = second - 1;
    }
    heap_sift_up(h, hole, top, value);
}

static int pq_push_slow(PropQueue *q, int32_t key, int32_t val) {
    if (!q->heap_mode && key >= 100 && key > q->num_pushes) {
        /* convert: entries in sorted order form a valid heap */
        int64_t n = 0;
        if (heap_reserve(q, q->num_entries + 1) < 0) return -1;
        for (int64_t k = q->current; n < q->num_entries && k < q->nbuckets; k++) {
            IVec *b = &q->buckets[k];
            for (int64_t i = 0; i < b->n; i++) { q->heap[n].key = (int32_t)k; q->heap[n].val = b->a[i]; n++; }
            b->n = 0;
        }
        q->hn = n;
        q->heap_mode = 1;
        q->num_entries = 0;
        q->current = 0;
    }
    if (q->heap_mode) {
        if (heap_reserve(q, q->hn + 1) < 0) return -1;
        QEntry e = {key, val};
        q->hn++;
        heap_sift_up(q->heap, q->hn - 1, 0, e);
        return 0;
    }
    q->num_entries++;
    q->num_pushes++;
    if (key >= q->nbuckets) {
        if (key >= q->bcap) {
            int64_t cap = q->bcap ? q->bcap : 128;
            while (cap <= key) cap *= 2;
            IVec *b = realloc(q->buckets, sizeof(IVec) * (size_t)cap);
            if (!b) return -1;
            memset(b + q->bcap, 0, sizeof(IVec) * (size_t)(cap - q->bcap));
            q->buckets = b; q->bcap = cap;
        }
        q->nbuckets = key + 1;
    } else if (key < q->current) {
        q->current = key;
    }
    return ivec_push(&q->buckets[key], val);
}

/* push: the heap's fast path inline, the bucket mode (and the switch to the heap) out of line */
static inline int pq_push(PropQueue *q, int32_t key, int32_t val) {
    if (q->heap_mode && q->hn < q->hcap) {
        QEntry e = {key, val};
        q->hn++;
        heap_sift_up(q->heap, q->hn - 1, 0, e);
        return 0;
    }
    return pq_push_slow(q, key, val);
}

static inline QEntry pq_pop(PropQueue *q) {
    QEntry r;
    if (q->heap_mode) {
        r = q->heap[0];
        int64_t last = q->hn - 1;
        QEntry value = q->heap[last];
        q->heap[last] = q->heap[0];
        heap_adjust(q->heap, 0, last, value);
        q->hn--;
        return r;
    }
    q->num_entries--;
    while (q->current < q->nbuckets && q->buckets[q->current].n == 0) q->current++;
    IVec *b = &q->buckets[q->current];
    r.key = (int32_t)q->current;
    r.val = b->a[--b->n];
    return r;
}

static void pq_clear(PropQueue *q) {
    if (q->heap_mode) { q->hn = 0; return; }
    for (int64_t k = q->current; q->num_entries > 0 && k < q->nbuckets; k++) {
        q->num_entries -= q->buckets[k].n;
        q->buckets[k].n = 0;
    }
    q->num_entries = 0;
    q->current = 0;
    q->num_pushes = 0;
}

/* Open list entries: (key, insertion number) ordering, i.e. FIFO among equal keys. */
typedef struct { int64_t key; uint64_t seq; int32_t state, op; } OEntry;

typedef struct { OEntry *a; int64_t n, cap; } OHeap;

#define OLESS(x, y) ((x).key < (y).key || ((x).key == (y).key && (x).seq < (y).seq))

static void oheap_push_nogrow(OHeap *h, OEntry e) {
    int64_t i = h->n++;
    while (i > 0) {
        int64_t p = (i - 1) / 2;
        if (!OLESS(e, h->a[p])) break;
        h->a[i] = h->a[p];
        i = p;
    }
    h->a[i] = e;
}

static OEntry oheap_pop(OHeap *h) {
    OEntry top = h->a[0], last = h->a[--h->n];
    int64_t i = 0, n = h->n;
    for (;;) {
        int64_t c = 2 * i + 1;
        if (c >= n) break;
        if (c + 1 < n) c += OLESS(h->a[c + 1], h->a[c]);
        if (!OLESS(h->a[c], last)) break;
        h->a[i] = h->a[c];
        i = c;
    }
    if (n > 0) h->a[i] = last;
    return top;
}

enum { NODE_NEW = 0, NODE_CLOSED = 1, NODE_DEAD = 2 };

typedef struct { int32_t cost, unsat; } UnaryState;
/* a fact in the relaxation: h^add cost (-1: not reached) and best supporter (a unary operator, or NO_OP) */
typedef struct { int32_t cost, reached_by; } Prop;

typedef struct Search {
    const TaskObject *t;
    const Relaxation *r;
    int alg, weight, search_cost, heur_cost;
    double deadline; /* < 0: none */
    int64_t max_states, max_bytes, bytes;
    PyThreadState *tstate;
    double next_signal_check;
    int32_t clock_stride, clock_count; /* the clock is read every clock_stride states */
    int interrupted;
    /* goal */
    int32_t ngoal; Fact *goal; int32_t *goal_props;
    /* h^add / FF work arrays */
    Prop *prop; uint8_t *marked; uint8_t *is_goal;
    UnaryState *un, *un_init; /* per unary operator: cost so far and unsatisfied preconditions; initial values */
    int32_t *no_pre; int32_t n_no_pre; /* unary operators without preconditions */
    uint8_t *in_plan; int32_t *plan_ops; int32_t n_plan_ops;
    uint8_t *preferred; int32_t *pref_list; int32_t n_pref;
    int32_t *stack;
    int32_t *fired;     /* groups completed by one pop */
    QEntry *improved;   /* the facts one pop improved, with their new costs */
    int64_t *plan_cost; /* per operator: its cost for the heuristic */
    PropQueue q;
    /* state registry */
    uint64_t *states; int64_t nstates, ncap;
    int32_t *table; uint64_t tmask;
    /* search nodes */
    int64_t *g, *h; int32_t *parent, *creator; uint8_t *status;
    OHeap open[2];
    int64_t priority[2];
    uint64_t seq;
    IVec succ;
    int32_t *vals;
    uint64_t *packed;
    /* the blind uniform-cost search raced against this one (NULL: none); see blind_step */
    struct Search *blind;
    uint64_t *bheap; int64_t bn, bcap; /* the blind search's open list: (g << 16) | state, a binary min-heap */
    int blind_state;          /* BLIND_RUNNING, or how it ended */
    int32_t blind_goal;
    int64_t ff_work, blind_work; /* work units spent by each search, in the ratio given by BLIND_SHARE */
    int64_t ff_eval_work;     /* work units of one FF evaluation: the size of the exploration's view */
    int64_t blind_expanded;   /* the blind search's expansions (kept when it is freed) */
    /* statistics */
    int64_t expanded, generated, evaluated, reopened, dead_ends;
    const char *error;
} Search;

static int64_t adjusted(const Search *s, int32_t op, int cost_type) {
    switch (cost_type) {
    case COST_ONE: return 1;
    case COST_PLUSONE: return s->t->unit_cost ? 1 : s->t->cost[op] + 1;
    default: return s->t->cost[op];
    }
}

/* Accounts for ``extra`` more bytes; 0 when within the cap. */
static int account(Search *s, int64_t extra) {
    s->bytes += extra;
    return (s->max_bytes > 0 && s->bytes > s->max_bytes) ? -1 : 0;
}

static int grow(Search *s, void **p, int64_t *cap, int64_t need, size_t elem) {
    if (need <= *cap) return 0;
    int64_t cap2 = *cap ? *cap : 1024;
    while (cap2 < need) cap2 *= 2;
    if (account(s, (cap2 - *cap) * (int64_t)elem) < 0) return 1;
    void *q = realloc(*p, (size_t)cap2 * elem);
    if (!q) return -1;
    *p = q; *cap = cap2;
    return 0;
}

/* returns 0 ok, 1 limit, -1 out of memory */
static int open_push(Search *s, int list, int64_t key, int32_t state, int32_t op) {
    OHeap *h = &s->open[list];
    if (h->n == h->cap) {
        int rc = grow(s, (void **)&h->a, &h->cap, h->n + 1, sizeof(OEntry));
        if (rc) return rc;
    }
    OEntry e = {key, s->seq++, state, op};
    oheap_push_nogrow(h, e);
    return 0;
}

static void pack(const TaskObject *t, const int32_t *vals, uint64_t *out) {
    memset(out, 0, sizeof(uint64_t) * (size_t)t->nwords);
    for (int32_t v = 0; v < t->nvars; v++) out[t->word[v]] |= (uint64_t)(uint32_t)vals[v] << t->shift[v];
}

static void unpack(const TaskObject *t, const uint64_t *in, int32_t *vals) {
    for (int32_t v = 0; v < t->nvars; v++) vals[v] = (int32_t)((in[t->word[v]] & t->mask[v]) >> t->shift[v]);
}

static uint64_t state_hash(const uint64_t *w, int32_t n) {
    uint64_t h = 0x84222325cbf29ce4ULL;
    for (int32_t i = 0; i < n; i++) h = mix64(h ^ (w[i] + 0x9E3779B97F4A7C15ULL * (uint64_t)(i + 1)));
    return h;
}

/* Registers the packed state; its id in *id. 0 ok, 1 limit, -1 out of memory. */
static int register_state(Search *s, const uint64_t *packed, int32_t *id) {
    const TaskObject *t = s->t;
    int32_t nw = t->nwords;
    uint64_t i = state_hash(packed, nw) & s->tmask;
    for (;;) {
        int32_t sid = s->table[i];
        if (sid < 0) break;
        if (nw == 1 ? s->states[sid] == packed[0]
                    : memcmp(s->states + (int64_t)sid * nw, packed, sizeof(uint64_t) * (size_t)nw) == 0) {
            *id = sid;
            return 0;
        }
        i = (i + 1) & s->tmask;
    }
    if (s->max_states > 0 && s->nstates >= s->max_states) return 1;
    if (s->nstates >= INT32_MAX - 1) return 1;
    int64_t n = s->nstates;
    if (n + 1 > s->ncap) {
        int64_t cap = s->ncap ? 2 * s->ncap : 1024;
        int64_t per_state = (int64_t)nw * 8 + 8 + 8 + 4 + 4 + 1;
        if (account(s, (cap - s->ncap) * per_state) < 0) return 1;
        uint64_t *st = realloc(s->states, sizeof(uint64_t) * (size_t)(cap * nw));
        if (!st) return -1;
        s->states = st;
        int64_t *g = realloc(s->g, sizeof(int64_t) * (size_t)cap);
        if (!g) return -1;
        s->g = g;
        int64_t *h = realloc(s->h, sizeof(int64_t) * (size_t)cap);
        if (!h) return -1;
        s->h = h;
        int32_t *pa = realloc(s->parent, sizeof(int32_t) * (size_t)cap);
        if (!pa) return -1;
        s->parent = pa;
        int32_t *cr = realloc(s->creator, sizeof(int32_t) * (size_t)cap);
        if (!cr) return -1;
        s->creator = cr;
        uint8_t *stt = realloc(s->status, (size_t)cap);
        if (!stt) return -1;
        s->status = stt;
        s->ncap = cap;
    }
    if (nw == 1) s->states[n] = packed[0];
    else memcpy(s->states + n * nw, packed, sizeof(uint64_t) * (size_t)nw);
    s->status[n] = NODE_NEW;
    s->g[n] = 0; s->h[n] = -1; s->parent[n] = -1; s->creator[n] = -1;
    s->nstates = n + 1;
    s->table[i] = (int32_t)n;
    *id = (int32_t)n;
    if ((uint64_t)s->nstates * 2 > s->tmask) {
        /* rehash into a table twice the size */
        uint64_t cap = (s->tmask + 1) * 2;
        if (account(s, (int64_t)(cap / 2) * (int64_t)sizeof(int32_t)) < 0) return 1;
        int32_t *tab = malloc(sizeof(int32_t) * cap);
        if (!tab) return -1;
        memset(tab, 0xff, sizeof(int32_t) * cap);
        uint64_t mask = cap - 1;
        for (int64_t k = 0; k < s->nstates; k++) {
            uint64_t j = state_hash(s->states + k * nw, nw) & mask;
            while (tab[j] >= 0) j = (j + 1) & mask;
            tab[j] = (int32_t)k;
        }
        free(s->table);
        s->table = tab; s->tmask = mask;
    }
    return 0;
}

/* Offers ``cost`` for ``prop`` through unary operator ``op``: taken (and queued) when strictly cheaper. The cost is
 * compared unsigned, so that "not reached" (-1) is above every cost. */
static inline int enqueue_if_necessary(Search *s, Prop *props, int32_t prop, int32_t cost, int32_t op) {
    Prop *p = &props[prop];
    if ((uint32_t)p->cost > (uint32_t)cost) {
        p->cost = cost;
        p->reached_by = op;
        return pq_push(&s->q, cost, prop);
    }
    return 0;
}

/* The work of one popped fact of cost pc: the counters of the groups it is a precondition of, then the offers
 * of the groups it completed, in the order of its precondition list. The facts improved go to ``improved``
 * (new cost, fact) in the order of the offers; returns their number. Queueing them after the loop pushes the
 * same entries in the same order as queueing each at its offer: offers read and write costs, never the queue. */
static inline int32_t relax_fact(const Relaxation *restrict r, UnaryState *restrict un, Prop *restrict props,
                                 int32_t *restrict fired, QEntry *restrict improved, int32_t prop, int32_t pc) {
    const int32_t *restrict prec_of = r->prec_of, *restrict first = r->group_first;
    const Offer *restrict off = r->offers;
    int32_t nfired = 0;
    for (int32_t k = r->prec_of_start[prop], end = r->prec_of_start[prop + 1]; k < end; k++) {
        int32_t gi = prec_of[k];
        UnaryState *o = &un[gi];
        int32_t c = o->cost + pc;
        c = c > MAX_COST_VALUE ? MAX_COST_VALUE : c;
        o->cost = c;
        int32_t left = --o->unsat;
        fired[nfired] = gi;
        nfired += left == 0;
    }
    int32_t nimproved = 0;
    for (int32_t k = 0; k < nfired; k++) {
        int32_t gi = fired[k], c = un[gi].cost;
        for (int32_t j = first[gi], end = first[gi + 1]; j < end; j++) {
            Offer o = off[j];
            Prop *p = &props[o.e];
            if ((uint32_t)p->cost > (uint32_t)c) {
                p->cost = c;
                p->reached_by = o.u;
                improved[nimproved].key = c;
                improved[nimproved].val = o.e;
                nimproved++;
            }
        }
    }
    return nimproved;
}

/* h^add by a generalised Dijkstra over the unary operators' groups (one per operator: its preconditions counted
 * once, its effects offered in id order when the last one is popped), on Fast Downward's adaptive queue: its
 * order of equal keys decides the best supporters. The queue starts in bucket mode and may turn into a heap,
 * never back: the heap phase runs on local copies of the heap's array and size, with room reserved for every
 * push of an exploration. Returns the number of goals not reached; -1 when out of memory. */
static int64_t explore(Search *s, const int32_t *vals) {
    const TaskObject *t = s->t;
    const Relaxation *r = s->r;
    PropQueue *q = &s->q;
    pq_clear(q);
    Prop *restrict props = s->prop;
    memset(props, 0xff, sizeof(Prop) * (size_t)t->nfacts); /* cost -1: not reached */
    memcpy(s->un, s->un_init, sizeof(UnaryState) * (size_t)r->ngroups);
    for (int32_t k = 0; k < s->n_no_pre; k++) {
        int32_t gi = s->no_pre[k];
        for (int32_t u = r->group_first[gi]; u < r->group_first[gi + 1]; u++)
            if (enqueue_if_necessary(s, props, r->eff[u], s->un_init[gi].cost, u) < 0) return -1;
    }
    for (int32_t v = 0; v < t->nvars; v++)
        if (enqueue_if_necessary(s, props, t->offset[v] + vals[v], 0, NO_OP) < 0) return -1;
    int64_t unsolved = s->ngoal;
    const uint8_t *restrict is_goal = s->is_goal;
    UnaryState *restrict un = s->un;
    int32_t *restrict fired = s->fired;
    QEntry *restrict improved = s->improved;
    while (!q->heap_mode) {
        if (q->num_entries == 0) return unsolved;
        QEntry top = pq_pop(q);
        int32_t prop = top.val, pc = props[prop].cost;
        if (pc < top.key) continue;
        if (is_goal[prop] && --unsolved == 0) return 0;
        int32_t n = relax_fact(r, un, props, fired, improved, prop, pc);
        for (int32_t k = 0; k < n; k++)
            if (pq_push(q, improved[k].key, improved[k].val) < 0) return -1;
    }
    QEntry *restrict h = q->heap;
    int64_t hn = q->hn;
    while (hn > 0) {
        /* pop_heap, without keeping the popped entry past the end */
        QEntry top = h[0];
        hn--;
        heap_adjust(h, 0, hn, h[hn]);
        int32_t prop = top.val, pc = props[prop].cost;
        if (pc < top.key) continue;
        if (is_goal[prop] && --unsolved == 0) break;
        int32_t n = relax_fact(r, un, props, fired, improved, prop, pc);
        for (int32_t k = 0; k < n; k++) /* push_heap; the room is reserved */
            heap_sift_up(h, hn++, 0, improved[k]);
    }
    q->hn = hn;
    return unsolved;
}

/* FF heuristic of vals: the value (-1 for a dead end); preferred operators in s->pref_list. -2: out of memory. */
static int64_t ff(Search *s, const int32_t *vals) {
    const TaskObject *t = s->t;
    const Relaxation *r = s->r;
    for (int32_t k = 0; k < s->n_pref; k++) s->preferred[s->pref_list[k]] = 0;
    s->n_pref = 0;
    int64_t unsolved = explore(s, vals);
    if (unsolved < 0) return -2;
    Prop *restrict props = s->prop;
    if (unsolved > 0)
        for (int32_t k = 0; k < s->ngoal; k++)
            if (props[s->goal_props[k]].cost == -1) return -1;
    /* relaxed plan and preferred operators: every marked subgoal's best supporter */
    uint8_t *restrict marked = s->marked;
    memset(marked, 0, (size_t)t->nfacts);
    int32_t *restrict stack = s->stack;
    int32_t sp = 0;
    int32_t nplan = 0;
    for (int32_t k = 0; k < s->ngoal; k++) {
        int32_t g = s->goal_props[k];
        if (!marked[g]) { marked[g] = 1; stack[sp++] = g; }
    }
    const int32_t *restrict pre_start = r->pre_start, *restrict pres = r->pre, *restrict opno = r->opno;
    uint8_t *restrict in_plan = s->in_plan, *restrict preferred = s->preferred;
    while (sp > 0) {
        int32_t prop = stack[--sp];
        int32_t u = props[prop].reached_by;
        if (u == NO_OP) continue;
        int is_pref = 1;
        for (int32_t q = pre_start[u]; q < pre_start[u + 1]; q++) {
            int32_t pre = pres[q];
            is_pref &= props[pre].reached_by == NO_OP;
            if (!marked[pre]) { marked[pre] = 1; stack[sp++] = pre; }
        }
        int32_t op = opno[u];
        if (!in_plan[op]) { in_plan[op] = 1; s->plan_ops[nplan++] = op; }
        if (is_pref && !preferred[op]) { preferred[op] = 1; s->pref_list[s->n_pref++] = op; }
    }
    int64_t hval = 0;
    for (int32_t k = 0; k < nplan; k++) {
        int32_t op = s->plan_ops[k];
        in_plan[op] = 0;
        hval += s->plan_cost[op];
    }
    return hval;
}

static int is_goal_state(const Search *s, const int32_t *vals) {
    for (int32_t k = 0; k < s->ngoal; k++)
        if (vals[s->goal[k].var] != s->goal[k].val) return 0;
    return 1;
}

static void search_free(Search *s) {
    free(s->goal); free(s->goal_props);
    free(s->prop); free(s->marked); free(s->is_goal);
    free(s->un); free(s->un_init); free(s->no_pre);
    free(s->in_plan); free(s->plan_ops); free(s->preferred); free(s->pref_list); free(s->stack);
    free(s->fired); free(s->plan_cost); free(s->improved);
    pq_free(&s->q);
    free(s->states); free(s->table);
    free(s->g); free(s->h); free(s->parent); free(s->creator); free(s->status);
    free(s->open[0].a); free(s->open[1].a);
    free(s->succ.a); free(s->vals); free(s->packed); free(s->bheap);
}

static int search_alloc(Search *s) {
    const TaskObject *t = s->t;
    size_t nf = (size_t)(t->nfacts ? t->nfacts : 1), nu = (size_t)(s->r->n ? s->r->n : 1);
    size_t no = (size_t)(t->nops ? t->nops : 1), nv = (size_t)(t->nvars ? t->nvars : 1);
    s->prop = malloc(sizeof(Prop) * nf);
    s->marked = calloc(nf, 1);
    s->is_goal = calloc(nf, 1);
    s->stack = malloc(sizeof(int32_t) * (nf + (size_t)s->ngoal + 1));
    s->un = malloc(sizeof(UnaryState) * nu);
    s->un_init = malloc(sizeof(UnaryState) * nu);
    s->no_pre = malloc(sizeof(int32_t) * nu);
    s->in_plan = calloc(no, 1);
    s->plan_ops = malloc(sizeof(int32_t) * no);
    s->preferred = calloc(no, 1);
    s->pref_list = malloc(sizeof(int32_t) * no);
    s->fired = malloc(sizeof(int32_t) * nu);
    s->improved = malloc(sizeof(QEntry) * (nu + 1));
    s->plan_cost = malloc(sizeof(int64_t) * no);
    s->vals = malloc(sizeof(int32_t) * nv);
    s->succ.a = malloc(sizeof(int32_t) * no);
    s->succ.cap = (int64_t)no;
    s->packed = malloc(sizeof(uint64_t) * (size_t)t->nwords);
    s->tmask = 1023;
    s->table = malloc(sizeof(int32_t) * (s->tmask + 1));
    if (!s->prop || !s->marked || !s->is_goal || !s->stack || !s->un || !s->un_init
        || !s->no_pre || !s->in_plan || !s->plan_ops || !s->preferred || !s->pref_list || !s->fired || !s->plan_cost || !s->improved
        || !s->vals || !s->succ.a
        || !s->packed || !s->table)
        return -1;
    memset(s->table, 0xff, sizeof(int32_t) * (s->tmask + 1));
    /* every exploration pushes at most one entry per variable and per unary operator: room for all of them */
    if (heap_reserve(&s->q, (int64_t)nv + (int64_t)nu + 1) < 0) return -1;
    for (int32_t op = 0; op < t->nops; op++) s->plan_cost[op] = adjusted(s, op, s->heur_cost);
    s->bytes = (int64_t)(nf * 22 + nu * 32 + no * 18 + nv * 16 + (s->tmask + 1) * 4);
    for (int32_t gi = 0; gi < s->r->ngroups; gi++) {
        int32_t u = s->r->group_first[gi];
        s->un_init[gi].cost = (int32_t)adjusted(s, s->r->opno[u], s->heur_cost);
        s->un_init[gi].unsat = s->r->pre_start[u + 1] - s->r->pre_start[u];
        if (s->un_init[gi].unsat == 0) s->no_pre[s->n_no_pre++] = gi;
    }
    s->ff_eval_work = (int64_t)s->r->prec_of_start[t->nfacts] + s->r->n + t->nfacts + s->r->ngroups;
    for (int32_t k = 0; k < s->ngoal; k++) {
        s->goal_props[k] = t->offset[s->goal[k].var] + s->goal[k].val;
        s->is_goal[s->goal_props[k]] = 1;
    }
    return 0;
}

/* Checks the clock (and every SIGNAL_CHECK_S the signals, with the GIL); 1 when the search must stop. */
static int out_of_time(Search *s) {
    if (++s->clock_count < s->clock_stride) return 0;
    s->clock_count = 0;
    double now = now_s();
    if (s->deadline >= 0 && now >= s->deadline) return 1;
    if (now >= s->next_signal_check) {
        s->next_signal_check = now + SIGNAL_CHECK_S;
        PyEval_RestoreThread(s->tstate);
        int rc = PyErr_CheckSignals();
        s->tstate = PyEval_SaveThread();
        if (rc < 0) { s->interrupted = 1; return 1; }
    }
    return 0;
}

/* ---- the blind uniform-cost search raced against the weighted A* ----
 *
 * Dijkstra's algorithm on the real operator costs (no heuristic): a state's successors are generated when it is
 * expanded, the goal test is made when a state is expanded, so the first goal state expanded has an optimal
 * plan, and an exhausted open list proves the task unsolvable. Its expansions cost a small fraction of an FF
 * evaluation, so on small state spaces it ends first; on large ones it is abandoned at its state cap, having
 * spent at most BLIND_SHARE of the weighted A*'s work. Work is counted, not timed, so that which search ends
 * first, and so the plan, does not depend on the machine's load. */
#define BLIND_RUNNING (-1)
#define BLIND_SHARE_NUM 1   /* the blind search's work may reach BLIND_SHARE_NUM / BLIND_SHARE_DEN of the FF's: equal shares */
#define BLIND_SHARE_DEN 1
/* Work units: an FF evaluation counts one unit per entry of the relaxation (precondition links, offers, facts,
 * groups: what one exploration may touch), a blind expansion BLIND_UNIT_BASE plus BLIND_UNIT_SUCC per successor
 * generated. Measured on random box-domain tasks (bench/RESULTS.md, issue 12): 1.5-2.6 ns per FF unit, 7-11 ns per
 * unit of a blind count of 4 + 8 per successor, hence 18 + 36: the shares are about equal in CPU time. */
#define BLIND_UNIT_BASE 18
#define BLIND_UNIT_SUCC 36
/* The blind search is for small state spaces: it gives up at BLIND_MAX_STATES registered states, which bounds what
 * the race costs where it does not end it, at about 0.6 ms (a blind state costs about a tenth of an FF evaluation,
 * bench/RESULTS.md, issue 12). State ids must fit the open list's 16 low bits. */
#define BLIND_MAX_STATES 4096

static int bheap_push(Search *b, uint64_t x) {
    if (b->bn == b->bcap) {
        int rc = grow(b, (void **)&b->bheap, &b->bcap, b->bn + 1, sizeof(uint64_t));
        if (rc) return rc;
    }
    uint64_t *h = b->bheap;
    int64_t i = b->bn++;
    while (i > 0) {
        int64_t p = (i - 1) / 2;
        if (h[p] <= x) break;
        h[i] = h[p];
        i = p;
    }
    h[i] = x;
    return 0;
}

static uint64_t bheap_pop(Search *b) {
    uint64_t *h = b->bheap, top = h[0], last = h[--b->bn];
    int64_t i = 0, n = b->bn;
    for (;;) {
        int64_t c = 2 * i + 1;
        if (c >= n) break;
        c += c + 1 < n && h[c + 1] < h[c];
        if (h[c] >= last) break;
        h[i] = h[c];
        i = c;
    }
    if (n > 0) h[i] = last;
    return top;
}

static int blind_start(Search *s, const int32_t *initial) {
    Search *b = calloc(1, sizeof(Search));
    if (!b) return -1;
    s->blind = b;
    const TaskObject *t = s->t;
    size_t no = (size_t)(t->nops ? t->nops : 1), nv = (size_t)(t->nvars ? t->nvars : 1);
    b->t = t;
    b->goal = s->goal; b->ngoal = s->ngoal; /* shared, freed with s */
    b->max_states = BLIND_MAX_STATES;
    if (s->max_states > 0 && s->max_states < b->max_states) b->max_states = s->max_states;
    b->max_bytes = s->max_bytes > 0 ? s->max_bytes / 4 : 0;
    b->vals = malloc(sizeof(int32_t) * nv);
    b->succ.a = malloc(sizeof(int32_t) * no);
    b->succ.cap = (int64_t)no;
    b->packed = malloc(sizeof(uint64_t) * (size_t)t->nwords);
    b->tmask = 1023;
    b->table = malloc(sizeof(int32_t) * (b->tmask + 1));
    if (!b->vals || !b->succ.a || !b->packed || !b->table) return -1;
    memset(b->table, 0xff, sizeof(int32_t) * (b->tmask + 1));
    memcpy(b->vals, initial, sizeof(int32_t) * nv);
    pack(t, b->vals, b->packed);
    int32_t id;
    int rc = register_state(b, b->packed, &id);
    if (rc) return rc;
    if ((rc = bheap_push(b, (uint64_t)id))) return rc;
    s->blind_state = BLIND_RUNNING;
    return 0;
}

static void blind_free(Search *s) {
    if (!s->blind) return;
    s->blind_expanded = s->blind->expanded;
    s->blind->goal = NULL;
    search_free(s->blind);
    free(s->blind);
    s->blind = NULL;
}

/* One expansion of the blind search (stale entries skipped); its work units in *work. BLIND_RUNNING to go on, or
 * ST_SOLVED (goal state in s->blind_goal), ST_UNSOLVABLE, ST_LIMIT (state or memory cap), ST_ERROR. */
static int blind_step(Search *s, int64_t *work) {
    Search *b = s->blind;
    const TaskObject *t = b->t;
    int32_t nw = t->nwords;
    int rc;
    for (;;) {
        if (b->bn == 0) return ST_UNSOLVABLE;
        uint64_t e = bheap_pop(b);
        int32_t id = (int32_t)(e & 0xffff);
        if (b->status[id] == NODE_CLOSED || (int64_t)(e >> 16) > b->g[id]) continue;
        b->status[id] = NODE_CLOSED;
        unpack(t, b->states + (int64_t)id * nw, b->vals);
        if (is_goal_state(b, b->vals)) { s->blind_goal = id; return ST_SOLVED; }
        b->succ.n = 0;
        if (t->n_gen_nodes > 0) generate(t, 0, b->vals, b->succ.a, &b->succ.n);
        b->generated += b->succ.n;
        b->expanded++;
        *work = BLIND_UNIT_BASE + BLIND_UNIT_SUCC * b->succ.n;
        int64_t g = b->g[id];
        for (int64_t k = 0; k < b->succ.n; k++) {
            int32_t op = b->succ.a[k];
            if (nw == 1) b->packed[0] = b->states[id];
            else memcpy(b->packed, b->states + (int64_t)id * nw, sizeof(uint64_t) * (size_t)nw);
            for (int32_t q = t->eff_start[op]; q < t->eff_start[op + 1]; q++) {
                int32_t var = t->eff[q].var;
                uint64_t *w = &b->packed[t->word[var]];
                *w = (*w & ~t->mask[var]) | ((uint64_t)(uint32_t)t->eff[q].val << t->shift[var]);
            }
            int64_t before = b->nstates;
            int32_t sid;
            if ((rc = register_state(b, b->packed, &sid))) return rc > 0 ? ST_LIMIT : ST_ERROR;
            int64_t ng = g + t->cost[op];
            if (b->nstates > before || (b->status[sid] != NODE_CLOSED && ng < b->g[sid])) {
                b->g[sid] = ng; b->parent[sid] = id; b->creator[sid] = op;
                if (ng >= ((int64_t)1 << 47)) return ST_LIMIT;
                if ((rc = bheap_push(b, ((uint64_t)ng << 16) | (uint64_t)sid))) return rc > 0 ? ST_LIMIT : ST_ERROR;
            }
        }
        return BLIND_RUNNING;
    }
}

/* Runs the blind search while its work stays within its share of the FF's; 1 when it has solved the task or
 * proved it unsolvable (s->blind_state says which), 0 otherwise (it is freed once it gives up). */
static int blind_catch_up(Search *s) {
    if (!s->blind) return 0;
    while (s->blind_work * BLIND_SHARE_DEN < s->ff_work * BLIND_SHARE_NUM) {
        int64_t work = 0;
        int st = blind_step(s, &work);
        s->blind_work += work;
        if (st == BLIND_RUNNING) continue;
        s->blind_state = st;
        if (st == ST_SOLVED || st == ST_UNSOLVABLE) return 1;
        blind_free(s); /* cap reached (or out of memory): the weighted A* goes on alone */
        return 0;
    }
    return 0;
}

/* The lazy best-first search; returns a status, the goal state id in *goal_id when solved. */
static int run_search(Search *s, const int32_t *initial, int32_t *goal_id) {
    const TaskObject *t = s->t;
    int32_t nw = t->nwords, nv = t->nvars;
    int rc;
    int64_t best_h = -1;
    memcpy(s->vals, initial, sizeof(int32_t) * (size_t)nv);
    pack(t, s->vals, s->packed);
    int32_t cur;
    if ((rc = register_state(s, s->packed, &cur))) return rc > 0 ? ST_LIMIT : ST_ERROR;
    int32_t pred = -1, cur_op = -1;
    int64_t cur_g = 0;
    for (;;) {
        if (out_of_time(s)) return ST_TIMEOUT;
        uint8_t st = s->status[cur];
        int reopen = s->alg == ALG_WASTAR && st == NODE_CLOSED && cur_g < s->g[cur];
        if (st == NODE_NEW || reopen) {
            s->evaluated++;
            unpack(t, s->states + (int64_t)cur * nw, s->vals);
            /* s->vals holds the current state. A reopened state keeps its heuristic value and, as in Fast
             * Downward's lazy search (whose cached value comes without preferred operators), has none. */
            int64_t h;
            if (reopen) {
                h = s->h[cur];
                for (int32_t k = 0; k < s->n_pref; k++) s->preferred[s->pref_list[k]] = 0;
                s->n_pref = 0;
            } else {
                h = ff(s, s->vals);
                if (h == -2) return ST_ERROR;
                s->h[cur] = h;
                s->ff_work += s->ff_eval_work; /* counted always: the call's work, reported with the result */
                if (s->blind && blind_catch_up(s)) return s->blind_state;
            }
            if (h >= 0) {
                if (pred < 0) {
                    s->g[cur] = 0;
                    best_h = h;
                } else {
                    if (reopen) s->reopened++;
                    s->g[cur] = s->g[pred] + adjusted(s, cur_op, s->search_cost);
                    s->parent[cur] = pred;
                    s->creator[cur] = cur_op;
                }
                s->status[cur] = NODE_CLOSED;
                if (is_goal_state(s, s->vals)) { *goal_id = cur; return ST_SOLVED; }
                if (h < best_h) {
                    best_h = h;
                    s->priority[1] -= BOOST;
                }
                s->succ.n = 0;
                if (t->n_gen_nodes > 0) generate(t, 0, s->vals, s->succ.a, &s->succ.n);
                s->generated += s->succ.n;
                /* Every successor is queued with the expanded state's key, g + w h (greedy: h): Fast Downward's
                 * lazy search evaluates a successor's key in its parent's evaluation context, whose cached
                 * g + w h it reuses. */
                int64_t wh = s->alg == ALG_GREEDY ? h : (int64_t)s->weight * h;
                for (int64_t k = 0; k < s->succ.n; k++) {
                    int32_t op = s->succ.a[k];
                    int64_t key = s->alg == ALG_GREEDY ? wh : s->g[cur] + wh;
                    if ((rc = open_push(s, 0, key, cur, op))) return rc > 0 ? ST_LIMIT : ST_ERROR;
                    if (s->preferred[op] && (rc = open_push(s, 1, key, cur, op))) return rc > 0 ? ST_LIMIT : ST_ERROR;
                }
                s->expanded++;
            } else {
                s->status[cur] = NODE_DEAD;
                s->dead_ends++;
            }
        }
        /* next entry: the non-empty list of lowest priority (ties: the first) */
        int best = -1;
        for (int l = 0; l < 2; l++)
            if (s->open[l].n > 0 && (best < 0 || s->priority[l] < s->priority[best])) best = l;
        if (best < 0) return ST_UNSOLVABLE;
        s->priority[best]++;
        OEntry e = oheap_pop(&s->open[best]);
        pred = e.state; cur_op = e.op;
        /* the successor, packed: the parent's words with the operator's effects written in */
        if (nw == 1) s->packed[0] = s->states[pred];
        else memcpy(s->packed, s->states + (int64_t)pred * nw, sizeof(uint64_t) * (size_t)nw);
        for (int32_t k = t->eff_start[cur_op]; k < t->eff_start[cur_op + 1]; k++) {
            int32_t var = t->eff[k].var;
            uint64_t *w = &s->packed[t->word[var]];
            *w = (*w & ~t->mask[var]) | ((uint64_t)(uint32_t)t->eff[k].val << t->shift[var]);
        }
        if ((rc = register_state(s, s->packed, &cur))) return rc > 0 ? ST_LIMIT : ST_ERROR;
        cur_g = s->g[pred] + adjusted(s, cur_op, s->search_cost);
    }
}

static PyObject *task_search(TaskObject *self, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"initial", "goal", "algorithm", "weight", "timeout", "max_states", "max_bytes",
                             "exact", NULL};
    PyObject *initial, *goal;
    int alg = ALG_WASTAR, weight = 3, exact = 0;
    double timeout = -1.0;
    long long max_states = 0, max_bytes = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OO|iidLLp", kwlist, &initial, &goal, &alg, &weight, &timeout,
                                     &max_states, &max_bytes, &exact))
        return NULL;
    if (alg != ALG_WASTAR && alg != ALG_GREEDY) { PyErr_SetString(PyExc_ValueError, "unknown algorithm"); return NULL; }
    if (weight < 0) { PyErr_SetString(PyExc_ValueError, "weight must be >= 0"); return NULL; }
    double start = now_s();
    Search s;
    memset(&s, 0, sizeof(s));
    s.t = self;
    s.alg = alg;
    s.weight = weight;
    s.search_cost = alg == ALG_GREEDY ? COST_ONE : COST_PLUSONE;
    s.heur_cost = s.search_cost;
    s.deadline = timeout >= 0 ? start + timeout : -1.0;
    s.max_states = max_states;
    s.max_bytes = max_bytes;
    /* exact: Fast Downward's search alone; otherwise weighted A* races the blind search */
    int race = alg == ALG_WASTAR && !exact;
    s.next_signal_check = start + SIGNAL_CHECK_S;
    /* a state of a task this small takes well under 0.1 ms: reading the clock every CLOCK_STRIDE states keeps the
     * deadline within a few ms; larger tasks read it at every state */
    s.clock_stride = self->nops <= CLOCK_STRIDE_MAX_OPS ? CLOCK_STRIDE : 1;
    s.clock_count = s.clock_stride - 1; /* the first state reads it */
    int unit_view = s.heur_cost == COST_ONE || self->unit_cost;
    IVec gv = {0};
    int32_t *init = NULL;
    PyObject *result = NULL;
    /* initial state */
    PyObject *ifast = PySequence_Fast(initial, "initial must be a sequence");
    if (!ifast) return NULL;
    if (PySequence_Fast_GET_SIZE(ifast) != self->nvars) {
        Py_DECREF(ifast);
        PyErr_Format(PyExc_ValueError, "initial state has %zd values for %d variables",
                     PySequence_Fast_GET_SIZE(ifast), (int)self->nvars);
        return NULL;
    }
    init = malloc(sizeof(int32_t) * (size_t)(self->nvars ? self->nvars : 1));
    if (!init) { Py_DECREF(ifast); return PyErr_NoMemory(); }
    for (int32_t v = 0; v < self->nvars; v++) {
        int64_t x;
        if (get_int(PySequence_Fast_GET_ITEM(ifast, v), &x, "initial state") < 0) goto out;
        if (x < 0 || x >= self->dom[v]) {
            PyErr_Format(PyExc_ValueError, "initial state: value %lld of variable %d out of range", (long long)x, (int)v);
            goto out;
        }
        init[v] = (int32_t)x;
    }
    if (read_tuples(goal, 2, &gv, "goal") < 0) goto out;
    s.ngoal = (int32_t)(gv.n / 2);
    s.goal = malloc(sizeof(Fact) * (size_t)(s.ngoal + 1));
    s.goal_props = malloc(sizeof(int32_t) * (size_t)(s.ngoal + 1));
    if (!s.goal || !s.goal_props) { PyErr_NoMemory(); goto out; }
    for (int32_t k = 0; k < s.ngoal; k++) {
        s.goal[k].var = gv.a[2 * k]; s.goal[k].val = gv.a[2 * k + 1];
        if (check_fact(self, s.goal[k].var, s.goal[k].val, 0, "goal", k) < 0) goto out;
    }
    if (!self->relax[unit_view].built) {
        int built = build_relaxation(self, unit_view, s.deadline);
        if (built == -1) { PyErr_NoMemory(); goto out; }
        if (built == -2) { /* out of time before the search could start: nothing kept */
            result = Py_BuildValue("(i[]LLLLLLLdiLLL)", ST_TIMEOUT, 0LL, 0LL, 0LL, 0LL, 0LL, 0LL, 0LL, now_s() - start,
                                   0, 0LL, 0LL, 0LL);
            goto out;
        }
    }
    s.r = &self->relax[unit_view];
    if (search_alloc(&s) < 0) { PyErr_NoMemory(); goto out; }
    if (race) {
        int rc = blind_start(&s, init);
        if (rc < 0) { PyErr_NoMemory(); goto out; }
        if (rc > 0) blind_free(&s); /* a cap of one state: no race */
    }

    int32_t goal_id = -1;
    int status;
    s.tstate = PyEval_SaveThread();
    status = run_search(&s, init, &goal_id);
    PyEval_RestoreThread(s.tstate);
    if (s.interrupted) goto out; /* the signal handler's exception is set */

    PyObject *plan = PyList_New(0);
    if (!plan) goto out;
    int64_t cost = 0;
    int optimal = s.blind && (s.blind_state == ST_SOLVED || s.blind_state == ST_UNSOLVABLE);
    const Search *found = &s;
    if (s.blind && s.blind_state == ST_SOLVED) { found = s.blind; goal_id = s.blind_goal; }
    int64_t blind_expanded = s.blind ? s.blind->expanded : s.blind_expanded;
    if (status == ST_SOLVED) {
        for (int32_t id = goal_id; found->parent[id] >= 0; id = found->parent[id]) {
            cost += self->cost[found->creator[id]];
            PyObject *o = PyLong_FromLong(found->creator[id]);
            if (!o || PyList_Append(plan, o) < 0) { Py_XDECREF(o); Py_DECREF(plan); goto out; }
            Py_DECREF(o);
        }
        if (PyList_Reverse(plan) < 0) { Py_DECREF(plan); goto out; }
    }
    result = Py_BuildValue("(iNLLLLLLLdiLLL)", status, plan, (long long)cost, (long long)s.expanded,
                           (long long)s.generated, (long long)s.evaluated, (long long)s.reopened,
                           (long long)s.dead_ends, (long long)s.nstates, now_s() - start, optimal,
                           (long long)blind_expanded, (long long)s.ff_work, (long long)s.blind_work);
out:
    Py_XDECREF(ifast);
    free(init); free(gv.a);
    blind_free(&s);
    search_free(&s);
    return result;
}

static PyObject *task_get_nvars(TaskObject *t, void *c) { (void)c; return PyLong_FromLong(t->nvars); }
static PyObject *task_get_nops(TaskObject *t, void *c) { (void)c; return PyLong_FromLong(t->nops); }
static PyObject *task_get_nfacts(TaskObject *t, void *c) { (void)c; return PyLong_FromLong(t->nfacts); }
static PyObject *task_get_unit(TaskObject *t, void *c) { (void)c; return PyBool_FromLong(t->unit_cost); }
static PyObject *task_get_words(TaskObject *t, void *c) { (void)c; return PyLong_FromLong(t->nwords); }

static PyGetSetDef task_getset[] = {
    {"num_variables", (getter)task_get_nvars, NULL, "number of variables", NULL},
    {"num_operators", (getter)task_get_nops, NULL, "number of operators", NULL},
    {"num_facts", (getter)task_get_nfacts, NULL, "number of (variable, value) facts", NULL},
    {"unit_cost", (getter)task_get_unit, NULL, "whether every operator costs 1", NULL},
    {"state_words", (getter)task_get_words, NULL, "64-bit words per packed state", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMethodDef task_methods[] = {
    {"search", (PyCFunction)(void (*)(void))task_search, METH_VARARGS | METH_KEYWORDS,
     "search(initial, goal, algorithm=0, weight=3, timeout=-1.0, max_states=0, max_bytes=0, exact=False)\n"
     "-> (status, plan, cost, expanded, generated, evaluated, reopened, dead_ends, states, seconds, optimal,\n"
     "    blind_expanded, ff_work, blind_work)"},
    {"arrays", (PyCFunction)task_arrays, METH_NOARGS,
     "arrays() -> (domains, pre_start, pre, eff_start, eff, costs): the compiled operators, for tests"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject TaskType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "elvira_pddl.planner._search.Task",
    .tp_basicsize = sizeof(TaskObject),
    .tp_dealloc = (destructor)task_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Task(domains, operators, use_costs=True, timeout=-1.0): a SAS+ task's operators compiled for "
              "search (TimeoutError once timeout seconds have passed).",
    .tp_methods = task_methods,
    .tp_getset = task_getset,
    .tp_new = task_new,
};

static PyMethodDef module_methods[] = {
    {"map_numbers", (PyCFunction)map_numbers, METH_VARARGS,
     "map_numbers(locations, edges, use_costs) -> (loc_index, moves, labels, components): a map's location\n"
     "numbering, its directed moves as flat (from, to, cost) indices, its components (labels None: connected)"},
    {"box_task", (PyCFunction)(void (*)(void))box_task, METH_VARARGS | METH_KEYWORDS,
     "box_task(locations, boxes, moves, places, movable, manipulation_cost, impossible, use_costs=True,\n"
     "         timeout=-1.0) -> Task: the box domain's task (planner/sas.py's variables and operators) from its\n"
     "numbers: moves a flat sequence of (from, to, cost) location indices, places the manipulation locations,\n"
     "movable the box indices (TimeoutError once timeout seconds have passed)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef search_module = {
    PyModuleDef_HEAD_INIT, "_search", "Lazy best-first search with the FF heuristic over SAS+ tasks.", -1,
    module_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__search(void) {
    s_prevail = PyUnicode_InternFromString("prevail");
    s_effects = PyUnicode_InternFromString("effects");
    s_cost = PyUnicode_InternFromString("cost");
    if (!s_prevail || !s_effects || !s_cost) return NULL;
    if (PyType_Ready(&TaskType) < 0) return NULL;
    TaskType_ptr = &TaskType;
    PyObject *m = PyModule_Create(&search_module);
    if (!m) return NULL;
    Py_INCREF(&TaskType);
    if (PyModule_AddObject(m, "Task", (PyObject *)&TaskType) < 0) { Py_DECREF(&TaskType); Py_DECREF(m); return NULL; }
    PyModule_AddIntConstant(m, "SOLVED", ST_SOLVED);
    PyModule_AddIntConstant(m, "UNSOLVABLE", ST_UNSOLVABLE);
    PyModule_AddIntConstant(m, "TIMEOUT", ST_TIMEOUT);
    PyModule_AddIntConstant(m, "LIMIT", ST_LIMIT);
    PyModule_AddIntConstant(m, "ERROR", ST_ERROR);
    PyModule_AddIntConstant(m, "WASTAR", ALG_WASTAR);
    PyModule_AddIntConstant(m, "GREEDY", ALG_GREEDY);
    return m;
}
