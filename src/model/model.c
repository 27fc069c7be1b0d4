/* model.c: data files -> const struct hand_model, converting file units (cm, deg, fractions of
 * hand size) to SI exactly once.
 *
 * Segment mass and inertia: each segment is a solid cylinder of tissue density rho (docs/model.md),
 *   m = rho pi r^2 L,  I_axial = m r^2 / 2,  I_transverse = m (3 r^2 + L^2) / 12. */
#include "model.h"
#include "table.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static void path_join(char *out, size_t n, const char *dir, const char *rel)
{
    snprintf(out, n, "%s/%s", dir && dir[0] ? dir : ".", rel);
}

/* Read one named numeric cell of the row whose first column is `name`. */
static int row_of(const struct table *t, const char *keycol, const char *name, struct hs_error *err)
{
    int c = table_col(t, keycol, err);
    if (c < 0) return -1;
    int r = table_find(t, c, name);
    if (r < 0) hs_fail(err, HS_EINPUT, t->path, 0, keycol, "no row for '%s'", name);
    return r;
}

static int cell(const struct table *t, int row, const char *col, double *out, struct hs_error *err)
{
    int c = table_col(t, col, err);
    if (c < 0) return HS_EINPUT;
    return table_double(t, row, c, out, err);
}

static void normalize(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++) v[i] /= n;
}

static int load_segments(struct hand_model *m, const char *dir, struct hs_error *err)
{
    char path[1024];
    path_join(path, sizeof path, dir, "scenes/hand/segments.tsv");
    struct table *t;
    int rc = table_load(path, &t, err);
    if (rc) return rc;
    for (int s = 0; s < SEG_COUNT && rc == HS_OK; s++) {
        int r = row_of(t, "segment", hs_segment_name[s], err);
        double lf, df;
        if (r < 0) {
            rc = HS_EINPUT;
            break;
        }
        if ((rc = cell(t, r, "length_frac_HL", &lf, err)) || (rc = cell(t, r, "diameter_frac_HB", &df, err))) break;
        if (lf <= 0 || df <= 0 || lf > 1 || df > 1) {
            rc = hs_fail(err, HS_EINPUT, path, t->line[r], lf <= 0 || lf > 1 ? "length_frac_HL" : "diameter_frac_HB",
                         "must be in (0, 1]");
            break;
        }
        struct segment_geom *g = &m->seg[s];
        g->length_m = lf * m->hand_length_m;
        g->radius_m = 0.5 * df * m->hand_breadth_m;
        g->mass_kg = m->density_kg_per_m3 * HS_PI * g->radius_m * g->radius_m * g->length_m;
        g->inertia_axial_kg_m2 = 0.5 * g->mass_kg * g->radius_m * g->radius_m;
        g->inertia_trans_kg_m2 = g->mass_kg * (3 * g->radius_m * g->radius_m + g->length_m * g->length_m) / 12.0;
    }
    table_free(t);
    return rc;
}

static int load_bases(struct hand_model *m, const char *dir, struct hs_error *err)
{
    static const char *const digit_name[DIGIT_COUNT] = {"thumb", "index"};
    char path[1024];
    path_join(path, sizeof path, dir, "scenes/hand/bases.tsv");
    struct table *t;
    int rc = table_load(path, &t, err);
    if (rc) return rc;
    const double sx = m->hand_length_m / HS_REFERENCE_HAND_LENGTH_M,
                 syz = m->hand_breadth_m / HS_REFERENCE_HAND_BREADTH_M;
    for (int d = 0; d < DIGIT_COUNT && rc == HS_OK; d++) {
        int r = row_of(t, "digit", digit_name[d], err);
        if (r < 0) {
            rc = HS_EINPUT;
            break;
        }
        static const char *const cols[9] = {"base_x_cm", "base_y_cm", "base_z_cm", "long_x", "long_y",
                                            "long_z",    "pad_x",     "pad_y",     "pad_z"};
        double v[9];
        for (int k = 0; k < 9 && rc == HS_OK; k++) rc = cell(t, r, cols[k], &v[k], err);
        if (rc) break;
        double *x = v + 3, *y = v + 6, z[3];
        double xn = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        if (xn < 1e-9) {
            rc = hs_fail(err, HS_EINPUT, path, t->line[r], "long_x", "long axis is zero");
            break;
        }
        normalize(x);
        double dot = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
        for (int i = 0; i < 3; i++) y[i] -= dot * x[i]; /* Gram-Schmidt: pad orthogonal to long */
        if (sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]) < 1e-6) {
            rc = hs_fail(err, HS_EINPUT, path, t->line[r], "pad_x", "pad direction is parallel to the long axis");
            break;
        }
        normalize(y);
        z[0] = x[1] * y[2] - x[2] * y[1];
        z[1] = x[2] * y[0] - x[0] * y[2];
        z[2] = x[0] * y[1] - x[1] * y[0];
        struct digit_base *b = &m->base[d];
        b->origin_m[0] = 0.01 * v[0] * sx;
        b->origin_m[1] = 0.01 * v[1] * syz;
        b->origin_m[2] = 0.01 * v[2] * syz;
        for (int i = 0; i < 3; i++) {
            b->R0[3 * i + 0] = x[i];
            b->R0[3 * i + 1] = y[i];
            b->R0[3 * i + 2] = z[i];
        }
    }
    table_free(t);
    return rc;
}

static int load_joints(struct hand_model *m, const char *dir, struct hs_error *err)
{
    char path[1024];
    path_join(path, sizeof path, dir, "scenes/hand/joints.tsv");
    struct table *t;
    int rc = table_load(path, &t, err);
    if (rc) return rc;
    for (int d = 0; d < DOF_COUNT && rc == HS_OK; d++) {
        int r = row_of(t, "dof", hs_dof_name[d], err);
        double v[4];
        static const char *const cols[4] = {"rom_min_deg", "rom_max_deg", "stop_min_deg", "stop_max_deg"};
        if (r < 0) {
            rc = HS_EINPUT;
            break;
        }
        for (int k = 0; k < 4 && rc == HS_OK; k++) rc = cell(t, r, cols[k], &v[k], err);
        if (rc) break;
        if (!(v[2] < v[0] && v[0] < v[1] && v[1] < v[3]))
            rc = hs_fail(err, HS_EINPUT, path, t->line[r], "stop_min_deg",
                         "need stop_min < rom_min < rom_max < stop_max");
        else if (v[2] <= -180 || v[3] >= 180)
            rc = hs_fail(err, HS_EINPUT, path, t->line[r], v[2] <= -180 ? "stop_min_deg" : "stop_max_deg",
                         "stops must lie within (-180, 180) deg");
        m->rom_min_rad[d] = v[0] * HS_DEG;
        m->rom_max_rad[d] = v[1] * HS_DEG;
        m->stop_min_rad[d] = v[2] * HS_DEG;
        m->stop_max_rad[d] = v[3] * HS_DEG;
    }
    table_free(t);
    return rc;
}

int model_load_geometry(struct hand_model *m, const char *data_dir, double hand_length_m, double hand_breadth_m,
                        struct hs_error *err)
{
    memset(m, 0, sizeof *m);
    if (!(hand_length_m > 0.05 && hand_length_m < 0.35))
        return hs_fail(err, HS_EINPUT, "", 0, "hand_length_cm", "%.3g cm is outside 5..35 cm", 100 * hand_length_m);
    if (!(hand_breadth_m > 0.03 && hand_breadth_m < 0.2))
        return hs_fail(err, HS_EINPUT, "", 0, "hand_breadth_cm", "%.3g cm is outside 3..20 cm", 100 * hand_breadth_m);
    m->hand_length_m = hand_length_m;
    m->hand_breadth_m = hand_breadth_m;
    m->density_kg_per_m3 = 1100.0; /* 1.1 g/cm^3, docs/model.md */
    m->gravity_m_per_s2[2] = -HS_G_M_PER_S2;
    int rc;
    if ((rc = load_segments(m, data_dir, err))) return rc;
    if ((rc = load_bases(m, data_dir, err))) return rc;
    return load_joints(m, data_dir, err);
}
