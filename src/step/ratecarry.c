/* ratecarry.c: the carried factor's structure and closeness tests, and its keeping (ratecarry.h). */
#include "ratecarry.h"
#include <string.h>

/* How far H and the contacts' Jacobians may have moved since the carried factor was made: each
 * entry of H by at most RATE_CARRY_THETA sqrt(H'_ii H'_jj) (its scale in the diagonal's metric),
 * each contact's 3 x n Jacobian (J_n; J_t in its tangent basis) by at most RATE_CARRY_THETA of its
 * Frobenius norm. Within one 1 ms step of a grasp both move by about 1e-3 of themselves; a jump
 * of the tangent basis (tangents() picks it from the normal's smallest component) fails the
 * second and the step takes the secant start. The same 0.1 as the chord's own bound
 * (ratestep.c, CHORD_THETA), not tuned. */
#define RATE_CARRY_THETA 0.1

static int same_structure(const struct rate_carry *cr, const struct implicit_system *sys, const int locked[DOF_COUNT],
                          const struct implicit_contact *c, double dt)
{
    if (!cr->valid || cr->n != sys->n || cr->nc != sys->nc || cr->dt_s != dt) return 0;
    if (memcmp(cr->locked, locked, sizeof cr->locked) != 0) return 0;
    if (memcmp(cr->first, sys->first, sizeof(int) * (size_t)sys->n) != 0) return 0;
    for (int k = 0; k < sys->nc; k++) {
        if (cr->seg[k] != c[k].seg || cr->other_seg[k] != c[k].other_seg || cr->nnz[k] != sys->nnz[k]) return 0;
        if (memcmp(cr->nz[k], sys->nz[k], sizeof(int) * (size_t)sys->nnz[k]) != 0) return 0;
    }
    return 1;
}

/* (H_ij - H'_ij)^2 <= theta^2 H'_ii H'_jj over H's lower triangle (its non-zeros, hfirst..i) */
static int h_close(const struct rate_carry *cr, const struct implicit_system *sys)
{
    const double t2 = RATE_CARRY_THETA * RATE_CARRY_THETA;
    for (int i = 0; i < sys->n; i++)
        for (int j = sys->hfirst[i]; j <= i; j++) {
            const double d = sys->H[i][j] - cr->H[i][j];
            if (d * d > t2 * cr->H[i][i] * cr->H[j][j]) return 0;
        }
    return 1;
}

/* |J - J'|_F^2 <= theta^2 |J'|_F^2 for each contact's rows on its non-zero columns */
static int j_close(const struct rate_carry *cr, const struct implicit_system *sys)
{
    const double t2 = RATE_CARRY_THETA * RATE_CARRY_THETA;
    for (int k = 0; k < sys->nc; k++) {
        double dd = 0, jj = 0;
        for (int a = 0; a < sys->nnz[k]; a++) {
            const int j = sys->nz[k][a];
            const double e0 = sys->Jn[k][j] - cr->Jn[k][j], e1 = sys->Jt[k][0][j] - cr->Jt[k][0][j],
                         e2 = sys->Jt[k][1][j] - cr->Jt[k][1][j];
            dd += e0 * e0 + e1 * e1 + e2 * e2;
            jj += cr->Jn[k][j] * cr->Jn[k][j] + cr->Jt[k][0][j] * cr->Jt[k][0][j] + cr->Jt[k][1][j] * cr->Jt[k][1][j];
        }
        if (dd > t2 * jj) return 0;
    }
    return 1;
}

int rate_carry_fits(const struct rate_carry *cr, const struct implicit_system *sys, const int locked[DOF_COUNT],
                    const struct implicit_contact *c, double dt)
{
    return same_structure(cr, sys, locked, c, dt) && h_close(cr, sys) && j_close(cr, sys);
}

void rate_carry_keep(struct rate_carry *cr, const struct implicit_system *sys, const int locked[DOF_COUNT],
                     const struct implicit_contact *c, double dt, const struct rate_factor_coeffs *fc,
                     const double L[IMPLICIT_NU][IMPLICIT_NU])
{
    const int nc = sys->nc;
    cr->valid = nc <= RATE_CARRY_CONTACTS;
    if (!cr->valid) return;
    cr->n = sys->n, cr->nc = nc, cr->dt_s = dt;
    memcpy(cr->locked, locked, sizeof cr->locked);
    memcpy(cr->first, sys->first, sizeof cr->first);
    for (int k = 0; k < nc; k++) {
        cr->seg[k] = c[k].seg, cr->other_seg[k] = c[k].other_seg, cr->nnz[k] = sys->nnz[k];
        memcpy(cr->nz[k], sys->nz[k], sizeof cr->nz[k]);
    }
    cr->coeffs = *fc;
    memcpy(cr->H, sys->H, sizeof cr->H);
    memcpy(cr->Jn, sys->Jn, sizeof cr->Jn[0] * (size_t)nc);
    memcpy(cr->Jt, sys->Jt, sizeof cr->Jt[0] * (size_t)nc);
    memcpy(cr->L, L, sizeof cr->L);
}
