/* scheme2.c: the second-order step, SIM_SECOND_ORDER (scene key integrator = "extrapolated_euler";
 * docs/model.md, "Second-order step").
 *
 * The first-order step S(y, dt) is the default's: the stiff laws linearised and solved by backward
 * Euler in joint space with their rate terms at the end of the step (sim_step_first_order), ODE's
 * step for the joints, gravity and the rest. The second-order step is its Richardson extrapolation,
 *     y_{n+1} = 2 S(S(y_n, h/2), h/2) - S(y_n, h),
 * on the integrated state y = (angles, rates, activations, muscle stretches, the free object's
 * body). S's error is C h^2 per step, the two half steps make C h^2 / 2, so the combination cancels
 * it and leaves O(h^3) per step. Why this and not an SDIRK: S also evaluates some terms at the
 * start of its step (H, the moment arms, gravity, ODE's gyroscopic terms); a chain of stages
 * S(y~, c h) that only restarts from extrapolated states (SDIRK2, TR-BDF2) is second order for the
 * implicit terms but first order for those, and measured first order (docs/model.md). Stability:
 * on y' = lambda y, R(z) = 2/(1 - z/2)^2 - 1/(1 - z), |R| <= 1 on the left half plane and R -> 0
 * as z -> -infinity (L-stable), so the stiff pads and passive exponentials are damped as by S.
 * Positions: inside each stage the angles move in joint space, q = q0 + dt qd_new (what ODE's
 * position update means, without the drift off the joints' constraints that ODE's Cartesian update
 * leaves and its error reduction then pushes back at a rate per step, not per second, which no
 * combination of steps cancels), and the segments are placed there (dyn_set_posture).
 * Activation is exact in every stage (the input held over the step), so also in the combination.
 * Nothing is kept between steps: a saved state resumes as with backward Euler. */
#include "dynamics.h"
#include "sim.h"
#include <math.h>
#include <string.h>

/* y = base + c (other - base) on every integrated quantity; the derived outputs (forces, moments,
 * the pads' record) are base's. */
static void combine(struct sim_saved *y, const struct sim_saved *base, double c, const struct sim_saved *other)
{
    *y = *base;
    struct hand_state *s = &y->s;
    const struct hand_state *a = &base->s, *b = &other->s;
    for (int d = 0; d < DOF_COUNT; d++) {
        s->q_rad[d] = a->q_rad[d] + c * (b->q_rad[d] - a->q_rad[d]);
        s->qd_rad_s[d] = a->qd_rad_s[d] + c * (b->qd_rad_s[d] - a->qd_rad_s[d]);
    }
    for (int u = 0; u < MUS_COUNT; u++) {
        s->act[u] = a->act[u] + c * (b->act[u] - a->act[u]);
        s->xm_m[u] = a->xm_m[u] + c * (b->xm_m[u] - a->xm_m[u]);
    }
    /* the bodies (the segments are placed from the angles afterwards; the free object keeps these):
     * positions and velocities linearly, quaternions by normalised interpolation on one hemisphere,
     * whose error against the geodesic is third order in the rotation between the two */
    for (int k = 0; k <= SEG_COUNT; k++) {
        double *x = y->bodies + 13 * k;
        const double *xa = base->bodies + 13 * k, *xb = other->bodies + 13 * k;
        double dot = 0, norm2 = 0;
        for (int i = 3; i < 7; i++) dot += xa[i] * xb[i];
        for (int i = 0; i < 13; i++) {
            const double bi = i >= 3 && i < 7 && dot < 0 ? -xb[i] : xb[i];
            x[i] = xa[i] + c * (bi - xa[i]);
            if (i >= 3 && i < 7) norm2 += x[i] * x[i];
        }
        if (norm2 > 0)
            for (int i = 3; i < 7; i++) x[i] /= sqrt(norm2);
    }
}

/* Make y the run's state: the free object's body as y has it (its state read back), the segments
 * placed at y's angles moving with y's rates, so that every joint holds. */
static void apply(struct sim *sim, const struct sim_saved *y)
{
    sim_set_state(sim, y);
    dyn_set_posture(sim->dyn, sim->s.q_rad, sim->s.qd_rad_s);
    if (env_object_moves(&sim->env))
        dyn_object_state(sim->dyn, sim->s.obj.centre_m, &sim->s.object_yaw_rad, sim->s.obj.vel_m_s,
                         sim->s.obj.omega_rad_s);
}

/* One stage S(y, dt): the first-order step; its angles then moved in joint space, q = q0 + dt qd_new
 * (qd_new the rates ODE's step gave), the segments placed there with the velocities ODE's step left
 * them (tangent to the joints where the step began), and those projected onto the joints at q
 * (dyn_project_velocities): the centripetal impulse that ODE's next step would otherwise apply from
 * its drifted posture. Placing the segments with velocities made from qd_new instead drops that
 * impulse and its reaction, the interaction torque: measured, 5.7 deg off a full-activation FDS
 * flexion at every step size. The stage ends consistent (the bodies on the joints, moving with
 * them), so that it is a one-step map of the state whose error is smooth in dt, which the
 * extrapolation needs. */
static int stage(struct sim *sim, double dt_s, struct hs_error *err)
{
    double q0_rad[DOF_COUNT], x[SIM_BODY_STATE_COUNT], v[SIM_BODY_STATE_COUNT], q_rad[DOF_COUNT];
    memcpy(q0_rad, sim->s.q_rad, sizeof q0_rad);
    int r = sim_step_first_order(sim, dt_s, err);
    if (r) return r;
    dyn_save_bodies(sim->dyn, v);
    for (int d = 0; d < DOF_COUNT; d++) sim->s.q_rad[d] = q0_rad[d] + dt_s * sim->s.qd_rad_s[d];
    dyn_set_posture(sim->dyn, sim->s.q_rad, sim->s.qd_rad_s);
    dyn_save_bodies(sim->dyn, x);
    for (int k = 0; k < SEG_COUNT; k++) memcpy(x + 13 * k + 7, v + 13 * k + 7, 6 * sizeof *x);
    memcpy(x + 13 * SEG_COUNT, v + 13 * SEG_COUNT, 13 * sizeof *x);
    dyn_set_bodies(sim->dyn, x);
    dyn_project_velocities(sim->dyn);
    dyn_get_coords(sim->dyn, q_rad, sim->s.qd_rad_s);
    dyn_set_bodies(sim->dyn, x); /* the object back where the projection's 1e-8 s moved it from */
    dyn_set_posture(sim->dyn, sim->s.q_rad, sim->s.qd_rad_s);
    return HS_OK;
}

int sim_step_second_order(struct sim *sim, double dt_s, struct hs_error *err)
{
    struct sim_saved y0, coarse, fine, y1;
    const double t0_s = sim->s.t_s;
    sim_get_state(sim, &y0);
    int r;
    if ((r = stage(sim, dt_s, err))) return r;
    sim_get_state(sim, &coarse);
    apply(sim, &y0);
    if ((r = stage(sim, 0.5 * dt_s, err)) || (r = stage(sim, 0.5 * dt_s, err))) return r;
    sim_get_state(sim, &fine);
    combine(&y1, &fine, -1, &coarse); /* fine + (fine - coarse) = 2 fine - coarse */
    y1.s.t_s = t0_s + dt_s;
    apply(sim, &y1);
    return HS_OK;
}
