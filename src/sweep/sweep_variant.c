/* sweep_variant.c: a variant's folder (sweep_write_variant): its scene.cfg, the base scene with the
 * variant's values applied to the keys its targets name, and variant.tsv; also the sweep's values,
 * draws and small file helpers. Contract: a variant's files are its content only (no path), and a
 * file is rewritten only when it differs, so an unchanged variant keeps its results. A sweep never
 * interprets scene keys: whether a value is valid is for `handsim check` and `handsim run` to say,
 * on the written scene. */
#define _XOPEN_SOURCE 700 /* realpath, open_memstream */
#include "sweep_internal.h"
#include "fsutil.h"
#include "paths.h"
#include "stats.h"
#include "scene.h"
#include "scene_include.h"
#include "sweep.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- small file helpers (sweep.h, sweep_util_write) --------------------------------------------- */

/* Written whole: into path.tmp, then renamed over path (a symbolic link at path is replaced, never
 * followed: the original data files behind the links are never written). */
int sweep_util_write(const char *path, const char *text, size_t len)
{
    char tmp[PATH_MAX + 8];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (!f) return -1;
    int ok = fwrite(text, 1, len, f) == len;
    ok = (fclose(f) == 0) && ok;
    if (!ok || rename(tmp, path) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

/* ---- values --------------------------------------------------------------------------------- */

const struct sweep_value *sweep_value_of(const struct sweep *sw, int variant, int param)
{
    return &sw->value[(size_t)variant * (size_t)sw->nparams + (size_t)param];
}

void sweep_value_text(const struct sweep_value *v, char *out, size_t n)
{
    if (v->type == SWEEP_STR) snprintf(out, n, "%s", v->str);
    else if (v->type == SWEEP_BOOL) snprintf(out, n, "%s", v->num != 0 ? "true" : "false");
    else snprintf(out, n, "%.10g", v->num);
}

int sweep_variant_has_data(const struct sweep *sw)
{
    for (int p = 0; p < sw->nparams; p++)
        for (int t = 0; t < sw->param[p].ntargets; t++)
            if (sw->param[p].target[t].is_data) return 1;
    return 0;
}

/* One draw of parameter p (random mode) from GSL's generator (stats.h): uniform, or normal truncated to
 * [lo, hi] by redrawing. */
void sweep_draw(const struct sweep_param *p, struct stats_rng *s, struct sweep_value *out)
{
    memset(out, 0, sizeof *out);
    out->type = SWEEP_NUM;
    switch (p->source) {
    case SWEEP_VALUES:
    case SWEEP_RANGE:
        if (p->nvalues > 0) {
            int i = (int)(stats_rng_uniform(s) * p->nvalues);
            *out = p->values[i < p->nvalues ? i : p->nvalues - 1];
        } else out->num = p->lo + (p->hi - p->lo) * stats_rng_uniform(s); /* a range without steps */
        break;
    case SWEEP_UNIFORM: out->num = p->lo + (p->hi - p->lo) * stats_rng_uniform(s); break;
    case SWEEP_NORMAL: {
        /* truncated to [lo, hi] by rejection; after 1000 misses (a truncation far in a tail) clamped */
        double x = p->mean;
        int k;
        for (k = 0; k < 1000; k++) {
            x = p->mean + p->sd * stats_rng_gaussian(s);
            if (x >= p->lo && x <= p->hi) break;
        }
        if (k == 1000) x = x < p->lo ? p->lo : p->hi;
        out->num = x;
        break;
    }
    case SWEEP_REGISTRY: break; /* drawn by the design (sweep_registry.c) */
    }
}

/* ---- applying a value to a scene tree ------------------------------------------------------- */

/* The number a target writes: value x gain, set over / scaling / added to the base value. */
double sweep_target_number(const struct sweep_target *t, double value, double base)
{
    double x = value * t->gain;
    return t->op == SWEEP_SCALE ? base * x : t->op == SWEEP_ADD || t->op == SWEEP_REST ? base + x : x;
}

static int is_scalar(const struct scene_node *m)
{
    int t = scene_node_type(m);
    return t == SCENE_INT || t == SCENE_INT64 || t == SCENE_FLOAT || t == SCENE_BOOL || t == SCENE_STRING;
}

struct apply_ctx {
    const struct sweep *sw;
    const struct sweep_target *t;
    const struct sweep_value *v;
    struct hs_error *err;
};

static int apply_fail(const struct apply_ctx *a, const char *what, const char *msg)
{
    return hs_fail(a->err, HS_EINPUT, SWEEP_TFILE(a->sw, a->t), a->t->line, a->t->key, "%s%s%s (base scene %s)", what,
                   what[0] ? ": " : "", msg, a->sw->base);
}

/* Set member name of group g (created when absent) to the target's value. */
static int apply_member(const struct apply_ctx *a, struct scene_node *g, const char *name)
{
    struct scene_node *m = scene_node_member(g, name);
    const struct sweep_value *v = a->v;
    if (m && !is_scalar(m)) return apply_fail(a, name, "is a group or list, not a value (name one of its members)");
    int numeric = v->type == SWEEP_NUM || v->type == SWEEP_INT;
    double base = 0;
    if (a->t->op != SWEEP_SET) {
        if (!m) return apply_fail(a, name, "is not in the base scene, so there is nothing to scale or add to");
        if (sweep_get_num(m, &base)) return apply_fail(a, name, "op scale and add need a number in the base scene");
    }
    enum scene_type type;
    double x = 0;
    if (numeric) {
        x = sweep_target_number(a->t, v->num, base);
        if (!isfinite(x)) return apply_fail(a, name, "the value is not finite");
        enum scene_type old = m ? scene_node_type(m) : SCENE_NONE;
        int integral = x == floor(x) && fabs(x) < 2e9;
        if (old == SCENE_INT || old == SCENE_INT64) type = integral ? SCENE_INT : SCENE_FLOAT;
        else if (old == SCENE_FLOAT) type = SCENE_FLOAT;
        else
            type = v->type == SWEEP_INT && a->t->op == SWEEP_SET && a->t->gain == 1 && integral ? SCENE_INT
                                                                                                : SCENE_FLOAT;
    } else type = v->type == SWEEP_STR ? SCENE_STRING : SCENE_BOOL;
    if (m && scene_node_type(m) != type) {
        scene_node_remove(g, name);
        m = NULL;
    }
    if (!m && !(m = scene_node_add(g, name, type))) return apply_fail(a, name, "cannot be created here");
    int ok;
    if (type == SCENE_INT) ok = scene_node_set_int(m, (int)x);
    else if (type == SCENE_FLOAT) ok = scene_node_set_float(m, x);
    else if (type == SCENE_STRING) ok = scene_node_set_string(m, v->str);
    else ok = scene_node_set_bool(m, v->num != 0);
    return ok == 0 ? HS_OK : apply_fail(a, name, "cannot be set");
}

/* Set element i of an array or list of numbers. */
static int apply_elem(const struct apply_ctx *a, struct scene_node *g, int i, const char *tok)
{
    struct scene_node *e = scene_node_elem(g, i);
    double base;
    if (!e || sweep_get_num(e, &base)) return apply_fail(a, tok, "only numbers can be set inside an array");
    if (a->v->type != SWEEP_NUM && a->v->type != SWEEP_INT) return apply_fail(a, tok, "expected a number");
    double x = sweep_target_number(a->t, a->v->num, base);
    if (scene_node_type(e) == SCENE_FLOAT)
        return scene_node_set_float(e, x) == 0 ? HS_OK : apply_fail(a, tok, "cannot be set");
    if (x != floor(x)) return apply_fail(a, tok, "the array holds whole numbers");
    return scene_node_set_int(e, (int)x) == 0 ? HS_OK : apply_fail(a, tok, "cannot be set");
}

/* Walk tokens tok[i..n-1] from setting g. Tokens: member names, "[N]" or "*". */
static int apply_path(const struct apply_ctx *a, struct scene_node *g, char **tok, int i, int n)
{
    const char *k = tok[i];
    int last = i == n - 1;
    if (strcmp(k, "*") == 0 || k[0] == '[') {
        if (!(scene_node_type(g) == SCENE_LIST) && !(scene_node_type(g) == SCENE_ARRAY))
            return apply_fail(a, k, "is an element of a list, but this setting is not a list");
        int len = scene_node_length(g);
        int from = 0, to = len;
        if (k[0] == '[') {
            char *end;
            long idx = strtol(k + 1, &end, 10);
            if (end == k + 1 || strcmp(end, "]") != 0 || idx < 0)
                return apply_fail(a, k, "expected [N], N = 0, 1, ...");
            if (idx >= len) {
                char msg[64];
                snprintf(msg, sizeof msg, "the list has %d element%s (first [0])", len, len == 1 ? "" : "s");
                return apply_fail(a, k, msg);
            }
            from = (int)idx, to = from + 1;
        } else if (len == 0) return apply_fail(a, k, "the list is empty");
        for (int e = from; e < to; e++) {
            int rc;
            if (last) rc = apply_elem(a, g, e, k);
            else rc = apply_path(a, scene_node_elem(g, e), tok, i + 1, n);
            if (rc) return rc;
        }
        return HS_OK;
    }
    if (!(scene_node_type(g) == SCENE_GROUP)) return apply_fail(a, k, "its parent is not a group { ... }");
    if (last) return apply_member(a, g, k);
    struct scene_node *m = scene_node_member(g, k);
    if (!m) return apply_fail(a, k, "no such group in the base scene");
    if (!(scene_node_type(m) == SCENE_GROUP) && !(scene_node_type(m) == SCENE_LIST) &&
        !(scene_node_type(m) == SCENE_ARRAY))
        return apply_fail(a, k, "is a value, not a group or list");
    return apply_path(a, m, tok, i + 1, n);
}

/* Split "cases.[2].object.x_cm" (also "cases[2]...") into tokens inside buf. */
static int split_path(const char *key, char *buf, size_t n, char **tok, int max)
{
    size_t o = 0;
    int nt = 0;
    const char *s = key;
    while (*s) {
        if (nt == max || o + 2 >= n) return -1;
        tok[nt++] = buf + o;
        if (*s == '[') {
            while (*s && *s != ']' && o + 2 < n) buf[o++] = *s++;
            if (*s != ']') return -1;
            buf[o++] = *s++;
        } else {
            while (*s && *s != '.' && *s != '[' && o + 1 < n) buf[o++] = *s++;
        }
        buf[o++] = '\0';
        if (*s == '.') {
            s++;
            if (!*s) return -1;
        } else if (*s && *s != '[') return -1;
    }
    for (int i = 0; i < nt; i++)
        if (!tok[i][0]) return -1;
    return nt;
}

static int apply_scene_target(const struct sweep *sw, struct scene_tree *cfg, const struct sweep_target *t,
                              const struct sweep_value *v, struct hs_error *err)
{
    char buf[512], *tok[32];
    int n = split_path(t->key, buf, sizeof buf, tok, 32);
    if (n < 1)
        return hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, t), t->line, t->key,
                       "expected a path group.member, [N] or * for list elements");
    struct apply_ctx a = {sw, t, v, err};
    return apply_path(&a, scene_tree_root(cfg), tok, 0, n);
}

/* ---- the base scene ------------------------------------------------------------------------- */

static int load_base(const struct sweep *sw, struct scene_tree **cfg, struct hs_error *err)
{
    *cfg = scene_tree_new(SCENE_TREE_SCENE, NULL);
    if (!*cfg) return hs_fail(err, HS_EINTERNAL, sw->base, 0, "", "out of memory");
    /* the base's @includes resolve as a run's do (scene_include.h): a base copied out of the project still
     * finds "hand/default.cfg" in the data folder */
    char data[PATH_MAX];
    hs_data_dir(data, sizeof data);
    struct scene_text t;
    int rc = scene_expand(sw->base, NULL, 0, data, &t, err);
    if (rc) {
        scene_tree_free(*cfg);
        *cfg = NULL;
        return rc;
    }
    if (scene_tree_read(*cfg, sw->base, t.text)) {
        const char *f;
        int l;
        scene_text_where(&t, scene_tree_error_line(*cfg), &f, &l);
        rc = hs_fail(err, HS_EINPUT, f, l, "", "base scene: %s", scene_tree_error_text(*cfg));
        scene_tree_free(*cfg);
        *cfg = NULL;
    }
    scene_text_free(&t);
    return rc;
}

/* The base scene with variant v's scene targets applied (*cfg: the caller frees it). */
int sweep_variant_scene(const struct sweep *sw, int v, struct scene_tree **cfg, struct hs_error *err)
{
    int rc = load_base(sw, cfg, err);
    for (int p = 0; p < sw->nparams && !rc; p++)
        for (int t = 0; t < sw->param[p].ntargets && !rc && !sweep_value_of(sw, v, p)->nominal; t++)
            if (!sw->param[p].target[t].is_data)
                rc = apply_scene_target(sw, *cfg, &sw->param[p].target[t], sweep_value_of(sw, v, p), err);
    if (rc) {
        scene_tree_free(*cfg);
        *cfg = NULL;
    }
    return rc;
}

/* ---- a variant's folder --------------------------------------------------------------------- */

/* Replace path's content by text when it differs; *changed |= 1 then. Recorded in the sweep's stamp. */
static int update_file(const struct sweep *sw, const char *path, const char *text, size_t len, int *changed)
{
    size_t old_len = 0;
    char *old = fs_read_whole_file(path, &old_len);
    int same = old && old_len == len && memcmp(old, text, len) == 0;
    free(old);
    if (same) return 0;
    *changed = 1;
    return own_write(sw->own, path, text, len);
}

int sweep_write_variant(const struct sweep *sw, int v, const char *dir, const char *data_dir, int *changed,
                        struct hs_error *err)
{
    *changed = 0;
    if (own_note(sw->own, "dir", dir) || fs_mkdir_p(dir, 0, NULL, 0))
        return hs_fail(err, HS_EINTERNAL, dir, 0, "", "cannot create the folder: %s", strerror(errno));
    struct scene_tree *cfg = NULL;
    int rc = sweep_variant_scene(sw, v, &cfg, err);
    if (!rc) rc = sweep_nominal_apply(sw, v, cfg, err); /* from_nominal: the draws' start, once the nominal is done */
    if (rc) {
        scene_tree_free(cfg);
        return rc;
    }
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f) {
        scene_tree_free(cfg);
        return hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
    }
    /* no path here (see sweep.h): the base scene by its file name only */
    const char *bn = strrchr(sw->base, '/');
    fprintf(f, "# handsim sweep %s, variant %d of %d: the base scene %s with", sw->name, v, sw->nvariants,
            bn ? bn + 1 : sw->base);
    for (int p = 0; p < sw->nparams; p++) {
        char val[96];
        sweep_value_text(sweep_value_of(sw, v, p), val, sizeof val);
        fprintf(f, "%s %s = %s", p ? "," : "", sw->param[p].name, val);
    }
    fprintf(f, "\n# data tables: checksum %016llx\n", sw->data_hash);
    scene_tree_write(cfg, f);
    fclose(f);
    scene_tree_free(cfg);
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/scene.cfg", dir);
    int w = update_file(sw, path, text, len, changed);
    free(text);
    if (w) return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write: %s", strerror(errno));
    /* variant.tsv: also what a data-only change is seen by */
    text = NULL;
    f = open_memstream(&text, &len);
    if (!f) return hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
    fprintf(f, "parameter\tvalue\n");
    for (int p = 0; p < sw->nparams; p++) {
        char val[96];
        sweep_value_text(sweep_value_of(sw, v, p), val, sizeof val);
        fprintf(f, "%s\t%s\n", sw->param[p].name, val);
    }
    fclose(f);
    snprintf(path, sizeof path, "%s/variant.tsv", dir);
    w = update_file(sw, path, text, len, changed);
    free(text);
    if (w) return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write: %s", strerror(errno));
    if (!sweep_variant_has_data(sw)) return HS_OK;
    snprintf(path, sizeof path, "%s/data", dir);
    struct stat st;
    if (!*changed && stat(path, &st) == 0) return HS_OK;
    char orig[PATH_MAX];
    if (!realpath(data_dir, orig))
        return hs_fail(err, HS_EINPUT, data_dir, 0, "", "the data folder: %s", strerror(errno));
    /* "any" until it is whole (a kill half-way leaves the sweep's own partial folder), then its records */
    if (own_note(sw->own, "any", path))
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot record it in the sweep's stamp: %s", strerror(errno));
    if (fs_remove_tree(path, NULL, 0))
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot remove the old data folder");
    int applied = 0;
    for (int p = 0; p < sw->nparams; p++)
        for (int t = 0; t < sw->param[p].ntargets && !sweep_value_of(sw, v, p)->nominal; t++)
            if (sw->param[p].target[t].is_data) {
                if ((rc = sweep_data_apply(sw, path, orig, &sw->param[p].target[t], sweep_value_of(sw, v, p), err)))
                    return rc;
                applied = 1;
            }
    /* every data value at its nominal (a registry sweep's variant 0): the originals, through links */
    if (!applied && sweep_data_links(path, orig))
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot make the variant's data folder: %s", strerror(errno));
    if (own_note_tree(sw->own, path))
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot record it in the sweep's stamp: %s", strerror(errno));
    return HS_OK;
}
