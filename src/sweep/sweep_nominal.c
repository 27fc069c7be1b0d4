/* sweep_nominal.c: a registry sweep's draws continued from its nominal (sweep key from_nominal; scenes/sweeps/README.md,
 * docs/uncertainty.md "Speed"):
 *
 *     from_nominal = { case = "optimized"; key = "optimize_start"; quantities = ["FPL", "FPB", ...]; };
 *
 * Variant 0 (the shipped scene, nothing drawn) runs first. Once it is done, the figures its results.tsv gives for
 * that case under those names become the group `key = { FPL = 11.06; ... };` of every draw's scene.cfg, in place
 * of the base scene's own (sweep_write_variant). Why: a search whose answer on a drawn hand lies near the nominal's (the pinch experiments'
 * optimized case: a minute of dynamic holds from many starts) is continued from the nominal's optimum, which is
 * where a drawn hand's optimum starts being looked for. The values are part of each draw's scene, and so of its
 * identity: a draw run from another nominal (or before its nominal was done) is stale and runs again. When the
 * nominal does not report the case's figures (the case lost, or no pattern found), nothing is appended and each
 * draw runs as its scene says (the experiment's full search), which the sweep says on stderr. */
#include "sweep_internal.h"
#include "table.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int bad(struct hs_error *err, const struct sweep *sw, const struct scene_node *n, const char *key,
               const char *msg)
{
    return hs_fail(err, HS_EINPUT, sw->path, n ? scene_node_line(n) : 0, key, "%s", msg);
}

/* A name that goes into a scene file as a key: letters, digits, '_' (not first a digit). */
static int plain_name(const char *s, size_t cap)
{
    size_t n = strlen(s);
    if (n == 0 || n >= cap || (s[0] >= '0' && s[0] <= '9')) return 0;
    return strspn(s, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") == n;
}

static int read_string(const struct sweep *sw, const struct scene_node *g, const char *key, char *out, size_t cap,
                       struct hs_error *err)
{
    const struct scene_node *m = scene_node_member(g, key);
    char what[64];
    snprintf(what, sizeof what, "from_nominal.%s", key);
    if (!m || scene_node_type(m) != SCENE_STRING || !plain_name(scene_node_string(m), cap))
        return bad(err, sw, m ? m : g, what, "expected a name (letters, digits, _), e.g. \"optimized\"");
    snprintf(out, cap, "%s", scene_node_string(m));
    return HS_OK;
}

/* draws_set = { optimize = false; ... }: up to 8 plain settings (a number, true/false or a string) for the root of
 * every draw's scene, the nominal's left as it is (the pinch sweeps: the optimized case's search, a minute of
 * CPU, runs in the nominal only). */
static int read_draws_set(struct sweep *sw, const struct scene_node *root, struct hs_error *err)
{
    const struct scene_node *g = scene_node_member(root, "draws_set");
    if (!g) return HS_OK;
    if (scene_node_type(g) != SCENE_GROUP || scene_node_length(g) > 8)
        return bad(err, sw, g, "draws_set", "expected a group of at most 8 settings { optimize = false; }");
    if (!sw->design) return bad(err, sw, g, "draws_set", "is for a registry sweep (mode = \"registry\")");
    for (int i = 0; i < scene_node_length(g); i++) {
        const struct scene_node *m = scene_node_elem(g, i);
        struct sweep_value *v = &sw->draws_set_val[i];
        const int t = scene_node_type(m);
        if (!plain_name(scene_node_name(m), sizeof sw->draws_set_name[i]))
            return bad(err, sw, m, scene_node_name(m), "draws_set: a scene key's name (letters, digits, _)");
        snprintf(sw->draws_set_name[i], sizeof sw->draws_set_name[i], "%s", scene_node_name(m));
        if (t == SCENE_BOOL) v->type = SWEEP_BOOL, v->num = scene_node_bool(m);
        else if (t == SCENE_STRING && strlen(scene_node_string(m)) < sizeof v->str)
            v->type = SWEEP_STR, snprintf(v->str, sizeof v->str, "%s", scene_node_string(m));
        else if (sweep_get_num(m, &v->num) == 0) v->type = t == SCENE_FLOAT ? SWEEP_NUM : SWEEP_INT;
        else return bad(err, sw, m, scene_node_name(m), "draws_set: expected a number, true/false or a short string");
    }
    sw->ndraws_set = scene_node_length(g);
    return HS_OK;
}

int sweep_nominal_read(struct sweep *sw, const struct scene_node *root, struct hs_error *err)
{
    int r = read_draws_set(sw, root, err);
    const struct scene_node *g = scene_node_member(root, "from_nominal");
    if (r || !g) return r;
    if (scene_node_type(g) != SCENE_GROUP)
        return bad(err, sw, g, "from_nominal",
                   "expected a group { case = \"optimized\"; key = \"optimize_start\"; quantities = [\"FPL\"]; }");
    if (!sw->design) return bad(err, sw, g, "from_nominal", "is for a registry sweep (mode = \"registry\")");
    for (int i = 0; i < scene_node_length(g); i++) {
        const char *name = scene_node_name(scene_node_elem(g, i));
        if (strcmp(name, "case") && strcmp(name, "key") && strcmp(name, "quantities"))
            return bad(err, sw, scene_node_elem(g, i), name,
                       "unknown key in from_nominal (expected one of: case, key, quantities)");
    }
    r = read_string(sw, g, "case", sw->nominal_case, sizeof sw->nominal_case, err);
    if (!r) r = read_string(sw, g, "key", sw->nominal_key, sizeof sw->nominal_key, err);
    if (r) return r;
    const struct scene_node *q = scene_node_member(g, "quantities");
    const int n = q ? scene_node_length(q) : 0;
    if (!q || (scene_node_type(q) != SCENE_ARRAY && scene_node_type(q) != SCENE_LIST) || n < 1 || n > SWEEP_MAX_COLLECT)
        return bad(err, sw, q ? q : g, "from_nominal.quantities", "expected a list of 1 to 32 quantity names");
    for (int i = 0; i < n; i++) {
        const struct scene_node *e = scene_node_elem(q, i);
        if (scene_node_type(e) != SCENE_STRING || !plain_name(scene_node_string(e), 64))
            return bad(err, sw, q, "from_nominal.quantities", "each entry is a quantity's name (letters, digits, _)");
        snprintf(sw->nominal_qty[i], 64, "%s", scene_node_string(e));
    }
    sw->nnominal = n;
    return HS_OK;
}

/* The value of quantity qty of case cas in a results.tsv read by table_load (the first such row), or NAN. */
static double find_value(const struct table *t, int cc, int cq, int cv, const char *cas, const char *qty)
{
    for (int r = 0; r < t->nrows; r++) {
        if (strcmp(table_cell(t, r, cc), cas) || strcmp(table_cell(t, r, cq), qty)) continue;
        char *end;
        const char *cell = table_cell(t, r, cv);
        const double x = strtod(cell, &end);
        return end != cell && !*end && isfinite(x) ? x : NAN;
    }
    return NAN;
}

void sweep_nominal_take(struct sweep *sw, const char *results_path)
{
    sw->inherited = 0;
    struct table *t = NULL;
    struct hs_error terr = {0};
    int cc = -1, cq = -1, cv = -1;
    if (sw->nnominal && (table_load(results_path, &t, &terr) || (cc = table_col(t, "case", &terr)) < 0 ||
                         (cq = table_col(t, "quantity", &terr)) < 0 || (cv = table_col(t, "value", &terr)) < 0)) {
        table_free(t);
        t = NULL;
    }
    for (int i = 0; i < sw->nnominal; i++) {
        sw->nominal_val[i] = t ? find_value(t, cc, cq, cv, sw->nominal_case, sw->nominal_qty[i]) : NAN;
        sw->inherited |= !isnan(sw->nominal_val[i]);
    }
    table_free(t); /* no table: the nominal failed, and the draws run as their scenes say */
    if (sw->nnominal && !sw->inherited)
        fprintf(stderr, "handsim: %s: the nominal gives no %s figures of case %s: each draw runs its own search\n",
                sw->name, sw->nominal_key, sw->nominal_case);
}

static int apply_draws_set(const struct sweep *sw, struct scene_node *root)
{
    for (int i = 0; i < sw->ndraws_set; i++) {
        const struct sweep_value *v = &sw->draws_set_val[i];
        scene_node_remove(root, sw->draws_set_name[i]);
        const enum scene_type t = v->type == SWEEP_BOOL  ? SCENE_BOOL
                                  : v->type == SWEEP_STR ? SCENE_STRING
                                  : v->type == SWEEP_INT ? SCENE_INT
                                                         : SCENE_FLOAT;
        struct scene_node *n = scene_node_add(root, sw->draws_set_name[i], t);
        if (!n) return -1;
        const int r = t == SCENE_BOOL     ? scene_node_set_bool(n, (int)v->num)
                      : t == SCENE_STRING ? scene_node_set_string(n, v->str)
                      : t == SCENE_INT    ? scene_node_set_int(n, (int)v->num)
                                          : scene_node_set_float(n, v->num);
        if (r) return -1;
    }
    return 0;
}

int sweep_nominal_apply(const struct sweep *sw, int v, struct scene_tree *cfg, struct hs_error *err)
{
    if (v == 0) return HS_OK;
    struct scene_node *root = scene_tree_root(cfg);
    if (apply_draws_set(sw, root))
        return hs_fail(err, HS_EINTERNAL, "", 0, "draws_set", "out of memory for the draw's scene");
    if (!sw->inherited) return HS_OK;
    scene_node_remove(root, sw->nominal_key); /* the base scene's own start, if it has one */
    struct scene_node *g = scene_node_add(root, sw->nominal_key, SCENE_GROUP);
    for (int i = 0; i < sw->nnominal && g; i++) {
        if (isnan(sw->nominal_val[i])) continue; /* not reported by the nominal (a muscle it left at 0 is reported) */
        struct scene_node *n = scene_node_add(g, sw->nominal_qty[i], SCENE_FLOAT);
        if (!n || scene_node_set_float(n, sw->nominal_val[i])) g = NULL;
    }
    return g ? HS_OK : hs_fail(err, HS_EINTERNAL, "", 0, "from_nominal", "out of memory for the draw's scene");
}
