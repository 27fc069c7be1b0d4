/* sweep_registry.c: a sweep of mode "registry" (sweep.h, enum sweep_design): its parameters are the rows of
 * the registry of estimates (estimates.h) that apply to the base scene's experiment, and its variants are a
 * design over them: variant 0 the nominal, then quasi-random draws (stats.h: Sobol's sequence up to 32
 * dimensions, a Latin hypercube beyond), the A/B/AB_i design of Sobol indices, or one row at a time.
 *
 * A point u of (0, 1)^d becomes a variant through each row's inverse distribution function
 * (est_value_at), so the draws are as uniform in probability as the sequence is in the unit cube. The
 * sequence is deterministic: every process that expands the sweep (the local runner, each Slurm task, the
 * collect step) finds the same variants. */
#include "sweep_internal.h"
#include "estimates.h"
#include "scene.h"
#include "stats.h"
#include "sweep.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LINE(st) (scene_node_line(st))

/* A registry row's value as a sweep value: numbers as numbers, a choice's alternative as a number when it
 * reads as one (a data cell), else as text (a scene string such as hand.muscle_set). */
static void to_value(const struct est_row *r, const struct est_value *e, int nominal, struct sweep_value *out)
{
    memset(out, 0, sizeof *out);
    out->nominal = nominal;
    out->type = SWEEP_NUM;
    if (!e->is_choice) {
        out->num = e->num;
        return;
    }
    out->choice = e->choice;
    const char *txt = r->choice[e->choice];
    char *end;
    double x = strtod(txt, &end);
    if (txt[0] && !*end && isfinite(x)) out->num = x;
    else {
        out->type = SWEEP_STR;
        snprintf(out->str, sizeof out->str, "%s", txt);
    }
}

/* A target from one of the row's keys (the syntax the reader checked). Errors about it name the row. */
static void make_target(const struct est_row *r, const char *key, struct sweep_target *t)
{
    memset(t, 0, sizeof *t);
    snprintf(t->key, sizeof t->key, "%s", key);
    t->gain = 1;
    t->line = r->line;
    t->file = r->file;
    t->op = r->op == EST_SCALE  ? SWEEP_SCALE
            : r->op == EST_ADD  ? SWEEP_ADD
            : r->op == EST_REST ? SWEEP_REST
                                : SWEEP_SET;
    if (strncmp(key, "data:", 5) != 0) return;
    t->is_data = 1;
    char tmp[256];
    snprintf(tmp, sizeof tmp, "%s", key + 5);
    char *a = strchr(tmp, ':'), *b = a ? strchr(a + 1, ':') : NULL;
    if (!a || !b) return;
    *a = *b = '\0';
    snprintf(t->table, sizeof t->table, "%s", tmp);
    snprintf(t->row, sizeof t->row, "%s", a + 1);
    snprintf(t->col, sizeof t->col, "%s", b + 1);
}

/* The names of a list member (rows, fix) into names[], each a registry row; n returned, or -1 (err set). */
static int name_list(const struct sweep *sw, const struct scene_node *root, const char *key,
                     const struct est_registry *reg, char (*names)[64], int max, struct hs_error *err)
{
    const struct scene_node *l = scene_node_member(root, key);
    if (!l) return 0;
    int n = scene_node_length(l);
    if ((scene_node_type(l) != SCENE_ARRAY && scene_node_type(l) != SCENE_LIST) || n > max) {
        hs_fail(err, HS_EINPUT, sw->path, LINE(l), key, "expected a list of registry row names [\"hand_size\", ...]");
        return -1;
    }
    for (int i = 0; i < n; i++) {
        const struct scene_node *e = scene_node_elem(l, i);
        if (scene_node_type(e) != SCENE_STRING || !est_find(reg, scene_node_string(e))) {
            hs_fail(err, HS_EINPUT, sw->path, LINE(l), key, "entry %d is not a row of the registry %s", i + 1,
                    sw->registry);
            return -1;
        }
        snprintf(names[i], 64, "%s", scene_node_string(e));
    }
    return n;
}

static int listed(char (*names)[64], int n, const char *name)
{
    for (int i = 0; i < n; i++)
        if (strcmp(names[i], name) == 0) return 1;
    return 0;
}

/* The base scene's experiment (its top-level key `experiment`). */
static int base_experiment(struct sweep *sw, struct hs_error *err)
{
    struct scene_tree *cfg = NULL;
    int rc = sweep_variant_scene(sw, 0, &cfg, err); /* no parameters yet: the base scene as it reads */
    if (rc) return rc;
    const struct scene_node *e = scene_node_member(scene_tree_root(cfg), "experiment");
    if (e && scene_node_type(e) == SCENE_STRING && strlen(scene_node_string(e)) < sizeof sw->experiment)
        snprintf(sw->experiment, sizeof sw->experiment, "%s", scene_node_string(e));
    else rc = hs_fail(err, HS_EINPUT, sw->base, 0, "experiment", "a registry sweep's base scene names its experiment");
    scene_tree_free(cfg);
    return rc;
}

/* The parameters: every row that applies (and is listed in rows, when given), less those in fix. */
static int make_params(struct sweep *sw, const struct scene_node *root, const struct est_registry *reg,
                       struct hs_error *err)
{
    static char only[EST_MAX_ROWS][64], fix[EST_MAX_ROWS][64];
    int nonly = name_list(sw, root, "rows", reg, only, EST_MAX_ROWS, err);
    if (nonly < 0) return HS_EINPUT;
    int nfix = name_list(sw, root, "fix", reg, fix, EST_MAX_ROWS, err);
    if (nfix < 0) return HS_EINPUT;
    for (int i = 0; i < nonly; i++)
        if (!est_applies(est_find(reg, only[i]), sw->experiment))
            return hs_fail(err, HS_EINPUT, sw->path, LINE(scene_node_member(root, "rows")), "rows",
                           "row %s does not apply to %s (its applies column)", only[i], sw->experiment);
    for (int i = 0; i < reg->nrows; i++) {
        const struct est_row *r = &reg->row[i];
        if (!est_applies(r, sw->experiment) || (nonly && !listed(only, nonly, r->name)) || listed(fix, nfix, r->name))
            continue;
        if (sw->nparams == SWEEP_MAX_PARAMS)
            return hs_fail(err, HS_EINPUT, r->file, r->line, "name", "more than %d registry rows apply to %s",
                           SWEEP_MAX_PARAMS, sw->experiment);
        struct sweep_param *p = &sw->param[sw->nparams++];
        memset(p, 0, sizeof *p);
        p->source = SWEEP_REGISTRY;
        p->line = r->line;
        p->lo = -INFINITY, p->hi = INFINITY;
        if (!(p->est = malloc(sizeof *p->est))) return hs_fail(err, HS_EINTERNAL, sw->path, 0, "", "out of memory");
        *p->est = *r;
        snprintf(p->name, sizeof p->name, "%s", r->name);
        for (int k = 0; k < r->nkeys; k++) make_target(p->est, r->key[k], &p->target[p->ntargets++]);
    }
    if (sw->nparams == 0)
        return hs_fail(err, HS_EINPUT, sw->path, 0, "mode", "no row of the registry %s applies to %s", sw->registry,
                       sw->experiment);
    return HS_OK;
}

/* The variants' values of the design (nvariants set, value allocated and filled). */
static int make_design(struct sweep *sw, struct hs_error *err)
{
    int d = sw->nparams, N = sw->draws;
    double nv = sw->design == SWEEP_OAT ? d + 1.0 : sw->design == SWEEP_SOBOL ? (double)N * (d + 2) + 1 : N + 1.0;
    if (nv > SWEEP_MAX_VARIANTS)
        return hs_fail(err, HS_EINPUT, sw->path, 0, "draws", "the design has %.0f variants, at most %d", nv,
                       SWEEP_MAX_VARIANTS);
    sw->nvariants = (int)nv;
    sw->value = calloc((size_t)sw->nvariants * (size_t)d, sizeof *sw->value);
    if (!sw->value) return hs_fail(err, HS_EINTERNAL, sw->path, 0, "", "out of memory");
    for (int v = 0; v < sw->nvariants; v++) /* every value nominal, then the design's */
        for (int p = 0; p < d; p++) {
            struct est_value e = est_nominal(sw->param[p].est);
            to_value(sw->param[p].est, &e, 1, &sw->value[(size_t)v * d + p]);
        }
    if (sw->design == SWEEP_OAT) {
        snprintf(sw->sequence, sizeof sw->sequence, "none");
        for (int p = 0; p < d; p++) {
            const struct est_row *r = sw->param[p].est;
            struct est_value lo = est_value_at(r, 0.05), hi = est_value_at(r, 0.95), e = hi;
            if (r->dist == EST_CHOICE) e.choice = 1;
            else if (fabs(lo.num - r->nominal) > fabs(hi.num - r->nominal)) e = lo;
            to_value(r, &e, 0, &sw->value[(size_t)(1 + p) * d + p]);
        }
        return HS_OK;
    }
    int dim = sw->design == SWEEP_SOBOL ? 2 * d : d;
    struct stats_qrng *q = stats_qrng_new(dim, N);
    double *u = malloc((size_t)dim * sizeof *u);
    if (!q || !u) {
        stats_qrng_free(q);
        free(u);
        return hs_fail(err, HS_EINTERNAL, sw->path, 0, "", "out of memory");
    }
    snprintf(sw->sequence, sizeof sw->sequence, "%s", stats_qrng_name(q));
    for (int j = 0; j < N; j++) {
        stats_qrng_next(q, u);
        for (int p = 0; p < d; p++) {
            const struct est_row *r = sw->param[p].est;
            struct est_value a = est_value_at(r, u[p]);
            to_value(r, &a, 0, &sw->value[(size_t)(1 + j) * d + p]);
            if (sw->design != SWEEP_SOBOL) continue;
            struct est_value b = est_value_at(r, u[d + p]);
            to_value(r, &b, 0, &sw->value[(size_t)(1 + N + j) * d + p]);
            for (int i = 0; i < d; i++) /* AB_i: A's point with coordinate i from B */
                to_value(r, i == p ? &b : &a, 0, &sw->value[(size_t)(1 + 2 * N + i * N + j) * d + p]);
        }
    }
    stats_qrng_free(q);
    free(u);
    return HS_OK;
}

int sweep_registry_expand(struct sweep *sw, const struct scene_node *root, const char *dir, const char *data_dir,
                          struct hs_error *err)
{
    const struct scene_node *rg = scene_node_member(root, "registry");
    if (rg) {
        if (scene_node_type(rg) != SCENE_STRING)
            return hs_fail(err, HS_EINPUT, sw->path, LINE(rg), "registry", "expected a folder \"...\"");
        const char *s = scene_node_string(rg);
        if (s[0] == '/') snprintf(sw->registry, sizeof sw->registry, "%s", s);
        else snprintf(sw->registry, sizeof sw->registry, "%.500s/%.500s", dir, s);
    } else snprintf(sw->registry, sizeof sw->registry, "%.1000s/scenes/estimates", data_dir);
    struct est_registry reg;
    int rc = est_load_dir(sw->registry, &reg, err);
    if (rc) return rc;
    if (!(rc = base_experiment(sw, err)) && !(rc = make_params(sw, root, &reg, err))) rc = make_design(sw, err);
    est_free(&reg);
    return rc;
}

/* Row p's value in variant v as a number for rank correlations: the value, or a choice's index. */
double sweep_registry_x(const struct sweep *sw, int v, int p)
{
    const struct sweep_value *x = sweep_value_of(sw, v, p);
    return sw->param[p].est && sw->param[p].est->dist == EST_CHOICE ? (double)x->choice : x->num;
}

/* The values a registry parameter takes at the ends of what it draws (a numeric row's lowest and highest,
 * u = 0 and 1 of est_value_at; a choice row's every alternative), at most n of them into v: the plan's
 * up-front check runs each (plan_check.c). */
int sweep_registry_ends(const struct sweep_param *q, struct sweep_value *v, int n)
{
    const struct est_row *r = q->est;
    if (!r || n < 2) return 0;
    if (r->dist == EST_CHOICE) {
        int k = 0;
        for (int i = 0; i < r->nchoices && k < n; i++) {
            struct est_value e = {1, 0, i};
            to_value(r, &e, 0, &v[k++]);
        }
        return k;
    }
    struct est_value lo = est_value_at(r, 0), hi = est_value_at(r, 1);
    to_value(r, &lo, 0, &v[0]);
    to_value(r, &hi, 0, &v[1]);
    return 2;
}
