/* test_export_engines.c: the exported MJCF simulates a study as handsim does (docs/export.md, "Two
 * engines on one study"). palmar_dynamic case 4 exported with its run: from keyframe hold, with the held
 * controls, MuJoCo keeps the cylinder where handsim holds it and grips it with handsim's force; from
 * keyframe start the object is clear of the hand. flex_demo's schedule (the CSV beside the XML) replayed
 * in MuJoCo follows handsim's joint angles within the tolerance the passive fit's error implies. This
 * test links MuJoCo; the simulator does not. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "handsim_run.h"
#include "scene_fixture.h"
#include "export.h"
#include "sim.h"
#include <mujoco/mujoco.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char tmpdir[256];

static int setup(void **state)
{
    if (!make_tmp(tmpdir, sizeof tmpdir, "test-export-engines")) return -1;
    return setup_model(state);
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

/* `handsim export --mjcf <tmp>/<name>.xml SCENE [--case C]` (which runs the case) and MuJoCo's model. */
static mjModel *export_scene(const char *name, const char *scene, const char *case_name, char *xml, size_t n)
{
    char errp[400], msg[1000] = "";
    snprintf(xml, n, "%s/%s.xml", tmpdir, name);
    snprintf(errp, sizeof errp, "%s/%s.err", tmpdir, name);
    const char *a1[] = {"export", "--mjcf", xml, scene, "--case", case_name, NULL};
    const char *a2[] = {"export", "--mjcf", xml, scene, NULL};
    int rc = handsim_run(case_name ? a1 : a2, errp, 120);
    if (rc) {
        char *t = read_all(errp, NULL);
        print_error("export: %s\n", t ? t : "");
        free(t);
    }
    assert_int_equal(rc, 0);
    mjModel *mm = mj_loadXML(xml, NULL, msg, sizeof msg);
    if (!mm) print_error("mj_loadXML(%s): %s\n", xml, msg);
    assert_non_null(mm);
    return mm;
}

static int key_id(const mjModel *mm, const char *name)
{
    int k = mj_name2id(mm, mjOBJ_KEY, name);
    if (k < 0) fail_msg("no keyframe '%s'", name);
    return k;
}

/* The normal force of MuJoCo's contacts between the bodies in [b_lo, b_hi] and the object's geom
 * (mj_contactForce: the first component, in the contact frame, is the normal force). */
static double normal_force_on_object(const mjModel *mm, const mjData *md, int b_lo, int b_hi)
{
    int obj = mj_name2id(mm, mjOBJ_GEOM, "object");
    double sum = 0;
    for (int i = 0; i < md->ncon; i++) {
        const mjContact *c = &md->contact[i];
        int other = c->geom1 == obj ? c->geom2 : c->geom2 == obj ? c->geom1 : -1;
        if (other < 0) continue;
        int b = mm->geom_bodyid[other];
        if (b < b_lo || b > b_hi) continue;
        double f[6];
        mj_contactForce(mm, md, i, f);
        sum += f[0];
    }
    return sum;
}

/* handsim's run of a case, every step: q and the grip by time */
#define MAX_STEPS 4000
struct traj {
    int n;
    double t_s[MAX_STEPS], q[MAX_STEPS][DOF_COUNT], grip_N[MAX_STEPS], obj_m[MAX_STEPS][2];
};

static int record(void *ctx, const struct sim *sim, const char *case_name, int index, char *msg, size_t n)
{
    struct traj *tr = ctx;
    (void)case_name, (void)msg, (void)n;
    if (index == 0 || tr->n == MAX_STEPS) return 0;
    tr->t_s[tr->n] = sim->s.t_s;
    memcpy(tr->q[tr->n], sim->s.q_rad, sizeof tr->q[0]);
    tr->grip_N[tr->n] = sim_index_grip_N(&sim->s);
    tr->obj_m[tr->n][0] = sim->s.obj.centre_m[0], tr->obj_m[tr->n][1] = sim->s.obj.centre_m[1];
    tr->n++;
    return 0;
}

static int at_time(const struct traj *tr, double t)
{
    int best = 0;
    for (int i = 0; i < tr->n; i++)
        if (fabs(tr->t_s[i] - t) < fabs(tr->t_s[best] - t)) best = i;
    return best;
}

/* palmar_dynamic case 1 (case 4 until the opening criterion, which it no longer holds): from keyframe hold, with the held controls, 1 s in MuJoCo. The object stays
 * held (it moves less than 0.5 cm in the table's plane: the table carries its weight in both engines,
 * so a grasp that fails lets it slide out, not fall) and the index's normal force on it is within 20%
 * of handsim's at the same time of its run. */
static void test_hold_grasp_in_mujoco(void **state)
{
    (void)state;
    char xml[400];
    mjModel *mm = export_scene("grasp1", "scenes/palmar_dynamic.cfg", "1", xml, sizeof xml);
    static struct traj tr;
    tr.n = 0;
    run_case_every_step("scenes/palmar_dynamic.cfg", "1", 0.001, record, &tr);
    assert_true(tr.n > 1500);
    mjData *md = mj_makeData(mm);
    const int k = key_id(mm, "hold");
    mj_resetDataKeyframe(mm, md, k);
    memcpy(md->ctrl, mm->key_ctrl + k * mm->nu, sizeof(mjtNum) * (size_t)mm->nu);
    const double t_hold = md->time;
    int jx = mj_name2id(mm, mjOBJ_JOINT, "object_x"), jy = mj_name2id(mm, mjOBJ_JOINT, "object_y");
    const double x0 = md->qpos[mm->jnt_qposadr[jx]], y0 = md->qpos[mm->jnt_qposadr[jy]];
    const int b_lo = mj_name2id(mm, mjOBJ_BODY, "index_PP"), b_hi = mj_name2id(mm, mjOBJ_BODY, "index_DP");
    mj_forward(mm, md);
    double grip_start = normal_force_on_object(mm, md, b_lo, b_hi), moved_max = 0, grip_mj = 0;
    const int nsteps = (int)lround(1.0 / mm->opt.timestep), navg = nsteps / 10;
    for (int i = 1; i <= nsteps; i++) {
        mj_step(mm, md);
        double dx = md->qpos[mm->jnt_qposadr[jx]] - x0, dy = md->qpos[mm->jnt_qposadr[jy]] - y0;
        moved_max = fmax(moved_max, hypot(dx, dy));
        if (i > nsteps - navg) grip_mj += normal_force_on_object(mm, md, b_lo, b_hi) / navg; /* the last 0.1 s */
    }
    /* each pad: MuJoCo's normal force at the end, against handsim's at the same time (the pads share the
     * grip differently when the contacts are stiff: docs/export.md) */
    for (int g = 0; g < mm->ngeom; g++) {
        if (!mm->geom_contype[g] || g == mj_name2id(mm, mjOBJ_GEOM, "object")) continue;
        double Fg = normal_force_on_object(mm, md, mm->geom_bodyid[g], mm->geom_bodyid[g]);
        if (Fg > 0) print_message("  MuJoCo %s on the object: %.3f N\n", mj_id2name(mm, mjOBJ_GEOM, g), Fg);
    }
    int h = at_time(&tr, t_hold), e = at_time(&tr, t_hold + 1.0);
    double grip_hs = 0;
    for (int i = e - navg + 1; i <= e; i++) grip_hs += tr.grip_N[i] / navg;
    print_message("hold (t = %.3f s): handsim grip %.3f N at the hold, %.3f N 1 s later; MuJoCo %.3f N at the hold, "
                  "%.3f N over its last 0.1 s (%.1f%%); the object moved at most %.3f cm in MuJoCo (handsim %.3f cm)\n",
                  t_hold, tr.grip_N[h], grip_hs, grip_start, grip_mj, 100 * (grip_mj / grip_hs - 1), 100 * moved_max,
                  100 * hypot(tr.obj_m[e][0] - tr.obj_m[h][0], tr.obj_m[e][1] - tr.obj_m[h][1]));
    assert_true(grip_hs > 1); /* a real grip */
    assert_true(moved_max < 0.005);
    assert_true(fabs(grip_mj - grip_hs) < 0.2 * grip_hs);
    mj_deleteData(md);
    mj_deleteModel(mm);
}

/* Keyframe start of palmar_dynamic case 4: the case's initial state, the object clear of the hand (no
 * MuJoCo contact with it, where MuJoCo's default pose, 0 deg, puts the thumb 1.5-2.6 cm inside it),
 * the activations those of the opened hand (EPB, APB at the scenes' 0.79, EI at the case's 0.18). */
static void test_start_keyframe_clear_of_object(void **state)
{
    (void)state;
    char xml[400];
    mjModel *mm = export_scene("start4", "scenes/palmar_dynamic.cfg", "4", xml, sizeof xml);
    mjData *md = mj_makeData(mm);
    int obj = mj_name2id(mm, mjOBJ_GEOM, "object"), palm = mj_name2id(mm, mjOBJ_GEOM, "palm");
    assert_true(obj >= 0 && palm >= 0);
    assert_int_equal(mm->geom_bodyid[palm], 0); /* the palm is the world's */
    int at_zero = 0;
    mj_forward(mm, md); /* the default pose */
    for (int i = 0; i < md->ncon; i++)
        at_zero += (md->contact[i].geom1 == obj || md->contact[i].geom2 == obj) && md->contact[i].dist < 0;
    mj_resetDataKeyframe(mm, md, key_id(mm, "start"));
    mj_forward(mm, md);
    int touching = 0;
    for (int i = 0; i < md->ncon; i++) touching += md->contact[i].geom1 == obj || md->contact[i].geom2 == obj;
    print_message("start: %d contacts with the object (at 0 deg: %d penetrating)\n", touching, at_zero);
    assert_true(at_zero > 0); /* the keyframe is needed */
    assert_int_equal(touching, 0);
    assert_float_equal(md->time, 0, 0);
    assert_float_equal(md->act[MUS_EPB], 0.79, 1e-12); /* the scenes' opening criterion */
    assert_float_equal(md->act[MUS_APB], 0.79, 1e-12);
    assert_float_equal(md->act[MUS_EI], 0.18, 1e-12);
    mj_deleteData(md);
    mj_deleteModel(mm);
}

/* The schedule CSV beside an export: knots t and ctrl (every actuator), at most MAX_KNOTS. */
#define MAX_KNOTS 256
struct schedule {
    int n;
    double t[MAX_KNOTS], u[MAX_KNOTS][MUS_COUNT];
};

static void read_schedule(const char *path, struct schedule *S)
{
    FILE *f = fopen(path, "r");
    if (!f) fail_msg("no schedule %s", path);
    char line[4096];
    S->n = 0;
    int header = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        if (!header) { /* the columns are the actuators, in order */
            char want[1024] = "time_s";
            for (int u = 0; u < MUS_COUNT; u++) strcat(want, ","), strcat(want, hs_muscle_abbr[u]);
            assert_int_equal(strncmp(line, want, strlen(want)), 0);
            header = 1;
            continue;
        }
        assert_true(S->n < MAX_KNOTS);
        char *p = line;
        S->t[S->n] = strtod(p, &p);
        for (int u = 0; u < MUS_COUNT; u++) {
            assert_int_equal(*p, ',');
            S->u[S->n][u] = strtod(p + 1, &p);
        }
        S->n++;
    }
    fclose(f);
    assert_true(S->n >= 2);
}

/* The loop docs/export.md gives a MuJoCo user: before each mj_step, ctrl = the schedule at d->time,
 * linear between knots, held outside them. */
static void apply_schedule(const struct schedule *S, const mjModel *mm, mjData *md)
{
    int k = 0;
    while (k + 1 < S->n && S->t[k + 1] <= md->time) k++;
    double w = k + 1 < S->n && md->time > S->t[k] ? (md->time - S->t[k]) / (S->t[k + 1] - S->t[k]) : 0;
    for (int u = 0; u < mm->nu; u++) md->ctrl[u] = S->u[k][u] + w * (k + 1 < S->n ? S->u[k + 1][u] - S->u[k][u] : 0);
}

/* MuJoCo from keyframe start, ctrl from the schedule before every step of dt_s (a divisor of the model's
 * step): q at every model step into tr. */
static void mujoco_replay(mjModel *mm, const struct schedule *S, int nsteps, int substeps, struct traj *tr)
{
    mjData *md = mj_makeData(mm);
    mj_resetDataKeyframe(mm, md, key_id(mm, "start"));
    const double dt = mm->opt.timestep;
    mm->opt.timestep = dt / substeps;
    tr->n = 0;
    for (int i = 0; i < nsteps; i++) {
        tr->t_s[i] = md->time;
        for (int d = 0; d < DOF_COUNT; d++)
            tr->q[i][d] = md->qpos[mm->jnt_qposadr[mj_name2id(mm, mjOBJ_JOINT, hs_dof_name[d])]];
        tr->n++;
        for (int k = 0; k < substeps; k++) {
            apply_schedule(S, mm, md);
            mj_step(mm, md);
        }
    }
    mm->opt.timestep = dt;
    mj_deleteData(md);
}

/* handsim itself driven by the CSV (sim_init at the trajectory's first posture, alpha from the schedule
 * before every step, as run_dynamic does), model hm, substeps steps per ms: q at every ms into tr. */
static void handsim_replay(const struct hand_model *hm, const struct schedule *S, const double q0[DOF_COUNT],
                           int nsteps, int substeps, struct traj *tr)
{
    struct environment env = environment_default();
    struct sim s;
    struct hs_error err = {0};
    double a0[MUS_COUNT];
    memcpy(a0, S->u[0], sizeof a0);
    assert_int_equal(sim_init(&s, hm, &env, q0, a0, &err), HS_OK);
    tr->n = 0;
    for (int i = 0; i < nsteps; i++) {
        tr->t_s[i] = s.s.t_s;
        memcpy(tr->q[i], s.s.q_rad, sizeof tr->q[0]);
        tr->n++;
        for (int j = 0; j < substeps; j++) {
            int k = 0;
            while (k + 1 < S->n && S->t[k + 1] <= s.s.t_s) k++;
            double w = k + 1 < S->n && s.s.t_s > S->t[k] ? (s.s.t_s - S->t[k]) / (S->t[k + 1] - S->t[k]) : 0;
            for (int u = 0; u < MUS_COUNT; u++)
                s.s.alpha[u] = S->u[k][u] + w * (k + 1 < S->n ? S->u[k + 1][u] - S->u[k][u] : 0);
            assert_int_equal(sim_step(&s, 0.001 / substeps, &err), HS_OK);
        }
    }
    sim_free(&s);
}

/* The passive law of every DoF replaced by a linear spring M = -k (q - q_ref) (no loop, damping B): two
 * equal exponentials of a small rate eps, k/(2 eps) [exp(eps (q_ref - q)) - exp(eps (q - q_ref))] =
 * -k sinh(eps x)/eps, within (eps x)^2/6 = 4e-7 of -k x over 1.5 rad at eps = 1e-3 per rad. */
static void linear_passive(struct hand_model *hm, const double k[DOF_COUNT], const double ref[DOF_COUNT])
{
    const double eps = 1e-3;
    for (int d = 0; d < DOF_COUNT; d++) {
        struct passive_params *p = &hm->passive[d];
        p->rest_rad = ref[d];
        struct passive_branch b = {k[d] / (2 * eps), eps, k[d] / (2 * eps), eps};
        p->load = p->unload = b;
    }
}

static double traj_diff(const struct traj *a, const struct traj *b, int d)
{
    double w = 0;
    for (int i = 0; i < a->n && i < b->n; i++) w = fmax(w, fabs(a->q[i][d] - b->q[i][d]) / HS_DEG);
    return w;
}

/* The engines' own difference on the same laws, deg: MuJoCo (frictionloss off) against handsim with the
 * exported linear passive law and no loop term, both at 0.1 ms, where each has converged in its step
 * (at flex_demo's 1 ms the two integrators' own errors differ by up to 6 deg at the light DIP). What
 * remains: the muscles' force-velocity term, linearised at one excess length in the export, and their
 * stiffness, exact at one activation (export_muscle_gain_at); docs/export.md gives the figures. */
#define ENGINE_TOL_DEG 3.0

/* flex_demo's schedule replayed in MuJoCo from keyframe start, at the scene's step as a user would.
 * Tolerance per DoF: how far the exported linear passive law alone moves handsim's own trajectory
 * (handsim run with it at the same step, measured here) plus ENGINE_TOL_DEG. The first part is large
 * where the joint sweeps its range (MCP, PIP, DIP by 50-80 deg): handsim's passive moment is
 * exponential and stiffens toward the range's ends, and MuJoCo's joint spring is linear. */
static void test_flex_demo_replayed_in_mujoco(void **state)
{
    (void)state;
    char xml[400], csv[400];
    mjModel *mm = export_scene("flex", "scenes/flex_demo.cfg", NULL, xml, sizeof xml);
    snprintf(csv, sizeof csv, "%s/flex_schedule.csv", tmpdir);
    static struct schedule S;
    read_schedule(csv, &S);
    assert_true(S.n <= 8); /* small: flex_demo's schedule is piecewise linear with 6 corners */
    static struct traj run, again, lin, lin_fine, mj, mj_fine;
    run.n = 0;
    run_case_every_step("scenes/flex_demo.cfg", NULL, 0.001, record, &run);
    assert_true(run.n > 1000);
    /* the CSV is the run's schedule: handsim driven by it takes the same steps */
    handsim_replay(&M, &S, run.q[0], run.n, 1, &again);
    /* handsim with the exported passive law, as MuJoCo read it */
    static struct hand_model ML;
    ML = M;
    double k[DOF_COUNT], ref[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) {
        int j = mj_name2id(mm, mjOBJ_JOINT, hs_dof_name[d]);
        k[d] = mm->jnt_stiffness[j], ref[d] = mm->qpos_spring[mm->jnt_qposadr[j]];
        assert_float_equal(mm->dof_damping[mm->jnt_dofadr[j]], M.passive[d].viscous_Nm_s_per_rad, 1e-15);
    }
    linear_passive(&ML, k, ref);
    handsim_replay(&ML, &S, run.q[0], run.n, 1, &lin);
    handsim_replay(&ML, &S, run.q[0], run.n, 10, &lin_fine);
    mujoco_replay(mm, &S, run.n, 1, &mj);
    for (int i = 0; i < mm->nv; i++) mm->dof_frictionloss[i] = 0;
    mujoco_replay(mm, &S, run.n, 10, &mj_fine);
    double fit[DOF_COUNT], engine[DOF_COUNT], study[DOF_COUNT], again_deg[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) {
        double moved = 0;
        for (int i = 0; i < run.n; i++) moved = fmax(moved, fabs(run.q[i][d] - run.q[0][d]) / HS_DEG);
        fit[d] = traj_diff(&run, &lin, d), engine[d] = traj_diff(&mj_fine, &lin_fine, d),
        study[d] = traj_diff(&mj, &run, d);
        again_deg[d] = traj_diff(&run, &again, d);
        print_message(
            "flex_demo %-9s moves %5.1f deg; MuJoCo within %6.3f deg of handsim (tolerance %6.3f = passive fit "
            "%6.3f + %.1f); engines on the same laws %6.3f deg\n",
            hs_dof_name[d], moved, study[d], fit[d] + ENGINE_TOL_DEG, fit[d], ENGINE_TOL_DEG, engine[d]);
    }
    for (int d = 0; d < DOF_COUNT; d++) {
        assert_true(again_deg[d] < 1e-9);
        assert_true(engine[d] < ENGINE_TOL_DEG);
        assert_true(study[d] < fit[d] + ENGINE_TOL_DEG);
    }
    mj_deleteModel(mm);
}

/* MuJoCo's normal force between a body of the thumb and a body of the index (the digit pairs), N. */
static double digit_force_mj(const mjModel *mm, const mjData *md)
{
    double F = 0;
    for (int i = 0; i < md->ncon; i++) {
        const int b1 = mm->geom_bodyid[md->contact[i].geom1], b2 = mm->geom_bodyid[md->contact[i].geom2];
        const char *n1 = mj_id2name(mm, mjOBJ_BODY, b1), *n2 = mj_id2name(mm, mjOBJ_BODY, b2);
        if (!n1 || !n2 || strncmp(n1, "thumb", 5) != 0 || strncmp(n2, "index", 5) != 0) continue;
        mjtNum f6[6];
        mj_contactForce(mm, md, i, f6);
        F += f6[0];
    }
    return F;
}

/* MuJoCo from the hold of run (posture, activations; controls act), nsteps steps: the digits' contact force. */
static double digit_force_at(const mjModel *mm, const struct export_run *run, const double act[MUS_COUNT], int nsteps)
{
    mjData *md = mj_makeData(mm);
    for (int d = 0; d < DOF_COUNT; d++)
        md->qpos[mm->jnt_qposadr[mj_name2id(mm, mjOBJ_JOINT, hs_dof_name[d])]] = run->hold.q_rad[d];
    for (int u = 0; u < MUS_COUNT; u++) {
        const int a = mj_name2id(mm, mjOBJ_ACTUATOR, hs_muscle_abbr[u]);
        md->ctrl[a] = act[u];
        if (a - (mm->nu - mm->na) >= 0) md->act[a - (mm->nu - mm->na)] = run->hold.act[u]; /* stateful ones last */
    }
    for (int i = 0; i < nsteps; i++) mj_step(mm, md);
    const double F = digit_force_mj(mm, md);
    mj_deleteData(md);
    return F;
}

/* A held tip pinch between the digits, exported with the digit contact (export_mjcf's pairs): the thumb's distal
 * pad on the index (the posture of tests/test_digit_contact.c), every DoF fused but the thumb's MP and the index's
 * PIP, FPL at 40 % and FDS at 20 %. handsim holds it 1 s (4.1 N between the digits); the export is given that hold
 * as its run: muscle gains exact at the hold's activations and lengths, passive springs fitted within 10 deg of
 * it (export.h), and each pad's capsule shrunk by its share of the digits' overlap (padseries.h: the two soft
 * pads in series), so that MuJoCo's stiff contact meets where handsim's pads balance. MuJoCo from the hold holds
 * 1 s more; its force between the digits over the last 0.1 s agrees with handsim's within DIGIT_TOL. What
 * remains between them: the stiff contact does not follow the pads' compliance as the posture moves, and the
 * linear springs are not handsim's exponential passive law (docs/export.md). Without the pairs (no digit
 * contact) nothing acts between the digits. */
#define DIGIT_TOL 0.15
static void test_tip_pinch_between_digits_in_mujoco(void **state)
{
    (void)state;
    static const double deg[DOF_COUNT] = {-10, 0, 40, 20, 60, 0, 30, 0};
    static struct hand_model H;
    H = M;
    double q0[DOF_COUNT], act[MUS_COUNT] = {0};
    for (int d = 0; d < DOF_COUNT; d++)
        q0[d] = deg[d] * HS_DEG, H.fused[d] = d != DOF_MP_FLEX && d != DOF_PIP_FLEX, H.fused_rad[d] = q0[d];
    act[MUS_FPL] = 0.4, act[MUS_FDS] = 0.2;
    struct environment env = environment_default();
    env.digit_contact = 1;
    struct sim s;
    struct hs_error err = {0};
    assert_int_equal(sim_init(&s, &H, &env, q0, act, &err), HS_OK);
    for (int i = 0; i < 1000; i++) assert_int_equal(sim_step(&s, 0.001, &err), HS_OK);
    double F_hs = 0, F_hs1, dF[3];
    memcpy(dF, s.s.digit_force_N, sizeof dF);
    F_hs1 = sqrt(dF[0] * dF[0] + dF[1] * dF[1] + dF[2] * dF[2]);
    static struct export_run run;
    memset(&run, 0, sizeof run);
    run.have_hold = run.have_range = 1;
    run.hold.t_s = s.s.t_s;
    memcpy(run.hold.q_rad, s.s.q_rad, sizeof run.hold.q_rad);
    memcpy(run.hold.act, s.s.act, sizeof run.hold.act);
    memcpy(run.hold.alpha, act, sizeof run.hold.alpha);
    for (int d = 0; d < DOF_COUNT; d++)
        run.q_min_rad[d] = s.s.q_rad[d] - 10 * HS_DEG, run.q_max_rad[d] = s.s.q_rad[d] + 10 * HS_DEG;
    for (int u = 0; u < MUS_COUNT; u++)
        run.act_max[u] = act[u], memcpy(run.q_at_act_max_rad[u], s.s.q_rad, sizeof s.s.q_rad);
    /* each pad's share of the digits' overlap at the hold, as export_capture.c copies it from the run's state:
     * the capsules are shrunk by it (capsule_shrink_m) */
    memcpy(run.hold.pad_depth_m, s.s.pad_depth_m, sizeof run.hold.pad_depth_m);
    memcpy(run.hold.pad_normal_N, s.s.pad_normal_N, sizeof run.hold.pad_normal_N);
    assert_true(run.hold.pad_depth_m[PAD_TDP] > 0 && run.hold.pad_depth_m[PAD_IDP] > 0);
    for (int i = 0; i < 1000; i++) { /* handsim's second second, the one MuJoCo is compared with */
        assert_int_equal(sim_step(&s, 0.001, &err), HS_OK);
        memcpy(dF, s.s.digit_force_N, sizeof dF);
        if (i >= 900) F_hs += sqrt(dF[0] * dF[0] + dF[1] * dF[1] + dF[2] * dF[2]) / 100;
    }
    const double pip_hs = s.s.q_rad[DOF_PIP_FLEX];
    sim_free(&s);
    char xml[400];
    snprintf(xml, sizeof xml, "%s/digits.xml", tmpdir);
    FILE *f = fopen(xml, "w");
    assert_non_null(f);
    assert_int_equal(export_mjcf(f, &H, &env, 0.001, &run, "test_export_engines", &err), HS_OK);
    fclose(f);
    char msg[1000] = "";
    mjModel *mm = mj_loadXML(xml, NULL, msg, sizeof msg);
    if (!mm) fail_msg("MuJoCo refused %s: %s", xml, msg);
    assert_int_equal(mm->npair, 6);
    double F0_mj = digit_force_at(mm, &run, act, 1), F_mj = 0;
    for (int n = 901; n <= 1000; n += 11) F_mj += digit_force_at(mm, &run, act, n) / 10; /* over the last 0.1 s */
    print_message("tip pinch between the digits: handsim %.3f N at 1 s, %.3f N at 2 s (PIP %.2f deg); MuJoCo from the "
                  "hold %.3f N after one step, %.3f N over its last 0.1 s (%.1f%%)\n",
                  F_hs1, F_hs, pip_hs / HS_DEG, F0_mj, F_mj, 100 * (F_mj / F_hs - 1));
    mj_deleteModel(mm);
    assert_true(F_hs > 1 && fabs(F_hs - F_hs1) < 0.01 * F_hs1); /* handsim holds */
    assert_true(fabs(F_mj - F_hs) < DIGIT_TOL * F_hs);
    /* without the pairs nothing acts between the digits */
    env.digit_contact = 0;
    f = fopen(xml, "w");
    assert_non_null(f);
    assert_int_equal(export_mjcf(f, &H, &env, 0.001, &run, "test_export_engines", &err), HS_OK);
    fclose(f);
    mm = mj_loadXML(xml, NULL, msg, sizeof msg);
    assert_non_null(mm);
    assert_int_equal(mm->npair, 0);
    assert_true(digit_force_at(mm, &run, act, 1) == 0);
    mj_deleteModel(mm);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_start_keyframe_clear_of_object),
        cmocka_unit_test(test_hold_grasp_in_mujoco),
        cmocka_unit_test(test_flex_demo_replayed_in_mujoco),
        cmocka_unit_test(test_tip_pinch_between_digits_in_mujoco),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
