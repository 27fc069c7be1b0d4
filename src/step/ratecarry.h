/* ratecarry.h: the factor of a step's last full Newton solve, kept for the next step's start.
 *
 * rate_newton starts each step's iteration from a point near its solution. Without a carried
 * factor that point is the secant step (a full solve: the matrix assembled and factored). With
 * one, it is a chord step from the step's starting velocities u0 on the previous step's last
 * factor M' (two substitutions):
 *   u_start = u0 + M'^-1 (b - A u0),
 * A and b the step's own system linearised at u0 (newton_coefficients). Only a start: the step's
 * result is still the iteration's, confirmed on the step's own factors as without a carry.
 * The carry is taken only where the structure is the same (the same velocities, the same DoFs
 * locked, the same contacts on the same segments in the same order with the same non-zero
 * columns, the same envelope and dt) and where the matrix it stands for is close to the step's:
 * H and each contact's Jacobian changed by at most RATE_CARRY_THETA (rate_carry_fits), and the
 * laws' tangents at u0 within chord_close's bound (ratestep.c). Anything else: the secant start.
 * It is state, carried from step to step: struct sim holds it and sim_saved saves it with the
 * rest, so that a restored run resumes bit for bit. */
#ifndef HANDSIM_RATECARRY_H
#define HANDSIM_RATECARRY_H

#include "env.h"
#include "implicit.h"

/* one entry per contact rate_newton can see (ratestep.h's RATE_MAX_CONTACTS is the same) */
#define RATE_CARRY_CONTACTS ENV_MAX_CONTACTS

/* The laws' tangent coefficients that enter the step's matrix (implicit.h: dt K, dt k J_n^T J_n,
 * dt J_t^T D J_t, D = c I + c_dir dir dir^T), as a solve was made with them. */
struct rate_factor_coeffs {
    double K[IMPLICIT_NU], k[RATE_CARRY_CONTACTS], c[RATE_CARRY_CONTACTS], c_dir[RATE_CARRY_CONTACTS];
    double dir[RATE_CARRY_CONTACTS][3];
    /* for a factor carried from the last step (ratestep.c, carried_start): the carried chord step's
     * squared length in H's diagonal metric, sum H_ii du_i^2, against which the next chord on it
     * measures its contraction; 0 for a factor made in this step */
    double carried_step2;
};

struct rate_carry {
    int valid; /* 0: none (a run's start, a failed solve, a scheme that does not carry one) */
    int n, nc;
    double dt_s;
    int locked[DOF_COUNT], first[IMPLICIT_NU];
    int seg[RATE_CARRY_CONTACTS], other_seg[RATE_CARRY_CONTACTS];
    int nnz[RATE_CARRY_CONTACTS], nz[RATE_CARRY_CONTACTS][IMPLICIT_NU];
    struct rate_factor_coeffs coeffs;
    double H[IMPLICIT_NU][IMPLICIT_NU]; /* lower triangle within hfirst, as implicit_prepare made it */
    double Jn[RATE_CARRY_CONTACTS][IMPLICIT_NU], Jt[RATE_CARRY_CONTACTS][2][IMPLICIT_NU]; /* at nz only */
    double L[IMPLICIT_NU][IMPLICIT_NU]; /* the Cholesky factor (implicit_out.L) */
};

/* Whether the carry can start the step of system sys (contacts c, DoFs locked, step dt): the same
 * structure, and H and the contacts' Jacobians each within RATE_CARRY_THETA of the carried ones
 * (ratecarry.c gives the measures). The laws' coefficients are the caller's to compare. */
int rate_carry_fits(const struct rate_carry *cr, const struct implicit_system *sys, const int locked[DOF_COUNT],
                    const struct implicit_contact *c, double dt);

/* Keep the factor L of the solve made on sys with coefficients fc for the next step. */
void rate_carry_keep(struct rate_carry *cr, const struct implicit_system *sys, const int locked[DOF_COUNT],
                     const struct implicit_contact *c, double dt, const struct rate_factor_coeffs *fc,
                     const double L[IMPLICIT_NU][IMPLICIT_NU]);

#endif
