/* exp_optim.h: the specs of the experiments built on the optimizer (exp_optim.c): sensitivity and
 * finger. Read by exp_X_read (validation, defaults, units), used by exp_X_run alone. */
#ifndef HANDSIM_EXP_OPTIM_H
#define HANDSIM_EXP_OPTIM_H

#include "experiment.h"
#include "optimize.h"

struct exp_sensitivity_spec {
    const struct hand_model *m; /* the scene's hand */
    int steps;                  /* activation increments from 0 to 100 % (1..10, default 10) */
};

int exp_sensitivity_read(const struct exp_inputs *in, struct exp_sensitivity_spec *spec, struct hs_error *err);
int exp_sensitivity_run(const struct exp_sensitivity_spec *spec, const struct run_ctx *rc, struct hs_error *err);

/* One finger case: a position optimization toward its target posture. task holds all of the
 * optimization the scene sets (model, muscles and their bound, the APL's fixed activation, the
 * target in rad, starts, seed, quality_tol in deg^2); the run adds the object (none), the
 * previous case's optimum as a start and the progress hook. */
struct exp_finger_case {
    char name[64];
    struct opt_task task;
};

#define FINGER_CONFIRM_S 3.0 /* s: the dynamic run that confirms each optimum settles there */

struct exp_finger_spec {
    int ncases;
    struct exp_finger_case c[SCENE_MAX_CASES];
};

int exp_finger_read(const struct exp_inputs *in, struct exp_finger_spec *spec, struct hs_error *err);
int exp_finger_run(const struct exp_finger_spec *spec, const struct run_ctx *rc, struct hs_error *err);
/* Each case's target posture as the reader parsed it (target_deg), for its pictures' ghost and caption
 * (picture.h): out->target[c] for every case c of spec. */
struct picture;
void exp_finger_targets(const struct exp_finger_spec *spec, struct picture *out);

#endif
