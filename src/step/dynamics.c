/* dynamics.c: the ODE world (see dynamics.h for the scheme). */
#include "dynamics.h"
#include "kin.h"
#include <ode/ode.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <threads.h>

/* Moments whose implicit slope is below this (N m s/rad) are applied as plain torques: a motor
 * row with cfm = 1/K would then only add a nearly free row to the solve. */
#define K_MIN_NM_S_PER_RAD 1e-7
/* The elastic motor rows are unbounded (fmax = dInfinity): ODE then factorises them directly with
 * the joints instead of pivoting them in its LCP one by one, which is most of a step's cost. */

struct dyn {
    const struct hand_model *m;
    dWorldID world;
    dThreadingImplementationID threading; /* the world's own: ODE's default one is shared by all worlds */
    dBodyID body[SEG_COUNT];
    dJointID joint[JOINT_COUNT];
    dJointID amotor[JOINT_COUNT];
    /* 1 where this dyn set the amotor row's FMax to 0 (no row) and has not set it since: the default
     * (joint-space) step hands every moment as a torque, and would otherwise set each FMax to the 0 it
     * already is at every step (calloc: 0, unknown, at the start) */
    unsigned char motor_off[JOINT_COUNT][3];
    /* 1 when the last apply_moments had no slopes (K NULL: every row set off, each moment a torque) and no
     * row has been set since (dyn_project_velocities sets them all off too): the next such call only adds the
     * torques */
    int rows_off;
    dJointGroupID contacts;
    dJointFeedback feedback[DYN_MAX_CONTACTS];
    dJointID contact_joint[DYN_MAX_CONTACTS];
    /* free object */
    dBodyID object;
    dJointID table_lin, table_ang;  /* rigid table rows: no z motion, no tilt */
    dJointID table_fric, table_yaw; /* table friction rows */
    struct dyn_object obj;
};

/* ODE's own library state is global: initialised by the first world, closed with the last. The
 * count is guarded so that simulations can be created and run in several threads at once (each
 * world is used by one thread; ODE's step keeps its working memory per world). */
static int ode_users;
static mtx_t ode_users_lock;
static once_flag ode_users_once = ONCE_FLAG_INIT;
static void ode_users_lock_init(void) { mtx_init(&ode_users_lock, mtx_plain); }

/* ---- ODE's handlers ----------------------------------------------------------------------------
 * ODE reports a failed check of its own (a zero quaternion, bad mass parameters, a NULL body) through
 * dError and dDebug, which call exit(1) or abort() as soon as the handler returns: a library must
 * never let that happen to its host. The callers validate every value before it reaches ODE (api.c:
 * states, postures, masses), so these handlers are the last line of defence: they never return, but
 * unwind (longjmp) to the innermost dyn_guarded() of the calling thread, which reports the message as
 * an internal error. A world unwound from is not stepped again (api.c marks its simulation failed).
 * dMessage is informational (ODE goes on after it): kept as the thread's last note, not printed. */
static _Thread_local jmp_buf *ode_guard;
static _Thread_local char ode_note[256];

__attribute__((format(printf, 2, 0))) static void ode_fatal(int num, const char *msg, va_list ap)
{
    char text[200];
    vsnprintf(text, sizeof text, msg, ap);
    snprintf(ode_note, sizeof ode_note, "ODE error %d: %s", num, text);
    if (ode_guard) longjmp(*ode_guard, 1);
    /* no guard on this thread: a caller outside the library's entry points (a test driving the
     * dynamics directly); ODE ends the process after this, as it would have without the handler */
    fprintf(stderr, "handsim: %s (outside a guarded call)\n", ode_note);
}

__attribute__((format(printf, 2, 0))) static void ode_message(int num, const char *msg, va_list ap)
{
    char text[200];
    vsnprintf(text, sizeof text, msg, ap);
    snprintf(ode_note, sizeof ode_note, "ODE message %d: %s", num, text);
}

static once_flag ode_handlers_once = ONCE_FLAG_INIT;
static void ode_handlers_install(void)
{
    dSetErrorHandler(ode_fatal);
    dSetDebugHandler(ode_fatal);
    dSetMessageHandler(ode_message);
}

int dyn_guarded(int (*fn)(void *ctx), void *ctx, struct hs_error *err)
{
    call_once(&ode_handlers_once, ode_handlers_install);
    jmp_buf here;
    jmp_buf *volatile outer = ode_guard;
    if (setjmp(here)) {
        ode_guard = outer;
        return hs_fail(err, HS_EINTERNAL, "", 0, "ODE", "the rigid-body engine stopped on a check of its own (%s)",
                       ode_note);
    }
    ode_guard = &here;
    int r = fn(ctx);
    ode_guard = outer;
    return r;
}

static void ode_acquire(void)
{
    call_once(&ode_handlers_once, ode_handlers_install);
    call_once(&ode_users_once, ode_users_lock_init);
    mtx_lock(&ode_users_lock);
    if (ode_users++ == 0) dInitODE2(0);
    mtx_unlock(&ode_users_lock);
}

static void ode_release(void)
{
    mtx_lock(&ode_users_lock);
    if (--ode_users == 0) dCloseODE();
    mtx_unlock(&ode_users_lock);
}

static void to_ode_R(const double R[9], dMatrix3 out)
{
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) out[4 * i + j] = R[3 * i + j];
        out[4 * i + 3] = 0;
    }
}

static void place_bodies(struct dyn *d, const double q[DOF_COUNT], const double qd[DOF_COUNT])
{
    struct hand_pose p;
    kin_forward(d->m, q, &p);
    for (int s = 0; s < SEG_COUNT; s++) {
        double com[3], v[3], w[3] = {0, 0, 0};
        dMatrix3 R;
        kin_com(d->m, &p, (enum hs_segment)s, com);
        kin_point_velocity(&p, (enum hs_segment)s, com, qd, v);
        for (int k = kin_dof_first((enum hs_segment)s); k < kin_dof_end((enum hs_segment)s); k++)
            for (int i = 0; i < 3; i++) w[i] += qd[k] * p.axis[k][i];
        to_ode_R(p.seg[s].R, R);
        dBodySetPosition(d->body[s], com[0], com[1], com[2]);
        dBodySetRotation(d->body[s], R);
        dBodySetLinearVel(d->body[s], v[0], v[1], v[2]);
        dBodySetAngularVel(d->body[s], w[0], w[1], w[2]);
    }
}

static dBodyID parent_body(const struct dyn *d, enum hs_joint j)
{
    return (j == JOINT_CMC || j == JOINT_MCP) ? 0 : d->body[hs_joint_segment(j) - 1];
}

/* Hard stops, or a lock at the fused angle. ODE treats lo == hi as a bilateral lock. */
static void set_stops(struct dyn *d, enum hs_joint j)
{
    static const int lo_param[2] = {dParamLoStop, dParamLoStop2};
    static const int hi_param[2] = {dParamHiStop, dParamHiStop2};
    const struct hand_model *m = d->m;
    for (int k = 0; k < DOF_COUNT; k++) {
        if (hs_dof_joint((enum hs_dof)k) != j) continue;
        double lo = m->stop_min_rad[k], hi = m->stop_max_rad[k];
        if (m->fused[k]) lo = hi = m->fused_rad[k];
        if (j == JOINT_CMC || j == JOINT_MCP) {
            /* universal: ODE axis 1 (on the segment) is adduction, axis 2 (on the palm) flexion */
            int ax = (k == DOF_CMC_ADD || k == DOF_MCP_ADD) ? 0 : 1;
            dJointSetUniversalParam(d->joint[j], hi_param[ax], dInfinity);
            dJointSetUniversalParam(d->joint[j], lo_param[ax], lo);
            dJointSetUniversalParam(d->joint[j], hi_param[ax], hi);
        } else {
            dJointSetHingeParam(d->joint[j], dParamHiStop, dInfinity);
            dJointSetHingeParam(d->joint[j], dParamLoStop, lo);
            dJointSetHingeParam(d->joint[j], dParamHiStop, hi);
        }
    }
}

/* The segments' bodies: solid cylinders of the model's masses and sizes. */
static void create_bodies(struct dyn *d, const struct hand_model *m)
{
    for (int s = 0; s < SEG_COUNT; s++) {
        dMass mass;
        d->body[s] = dBodyCreate(d->world);
        /* solid cylinder along the body's x axis (ODE direction 1) */
        dMassSetCylinderTotal(&mass, m->seg[s].mass_kg, 1, m->seg[s].radius_m, m->seg[s].length_m);
        dBodySetMass(d->body[s], &mass);
        dBodySetGyroscopicMode(d->body[s], 1);
    }
}

/* The joints at the zero posture `pose`: a universal joint (CMC, MCP) or a hinge, each with the angular
 * motor that applies its moments, and its stops. */
static void create_joints(struct dyn *d, const struct hand_pose *pose)
{
    for (int j = 0; j < JOINT_COUNT; j++) {
        enum hs_segment s = hs_joint_segment((enum hs_joint)j);
        const double *c = pose->seg[s].origin_m;
        dBodyID parent = parent_body(d, (enum hs_joint)j);
        if (j == JOINT_CMC || j == JOINT_MCP) {
            int qf = (int)hs_joint_first_dof((enum hs_joint)j);
            d->joint[j] = dJointCreateUniversal(d->world, 0);
            dJointAttach(d->joint[j], d->body[s], parent);
            dJointSetUniversalAnchor(d->joint[j], c[0], c[1], c[2]);
            /* axis 2 first: ODE's default axis 1 is +X, axis 2 is +Y, and setting axis 1 to +Y first
             * would momentarily make the two parallel */
            dJointSetUniversalAxis2(d->joint[j], pose->axis[qf][0], pose->axis[qf][1], pose->axis[qf][2]);
            dJointSetUniversalAxis1(d->joint[j], pose->axis[qf + 1][0], pose->axis[qf + 1][1], pose->axis[qf + 1][2]);
            d->amotor[j] = dJointCreateAMotor(d->world, 0);
            dJointAttach(d->amotor[j], d->body[s], parent);
            dJointSetAMotorMode(d->amotor[j], dAMotorUser);
            dJointSetAMotorNumAxes(d->amotor[j], 2);
            dJointSetAMotorAxis(d->amotor[j], 0, 0, pose->axis[qf][0], pose->axis[qf][1], pose->axis[qf][2]);
            dJointSetAMotorAxis(d->amotor[j], 1, 1, pose->axis[qf + 1][0], pose->axis[qf + 1][1],
                                pose->axis[qf + 1][2]);
        } else {
            int q = (int)hs_joint_first_dof((enum hs_joint)j);
            d->joint[j] = dJointCreateHinge(d->world, 0);
            dJointAttach(d->joint[j], d->body[s], parent);
            dJointSetHingeAnchor(d->joint[j], c[0], c[1], c[2]);
            dJointSetHingeAxis(d->joint[j], pose->axis[q][0], pose->axis[q][1], pose->axis[q][2]);
            d->amotor[j] = dJointCreateAMotor(d->world, 0);
            dJointAttach(d->amotor[j], d->body[s], parent);
            dJointSetAMotorMode(d->amotor[j], dAMotorUser);
            dJointSetAMotorNumAxes(d->amotor[j], 1);
            dJointSetAMotorAxis(d->amotor[j], 0, 1, pose->axis[q][0], pose->axis[q][1], pose->axis[q][2]);
        }
        set_stops(d, (enum hs_joint)j);
    }
}

/* the pinch meter (env.h): a block free along its axis only, held by the examiner (a slider joint to
 * the world: no rotation, no motion across the axis), who also carries its weight (no gravity) */
static void create_meter(struct dyn *d, const struct dyn_object *object)
{
    dMass mass;
    d->obj = *object;
    d->object = dBodyCreate(d->world);
    dMassSetBoxTotal(&mass, object->mass_kg, object->length_m, object->length_m, object->length_m);
    dBodySetMass(d->object, &mass);
    dBodySetPosition(d->object, object->centre_m[0], object->centre_m[1], object->centre_m[2]);
    dBodySetGravityMode(d->object, 0);
    dJointID slide = dJointCreateSlider(d->world, 0);
    dJointAttach(slide, d->object, 0);
    dJointSetSliderAxis(slide, object->axis[0], object->axis[1], object->axis[2]);
}

/* A free cylinder on the table, which carries its weight, keeps it upright, and holds it by friction. */
static void create_free_cylinder(struct dyn *d, const struct dyn_object *object)
{
    dMass mass;
    d->obj = *object;
    d->object = dBodyCreate(d->world);
    dMassSetCylinderTotal(&mass, object->mass_kg, 3, object->radius_m, object->length_m);
    dBodySetMass(d->object, &mass);
    dBodySetPosition(d->object, object->centre_m[0], object->centre_m[1], object->centre_m[2]);
    /* The table carries the cylinder's weight and keeps it upright: no vertical motion, no tilt. */
    d->table_lin = dJointCreateLMotor(d->world, 0);
    dJointAttach(d->table_lin, d->object, 0);
    dJointSetLMotorNumAxes(d->table_lin, 1);
    dJointSetLMotorAxis(d->table_lin, 0, 0, 0, 0, 1);
    dJointSetLMotorParam(d->table_lin, dParamFMax, dInfinity);
    d->table_ang = dJointCreateAMotor(d->world, 0);
    dJointAttach(d->table_ang, d->object, 0);
    dJointSetAMotorNumAxes(d->table_ang, 2);
    dJointSetAMotorAxis(d->table_ang, 0, 0, 1, 0, 0);
    dJointSetAMotorAxis(d->table_ang, 1, 0, 0, 1, 0);
    dJointSetAMotorParam(d->table_ang, dParamFMax, dInfinity);
    dJointSetAMotorParam(d->table_ang, dParamFMax2, dInfinity);
    /* Table friction on the base (object->table, env_table_friction): motor rows with target
     * velocity 0, the bound F_max and constraint force mixing 1/c, so that lambda = -c v_new up to
     * the bound (c = 0, no ramp: mixing 0, a hard bound). */
    const struct table_friction *tf = &object->table;
    const double fmax = tf->F_max_N, tmax = tf->T_max_Nm;
    const double cfm = tf->c_N_s_per_m > 0 ? 1 / tf->c_N_s_per_m : 0;
    const double cfm_yaw = tf->c_yaw_Nm_s_per_rad > 0 ? 1 / tf->c_yaw_Nm_s_per_rad : 0;
    d->table_fric = dJointCreateLMotor(d->world, 0);
    dJointAttach(d->table_fric, d->object, 0);
    dJointSetLMotorNumAxes(d->table_fric, 2);
    dJointSetLMotorAxis(d->table_fric, 0, 0, 1, 0, 0);
    dJointSetLMotorAxis(d->table_fric, 1, 0, 0, 1, 0);
    dJointSetLMotorParam(d->table_fric, dParamFMax, fmax);
    dJointSetLMotorParam(d->table_fric, dParamFMax2, fmax);
    if (fmax > 0) {
        dJointSetLMotorParam(d->table_fric, dParamCFM, cfm);
        dJointSetLMotorParam(d->table_fric, dParamCFM2, cfm);
    }
    d->table_yaw = dJointCreateAMotor(d->world, 0);
    dJointAttach(d->table_yaw, d->object, 0);
    dJointSetAMotorNumAxes(d->table_yaw, 1);
    dJointSetAMotorAxis(d->table_yaw, 0, 0, 0, 0, 1);
    dJointSetAMotorParam(d->table_yaw, dParamFMax, tmax);
    if (tmax > 0) dJointSetAMotorParam(d->table_yaw, dParamCFM, cfm_yaw);
}

struct dyn *dyn_create(const struct hand_model *m, const struct dyn_object *object, struct hs_error *err)
{
    ode_acquire();
    if (!dCheckConfiguration("ODE_double_precision")) {
        hs_fail(err, HS_EINTERNAL, "", 0, "",
                "the ODE library is not built in double precision "
                "(install Debian's libode-dev, which is)");
        ode_release();
        return NULL;
    }
    struct dyn *d = calloc(1, sizeof *d);
    if (!d) {
        hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory");
        ode_release();
        return NULL;
    }
    d->m = m;
    d->world = dWorldCreate();
    /* ODE steps a world without its own threading implementation through one process-wide default,
     * whose job list two threads would share: each world gets its own self-threaded one (the same
     * jobs in the same order in the calling thread, so the same numbers). */
    d->threading = dThreadingAllocateSelfThreadedImplementation();
    dWorldSetStepThreadingImplementation(d->world, dThreadingImplementationGetFunctions(d->threading), d->threading);
    dWorldSetGravity(d->world, m->gravity_m_per_s2[0], m->gravity_m_per_s2[1], m->gravity_m_per_s2[2]);
    dWorldSetContactSurfaceLayer(d->world, 0);
    dWorldSetAutoDisableFlag(d->world, 0);
    d->contacts = dJointGroupCreate(0);
    create_bodies(d, m);
    double zero[DOF_COUNT] = {0};
    place_bodies(d, zero, zero);
    struct hand_pose p;
    kin_forward(m, zero, &p);
    create_joints(d, &p);
    if (object && object->kind == DYN_OBJECT_METER) create_meter(d, object);
    if (object && object->kind == DYN_OBJECT_FREE_CYLINDER) create_free_cylinder(d, object);
    return d;
}

void dyn_destroy(struct dyn *d)
{
    if (!d) return;
    dJointGroupDestroy(d->contacts);
    dWorldDestroy(d->world); /* destroys bodies and joints */
    dThreadingFreeImplementation(d->threading);
    free(d);
    ode_release();
}

void dyn_set_posture(struct dyn *d, const double q[DOF_COUNT], const double qd[DOF_COUNT]) { place_bodies(d, q, qd); }

void dyn_get_coords(const struct dyn *d, double q[DOF_COUNT], double qd[DOF_COUNT])
{
    for (int j = 0; j < JOINT_COUNT; j++) {
        dJointID jt = d->joint[j];
        if (j == JOINT_CMC || j == JOINT_MCP) {
            int qf = (int)hs_joint_first_dof((enum hs_joint)j);
            /* both angles in one call: ODE builds the cross frame once and turns it by 180 degrees about
             * the bisector of the two axes for the second angle, which is the frame the single getter
             * builds for it (that turn swaps the axes and keeps the frame right-handed), so the two differ
             * by round-off only, at about half the cost */
            dJointGetUniversalAngles(jt, &q[qf + 1], &q[qf]);
            if (qd) {
                qd[qf] = dJointGetUniversalAngle2Rate(jt);
                qd[qf + 1] = dJointGetUniversalAngle1Rate(jt);
            }
        } else {
            int k = (int)hs_joint_first_dof((enum hs_joint)j);
            q[k] = dJointGetHingeAngle(jt);
            if (qd) qd[k] = dJointGetHingeAngleRate(jt);
        }
    }
}

void dyn_segment_pose(const struct dyn *d, enum hs_segment s, double origin[3], double R[9])
{
    const dReal *pos = dBodyGetPosition(d->body[s]);
    const dReal *r = dBodyGetRotation(d->body[s]);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) R[3 * i + j] = r[4 * i + j];
    double half = 0.5 * d->m->seg[s].length_m;
    for (int i = 0; i < 3; i++) origin[i] = pos[i] - half * R[3 * i];
}

void dyn_object_state(const struct dyn *d, double c[3], double *yaw, double v[3], double w[3])
{
    if (!d->object) {
        for (int i = 0; i < 3; i++) c[i] = v[i] = w[i] = 0;
        if (yaw) *yaw = 0;
        return;
    }
    const dReal *p = dBodyGetPosition(d->object), *lv = dBodyGetLinearVel(d->object),
                *av = dBodyGetAngularVel(d->object), *R = dBodyGetRotation(d->object);
    for (int i = 0; i < 3; i++) {
        c[i] = p[i];
        v[i] = lv[i];
        w[i] = av[i];
    }
    if (yaw) *yaw = atan2(R[4], R[0]);
}

/* Amotor row `axis` of joint j: a damper of coefficient K toward the moment Q0 (cfm = 1/K, vel = Q0/K, no
 * force bound), or no row (FMax 0) when K is below K_MIN */
static void set_row(struct dyn *d, int j, int axis, double Q0, double K)
{
    static const int vel[3] = {dParamVel, dParamVel2, dParamVel3};
    static const int fmax[3] = {dParamFMax, dParamFMax2, dParamFMax3};
    static const int cfm[3] = {dParamCFM, dParamCFM2, dParamCFM3};
    dJointID am = d->amotor[j];
    if (K < K_MIN_NM_S_PER_RAD) {
        if (!d->motor_off[j][axis]) dJointSetAMotorParam(am, fmax[axis], 0);
        d->motor_off[j][axis] = 1;
        return;
    }
    dJointSetAMotorParam(am, cfm[axis], 1.0 / K);
    dJointSetAMotorParam(am, vel[axis], Q0 / K);
    dJointSetAMotorParam(am, fmax[axis], dInfinity);
    d->motor_off[j][axis] = 0;
}

/* The joint moments: DoF k's as an amotor row of slope K[k] toward Q0[k] where K[k] >= K_MIN (not fused), else
 * as a plain torque Q0[k]; K = NULL: every one a plain torque */
static void apply_moments(struct dyn *d, const double Q0[DOF_COUNT], const double *K_Nm_s_per_rad)
{
    if (!K_Nm_s_per_rad && d->rows_off) { /* every moment a torque, and every row already off (set_row) */
        for (int j = 0; j < JOINT_COUNT; j++) {
            const int qf = (int)hs_joint_first_dof((enum hs_joint)j);
            if (j == JOINT_CMC || j == JOINT_MCP) dJointAddUniversalTorques(d->joint[j], Q0[qf + 1], Q0[qf]);
            else dJointAddHingeTorque(d->joint[j], Q0[qf]);
        }
        return;
    }
    double explicit_Q[DOF_COUNT] = {0};
    for (int j = 0; j < JOINT_COUNT; j++) {
        const int qf = (int)hs_joint_first_dof((enum hs_joint)j), n = (j == JOINT_CMC || j == JOINT_MCP) ? 2 : 1;
        for (int a = 0; a < n; a++) {
            const int k = qf + a;
            const double K = d->m->fused[k] || !K_Nm_s_per_rad ? 0 : K_Nm_s_per_rad[k];
            set_row(d, j, a, Q0[k], K);
            if (K < K_MIN_NM_S_PER_RAD) explicit_Q[k] = Q0[k];
        }
        if (n == 2) dJointAddUniversalTorques(d->joint[j], explicit_Q[qf + 1], explicit_Q[qf]);
        else dJointAddHingeTorque(d->joint[j], explicit_Q[qf]);
    }
    d->rows_off = !K_Nm_s_per_rad;
}

/* ODE contact joints for the constraint-row contacts (dyn_step_rows) */
static void add_contact_rows(struct dyn *d, int nc, const struct dyn_contact *contact, double dt)
{
    for (int c = 0; c < nc; c++) {
        const struct dyn_contact *ct = &contact[c];
        dContact con;
        memset(&con, 0, sizeof con);
        con.surface.mode = dContactSoftERP | dContactSoftCFM | dContactSlip1 | dContactSlip2;
        con.surface.soft_erp = 1.0;
        con.surface.soft_cfm = 1.0 / ct->k_N_s_per_m;
        /* friction as two unbounded damper rows (mu = infinity: ODE factorises them directly) */
        const double slip = ct->friction_c_N_s_per_m > 0 ? 1.0 / ct->friction_c_N_s_per_m : 0;
        con.surface.mu = slip > 0 ? dInfinity : 0;
        con.surface.slip1 = con.surface.slip2 = slip;
        for (int i = 0; i < 3; i++) {
            con.geom.pos[i] = ct->point_m[i];
            con.geom.normal[i] = ct->normal[i];
        }
        /* ODE's normal row: separation rate v_new = erp depth / dt - cfm lambda. With erp = 1 and
         * depth = F0 dt / k this is lambda = F0 - k v_new = F0 + k (penetration rate). */
        con.geom.depth = ct->F0_N > 0 ? ct->F0_N * dt / ct->k_N_s_per_m : 0;
        dJointID cj = dJointCreateContact(d->world, d->contacts, &con);
        dJointAttach(cj, d->body[ct->seg], ct->other_seg >= 0 ? d->body[ct->other_seg] : ct->on_object ? d->object : 0);
        dJointSetFeedback(cj, &d->feedback[c]);
        d->contact_joint[c] = cj;
    }
}

/* plain point forces: on the segment, the opposite on the other digit's segment or the free object */
static void add_forces(struct dyn *d, int nforces, const struct dyn_force *force)
{
    for (int f = 0; f < nforces && f < DYN_MAX_CONTACTS; f++) {
        const struct dyn_force *F = &force[f];
        dBodyAddForceAtPos(d->body[F->seg], F->force_N[0], F->force_N[1], F->force_N[2], F->point_m[0], F->point_m[1],
                           F->point_m[2]);
        if (F->other_seg >= 0)
            dBodyAddForceAtPos(d->body[F->other_seg], -F->force_N[0], -F->force_N[1], -F->force_N[2], F->point_m[0],
                               F->point_m[1], F->point_m[2]);
        else if (F->on_object && d->object)
            dBodyAddForceAtPos(d->object, -F->force_N[0], -F->force_N[1], -F->force_N[2], F->point_m[0], F->point_m[1],
                               F->point_m[2]);
    }
}

void dyn_step(struct dyn *d, const struct dyn_inputs *in, double dt, struct dyn_outputs *out)
{
    apply_moments(d, in->Q0_Nm, in->K_Nm_s_per_rad);
    int nc = in->ncontacts < DYN_MAX_CONTACTS ? in->ncontacts : DYN_MAX_CONTACTS;
    add_contact_rows(d, nc, in->contact, dt);
    add_forces(d, in->nforces, in->force);
    dWorldStep(d->world, dt);
    if (out) {
        memset(out, 0, sizeof *out);
        for (int c = 0; c < nc; c++)
            for (int i = 0; i < 3; i++) out->contact_force_N[c][i] = d->feedback[c].f1[i];
    }
    dJointGroupEmpty(d->contacts);
}

/* dyn_step with every moment a plain torque and no contact rows, without filling a struct dyn_inputs
 * (2 kB) at every step of the default integrator: the same calls into ODE in the same order */
void dyn_step_forces(struct dyn *d, const double joint_moment_Nm[DOF_COUNT], int nforces, const struct dyn_force *force,
                     double dt)
{
    apply_moments(d, joint_moment_Nm, NULL);
    add_forces(d, nforces, force);
    dWorldStep(d->world, dt);
    dJointGroupEmpty(d->contacts);
}

/* Swap each joint's stop ERP with erp[j] (universal joints: both axes), so that a second call with
 * the same array puts the first call's values back. */
static void swap_stop_erp(struct dyn *d, dReal erp[JOINT_COUNT][2])
{
    for (int j = 0; j < JOINT_COUNT; j++) {
        dReal was[2];
        if (j == JOINT_CMC || j == JOINT_MCP) {
            was[0] = dJointGetUniversalParam(d->joint[j], dParamStopERP);
            was[1] = dJointGetUniversalParam(d->joint[j], dParamStopERP2);
            dJointSetUniversalParam(d->joint[j], dParamStopERP, erp[j][0]);
            dJointSetUniversalParam(d->joint[j], dParamStopERP2, erp[j][1]);
        } else {
            was[0] = dJointGetHingeParam(d->joint[j], dParamStopERP), was[1] = 0;
            dJointSetHingeParam(d->joint[j], dParamStopERP, erp[j][0]);
        }
        erp[j][0] = was[0], erp[j][1] = was[1];
    }
}

void dyn_project_velocities(struct dyn *d)
{
    /* an impulse through the joints and nothing else: no gravity, no amotor rows, no error reduction
     * (neither the joints' nor their stops': the posture is exact, and a stop's erp over so short a
     * step would be a velocity of erp x overlap / 1e-8 s) */
    dVector3 g;
    dWorldGetGravity(d->world, g);
    const dReal erp = dWorldGetERP(d->world);
    dReal stop_erp[JOINT_COUNT][2] = {{0}};
    dWorldSetGravity(d->world, 0, 0, 0);
    dWorldSetERP(d->world, 0);
    for (int j = 0; j < JOINT_COUNT; j++)
        for (int a = 0; a < 3; a++) set_row(d, j, a, 0, 0);
    swap_stop_erp(d, stop_erp); /* 0 now, the joints' own kept */
    dWorldStep(d->world, 1e-8);
    dWorldSetGravity(d->world, g[0], g[1], g[2]);
    dWorldSetERP(d->world, erp);
    swap_stop_erp(d, stop_erp); /* the joints' own back */
}

void dyn_step_rows(struct dyn *d, const double Q0_Nm[DOF_COUNT], const double K_Nm_s_per_rad[DOF_COUNT], int ncontacts,
                   const struct dyn_contact *contact, double dt, double contact_force_N[][3])
{
    struct dyn_inputs in;
    struct dyn_outputs out;
    memset(&in, 0, sizeof in);
    memcpy(in.Q0_Nm, Q0_Nm, sizeof in.Q0_Nm);
    memcpy(in.K_Nm_s_per_rad, K_Nm_s_per_rad, sizeof in.K_Nm_s_per_rad);
    in.ncontacts = ncontacts < DYN_MAX_CONTACTS ? ncontacts : DYN_MAX_CONTACTS;
    memcpy(in.contact, contact, (size_t)in.ncontacts * sizeof *contact);
    dyn_step(d, &in, dt, &out);
    for (int k = 0; k < in.ncontacts; k++)
        memcpy(contact_force_N[k], out.contact_force_N[k], sizeof out.contact_force_N[k]);
}

static void get_body(dBodyID b, double *x)
{
    const dReal *p = dBodyGetPosition(b), *q = dBodyGetQuaternion(b), *v = dBodyGetLinearVel(b),
                *w = dBodyGetAngularVel(b);
    for (int i = 0; i < 3; i++) x[i] = p[i], x[7 + i] = v[i], x[10 + i] = w[i];
    for (int i = 0; i < 4; i++) x[3 + i] = q[i];
}

static void set_body(dBodyID b, const double *x)
{
    dQuaternion q = {x[3], x[4], x[5], x[6]};
    dBodySetPosition(b, x[0], x[1], x[2]);
    dBodySetQuaternion(b, q);
    dBodySetLinearVel(b, x[7], x[8], x[9]);
    dBodySetAngularVel(b, x[10], x[11], x[12]);
}

void dyn_save_bodies(struct dyn *d, double state[DYN_BODY_STATE_COUNT])
{
    memset(state, 0, DYN_BODY_STATE_COUNT * sizeof *state);
    for (int s = 0; s < SEG_COUNT; s++) get_body(d->body[s], state + 13 * s);
    if (d->object) get_body(d->object, state + 13 * SEG_COUNT);
    /* ODE renormalises a quaternion it is given, which moves its last bit about one time in three
     * (and a few quaternions have no exact preimage at all): the world is set to what a restore of
     * this state gives, so that the run goes on from the same numbers as every restored copy */
    dyn_set_bodies(d, state);
}

void dyn_set_bodies(struct dyn *d, const double state[DYN_BODY_STATE_COUNT])
{
    for (int s = 0; s < SEG_COUNT; s++) set_body(d->body[s], state + 13 * s);
    if (d->object) set_body(d->object, state + 13 * SEG_COUNT);
}

double dyn_energy(const struct dyn *d)
{
    double E = 0;
    for (int s = 0; s < SEG_COUNT; s++) {
        dMass mass;
        dBodyGetMass(d->body[s], &mass);
        const dReal *v = dBodyGetLinearVel(d->body[s]), *w = dBodyGetAngularVel(d->body[s]);
        const dReal *R = dBodyGetRotation(d->body[s]), *p = dBodyGetPosition(d->body[s]);
        /* angular velocity in the body frame: w_b = R^T w */
        double wb[3];
        for (int i = 0; i < 3; i++) wb[i] = R[i] * w[0] + R[4 + i] * w[1] + R[8 + i] * w[2];
        double rot = 0;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) rot += wb[i] * mass.I[4 * i + j] * wb[j];
        E += 0.5 * mass.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.5 * rot;
        E -= mass.mass *
             (d->m->gravity_m_per_s2[0] * p[0] + d->m->gravity_m_per_s2[1] * p[1] + d->m->gravity_m_per_s2[2] * p[2]);
    }
    return E;
}
