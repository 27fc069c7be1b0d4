/* passive_load.c: scenes/hand/passive.tsv -> struct passive_params[level][dof] (SI).
 *
 * The file states angles in degrees and rates per radian (see its header comment for the sources
 * and the derivation); degrees are converted to radians here and nowhere else. Besides syntax, the
 * loader refuses a parameter set that is unphysical: a branch that creates energy (M_l > M_u), a
 * rate that is not positive, or levels that are not ordered (passive.h, passive_order_violation). */
#include "passive.h"
#include "table.h"
#include <math.h>
#include <stddef.h>
#include <string.h>

/* Column names, in the order of the fields they fill (branch fields: k_flex, q_flex, k_ext, q_ext). */
static const char *const branch_cols[2][4] = {
    {"load_k_flex_Nm", "load_q_flex_per_rad", "load_k_ext_Nm", "load_q_ext_per_rad"},
    {"unload_k_flex_Nm", "unload_q_flex_per_rad", "unload_k_ext_Nm", "unload_q_ext_per_rad"},
};

enum col { C_LEVEL, C_DOF, C_REST, C_R, C_VUNIT, C_VLIN, C_VISC, C_ROMMIN, C_ROMMAX, C_SOURCE, C_COUNT };
static const char *const plain_cols[C_COUNT] = {
    "level",       "dof",         "rest_deg", "r", "v_unit_rad_s", "v_lin_rad_s", "viscous_Nm_s_per_rad",
    "rom_min_deg", "rom_max_deg", "source"};

struct cols {
    int plain[C_COUNT];
    int branch[2][4];
};

static int find_cols(const struct table *t, struct cols *c, struct hs_error *err)
{
    /* A table written for the earlier law must not load with its loop width silently dropped. */
    for (int i = 0; i < t->ncols; i++)
        if (strcmp(t->cols[i], "rest_half_width_Nm") == 0)
            return hs_fail(err, HS_EINPUT, t->path, 0, "rest_half_width_Nm",
                           "this column belongs to an earlier passive law (an angle-independent loop width, which "
                           "acts as Coulomb friction); the law now has a viscous term: give viscous_Nm_s_per_rad "
                           "instead (scenes/hand/passive.md)");
    for (int i = 0; i < C_COUNT; i++)
        if ((c->plain[i] = table_col(t, plain_cols[i], err)) < 0) return HS_EINPUT;
    for (int b = 0; b < 2; b++)
        for (int i = 0; i < 4; i++)
            if ((c->branch[b][i] = table_col(t, branch_cols[b][i], err)) < 0) return HS_EINPUT;
    return HS_OK;
}

/* A number that must satisfy lo < x (or lo <= x when closed), and x < hi. */
static int read_bounded(const struct table *t, int row, int col, double lo, int closed, double hi, double *out,
                        struct hs_error *err)
{
    int rc = table_double(t, row, col, out, err);
    if (rc != HS_OK) return rc;
    if ((closed ? *out < lo : *out <= lo) || *out >= hi)
        return hs_fail(err, HS_EINPUT, t->path, t->line[row], t->cols[col], "%g is outside its allowed range %s%g, %g)",
                       *out, closed ? "[" : "(", lo, hi);
    return HS_OK;
}

static int read_row(const struct table *t, int row, const struct cols *c, struct passive_params *p,
                    struct passive_range *rom, struct hs_error *err)
{
    const int line = t->line[row];
    double rest_deg, lo_deg, hi_deg;
    int rc;
    if ((rc = table_double(t, row, c->plain[C_REST], &rest_deg, err))) return rc;
    if ((rc = table_double(t, row, c->plain[C_ROMMIN], &lo_deg, err))) return rc;
    if ((rc = table_double(t, row, c->plain[C_ROMMAX], &hi_deg, err))) return rc;
    /* within (-180, 180) deg, as a joint's stops are (joints.tsv): the checks walk the range every
     * PASSIVE_CHECK_STEP_RAD, and a range of 1e28 deg is no joint (its step count overflowed an int) */
    if (!(lo_deg > -180) || !(hi_deg < 180))
        return hs_fail(err, HS_EINPUT, t->path, line, lo_deg > -180 ? "rom_max_deg" : "rom_min_deg",
                       "range of motion %g..%g deg: a joint's range lies within (-180, 180) deg", lo_deg, hi_deg);
    if (!(lo_deg < rest_deg && rest_deg < hi_deg))
        return hs_fail(err, HS_EINPUT, t->path, line, "rest_deg",
                       "rest angle %g deg must lie inside the range of motion (%g, %g)", rest_deg, lo_deg, hi_deg);
    p->rest_rad = rest_deg * HS_DEG;
    rom->min_rad = lo_deg * HS_DEG;
    rom->max_rad = hi_deg * HS_DEG;
    struct passive_branch *br[2] = {&p->load, &p->unload};
    for (int b = 0; b < 2; b++) {
        double v[4];
        for (int i = 0; i < 4; i++) {
            int is_rate = i % 2; /* q must be > 0 (a zero rate is no exponential); k may be 0 */
            if ((rc = read_bounded(t, row, c->branch[b][i], 0.0, !is_rate, HUGE_VAL, &v[i], err))) return rc;
        }
        br[b]->k_flex_Nm = v[0];
        br[b]->q_flex_per_rad = v[1];
        br[b]->k_ext_Nm = v[2];
        br[b]->q_ext_per_rad = v[3];
    }
    if ((rc = read_bounded(t, row, c->plain[C_R], 0.0, 1, 1.0, &p->rate.r, err))) return rc;
    if ((rc = read_bounded(t, row, c->plain[C_VUNIT], 0.0, 0, HUGE_VAL, &p->rate.v_unit, err))) return rc;
    if ((rc = read_bounded(t, row, c->plain[C_VLIN], 0.0, 0, HUGE_VAL, &p->rate.v_lin, err))) return rc;
    if ((rc = read_bounded(t, row, c->plain[C_VISC], 0.0, 1, 1.0, &p->viscous_Nm_s_per_rad, err))) return rc;
    double bad;
    if (passive_dissipation_violation(p, rom->min_rad, rom->max_rad, &bad))
        return hs_fail(err, HS_EINPUT, t->path, line, "",
                       "loading branch above the unloading branch at %.2f deg: the loop would create energy "
                       "(need M_l <= M_u over the range of motion)",
                       bad / HS_DEG);
    return HS_OK;
}

static int load_table(const struct table *t, struct passive_params out[PASSIVE_LEVEL_COUNT][DOF_COUNT],
                      struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT], struct hs_error *err)
{
    struct cols c;
    int rc = find_cols(t, &c, err);
    if (rc) return rc;
    int seen[PASSIVE_LEVEL_COUNT][DOF_COUNT] = {{0}}; /* line of the row that set it, 0 = none */
    for (int row = 0; row < t->nrows; row++) {
        const char *lname = table_cell(t, row, c.plain[C_LEVEL]);
        const char *dname = table_cell(t, row, c.plain[C_DOF]);
        int lev = hs_passive_level_from_name(lname), dof = hs_dof_from_name(dname);
        if (lev < 0)
            return hs_fail(err, HS_EINPUT, t->path, t->line[row], "level",
                           "unknown level '%s' (normal, intermediate, high)", lname);
        if (dof < 0)
            return hs_fail(err, HS_EINPUT, t->path, t->line[row], "dof", "unknown degree of freedom '%s'", dname);
        if (seen[lev][dof])
            return hs_fail(err, HS_EINPUT, t->path, t->line[row], "dof", "%s %s appears twice (first on line %d)",
                           lname, dname, seen[lev][dof]);
        seen[lev][dof] = t->line[row];
        if ((rc = read_row(t, row, &c, &out[lev][dof], &rom[lev][dof], err))) return rc;
    }
    for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++)
        for (int d = 0; d < DOF_COUNT; d++)
            if (!seen[l][d])
                return hs_fail(err, HS_EINPUT, t->path, 0, "", "no row for level %s, DoF %s", hs_passive_level_name[l],
                               hs_dof_name[d]);
    struct passive_range range[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) range[d] = rom[PASSIVE_NORMAL][d];
    struct passive_violation v;
    if (passive_order_violation((const struct passive_params(*)[DOF_COUNT])out, range, &v)) {
        int l = v.level;
        return hs_fail(err, HS_EINPUT, t->path, seen[l][v.dof], "",
                       "levels not ordered at %s: %s resists more than %s (%s, at %s %.2f deg)", hs_dof_name[v.dof],
                       hs_passive_level_name[l], hs_passive_level_name[l + 1],
                       v.kind == PASSIVE_ORDER_STIFFNESS ? "stiffness -dM/dtheta" : "|moment| about own rest",
                       v.kind == PASSIVE_ORDER_STIFFNESS ? "angle" : "offset", v.at_rad / HS_DEG);
    }
    return HS_OK;
}

int passive_load_ranges(const char *path, struct passive_params out[PASSIVE_LEVEL_COUNT][DOF_COUNT],
                        struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT], struct hs_error *err)
{
    struct table *t = NULL;
    int rc = table_load(path, &t, err);
    if (rc) return rc;
    rc = load_table(t, out, rom, err);
    table_free(t);
    return rc;
}

int passive_load_table(const struct table *t, struct passive_params out[PASSIVE_LEVEL_COUNT][DOF_COUNT],
                       struct hs_error *err)
{
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    return load_table(t, out, rom, err);
}

int passive_load(const char *path, struct passive_params out[PASSIVE_LEVEL_COUNT][DOF_COUNT], struct hs_error *err)
{
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    return passive_load_ranges(path, out, rom, err);
}

int passive_load_rows(const char *path, struct passive_params out[DOF_COUNT], int have[DOF_COUNT], struct hs_error *err)
{
    struct table *t = NULL;
    int rc = table_load(path, &t, err);
    if (rc) return rc;
    struct cols c;
    int seen[DOF_COUNT] = {0};
    if ((rc = find_cols(t, &c, err))) goto done;
    if (t->nrows == 0) {
        rc = hs_fail(err, HS_EINPUT, t->path, 0, "", "no rows: a passive_rows file replaces at least one DoF");
        goto done;
    }
    for (int row = 0; row < t->nrows && !rc; row++) {
        const char *lname = table_cell(t, row, c.plain[C_LEVEL]), *dname = table_cell(t, row, c.plain[C_DOF]);
        int dof = hs_dof_from_name(dname);
        struct passive_range rom;
        if (hs_passive_level_from_name(lname) < 0)
            rc = hs_fail(err, HS_EINPUT, t->path, t->line[row], "level",
                         "unknown level '%s' (normal, intermediate, high)", lname);
        else if (dof < 0)
            rc = hs_fail(err, HS_EINPUT, t->path, t->line[row], "dof", "unknown degree of freedom '%s'", dname);
        else if (seen[dof])
            rc = hs_fail(err, HS_EINPUT, t->path, t->line[row], "dof", "%s appears twice (first on line %d)", dname,
                         seen[dof]);
        else if (!(rc = read_row(t, row, &c, &out[dof], &rom, err))) seen[dof] = t->line[row], have[dof] = 1;
    }
done:
    table_free(t);
    return rc;
}
