/* scene_hand.c: the hand group (sizes, passive levels and rows, strength, muscle set, activation caps,
 * surgeries) and the object group of a scene or of a case, and where a surgery's or an object's error is
 * written (scene_locate_surgery, scene_locate_object). Part of the scene reader (scene_internal.h). */
#include "scene.h"
#include "scene_internal.h"
#include <libconfig.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

const char *const scene_case_hand_keys[] = {"hand_length_cm", "hand_breadth_cm",  "passive",  "passive_dof",
                                            "passive_rows",   "firing_period_ms", "strength", "activation_max",
                                            "surgeries",      "muscle_set",       NULL};
static const char *const object_keys[] = {"kind", "diameter_cm", "length_cm", "mass_kg",     "x_cm", "y_cm",
                                          "z_cm", "normal",      "pads",      "lateral_pad", NULL};
static const char *const surgery_keys[] = {"kind", "dof", "angle_deg", "muscle", "arms_cm", NULL};

/* ---- hand ---------------------------------------------------------------------------------- */

static int read_surgeries(const struct scene *s, const config_setting_t *g, struct model_spec *h, struct hs_error *err)
{
    const config_setting_t *L = config_setting_get_member(g, "surgeries");
    if (!L) return HS_OK;
    if (!config_setting_is_list(L))
        FAIL(err, s, g, L, "surgeries", "expected a list of groups ( { kind = \"...\"; }, ... )");
    int n = config_setting_length(L);
    if (n > MAX_SURGERIES) FAIL(err, s, g, L, "surgeries", "%d surgeries, at most %d", n, MAX_SURGERIES);
    h->nsurgeries = 0;
    static const char *const kinds[] = {"zancolli_lasso", "intrinsicplasty", "fusion", "transfer", NULL};
    for (int i = 0; i < n; i++) {
        const config_setting_t *e = config_setting_get_elem(L, (unsigned)i);
        if (!config_setting_is_group(e))
            FAIL(err, s, g, L, "surgeries", "entry %d is not a group { kind = ...; }", i + 1);
        int rc;
        if ((rc = scene_check_keys(s, e, "a surgery", surgery_keys, err))) return rc;
        char kind[32], name[32];
        if ((rc = scene_str(s, e, "kind", NULL, kinds, kind, sizeof kind, err))) return rc;
        struct surgery *sg = &h->surgery[h->nsurgeries++];
        memset(sg, 0, sizeof *sg);
        if (strcmp(kind, "zancolli_lasso") == 0) sg->kind = SURGERY_ZANCOLLI_LASSO;
        else if (strcmp(kind, "intrinsicplasty") == 0) sg->kind = SURGERY_INTRINSICPLASTY;
        else if (strcmp(kind, "fusion") == 0) {
            double a;
            sg->kind = SURGERY_FUSION;
            if ((rc = scene_str_name(s, e, "dof", NULL, hs_dof_name, DOF_COUNT, name, sizeof name, err))) return rc;
            if ((rc = scene_num(s, e, "angle_deg", 0, -90, 120, 1, &a, err))) return rc;
            sg->dof = hs_dof_from_name(name);
            sg->angle_rad = a * HS_DEG;
        } else {
            sg->kind = SURGERY_TRANSFER;
            if ((rc = scene_str_name(s, e, "muscle", NULL, hs_muscle_abbr, MUS_COUNT, name, sizeof name, err)))
                return rc;
            sg->muscle = hs_muscle_from_abbr(name);
            const config_setting_t *arms = config_setting_get_member(e, "arms_cm");
            if (!arms || !config_setting_is_group(arms))
                FAIL(err, s, e, arms, "arms_cm", "a transfer needs arms_cm = { DOF = moment arm in cm; ... }");
            int na = config_setting_length(arms);
            for (int k = 0; k < na; k++) {
                const config_setting_t *a = config_setting_get_elem(arms, (unsigned)k);
                int d = hs_dof_from_name(config_setting_name(a));
                if (d < 0) FAIL(err, s, arms, a, config_setting_name(a), "unknown degree of freedom (e.g. PIP_flex)");
                double v;
                if ((rc = scene_num(s, arms, config_setting_name(a), 0, -5, 5, 1, &v, err))) return rc;
                sg->set[d] = 1;
                sg->arm_m[d] = 0.01 * v;
            }
        }
    }
    return HS_OK;
}

/* hand.passive_dof = { MCP_flex = "high"; ... }: a level per DoF, over hand.passive. */
static int read_passive_dof(const struct scene *s, const config_setting_t *g, struct model_spec *h,
                            struct hs_error *err)
{
    const config_setting_t *pd = config_setting_get_member(g, "passive_dof");
    if (!pd) return HS_OK;
    if (!config_setting_is_group(pd)) FAIL(err, s, g, pd, "passive_dof", "expected a group { DOF = \"level\"; ... }");
    int n = config_setting_length(pd), rc;
    for (int k = 0; k < n; k++) {
        const config_setting_t *e = config_setting_get_elem(pd, (unsigned)k);
        const char *name = config_setting_name(e);
        int d = hs_dof_from_name(name);
        if (d < 0) FAIL(err, s, pd, e, name, "unknown degree of freedom (e.g. MCP_flex)");
        char lev[32];
        if ((rc = scene_str_name(s, pd, name, NULL, hs_passive_level_name, PASSIVE_LEVEL_COUNT, lev, sizeof lev, err)))
            return rc;
        h->passive_dof_set[d] = 1;
        h->passive_dof_level[d] = (enum hs_passive_level)hs_passive_level_from_name(lev);
    }
    return HS_OK;
}

/* hand.activation_max = { FDS = 0.4; EDC = 0.0; }: the activation each named muscle can reach. */
static int read_activation_max(const struct scene *s, const config_setting_t *g, struct model_spec *h,
                               struct hs_error *err)
{
    const config_setting_t *am = config_setting_get_member(g, "activation_max");
    if (!am) return HS_OK;
    if (!config_setting_is_group(am)) FAIL(err, s, g, am, "activation_max", "expected a group { MUSCLE = 0.4; ... }");
    int n = config_setting_length(am), rc;
    for (int k = 0; k < n; k++) {
        const config_setting_t *e = config_setting_get_elem(am, (unsigned)k);
        const char *name = config_setting_name(e);
        int u = hs_muscle_from_abbr(name);
        if (u < 0) FAIL(err, s, am, e, name, "unknown muscle (e.g. FDS)");
        if ((rc = scene_num(s, am, name, 1, 0, 1, 1, &h->act_cap[u], err))) return rc;
        h->act_cap_set[u] = 1;
    }
    return HS_OK;
}

/* hand.passive_rows = "file.tsv": relative to the folder of the file that sets it (a profile may keep
 * its rows beside it), or absolute. Read by model_load, which names the rows file in its errors. */
static int read_passive_rows(const struct scene *s, const config_setting_t *g, struct model_spec *h,
                             struct hs_error *err)
{
    const config_setting_t *m = config_setting_get_member(g, "passive_rows");
    if (!m) return HS_OK;
    char v[512];
    int rc = scene_str(s, g, "passive_rows", NULL, NULL, v, sizeof v, err);
    if (rc) return rc;
    if (!v[0]) FAIL(err, s, g, m, "passive_rows", "empty file name");
    /* the file that sets it, as the include search found it (scene_include.h): a path that opens */
    const char *where = scene_file_of(s, m);
    const char *sl = strrchr(where, '/');
    int n = v[0] == '/' || !sl
                ? snprintf(h->passive_rows, sizeof h->passive_rows, "%s", v)
                : snprintf(h->passive_rows, sizeof h->passive_rows, "%.*s/%s", (int)(sl - where), where, v);
    if (n < 0 || (size_t)n >= sizeof h->passive_rows) FAIL(err, s, g, m, "passive_rows", "path too long");
    FILE *t = fopen(h->passive_rows, "r");
    if (!t) FAIL(err, s, g, m, "passive_rows", "cannot read %s", h->passive_rows);
    fclose(t);
    return HS_OK;
}

/* Read hand keys of group g over h (values absent from g keep h's). */
int scene_read_hand(const struct scene *s, const config_setting_t *g, struct model_spec *h, struct hs_error *err)
{
    int rc;
    double v;
    char lev[32];
    if ((rc = scene_num(s, g, "hand_length_cm", 100 * h->hand_length_m, 10, 30, 0, &v, err))) return rc;
    h->hand_length_m = 0.01 * v;
    if ((rc = scene_num(s, g, "hand_breadth_cm", 100 * h->hand_breadth_m, 5, 15, 0, &v, err))) return rc;
    h->hand_breadth_m = 0.01 * v;
    if ((rc = scene_str_name(s, g, "passive", hs_passive_level_name[h->passive_level], hs_passive_level_name,
                             PASSIVE_LEVEL_COUNT, lev, sizeof lev, err)))
        return rc;
    h->passive_level = (enum hs_passive_level)hs_passive_level_from_name(lev);
    if ((rc = read_passive_dof(s, g, h, err))) return rc;
    if ((rc = read_passive_rows(s, g, h, err))) return rc;
    if ((rc = scene_num(s, g, "firing_period_ms", h->firing_period_s > 0 ? 1000 * h->firing_period_s : 80, 20, 200, 0,
                        &v, err)))
        return rc;
    h->firing_period_s = 0.001 * v;
    if ((rc = scene_num(s, g, "strength", h->strength_scale, 0.01, 10, 0, &h->strength_scale, err))) return rc;
    /* the muscle parameters: Table 2, or a named alternative set (muscles/muscle_sets/) */
    char set[64];
    if ((rc = scene_str_name(s, g, "muscle_set", hs_muscle_set_name[h->muscle_set], hs_muscle_set_name,
                             MUSCLE_SET_COUNT, set, sizeof set, err)))
        return rc;
    for (int k = 0; k < MUSCLE_SET_COUNT; k++)
        if (strcmp(set, hs_muscle_set_name[k]) == 0) h->muscle_set = (enum muscle_set)k;
    if ((rc = read_activation_max(s, g, h, err))) return rc;
    return read_surgeries(s, g, h, err);
}

/* ---- object -------------------------------------------------------------------------------- */

int scene_read_object(const struct scene *s, const config_setting_t *g, struct environment *e, struct hs_error *err)
{
    int rc;
    static const char *const kinds[] = {"none", "fixed_cylinder", "free_cylinder", "plane", NULL};
    static const char *const knames[] = {"none", "fixed_cylinder", "free_cylinder", "plane"};
    char kind[32];
    if ((rc = scene_check_keys(s, g, "object", object_keys, err))) return rc;
    if ((rc = scene_str(s, g, "kind", knames[e->kind], kinds, kind, sizeof kind, err))) return rc;
    for (int k = 0; k < 4; k++)
        if (strcmp(kind, knames[k]) == 0) e->kind = (enum env_kind)k;
    double v;
    if ((rc = scene_num(s, g, "diameter_cm", 200 * e->radius_m, 0.1, 30, 0, &v, err))) return rc;
    e->radius_m = 0.005 * v;
    if ((rc = scene_num(s, g, "length_cm", 100 * e->length_m, 0.1, 100, 0, &v, err))) return rc;
    e->length_m = 0.01 * v;
    if ((rc = scene_num(s, g, "mass_kg", e->mass_kg, 0.001, 50, 0, &e->mass_kg, err))) return rc;
    static const char *const pos[3] = {"x_cm", "y_cm", "z_cm"};
    for (int i = 0; i < 3; i++) {
        double *c = e->kind == ENV_PLANE ? &e->plane_point_m[i] : &e->centre_m[i];
        if ((rc = scene_num(s, g, pos[i], 100 * *c, -100, 100, 0, &v, err))) return rc;
        *c = 0.01 * v;
    }
    double nrm[3];
    int cnt;
    if ((rc = scene_num_list(s, g, "normal", nrm, 3, &cnt, err))) return rc;
    if (cnt) {
        double len = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        if (cnt != 3 || len < 1e-9)
            FAIL(err, s, g, config_setting_get_member(g, "normal"), "normal", "expected three numbers, not all zero");
        for (int i = 0; i < 3; i++) e->plane_normal[i] = nrm[i] / len;
    }
    char pads[PAD_COUNT + 2][32];
    if ((rc = scene_str_list(s, g, "pads", hs_pad_from_name, pads, PAD_COUNT, &cnt, err))) return rc;
    if (config_setting_get_member(g, "pads")) {
        memset(e->pad_enabled, 0, sizeof e->pad_enabled);
        for (int i = 0; i < cnt; i++) e->pad_enabled[hs_pad_from_name(pads[i])] = 1;
    }
    if ((rc = scene_bool(s, g, "lateral_pad", e->lateral_pad, &e->lateral_pad, err))) return rc;
    return HS_OK;
}

int scene_check_object(const struct scene *s, const config_setting_t *g, const struct environment *e,
                       struct hs_error *err)
{
    if ((e->kind == ENV_FIXED_CYLINDER || e->kind == ENV_FREE_CYLINDER) && (!(e->radius_m > 0) || !(e->length_m > 0)))
        FAIL(err, s, g, NULL, "diameter_cm", "a cylinder needs diameter_cm and length_cm");
    if (e->kind == ENV_FREE_CYLINDER && !(e->mass_kg > 0))
        FAIL(err, s, g, NULL, "mass_kg", "a free cylinder needs a mass");
    if (e->kind == ENV_PLANE && fabs(e->plane_normal[0]) + fabs(e->plane_normal[1]) + fabs(e->plane_normal[2]) == 0)
        FAIL(err, s, g, NULL, "normal", "a plane needs a normal");
    return HS_OK;
}

int scene_case_hand(const struct scene *s, int c, struct model_spec *out, struct hs_error *err)
{
    *out = s->hand;
    return scene_read_hand(s, (const config_setting_t *)s->case_setting[c], out, err);
}

int scene_case_object(const struct scene *s, int c, struct environment *out, struct hs_error *err)
{
    *out = s->object;
    const config_setting_t *g = config_setting_get_member((const config_setting_t *)s->case_setting[c], "object");
    if (!g) return HS_OK;
    int rc = scene_read_object(s, g, out, err);
    return rc ? rc : scene_check_object(s, g, out, err);
}

void scene_locate_surgery(const struct scene *s, int c, int k, struct hs_error *err)
{
    const config_setting_t *L = NULL;
    if (c >= 0 && c < s->ncases)
        L = config_setting_get_member((const config_setting_t *)s->case_setting[c], "surgeries");
    if (!L) {
        const config_setting_t *hg = config_setting_get_member(scene_root_or(s, NULL), "hand");
        L = hg ? config_setting_get_member(hg, "surgeries") : NULL;
    }
    const config_setting_t *e = L ? config_setting_get_elem(L, (unsigned)k) : NULL;
    if (!e || !err) return;
    const config_setting_t *m = err->key[0] ? config_setting_get_member(e, err->key) : NULL;
    const config_setting_t *w = m ? m : e;
    char key[128];
    snprintf(key, sizeof key, "surgeries[%d]%s%.100s", k % 100, err->key[0] ? "." : "", err->key);
    const char *file = scene_file_of(s, w);
    size_t fl = strlen(file);
    /* err->file holds 511 characters: a longer path keeps its end, which names the file */
    snprintf(err->file, sizeof err->file, "%s", fl >= sizeof err->file ? file + fl - (sizeof err->file - 1) : file);
    err->line = scene_line(w);
    snprintf(err->key, sizeof err->key, "%s", key);
}

void scene_locate_object(const struct scene *s, int c, const char *key, struct hs_error *err)
{
    if (!err) return;
    const config_setting_t *groups[2] = {NULL, config_setting_get_member(scene_root_or(s, NULL), "object")};
    if (c >= 0 && c < s->ncases)
        groups[0] = config_setting_get_member((const config_setting_t *)s->case_setting[c], "object");
    const config_setting_t *g = NULL, *m = NULL;
    for (int i = 0; i < 2 && !m; i++)
        if (groups[i]) {
            if (!g) g = groups[i]; /* the nearest group, for a key left at its default */
            if ((m = config_setting_get_member(groups[i], key))) g = groups[i];
        }
    const config_setting_t *w = m ? m : g;
    char kn[160];
    scene_key_name(g, key, kn, sizeof kn);
    const char *file = scene_file_of(s, w);
    size_t fl = strlen(file);
    /* err->file holds 511 characters: a longer path keeps its end, which names the file */
    snprintf(err->file, sizeof err->file, "%s", fl >= sizeof err->file ? file + fl - (sizeof err->file - 1) : file);
    err->line = scene_line(w);
    snprintf(err->key, sizeof err->key, "%.120s", kn);
}
