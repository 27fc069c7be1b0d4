/* test_statics.c: continuation of a static solve, and a static case that does not converge is
 * reported, not fatal (statics.h, exp_palmar.c).
 *  - statics_continue from a converged neighbour reaches the same equilibrium as a plain solve
 *    that converges, with the residual within tolerance;
 *  - statics_solve_continued returns the plain answer untouched when that converged;
 *  - a palmar_fixed run with cases that stalled (tests/scenes/palmar_fixed_unconverged.cfg:
 *    d3.0_m1.2's residual stayed near 6e-3 N m with FDS and FDP at their bound, a pad astride the
 *    edge of contact) finishes with exit 0 and reports every case: a case with converged = 0 would
 *    have a residual above the 1e-6 N m tolerance and be named on stderr and in table.md, a converged
 *    one is below it and named nowhere; since the static pad law's onset ramp every case converges.
 *    Runs ./build/handsim ($HANDSIM) for it;
 *  - a contact between the digits acts on both in a static solve: +F on the thumb, -F on the index at the
 *    same point, each digit's balance checked against the force's moment computed by hand;
 *  - the Jacobian's grouping of a DoF of each digit into one evaluation: each digit's residual rows are blind to
 *    the other digit's DoFs bit for bit wherever statics_digits_coupled says they are apart (and not for DI1t),
 *    and a solve with the grouping gives the very balance of one that takes every column on its own. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "handsim_run.h"
#include "model.h"
#include "statics.h"
#include "kin.h"
#include <math.h>


static void test_continuation_reaches_the_plain_answer(void **state)
{
    (void)state;
    struct environment env = cylinder_in_the_way(ENV_FIXED_CYLINDER);
    double rest_act[MUS_COUNT] = {0}, act[MUS_COUNT] = {0}, q0[DOF_COUNT] = {0};
    act[MUS_FDS] = 0.3, act[MUS_EI] = 0.1;
    struct static_result rest, plain, cont;
    struct hs_error err = {0};
    assert_int_equal(statics_solve(&M, &env, rest_act, q0, &rest, &err), HS_OK);
    assert_true(rest.converged);
    assert_int_equal(statics_solve(&M, &env, act, q0, &plain, &err), HS_OK);
    assert_true(plain.converged);
    assert_true(plain.grip_N > 0.5); /* the finger presses the cylinder: not a trivial balance */
    assert_int_equal(statics_continue(&M, &env, act, rest_act, rest.q_rad, &cont, &err), HS_OK);
    assert_true(cont.converged);
    assert_true(cont.residual_Nm < 1e-6);
    for (int d = 0; d < DOF_COUNT; d++) assert_float_equal(cont.q_rad[d], plain.q_rad[d], 1e-6);
    assert_float_equal(cont.grip_N, plain.grip_N, 1e-4 * plain.grip_N);
}

static void test_continued_keeps_a_converged_plain_solve(void **state)
{
    (void)state;
    struct environment env = cylinder_in_the_way(ENV_FIXED_CYLINDER);
    double rest_act[MUS_COUNT] = {0}, act[MUS_COUNT] = {0}, q0[DOF_COUNT] = {0};
    act[MUS_FDS] = 0.3;
    struct static_result rest, plain, cont;
    struct hs_error err = {0};
    assert_int_equal(statics_solve(&M, &env, rest_act, q0, &rest, &err), HS_OK);
    assert_int_equal(statics_solve(&M, &env, act, q0, &plain, &err), HS_OK);
    assert_int_equal(statics_solve_continued(&M, &env, act, q0, rest_act, rest.q_rad, &cont, &err), HS_OK);
    assert_memory_equal(cont.q_rad, plain.q_rad, sizeof plain.q_rad);
    assert_true(cont.residual_Nm == plain.residual_Nm);
}

/* The value of (case, quantity) in results.tsv text; NAN when absent. */
static double value_of(const char *tsv, const char *cas, const char *q)
{
    char key[160];
    snprintf(key, sizeof key, "palmar_fixed\t%s\t%s\t", cas, q);
    const char *p = strstr(tsv, key);
    return p ? strtod(p + strlen(key), NULL) : NAN;
}

static void test_unconverged_case_is_reported(void **state)
{
    (void)state;
    char dir[256], out[300], errp[300], path[400];
    assert_non_null(make_tmp(dir, sizeof dir, "statics"));
    snprintf(out, sizeof out, "%s/run", dir);
    snprintf(errp, sizeof errp, "%s/stderr", dir);
    const char *args[] = {"run", "tests/scenes/palmar_fixed_unconverged.cfg", "-o", out, "-q", NULL};
    assert_int_equal(handsim_run(args, errp, 120), 0);
    snprintf(path, sizeof path, "%s/results.tsv", out);
    char *tsv = read_all(path, NULL);
    snprintf(path, sizeof path, "%s/table.md", out);
    char *md = read_all(path, NULL);
    char *e = read_all(errp, NULL);
    assert_non_null(tsv);
    assert_non_null(md);
    assert_non_null(e);
    static const char *const cases[] = {"d4_m0.3", "d3.0_m1.2", "d8.5_m1.2", "d8.5_m2.4"};
    int bad = 0;
    for (int c = 0; c < 4; c++) {
        static const char *const q[] = {"FDS", "FDP", "feasible", "force", "converged", "residual"};
        for (int k = 0; k < 6; k++)
            if (!isfinite(value_of(tsv, cases[c], q[k]))) fail_msg("case %s has no finite %s", cases[c], q[k]);
        double conv = value_of(tsv, cases[c], "converged"), res = value_of(tsv, cases[c], "residual");
        char said[160];
        snprintf(said, sizeof said, "case %s: a static solve did not converge", cases[c]);
        char listed[160];
        snprintf(listed, sizeof listed, "Not converged: case %s (residual", cases[c]);
        assert_true(conv == 0 || conv == 1);
        if (conv == 0) {
            bad++;
            assert_true(res > 1e-6); /* the tolerance is 1e-6 N m */
            assert_non_null(strstr(e, said));
            assert_non_null(strstr(md, listed));
        } else {
            assert_true(res < 1e-6);
            assert_null(strstr(e, said));
            assert_null(strstr(md, listed));
        }
    }
    /* d3.0_m1.2 stalled at 6e-3 N m (a pad astride the edge of contact, where the pad law's onset
     * step f1(0+) leaves no exact root) until the static law ramped that step in over 1 um
     * (statics.c, EDGE_M): now every case balances, and the run reports all four */
    assert_int_equal(bad, 0);
    free(tsv);
    free(md);
    free(e);
    remove_tree(dir);
}

/* The moment of force F at point x about DoF d's axis, by hand: ((x - c) x F) . a. */
static double moment_by_hand(const struct hand_pose *p, int d, const double x[3], const double F[3])
{
    const double *c = p->centre_m[d], *a = p->axis[d];
    const double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    const double t[3] = {r[1] * F[2] - r[2] * F[1], r[2] * F[0] - r[0] * F[2], r[0] * F[1] - r[1] * F[0]};
    return t[0] * a[0] + t[1] * a[1] + t[2] * a[2];
}

/* A tip pinch between the digits alone (no object): FPL flexes the thumb's MP and IP into the index's distal
 * pad, FDS holds the index. At the static answer the contact's force acts on both digits: the thumb's DoFs
 * balance their own moments (the residual without the contact) against the moment of +F, the index's against
 * that of -F, both levers computed here by hand. A solve that applied the force to the thumb alone would
 * leave the index's DoFs balanced without it: their moments of -F would be left over. */
static void test_digit_reaction_balances_both_digits(void **state)
{
    (void)state;
    static const double deg[DOF_COUNT] = {-10, 0, 40, 20, 60, 0, 30, 0}; /* TDP on the index distal pad */
    static struct hand_model F;
    F = M;
    /* two DoFs free, the thumb's MP and the index's PIP: the balance of two levers, well posed without friction */
    double q0[DOF_COUNT], act[MUS_COUNT] = {0};
    for (int d = 0; d < DOF_COUNT; d++) {
        q0[d] = deg[d] * HS_DEG;
        F.fused[d] = d != DOF_MP_FLEX && d != DOF_PIP_FLEX, F.fused_rad[d] = q0[d];
    }
    act[MUS_FPL] = 0.2, act[MUS_FDS] = 0.3;
    struct environment e = environment_default(), apart = environment_default();
    e.digit_contact = 1;
    struct static_result sr;
    struct hs_error err = {0};
    assert_int_equal(statics_solve(&F, &e, act, q0, &sr, &err), HS_OK);
    if (!sr.converged) fail_msg("no static balance: residual %g N m", sr.residual_Nm);
    /* the contact force on the thumb at the answer (the static law, statics_residual's) */
    struct hand_pose p;
    struct pad_contact pc[ENV_MAX_CONTACTS];
    kin_forward(&F, sr.q_rad, &p);
    int n = env_contacts(&F, &e, &p, NULL, NULL, pc);
    double Mthumb = 0, Mindex = 0, Fsum[3] = {0, 0, 0};
    for (int k = 0; k < n; k++) {
        assert_true(pc[k].other_seg >= 0);
        double Fn = pc[k].force.force_N * (pc[k].geom.depth_m < 1e-6 ? pc[k].geom.depth_m / 1e-6 : 1), Fv[3], minus[3];
        for (int i = 0; i < 3; i++) Fv[i] = Fn * pc[k].geom.normal[i], minus[i] = -Fv[i], Fsum[i] += Fv[i];
        Mthumb += moment_by_hand(&p, DOF_MP_FLEX, pc[k].geom.point, Fv);
        Mindex += moment_by_hand(&p, DOF_PIP_FLEX, pc[k].geom.point, minus);
    }
    const double Fmag = sqrt(Fsum[0] * Fsum[0] + Fsum[1] * Fsum[1] + Fsum[2] * Fsum[2]);
    double R0[DOF_COUNT]; /* every other moment: the residual with the digits apart */
    statics_residual(&F, &apart, act, sr.q_rad, R0, NULL);
    print_message("contact %.3f N: MP %.5f + %.5f N m, PIP %.5f + %.5f N m\n", Fmag, R0[DOF_MP_FLEX], Mthumb,
                  R0[DOF_PIP_FLEX], Mindex);
    if (!(Fmag > 0.5)) fail_msg("the digits hardly press: %g N", Fmag);
    /* each side's contact moment is a real share of its balance, and the two balance to the solver's tolerance */
    assert_true(fabs(Mthumb) > 5e-3 && fabs(Mindex) > 5e-3);
    assert_true(fabs(R0[DOF_MP_FLEX] + Mthumb) < 1e-5);
    assert_true(fabs(R0[DOF_PIP_FLEX] + Mindex) < 1e-5);
}

/* The residual's rows of one digit at q and with DoF d of the other digit moved by h: the same bits? */
static int other_digit_rows_unchanged(const struct environment *e, const double act[MUS_COUNT],
                                      const double q[DOF_COUNT], int d, double h, int *pressed)
{
    double R[DOF_COUNT], Rp[DOF_COUNT], qp[DOF_COUNT], pads[PAD_COUNT];
    memcpy(qp, q, sizeof qp);
    qp[d] += h;
    statics_residual(&M, e, act, q, R, pads);
    statics_residual(&M, e, act, qp, Rp, NULL);
    for (int p = 0; p < PAD_COUNT; p++) *pressed |= pads[p] > 0;
    const int first = d < DOFS_PER_DIGIT ? DOFS_PER_DIGIT : 0; /* the other digit's DoFs */
    return memcmp(R + first, Rp + first, DOFS_PER_DIGIT * sizeof *R) == 0;
}

/* What the solve's Jacobian grouping (statics.c, fd_jacobian) rests on: where statics_digits_coupled says the
 * digits are apart, moving any DoF of one digit leaves every residual row of the other the same bit for bit,
 * for each unit alone and all of them together, free, against a fixed cylinder and on the lateral pinch's plane
 * (where pads press); where it says they are coupled (DI1t, a line from the thumb's metacarpal to the index),
 * some row of the other digit does move. */
static void test_digit_rows_apart_bit_for_bit(void **state)
{
    (void)state;
    struct environment envs[3] = {environment_default(), cylinder_in_the_way(ENV_FIXED_CYLINDER)};
    envs[2].kind = ENV_PLANE;
    envs[2].plane_point_m[0] = 0.12, envs[2].plane_point_m[1] = 0.02, envs[2].plane_point_m[2] = 0.0303;
    envs[2].plane_normal[2] = 1, envs[2].pad_enabled[PAD_TDP] = 1, envs[2].lateral_pad = 1;
    static const double deg[3][DOF_COUNT] = {{0}, {-10, 0, 40, 20, 60, 0, 30, 0}, {20, 10, 30, 45, 70, 5, 90, 40}};
    int apart = 0, pressed = 0;
    for (int u = 0; u <= MUS_COUNT; u++) { /* u = MUS_COUNT: every unit at once */
        double act[MUS_COUNT] = {0};
        for (int v = 0; v < MUS_COUNT; v++) act[v] = (v == u || (u == MUS_COUNT && v != MUS_DI1T)) ? 0.6 : 0;
        const int coupled = statics_digits_coupled(&M, &envs[0], act);
        if (u == MUS_DI1T) assert_true(coupled);
        else assert_false(coupled);
        apart += !coupled;
        int all_same = 1;
        for (int e = 0; e < 3; e++)
            for (int k = 0; k < 3; k++) {
                double q[DOF_COUNT];
                for (int d = 0; d < DOF_COUNT; d++) q[d] = deg[k][d] * HS_DEG;
                for (int d = 0; d < DOF_COUNT; d++)
                    for (int s = 0; s < 2; s++)
                        all_same &= other_digit_rows_unchanged(&envs[e], act, q, d, s ? 1e-7 : 0.05, &pressed);
            }
        if (coupled) assert_false(all_same); /* the grouping would be wrong here: the solve does not use it */
        else if (!all_same)
            fail_msg("unit %s alone: a digit's rows move with the other digit's DoFs", hs_muscle_abbr[u]);
    }
    assert_int_equal(apart, MUS_COUNT); /* all but DI1T, and all of them but DI1T together */
    assert_true(pressed);               /* the pads' path was taken, not only the free hand's */
    struct environment touching = envs[0];
    touching.digit_contact = 1;
    double none[MUS_COUNT] = {0};
    assert_true(statics_digits_coupled(&M, &touching, none));
}

/* The grouped Jacobian against the full one, end to end: the same balances bit for bit. A contact between the
 * digits that never happens (the digits apart) changes no residual but makes the solve take every column on
 * its own (statics_digits_coupled), so the two solves differ only in how the Jacobian is made. */
static void test_grouped_jacobian_solves_as_the_full_one(void **state)
{
    (void)state;
    struct environment envs[2] = {environment_default(), cylinder_in_the_way(ENV_FIXED_CYLINDER)};
    double act[MUS_COUNT] = {0}, q0[DOF_COUNT] = {0};
    act[MUS_FDS] = 0.3, act[MUS_EI] = 0.1, act[MUS_APL] = 0.3, act[MUS_FPB] = 0.2;
    for (int e = 0; e < 2; e++) {
        struct environment full = envs[e];
        full.digit_contact = 1;
        assert_false(statics_digits_coupled(&M, &envs[e], act));
        struct static_result a, b;
        struct hs_error err = {0};
        assert_int_equal(statics_solve(&M, &envs[e], act, q0, &a, &err), HS_OK);
        assert_int_equal(statics_solve(&M, &full, act, q0, &b, &err), HS_OK);
        assert_true(a.converged && a.iterations > 1); /* Newton steps taken, each with a Jacobian */
        assert_memory_equal(a.q_rad, b.q_rad, sizeof a.q_rad);
        assert_memory_equal(a.pad_normal_N, b.pad_normal_N, sizeof a.pad_normal_N);
        assert_memory_equal(a.muscle_force_N, b.muscle_force_N, sizeof a.muscle_force_N);
        assert_true(a.residual_Nm == b.residual_Nm && a.iterations == b.iterations);
        if (e == 1) assert_true(a.grip_N > 0.5); /* the index presses the cylinder */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_continuation_reaches_the_plain_answer),
        cmocka_unit_test(test_continued_keeps_a_converged_plain_solve),
        cmocka_unit_test(test_unconverged_case_is_reported),
        cmocka_unit_test(test_digit_reaction_balances_both_digits),
        cmocka_unit_test(test_digit_rows_apart_bit_for_bit),
        cmocka_unit_test(test_grouped_jacobian_solves_as_the_full_one),
    };
    return cmocka_run_group_tests_name("statics", tests, setup_model, NULL);
}
