/* exp_palmar.h: the specs of palmar_fixed and palmar_dynamic (exp_palmar.c). Read by
 * exp_X_read (validation, defaults, units), used by exp_X_run alone. */
#ifndef HANDSIM_EXP_PALMAR_H
#define HANDSIM_EXP_PALMAR_H

#include "experiment.h"

/* The thumb openers' activations (0..1, default 1: the protocol opens the thumb as far as they can). */
struct thumb_pose {
    double epb, apb;
};

/* What both palmar experiments read from the scene's root. */
struct palmar_setup {
    struct thumb_pose tp;
};

struct palmar_case {
    char name[64];
    const struct scene *sc;     /* the scene it was read from (for an error's file:line), and */
    int index;                  /* its place among the scene's cases */
    const struct hand_model *m; /* the case's hand */
    struct environment env;     /* the case's object: diameter, mass (and, dynamic: start, a free cylinder) */
    double act_max;             /* bound of FDS and FDP, 0.01..1 (default 1) */
    double ei_act;              /* palmar_dynamic: EI's activation that opens the finger, 0..1 (default 0) */
};

struct exp_palmar_fixed_spec {
    struct palmar_setup ps;
    int ncases;
    struct palmar_case c[SCENE_MAX_CASES];
};

struct exp_palmar_dynamic_spec {
    struct palmar_setup ps;
    double rest_speed_m_s; /* m/s: the object is at rest below this speed (default 0.5 cm/s) */
    double duration_s;     /* s: each grasp's run (default 2 s) */
    int ncases;
    struct palmar_case c[SCENE_MAX_CASES];
};

int exp_palmar_fixed_read(const struct exp_inputs *in, struct exp_palmar_fixed_spec *spec, struct hs_error *err);
int exp_palmar_fixed_run(const struct exp_palmar_fixed_spec *spec, const struct run_ctx *rc, struct hs_error *err);
int exp_palmar_dynamic_read(const struct exp_inputs *in, struct exp_palmar_dynamic_spec *spec, struct hs_error *err);
int exp_palmar_dynamic_run(const struct exp_palmar_dynamic_spec *spec, const struct run_ctx *rc, struct hs_error *err);

#endif
