/* optimize.h: finding activations (MODEL.md, "Finding activations: optimization"). The only
 * module that includes <nlopt.h>.
 *
 * Position optimization (Eq. 3): minimise sum_j (T_j - Theta_j(alpha))^2 over target DoFs j, with
 * Theta(alpha) the static equilibrium posture under constant activations (statics.h).
 * Force optimization (Eq. 4): minimise (F_d - f(alpha))^2, f = the grip force against the object.
 * Bounds (Eq. 5): 0 <= alpha_i <= act_max for the muscles the task may use; every other muscle is
 * held at its base activation (e.g. APL abducting the thumb out of the way). */
#ifndef HANDSIM_OPTIMIZE_H
#define HANDSIM_OPTIMIZE_H

#include "env.h"
#include "error.h"
#include "model.h"

enum opt_kind { OPT_POSITION, OPT_FORCE };

struct opt_task {
    enum opt_kind kind;
    const struct hand_model *m;
    const struct environment *env;   /* the object (NULL or ENV_NONE: free motion) */
    int nfree;                       /* the muscles the optimizer may activate */
    int free_muscle[MUS_COUNT];      /* enum hs_muscle */
    double act_max;                  /* upper bound on each of them, (0, 1] */
    double base_act[MUS_COUNT];      /* activations of all other muscles, held fixed */
    /* position */
    int target[DOF_COUNT];           /* 1: DoF j is in the objective */
    double target_rad[DOF_COUNT];
    /* force */
    double target_force_N;
    unsigned force_pad_mask;         /* pads whose normal forces make f (bit 1 << pad); 0: the index's
                                        pads IPP, IMP, IDP (the grip force) */
    int stable_dof_set;              /* 1: a posture that leaves the physiological range of
                                        stable_dof (e.g. a hyperextending IP) is refused */
    int stable_dof;
    /* search */
    int nstarts;                     /* seeded multistart (>= 1); default 8 */
    unsigned seed;                   /* same seed, same answer */
    double quality_tol;              /* solutions within this of the best objective count as "the
                                        same quality" (deg^2 for position, N^2 for force) */
    void (*progress)(void *ctx, int evaluations, double best_objective);
    void *progress_ctx;
};

struct opt_result {
    double act[MUS_COUNT];           /* all 15: free ones optimised, the rest at base */
    double objective;                /* deg^2 (position) or N^2 (force), at act */
    double q_rad[DOF_COUNT];         /* the static posture at act */
    double force_N;                  /* grip force at act */
    int evaluations;
    int alternatives;                /* distinct solutions of about the same quality, beyond the one
                                        reported (0: unique as far as the starts found) */
    double alternative_spread;       /* largest max-norm distance between them, activation fraction */
    int converged;                   /* 1 if the best start's local search met its tolerances */
};

int opt_solve(const struct opt_task *t, struct opt_result *r, struct hs_error *err);

/* Sensitivity analysis: each muscle alone (others at base), activation 0..1 in nsteps equal steps
 * (nsteps = 10 gives 0, 10, ..., 100 %); the settled posture at every step; per DoF the
 * rotation per increment of activation (mean slope, rad per unit activation) of every muscle. */
struct sensitivity {
    int nsteps;
    double q_rad[MUS_COUNT][11][DOF_COUNT];   /* [muscle][step][dof] */
    double slope_rad[MUS_COUNT][DOF_COUNT];   /* (q at 100% - q at 0%) / 1.0 */
    int rank_pos[DOF_COUNT][MUS_COUNT];       /* rank (1 = most) among muscles that rotate DoF d
                                                 in the positive direction; 0 = not in that list */
    int rank_neg[DOF_COUNT][MUS_COUNT];       /* same, negative direction */
};
int opt_sensitivity(const struct hand_model *m, const struct environment *env, const double base_act[MUS_COUNT],
                    int nsteps, struct sensitivity *out, struct hs_error *err);

#endif
