/* test_pinch.c: key and tip pinch on the pinch meter (src/study/exp_pinch.c, exp_pinch_opt.c; statics.h
 * statics_solve_meter; docs/experiments.md, "key_pinch and tip_pinch").
 *   by hand    a static configuration with one free DoF per digit (the thumb's MP under FPL, the index's DIP
 *              under FDP), no gravity: at the meter's balance along its slide the reading equals, for each
 *              digit, its muscle and passive moment divided by the lever of its face's normal about that
 *              joint's axis, F = -(r F_m + M_passive) / ((x - c) x n . a), both computed here by hand;
 *   centroid   a phalanx lying on a meter face presses it at the depth-weighted centroid of its part over the
 *              face's disc, by hand (not at the disc's rim);
 *   faces      every case of both scenes' committed references (tests/reference/key_pinch.tsv,
 *              tip_pinch.tsv, which test_reference holds the runs to) ends with the meter's two faces within
 *              2 % of each other; a case whose meter is not held has lost it (both faces 0) or is the optimized
 *              case still creeping (below its search's 5 mm/s), none ends pressed
 *              and unbalanced; and, so that the check is not empty, the hand-calculated configuration held
 *              dynamically for 1.5 s from its static balance: the meter at rest (below 0.5 mm/s) on the two
 *              distal pads, its faces within 2 %;
 *   slope      a lost hold's score (its mean reading over the hold) tells three lost holds apart, where the end's
 *              figures (0 and 0) did not;
 *   keys       every meter key is read and checked: a bad value, an unknown key, an object group and a case list
 *              are refused with the scene's file:line and key. Runs ./build/handsim ($HANDSIM). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "handsim_run.h"
#include "exp_pinch.h"
#include "kin.h"
#include "passive.h"
#include <math.h>
#include <stdio.h>

static const double TIP_DEG[DOF_COUNT] = {25, 8, -10, -10, 40, 0, 30, 10};

static double lever(const struct hand_pose *p, int d, const double x[3], const double n[3])
{
    const double *c = p->centre_m[d], *a = p->axis[d];
    const double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    return (r[1] * n[2] - r[2] * n[1]) * a[0] + (r[2] * n[0] - r[0] * n[2]) * a[1] + (r[0] * n[1] - r[1] * n[0]) * a[2];
}

/* The tip posture with one free DoF per digit (the thumb's MP under FPL at 10 %, the index's DIP under FDP at
 * 20 %), no gravity, the meter placed between the distal pads: its static balance along the slide (off: how far the
 * meter moved). */
static void fused_tip_balance(struct hand_model *F, struct environment *env, double q[DOF_COUNT], double act[MUS_COUNT],
                              struct static_result *sr, double *off)
{
    *F = M;
    struct exp_pinch_spec sp;
    memset(&sp, 0, sizeof sp);
    sp.m = F;
    for (int d = 0; d < DOF_COUNT; d++) sp.posture_rad[d] = TIP_DEG[d] * HS_DEG;
    sp.index_pad = PAD_IDP, sp.preload_m = 5e-4; /* index_rest 0: the posture's index angles */
    struct hs_error err = {0};
    assert_int_equal(meter_load("scenes/hand/meter.tsv", &sp.meter, &err), HS_OK);
    assert_int_equal(pinch_place(&sp, F, env, q), 0);
    for (int d = 0; d < DOF_COUNT; d++) F->fused[d] = d != DOF_MP_FLEX && d != DOF_DIP_FLEX, F->fused_rad[d] = q[d];
    F->gravity_m_per_s2[0] = F->gravity_m_per_s2[1] = F->gravity_m_per_s2[2] = 0;
    memset(act, 0, MUS_COUNT * sizeof *act);
    act[MUS_FPL] = 0.1, act[MUS_FDP] = 0.2;
    assert_int_equal(statics_solve_meter(F, env, act, q, sr, off, &err), HS_OK);
    if (!sr->converged) fail_msg("no balance of the meter: faces %g and %g N", sr->meter_thumb_N, sr->meter_index_N);
}

static void test_static_reading_by_hand(void **state)
{
    (void)state;
    static struct hand_model F;
    struct environment env;
    double q[DOF_COUNT], act[MUS_COUNT];
    struct static_result sr;
    double off;
    fused_tip_balance(&F, &env, q, act, &sr, &off);
    /* the hand calculation at the answer, the meter where the balance put it */
    for (int i = 0; i < 3; i++) env.centre_m[i] += off * env.meter_axis[i];
    struct hand_sources src;
    const struct object_state obj = {{env.centre_m[0], env.centre_m[1], env.centre_m[2]}, {0, 0, 0}, {0, 0, 0}};
    sim_sources_evaluate(&F, &env, sr.q_rad, NULL, &obj, &src);
    double want[2] = {0, 0};
    const int dof[2] = {DOF_MP_FLEX, DOF_DIP_FLEX}, mus[2] = {MUS_FPL, MUS_FDP}, pad[2] = {PAD_TDP, PAD_IDP};
    for (int side = 0; side < 2; side++) {
        const struct pad_contact *pc = NULL;
        for (int k = 0; k < src.ncontacts; k++)
            if (src.contact[k].pad == pad[side] && src.contact[k].other_seg < 0) pc = &src.contact[k];
        assert_non_null(pc);
        double n[3], mean, dmean, half; /* the face's normal force on the pad: +axis on the thumb, -axis on the index */
        for (int i = 0; i < 3; i++) n[i] = (side ? -1 : 1) * env.meter_axis[i];
        passive_split(&F.passive[dof[side]], sr.q_rad[dof[side]], &mean, &dmean, &half);
        const double M_m = src.paths.r_m[mus[side]][dof[side]] * sr.muscle_force_N[mus[side]];
        want[side] = -(M_m + mean) / lever(&src.pose, dof[side], pc->geom.point, n);
    }
    const double reading = meter_reading_N(sr.meter_thumb_N, sr.meter_index_N);
    print_message("meter moved %.2f mm; faces %.4f / %.4f N; by hand thumb %.4f N, index %.4f N\n", 1e3 * off,
                  sr.meter_thumb_N, sr.meter_index_N, want[0], want[1]);
    assert_true(reading > 0.5);
    for (int side = 0; side < 2; side++)
        if (!(fabs(reading - want[side]) <= 0.01 * reading))
            fail_msg("the meter reads %.4f N; by hand (%s) %.4f N", reading, side ? "index" : "thumb", want[side]);
}

/* A phalanx lying on a meter face presses it at the depth-weighted centroid of the part of its axis over the face's
 * disc (env.c meter_face_centroid), computed here by hand: the index's middle phalanx (axis a-b, radius r), a point
 * P = a + 0.4 (b - a) on it, a face disc of radius R about the meter's axis through P, the axis A tilted by theta
 * from the phalanx's radial normal u0 toward its length e (A = cos theta u0 + sin theta e). Along the phalanx,
 * x(t) = P + t e, the depth into the face is d + t sin theta and the distance from the meter's axis |t| cos theta,
 * so the disc clips t to +-T, T = R / cos theta; the depths at the ends d0, d1 = d -+ T sin theta put the centroid
 * at t_c = -T + 2 T (d0 + 2 d1) / (3 (d0 + d1)). The contact point is midway between the surfaces there. At
 * theta = 0 it is P itself, where the deepest end would be the disc's rim, R away. */
static void test_face_contact_at_the_pressed_centroid(void **state)
{
    (void)state;
    const double q[DOF_COUNT] = {0, 0, 0, 0, 40 * HS_DEG, 0, 30 * HS_DEG, 10 * HS_DEG};
    struct hand_pose p;
    kin_forward(&M, q, &p);
    const double L = M.seg[SEG_INDEX_MP].length_m, r = M.seg[SEG_INDEX_MP].radius_m, R = 0.005, d = 5e-4, t_m = 0.01;
    assert_true(0.4 * L > R / cos(5 * HS_DEG) && 0.6 * L > R / cos(5 * HS_DEG));
    double P[3], e[3], u0[3];
    const double at[3] = {0.4 * L, 0, 0};
    kin_point(&p, SEG_INDEX_MP, at, P);
    for (int i = 0; i < 3; i++) e[i] = p.seg[SEG_INDEX_MP].R[3 * i], u0[i] = p.seg[SEG_INDEX_MP].R[3 * i + 2];
    const double thetas[3] = {0, 3 * HS_DEG, -5 * HS_DEG};
    for (int k = 0; k < 3; k++) {
        const double th = thetas[k], T = R / cos(th), h = r - d;
        double A[3], c[3];
        for (int i = 0; i < 3; i++) A[i] = cos(th) * u0[i] + sin(th) * e[i];
        for (int i = 0; i < 3; i++) c[i] = P[i] + (0.5 * t_m + h) * A[i]; /* P lies h above the index face */
        const struct meter_params mp = {t_m, 0.1, R};
        struct environment env;
        assert_int_equal(meter_environment(&mp, c, A, &env), 0);
        for (int pd = 0; pd < PAD_COUNT; pd++) env.pad_enabled[pd] = pd == PAD_IMP;
        const struct object_state obj = {{c[0], c[1], c[2]}, {0, 0, 0}, {0, 0, 0}};
        struct pad_contact pc[ENV_MAX_CONTACTS];
        const int n = env_contacts(&M, &env, &p, NULL, &obj, pc);
        assert_int_equal(n, 1);
        const double d0 = d - T * sin(th), d1 = d + T * sin(th);
        const double tc = -T + 2 * T * (d0 + 2 * d1) / (3 * (d0 + d1)), hc = r - (d + tc * sin(th));
        double want[3], err2 = 0;
        for (int i = 0; i < 3; i++) want[i] = P[i] + tc * e[i] + 0.5 * (r + hc) * A[i];
        for (int i = 0; i < 3; i++) err2 += (pc[0].geom.point[i] - want[i]) * (pc[0].geom.point[i] - want[i]);
        if (!(sqrt(err2) < 1e-9))
            fail_msg("theta %g deg: the point is %.4f mm from the centroid", th / HS_DEG, 1e3 * sqrt(err2));
        /* the depth stays the deepest overlap with the block: the deepest end's, or past the rim on the descending
         * side the face's edge circle, whose distance from the axis x(t) is least at t = R cos|th| + h sin|th|,
         * h cos|th| - R sin|th| (the block is solid: meter.h meter_solid_contact) */
        const double edge = r - (h * cos(fabs(th)) - R * sin(fabs(th)));
        const double want_depth = fmax(fmax(d0, d1), edge);
        if (!(fabs(pc[0].geom.depth_m - want_depth) < 1e-9))
            fail_msg("theta %g deg: depth %.6f mm, by hand %.6f mm", th / HS_DEG, 1e3 * pc[0].geom.depth_m,
                     1e3 * want_depth);
    }
}

/* Every case of a results table: the faces within 2 %, a meter not held lost (both faces 0). Returns the number
 * of held cases with a reading above 1 N. */
static int check_faces(const char *path, const char *only_case)
{
    size_t len;
    char *t = read_all(path, &len);
    if (!t) fail_msg("cannot read %s", path);
    char cases[32][64];
    double th[32], ix[32], held[32], speed[32];
    int n = 0;
    for (char *line = strtok(t, "\n"); line; line = strtok(NULL, "\n")) {
        char ex[64], cs[64], qu[64], unit[16];
        double v;
        if (sscanf(line, "%63s %63s %63s %lf %15s", ex, cs, qu, &v, unit) != 5) continue;
        int c = 0;
        while (c < n && strcmp(cases[c], cs) != 0) c++;
        if (c == n) {
            if (n == 32) break;
            snprintf(cases[n], 64, "%s", cs), th[n] = ix[n] = held[n] = speed[n] = NAN, n++;
        }
        if (!strcmp(qu, "thumb_side_N")) th[c] = v;
        if (!strcmp(qu, "index_side_N")) ix[c] = v;
        if (!strcmp(qu, "meter_held")) held[c] = v;
        if (!strcmp(qu, "meter_speed")) speed[c] = v;
    }
    free(t);
    int good = 0, seen = 0;
    for (int c = 0; c < n; c++) {
        if (only_case && strcmp(cases[c], only_case) != 0) continue;
        if (isnan(th[c])) continue; /* a case that reports no hold (optimized, none feasible) */
        seen++;
        const double mean = 0.5 * (th[c] + ix[c]);
        if (!(fabs(th[c] - ix[c]) <= 0.02 * mean))
            fail_msg("%s %s: faces %.4f and %.4f N, more than 2%% apart", path, cases[c], th[c], ix[c]);
        /* not held: lost (both faces 0), or the optimized case's pattern still creeping, pressed and balanced,
         * slower than the 5 mm/s its search allows but faster than meter_held's 0.5 mm/s (key pinch since the
         * meter is placed at its stated gap: 3.9 mm/s) */
        const int creeping = !strcmp(cases[c], "optimized") && speed[c] < 5;
        if (held[c] != 1 && !(th[c] == 0 && ix[c] == 0) && !creeping)
            fail_msg("%s %s: the meter is not held, yet pressed (%.4f, %.4f N)", path, cases[c], th[c], ix[c]);
        good += held[c] == 1 && mean > 1;
    }
    assert_true(seen > 0);
    return good;
}

static void test_faces_agree_in_every_case(void **state)
{
    (void)state;
    check_faces("tests/reference/key_pinch.tsv", NULL);
    check_faces("tests/reference/tip_pinch.tsv", NULL);
    /* and a live run of the shipped scene keeps the rule (held and balanced, or lost with both faces 0) */
    char dir[256], errp[300], res[300], out[300];
    assert_non_null(make_tmp(dir, sizeof dir, "pinch"));
    snprintf(errp, sizeof errp, "%s/err", dir);
    snprintf(res, sizeof res, "%s/out/results.tsv", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    const char *args[] = {"run", "scenes/key_pinch.cfg", "-o", out, "--case", "fused_AdP_20", "--quiet", NULL};
    assert_int_equal(handsim_run(args, errp, 120), 0);
    check_faces(res, "fused_AdP_20");
    remove_tree(dir);
    /* the check is not empty: the hand-calculated configuration (one free DoF per digit) held dynamically from its
     * static balance for 1.5 s: the meter at rest on the two distal pads, its faces within 2 % */
    static struct hand_model F;
    struct environment env;
    double q[DOF_COUNT], act[MUS_COUNT];
    struct static_result sr;
    double off;
    fused_tip_balance(&F, &env, q, act, &sr, &off);
    for (int i = 0; i < 3; i++) env.centre_m[i] += off * env.meter_axis[i];
    struct sim sim;
    struct hs_error err = {0};
    assert_int_equal(sim_init(&sim, &F, &env, sr.q_rad, act, &err), HS_OK);
    for (int k = 0; k < 1500; k++) assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
    const double th = sim.s.meter_thumb_N, ix = sim.s.meter_index_N, mean = meter_reading_N(th, ix);
    const double v = pinch_slide_m_s(&sim.s, &sim.env);
    print_message("held 1.5 s: faces %.4f / %.4f N, slide %.3f mm/s, shares %.2f %.2f\n", th, ix, 1e3 * v,
                  pinch_pad_share(&sim.s, PAD_TDP), pinch_pad_share(&sim.s, PAD_IDP));
    assert_true(mean > 0.5);
    if (!(fabs(th - ix) <= 0.02 * mean)) fail_msg("faces %.4f and %.4f N, more than 2%% apart", th, ix);
    assert_true(fabs(v) < 5e-4);
    assert_true(pinch_pad_share(&sim.s, PAD_TDP) > 0.99 && pinch_pad_share(&sim.s, PAD_IDP) > 0.99);
    sim_free(&sim);
}

/* A lost hold gives the optimizer a slope (exp_pinch_opt.c): three thumb patterns that all lose the meter (tip
 * posture, AdP at 60, 80 and 100 %, DI1 at 10 %) end with the same 0 on both faces, which scored all three the
 * same; their mean readings over the hold (the lost hold's score) differ, and each is the mean of the reading
 * over the steps the test takes itself (0 after the loss). */
static void test_lost_hold_has_a_slope(void **state)
{
    (void)state;
    struct exp_pinch_spec sp;
    memset(&sp, 0, sizeof sp);
    sp.m = &M, sp.tip = 1, sp.index_pad = PAD_IDP, sp.preload_m = 5e-4;
    for (int d = 0; d < DOF_COUNT; d++) sp.posture_rad[d] = TIP_DEG[d] * HS_DEG;
    struct hs_error err = {0};
    assert_int_equal(meter_load("scenes/hand/meter.tsv", &sp.meter, &err), HS_OK);
    struct environment env;
    double q[DOF_COUNT], score[3];
    assert_int_equal(pinch_place(&sp, &M, &env, q), 0);
    for (int k = 0; k < 3; k++) {
        double act[MUS_COUNT] = {0};
        act[MUS_ADPO] = act[MUS_ADPT] = 0.6 + 0.2 * k, act[MUS_DI1P] = act[MUS_DI1T] = 0.1;
        struct pinch_hold h;
        assert_int_equal(pinch_hold_quiet(&M, &env, PAD_IDP, q, act, 1.5, 1e-3, &h, &err), HS_OK);
        assert_true(h.lost && h.thumb_N == 0 && h.index_N == 0);
        struct sim sim;
        assert_int_equal(sim_init(&sim, &M, &env, q, act, &err), HS_OK);
        double sum = 0;
        for (int i = 0; i < 1500 && !pinch_meter_lost(&sim); i++) {
            assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
            sum += meter_reading_N(sim.s.meter_thumb_N, sim.s.meter_index_N);
        }
        sim_free(&sim);
        score[k] = h.reading_mean_N;
        print_message("AdP %.0f %%: lost at %.3f s, mean reading over the hold %.4f N\n", 100 * act[MUS_ADPO],
                      sim.s.t_s, score[k]);
        assert_true(fabs(score[k] - sum / 1500) < 1e-12 && score[k] > 1e-3);
    }
    assert_true(fabs(score[1] - score[0]) > 1e-4 && fabs(score[2] - score[1]) > 1e-4);
}

/* A scene with the given body after the experiment line: `handsim check` exits 2 and names line and key. */
static void refused(const char *body, int line, const char *key)
{
    char dir[256], path[300], errp[300], msg[2048], want[128];
    assert_non_null(make_tmp(dir, sizeof dir, "pinchkeys"));
    snprintf(path, sizeof path, "%s/s.cfg", dir);
    snprintf(errp, sizeof errp, "%s/err", dir);
    char text[2048];
    snprintf(text, sizeof text, "experiment = \"key_pinch\";\n%s", body);
    write_text_or_fail(path, text);
    char args[400];
    snprintf(args, sizeof args, "check %s", path);
    int st = handsim_shell(args, errp, msg, sizeof msg);
    snprintf(want, sizeof want, "s.cfg:%d: %s", line, key);
    if (st != 2 || !strstr(msg, want)) fail_msg("exit %d, message '%s': want exit 2 and '%s'", st, msg, want);
    remove_tree(dir);
}

static void test_meter_keys_refused(void **state)
{
    (void)state;
    refused("meter = {\n thickness_cm = 0.0;\n};\n", 3, "meter.thickness_cm");
    refused("meter = {\n mass_g = -1.0;\n};\n", 3, "meter.mass_g");
    refused("meter = {\n face_radius_cm = 9.0;\n};\n", 3, "meter.face_radius_cm");
    refused("meter = {\n thickness_cm = 1.0;\n colour = \"red\";\n};\n", 4, "meter.colour");
    refused("meter = {\n index_pad = \"TDP\";\n};\n", 3, "meter.index_pad");
    refused("meter = {\n preload_mm = 5.0;\n};\n", 3, "meter.preload_mm");
    refused("meter = {\n index_start = \"sideways\";\n};\n", 3, "meter.index_start");
    refused("meter = {\n posture_deg = { MCP_flex = 200.0; };\n};\n", 3, "posture_deg.MCP_flex");
    refused("meter = {\n centre_cm = [12.0, 7.0, 3.0];\n};\n", 3, "meter.axis");
    refused("meter = {\n centre_cm = [12.0, 7.0, 3.0];\n axis = [0.0, 0.0, 0.0];\n};\n", 4, "meter.axis");
    refused("index_hold = {\n FPL = 0.5;\n};\n", 3, "index_hold.FPL");
    refused("index_hold = {\n DI1p = 1.5;\n};\n", 3, "index_hold.DI1p");
    refused("object = {\n kind = \"plane\";\n};\n", 3, "object.kind");
    refused("cases = ( { name = \"a\"; } );\n", 2, "cases");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_reading_by_hand),    cmocka_unit_test(test_face_contact_at_the_pressed_centroid),
        cmocka_unit_test(test_faces_agree_in_every_case), cmocka_unit_test(test_lost_hold_has_a_slope),
        cmocka_unit_test(test_meter_keys_refused),
    };
    return cmocka_run_group_tests_name("pinch", tests, setup_model, NULL);
}
