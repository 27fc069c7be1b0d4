/* muscle.h: Hill-type muscle-tendon units (docs/model.md, "Muscle-tendon units"). Pure functions:
 * no ODE, no globals, no I/O. SI units throughout.
 *
 * Contractile element  F_m = A Km (L_m - L_ms) (1 + C dL_m/dt),  F_m >= 0,  Km = F0 b T_F
 * Tendon (series)      F_t = Kt (L_t - L_ts),                  F_t >= 0,  F_t = F_m
 * Path                 L_mt = L_m + L_t.
 * Only lengths relative to slack matter, so a unit is described by its excess length
 *     e = L_mt - L_ms - L_ts = x_m + x_t,   x_m = L_m - L_ms,  x_t = L_t - L_ts,
 * and at rest F = K e with K = A Km Kt / (A Km + Kt) (item 5 with dL_m/dt = 0).
 * Calibration (item 6): e0 = e at every joint 0 deg = F_iso (1/Km + 1/Kt), so that A = 1 and no
 * motion give exactly F_iso. The caller computes e(theta) = e0 - sum_i r_i theta_i (constant
 * moment arms) or e0 + L_line(theta) - L_line(0) (geometric muscles). */
#ifndef HANDSIM_MUSCLE_H
#define HANDSIM_MUSCLE_H

struct muscle_params {
    /* from the data files */
    double F0_N;             /* peak isometric force */
    double Fiso_N;           /* force at A = 1, all joints 0 deg (calibration target) */
    double a_per_s;          /* length-tension constant a */
    double b_per_m_s;        /* length-tension slope b, 1/(m s) */
    double C_s_per_m;        /* force-velocity constant, multiplies dL_m/dt in m/s */
    double firing_period_s;  /* motor-neuron firing period T_F (default 0.080) */
    double tendon_slack_m;   /* L_ts */
    double tendon_strain;    /* tendon strain at F0 (dimensionless), gives Kt */
    double fibre_length_m;   /* optimal fibre length (muscles/tendons.tsv), for the OpenSim export only
                                    (the length-tension law here does not use it); 0: the table gives none */
    double activation_tau_s; /* 1/p, 0.033 */
    /* derived by muscle_params_derive() */
    double Km_N_per_m; /* F0 b T_F */
    double Kt_N_per_m; /* F0 / (strain L_ts) */
    double e0_m;       /* excess length at 0 deg: F_iso (1/Km + 1/Kt) */
};

/* Fill the derived fields. Returns 0, or -1 when a parameter is not positive and finite. */
int muscle_params_derive(struct muscle_params *p);

/* Activation dynamics dA/dt = (alpha - A)/tau, exact for alpha constant over dt. */
double muscle_activation_step(double A, double alpha, double tau_s, double dt_s);

/* One time step of a unit whose path gives excess length e_m now. The muscle length is
 * advanced by backward Euler: x_m solves
 *     Kt (e - x_m) = A Km x_m (1 + C (x_m - xm_prev)/dt)      (a quadratic, solved in closed form)
 * which is item 5 with the muscle velocity (x_m - xm_prev)/dt; unconditionally stable.
 * No pushing: e <= 0, A = 0, or shortening so fast that 1 + C dL_m/dt <= 0, give F = 0 with the
 * tendon at slack (x_m = e). */
struct muscle_eval {
    double force_N;       /* F = F_t = F_m >= 0 */
    double xm_m;          /* new muscle stretch beyond slack (the state to keep) */
    double vm_m_per_s;    /* muscle velocity used, (x_m - xm_prev)/dt */
    double dF_de_N_per_m; /* dF/de at fixed xm_prev: the unit's stiffness within this step */
};
struct muscle_eval muscle_step(const struct muscle_params *p, double A, double e_m, double xm_prev_m, double dt_s);

/* Static force: F = K e (e > 0, else 0), K = A Km Kt/(A Km + Kt). *dF_de (may be NULL) = K or 0.
 * Also the muscle stretch at rest, x_m = F/(A Km) (e when A = 0), for initialising a run. */
double muscle_force_static(const struct muscle_params *p, double A, double e_m, double *dF_de);
double muscle_xm_static(const struct muscle_params *p, double A, double e_m);

#endif
