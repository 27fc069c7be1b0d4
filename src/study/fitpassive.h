/* fitpassive.h: fitting the passive-moment law (passive.h) of one joint to a measured loop.
 *
 * Data: CSV rows "time_s, angle_deg, moment_Nm" (format in fitpassive.c and docs/fit-passive.md); one or more
 * recordings, separated by a blank line, e.g. the same loop at several speeds. The joint speed at each
 * sample is the slope of the parabola through it and its neighbours within its recording (a central
 * difference inside, second order at the ends).
 *
 * The fitted law is the one scenes/hand/passive.tsv holds, with the loop of scenes/hand/passive.md:
 * both branches share the rates q_ext, q_flex; the mean branch has scales K_ext, K_flex; the loop is
 * set by one fraction h of the softer side's slope at rest, s = h min(K_flex q_flex, K_ext q_ext):
 *   load   k_flex = K_flex + s/q_flex,  k_ext = K_ext - s/q_ext
 *   unload k_flex = K_flex - s/q_flex,  k_ext = K_ext + s/q_ext.
 * Why only one loop parameter: both branches vanish at the rest angle, so M_l <= M_u on both sides
 * of it needs equal slopes of the two branches there; with shared rates that leaves exactly this
 * family. 0 <= h <= 1 keeps every k >= 0 and M_l <= M_u at every angle (passive.md, "Loop").
 * Fitted: rest angle, K_ext, q_ext, K_flex, q_flex, h, the rate exponent r and the viscous B.
 * Fixed: v_unit = 1 rad/s (a change of v_unit only rescales h g, so it cannot be fitted apart from
 * h) and v_lin = FP_V_LIN_RAD_S (the numerical core of g, visco.h), as in passive.tsv. */
#ifndef HANDSIM_FITPASSIVE_H
#define HANDSIM_FITPASSIVE_H

#include "error.h"
#include "passive.h"
#include <stdio.h>

#define FP_V_UNIT_RAD_S 1.0
#define FP_V_LIN_RAD_S 0.05
#define FP_MIN_SAMPLES 40      /* 5 per fitted parameter */
#define FP_MIN_PER_RECORDING 3 /* a central difference needs neighbours */

struct fp_sample {
    double t_s, theta_rad, moment_Nm;
    double omega_rad_s; /* joint speed from the angles (above) */
    int line;           /* line in the data file */
    int rec;            /* recording, 0-based */
};

struct fp_data {
    char path[512];
    int n, nrec;
    struct fp_sample *s; /* [n], recordings one after the other */
};

/* Read a data file. Bad input (a row without 3 numbers, a non-finite value, time not increasing
 * within a recording, a recording under FP_MIN_PER_RECORDING samples, fewer than FP_MIN_SAMPLES in
 * all, no flexing or no extending motion) is HS_EINPUT naming file:line. fp_data_free accepts a
 * zeroed struct. */
int fp_data_read(const char *path, struct fp_data *d, struct hs_error *err);
void fp_data_free(struct fp_data *d);

enum fp_par { FP_REST, FP_K_EXT, FP_Q_EXT, FP_K_FLEX, FP_Q_FLEX, FP_H, FP_R, FP_B, FP_NPAR };
extern const char *const fp_par_name[FP_NPAR]; /* "rest_deg", ... with the unit of fp_par_value */

/* The law's parameters from the fitted vector (rest in rad; SI). */
void fp_params(const double x[FP_NPAR], struct passive_params *p);
/* ... and back: the vector of a parameter set that has the passive.md loop (shared rates). */
void fp_vector(const struct passive_params *p, double x[FP_NPAR]);
/* A parameter in the unit of fp_par_name (rest in deg). */
double fp_par_value(int i, double x_i);

enum fp_status { FP_FREE, FP_AT_BOUND, FP_UNDETERMINED };
struct fp_fit {
    double x[FP_NPAR];                 /* the least-squares estimate (rest in rad) */
    double y[FP_NPAR];                 /* the same in the search variables (fitpassive.c) */
    double ylo[FP_NPAR], yhi[FP_NPAR]; /* the box they were searched in */
    double se[FP_NPAR];                /* standard error from the curvature (0 unless FP_FREE) */
    enum fp_status status[FP_NPAR];
    struct passive_params p;
    double rms_Nm;     /* root mean square residual */
    double max_abs_Nm; /* largest |residual| */
    int n, dof;        /* samples, and samples - free parameters */
    int evaluations, starts, starts_agree;
};

/* Least squares (optimize.h, opt_least_squares) of the law to the data, then the standard errors
 * from the curvature (fitpassive.c). HS_ENUMERIC when the fit cannot be evaluated or its curvature is
 * singular (the data do not determine the parameters); err names the data file. */
int fp_fit(const struct fp_data *d, struct fp_fit *f, struct hs_error *err);

/* The moment the fitted law predicts at sample i. */
double fp_predict(const struct fp_fit *f, const struct fp_sample *s);

/* A synthetic loop from a known law, for tests and the shipped example: for each period in periods_s
 * (n_periods of them), cycles full cycles of theta(t) = mid - A cos(2 pi t / T) over 5..95 % of
 * [min_rad, max_rad], sampled at rate_hz, the moment from passive_moment at the exact speed, plus
 * Gaussian noise of standard deviation noise_Nm (deterministic generator: seed). One recording per
 * period. Written as a data file with a comment header. */
int fp_synthesize(FILE *out, const struct passive_params *p, const struct passive_range *rom, const double *periods_s,
                  int n_periods, int cycles, double rate_hz, double noise_Nm, unsigned long seed);

/* The passive.tsv row of a fit (the column header first when header is 1), and the equivalent
 * passive_recipe.tsv row as a comment; rest_deg, k and q to 7 significant digits as
 * scripts/passive-table writes them. The row as written is read back and checked like the loader
 * (k >= 0, q > 0, 0 <= r < 1, B >= 0, rest inside the range, M_l <= M_u over it): HS_ENUMERIC if not. */
int fp_write_row(FILE *out, const struct fp_fit *f, const char *level, const char *dof, const struct passive_range *rom,
                 const char *source, struct hs_error *err);

/* The command `handsim fit-passive` (cmd_fitpassive.c): arguments after the command word. Returns 0,
 * or the exit status (2 bad input, 3 numerical failure) with err filled for main to print. */
int fitpassive_main(int argc, char **argv, struct hs_error *err);

#endif
