/* pad_load.c: pad and friction tables -> SI parameters (pad.h). The one place where the
 * paper's cm and cm/s become m and m/s:
 *   b [1/m] = 100 b [1/cm],  v_unit = 1 cm/s = 0.01 m/s,  v_lin [m/s] = 0.01 v_lin [cm/s],
 *   d_max [m] = 0.01 d_max [cm];  a [N] and r are unit-free in this respect.
 * Checks (data are input: a bad row is an error naming file:line and column):
 *   every pad of enum hs_pad exactly once; a, b, v_lin, d_max > 0; 0 < r <= 1;
 *   f_l(d) >= f_u(d) on 0..d_max. The hysteresis loop dissipates only if loading lies above
 *   unloading. ln(f_l/f_u) = ln(a_l/a_u) + (b_l - b_u) d is linear in d, so checking both
 *   ends of the interval checks all of it. */
#include "pad.h"
#include "table.h"
#include <math.h>
#include <stddef.h>

#define M_PER_CM 0.01

/* Read a positive number from a named column of one row. */
static int positive(const struct table *t, int row, int col, double *out, struct hs_error *err)
{
    int rc = table_double(t, row, col, out, err);
    if (rc != HS_OK) return rc;
    if (!(*out > 0.0))
        return hs_fail(err, HS_EINPUT, t->path, t->line[row], t->cols[col], "%g: must be positive", *out);
    return HS_OK;
}

static double branch_N(double a_N, double b_per_cm, double d_cm) { return a_N * exp(b_per_cm * d_cm); }

enum { C_PAD, C_AL, C_BL, C_AU, C_BU, C_R, C_VLIN, C_DMAX, C_N };
static const char *const pad_cols[C_N] = {
    "pad", "a_l_N", "b_l_per_cm", "a_u_N", "b_u_per_cm", "r", "v_lin_cm_s", "d_max_cm",
};

static int read_pads(const struct table *t, struct pad_params out[PAD_COUNT], double d_max_m[PAD_COUNT],
                     struct hs_error *err)
{
    int col[C_N];
    for (int c = 0; c < C_N; c++)
        if ((col[c] = table_col(t, pad_cols[c], err)) < 0) return HS_EINPUT;
    int seen_line[PAD_COUNT] = {0};
    for (int row = 0; row < t->nrows; row++) {
        const char *name = table_cell(t, row, col[C_PAD]);
        int line = t->line[row];
        int k = hs_pad_from_name(name);
        if (k < 0)
            return hs_fail(err, HS_EINPUT, t->path, line, "pad",
                           "unknown pad '%s' (expected web, TPP, TDP, IPP, IMP or IDP)", name);
        if (seen_line[k])
            return hs_fail(err, HS_EINPUT, t->path, line, "pad", "pad '%s' appears twice (first on line %d)", name,
                           seen_line[k]);
        seen_line[k] = line;
        double v[C_N];
        for (int c = C_AL; c < C_N; c++) {
            int rc = positive(t, row, col[c], &v[c], err);
            if (rc != HS_OK) return rc;
        }
        if (v[C_R] > 1.0)
            return hs_fail(err, HS_EINPUT, t->path, line, "r", "%g: the rate exponent must lie in (0, 1]", v[C_R]);
        double d_cm[2] = {0.0, v[C_DMAX]};
        for (int i = 0; i < 2; i++) {
            double fl = branch_N(v[C_AL], v[C_BL], d_cm[i]);
            double fu = branch_N(v[C_AU], v[C_BU], d_cm[i]);
            if (fl < fu)
                return hs_fail(err, HS_EINPUT, t->path, line, i ? "d_max_cm" : "a_l_N",
                               "pad '%s': loading branch %g N below unloading %g N at d = %g cm; "
                               "the hysteresis loop would create energy",
                               name, fl, fu, d_cm[i]);
        }
        out[k].a_l_N = v[C_AL];
        out[k].b_l_per_m = v[C_BL] / M_PER_CM;
        out[k].a_u_N = v[C_AU];
        out[k].b_u_per_m = v[C_BU] / M_PER_CM;
        out[k].rate.r = v[C_R];
        out[k].rate.v_unit = 1.0 * M_PER_CM; /* the fits' rate unit, 1 cm/s */
        out[k].rate.v_lin = v[C_VLIN] * M_PER_CM;
        if (d_max_m) d_max_m[k] = v[C_DMAX] * M_PER_CM;
    }
    for (int k = 0; k < PAD_COUNT; k++)
        if (!seen_line[k]) return hs_fail(err, HS_EINPUT, t->path, 0, "pad", "pad '%s' is missing", hs_pad_name[k]);
    return HS_OK;
}

int pad_load_range(const char *path, struct pad_params out[PAD_COUNT], double d_max_m[PAD_COUNT], struct hs_error *err)
{
    struct table *t;
    int rc = table_load(path, &t, err);
    if (rc != HS_OK) return rc;
    /* Fill a copy so that out[] is untouched on error. */
    struct pad_params tmp[PAD_COUNT];
    double dmax[PAD_COUNT];
    rc = read_pads(t, tmp, dmax, err);
    table_free(t);
    if (rc != HS_OK) return rc;
    for (int k = 0; k < PAD_COUNT; k++) {
        out[k] = tmp[k];
        if (d_max_m) d_max_m[k] = dmax[k];
    }
    return HS_OK;
}

int pad_load(const char *path, struct pad_params out[6], struct hs_error *err)
{
    return pad_load_range(path, out, NULL, err);
}

int friction_load(const char *path, struct friction_params *out, struct hs_error *err)
{
    struct table *t;
    int rc = table_load(path, &t, err);
    if (rc != HS_OK) return rc;
    static const char *const names[3] = {"mu_pad", "v_th_cm_s", "mu_table"};
    double v[3] = {0.0, 0.0, 0.0};
    if (t->nrows != 1) {
        rc = hs_fail(err, HS_EINPUT, t->path, t->nrows ? t->line[1] : 0, "",
                     "%d data rows; the friction table has exactly one", t->nrows);
        goto done;
    }
    for (int i = 0; i < 3 && rc == HS_OK; i++) {
        int c = table_col(t, names[i], err);
        if (c < 0) {
            rc = HS_EINPUT;
            break;
        }
        /* mu = 0 (a frictionless study) is legal; a zero-width STEP ramp is not smooth. */
        rc = i == 1 ? positive(t, 0, c, &v[i], err) : table_double(t, 0, c, &v[i], err);
        if (rc == HS_OK && v[i] < 0.0)
            rc = hs_fail(err, HS_EINPUT, t->path, t->line[0], names[i], "%g: must not be negative", v[i]);
    }
    if (rc == HS_OK) {
        out->mu_pad = v[0];
        out->v_threshold_m_per_s = v[1] * M_PER_CM;
        out->mu_table = v[2];
    }
done:
    table_free(t);
    return rc;
}
