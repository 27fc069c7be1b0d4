/* experiment.h: running a scene's cases and gathering the reported quantities
 * (docs/experiments.md). Data flows one way: the scene (scene.h) -> the inputs every experiment
 * shares (the models, loaded once) -> the experiment's spec (exp_X_read in exp_*.c, declared in
 * exp_*.h: every key validated, defaults and units resolved) -> its run (exp_X_run: computes
 * from the spec alone). `handsim check` is the reading without the run. This header is what the
 * experiments share: the run options, the inputs, the readers' checks, the dynamic-run helper
 * with its trajectory, progress, wall clock limit and frame hook, and the registry. */
#ifndef HANDSIM_EXPERIMENT_H
#define HANDSIM_EXPERIMENT_H

#include <stdatomic.h>
#include "output.h"
#include "scene.h"
#include "sim.h"

struct sim;
struct picture;

/* A frame hook: called at the frame rate of simulated time during dynamic runs (index 1, 2, ...),
 * and once with index 0 for the final posture of static cases (run_still). main() supplies it when
 * --frames is given; the core never includes the renderer. */
struct frame_hook {
    int (*frame)(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n);
    void *ctx;
    double fps;
    double at_s; /* s; >= 0: one frame only, at the first step with t >= at_s (fps unused);
                                    < 0: frames at fps */
    /* NULL, or called once by experiment_run, after the scene is read and before the first frame, with
     * what the experiment's pictures show (picture.h: view, headline figures, each case's target), so
     * the renderer is handed them instead of knowing experiments. Its own context: a hook that wraps
     * frame and ctx keeps it. */
    void (*picture)(void *picture_ctx, const struct picture *pic);
    void *picture_ctx;
};

struct run_opts {
    const char *only_case; /* --case NAME, or NULL */
    double dt_s;           /* s; --dt, or 0: the scene's time_step_ms */
    int quiet;
    double wall_limit_s;      /* s; --wall-limit, or 0: the scene's wall_limit_s */
    struct frame_hook frames; /* frame == NULL: no frames */
    const atomic_int *cancel; /* NULL, or set (by another thread or a signal handler) to stop the run:
                                    run_dynamic's steps and the optimizer's evaluations poll it and end
                                    with HS_ECANCELLED */
};

/* What every experiment's run needs besides its own spec, resolved from the scene and the run
 * options once, before any experiment reads its keys. */
struct exp_common {
    char scene_name[64];   /* the scene file's base name: progress labels */
    char title[256];       /* table.md's title */
    double dt_s;           /* s: the time step (--dt, else time_step_ms) */
    int second_order;      /* 1: the scene's integrator is SIM_SECOND_ORDER's (run_dynamic) */
    double wall_limit_s;   /* s: wall-clock limit of the dynamic runs (--wall-limit, else the scene's); 0: none */
    int want_trajectory;   /* 1: dynamic runs record trajectory files */
    double traj_rate_hz;   /* trajectory rows per simulated second */
    unsigned traj_formats; /* TRAJ_CSV | TRAJ_MOT | TRAJ_STO (output.h) */
};

/* What an experiment's spec is read from: the scene, the run's common settings, and the hand
 * models and objects of the scene and of each case, loaded once (exp_inputs_read). A case that
 * changes none of the hand's keys shares the scene's model. */
struct exp_inputs {
    const struct scene *sc;
    struct exp_common com;
    const struct hand_model *hand;                       /* the scene's hand */
    const struct hand_model *case_hand[SCENE_MAX_CASES]; /* case c's hand */
    struct environment case_object[SCENE_MAX_CASES];     /* case c's object: the scene's, the case's merged over */
    struct hand_model *models;                           /* owned storage of the above */
};

/* The inputs of sc's experiment under the run options opt: the common settings, then the scene's
 * hand and each case's hand and object (errors as a run gives them). Free with exp_inputs_free. */
int exp_inputs_read(const struct scene *sc, const struct run_opts *opt, struct exp_inputs *in, struct hs_error *err);
void exp_inputs_free(struct exp_inputs *in);

/* What an experiment's run computes with, besides its spec: no scene, no key. */
struct run_ctx {
    const struct exp_common *com;
    const struct run_opts *opt;
    struct out *out;
    double wall_start_s; /* s: CLOCK_MONOTONIC when the run began */
    char *unconverged;   /* [unconverged_size]: this run's cases whose optimization is not converged,
                                    comma-separated (report_certificate); the run's own, like out */
    size_t unconverged_size;
    struct hs_error *lost; /* the last case lost (lost.h), status 0 while none: a run whose every case
                                    was lost reports nothing, and ends with this error */
};

/* Run the scene's experiment into out: experiment_read, then the experiment's run. */
int experiment_run(const struct scene *sc, const struct run_opts *opt, struct out *out, struct hs_error *err);
/* Read the scene's experiment as a run would (every key, every model), computing nothing:
 * `handsim check`. HS_OK or the error run would give. */
int experiment_check(const struct scene *sc, const struct run_opts *opt, struct hs_error *err);
/* The same, and the number of cases the run would make into *ncases (the scene's cases, or those an
 * experiment makes itself: lateral_pinch's 2 x fusion angles + 2, isometric's muscles ...). */
int experiment_check_cases(const struct scene *sc, const struct run_opts *opt, int *ncases, struct hs_error *err);
/* What the scene's pictures show (picture.h), from its experiment's spec read as a run would read
 * it: what experiment_run hands the frame hook's picture callback. HS_OK or the error a run gives. */
int experiment_picture(const struct scene *sc, const struct run_opts *opt, struct picture *out, struct hs_error *err);
/* NULL-terminated list of experiment names, and a one-line description of each. */
extern const char *const experiment_names[];
const char *experiment_describe(const char *name);
/* Does the scene have a case of this name (for --case)? */
int experiment_has_case(const struct scene *sc, const char *name);

/* ---- shared by the readers ----------------------------------------------------------------- */

/* The root keys every scene may hold, to build a reader's allowed list. */
extern const char *const experiment_root_keys[];
int check_root_keys(const struct exp_inputs *in, const char *const *extra, struct hs_error *err);
int check_case_keys(const struct exp_inputs *in, int c, const char *const *extra, struct hs_error *err);
/* No object key is silently ignored: refuse, at its line, every key of the scene's object and of each
 * case's object that the experiment does not read. used(kind): the keys it reads for an object of that
 * kind (NULL: it has no object, and an object group is refused whole); who: the experiment; why: what
 * it does instead (said in the message). */
int check_object_keys(const struct exp_inputs *in, const char *const *(*used)(enum env_kind kind), const char *who,
                      const char *why, struct hs_error *err);
const char *const *object_keys_none(enum env_kind kind); /* no object */
const char *const *object_keys_any(enum env_kind kind);  /* every key that kind has (simulate) */
/* The scene's duration_s, or dflt_s when the scene gives none (s). */
double scene_duration_or(const struct exp_inputs *in, double dflt_s);

/* Input checks a reader makes (so that `handsim check` refuses what `handsim run` would): the
 * run's duration holds at least one time step (a step longer than the run would take none and
 * report the starting posture as the result); the starting posture lies within every joint's
 * hard stops (outside them the first step slams into a stop and fails numerically). group: the
 * scene group whose line an error names (NULL: the root); key: the key that set the value.
 * HS_EINPUT naming the scene file and line. */
int check_duration(const struct exp_inputs *in, const void *group, double duration_s, struct hs_error *err);
int check_posture(const struct exp_inputs *in, const void *group, const char *key, const struct hand_model *m,
                  const double q_rad[DOF_COUNT], struct hs_error *err);

/* model_load of spec (the scene's hand, or case c's), an error of one of its surgeries placed at
 * that surgery's line in the scene (scene_locate_surgery). */
int load_scene_model(const struct scene *sc, int c, const struct model_spec *spec, struct hand_model *m,
                     struct hs_error *err);

/* ---- shared by the runs -------------------------------------------------------------------- */

/* Should the case of this name run (--case)? */
int run_wants(const struct run_ctx *rc, const char *case_name);

/* Lateral pinch (exp_lateral.c): the named activation patterns of docs/experiments.md (AdP alone, FPL
 * alone, the alternative), and the force optimization of its optimized case (Eq. 4 toward an
 * unreachable force on the thumb's distal pad, a stable IP, the named patterns as starts). */
#define LP_NAMED 3
struct opt_task;
struct environment;
void lateral_named_patterns(double named[LP_NAMED][MUS_COUNT]);
void lateral_opt_task(struct opt_task *t, const struct hand_model *m, const struct environment *env, int nfree,
                      const int *free_muscle, int nstarts, unsigned seed);

/* The optimizer's convergence certificate of an optimized case (exp_optim.c): reports converged,
 * optima and optima_spread (in spread_unit); a case that is not converged is named on stderr and
 * appended to table.md's note (title and note as given to out_set_table_text). */
struct opt_result;
int report_certificate(const struct run_ctx *rc, const char *title, const char *note, const char *case_name,
                       const struct opt_result *res, const char *spread_unit, struct hs_error *err);

/* Activation schedule: alpha(t) for every muscle; NULL alpha_fn holds the initial values. */
typedef void (*alpha_fn)(void *ctx, double t_s, double alpha[MUS_COUNT]);

/* Run sim for duration_s (the step is rc->com->dt_s), recording a trajectory (when the scene asks and
 * record != 0) under case_name (NULL for an experiment that has a single run: trajectory.csv), calling the frame hook, showing progress, honouring the wall
 * clock limit (HS_ENUMERIC "wall-clock limit reached at t = ..."). stop (may be NULL) ends the run
 * early when it returns 1. */
int run_dynamic(const struct run_ctx *rc, struct sim *sim, const char *case_name, double duration_s, alpha_fn schedule,
                void *sched_ctx, int (*stop)(void *ctx, const struct sim *sim), int record, struct hs_error *err);

/* A still of a static case's final posture: a struct sim at q_rad with activations act (steady),
 * the pad forces of that posture against env, handed to the frame hook once with index 0. Does
 * nothing (HS_OK) when there is no frame hook. */
int run_still(const struct run_ctx *rc, const struct hand_model *m, const struct environment *env,
              const double q_rad[DOF_COUNT], const double act[MUS_COUNT], const char *case_name, struct hs_error *err);

/* Report helpers: out_result with the runner's case and unit. */
int report(const struct run_ctx *rc, const char *case_name, const char *quantity, double value, const char *unit,
           struct hs_error *err);

/* The cylinder of case c (-1: the scene's object) must not start inside the palm, which the dynamics
 * has no body for: deeper than ENV_PALM_TOUCH_M is an input error naming the position key that frees it
 * soonest (env.h, env_palm_box). Objects other than cylinders pass. */
int exp_check_outside_palm(const struct scene *sc, int c, const struct hand_model *m, const struct environment *env,
                           struct hs_error *err);

#endif
