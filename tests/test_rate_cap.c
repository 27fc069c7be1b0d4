/* test_rate_cap.c: every step of the default integrator's Newton iteration (src/step/ratestep.c)
 * converges. Before the hold, a step that had not converged within 300 solves (cycling: friction's
 * normal force updated at every iterate overshot its fixed point, or an iterate stalled on a kink)
 * applied its last solve, so where it stopped was decided by the state's last bits (docs/model.md,
 * "Steps that ended at the cap"). The hold changes nothing before the 300th solve, so the steps that
 * converged before take the same path (bench_step's end-state hashes are unchanged).
 *  - A recorded case: sweeps/palmar_grasp_object variant 0006 case 2 (tests/scenes/rate_hold_grasp.cfg)
 *    at step 230: its first 300 solves are the old iteration's and end unconverged with the step's
 *    equations off by several percent; the hold converges, and the equations' residual at its solve
 *    (rate_residual: from the laws, not from the iteration's linearisation) is small.
 *  - The benchmark's held grasp never needs the hold (its instruction counts are those of ordinary
 *    steps). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "scene_fixture.h"
#include <math.h>
#include <stdio.h>

struct held_record {
    long held, seen_held, unconverged;
    double first_t_s, worst_at_cap, worst_held;
};

static int after_step(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    (void)case_name, (void)index, (void)err, (void)n;
    struct held_record *r = ctx;
    const struct rate_stats *st = &sim->rate_stats;
    if (st->held_steps > r->seen_held) { /* this step needed the hold: its residuals */
        if (r->seen_held == 0) r->first_t_s = sim->s.t_s, r->worst_at_cap = INFINITY;
        r->seen_held = st->held_steps;
        if (st->residual_at_cap < r->worst_at_cap) r->worst_at_cap = st->residual_at_cap;
        if (st->residual_held > r->worst_held) r->worst_held = st->residual_held;
    }
    r->held = st->held_steps, r->unconverged = st->unconverged_steps;
    return 0;
}

static void test_recorded_cycle_converges(void **state)
{
    (void)state;
    struct held_record r = {0};
    run_case_every_step("tests/scenes/rate_hold_grasp.cfg", "2", 1e-3, after_step, &r);
    print_message("held steps %ld (first at %.3f s), unconverged %ld; residual at the cap >= %.3g, after the hold "
                  "<= %.3g\n",
                  r.held, r.first_t_s, r.unconverged, r.worst_at_cap, r.worst_held);
    assert_true(r.held >= 1);                        /* the old iteration's 300 solves did not converge here */
    assert_true(fabs(r.first_t_s - 0.230) < 0.5e-3); /* the step main recorded (docs/model.md) */
    assert_int_equal(r.unconverged, 0);              /* the hold converged */
    assert_true(r.worst_at_cap > 1e-2);              /* what the old step applied was off its equations */
    assert_true(r.worst_held < 1e-4);                /* the hold's solve satisfies them */
}

static void test_bench_grasp_never_holds(void **state)
{
    (void)state;
    struct sim s;
    struct hs_error err = {0};
    held_grasp_start(&s, SIM_JOINT_SPACE);
    for (int i = 0; i < 2000; i++) assert_int_equal(sim_step(&s, 1e-3, &err), HS_OK);
    assert_int_equal(s.rate_stats.held_steps, 0);
    assert_int_equal(s.rate_stats.unconverged_steps, 0);
    sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_recorded_cycle_converges),
        cmocka_unit_test(test_bench_grasp_never_holds),
    };
    return cmocka_run_group_tests_name("rate_cap", tests, setup_model, NULL);
}
