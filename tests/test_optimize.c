/* test_optimize.c: the optimizer against forward static solves. Every target posture or force is
 * produced (or checked) by statics_solve at known activations, and every answer is re-solved
 * forward here, so a test fails when the optimizer reports a posture or a quality that the model
 * does not produce. Also: bounds, an unreachable target, a grip force on a fixed cylinder,
 * determinism, all 15 muscles at once, minimum effort with co-contraction, failed static solves,
 * progress reports, bad input, the sensitivity ranking against the model's own moment arms, and the
 * lateral pinch's optimum. The search on analytic problems is tested in test_opt_search.c. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "experiment.h"
#include "model.h"
#include "optimize.h"
#include "statics.h"
#include <math.h>
#include <string.h>

#include "hand_fixture.h" /* M, loaded once by setup_model */

/* The static posture at act from the straight posture; asserts convergence. */
static struct static_result forward(const struct hand_model *m, const struct environment *env,
                                    const double act[MUS_COUNT])
{
    double q0[DOF_COUNT] = {0};
    struct static_result sr;
    struct hs_error err = {0};
    assert_int_equal(statics_solve(m, env, act, q0, &sr, &err), HS_OK);
    assert_true(sr.converged);
    return sr;
}

/* A position task on the index flexion DoFs with the thumb abducted by APL 0.3. */
static void position_task(struct opt_task *t, const int *muscles, int n, const double q_target[DOF_COUNT])
{
    *t = opt_task_default(OPT_POSITION);
    t->m = &M;
    t->nfree = n;
    for (int i = 0; i < n; i++) t->free_muscle[i] = muscles[i];
    t->act_max = 1;
    t->base_act[MUS_APL] = 0.3;
    t->target[DOF_MCP_FLEX] = t->target[DOF_PIP_FLEX] = t->target[DOF_DIP_FLEX] = 1;
    memcpy(t->target_rad, q_target, sizeof t->target_rad);
    t->nstarts = 8;
    t->seed = 1;
}

static double objective_deg2(const struct opt_task *t, const double q[DOF_COUNT])
{
    double s = 0;
    for (int d = 0; d < DOF_COUNT; d++)
        if (t->target[d]) s += pow((t->target_rad[d] - q[d]) / HS_DEG, 2);
    return s;
}

/* The reported answer is what the model does at the reported activations: free ones in bounds,
 * the rest at base, the posture and objective those of a forward static solve. */
static void check_answer_is_honest(const struct opt_task *t, const struct opt_result *r)
{
    int is_free[MUS_COUNT] = {0};
    for (int i = 0; i < t->nfree; i++) is_free[t->free_muscle[i]] = 1;
    for (int u = 0; u < MUS_COUNT; u++) {
        if (is_free[u]) {
            assert_true(r->act[u] >= 0);
            assert_true(r->act[u] <= t->act_max);
        } else {
            assert_float_equal(r->act[u], t->base_act[u], 0);
        }
    }
    struct static_result sr = forward(t->m, t->env, r->act);
    for (int d = 0; d < DOF_COUNT; d++) assert_float_equal(r->q_rad[d], sr.q_rad[d], 0.01 * HS_DEG);
    if (t->kind == OPT_POSITION)
        assert_float_equal(r->objective, objective_deg2(t, sr.q_rad), 1e-3 + 1e-4 * r->objective);
    else assert_float_equal(r->force_N, sr.grip_N, 1e-4 * (1 + sr.grip_N));
    assert_true(r->evaluations > 0);
}

/* A posture made by FDS 0.15, EI 0.30, PI1 0.25 is found again within 0.5 deg per joint. */
static void test_recover_known_posture(void **state)
{
    (void)state;
    double act[MUS_COUNT] = {0};
    act[MUS_APL] = 0.3, act[MUS_FDS] = 0.15, act[MUS_EI] = 0.30, act[MUS_PI1] = 0.25;
    struct static_result target = forward(&M, NULL, act);
    static const int mus[3] = {MUS_FDS, MUS_EI, MUS_PI1};
    struct opt_task t;
    position_task(&t, mus, 3, target.q_rad);
    struct opt_result r;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    check_answer_is_honest(&t, &r);
    assert_true(r.converged);
    for (int d = 0; d < DOF_COUNT; d++)
        if (t.target[d]) assert_float_equal(r.q_rad[d], target.q_rad[d], 0.25 * HS_DEG);
    assert_true(r.objective <= 0.05 + 1e-9); /* default quality_tol */
}

/* act_max 0.4 with a target that needs FDS 0.8 and PI1 0.6: never beyond the bound, the residual
 * is reported, and it is no worse than the obvious candidate at the bound corner. */
static void test_bounds_respected(void **state)
{
    (void)state;
    double act[MUS_COUNT] = {0};
    act[MUS_APL] = 0.3, act[MUS_FDS] = 0.8, act[MUS_PI1] = 0.6;
    struct static_result target = forward(&M, NULL, act);
    static const int mus[3] = {MUS_FDS, MUS_EI, MUS_PI1};
    struct opt_task t;
    position_task(&t, mus, 3, target.q_rad);
    t.act_max = 0.4;
    struct opt_result r;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    check_answer_is_honest(&t, &r);
    double corner[MUS_COUNT] = {0};
    corner[MUS_APL] = 0.3, corner[MUS_FDS] = 0.4, corner[MUS_PI1] = 0.4;
    struct static_result sc = forward(&M, NULL, corner);
    assert_true(r.objective <= objective_deg2(&t, sc.q_rad) + 0.05 + 1e-9);
    assert_true(r.objective > 1.0); /* the target is out of reach within the bound */
}

/* MCP 90, PIP 0, DIP 0 with EI alone (an extensor): the best is EI off; the objective is large and
 * equals the minimum of a fine sweep of EI by hand, not zero. */
static void test_unreachable_reports_residual(void **state)
{
    (void)state;
    double q_target[DOF_COUNT] = {0};
    q_target[DOF_MCP_FLEX] = 90 * HS_DEG;
    static const int mus[1] = {MUS_EI};
    struct opt_task t;
    position_task(&t, mus, 1, q_target);
    struct opt_result r;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    check_answer_is_honest(&t, &r);
    double best = HUGE_VAL, act[MUS_COUNT] = {0};
    act[MUS_APL] = 0.3;
    for (int k = 0; k <= 50; k++) {
        act[MUS_EI] = k / 50.0;
        best = fmin(best, objective_deg2(&t, forward(&M, NULL, act).q_rad));
    }
    assert_true(r.objective > 1000);
    assert_true(r.objective >= best - 1.0);  /* a grid of 0.02 cannot be beaten by much ... */
    assert_true(r.objective <= best + 0.05); /* ... and the optimizer is as good as the grid */
}

static struct environment cylinder(void)
{
    struct environment env;
    memset(&env, 0, sizeof env);
    env.kind = ENV_FIXED_CYLINDER;
    env.centre_m[0] = 0.14, env.centre_m[1] = 0.035, env.centre_m[2] = 0.02;
    env.radius_m = 0.01, env.length_m = 0.06;
    env.pad_enabled[PAD_IPP] = env.pad_enabled[PAD_IMP] = env.pad_enabled[PAD_IDP] = 1;
    return env;
}

/* FDS presses the flexing finger on a fixed cylinder: a 3 N grip within 1%, and the reported
 * force is the forward solve's. The target lies between the grips at FDS 0 and 1. */
static void test_force_on_cylinder(void **state)
{
    (void)state;
    struct environment env = cylinder();
    double a0[MUS_COUNT] = {0}, a1[MUS_COUNT] = {0};
    a1[MUS_FDS] = 1;
    double g0 = forward(&M, &env, a0).grip_N, g1 = forward(&M, &env, a1).grip_N;
    const double F = 3.0;
    assert_true(g0 < F && F < g1);
    struct opt_task t;
    t = opt_task_default(OPT_FORCE);
    t.m = &M;
    t.env = &env;
    t.nfree = 1;
    t.free_muscle[0] = MUS_FDS;
    t.act_max = 1;
    t.target_force_N = F;
    t.nstarts = 4;
    t.seed = 5;
    struct opt_result r;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    check_answer_is_honest(&t, &r);
    assert_float_equal(r.force_N, F, 0.01 * F);
    assert_float_equal(r.objective, (F - r.force_N) * (F - r.force_N), 1e-9);
    assert_true(r.act[MUS_FDS] > 0 && r.act[MUS_FDS] < 1);
}

/* force_pad_mask: the force is that of the named pads only (here the middle phalanx's), and a
 * DoF of range_dof_mask outside its physiological range is never reported. */
static void test_force_pad_mask_and_range(void **state)
{
    (void)state;
    struct environment env = cylinder();
    struct opt_task t;
    t = opt_task_default(OPT_FORCE);
    t.m = &M;
    t.env = &env;
    t.nfree = 1;
    t.free_muscle[0] = MUS_FDS;
    t.act_max = 1;
    t.force_pad_mask = 1u << PAD_IMP;
    t.range_dof_mask = 1u << DOF_PIP_FLEX;
    t.nstarts = 3;
    t.seed = 9;
    double a1[MUS_COUNT] = {0};
    a1[MUS_FDS] = 1;
    struct static_result s1 = forward(&M, &env, a1);
    t.target_force_N = 0.5 * s1.pad_normal_N[PAD_IMP];
    struct opt_result r;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    struct static_result sr = forward(&M, &env, r.act);
    assert_float_equal(r.force_N, sr.pad_normal_N[PAD_IMP], 1e-4 * (1 + r.force_N));
    assert_float_equal(r.force_N, t.target_force_N, 0.01 * t.target_force_N);
    assert_true(sr.q_rad[DOF_PIP_FLEX] >= M.rom_min_rad[DOF_PIP_FLEX]);
    assert_true(sr.q_rad[DOF_PIP_FLEX] <= M.rom_max_rad[DOF_PIP_FLEX]);
    t.force_pad_mask = 1u << PAD_COUNT;
    assert_int_equal(opt_solve(&t, &r, &err), HS_EINPUT);
}

/* Same seed, same answer (bit for bit); a task for finger case 1. */
static void case1_task(struct opt_task *t)
{
    double q_target[DOF_COUNT] = {0};
    q_target[DOF_MCP_FLEX] = 40 * HS_DEG, q_target[DOF_PIP_FLEX] = 45 * HS_DEG, q_target[DOF_DIP_FLEX] = 15 * HS_DEG;
    static const int mus[4] = {MUS_FDS, MUS_EI, MUS_EDC, MUS_PI1};
    position_task(t, mus, 4, q_target);
}

static void test_same_seed_same_answer(void **state)
{
    (void)state;
    struct opt_task t;
    case1_task(&t);
    t.seed = 7;
    struct opt_result a, b;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &a, &err), HS_OK);
    assert_int_equal(opt_solve(&t, &b, &err), HS_OK);
    assert_memory_equal(a.act, b.act, sizeof a.act);
    assert_memory_equal(a.q_rad, b.q_rad, sizeof a.q_rad);
    assert_true(a.objective == b.objective);
    assert_int_equal(a.evaluations, b.evaluations);
    assert_int_equal(a.alternatives, b.alternatives);
    check_answer_is_honest(&t, &a);
    /* another seed gives an answer of the same quality */
    t.seed = 8;
    struct opt_result c;
    assert_int_equal(opt_solve(&t, &c, &err), HS_OK);
    assert_true(fabs(c.objective - a.objective) <= 0.05 + 1e-9);
}

/* All 15 muscles at once on all 8 DoFs, toward a posture made by a known 15-muscle pattern: the
 * optimization converges and the objective reaches ~0 (the activations need not be unique). */
static void test_fifteen_muscles(void **state)
{
    (void)state;
    double act[MUS_COUNT];
    for (int u = 0; u < MUS_COUNT; u++) act[u] = 0.1 + 0.02 * u;
    struct static_result target = forward(&M, NULL, act);
    struct opt_task t;
    t = opt_task_default(OPT_POSITION);
    t.m = &M;
    t.nfree = MUS_COUNT;
    for (int u = 0; u < MUS_COUNT; u++) t.free_muscle[u] = u;
    t.act_max = 1;
    for (int d = 0; d < DOF_COUNT; d++) t.target[d] = 1, t.target_rad[d] = target.q_rad[d];
    t.nstarts = 4;
    t.seed = 2;
    struct opt_result r;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    check_answer_is_honest(&t, &r);
    assert_true(r.converged);
    print_message("15 muscles: stage-1 objective %g, reported %g deg^2; total activation %g -> %g\n", r.figure,
                  r.objective, r.total_act_stage1, r.total_act);
    assert_true(r.figure <= 0.05);                        /* stage 1 reaches the target */
    assert_true(r.objective <= r.figure + 0.05 + 1e-6);   /* stage 2 stays within quality_tol of it */
    assert_true(r.total_act < r.total_act_stage1 - 0.01); /* and spends the redundancy on less effort */
    for (int d = 0; d < DOF_COUNT; d++) assert_float_equal(r.q_rad[d], target.q_rad[d], 0.25 * HS_DEG);
}

/* Co-contraction (FDS, EI, EDC 0.3, PI1 0.2; EI and EDC nearly redundant on the flexion DoFs): the
 * reported solution reaches the posture with no more total activation than the pattern that made
 * it, and the redundancy shows as alternatives of the same quality. */
static void test_minimum_effort_and_alternatives(void **state)
{
    (void)state;
    double act[MUS_COUNT] = {0};
    act[MUS_APL] = 0.3, act[MUS_FDS] = 0.3, act[MUS_EI] = 0.3, act[MUS_EDC] = 0.3, act[MUS_PI1] = 0.2;
    struct static_result target = forward(&M, NULL, act);
    static const int mus[4] = {MUS_FDS, MUS_EI, MUS_EDC, MUS_PI1};
    struct opt_task t;
    position_task(&t, mus, 4, target.q_rad);
    t.quality_tol = 0.05;
    struct opt_result r;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    check_answer_is_honest(&t, &r);
    assert_true(r.objective <= t.quality_tol + 1e-9);
    double sum = 0;
    for (int i = 0; i < 4; i++) sum += r.act[mus[i]];
    assert_true(sum <= 0.3 + 0.3 + 0.3 + 0.2 + 1e-9);
    assert_true(r.alternatives >= 1);
    assert_true(r.alternative_spread > 0.05);
    assert_true(r.alternative_spread <= 1.0);
}

/* A unit whose static force is not finite for any activation > 0 makes every static solve with it
 * fail: the answer never uses it, and what is reported is still a converged forward posture. */
static void test_failed_statics_never_reported(void **state)
{
    (void)state;
    static struct hand_model bad;
    bad = M;
    bad.muscle[MUS_FDS].Km_N_per_m = NAN;
    double q_target[DOF_COUNT] = {0};
    q_target[DOF_MCP_FLEX] = 60 * HS_DEG, q_target[DOF_PIP_FLEX] = 40 * HS_DEG;
    static const int mus[3] = {MUS_FDS, MUS_EI, MUS_PI1};
    struct opt_task t;
    position_task(&t, mus, 3, q_target);
    t.m = &bad;
    struct opt_result r;
    struct hs_error err = {0};
    int rc = opt_solve(&t, &r, &err);
    if (rc == HS_OK) {
        assert_float_equal(r.act[MUS_FDS], 0, 0);
        check_answer_is_honest(&t, &r);
        assert_true(isfinite(r.objective));
    } else {
        assert_int_equal(rc, HS_ENUMERIC); /* "no converged point", never a made-up answer */
    }
}

struct progress_log {
    int calls, last_evaluations, monotone;
    double last_best;
};

static void on_progress(void *ctx, int evaluations, double best)
{
    struct progress_log *p = ctx;
    if (p->calls > 0 && (best > p->last_best || evaluations < p->last_evaluations)) p->monotone = 0;
    p->calls++;
    p->last_evaluations = evaluations;
    p->last_best = best;
}

static void test_progress_reported(void **state)
{
    (void)state;
    struct opt_task t;
    case1_task(&t);
    t.nstarts = 2;
    struct progress_log log = {0, 0, 1, HUGE_VAL};
    t.progress = on_progress;
    t.progress_ctx = &log;
    struct opt_result r;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    assert_true(log.calls >= r.evaluations / 20); /* every few evaluations */
    assert_true(log.calls >= 2);
    assert_true(log.monotone);
    assert_int_equal(log.last_evaluations, r.evaluations);
    assert_float_equal(log.last_best, r.objective, 0.05 + 1e-9); /* within quality_tol of the best seen */
}

static void test_bad_input(void **state)
{
    (void)state;
    struct opt_task t;
    struct opt_result r;
    struct hs_error err = {0};
    case1_task(&t);
    t.act_max = 0;
    assert_int_equal(opt_solve(&t, &r, &err), HS_EINPUT);
    case1_task(&t);
    t.nfree = 0;
    assert_int_equal(opt_solve(&t, &r, &err), HS_EINPUT);
    case1_task(&t);
    t.free_muscle[1] = t.free_muscle[0];
    assert_int_equal(opt_solve(&t, &r, &err), HS_EINPUT);
    case1_task(&t);
    t.kind = OPT_FORCE; /* no object */
    t.target_force_N = 2;
    assert_int_equal(opt_solve(&t, &r, &err), HS_EINPUT);
    case1_task(&t);
    memset(t.target, 0, sizeof t.target);
    assert_int_equal(opt_solve(&t, &r, &err), HS_EINPUT);
    struct sensitivity s;
    assert_int_equal(opt_sensitivity(&M, NULL, NULL, 11, &s, &err), HS_EINPUT);
}

/* Sensitivity. The index MCP flexion moment per unit activation at 0 deg is about r_MCP F_iso;
 * among the units that flex the MCP and nothing else of the thumb (FDS, FDP, PI1), the ranking of
 * the MCP positive list follows that product, computed here from the model's own parameters.
 * Invariants: step 0 is the base equilibrium for every muscle, slope = q(100%) - q(0%), units that
 * do not cross the index (constant arms, all zero there) are in no index list, extensors (r < 0
 * at MCP) are in the negative list, and each list's ranks are 1..n without gaps. */
static void test_sensitivity_ranking(void **state)
{
    (void)state;
    static struct sensitivity s;
    struct hs_error err = {0};
    assert_int_equal(opt_sensitivity(&M, NULL, NULL, 10, &s, &err), HS_OK);
    assert_int_equal(s.nsteps, 10);
    double zero[MUS_COUNT] = {0};
    struct static_result base = forward(&M, NULL, zero);
    for (int u = 0; u < MUS_COUNT; u++)
        for (int d = 0; d < DOF_COUNT; d++) {
            assert_float_equal(s.q_rad[u][0][d], base.q_rad[d], 0.01 * HS_DEG);
            assert_true(fabs(s.slope_rad[u][d] - (s.q_rad[u][10][d] - s.q_rad[u][0][d])) <= 1e-12);
        }
    /* a step in the middle is a forward solve too */
    double half[MUS_COUNT] = {0};
    half[MUS_FDP] = 0.5;
    struct static_result h = forward(&M, NULL, half);
    for (int d = 0; d < DOF_COUNT; d++) assert_float_equal(s.q_rad[MUS_FDP][5][d], h.q_rad[d], 0.05 * HS_DEG);

    static const int flex[3] = {MUS_FDS, MUS_FDP, MUS_PI1};
    double mom[3];
    for (int i = 0; i < 3; i++) {
        int u = flex[i];
        assert_true(M.moment_arm_m[u][DOF_MCP_FLEX] > 0);
        mom[i] = M.moment_arm_m[u][DOF_MCP_FLEX] * M.muscle[u].Fiso_N;
        assert_true(s.rank_pos[DOF_MCP_FLEX][u] > 0);
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (mom[i] > 1.05 * mom[j])
                assert_true(s.rank_pos[DOF_MCP_FLEX][flex[i]] < s.rank_pos[DOF_MCP_FLEX][flex[j]]);
    for (int u = 0; u < MUS_COUNT; u++) {
        int crosses_index = M.geometric[u];
        for (int d = DOF_MCP_FLEX; d < DOF_COUNT; d++) crosses_index |= M.moment_arm_m[u][d] != 0;
        if (!crosses_index)
            for (int d = DOF_MCP_FLEX; d < DOF_COUNT; d++) {
                assert_int_equal(s.rank_pos[d][u], 0);
                assert_int_equal(s.rank_neg[d][u], 0);
            }
        if (!M.geometric[u] && M.moment_arm_m[u][DOF_MCP_FLEX] < 0 && M.moment_arm_m[u][DOF_PIP_FLEX] <= 0)
            assert_true(s.rank_neg[DOF_MCP_FLEX][u] > 0);
    }
    for (int d = 0; d < DOF_COUNT; d++) {
        int np = 0, nn = 0, seen_p[MUS_COUNT + 1] = {0}, seen_n[MUS_COUNT + 1] = {0};
        for (int u = 0; u < MUS_COUNT; u++) {
            assert_false(s.rank_pos[d][u] > 0 && s.rank_neg[d][u] > 0);
            if (s.rank_pos[d][u]) {
                np++;
                assert_true(s.slope_rad[u][d] > 0);
                seen_p[s.rank_pos[d][u]]++;
            }
            if (s.rank_neg[d][u]) {
                nn++;
                assert_true(s.slope_rad[u][d] < 0);
                seen_n[s.rank_neg[d][u]]++;
            }
        }
        for (int k = 1; k <= np; k++) assert_int_equal(seen_p[k], 1);
        for (int k = 1; k <= nn; k++) assert_int_equal(seen_n[k], 1);
        /* rank 1 has the largest |slope| of its list */
        for (int u = 0; u < MUS_COUNT; u++)
            for (int v = 0; v < MUS_COUNT; v++)
                if (s.rank_pos[d][u] && s.rank_pos[d][v] && s.rank_pos[d][u] < s.rank_pos[d][v])
                    assert_true(s.slope_rad[u][d] >= s.slope_rad[v][d]);
    }
}

/* ---- lateral pinch ---- */

/* The lateral-pinch surface of scenes/lateral_pinch.cfg (the radial side of the index), read from
 * the scene itself so that the test follows it. */
static struct environment lateral_plane(void)
{
    static struct scene sc;
    struct hs_error err = {0};
    assert_int_equal(scene_load("scenes/lateral_pinch.cfg", ".", &sc, &err), HS_OK);
    struct environment env = sc.object;
    scene_free(&sc);
    assert_int_equal(env.kind, ENV_PLANE);
    return env;
}

static void lateral_task(struct opt_task *t, const struct environment *env, int nstarts)
{
    static const int mus[6] = {MUS_FPL, MUS_FPB, MUS_APB, MUS_ADPO, MUS_ADPT, MUS_EPL};
    lateral_opt_task(t, &M, env, 6, mus, nstarts, 1);
}

/* The static thumb-pad force of a pattern, by continuation from the relaxed hand in ten steps;
 * feasible: converged, the IP within its range, every thumb DoF off its hard stops, in contact. */
static double named_force(const struct environment *env, const double act[MUS_COUNT], int *feasible)
{
    double q[DOF_COUNT] = {0}, a[MUS_COUNT] = {0};
    struct static_result sr;
    struct hs_error err = {0};
    int ok = statics_solve(&M, env, a, q, &sr, &err) == HS_OK && sr.converged;
    for (int s = 1; s <= 10 && ok; s++) {
        memcpy(q, sr.q_rad, sizeof q);
        for (int u = 0; u < MUS_COUNT; u++) a[u] = act[u] * s / 10.0;
        ok = statics_solve(&M, env, a, q, &sr, &err) == HS_OK && sr.converged;
    }
    *feasible = ok && sr.q_rad[DOF_IP_FLEX] >= M.rom_min_rad[DOF_IP_FLEX] &&
                sr.q_rad[DOF_IP_FLEX] <= M.rom_max_rad[DOF_IP_FLEX] && sr.pad_normal_N[PAD_TDP] > 0.01;
    for (int d = 0; d < DOF_COUNT && *feasible; d++)
        *feasible = sr.q_rad[d] > M.stop_min_rad[d] + 0.05 * HS_DEG && sr.q_rad[d] < M.stop_max_rad[d] - 0.05 * HS_DEG;
    return sr.pad_normal_N[PAD_TDP];
}

/* The optimized lateral pinch is at least as strong as every named pattern that is feasible (a
 * stable IP, off the stops, in contact), its IP is stable, and it is the same optimum within 1 %
 * from 4 and from 16 starts, each with its certificate. */
static void test_lateral_pinch_optimum(void **state)
{
    (void)state;
    struct environment env = lateral_plane();
    double named[LP_NAMED][MUS_COUNT];
    lateral_named_patterns(named);
    struct opt_task t4, t16;
    lateral_task(&t4, &env, 4);
    lateral_task(&t16, &env, 16);
    struct opt_result r4, r16;
    struct hs_error err = {0};
    assert_int_equal(opt_solve(&t4, &r4, &err), HS_OK);
    assert_int_equal(opt_solve(&t16, &r16, &err), HS_OK);
    int nfeasible = 0;
    for (int k = 0; k < LP_NAMED; k++) {
        int feas;
        double f = named_force(&env, named[k], &feas);
        if (!feas) continue;
        nfeasible++;
        assert_true(r4.force_N >= f - 1e-3);
        assert_true(r16.force_N >= f - 1e-3);
    }
    assert_true(nfeasible >= 1);
    assert_float_equal(r4.force_N, r16.force_N, 0.01 * r16.force_N);
    /* 16 starts must certify their optimum. 4 may honestly say "not converged" (their first half can
     * miss the ridge the second half finds), but the answer they end with is the same within 1 %. */
    assert_true(r16.converged);
    assert_true(r16.starts_run == LP_NAMED + 2 + 2 * 16);
    for (const struct opt_result *r = &r4; r; r = r == &r4 ? &r16 : NULL) {
        assert_true(r->q_rad[DOF_IP_FLEX] >= M.rom_min_rad[DOF_IP_FLEX] - 1e-6); /* the constraint tolerance */
        assert_true(r->q_rad[DOF_IP_FLEX] <= M.rom_max_rad[DOF_IP_FLEX] + 1e-6);
        /* every optimum is the end of a start, and their spread is a range of forces: the best force
         * (the certificate's figure) minus the least, which is not below 0 */
        assert_true(r->optima >= 1 && r->optima <= r->starts_run);
        assert_true(r->optima_spread <= r->figure + 1e-9);
        if (r->optima == 1) assert_true(r->optima_spread == 0);
        /* the reported force is the static force of the reported pattern: solved again from the
         * reported posture, the thumb pad presses with the same force */
        struct static_result sr;
        double q0[DOF_COUNT];
        memcpy(q0, r->q_rad, sizeof q0);
        assert_int_equal(statics_solve(&M, &env, r->act, q0, &sr, &err), HS_OK);
        assert_true(sr.converged);
        assert_float_equal(sr.pad_normal_N[PAD_TDP], r->force_N, 1e-6 * (1 + r->force_N));
        for (int u = 0; u < MUS_COUNT; u++) assert_true(r->act[u] >= 0 && r->act[u] <= 1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_recover_known_posture),
        cmocka_unit_test(test_bounds_respected),
        cmocka_unit_test(test_unreachable_reports_residual),
        cmocka_unit_test(test_force_on_cylinder),
        cmocka_unit_test(test_force_pad_mask_and_range),
        cmocka_unit_test(test_same_seed_same_answer),
        cmocka_unit_test(test_fifteen_muscles),
        cmocka_unit_test(test_minimum_effort_and_alternatives),
        cmocka_unit_test(test_failed_statics_never_reported),
        cmocka_unit_test(test_progress_reported),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_sensitivity_ranking),
        cmocka_unit_test(test_lateral_pinch_optimum),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
