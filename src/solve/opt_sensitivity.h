/* opt_sensitivity.h: the one-muscle sensitivity sweep (docs/experiments.md, "sensitivity"): each muscle
 * alone through its activation range, the settled static posture at each step, and per DoF the muscles
 * that rotate it ranked by their slope. Reentrant (all state lives in the call). */
#ifndef HANDSIM_OPT_SENSITIVITY_H
#define HANDSIM_OPT_SENSITIVITY_H

#include "env.h"
#include "error.h"
#include "model.h"

/* Sensitivity analysis: each muscle alone (others at base), activation 0..1 in nsteps equal steps
 * (nsteps = 10 gives 0, 10, ..., 100 %); the settled posture at every step; per DoF the
 * rotation per increment of activation (mean slope, rad per unit activation) of every muscle.
 * A muscle whose posture does not converge at some step is lost (out->lost), not an error: the
 * others are still swept. HS_EINPUT only for bad arguments. */
struct sensitivity {
    int nsteps;
    double q_rad[MUS_COUNT][11][DOF_COUNT]; /* [muscle][step][dof] */
    double slope_rad[MUS_COUNT][DOF_COUNT]; /* (q at 100% - q at 0%) / 1.0 */
    int rank_pos[DOF_COUNT][MUS_COUNT];     /* rank (1 = most) among muscles that rotate DoF d
                                                 in the positive direction; 0 = not in that list */
    int rank_neg[DOF_COUNT][MUS_COUNT];     /* same, negative direction */
    /* a muscle whose static posture did not converge at some step, even by continuation from the
       step before: its sweep is lost (no figure of it holds) and, because every rank is among all the
       muscles, no rank is given (rank_pos, rank_neg all 0) */
    int lost[MUS_COUNT];
    double lost_act[MUS_COUNT], lost_residual_Nm[MUS_COUNT]; /* where, and the moment left */
    int nlost;
};
int opt_sensitivity(const struct hand_model *m, const struct environment *env, const double base_act[MUS_COUNT],
                    int nsteps, struct sensitivity *out, struct hs_error *err);

#endif
