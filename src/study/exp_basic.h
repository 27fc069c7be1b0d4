/* exp_basic.h: the specs of the experiments that need no optimizer (exp_basic.c): simulate,
 * isometric and darling_cole. Every field in SI units or as its name says; read by exp_X_read
 * from the scene (all validation, defaults and unit conversion there), used by exp_X_run alone. */
#ifndef HANDSIM_EXP_BASIC_H
#define HANDSIM_EXP_BASIC_H

#include "excitation.h"
#include "experiment.h"

/* An activation schedule: piecewise linear in time, held beyond the ends. */
#define MAX_KNOTS 64
struct schedule {
    int n[MUS_COUNT];                 /* knots per muscle; 0 = held at its initial value */
    double t_s[MUS_COUNT][MAX_KNOTS]; /* s: knot times, increasing */
    double a[MUS_COUNT][MAX_KNOTS];   /* activation at each knot, 0..1 */
};

/* One dynamic run of simulate: a case, or the scene itself when it has no cases. */
struct exp_simulate_case {
    char name[64];              /* the case name in results.tsv ("run" for a scene without cases) */
    int own_trajectory;         /* 1: trajectory_<name>.* (a scene of several cases); 0: trajectory.* */
    const struct hand_model *m; /* the case's hand (exp_inputs) */
    struct environment env;     /* the case's object */
    struct schedule S;          /* the activations lists, the case's knots over the scene's */
    struct excitation E;        /* excitation_file, owned (ncols 0: none); drives the muscles it names */
    double q0_rad[DOF_COUNT];   /* rad: starting posture (initial_deg), within the stops */
    double duration_s;          /* s: the run's length (default 1 s), at least one time step */
};

struct exp_simulate_spec {
    int from_cases; /* 1: the scene's cases (--case picks); 0: the scene's one run */
    int ncases;
    struct exp_simulate_case c[SCENE_MAX_CASES];
};

int exp_simulate_read(const struct exp_inputs *in, struct exp_simulate_spec *spec, struct hs_error *err);
int exp_simulate_run(const struct exp_simulate_spec *spec, const struct run_ctx *rc, struct hs_error *err);
void exp_simulate_free(struct exp_simulate_spec *spec);

struct exp_isometric_spec {
    const struct hand_model *m; /* the scene's hand; every joint is fused at 0 deg for the solves */
};

int exp_isometric_read(const struct exp_inputs *in, struct exp_isometric_spec *spec, struct hs_error *err);
int exp_isometric_run(const struct exp_isometric_spec *spec, const struct run_ctx *rc, struct hs_error *err);

struct exp_darling_cole_spec {
    const struct hand_model *m; /* the scene's hand */
    double duration_s;          /* s: the run after the FDS step (default 0.3 s) */
};

int exp_darling_cole_read(const struct exp_inputs *in, struct exp_darling_cole_spec *spec, struct hs_error *err);
int exp_darling_cole_run(const struct exp_darling_cole_spec *spec, const struct run_ctx *rc, struct hs_error *err);

#endif
