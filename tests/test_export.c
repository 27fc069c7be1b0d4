/* test_export.c: the exported models. The MJCF loads in MuJoCo and is the same rigid-body model
 * (frames, masses, inertias at every segment; tendon moment arms and actuator forces at a posture
 * against handsim's paths and static muscle law), and a free swing under gravity alone, every muscle
 * off and no passive moment, follows the same joint angles in both engines. The OpenSim model is
 * well-formed XML whose coordinates are the columns of a real run's trajectory.mot. The command
 * replaces an earlier export and refuses anything else. This test and bench/ link MuJoCo; the
 * simulator does not. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "handsim_run.h"
#include "osim_frames.h"
#include "export.h"
#include "kin.h"
#include "muscle.h"
#include "path.h"
#include "sim.h"
#include <mujoco/mujoco.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static char tmpdir[256];

static int setup(void **state)
{
    if (!make_tmp(tmpdir, sizeof tmpdir, "test-export")) return -1;
    return setup_model(state);
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

/* Model hm exported (no object) and loaded into MuJoCo; fails the test when MuJoCo refuses it. */
static mjModel *load_export(const struct hand_model *hm, const struct environment *env, const char *name)
{
    char path[400], msg[1000] = "";
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    struct hs_error err = {0};
    assert_int_equal(export_mjcf(f, hm, env, 0.001, NULL, "a test", &err), HS_OK);
    assert_int_equal(fclose(f), 0);
    mjModel *mm = mj_loadXML(path, NULL, msg, sizeof msg);
    if (!mm) print_error("mj_loadXML(%s): %s\n", path, msg);
    assert_non_null(mm);
    return mm;
}

static int joint_qpos(const mjModel *mm, int dof)
{
    int j = mj_name2id(mm, mjOBJ_JOINT, hs_dof_name[dof]);
    assert_true(j >= 0);
    return mm->jnt_qposadr[j];
}

/* A posture away from zero in every DoF (deg): what a frame or sign error could not pass. */
static const double Q_TEST_DEG[DOF_COUNT] = {20, -10, 30, 20, 45, 15, 60, 30};

static void test_mjcf_same_bodies_frames_paths(void **state)
{
    (void)state;
    mjModel *mm = load_export(&M, NULL, "hand.xml");
    assert_int_equal(mm->nbody, 1 + SEG_COUNT);
    assert_int_equal(mm->njnt, DOF_COUNT);
    assert_int_equal(mm->nu, MUS_COUNT);
    mm->opt.jacobian = mjJAC_DENSE; /* ten_J as a dense ntendon x nv matrix */
    mjData *md = mj_makeData(mm);
    double q[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) q[d] = Q_TEST_DEG[d] * HS_DEG, md->qpos[joint_qpos(mm, d)] = q[d];
    mj_forward(mm, md);
    struct hand_pose p;
    kin_forward(&M, q, &p);
    for (int s = 0; s < SEG_COUNT; s++) {
        int b = mj_name2id(mm, mjOBJ_BODY, hs_segment_name[s]);
        assert_true(b > 0);
        /* mass and principal moments of the solid cylinder, by hand: m r^2/2 axial, m (3 r^2 + L^2)/12 */
        double ms = M.seg[s].mass_kg, r = M.seg[s].radius_m, L = M.seg[s].length_m;
        assert_float_equal(mm->body_mass[b], ms, 1e-15);
        assert_float_equal(ms, 1100.0 * HS_PI * r * r * L, 1e-3 * ms); /* rho pi r^2 L, rho = 1.1 g/cm^3 */
        double I[3] = {ms * r * r / 2, ms * (3 * r * r + L * L) / 12, ms * (3 * r * r + L * L) / 12};
        double Ib[3];
        memcpy(Ib, &mm->body_inertia[3 * b], sizeof Ib);
        /* MuJoCo may order the principal axes differently: compare the sorted moments */
        for (int i = 0; i < 3; i++) {
            int found = 0;
            for (int k = 0; k < 3; k++) found |= fabs(Ib[k] - I[i]) < 1e-12 * I[0] + 1e-18;
            assert_true(found);
        }
        /* the body frame is the segment frame: origin and axes at the posture */
        for (int i = 0; i < 3; i++) assert_float_equal(md->xpos[3 * b + i], p.seg[s].origin_m[i], 1e-12);
        for (int k = 0; k < 9; k++) assert_float_equal(md->xmat[9 * b + k], p.seg[s].R[k], 1e-12);
        /* the centre of mass at the middle of the axis */
        double com[3];
        kin_com(&M, &p, (enum hs_segment)s, com);
        for (int i = 0; i < 3; i++) assert_float_equal(md->xipos[3 * b + i], com[i], 1e-12);
    }
    /* tendon length rate = -moment arm (path.h: r = -dL/dtheta), and the actuator at full activation
     * pulls with handsim's static force K1 e */
    struct path_eval pe;
    path_evaluate(&M, &p, q, &pe);
    for (int u = 0; u < MUS_COUNT; u++) {
        int t = mj_name2id(mm, mjOBJ_TENDON, hs_muscle_abbr[u]);
        assert_true(t >= 0);
        for (int d = 0; d < DOF_COUNT; d++) {
            int dof = mm->jnt_dofadr[mj_name2id(mm, mjOBJ_JOINT, hs_dof_name[d])];
            double J = md->ten_J[t * mm->nv + dof];
            if (fabs(J + pe.r_m[u][d]) > 1e-12)
                print_error("%s at %s: %g vs %g\n", hs_muscle_abbr[u], hs_dof_name[d], J, -pe.r_m[u][d]);
            assert_float_equal(J, -pe.r_m[u][d], 1e-12);
        }
    }
    assert_int_equal(mm->na, mm->nu); /* every actuator has its activation state, in actuator order */
    for (int u = 0; u < MUS_COUNT; u++) md->act[u] = 1.0;
    mj_forward(mm, md);
    int pulling = 0;
    for (int u = 0; u < MUS_COUNT; u++) {
        double F = muscle_force_static(&M.muscle[u], 1.0, pe.e_m[u], NULL);
        assert_float_equal(-md->actuator_force[u], F, 1e-9 * (1 + F));
        pulling += F > 1;
    }
    assert_true(pulling >= 5); /* the comparison covers real forces, not zeros */
    mj_deleteData(md);
    mj_deleteModel(mm);
}

/* The same rigid bodies under gravity alone in two engines: handsim's step (ODE, default integrator)
 * and MuJoCo's RK4, both at dt = 0.1 ms, from a flexed posture at rest, every muscle off and the
 * passive moments zeroed. Angles at every 10 ms of 0.5 s within 0.02 deg: the agreement docs/export.md
 * states ("Two engines on one study", "The rigid bodies").
 * The hand hangs, fingers down: gravity points distally and 30 deg palmar (g (cos 30, sin 30, 0) in
 * the palm frame), so that both chains swing about a posture inside their ranges. With the model's
 * gravity (-Z, radial) the undamped chains fall onto their stops within 0.1 s, and a stop is rigid in
 * ODE but soft in MuJoCo: that would compare the two engines' stops, not their dynamics. */
static void test_gravity_swing_matches_mujoco(void **state)
{
    (void)state;
    static struct hand_model bare;
    bare = M;
    for (int d = 0; d < DOF_COUNT; d++) {
        struct passive_params *pp = &bare.passive[d];
        pp->load.k_flex_Nm = pp->load.k_ext_Nm = pp->unload.k_flex_Nm = pp->unload.k_ext_Nm = 0;
        pp->viscous_Nm_s_per_rad = 0;
    }
    bare.gravity_m_per_s2[0] = HS_G_M_PER_S2 * cos(30 * HS_DEG);
    bare.gravity_m_per_s2[1] = HS_G_M_PER_S2 * sin(30 * HS_DEG);
    bare.gravity_m_per_s2[2] = 0;
    /* 10 to 20 deg from the hanging posture (about CMC 20, MCP 30, the rest straight) in every DoF */
    static const double q_start_deg[DOF_COUNT] = {30, 5, 10, 10, 50, 5, 10, 10};
    const double dt = 1e-4, T = 0.5, sample = 0.01;
    double q0[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) q0[d] = q_start_deg[d] * HS_DEG;
    struct environment env = environment_default(); /* ENV_NONE: no contact */
    struct sim s;
    struct hs_error err = {0};
    assert_int_equal(sim_init(&s, &bare, &env, q0, NULL, &err), HS_OK);

    mjModel *mm = load_export(&bare, NULL, "swing.xml");
    mm->opt.timestep = dt;
    mm->opt.integrator = mjINT_RK4;
    mm->opt.disableflags |= mjDSBL_CONTACT;
    mjData *md = mj_makeData(mm);
    for (int d = 0; d < DOF_COUNT; d++) md->qpos[joint_qpos(mm, d)] = q0[d];
    mj_forward(mm, md);

    const int nsteps = (int)lround(T / dt), every = (int)lround(sample / dt);
    double worst_deg = 0, moved_deg = 0, margin_deg = 1e9;
    for (int i = 1; i <= nsteps; i++) {
        assert_int_equal(sim_step(&s, dt, &err), HS_OK);
        mj_step(mm, md);
        if (i % every) continue;
        for (int d = 0; d < DOF_COUNT; d++) {
            double qh = s.s.q_rad[d], qm = md->qpos[joint_qpos(mm, d)];
            worst_deg = fmax(worst_deg, fabs(qh - qm) / HS_DEG);
            moved_deg = fmax(moved_deg, fabs(qh - q0[d]) / HS_DEG);
            margin_deg = fmin(margin_deg, fmin(qh - M.stop_min_rad[d], M.stop_max_rad[d] - qh) / HS_DEG);
        }
    }
    print_message("gravity swing, 0.5 s: largest angle difference %.4f deg; largest excursion %.1f deg; "
                  "nearest stop %.1f deg away\n",
                  worst_deg, moved_deg, margin_deg);
    assert_true(moved_deg > 10);   /* a real swing */
    assert_true(margin_deg > 1);   /* never at a stop: the stops are rigid in ODE, soft in MuJoCo */
    assert_true(worst_deg < 0.02); /* docs/export.md: "the angles agree within 0.02°" */
    mj_deleteData(md);
    mj_deleteModel(mm);
    sim_free(&s);
}

/* A scene's free cylinder: a body with the table's two slides and yaw hinge, its mass and friction. */
static void test_mjcf_scene_object(void **state)
{
    (void)state;
    char out[400], errp[400];
    snprintf(out, sizeof out, "%s/grasp.xml", tmpdir);
    snprintf(errp, sizeof errp, "%s/grasp.err", tmpdir);
    const char *args[] = {"export", "--mjcf", out, "scenes/palmar_dynamic.cfg", "--case", "4", NULL};
    assert_int_equal(handsim_run(args, errp, 30), 0);
    char msg[1000] = "";
    mjModel *mm = mj_loadXML(out, NULL, msg, sizeof msg);
    if (!mm) print_error("%s\n", msg);
    assert_non_null(mm);
    int b = mj_name2id(mm, mjOBJ_BODY, "object");
    assert_true(b > 0);
    assert_float_equal(mm->body_mass[b], 0.9, 1e-12);
    int jx = mj_name2id(mm, mjOBJ_JOINT, "object_x"), jz = mj_name2id(mm, mjOBJ_JOINT, "object_yaw");
    assert_true(jx >= 0 && jz >= 0);
    /* table friction mu m g on a slide, (2/3) mu m g R on the spin */
    double N = 0.9 * HS_G_M_PER_S2, mu = M.friction.mu_table;
    assert_float_equal(mm->dof_frictionloss[mm->jnt_dofadr[jx]], mu * N, 1e-12);
    assert_float_equal(mm->dof_frictionloss[mm->jnt_dofadr[jz]], 2.0 / 3.0 * mu * N * 0.03, 1e-12);
    assert_float_equal(mm->opt.timestep, 0.001, 1e-15); /* the scene's time step */
    mj_deleteModel(mm);
}

/* A fused DoF: a joint equality at the fused angle, which holds while gravity pulls (MuJoCo's
 * equality is soft, written as stiff as it stays stable: within 0.1 deg after 0.2 s). */
static void test_mjcf_fused_joint(void **state)
{
    (void)state;
    static struct hand_model fused;
    fused = M;
    fused.fused[DOF_PIP_FLEX] = 1, fused.fused_rad[DOF_PIP_FLEX] = 40 * HS_DEG;
    mjModel *mm = load_export(&fused, NULL, "fused.xml");
    assert_int_equal(mm->neq, 1);
    assert_int_equal(mm->eq_type[0], mjEQ_JOINT);
    assert_int_equal(mm->eq_obj1id[0], mj_name2id(mm, mjOBJ_JOINT, "PIP_flex"));
    mjData *md = mj_makeData(mm);
    int a = joint_qpos(mm, DOF_PIP_FLEX);
    assert_int_equal(mm->nkey, 1); /* the start at the fused angle */
    mj_resetDataKeyframe(mm, md, 0);
    for (int d = 0; d < DOF_COUNT; d++)
        assert_true(md->qpos[joint_qpos(mm, d)] == (d == DOF_PIP_FLEX ? 40 * HS_DEG : 0));
    md->qpos[joint_qpos(mm, DOF_MCP_ADD)] = 20 * HS_DEG; /* gravity (-Z) then loads the PIP */
    for (int i = 0; i < 200; i++) mj_step(mm, md);
    print_message("fused PIP at 40 deg: %.3f deg after 0.2 s under gravity\n", md->qpos[a] / HS_DEG);
    assert_float_equal(md->qpos[a] / HS_DEG, 40, 0.1);
    mj_deleteData(md);
    mj_deleteModel(mm);
}

static int file_contains(const char *path, const char *what)
{
    char *t = read_all(path, NULL);
    int yes = t && strstr(t, what);
    free(t);
    return yes;
}

/* Replaces an earlier export, refuses anything else, names the file; a bad case names the scene. */
static void test_export_refuses_overwrite(void **state)
{
    (void)state;
    char out[400], doc[400], errp[400];
    snprintf(out, sizeof out, "%s/again.xml", tmpdir);
    snprintf(doc, sizeof doc, "%s/notes.xml", tmpdir);
    snprintf(errp, sizeof errp, "%s/again.err", tmpdir);
    const char *a1[] = {"export", "--mjcf", out, NULL};
    assert_int_equal(handsim_run(a1, errp, 30), 0);
    assert_int_equal(handsim_run(a1, errp, 30), 0); /* an earlier export: replaced */
    const char *a2[] = {"export", "--osim", out, NULL};
    assert_int_equal(handsim_run(a2, errp, 30), 0); /* one kind of export over the other */
    write_text_or_fail(doc, "<?xml version=\"1.0\"?>\n<notes>mine</notes>\n");
    const char *a3[] = {"export", "--mjcf", doc, NULL};
    assert_int_equal(handsim_run(a3, errp, 30), 2);
    assert_true(file_contains(errp, doc) && file_contains(errp, "refusing to overwrite"));
    assert_true(file_contains(doc, "<notes>mine</notes>"));
    const char *a4[] = {"export", "--mjcf", out, "scenes/palmar_dynamic.cfg", NULL};
    assert_int_equal(handsim_run(a4, errp, 30), 2); /* eight cases: which? */
    assert_true(file_contains(errp, "scenes/palmar_dynamic.cfg") && file_contains(errp, "--case"));
    const char *a5[] = {"export", "--mjcf", out, "scenes/palmar_dynamic.cfg", "--case", "nine", NULL};
    assert_int_equal(handsim_run(a5, errp, 30), 2);
    assert_true(file_contains(errp, "no case 'nine'"));
    const char *a6[] = {"export", NULL};
    assert_int_equal(handsim_run(a6, errp, 30), 2);
    /* the schedule beside the model is held to the same rule, and nothing is written when it refuses */
    char own[400], side[400];
    snprintf(own, sizeof own, "%s/own.xml", tmpdir);
    snprintf(side, sizeof side, "%s/own_schedule.csv", tmpdir);
    write_text_or_fail(side, "time,mine\n0,1\n");
    const char *a7[] = {"export", "--mjcf", own, "scenes/palmar_dynamic.cfg", "--case", "4", NULL};
    assert_int_equal(handsim_run(a7, errp, 60), 2);
    assert_true(file_contains(errp, side) && file_contains(errp, "refusing to overwrite"));
    assert_true(file_contains(side, "time,mine"));
    FILE *none = fopen(own, "r");
    assert_null(none);
    remove(side);
    assert_int_equal(handsim_run(a7, errp, 60), 0); /* then both are written, and replaced the next time */
    assert_true(file_contains(side, EXPORT_CSV_SIGNATURE) && file_contains(own, "<key name=\"hold\""));
    assert_int_equal(handsim_run(a7, errp, 60), 0);
}

/* Output of a shell command into buf (first n - 1 bytes); its exit status. */
static int run_capture(const char *cmd, char *buf, size_t n)
{
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t got = fread(buf, 1, n - 1, p);
    buf[got] = '\0';
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void test_osim_plays_trajectory_mot(void **state)
{
    (void)state;
    char osim[400], dir[400], errp[400], cmd[1200];
    snprintf(osim, sizeof osim, "%s/hand.osim", tmpdir);
    snprintf(dir, sizeof dir, "%s/flex", tmpdir);
    snprintf(errp, sizeof errp, "%s/osim.err", tmpdir);
    const char *a1[] = {"export", "--osim", osim, NULL};
    assert_int_equal(handsim_run(a1, errp, 30), 0);
    static char out[1 << 16];
    snprintf(cmd, sizeof cmd, "xmllint --noout '%s' 2>&1", osim);
    if (run_capture(cmd, out, sizeof out) != 0) print_error("%s", out);
    assert_int_equal(run_capture(cmd, out, sizeof out), 0);
    /* a real run's trajectory */
    const char *a2[] = {"run", "scenes/flex_demo.cfg", "-o", dir, "--quiet", NULL};
    assert_int_equal(handsim_run(a2, errp, 120), 0);
    char mot[500];
    snprintf(mot, sizeof mot, "%s/trajectory.mot", dir);
    FILE *f = fopen(mot, "r");
    assert_non_null(f);
    char line[4096], header[4096] = "";
    int in_header = 1;
    while (in_header && fgets(line, sizeof line, f)) {
        if (strncmp(line, "endheader", 9) == 0) in_header = 0;
    }
    assert_int_equal(in_header, 0);
    assert_non_null(fgets(header, sizeof header, f));
    fclose(f);
    /* the model's coordinates, by XPath */
    snprintf(cmd, sizeof cmd, "xmllint --xpath '//Coordinate/@name' '%s'", osim);
    assert_int_equal(run_capture(cmd, out, sizeof out), 0);
    int ncols = 0;
    for (char *tok = strtok(header, "\t\r\n"); tok; tok = strtok(NULL, "\t\r\n")) {
        if (strcmp(tok, "time") == 0) continue;
        char want[128];
        snprintf(want, sizeof want, "name=\"%s\"", tok);
        if (!strstr(out, want)) print_error("trajectory.mot column %s is not a coordinate of the model\n", tok);
        assert_non_null(strstr(out, want));
        ncols++;
    }
    assert_int_equal(ncols, DOF_COUNT);
    /* and the model has no coordinate more than the file */
    int ncoord = 0;
    for (const char *p = strstr(out, "name="); p; p = strstr(p + 1, "name=")) ncoord++;
    assert_int_equal(ncoord, DOF_COUNT);
}


/* Three numbers of the .osim at an XPath (xmllint), e.g. a frame's translation. */
static void osim_vec(const char *osim, const char *xpath, double v[3])
{
    char cmd[1200], out[400] = "";
    snprintf(cmd, sizeof cmd, "xmllint --xpath 'string(%s)' '%s' 2>&1", xpath, osim);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t got = fread(out, 1, sizeof out - 1, p);
    out[got] = '\0';
    pclose(p);
    if (sscanf(out, "%lf %lf %lf", &v[0], &v[1], &v[2]) != 3) fail_msg("%s: '%s'", xpath, out);
}

/* The OpenSim model's frames composed as OpenSim documents its joints (WeldJoint: none; UniversalJoint:
 * about x of the joint frames, then about the new y; PinJoint: about their common z), at a posture away
 * from zero, against kin_forward: the same segment origins and axes, turned Y up with gravity. */
static void test_osim_frames_are_handsims(void **state)
{
    (void)state;
    char osim[400], errp[400];
    snprintf(osim, sizeof osim, "%s/frames.osim", tmpdir);
    snprintf(errp, sizeof errp, "%s/frames.err", tmpdir);
    const char *a1[] = {"export", "--osim", osim, NULL};
    assert_int_equal(handsim_run(a1, errp, 30), 0);
    double q[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) q[d] = Q_TEST_DEG[d] * HS_DEG;
    struct hand_pose p;
    kin_forward(&M, q, &p);
    double R_world[SEG_COUNT][9], o_world[SEG_COUNT][3];
    /* Y up: the palm (handsim's world frame) is welded to the ground turned by Rw, which must take
     * handsim's gravity (0, 0, -g) to OpenSim's (0, -g, 0) */
    double ow[3], Rw[9], g[3];
    osim_vec(osim, "//WeldJoint[@name=\"palm_weld\"]/frames/PhysicalOffsetFrame[1]/orientation", ow);
    euler_xyz(ow, Rw);
    osim_vec(osim, "//Model/gravity", g);
    for (int i = 0; i < 3; i++) assert_float_equal(Rw[3 * i + 2] * -HS_G_M_PER_S2, i == 1 ? -HS_G_M_PER_S2 : 0, 1e-12);
    assert_float_equal(g[0], 0, 0), assert_float_equal(g[1], -HS_G_M_PER_S2, 1e-12), assert_float_equal(g[2], 0, 0);
    for (int s = 0; s < SEG_COUNT; s++) {
        int j = -1;
        for (int k = 0; k < JOINT_COUNT; k++)
            if (hs_joint_segment((enum hs_joint)k) == (enum hs_segment)s) j = k;
        assert_true(j >= 0);
        int universal = j == JOINT_CMC || j == JOINT_MCP, d = (int)hs_joint_first_dof((enum hs_joint)j);
        char xp[300];
        double tp[3], op[3], tc[3], oc[3], Rp[9], Rc[9], Rj[9], R[9];
        snprintf(xp, sizeof xp, "//*[@name=\"%s\"]/frames/PhysicalOffsetFrame[1]/translation", hs_joint_name[j]);
        osim_vec(osim, xp, tp);
        snprintf(xp, sizeof xp, "//*[@name=\"%s\"]/frames/PhysicalOffsetFrame[1]/orientation", hs_joint_name[j]);
        osim_vec(osim, xp, op);
        snprintf(xp, sizeof xp, "//*[@name=\"%s\"]/frames/PhysicalOffsetFrame[2]/translation", hs_joint_name[j]);
        osim_vec(osim, xp, tc);
        snprintf(xp, sizeof xp, "//*[@name=\"%s\"]/frames/PhysicalOffsetFrame[2]/orientation", hs_joint_name[j]);
        osim_vec(osim, xp, oc);
        for (int i = 0; i < 3; i++) assert_true(tc[i] == 0); /* child frame at the segment origin */
        euler_xyz(op, Rp);
        euler_xyz(oc, Rc);
        if (universal) {
            double A[9], B[9];
            rot_axis(0, q[d], A), rot_axis(1, q[d + 1], B);
            mat_mul(A, B, Rj);
        } else {
            rot_axis(2, q[d], Rj);
        }
        /* child body = parent * offset(tp, Rp) * joint * offset(0, Rc)^-1 */
        double Rct[9];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) Rct[3 * a + b] = Rc[3 * b + a];
        double Rpar[9], opar[3] = {0, 0, 0};
        memcpy(Rpar, Rw, sizeof Rpar); /* the palm's frame in the ground */
        if (!universal) memcpy(Rpar, R_world[s - 1], sizeof Rpar), memcpy(opar, o_world[s - 1], sizeof opar);
        mat_mul(Rpar, Rp, R);
        mat_mul(R, Rj, R);
        mat_mul(R, Rct, R_world[s]);
        for (int i = 0; i < 3; i++)
            o_world[s][i] = opar[i] + Rpar[3 * i] * tp[0] + Rpar[3 * i + 1] * tp[1] + Rpar[3 * i + 2] * tp[2];
        /* handsim's frames seen from the ground: Rw x, Rw R */
        double o_h[3], R_h[9];
        for (int i = 0; i < 3; i++)
            o_h[i] = Rw[3 * i] * p.seg[s].origin_m[0] + Rw[3 * i + 1] * p.seg[s].origin_m[1] +
                     Rw[3 * i + 2] * p.seg[s].origin_m[2];
        mat_mul(Rw, p.seg[s].R, R_h);
        for (int i = 0; i < 3; i++) assert_float_equal(o_world[s][i], o_h[i], 1e-12);
        for (int k = 0; k < 9; k++) assert_float_equal(R_world[s][k], R_h[k], 1e-12);
    }
}

/* The passive fit by hand: a law that is a line (two equal exponentials of a tiny rate: -k sinh(eps x)/eps)
 * is fitted back to its k and rest angle, with no error; the shipped MCP law over its range is not a line
 * (error > 0), and the anchored fit passes through the law at the anchor; damping is B. */
static void test_passive_fit_by_hand(void **state)
{
    (void)state;
    struct passive_params p = M.passive[DOF_MCP_FLEX];
    const double k = 0.08, eps = 1e-4, rest = 30 * HS_DEG;
    struct passive_branch b = {k / (2 * eps), eps, k / (2 * eps), eps};
    p.load = p.unload = b;
    p.rest_rad = rest;
    struct export_passive_fit f;
    export_passive_fit(&p, 0, 90 * HS_DEG, NAN, &f);
    assert_float_equal(f.k_Nm_per_rad, k, 1e-9);
    assert_float_equal(f.ref_rad, rest, 1e-7);
    assert_true(f.max_err_Nm < 1e-9 && f.max_loop_Nm == 0 && f.frictionloss_Nm == 0);
    assert_float_equal(f.b_Nm_s_per_rad, p.viscous_Nm_s_per_rad, 0);
    const struct passive_params *real = &M.passive[DOF_MCP_FLEX];
    export_passive_fit(real, 10 * HS_DEG, 88 * HS_DEG, NAN, &f);
    assert_true(f.k_Nm_per_rad > 0 && f.max_err_Nm > 0.01); /* the exponentials are no line */
    const double at = 47 * HS_DEG;
    export_passive_fit(real, 15 * HS_DEG, 47 * HS_DEG, at, &f);
    double M0, dM0, H;
    passive_split(real, at, &M0, &dM0, &H);
    assert_float_equal(-f.k_Nm_per_rad * (at - f.ref_rad), M0, 1e-12);
    assert_float_equal(f.frictionloss_Nm, fabs(H), 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mjcf_same_bodies_frames_paths),
        cmocka_unit_test(test_gravity_swing_matches_mujoco),
        cmocka_unit_test(test_mjcf_scene_object),
        cmocka_unit_test(test_mjcf_fused_joint),
        cmocka_unit_test(test_export_refuses_overwrite),
        cmocka_unit_test(test_osim_plays_trajectory_mot),
        cmocka_unit_test(test_osim_frames_are_handsims),
        cmocka_unit_test(test_passive_fit_by_hand),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
