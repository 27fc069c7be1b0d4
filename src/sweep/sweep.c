/* sweep.c: a sweep file -> struct sweep (sweep.h): its keys, parameters and targets checked, and its
 * variants expanded (grid or random draws). The variants' folders are written by sweep_variant.c
 * (scenes) and sweep_data.c (data tables), run by sweep_run.c and aggregated by sweep_collect.c.
 * Contract: a sweep that loads has every target's path checked on the first variant, so that a bad
 * key is the sweep file's error (its line) before anything runs. The file is read through scene.h's
 * tree functions (the scene reader, scene.c and its three siblings, is libconfig's one user). */
#define _XOPEN_SOURCE 700 /* realpath */
#include "sweep_internal.h"
#include "scene.h"
#include "stats.h"
#include "sweep.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- the sweep file ------------------------------------------------------------------------- */

#define LINE(st) (scene_node_line(st))

static int fail_at(struct hs_error *err, const struct sweep *sw, const struct scene_node *st, const char *key,
                   const char *msg)
{
    return hs_fail(err, HS_EINPUT, sw->path, st ? LINE(st) : 0, key, "%s", msg);
}

static int check_keys(const struct sweep *sw, const struct scene_node *g, const char *what, const char *const *allowed,
                      struct hs_error *err)
{
    for (int i = 0; i < scene_node_length(g); i++) {
        const struct scene_node *m = scene_node_elem(g, i);
        const char *name = scene_node_name(m);
        int ok = 0;
        for (int k = 0; allowed[k]; k++) ok |= strcmp(allowed[k], name) == 0;
        if (ok) continue;
        char list[512] = "";
        size_t n = 0;
        for (int k = 0; allowed[k] && n < sizeof list; k++)
            n += (size_t)snprintf(list + n, sizeof list - n, "%s%s", k ? ", " : "", allowed[k]);
        return hs_fail(err, HS_EINPUT, sw->path, LINE(m), name, "unknown key in %s (expected one of: %s)", what, list);
    }
    return HS_OK;
}

int sweep_get_num(const struct scene_node *m, double *out)
{
    int t = scene_node_type(m);
    if (t == SCENE_FLOAT) *out = scene_node_float(m);
    else if (t == SCENE_INT) *out = scene_node_int(m);
    else if (t == SCENE_INT64) *out = (double)scene_node_int64(m);
    else return -1;
    return isfinite(*out) ? 0 : -1;
}

static int member_num(const struct sweep *sw, const struct scene_node *g, const char *key, double *out, int required,
                      struct hs_error *err)
{
    const struct scene_node *m = scene_node_member(g, key);
    if (!m) return required ? hs_fail(err, HS_EINPUT, sw->path, LINE(g), key, "missing (expected a number)") : 1;
    if (sweep_get_num(m, out)) return fail_at(err, sw, m, key, "expected a finite number");
    return HS_OK;
}

static int member_str(const struct sweep *sw, const struct scene_node *g, const char *key, char *out, size_t n,
                      struct hs_error *err)
{
    const struct scene_node *m = scene_node_member(g, key);
    if (!m) return 1;
    if (scene_node_type(m) != SCENE_STRING) return fail_at(err, sw, m, key, "expected a \"string\"");
    const char *v = scene_node_string(m);
    if (strlen(v) >= n) return fail_at(err, sw, m, key, "too long");
    snprintf(out, n, "%s", v);
    return HS_OK;
}

static int read_value(const struct scene_node *e, struct sweep_value *v)
{
    memset(v, 0, sizeof *v);
    switch (scene_node_type(e)) {
    case SCENE_INT:
    case SCENE_INT64: v->type = SWEEP_INT; return sweep_get_num(e, &v->num);
    case SCENE_FLOAT: v->type = SWEEP_NUM; return sweep_get_num(e, &v->num);
    case SCENE_BOOL:
        v->type = SWEEP_BOOL;
        v->num = scene_node_bool(e);
        return 0;
    case SCENE_STRING:
        v->type = SWEEP_STR;
        if (strlen(scene_node_string(e)) >= sizeof v->str) return -1;
        /* the value goes into variant.tsv and sweep.tsv cells and a comment line of scene.cfg */
        for (const unsigned char *c = (const unsigned char *)scene_node_string(e); *c; c++)
            if (*c < 0x20 || *c == 0x7f) return -1;
        snprintf(v->str, sizeof v->str, "%s", scene_node_string(e));
        return 0;
    default: return -1;
    }
}

/* A target: "data:TABLE:ROW:COLUMN" or a scene path; op and gain from group g (the parameter or
 * an entry of its "with" list). */
static int read_target(const struct sweep *sw, const struct scene_node *g, struct sweep_target *t, struct hs_error *err)
{
    memset(t, 0, sizeof *t);
    t->gain = 1;
    t->line = LINE(g);
    int rc = member_str(sw, g, "key", t->key, sizeof t->key, err);
    if (rc == 1)
        return hs_fail(err, HS_EINPUT, sw->path, LINE(g), "key",
                       "missing (expected \"group.member\" or \"data:TABLE:ROW:COLUMN\")");
    if (rc) return rc;
    const struct scene_node *km = scene_node_member(g, "key");
    t->line = LINE(km);
    if (strncmp(t->key, "data:", 5) == 0) {
        t->is_data = 1;
        char tmp[256];
        snprintf(tmp, sizeof tmp, "%s", t->key + 5);
        char *a = strchr(tmp, ':'), *b = a ? strchr(a + 1, ':') : NULL;
        if (!a || !b || a == tmp || b == a + 1 || !b[1] || strchr(b + 1, ':'))
            return fail_at(err, sw, km, t->key,
                           "a data key is data:TABLE:ROW:COLUMN, e.g. data:muscles/moment_arms.tsv:FPL:dof1");
        *a = *b = '\0';
        if (tmp[0] == '/' || strstr(tmp, ".."))
            return fail_at(err, sw, km, t->key,
                           "the table is a path inside the data folder (muscles/..., scenes/hand/...)");
        snprintf(t->table, sizeof t->table, "%s", tmp);
        snprintf(t->row, sizeof t->row, "%s", a + 1);
        snprintf(t->col, sizeof t->col, "%s", b + 1);
    } else if (!t->key[0] || t->key[0] == '.' || t->key[strlen(t->key) - 1] == '.' || strstr(t->key, "..")) {
        return fail_at(err, sw, km, t->key, "expected a path group.member (e.g. hand.strength, cases.[2].act_max)");
    }
    char op[16] = "set";
    if ((rc = member_str(sw, g, "op", op, sizeof op, err)) > 1) return rc;
    if (strcmp(op, "set") == 0) t->op = SWEEP_SET;
    else if (strcmp(op, "scale") == 0) t->op = SWEEP_SCALE;
    else if (strcmp(op, "add") == 0) t->op = SWEEP_ADD;
    else return fail_at(err, sw, scene_node_member(g, "op"), "op", "expected set, scale or add");
    if ((rc = member_num(sw, g, "gain", &t->gain, 0, err)) > 1) return rc;
    return HS_OK;
}

/* A parameter's with = ( { key; op; gain; } ... ): the further keys one parameter sets, after its first. */
static int read_with(struct sweep *sw, const struct scene_node *with, struct sweep_param *p, struct hs_error *err)
{
    static const char *const with_keys[] = {"key", "op", "gain", NULL};
    int rc;
    if (!(scene_node_type(with) == SCENE_LIST))
        return fail_at(err, sw, with, "with",
                       "expected a list of groups ( { key = \"...\"; op = \"add\"; gain = 0.5; } )");
    int n = scene_node_length(with);
    if (n > SWEEP_MAX_TARGETS - 1) return fail_at(err, sw, with, "with", "too many keys in one parameter");
    for (int i = 0; i < n; i++) {
        const struct scene_node *e = scene_node_elem(with, i);
        if (!(scene_node_type(e) == SCENE_GROUP))
            return fail_at(err, sw, e, "with", "each entry is a group { key = \"...\"; }");
        if ((rc = check_keys(sw, e, "a with entry", with_keys, err))) return rc;
        if ((rc = read_target(sw, e, &p->target[p->ntargets++], err))) return rc;
    }
    return HS_OK;
}

static int read_param(struct sweep *sw, const struct scene_node *g, struct sweep_param *p, struct hs_error *err)
{
    static const char *const keys[] = {"key",   "name",         "op",   "gain", "with", "values", "range",
                                       "steps", "distribution", "mean", "sd",   "min",  "max",    NULL};
    int rc;
    memset(p, 0, sizeof *p);
    p->line = LINE(g);
    if (!(scene_node_type(g) == SCENE_GROUP))
        return fail_at(err, sw, g, "parameters", "each parameter is a group { key = \"...\"; values = [...]; }");
    if ((rc = check_keys(sw, g, "a parameter", keys, err))) return rc;
    if ((rc = read_target(sw, g, &p->target[0], err))) return rc;
    p->ntargets = 1;
    p->line = p->target[0].line;
    snprintf(p->name, sizeof p->name, "%.127s", p->target[0].key);
    if ((rc = member_str(sw, g, "name", p->name, sizeof p->name, err)) > 1) return rc;
    for (const char *c = p->name; *c; c++)
        if (*c == '\t' || *c == '\n' || *c == '|')
            return fail_at(err, sw, scene_node_member(g, "name"), "name", "no tabs, newlines or '|' in a column name");
    const struct scene_node *with = scene_node_member(g, "with");
    if (with && (rc = read_with(sw, with, p, err))) return rc;
    const struct scene_node *vals = scene_node_member(g, "values");
    const struct scene_node *range = scene_node_member(g, "range");
    const struct scene_node *dist = scene_node_member(g, "distribution");
    if ((vals != NULL) + (range != NULL) + (dist != NULL) != 1)
        return fail_at(err, sw, g, p->target[0].key,
                       "give exactly one of values = [...], range = [lo, hi] (with steps), distribution = \"normal\" "
                       "or \"uniform\"");
    p->lo = -INFINITY, p->hi = INFINITY;
    if (vals) {
        p->source = SWEEP_VALUES;
        if (!(scene_node_type(vals) == SCENE_ARRAY) && !(scene_node_type(vals) == SCENE_LIST))
            return fail_at(err, sw, vals, "values", "expected a list [a, b, ...]");
        int n = scene_node_length(vals);
        if (n < 1 || n > SWEEP_MAX_VALUES) return fail_at(err, sw, vals, "values", "expected 1 to 1024 values");
        p->values = calloc((size_t)n, sizeof *p->values);
        if (!p->values) return hs_fail(err, HS_EINTERNAL, sw->path, 0, "", "out of memory");
        for (int i = 0; i < n; i++)
            if (read_value(scene_node_elem(vals, i), &p->values[i]))
                return hs_fail(err, HS_EINPUT, sw->path, LINE(vals), "values",
                               "entry %d is not a number, bool or string (< 64 characters, no tab or line break)",
                               i + 1);
        p->nvalues = n;
    } else if (range) {
        p->source = SWEEP_RANGE;
        double lohi[2];
        if (!(scene_node_type(range) == SCENE_ARRAY) || scene_node_length(range) != 2 ||
            sweep_get_num(scene_node_elem(range, 0), &lohi[0]) || sweep_get_num(scene_node_elem(range, 1), &lohi[1]))
            return fail_at(err, sw, range, "range", "expected [lo, hi], two numbers");
        p->lo = lohi[0], p->hi = lohi[1];
        double steps;
        if ((rc = member_num(sw, g, "steps", &steps, 0, err)) > 1) return rc;
        if (rc == 1 && !sw->random)
            return fail_at(err, sw, range, "steps", "a range in grid mode needs steps (2 or more)");
        if (rc == 0) {
            if (steps != floor(steps) || steps < 2 || steps > SWEEP_MAX_VALUES)
                return fail_at(err, sw, scene_node_member(g, "steps"), "steps",
                               "expected a whole number from 2 to 1024");
            p->nvalues = (int)steps;
            p->values = calloc((size_t)p->nvalues, sizeof *p->values);
            if (!p->values) return hs_fail(err, HS_EINTERNAL, sw->path, 0, "", "out of memory");
            for (int i = 0; i < p->nvalues; i++) {
                p->values[i].type = SWEEP_NUM;
                p->values[i].num = i == p->nvalues - 1 ? p->hi : p->lo + (p->hi - p->lo) * i / (p->nvalues - 1);
            }
        }
    } else {
        char d[32];
        if ((rc = member_str(sw, g, "distribution", d, sizeof d, err))) return rc;
        if (!sw->random)
            return fail_at(err, sw, dist, "distribution",
                           "random draws need mode = \"random\" (grid mode takes values or range)");
        double lo = -INFINITY, hi = INFINITY;
        if ((rc = member_num(sw, g, "min", &lo, 0, err)) > 1) return rc;
        if ((rc = member_num(sw, g, "max", &hi, 0, err)) > 1) return rc;
        p->lo = lo, p->hi = hi;
        if (strcmp(d, "normal") == 0) {
            p->source = SWEEP_NORMAL;
            if ((rc = member_num(sw, g, "mean", &p->mean, 1, err))) return rc;
            if ((rc = member_num(sw, g, "sd", &p->sd, 1, err))) return rc;
            if (!(p->sd >= 0)) return fail_at(err, sw, scene_node_member(g, "sd"), "sd", "must be 0 or more");
            if (!(p->lo <= p->mean && p->mean <= p->hi))
                return fail_at(err, sw, g, "mean", "the mean lies outside [min, max]");
        } else if (strcmp(d, "uniform") == 0) {
            p->source = SWEEP_UNIFORM;
            if (!isfinite(lo) || !isfinite(hi))
                return fail_at(err, sw, dist, "distribution", "a uniform distribution needs min and max");
        } else
            return fail_at(err, sw, dist, "distribution",
                           "expected \"normal\" (mean, sd; optional min, max) or \"uniform\" (min, max)");
    }
    if (!(p->lo <= p->hi)) return fail_at(err, sw, g, p->target[0].key, "lower bound above upper bound");
    int numeric = p->source != SWEEP_VALUES;
    for (int i = 0; i < p->nvalues && !numeric; i++)
        numeric = p->values[i].type == SWEEP_NUM || p->values[i].type == SWEEP_INT;
    for (int t = 0; t < p->ntargets; t++) {
        const struct sweep_target *tg = &p->target[t];
        for (int i = 0; i < p->nvalues; i++)
            if ((tg->op != SWEEP_SET || tg->gain != 1) &&
                (p->values[i].type == SWEEP_STR || p->values[i].type == SWEEP_BOOL))
                return hs_fail(err, HS_EINPUT, sw->path, tg->line, tg->key, "op %s and gain need numbers, not '%s'",
                               tg->op == SWEEP_SCALE ? "scale"
                               : tg->op == SWEEP_ADD ? "add"
                                                     : "set",
                               p->values[i].type == SWEEP_STR ? p->values[i].str : "a bool");
    }
    (void)numeric;
    return HS_OK;
}

void sweep_free(struct sweep *sw)
{
    for (int p = 0; p < SWEEP_MAX_PARAMS; p++) {
        free(sw->param[p].values);
        sw->param[p].values = NULL;
        free(sw->param[p].est);
        sw->param[p].est = NULL;
    }
    free(sw->value);
    sw->value = NULL;
}

/* The keys of a registry sweep (mode = "registry"): design; registry, rows and fix belong to it alone. */
static int registry_keys(struct sweep *sw, const struct scene_node *root, enum sweep_design design_over,
                         struct hs_error *err)
{
    static const char *const only[] = {"registry", "rows", "fix", "design", NULL};
    for (int k = 0; only[k] && !sw->design; k++)
        if (scene_node_member(root, only[k]))
            return fail_at(err, sw, scene_node_member(root, only[k]), only[k], "belongs to mode = \"registry\"");
    if (!sw->design) return HS_OK;
    if (scene_node_member(root, "parameters"))
        return fail_at(
            err, sw, scene_node_member(root, "parameters"), "parameters",
            "a registry sweep draws the registry's rows (rows = [...] chooses among them, fix = [...] holds some at "
            "their nominal); parameters are for grid and random sweeps");
    char d[16] = "rank";
    int rc = member_str(sw, root, "design", d, sizeof d, err);
    if (rc > 1) return rc;
    if (strcmp(d, "rank") == 0) sw->design = SWEEP_RANK;
    else if (strcmp(d, "sobol") == 0) sw->design = SWEEP_SOBOL;
    else if (strcmp(d, "oat") == 0) sw->design = SWEEP_OAT;
    else
        return fail_at(err, sw, scene_node_member(root, "design"), "design", "expected \"rank\", \"sobol\" or \"oat\"");
    if (design_over != SWEEP_NO_DESIGN) sw->design = design_over;
    return HS_OK;
}

/* Every key of every row, on the nominal variant with its values applied (variant 0 applies nothing). */
static int check_registry_paths(struct sweep *sw, const char *data_dir, struct hs_error *err)
{
    for (int p = 0; p < sw->nparams; p++) sw->value[p].nominal = 0;
    struct scene_tree *vc = NULL;
    int rc = sweep_variant_scene(sw, 0, &vc, err);
    scene_tree_free(vc);
    if (!rc) rc = sweep_check_data(sw, 0, data_dir, err);
    for (int p = 0; p < sw->nparams; p++) sw->value[p].nominal = 1;
    return rc;
}

/* base = "scene.cfg": the scene to vary, relative to the sweep file's folder dir (or absolute); it must
 * be a regular file and not the sweep file itself. */
static int read_base(struct sweep *sw, const struct scene_node *root, const char *path, const char *dir,
                     struct hs_error *err)
{
    char base[1024];
    int rc;
    if ((rc = member_str(sw, root, "base", base, sizeof base, err))) {
        if (rc == 1)
            rc = hs_fail(err, HS_EINPUT, path, 0, "base", "missing: the scene to vary, relative to the sweep file");
        return rc;
    }
    if (base[0] == '/') snprintf(sw->base, sizeof sw->base, "%s", base);
    else snprintf(sw->base, sizeof sw->base, "%s/%s", dir, base);
    char a[PATH_MAX], b[PATH_MAX];
    const struct scene_node *bm = scene_node_member(root, "base");
    if (realpath(sw->base, a) && realpath(path, b) && strcmp(a, b) == 0)
        return fail_at(err, sw, bm, "base",
                       "names this sweep file itself; base is the scene file to vary (e.g. \"../palmar_dynamic.cfg\")");
    struct stat st;
    if (stat(sw->base, &st) != 0 || !S_ISREG(st.st_mode)) {
        char msg[PATH_MAX + 80];
        snprintf(msg, sizeof msg, "cannot open the base scene (looked for %.3000s: %s)", sw->base,
                 stat(sw->base, &st) != 0 ? strerror(errno) : "not a regular file");
        return fail_at(err, sw, bm, "base", msg);
    }
    return HS_OK;
}

/* mode (grid, random or registry), the registry's keys, draws (draws_over > 0 replaces a registry
 * sweep's) and seed. */
static int read_mode(struct sweep *sw, const struct scene_node *root, int draws_over, enum sweep_design design_over,
                     struct hs_error *err)
{
    int rc;
    char mode[16] = "grid";
    if ((rc = member_str(sw, root, "mode", mode, sizeof mode, err)) > 1) return rc;
    if (strcmp(mode, "grid") == 0) sw->random = 0;
    else if (strcmp(mode, "random") == 0) sw->random = 1;
    else if (strcmp(mode, "registry") == 0) sw->random = 1, sw->design = SWEEP_RANK;
    else
        return fail_at(err, sw, scene_node_member(root, "mode"), "mode",
                       "expected \"grid\", \"random\" or \"registry\"");
    if ((rc = registry_keys(sw, root, design_over, err))) return rc;
    double x = 256;
    rc = member_num(sw, root, "draws", &x, sw->random && !sw->design, err);
    if (rc > 1) return rc;
    if (rc == 0 && !sw->random)
        return fail_at(err, sw, scene_node_member(root, "draws"), "draws", "draws are for mode = \"random\"");
    if (rc == 0 && (x != floor(x) || x < 1 || x > SWEEP_MAX_VARIANTS))
        return fail_at(err, sw, scene_node_member(root, "draws"), "draws", "expected a whole number from 1 to 100000");
    if (rc == 0 || sw->design) sw->draws = (int)x;
    if (draws_over > 0 && sw->design) sw->draws = draws_over;
    x = 1;
    if ((rc = member_num(sw, root, "seed", &x, 0, err)) > 1) return rc;
    if (x != floor(x) || x < 0 || x > 9e15)
        return fail_at(err, sw, scene_node_member(root, "seed"), "seed", "expected a whole number, 0 or more");
    sw->seed = (unsigned long long)x;
    return HS_OK;
}

/* trajectories, case and viewer: what each variant's run writes, and which case it runs. */
static int read_run_keys(struct sweep *sw, const struct scene_node *root, struct hs_error *err)
{
    const struct scene_node *tj = scene_node_member(root, "trajectories");
    if (tj) {
        if (scene_node_type(tj) != SCENE_BOOL) return fail_at(err, sw, tj, "trajectories", "expected true or false");
        sw->trajectories = scene_node_bool(tj);
    }
    const struct scene_node *oc = scene_node_member(root, "case");
    if (oc) {
        const char *cs = scene_node_type(oc) == SCENE_STRING ? scene_node_string(oc) : "";
        if (!cs[0] || strlen(cs) >= sizeof sw->only_case || strpbrk(cs, " \t\n'\"\\"))
            return fail_at(err, sw, oc, "case",
                           "expected one case's name, as `handsim run --case` takes it (\"optimized\")");
        snprintf(sw->only_case, sizeof sw->only_case, "%s", cs);
    }
    const struct scene_node *vw = scene_node_member(root, "viewer");
    if (vw) {
        if (scene_node_type(vw) != SCENE_BOOL) return fail_at(err, sw, vw, "viewer", "expected true or false");
        sw->viewer = scene_node_bool(vw);
        if (sw->viewer) sw->trajectories = 1; /* the view draws the trajectory */
    }
    return HS_OK;
}

/* collect = ["force", "F*"]: the quantities sweep.tsv gathers. */
static int read_collect(struct sweep *sw, const struct scene_node *root, struct hs_error *err)
{
    const struct scene_node *coll = scene_node_member(root, "collect");
    if (!coll) return HS_OK;
    int n = scene_node_length(coll);
    if ((!(scene_node_type(coll) == SCENE_ARRAY) && !(scene_node_type(coll) == SCENE_LIST)) || n > SWEEP_MAX_COLLECT)
        return fail_at(err, sw, coll, "collect",
                       "expected a list of at most 32 quantity names [\"force\", \"friction\"]");
    for (int i = 0; i < n; i++) {
        const struct scene_node *e = scene_node_elem(coll, i);
        if (scene_node_type(e) != SCENE_STRING || strlen(scene_node_string(e)) >= 64)
            return fail_at(err, sw, coll, "collect", "each entry is a quantity name (or a pattern like \"F*\")");
        snprintf(sw->collect[sw->ncollect++], 64, "%s", scene_node_string(e));
    }
    sw->collect_line = LINE(coll);
    return HS_OK;
}

/* slurm = { chunk; time; cpus_per_task; partition; }: how the job array is cut and asked for. */
static int read_slurm(struct sweep *sw, const struct scene_node *root, struct hs_error *err)
{
    static const char *const slurm_keys[] = {"chunk", "time", "cpus_per_task", "partition", NULL};
    const struct scene_node *sg = scene_node_member(root, "slurm");
    if (!sg) return HS_OK;
    int rc;
    if (!(scene_node_type(sg) == SCENE_GROUP))
        return fail_at(err, sw, sg, "slurm", "expected a group { chunk = 8; time = \"01:00:00\"; }");
    if ((rc = check_keys(sw, sg, "slurm", slurm_keys, err))) return rc;
    double x = sw->chunk;
    if ((rc = member_num(sw, sg, "chunk", &x, 0, err)) > 1) return rc;
    if (x != floor(x) || x < 1 || x > SWEEP_MAX_VARIANTS)
        return fail_at(err, sw, sg, "slurm.chunk", "expected a whole number from 1");
    sw->chunk = (int)x;
    x = sw->slurm_cpus;
    if ((rc = member_num(sw, sg, "cpus_per_task", &x, 0, err)) > 1) return rc;
    if (x != floor(x) || x < 1 || x > 1024)
        return fail_at(err, sw, sg, "slurm.cpus_per_task", "expected a whole number from 1 to 1024");
    sw->slurm_cpus = (int)x;
    if ((rc = member_str(sw, sg, "time", sw->slurm_time, sizeof sw->slurm_time, err)) > 1) return rc;
    if ((rc = member_str(sw, sg, "partition", sw->slurm_partition, sizeof sw->slurm_partition, err)) > 1) return rc;
    for (const char *c = sw->slurm_partition; *c; c++)
        if (!(*c == '_' || *c == '-' || *c == ',' || (*c >= '0' && *c <= '9') || (*c >= 'a' && *c <= 'z') ||
              (*c >= 'A' && *c <= 'Z')))
            return fail_at(err, sw, sg, "slurm.partition", "letters, digits, '_', '-' and ',' only");
    for (const char *c = sw->slurm_time; *c; c++)
        if (!((*c >= '0' && *c <= '9') || *c == ':' || *c == '-'))
            return fail_at(err, sw, sg, "slurm.time", "expected a Slurm time such as \"01:00:00\" or \"1-00:00:00\"");
    return HS_OK;
}

/* parameters = ( { key; values or a distribution; }, ... ): each read, no name twice; *params the list. */
static int read_params(struct sweep *sw, const struct scene_node *root, const char *path,
                       const struct scene_node **params, struct hs_error *err)
{
    int rc;
    *params = scene_node_member(root, "parameters");
    if (!*params || !(scene_node_type(*params) == SCENE_LIST) || scene_node_length(*params) < 1)
        return hs_fail(err, HS_EINPUT, path, *params ? LINE(*params) : 0, "parameters",
                       "expected a list of groups ( { key = \"hand.strength\"; values = [0.8, 1.0]; }, ... )");
    if (scene_node_length(*params) > SWEEP_MAX_PARAMS)
        return fail_at(err, sw, *params, "parameters", "at most 32 parameters");
    for (int i = 0; i < scene_node_length(*params); i++) {
        if ((rc = read_param(sw, scene_node_elem(*params, i), &sw->param[i], err))) return rc;
        sw->nparams = i + 1;
        for (int k = 0; k < i; k++)
            if (strcmp(sw->param[k].name, sw->param[i].name) == 0)
                return hs_fail(err, HS_EINPUT, path, sw->param[i].line, sw->param[i].name,
                               "appears twice (give one of them a name = \"...\")");
    }
    return HS_OK;
}

/* The variants' values: every combination of the grid (the last parameter varying fastest), or
 * sw->draws random draws from sw->seed. */
static int expand_variants(struct sweep *sw, const struct scene_node *params, const char *path, struct hs_error *err)
{
    if (sw->random) sw->nvariants = sw->draws;
    else {
        double n = 1;
        for (int p = 0; p < sw->nparams; p++) n *= sw->param[p].nvalues;
        if (n > SWEEP_MAX_VARIANTS)
            return hs_fail(err, HS_EINPUT, path, LINE(params), "parameters", "the grid has %.0f variants, at most %d",
                           n, SWEEP_MAX_VARIANTS);
        sw->nvariants = (int)n;
    }
    sw->value = calloc((size_t)sw->nvariants * (size_t)sw->nparams, sizeof *sw->value);
    if (!sw->value) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    struct stats_rng *state = sw->random ? stats_rng_new(sw->seed) : NULL;
    if (sw->random && !state) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    for (int v = 0; v < sw->nvariants; v++) {
        int rest = v;
        for (int p = sw->nparams - 1; p >= 0; p--) {
            struct sweep_value *out = &sw->value[(size_t)v * (size_t)sw->nparams + (size_t)p];
            if (sw->random) continue;
            *out = sw->param[p].values[rest % sw->param[p].nvalues]; /* the last parameter varies fastest */
            rest /= sw->param[p].nvalues;
        }
        if (sw->random)
            for (int p = 0; p < sw->nparams; p++)
                sweep_draw(&sw->param[p], state, &sw->value[(size_t)v * (size_t)sw->nparams + (size_t)p]);
    }
    stats_rng_free(state);
    return HS_OK;
}

/* The sweep file's keys read into sw from its tree (the file read, its includes checked); dir is the
 * sweep file's folder. */
static int read_sweep(struct sweep *sw, const struct scene_node *root, const char *path, const char *dir,
                      const char *data_dir, int draws_over, enum sweep_design design_over, struct hs_error *err)
{
    static const char *const keys[] = {"base",    "title",  "mode",         "draws",        "seed",      "parameters",
                                       "collect", "slurm",  "trajectories", "registry",     "rows",      "fix",
                                       "design",  "viewer", "case",         "from_nominal", "draws_set", NULL};
    int rc;
    if ((rc = check_keys(sw, root, "a sweep file", keys, err))) return rc;
    if ((rc = read_base(sw, root, path, dir, err))) return rc;
    if ((rc = read_mode(sw, root, draws_over, design_over, err))) return rc;
    if ((rc = read_run_keys(sw, root, err)) || (rc = sweep_nominal_read(sw, root, err))) return rc;
    if ((rc = read_collect(sw, root, err))) return rc;
    if ((rc = read_slurm(sw, root, err))) return rc;
    if (sw->design) { /* the registry's rows are the parameters (sweep_registry.c) */
        if ((rc = sweep_registry_expand(sw, root, dir, data_dir, err))) return rc;
        return check_registry_paths(sw, data_dir, err);
    }
    const struct scene_node *params;
    if ((rc = read_params(sw, root, path, &params, err))) return rc;
    if ((rc = expand_variants(sw, params, path, err))) return rc;
    /* every path, on the first variant */
    struct scene_tree *vc = NULL;
    if ((rc = sweep_variant_scene(sw, 0, &vc, err))) return rc;
    scene_tree_free(vc);
    return sweep_check_data(sw, 0, data_dir, err);
}

/* sweep_load of the file path, or of text[0..len) when text is not NULL (path then names it). */
static int load_any(const char *path, const char *text, size_t len, const char *data_dir, int draws_over,
                    enum sweep_design design_over, struct sweep *sw, struct hs_error *err)
{
    memset(sw, 0, sizeof *sw);
    snprintf(sw->path, sizeof sw->path, "%s", path);
    const char *bn = strrchr(path, '/');
    snprintf(sw->name, sizeof sw->name, "%s", bn ? bn + 1 : path);
    char *dot = strrchr(sw->name, '.');
    if (dot) *dot = '\0';
    sw->chunk = 8;
    sw->slurm_cpus = 1;
    snprintf(sw->slurm_time, sizeof sw->slurm_time, "01:00:00");
    char dir[1024];
    snprintf(dir, sizeof dir, "%s", path);
    char *sl = strrchr(dir, '/');
    if (sl) *sl = '\0';
    else snprintf(dir, sizeof dir, ".");
    struct scene_tree *cfg = scene_tree_new(SCENE_TREE_SWEEP, dir);
    if (!cfg) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    int rc = HS_OK;
    if (text && (memchr(text, 0, len) || text[len] != '\0'))
        rc = hs_fail(err, HS_EINPUT, path, 0, "", "binary data (NUL byte): not a sweep file");
    if (!rc) rc = text ? scene_check_includes_text(text, len, path, dir, err) : scene_check_includes(path, dir, err);
    if (!rc && scene_tree_read(cfg, path, text)) {
        const char *ef = scene_tree_error_file(cfg);
        rc = hs_fail(err, HS_EINPUT, ef ? ef : path, scene_tree_error_line(cfg), "", "%s%s", scene_tree_error_text(cfg),
                     scene_tree_error_is_io(cfg) ? " (cannot read the sweep file)" : "");
    }
    if (!rc) rc = read_sweep(sw, scene_tree_root(cfg), path, dir, data_dir, draws_over, design_over, err);
    scene_tree_free(cfg);
    if (rc) sweep_free(sw);
    return rc;
}

int sweep_load(const char *path, const char *data_dir, struct sweep *sw, struct hs_error *err)
{
    return load_any(path, NULL, 0, data_dir, 0, SWEEP_NO_DESIGN, sw, err);
}

int sweep_load_with(const char *path, const char *data_dir, int draws, enum sweep_design design, struct sweep *sw,
                    struct hs_error *err)
{
    return load_any(path, NULL, 0, data_dir, draws, design, sw, err);
}

int sweep_load_text(const char *text, size_t len, const char *path, const char *data_dir, struct sweep *sw,
                    struct hs_error *err)
{
    return load_any(path, text, len, data_dir, 0, SWEEP_NO_DESIGN, sw, err);
}
