/* model_load.c: the muscle tables (the muscles/ folder), the passive level, pads, friction and contact
 * shapes into the model, and the surgeries as transformations of it. File units -> SI here:
 *   b [1/(cm s)] x 100 -> 1/(m s);  C [s/cm] x 100 -> s/m;  lengths cm / 100 -> m, times HL/19 along the
 *   digits (x, tendon slack) and HB/9 across them (y, z, radii, moment arms): docs/model.md, "Hand size". */
#include "model.h"
#include "path.h"
#include "table.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static void join(char *out, size_t n, const char *dir, const char *rel)
{
    snprintf(out, n, "%s/%s", dir && dir[0] ? dir : ".", rel);
}

static int num(const struct table *t, int row, const char *col, double *v, struct hs_error *err)
{
    int c = table_col(t, col, err);
    return c < 0 ? HS_EINPUT : table_double(t, row, c, v, err);
}

/* num, and the value must be above 0 (zero_ok: 0 or more): the quantities a muscle's law divides by or
 * takes as a rate, refused at their own table's line (muscle_params_derive would only say that some
 * parameter of the muscle is wrong, against another table). */
static int pos_num(const struct table *t, int row, const char *col, int zero_ok, double *v, struct hs_error *err)
{
    int rc = num(t, row, col, v, err);
    if (rc || *v > 0 || (zero_ok && *v == 0)) return rc;
    return hs_fail(err, HS_EINPUT, t->path, t->line[row], col, "%g: must be %s", *v, zero_ok ? "0 or more" : "above 0");
}

/* The row of unit u in a table keyed by "abbr"; an error naming the file when absent. */
static int unit_row(const struct table *t, int u, struct hs_error *err)
{
    int c = table_col(t, "abbr", err);
    if (c < 0) return -1;
    int r = table_find(t, c, hs_muscle_abbr[u]);
    if (r < 0) hs_fail(err, HS_EINPUT, t->path, 0, "abbr", "no row for muscle %s", hs_muscle_abbr[u]);
    return r;
}

/* Every row names a known unit, once. */
static int check_rows(const struct table *t, struct hs_error *err)
{
    int c = table_col(t, "abbr", err);
    if (c < 0) return HS_EINPUT;
    for (int r = 0; r < t->nrows; r++) {
        if (hs_muscle_from_abbr(table_cell(t, r, c)) < 0)
            return hs_fail(err, HS_EINPUT, t->path, t->line[r], "abbr", "unknown muscle '%s'", table_cell(t, r, c));
        if (table_find(t, c, table_cell(t, r, c)) != r)
            return hs_fail(err, HS_EINPUT, t->path, t->line[r], "abbr", "muscle '%s' appears twice",
                           table_cell(t, r, c));
    }
    return HS_OK;
}

const char *const hs_muscle_set_name[MUSCLE_SET_COUNT + 1] = {"table2", "thenar_jacobson1992", NULL};

/* An alternative set's b and C for unit u over Table 2's (muscle_set.tsv rows name the units they
 * change; the others keep Table 2's). */
static int set_override(const struct table *st, int u, double *b, double *C, struct hs_error *err)
{
    int ca = table_col(st, "abbr", err);
    if (ca < 0) return HS_EINPUT;
    int r = table_find(st, ca, hs_muscle_abbr[u]);
    if (r < 0) return HS_OK;
    int rc = pos_num(st, r, "b_per_cm_s", 0, b, err);
    return rc ? rc : pos_num(st, r, "C_s_per_cm", 1, C, err);
}

/* Unit u's constant moment arms (moment_arms.tsv row ra; dof1..dof4 are the digit's four DoFs, the
 * digit from muscles.tsv row r), scaled across the digit by HB/9. */
static int load_arms(struct hand_model *m, int u, const struct table *mt, int r, const struct table *at, int ra,
                     const char *p2, double across, struct hs_error *err)
{
    int rc;
    int cd = table_col(mt, "digit", err);
    if (cd < 0) return HS_EINPUT;
    const char *digit = table_cell(mt, r, cd);
    int d0 = strcmp(digit, "thumb") == 0 ? DOF_CMC_FLEX : DOF_MCP_FLEX;
    static const char *const cols[4] = {"dof1", "dof2", "dof3", "dof4"};
    for (int k = 0; k < 4; k++) {
        double arm_cm;
        if ((rc = num(at, ra, cols[k], &arm_cm, err))) return rc;
        /* plausibility, not a model parameter: a tendon runs within a finger's width of
         * the joint axis (the tabulated arms are under 2 cm; a transfer's are limited to
         * 5 cm as well, scene.c); beyond that the table holds a typo, not an anatomy */
        if (fabs(arm_cm) > 5)
            return hs_fail(err, HS_EINPUT, p2, at->line[ra], cols[k],
                           "%s: moment arm %g cm is not plausible "
                           "(at most 5 cm from the joint axis)",
                           hs_muscle_abbr[u], arm_cm);
        /* a moment arm is the tendon's distance from the joint centre across the digit
         * (Franko et al., J Biomech 44:1987, 2011): a breadth */
        m->moment_arm_m[u][d0 + k] = 0.01 * arm_cm * across;
    }
    return HS_OK;
}

/* Unit u's line of action (geometric.tsv row rg): its bodies and attachment points, scaled along the
 * digits by HL/19 and across them by HB/9. */
static int load_line(struct hand_model *m, int u, const struct table *gt, int rg, const char *p4, double along,
                     double across, struct hs_error *err)
{
    int rc;
    struct muscle_line *l = &m->line[u];
    m->geometric[u] = 1;
    static const char *const oc[3] = {"origin_x_cm", "origin_y_cm", "origin_z_cm"};
    static const char *const ic[3] = {"insertion_x_cm", "insertion_y_cm", "insertion_z_cm"};
    int cob = table_col(gt, "origin_body", err), cib = cob < 0 ? -1 : table_col(gt, "insertion_body", err);
    if (cob < 0 || cib < 0) return HS_EINPUT;
    const char *ob = table_cell(gt, rg, cob);
    const char *ib = table_cell(gt, rg, cib);
    l->origin_seg = strcmp(ob, "palm") == 0 ? -1 : hs_segment_from_name(ob);
    l->insertion_seg = strcmp(ib, "palm") == 0 ? -1 : hs_segment_from_name(ib);
    if ((strcmp(ob, "palm") && l->origin_seg < 0) || (strcmp(ib, "palm") && l->insertion_seg < 0) ||
        l->insertion_seg < 0)
        return hs_fail(err, HS_EINPUT, p4, gt->line[rg], l->insertion_seg < 0 ? "insertion_body" : "origin_body",
                       "unknown body (expected palm or a segment name; the insertion must be a segment)");
    for (int k = 0; k < 3; k++) {
        double v;
        /* plausibility, not a model parameter: an attachment point lies on the hand, within
         * a hand's length (at most 30 cm, the scene's range) of its body's frame */
        for (int w = 0; w < 2; w++) {
            const char *col = w ? ic[k] : oc[k];
            if ((rc = num(gt, rg, col, &v, err))) return rc;
            if (fabs(v) > 30)
                return hs_fail(err, HS_EINPUT, p4, gt->line[rg], col,
                               "%s: %g cm from its body is not on a hand "
                               "(at most 30 cm)",
                               hs_muscle_abbr[u], v);
            /* x of the palm frame or of a segment's frame runs along the digits, y and z across */
            (w ? l->insertion_m : l->origin_m)[k] = 0.01 * v * (k == 0 ? along : across);
        }
    }
    return HS_OK;
}

static int load_muscles(struct hand_model *m, const struct model_spec *spec, struct hs_error *err)
{
    char p1[1024], p2[1024], p3[1024], p4[1024];
    join(p1, sizeof p1, spec->data_dir, "muscles/muscles.tsv");
    join(p2, sizeof p2, spec->data_dir, "muscles/moment_arms.tsv");
    join(p3, sizeof p3, spec->data_dir, "muscles/tendons.tsv");
    join(p4, sizeof p4, spec->data_dir, "muscles/geometric.tsv");
    struct table *mt = NULL, *at = NULL, *tt = NULL, *gt = NULL, *st = NULL;
    int rc;
    if (spec->muscle_set != MUSCLE_SET_TABLE2) {
        char ps[1024], rel[128];
        snprintf(rel, sizeof rel, "muscles/muscle_sets/%s.tsv", hs_muscle_set_name[spec->muscle_set]);
        join(ps, sizeof ps, spec->data_dir, rel);
        if ((rc = table_load(ps, &st, err)) || (rc = check_rows(st, err))) goto done;
    }
    /* the hand-size rule (docs/model.md, "Hand size"): along the digits by HL/19, across them by HB/9 */
    const double along = m->hand_length_m / HS_REFERENCE_HAND_LENGTH_M,
                 across = m->hand_breadth_m / HS_REFERENCE_HAND_BREADTH_M;
    if ((rc = table_load(p1, &mt, err)) || (rc = table_load(p2, &at, err)) || (rc = table_load(p3, &tt, err)) ||
        (rc = table_load(p4, &gt, err)))
        goto done;
    if ((rc = check_rows(mt, err)) || (rc = check_rows(at, err)) || (rc = check_rows(tt, err)) ||
        (rc = check_rows(gt, err)))
        goto done;
    for (int u = 0; u < MUS_COUNT; u++) {
        struct muscle_params *mp = &m->muscle[u];
        int r = unit_row(mt, u, err);
        if (r < 0) {
            rc = HS_EINPUT;
            goto done;
        }
        double b, C;
        if ((rc = num(mt, r, "a_per_s", &mp->a_per_s, err)) || (rc = pos_num(mt, r, "b_per_cm_s", 0, &b, err)) ||
            (rc = pos_num(mt, r, "C_s_per_cm", 1, &C, err)) || (rc = pos_num(mt, r, "F0_N", 0, &mp->F0_N, err)) ||
            (rc = pos_num(mt, r, "Fiso_N", 0, &mp->Fiso_N, err)) ||
            (rc = pos_num(mt, r, "firing_period_s", 0, &mp->firing_period_s, err)) ||
            (rc = pos_num(mt, r, "activation_tau_s", 0, &mp->activation_tau_s, err)))
            goto done;
        if (st && (rc = set_override(st, u, &b, &C, err))) goto done;
        mp->b_per_m_s = 100 * b;
        mp->C_s_per_m = 100 * C;
        mp->F0_N *= spec->strength_scale;
        mp->Fiso_N *= spec->strength_scale;
        if (spec->firing_period_s > 0) mp->firing_period_s = spec->firing_period_s;
        if (!(mp->Fiso_N < mp->F0_N)) {
            rc = hs_fail(err, HS_EINPUT, p1, mt->line[r], "Fiso_N", "F_iso must be below F0 (the ascending limb)");
            goto done;
        }
        int rt = unit_row(tt, u, err);
        double ls;
        if (rt < 0) {
            rc = HS_EINPUT;
            goto done;
        }
        if ((rc = pos_num(tt, rt, "tendon_slack_cm", 0, &ls, err)) ||
            (rc = pos_num(tt, rt, "tendon_strain", 0, &mp->tendon_strain, err)))
            goto done;
        mp->tendon_slack_m = 0.01 * ls * along; /* a length along the forearm and digit */
        {
            double lf = 0;
            int cf = table_col(tt, "fibre_length_cm", NULL);
            if (cf >= 0 && (rc = table_double_or(tt, rt, cf, 0, &lf, err))) goto done;
            mp->fibre_length_m = 0.01 * lf * along; /* along, as the tendon */
        }
        if (muscle_params_derive(mp) != 0) {
            rc = hs_fail(err, HS_EINPUT, p1, mt->line[r], "abbr", "%s: parameters must be positive and finite",
                         hs_muscle_abbr[u]);
            goto done;
        }
        /* moment arms: dof1..dof4 are the digit's four DoFs; units with no row are geometric */
        int ca = table_col(at, "abbr", err);
        int ra = table_find(at, ca, hs_muscle_abbr[u]);
        int cg = table_col(gt, "abbr", err);
        int rg = table_find(gt, cg, hs_muscle_abbr[u]);
        if ((ra < 0) == (rg < 0)) {
            rc = hs_fail(err, HS_EINPUT, ra < 0 ? p2 : p4, 0, "abbr",
                         "%s must have either constant moment arms (%s) or a line (%s), not %s", hs_muscle_abbr[u], p2,
                         p4, ra < 0 ? "neither" : "both");
            goto done;
        }
        rc = ra >= 0 ? load_arms(m, u, mt, r, at, ra, p2, across, err)
                     : load_line(m, u, gt, rg, p4, along, across, err);
        if (rc) goto done;
    }
    m->nmuscles_loaded = MUS_COUNT;
done:
    table_free(mt);
    table_free(at);
    table_free(tt);
    table_free(gt);
    table_free(st);
    return rc;
}

static int load_shapes(struct hand_model *m, const char *dir, struct hs_error *err)
{
    char path[1024];
    join(path, sizeof path, dir, "scenes/hand/contact.tsv");
    struct table *t;
    int rc = table_load(path, &t, err);
    if (rc) return rc;
    static const char *const keys[11] = {"web_palm_x_cm",       "web_palm_y_cm",         "web_palm_z_cm",
                                         "web_thumb_x_cm",      "web_thumb_y_cm",        "web_thumb_z_cm",
                                         "lateral_centre_x_cm", "lateral_centre_y_cm",   "lateral_centre_z_cm",
                                         "lateral_radius_cm",   "lateral_half_angle_deg"};
    double v[11];
    int kc = table_col(t, "quantity", err), vc = table_col(t, "value", err);
    for (int k = 0; k < 11 && rc == HS_OK; k++) {
        if (kc < 0 || vc < 0) {
            rc = HS_EINPUT;
            break;
        }
        int r = table_find(t, kc, keys[k]);
        if (r < 0) rc = hs_fail(err, HS_EINPUT, path, 0, keys[k], "missing quantity");
        else rc = table_double(t, r, vc, &v[k], err);
    }
    table_free(t);
    if (rc) return rc;
    /* the hand-size rule: x (palm frame, or the segment's) along the digits by HL/19; y, z and the
     * pad sphere's radius across them by HB/9 */
    const double along = 0.01 * m->hand_length_m / HS_REFERENCE_HAND_LENGTH_M,
                 across = 0.01 * m->hand_breadth_m / HS_REFERENCE_HAND_BREADTH_M;
    struct contact_shapes *c = &m->shapes;
    for (int i = 0; i < 3; i++) {
        const double s = i == 0 ? along : across;
        c->web_palm_m[i] = s * v[i];
        c->web_thumb_m[i] = s * v[3 + i];
        c->lat_centre_m[i] = s * v[6 + i];
    }
    c->lat_radius_m = across * v[9];
    c->lat_half_angle_rad = v[10] * HS_DEG;
    if (!(c->lat_radius_m > 0) || !(v[10] > 0 && v[10] < 90))
        return hs_fail(err, HS_EINPUT, path, 0, "lateral_radius_cm", "radius must be > 0 and half-angle in (0, 90)");
    return HS_OK;
}

void model_spec_default(struct model_spec *s)
{
    memset(s, 0, sizeof *s);
    snprintf(s->data_dir, sizeof s->data_dir, ".");
    s->hand_length_m = HS_REFERENCE_HAND_LENGTH_M;
    s->hand_breadth_m = HS_REFERENCE_HAND_BREADTH_M;
    s->passive_level = PASSIVE_NORMAL;
    s->strength_scale = 1;
}

int surgery_apply(struct hand_model *m, const struct surgery *s, struct hs_error *err)
{
    switch (s->kind) {
    case SURGERY_ZANCOLLI_LASSO: /* the FDS no longer acts at the PIP */
        m->moment_arm_m[MUS_FDS][DOF_PIP_FLEX] = 0;
        return HS_OK;
    case SURGERY_INTRINSICPLASTY: /* the FDS acts at the IP joints with the extensor mechanism's arms (EI's) */
        m->moment_arm_m[MUS_FDS][DOF_PIP_FLEX] = m->moment_arm_m[MUS_EI][DOF_PIP_FLEX];
        m->moment_arm_m[MUS_FDS][DOF_DIP_FLEX] = m->moment_arm_m[MUS_EI][DOF_DIP_FLEX];
        return HS_OK;
    case SURGERY_FUSION:
        if (s->dof < 0 || s->dof >= DOF_COUNT) return hs_fail(err, HS_EINPUT, "", 0, "dof", "unknown DoF");
        if (s->angle_rad <= m->stop_min_rad[s->dof] || s->angle_rad >= m->stop_max_rad[s->dof])
            return hs_fail(err, HS_EINPUT, "", 0, "angle_deg", "fusion angle %.1f deg is outside the %s stops",
                           s->angle_rad / HS_DEG, hs_dof_name[s->dof]);
        m->fused[s->dof] = 1;
        m->fused_rad[s->dof] = s->angle_rad;
        return HS_OK;
    case SURGERY_TRANSFER:
        if (s->muscle < 0 || s->muscle >= MUS_COUNT) return hs_fail(err, HS_EINPUT, "", 0, "muscle", "unknown muscle");
        if (m->geometric[s->muscle])
            return hs_fail(err, HS_EINPUT, "", 0, "muscle",
                           "%s is a geometric muscle: give it new attachment points instead",
                           hs_muscle_abbr[s->muscle]);
        /* a transfer's arms are written for the reference hand, as Table 3's are, and scale with the
         * hand by the same rule: across the digit, by HB/9 */
        for (int d = 0; d < DOF_COUNT; d++)
            if (s->set[d])
                m->moment_arm_m[s->muscle][d] = s->arm_m[d] * (m->hand_breadth_m / HS_REFERENCE_HAND_BREADTH_M);
        return HS_OK;
    }
    return hs_fail(err, HS_EINTERNAL, "", 0, "", "unknown surgery");
}

double model_activation(const struct hand_model *m, int u, double a)
{
    return m->act_cap_set[u] && a > m->act_cap[u] ? m->act_cap[u] : a;
}

int model_load(struct hand_model *m, const struct model_spec *spec, struct hs_error *err)
{
    int rc = model_load_geometry(m, spec->data_dir, spec->hand_length_m, spec->hand_breadth_m, err);
    if (rc) return rc;
    if (!(spec->strength_scale > 0 && spec->strength_scale <= 10))
        return hs_fail(err, HS_EINPUT, "", 0, "strength_scale", "must be in (0, 10]");
    if ((rc = load_muscles(m, spec, err))) return rc;
    for (int u = 0; u < MUS_COUNT; u++) {
        m->act_cap_set[u] = spec->act_cap_set[u];
        m->act_cap[u] = spec->act_cap_set[u] ? spec->act_cap[u] : 1;
        if (spec->act_cap_set[u] && !(spec->act_cap[u] >= 0 && spec->act_cap[u] <= 1))
            return hs_fail(err, HS_EINPUT, "", 0, "activation_max", "%s: %g is outside [0, 1]", hs_muscle_abbr[u],
                           spec->act_cap[u]);
    }
    /* every level of the passive table, read and checked at each load (not cached: a cache of the last
     * table read would be state shared by every load in the process, and loads run in parallel threads
     * through the library) */
    char path[1024];
    struct passive_params all[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    join(path, sizeof path, spec->data_dir, "scenes/hand/passive.tsv");
    if ((rc = passive_load(path, all, err))) return rc;
    m->passive_level = spec->passive_level;
    memcpy(m->passive, all[spec->passive_level], sizeof m->passive);
    for (int d = 0; d < DOF_COUNT; d++)
        if (spec->passive_dof_set[d]) {
            if ((unsigned)spec->passive_dof_level[d] >= PASSIVE_LEVEL_COUNT)
                return hs_fail(err, HS_EINPUT, "", 0, "passive_dof", "unknown level for %s", hs_dof_name[d]);
            m->passive[d] = all[spec->passive_dof_level[d]][d];
        }
    if (spec->passive_rows[0]) {
        int have[DOF_COUNT] = {0};
        if ((rc = passive_load_rows(spec->passive_rows, m->passive, have, err))) return rc;
    }
    join(path, sizeof path, spec->data_dir, "scenes/hand/pads.tsv");
    if ((rc = pad_load_range(path, m->pad, m->pad_depth_max_m, err))) return rc;
    join(path, sizeof path, spec->data_dir, "scenes/hand/friction.tsv");
    if ((rc = friction_load(path, &m->friction, err))) return rc;
    if ((rc = load_shapes(m, spec->data_dir, err))) return rc;
    for (int i = 0; i < spec->nsurgeries; i++)
        if ((rc = surgery_apply(m, &spec->surgery[i], err))) return rc;
    /* the geometric units' reference length, once */
    static const double zero[DOF_COUNT];
    struct hand_pose p0;
    kin_forward(m, zero, &p0);
    for (int u = 0; u < MUS_COUNT; u++)
        m->line_length0_m[u] = m->geometric[u] ? path_line_length(m, &p0, (enum hs_muscle)u) : 0;
    return HS_OK;
}
