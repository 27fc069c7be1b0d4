/* sim.c: the step (see sim.h for the order of operations and its seams). */
#include "sim.h"
#include "dynamics.h"
#include "implicit.h"
#include "kin.h"
#include "path.h"
#include "ratestep.h"
#include <math.h>
#include <string.h>

/* env_contacts gives at most one contact per pad against the object, and the digit pairs */
#define SIM_MAX_CONTACTS RATE_MAX_CONTACTS
_Static_assert(SIM_MAX_CONTACTS <= DYN_MAX_CONTACTS && SIM_MAX_CONTACTS <= IMPLICIT_MAX_CONTACTS,
               "the solvers hold every pad's contact");
_Static_assert(SIM_BODY_STATE_COUNT == DYN_BODY_STATE_COUNT, "a saved run holds every body's state");

/* A state beyond these is a numerical failure, not physiology: the fastest finger motions are
 * ~50 rad/s, the largest hand forces ~1 kN. */
#define MAX_RATE_RAD_S 1e3
#define MAX_FORCE_N 1e4
/* a DoF within this of a stop and moving into it is held by the stop during the step */
#define STOP_BAND_RAD (0.2 * HS_DEG)
/* A pad deeper than this times its fit's range (d_max, where the loading branch reaches 100 N) is
 * in the kilonewtons: no grasp, but an object inside the hand. */
#define PAD_DEPTH_LIMIT 1.5

/* sim_sources_evaluate with the pads' rate-law core slopes given (the step's, made by sim_init; NULL: made
 * by the pad law) */
static void sources_evaluate(const struct hand_model *m, const struct environment *env, const double q[DOF_COUNT],
                             const double qd[DOF_COUNT], const struct object_state *obj,
                             const double pad_core_slope[PAD_COUNT], struct hand_sources *out)
{
    kin_forward(m, q, &out->pose);
    path_evaluate(m, &out->pose, q, &out->paths);
    kin_gravity_moments(m, &out->pose, out->gravity_Nm);
    for (int d = 0; d < DOF_COUNT; d++)
        passive_split(&m->passive[d], q[d], &out->passive_mean_Nm[d], &out->passive_dmean_Nm_per_rad[d],
                      &out->passive_half_Nm[d]);
    out->ncontacts = env && (env->kind != ENV_NONE || env->digit_contact)
                         ? env_contacts_slopes(m, env, &out->pose, qd, obj, pad_core_slope, out->contact)
                         : 0;
}

void sim_sources_evaluate(const struct hand_model *m, const struct environment *env, const double q[DOF_COUNT],
                          const double qd[DOF_COUNT], const struct object_state *obj, struct hand_sources *out)
{
    sources_evaluate(m, env, q, qd, obj, NULL, out);
}

void sim_gravity_moments(const struct hand_model *m, const double q[DOF_COUNT], double Q[DOF_COUNT])
{
    struct hand_pose p;
    kin_forward(m, q, &p);
    kin_gravity_moments(m, &p, Q);
}

double sim_index_grip_N(const struct hand_state *s)
{
    return s->pad_normal_N[PAD_IPP] + s->pad_normal_N[PAD_IMP] + s->pad_normal_N[PAD_IDP];
}

/* first[u] <= d < end[u]: the DoFs muscle u can have a moment arm about. A constant arm's from its first to its
 * last non-zero one; a line's (path.c: r_d = -t . (dx_ins/dq_d - dx_org/dq_d)) those that move its origin's or
 * its insertion's segment, every other r_d being exactly 0. An empty range (no arm) is 0, 0. */
static void muscle_dof_ranges(const struct hand_model *m, signed char first[MUS_COUNT], signed char end[MUS_COUNT])
{
    for (int u = 0; u < MUS_COUNT; u++) {
        int lo = DOF_COUNT, hi = 0;
        if (m->geometric[u]) {
            const int seg[2] = {m->line[u].origin_seg, m->line[u].insertion_seg};
            for (int k = 0; k < 2; k++) {
                if (seg[k] < 0) continue;
                lo = kin_dof_first((enum hs_segment)seg[k]) < lo ? kin_dof_first((enum hs_segment)seg[k]) : lo;
                hi = kin_dof_end((enum hs_segment)seg[k]) > hi ? kin_dof_end((enum hs_segment)seg[k]) : hi;
            }
        } else {
            for (int d = 0; d < DOF_COUNT; d++)
                if (m->moment_arm_m[u][d] != 0) {
                    lo = d < lo ? d : lo;
                    hi = d + 1;
                }
        }
        first[u] = (signed char)(lo < hi ? lo : 0);
        end[u] = (signed char)(lo < hi ? hi : 0);
    }
}

struct dyn_object sim_dyn_object(const struct hand_model *m, const struct environment *env)
{
    struct dyn_object obj = {0};
    if (env->kind == ENV_FREE_CYLINDER) {
        obj.kind = DYN_OBJECT_FREE_CYLINDER;
        obj.radius_m = env->radius_m;
        obj.length_m = env->length_m;
        obj.mass_kg = env->mass_kg;
        memcpy(obj.centre_m, env->centre_m, sizeof obj.centre_m);
        obj.table = env_table_friction(m, m->friction.mu_table, m->friction.v_threshold_m_per_s, obj.mass_kg,
                                       obj.radius_m);
    } else if (env->kind == ENV_METER) {
        obj.kind = DYN_OBJECT_METER;
        obj.mass_kg = env->mass_kg;
        obj.length_m = env->meter_thickness_m;
        memcpy(obj.centre_m, env->centre_m, sizeof obj.centre_m);
        memcpy(obj.axis, env->meter_axis, sizeof obj.axis);
    }
    return obj;
}

int sim_init(struct sim *sim, const struct hand_model *m, const struct environment *env, const double q0[DOF_COUNT],
             const double alpha0[MUS_COUNT], struct hs_error *err)
{
    memset(sim, 0, sizeof *sim);
    sim->m = m;
    sim->env = *env;
    const struct dyn_object obj = sim_dyn_object(m, env);
    sim->table = obj.table;
    muscle_dof_ranges(m, sim->muscle_dof_first, sim->muscle_dof_end);
    for (int d = 0; d < DOF_COUNT; d++) sim->joint_core_slope[d] = visco_core_slope(&m->passive[d].rate);
    for (int p = 0; p < PAD_COUNT; p++) sim->pad_core_slope[p] = visco_core_slope(&m->pad[p].rate);
    sim->dyn = dyn_create(m, &obj, err);
    if (!sim->dyn) return err ? err->status : HS_EINTERNAL;
    double q[DOF_COUNT], zero[DOF_COUNT] = {0};
    for (int d = 0; d < DOF_COUNT; d++) q[d] = m->fused[d] ? m->fused_rad[d] : q0[d];
    dyn_set_posture(sim->dyn, q, zero);
    struct hand_state *s = &sim->s;
    memcpy(s->q_rad, q, sizeof q);
    memcpy(s->obj.centre_m, env->centre_m, sizeof s->obj.centre_m);
    struct hand_pose p;
    struct path_eval pe;
    kin_forward(m, q, &p);
    path_evaluate(m, &p, q, &pe);
    for (int u = 0; u < MUS_COUNT; u++) {
        s->alpha[u] = alpha0 ? alpha0[u] : 0;
        s->act[u] = model_activation(m, u, s->alpha[u]); /* a capped unit never exceeds its cap */
        s->xm_m[u] = muscle_xm_static(&m->muscle[u], s->act[u], pe.e_m[u]);
        s->muscle_force_N[u] = muscle_force_static(&m->muscle[u], s->act[u], pe.e_m[u], NULL);
    }
    return HS_OK;
}

void sim_free(struct sim *sim)
{
    dyn_destroy(sim->dyn);
    sim->dyn = NULL;
}

void sim_get_state(struct sim *sim, struct sim_saved *out)
{
    out->s = sim->s;
    dyn_save_bodies(sim->dyn, out->bodies);
}

void sim_set_state(struct sim *sim, const struct sim_saved *in)
{
    sim->s = in->s;
    dyn_set_bodies(sim->dyn, in->bodies);
}

int sim_reset(struct sim *sim, const double q0[DOF_COUNT], const double alpha0[MUS_COUNT], struct hs_error *err)
{
    const struct hand_model *m = sim->m;
    const struct environment env = sim->env;
    const enum sim_integrator integrator = sim->integrator;
    sim_free(sim);
    int r = sim_init(sim, m, &env, q0, alpha0, err);
    sim->integrator = integrator;
    return r;
}

/* ---- The step's seams ------------------------------------------------------------------------ */

/* The muscles' own state over the step: activation by its exact step, the muscle length by backward
 * Euler (muscle.h), giving the force and its slope dF/de at the step's path lengths. */
static void advance_muscles(const struct hand_model *m, const struct path_eval *pe, double dt, struct hand_state *s,
                            double dF_de_N_per_m[MUS_COUNT])
{
    for (int u = 0; u < MUS_COUNT; u++) {
        const struct muscle_params *mp = &m->muscle[u];
        /* at its input already, the exact step A + (alpha - A)(1 - exp(-dt/tau)) leaves A as it is */
        const double target = model_activation(m, u, s->alpha[u]);
        if (s->act[u] != target) s->act[u] = muscle_activation_step(s->act[u], target, mp->activation_tau_s, dt);
        struct muscle_eval me = muscle_step(mp, s->act[u], pe->e_m[u], s->xm_m[u], dt);
        s->xm_m[u] = me.xm_m;
        s->muscle_force_N[u] = me.force_N;
        dF_de_N_per_m[u] = me.dF_de_N_per_m;
    }
}

/* forces_linearise's result: per source and DoF the moment now and its implicit slope, the laws of
 * the rate terms (struct rate_terms), and per pressing contact where it is in the sources and the
 * rates the step starts from. */
struct linear_forces {
    double muscle_Nm[DOF_COUNT], muscle_K_Nm_s_per_rad[DOF_COUNT]; /* r F; dt r^2 dF/de */
    double passive_Nm[DOF_COUNT];                                  /* M(theta, omega) at the start, for the record */
    double passive_K_Nm_s_per_rad[DOF_COUNT];                      /* max(-dt dM_mean/dtheta, 0) + B */
    struct rate_terms rt;
    int source[SIM_MAX_CONTACTS]; /* index into hand_sources.contact */
    double rate_m_per_s[SIM_MAX_CONTACTS], slip_m_per_s[SIM_MAX_CONTACTS];
    double Fn_N[SIM_MAX_CONTACTS]; /* the law's normal force now: friction's first normal force */
};

/* Every source linearised about the state at the start of the step.
 * Muscles: Q = r F, K = dt r^2 dF/de (the diagonal of the path stiffness).
 * Passive: the elastic (mean) branch M(theta, 0) with K = -dM/dtheta dt, the linear viscous term
 * B omega as a damper of coefficient B (exact in the implicit step), and the rate term
 * |M_l - M_u|/2 g(omega) resisting the motion, evaluated at the end of the step (rate_newton).
 * Its half-width is M(theta, v_unit) - M(theta, 0), since g(v_unit) = 1.
 * Contacts: the elastic part f1 and its stiffness, lambda_n = f1 + dt df1/dd rate_new + f2 g(rate_new),
 * f2 = F(d, v_unit) - F(d, 0), and friction mu F_n f(|v_t|), evaluated at the end of the step
 * (rate_newton; the reference integrator takes their secants at the current rates instead).
 * Table: a free object's table friction (NULL: none), solved with the pads in the joint-space
 * advance because ODE applies it to the object in the same step; the reference hands it to ODE. */
static void forces_linearise(const struct hand_model *m, const struct hand_sources *src, const double qd[DOF_COUNT],
                             const double muscle_force_N[MUS_COUNT], const double dF_de_N_per_m[MUS_COUNT], double dt,
                             const struct table_friction *table, const double joint_core_slope[DOF_COUNT],
                             const double pad_core_slope[PAD_COUNT], const signed char muscle_dof_first[MUS_COUNT],
                             const signed char muscle_dof_end[MUS_COUNT], struct linear_forces *lf)
{
    struct rate_terms *rt = &lf->rt;
    memset(lf->muscle_Nm, 0, sizeof lf->muscle_Nm);
    memset(lf->muscle_K_Nm_s_per_rad, 0, sizeof lf->muscle_K_Nm_s_per_rad);
    for (int u = 0; u < MUS_COUNT; u++) { /* over the DoFs u can have an arm about; an arm of 0 adds 0 */
        const double F = muscle_force_N[u], kF = dt * dF_de_N_per_m[u], *r = src->paths.r_m[u];
        for (int d = muscle_dof_first[u]; d < muscle_dof_end[u]; d++) {
            lf->muscle_Nm[d] += r[d] * F;
            lf->muscle_K_Nm_s_per_rad[d] += r[d] * (r[d] * kF);
        }
    }
    rt->ndof = DOF_COUNT;
    rt->table = table;
    for (int d = 0; d < DOF_COUNT; d++) {
        const struct passive_params *pp = &m->passive[d];
        const double mean = src->passive_mean_Nm[d], half = src->passive_half_Nm[d];
        const double B = pp->viscous_Nm_s_per_rad, K = -src->passive_dmean_Nm_per_rad[d] * dt;
        lf->passive_Nm[d] = mean + half * visco_g_core(&pp->rate, joint_core_slope[d], qd[d], NULL) - B * qd[d];
        lf->passive_K_Nm_s_per_rad[d] = (K > 0 ? K : 0) + B;
        rt->joint_Q0_Nm[d] = lf->muscle_Nm[d] + mean;
        rt->joint_K_Nm_s_per_rad[d] = lf->muscle_K_Nm_s_per_rad[d] + lf->passive_K_Nm_s_per_rad[d];
        rt->joint_half_Nm[d] = fabs(half);
        rt->joint_rate[d] = &pp->rate;
        rt->joint_slope[d] = joint_core_slope[d];
    }
    rt->ncontacts = 0;
    for (int c = 0; c < src->ncontacts; c++) {
        const struct pad_contact *pc = &src->contact[c];
        const struct pad_params *pp = &m->pad[pc->pad];
        /* F(d, 0) = f1 and dF/dd(d, 0) = df1/dd, g(0) being 0: a pad that does not press is no contact */
        const double f1 = pc->split.f1_N;
        if (!(f1 > 0) || rt->ncontacts == SIM_MAX_CONTACTS) continue;
        int k = rt->ncontacts++;
        lf->source[k] = c;
        rt->pad_F0_N[k] = f1;
        rt->pad_k_el_N_s_per_m[k] = pc->split.df1_dd_N_per_m * dt;
        rt->pad_f2_N[k] = pc->split.f2_N;
        rt->pad_rate[k] = &pp->rate;
        rt->pad_slope[k] = pad_core_slope[pc->pad];
        const double *vt = pc->v_t_m_per_s;
        lf->rate_m_per_s[k] = pc->rate_m_per_s;
        lf->slip_m_per_s[k] = sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
        lf->Fn_N[k] = pc->force.force_N > 0 ? pc->force.force_N : f1;
    }
}

/* The default advance: the linearised laws solved in joint space with their rate terms at the end
 * of the step (rate_newton), the solved moments and pad forces then applied to ODE as plain torques
 * and forces. force[k], active[k]: what was applied at contact k. Returns -1 when singular. */
static int advance_joint_space(struct sim *sim, const struct hand_sources *src, const struct linear_forces *lf,
                               const double q[DOF_COUNT], const double qd[DOF_COUNT], double dt, double force[][3],
                               int active[])
{
    const struct hand_model *m = sim->m;
    const int nc = lf->rt.ncontacts, free_obj = env_object_moves(&sim->env);
    struct linear_coeffs sec;
    rate_secant_coefficients(m, &lf->rt, qd, lf->rate_m_per_s, lf->slip_m_per_s, lf->Fn_N, &sec);
    struct implicit_contact ic[SIM_MAX_CONTACTS];
    for (int k = 0; k < nc; k++) {
        const struct pad_contact *pc = &src->contact[lf->source[k]];
        ic[k].seg = pc->seg;
        ic[k].other_seg = pc->other_seg;
        memcpy(ic[k].point_m, pc->geom.point, sizeof ic[k].point_m);
        memcpy(ic[k].normal, pc->geom.normal, sizeof ic[k].normal);
    }
    /* held in the prediction: fused DoFs, and DoFs pressed into a stop (ODE's stop row holds them) */
    int locked[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++)
        locked[d] = m->fused[d] || (q[d] <= m->stop_min_rad[d] + STOP_BAND_RAD && qd[d] <= 0) ||
                    (q[d] >= m->stop_max_rad[d] - STOP_BAND_RAD && qd[d] >= 0);
    struct implicit_system sys;
    struct implicit_out io;
    implicit_prepare(m, &src->pose, qd, src->gravity_Nm, free_obj ? &sim->s.obj : NULL,
                     sim->env.kind == ENV_METER ? sim->env.meter_axis : NULL, sim->env.mass_kg, sim->env.radius_m, nc,
                     ic, &sys);
    if (rate_newton(m, &lf->rt, &sys, locked, ic, dt, &sec, &io, &sim->rate_stats) != 0) return -1;
    struct dyn_force applied[SIM_MAX_CONTACTS];
    int nf = 0;
    for (int k = 0; k < nc; k++) {
        active[k] = io.active[k];
        memcpy(force[k], io.force_N[k], sizeof force[k]);
        if (!active[k]) continue;
        struct dyn_force *f = &applied[nf++];
        f->seg = ic[k].seg;
        f->other_seg = ic[k].other_seg;
        f->on_object = free_obj && ic[k].other_seg < 0;
        memcpy(f->point_m, ic[k].point_m, sizeof f->point_m);
        memcpy(f->force_N, io.force_N[k], sizeof f->force_N);
    }
    dyn_step_forces(sim->dyn, io.joint_moment_Nm, nf, applied, dt);
    return 0;
}

/* The reference advance: the same laws, each rate term by its secant at the current rates, handed
 * to ODE as constraint rows (dynamics.h). */
static void advance_ode_rows(struct sim *sim, const struct hand_sources *src, const struct linear_forces *lf,
                             const double qd[DOF_COUNT], double dt, double force[][3], int active[])
{
    const int nc = lf->rt.ncontacts;
    struct linear_coeffs sec;
    rate_secant_coefficients(sim->m, &lf->rt, qd, lf->rate_m_per_s, lf->slip_m_per_s, lf->Fn_N, &sec);
    struct dyn_contact dc[SIM_MAX_CONTACTS];
    for (int k = 0; k < nc; k++) {
        const struct pad_contact *pc = &src->contact[lf->source[k]];
        dc[k].seg = pc->seg;
        dc[k].other_seg = pc->other_seg;
        dc[k].on_object = env_object_moves(&sim->env) && pc->other_seg < 0;
        memcpy(dc[k].point_m, pc->geom.point, sizeof dc[k].point_m);
        memcpy(dc[k].normal, pc->geom.normal, sizeof dc[k].normal);
        dc[k].F0_N = sec.F0_N[k];
        dc[k].k_N_s_per_m = sec.k_N_s_per_m[k];
        dc[k].friction_c_N_s_per_m = sec.friction_c_N_s_per_m[k];
        active[k] = 1;
    }
    dyn_step_rows(sim->dyn, sec.Q0_Nm, sec.K_Nm_s_per_rad, nc, dc, dt, force);
}

/* One pad's share of a contact force F (on that pad's segment) at point x, added to the record. */
static void record_one(struct hand_state *s, int pad, const double F[3], const double n[3], const double x[3],
                       double depth_m)
{
    double Fn = F[0] * n[0] + F[1] * n[1] + F[2] * n[2];
    double Ft[3] = {F[0] - Fn * n[0], F[1] - Fn * n[1], F[2] - Fn * n[2]};
    s->pad_normal_N[pad] += Fn;
    s->pad_friction_N[pad] += sqrt(Ft[0] * Ft[0] + Ft[1] * Ft[1] + Ft[2] * Ft[2]);
    for (int i = 0; i < 3; i++) s->pad_force_N[pad][i] += F[i];
    memcpy(s->pad_point_m[pad], x, 3 * sizeof *x);
    if (depth_m > s->pad_depth_m[pad]) s->pad_depth_m[pad] = depth_m;
}

/* The force a contact puts through the meter (F on the pad, -F on the block): its part along the axis, on the
 * half of the block the contact point lies in, the thumb's (+axis) or the index's, whichever digit presses
 * there. On a face that is the face's normal force (friction lies in the face); on a face's edge the normal's
 * and the friction's parts along the axis together, so that the block, free along its axis only and carried
 * by the examiner, is at rest exactly when its two halves carry the same force; the block's rim by friction
 * only. A pad's share (meter_pad_N, which pads press: on_pads) counts its own side's half only. */
static void meter_faces(struct hand_state *s, int pad, const double F[3], const double x[3], const double *centre,
                        const double axis[3])
{
    const double z = (x[0] - centre[0]) * axis[0] + (x[1] - centre[1]) * axis[1] + (x[2] - centre[2]) * axis[2];
    const double side = z >= 0 ? 1 : -1, f = side * (F[0] * axis[0] + F[1] * axis[1] + F[2] * axis[2]);
    if (side > 0) s->meter_thumb_N += f;
    else s->meter_index_N += f;
    if ((pad <= PAD_TDP) == (side > 0)) s->meter_pad_N[pad] += f;
}

/* What was applied at the pads (normal and tangential parts, the vector, where, how deep) and the
 * contact moments it makes, for the record. A pad touching the object and the other digit at once
 * gets the sum of both (its deepest depth, the last point); a digit contact is recorded on both its
 * pads, the index's with the opposite force and its share of the depth, and in digit_force_N. */
static void record_pads(const struct hand_sources *src, const struct linear_forces *lf, const double (*force)[3],
                        const int *active, const double *meter_axis, const double *meter_centre, struct hand_state *s)
{
    s->meter_thumb_N = s->meter_index_N = 0;
    memset(s->meter_pad_N, 0, sizeof s->meter_pad_N);
    memset(s->pad_normal_N, 0, sizeof s->pad_normal_N);
    memset(s->pad_friction_N, 0, sizeof s->pad_friction_N);
    memset(s->pad_force_N, 0, sizeof s->pad_force_N);
    memset(s->pad_depth_m, 0, sizeof s->pad_depth_m);
    memset(s->moment_contact_Nm, 0, sizeof s->moment_contact_Nm);
    memset(s->digit_force_N, 0, sizeof s->digit_force_N);
    for (int k = 0; k < lf->rt.ncontacts; k++) {
        if (!active[k]) continue;
        const struct pad_contact *pc = &src->contact[lf->source[k]];
        const double *F = force[k], *n = pc->geom.normal;
        int digit = pc->other_seg >= 0;
        record_one(s, pc->pad, F, n, pc->geom.point, digit ? pc->share_m : pc->geom.depth_m);
        if (meter_axis && !digit) meter_faces(s, pc->pad, F, pc->geom.point, meter_centre, meter_axis);
        kin_force_to_moments(&src->pose, (enum hs_segment)pc->seg, pc->geom.point, F, s->moment_contact_Nm);
        if (!digit) continue;
        const double minus[3] = {-F[0], -F[1], -F[2]}, nm[3] = {-n[0], -n[1], -n[2]};
        record_one(s, pc->other_pad, minus, nm, pc->geom.point, pc->geom.depth_m - pc->share_m);
        kin_force_to_moments(&src->pose, (enum hs_segment)pc->other_seg, pc->geom.point, minus, s->moment_contact_Nm);
        for (int i = 0; i < 3; i++) s->digit_force_N[i] += F[i];
    }
}

static int bad(double x, double limit) { return !isfinite(x) || fabs(x) > limit; }

/* Before the step: a pad far deeper than its law was fitted to is an object inside the hand. */
static int check_depths(const struct hand_model *m, const struct hand_sources *src, double t_s, struct hs_error *err)
{
    for (int c = 0; c < src->ncontacts; c++) {
        const struct pad_contact *pc = &src->contact[c];
        /* a digit contact: each pad against its own share of the depth (the index's is the rest) */
        for (int side = 0; side < (pc->other_seg >= 0 ? 2 : 1); side++) {
            const int pad = side ? pc->other_pad : pc->pad;
            const double depth = pc->other_seg < 0 ? pc->geom.depth_m
                                 : side            ? pc->geom.depth_m - pc->share_m
                                                   : pc->share_m;
            if (m->pad_depth_max_m[pad] > 0 && depth > PAD_DEPTH_LIMIT * m->pad_depth_max_m[pad])
                return hs_fail(err, HS_ENUMERIC, "", 0, hs_pad_name[pad],
                               "at t = %.4f s the %s pad is %.2f cm deep into the %s, far beyond the %.2f cm its "
                               "force law was fitted to (scenes/hand/pads.tsv d_max_cm; the force there is "
                               "kilonewtons): the %s starts inside the hand, or is pushed through it",
                               t_s, hs_pad_name[pad], 100 * depth, pc->other_seg < 0 ? "object" : "other digit",
                               100 * m->pad_depth_max_m[pad], pc->other_seg < 0 ? "object" : "other digit");
        }
    }
    return HS_OK;
}

/* After the step: the pad forces, the joints' angles and rates, the object's position and velocity
 * must be finite and within what physiology allows. */
static int check_state(const struct hand_state *s, struct hs_error *err)
{
    for (int pad = 0; pad < PAD_COUNT; pad++)
        if (bad(s->pad_normal_N[pad], MAX_FORCE_N))
            return hs_fail(err, HS_ENUMERIC, "", 0, hs_pad_name[pad],
                           "at t = %.4f s the pad force is %g N: the simulation went numerically wrong "
                           "(try a smaller time step)",
                           s->t_s, s->pad_normal_N[pad]);
    for (int d = 0; d < DOF_COUNT; d++)
        if (bad(s->q_rad[d], 10) || bad(s->qd_rad_s[d], MAX_RATE_RAD_S))
            return hs_fail(err, HS_ENUMERIC, "", 0, hs_dof_name[d],
                           "at t = %.4f s the %s is %g: the simulation went numerically wrong "
                           "(try a smaller time step)",
                           s->t_s, bad(s->q_rad[d], 10) ? "angle (rad)" : "angular velocity (rad/s)",
                           bad(s->q_rad[d], 10) ? s->q_rad[d] : s->qd_rad_s[d]);
    for (int i = 0; i < 3; i++)
        if (bad(s->obj.centre_m[i], 10) || bad(s->obj.vel_m_s[i], 1e3))
            return hs_fail(err, HS_ENUMERIC, "", 0, "object",
                           "at t = %.4f s the object's position or velocity is not finite or runs away", s->t_s);
    return HS_OK;
}

int sim_step_first_order(struct sim *sim, double dt, struct hs_error *err)
{
    const struct hand_model *m = sim->m;
    struct hand_state *s = &sim->s;
    /* the state the last step left (sim_init sets it first): reading it back from ODE would cost
     * a noticeable part of a step (make bench-step counts it in the step's bookkeeping stage) */
    double q[DOF_COUNT], qd[DOF_COUNT];
    memcpy(q, s->q_rad, sizeof q);
    memcpy(qd, s->qd_rad_s, sizeof qd);
    struct hand_sources src;
    sources_evaluate(m, &sim->env, q, qd, &s->obj, sim->pad_core_slope, &src);
    double dF_de[MUS_COUNT];
    advance_muscles(m, &src.paths, dt, s, dF_de);
    struct linear_forces lf;
    forces_linearise(m, &src, qd, s->muscle_force_N, dF_de, dt, sim->env.kind == ENV_FREE_CYLINDER ? &sim->table : NULL,
                     sim->joint_core_slope, sim->pad_core_slope, sim->muscle_dof_first, sim->muscle_dof_end, &lf);
    memcpy(s->moment_muscle_Nm, lf.muscle_Nm, sizeof s->moment_muscle_Nm);
    memcpy(s->moment_passive_Nm, lf.passive_Nm, sizeof s->moment_passive_Nm);
    int r = check_depths(m, &src, s->t_s, err);
    if (r) return r;
    double force[SIM_MAX_CONTACTS][3];
    int active[SIM_MAX_CONTACTS];
    if (sim->integrator != SIM_ODE_ROWS) {
        if (advance_joint_space(sim, &src, &lf, q, qd, dt, force, active) != 0)
            return hs_fail(err, HS_ENUMERIC, "", 0, "implicit", "at t = %.4f s the implicit solve is singular", s->t_s);
    } else {
        advance_ode_rows(sim, &src, &lf, qd, dt, force, active);
    }
    s->t_s += dt;
    memcpy(s->moment_gravity_Nm, src.gravity_Nm, sizeof s->moment_gravity_Nm);
    record_pads(&src, &lf, (const double(*)[3])force, active, sim->env.kind == ENV_METER ? sim->env.meter_axis : NULL,
                s->obj.centre_m, s);
    dyn_get_coords(sim->dyn, s->q_rad, s->qd_rad_s);
    if (env_object_moves(&sim->env))
        dyn_object_state(sim->dyn, s->obj.centre_m, &s->object_yaw_rad, s->obj.vel_m_s, s->obj.omega_rad_s);
    return check_state(s, err);
}

int sim_step(struct sim *sim, double dt, struct hs_error *err)
{
    if (sim->integrator == SIM_SECOND_ORDER) {
        /* every stage was checked; the extrapolated state they combine into is checked too */
        int r = sim_step_second_order(sim, dt, err);
        return r ? r : check_state(&sim->s, err);
    }
    return sim_step_first_order(sim, dt, err);
}
