/* test_rate_check.c: the default step's Newton iteration (src/step/ratestep.c) against the same step
 * solved to a far tighter tolerance. The iteration stops when a step changes no pad's force by more
 * than 1e-5 of itself (RATE_TOL); what it applies (the last solve, a Newton or a chord step) must then
 * lie within that tolerance of the step's exact solution, which the tight iteration stands for
 * (rate_stats.check_tol 1e-9: every step iterated again on copies, the applied result unchanged).
 *  - The benchmark's held grasp (bench_step's 2000 steps).
 *  - Every case of palmar_dynamic (16000 steps with contacts made and lost): where the chord step was
 *    taken on a factor from across a kink (up to ten times stiffer than the tangent at the iterate), its
 *    short step passed the test unconverged and the pad forces were 5e-5 from the tight solve's.
 * Bound: RATE_TOL itself, 1e-5 of a pad's force (+ 0.01 N). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "scene_fixture.h"
#include <math.h>
#include <stdio.h>

#define TIGHT_TOL 1e-9
#define BOUND_FORCE_REL 1e-5

static void test_bench_grasp_within_tolerance_of_tight(void **state)
{
    (void)state;
    struct sim s;
    struct hs_error err = {0};
    held_grasp_start(&s, SIM_JOINT_SPACE);
    s.rate_stats.check_tol = TIGHT_TOL;
    for (int i = 0; i < 2000; i++) assert_int_equal(sim_step(&s, 1e-3, &err), HS_OK);
    const struct rate_stats *st = &s.rate_stats;
    print_message("grasp: %ld steps checked; pad force within %.3g (relative; mean %.3g), velocities within %.3g "
                  "(mean %.3g)\n",
                  st->checked_steps, st->check_force_rel, st->check_force_rel_sum / st->checked_steps, st->check_u,
                  st->check_u_sum / st->checked_steps);
    assert_int_equal(s.rate_stats.checked_steps, 2000);
    assert_true(s.rate_stats.check_force_rel <= BOUND_FORCE_REL);
    assert_true(s.rate_stats.check_force_rel > 0); /* the check compares two different iterations */
    sim_free(&s);
}

struct check_record {
    long checked;
    double force_rel, u, force_sum, u_sum;
};

/* Switches the check on at the case's first step (the experiment owns the sim; it is not const there),
 * and keeps the case's figures at its last. */
static int every_step(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    (void)case_name, (void)index, (void)err, (void)n;
    struct check_record *r = ctx;
    struct rate_stats *st;
    const struct rate_stats *cst = &sim->rate_stats;
    memcpy(&st, &cst, sizeof st); /* the hook's sim is const to the hook, not an object defined const */
    st->check_tol = TIGHT_TOL;
    r->checked = st->checked_steps, r->force_rel = st->check_force_rel, r->u = st->check_u;
    r->force_sum = st->check_force_rel_sum, r->u_sum = st->check_u_sum;
    return 0;
}

static void test_palmar_dynamic_within_tolerance_of_tight(void **state)
{
    (void)state;
    double worst = 0, sum_force = 0, sum_u = 0;
    long steps = 0;
    for (int c = 1; c <= 8; c++) {
        char name[4];
        snprintf(name, sizeof name, "%d", c);
        struct check_record r = {0};
        run_case_every_step("scenes/palmar_dynamic.cfg", name, 1e-3, every_step, &r);
        print_message("palmar_dynamic case %s: %ld steps checked; pad force within %.3g (mean %.3g), velocities "
                      "within %.3g (mean %.3g)\n",
                      name, r.checked, r.force_rel, r.force_sum / r.checked, r.u, r.u_sum / r.checked);
        sum_force += r.force_sum, sum_u += r.u_sum, steps += r.checked;
        assert_true(r.checked >= 1990);
        if (r.force_rel > worst) worst = r.force_rel;
    }
    print_message("palmar_dynamic: %ld steps; mean pad force distance %.3g, mean velocity distance %.3g\n", steps,
                  sum_force / steps, sum_u / steps);
    assert_true(worst <= BOUND_FORCE_REL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bench_grasp_within_tolerance_of_tight),
        cmocka_unit_test(test_palmar_dynamic_within_tolerance_of_tight),
    };
    return cmocka_run_group_tests_name("rate_check", tests, setup_model, NULL);
}
