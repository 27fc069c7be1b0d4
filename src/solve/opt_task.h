/* opt_task.h: the hand as an optimization problem (docs/model.md, "Finding activations: the optimizer").
 *
 * Position optimization (Eq. 3): minimise sum_j (T_j - Theta_j(alpha))^2 over target DoFs j, with
 * Theta(alpha) the static equilibrium posture under constant activations (statics.h).
 * Force optimization (Eq. 4): minimise (F_d - f(alpha))^2, f = the grip force against the object.
 * Bounds (Eq. 5): 0 <= alpha_i <= act_max for the muscles the task may use; every other muscle is
 * held at its base activation (e.g. APL abducting the thumb out of the way).
 * Constraints (never folded into the objective): every DoF that is not fused stays off its hard
 * stops; the DoFs of range_dof_mask stay within their physiological range (e.g. a stable thumb IP);
 * in a force task every pad of the force stays in contact. A pattern that violates one is
 * infeasible and is never reported. The evaluation is described in opt_task.c, the search in
 * opt_global.c. Reentrant: a task's state lives in the call, so two tasks may be solved at once in
 * two threads (each with its own task; the model and the object are only read). */
#ifndef HANDSIM_OPT_TASK_H
#define HANDSIM_OPT_TASK_H

#include <stdatomic.h>
#include "env.h"
#include "error.h"
#include "model.h"
#include "opt_global.h"
#include "statics.h"

enum opt_kind { OPT_POSITION, OPT_FORCE };

struct opt_task { /* start from opt_task_default(kind) */
    enum opt_kind kind;
    const struct hand_model *m;
    const struct environment *env; /* the object (NULL or ENV_NONE: free motion) */
    int nfree;                     /* the muscles the optimizer may activate */
    int free_muscle[MUS_COUNT];    /* enum hs_muscle */
    double act_max;                /* upper bound on each of them, (0, 1] */
    double base_act[MUS_COUNT];    /* activations of all other muscles, held fixed */
    /* position */
    int target[DOF_COUNT]; /* 1: DoF j is in the objective */
    double target_rad[DOF_COUNT];
    /* force */
    double target_force_N;
    unsigned force_pad_mask;     /* pads whose normal forces make f (bit 1 << pad); default the
                                        index's pads IPP, IMP, IDP (the grip force) */
    unsigned range_dof_mask;     /* bit 1 << dof: that DoF must stay within its physiological
                                        range (rom_min..rom_max; e.g. IP_flex: a stable IP) */
    unsigned stop_free_dof_mask; /* bit 1 << dof: that DoF's hard stops do not constrain the
                                        search. Only for a DoF the search cannot move (no free
                                        muscle crosses its digit, nothing couples the digits): its
                                        posture is the same at every point, so a stop it rests on
                                        would make every pattern infeasible for a reason outside
                                        the task (exp_finger: the thumb held aside by APL) */
    /* search */
    int nstarts;   /* Sobol starts (1..256; default 8); the certificate runs as
                                        many again */
    unsigned seed; /* kept for scene compatibility: the starts are deterministic
                                        (Sobol), so it no longer changes the answer */
    int nextra;    /* further starts, full activation vectors (only the free
                                        muscles are read, clamped to [0, act_max]): named
                                        patterns, the previous case's optimum */
    double extra_start[OPT_MAX_EXTRA][MUS_COUNT];
    double quality_tol; /* solutions within this of the best objective count as "the
                                        same quality" (deg^2 for position, N^2 for force) */
    int position_only;  /* 1: the seed paper's Eq. 3 alone, the position error, with no
                                        effort term and no minimum-effort stage (the answer is the
                                        best stage-1 optimum); 0 (default): the effort tie-break */
    void (*progress)(void *ctx, int evaluations, double best_objective);
    void *progress_ctx;
    const atomic_int *cancel; /* NULL, or set to stop: the remaining evaluations fail at once (no
                                        statics) and opt_solve returns HS_ECANCELLED */
};

struct opt_result {
    double act[MUS_COUNT];   /* all 15: free ones optimised, the rest at base (each at most its
                                        cap in the model, model_activation: what the statics used) */
    double objective;        /* deg^2 (position) or N^2 (force), at act */
    double q_rad[DOF_COUNT]; /* the static posture at act */
    double force_N;          /* grip force at act */
    int evaluations;
    int alternatives;          /* distinct solutions of about the same quality, beyond the one
                                        reported (0: unique as far as the starts found) */
    double alternative_spread; /* largest max-norm distance between them, activation fraction */
    /* convergence certificate */
    int converged;           /* 1: doubling the starts changed the optimum by < 1 % (force:
                                        of the force; position: of the objective, or by less than
                                        quality_tol) */
    double figure;           /* the stage-1 optimum with all starts: force N (force) or
                                        objective deg^2 (position) */
    double figure_half;      /* ... with the first half of the starts */
    int optima;              /* distinct feasible local optima the starts reached */
    double optima_spread;    /* largest - smallest of their force (N) or objective (deg^2) */
    double total_act_stage1; /* sum of the free activations at the stage-1 optimum */
    double total_act;        /* ... at the reported (minimum-effort) answer */
    int starts_run;          /* local searches run (both halves, every kind of start) */
};

/* The defaults of a task of this kind, to be changed field by field (nothing is "0 means default"):
 * no model, no object, no free muscle, act_max 1, every base activation 0, no target, the grip
 * (the index pads) as the force, 8 starts, seed 1, quality_tol 0.05 deg^2 (position) or 1e-4 N^2
 * (force). */
struct opt_task opt_task_default(enum opt_kind kind);

int opt_solve(const struct opt_task *t, struct opt_result *r, struct hs_error *err);

/* The task's objective (deg^2 or N^2) at the activations act (all 15), from the static posture
 * solved from q0 (NULL: the zero posture); NAN when that solve does not converge. q_out (may be
 * NULL) gets the posture. For the parallel-muscle report (exp_optim.c). */
double opt_objective_at(const struct opt_task *t, const double act[MUS_COUNT], const double q0[DOF_COUNT],
                        double q_out[DOF_COUNT]);

/* A static solve from q0 (statics_solve); 1 if it converged to a finite posture. The step every
 * evaluation of a task and of the sensitivity sweep is made of. */
int opt_statics_from(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                     const double q0[DOF_COUNT], struct static_result *sr);

#endif
