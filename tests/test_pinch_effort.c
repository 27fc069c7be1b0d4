/* test_pinch_effort.c: effort = "strongest_held" of key and tip pinch (src/study/exp_pinch_scale.c,
 * exp_pinch.h pinch_strongest_held; docs/experiments.md, "key_pinch and tip_pinch").
 *   caps       pinch_scaled: each muscle at c x the activation it reaches under the hand's caps, the index hold
 *              alike, by hand (1.0 commanded under a 0.4 cap at c = 0.5: 0.2; 0.3 under the cap: 0.15), and the
 *              index placed at its rest under the scaled hold. Scaling the command before the cap would leave a
 *              muscle commanded at 1.0 at its cap down to c = 0.4;
 *   strongest  on the example plan's hand (tetraplegic-high passive moments, every muscle capped at 40 %), the key
 *              pinch's alternative pattern with the index hold: a hold made here at the command the search reads
 *              keeps the index stable, and every command the search tries above it (the grid's levels, the
 *              halfway step) does not. The command is neither the full one nor none, so the check is not empty:
 *              at the full command this hand's index does not hold (the example's key pinch read 0 N so);
 *   keys       a bad effort is refused at the scene's line (./build/handsim, $HANDSIM). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "handsim_run.h"
#include "exp_pinch.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static struct hand_model H; /* the example profile's hand */

static int setup(void **state)
{
    (void)state;
    struct model_spec s;
    model_spec_default(&s);
    s.hand_length_m = 0.19, s.hand_breadth_m = 0.09, s.passive_level = PASSIVE_HIGH, s.firing_period_s = 0.08;
    for (int u = 0; u < MUS_COUNT; u++) s.act_cap_set[u] = 1, s.act_cap[u] = 0.4;
    struct hs_error err = {0};
    int rc = model_load(&H, &s, &err);
    if (rc) print_error("%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    return rc;
}

/* scenes/key_pinch.cfg's meter and hold: the index at the placing posture's angles unless placed at its rest */
static void key_spec(struct exp_pinch_spec *sp)
{
    static const double deg[DOF_COUNT] = {-5, 12, 20, 10, 60, 0, 20, 10};
    memset(sp, 0, sizeof *sp);
    sp->m = &H;
    for (int d = 0; d < DOF_COUNT; d++) sp->posture_rad[d] = deg[d] * HS_DEG;
    sp->index_pad = PAD_IMP, sp->preload_m = 5e-4, sp->settle_s = 1.5, sp->effort_search = 1;
    sp->hold_act[MUS_FDP] = sp->hold_act[MUS_EI] = sp->hold_act[MUS_DI1P] = sp->hold_act[MUS_DI1T] = 1;
    struct hs_error err = {0};
    assert_int_equal(meter_load("scenes/hand/meter.tsv", &sp->meter, &err), HS_OK);
}

static void test_caps_then_scale(void **state)
{
    (void)state;
    struct exp_pinch_spec sp, out;
    key_spec(&sp);
    sp.hold_act[MUS_EI] = 0.3;
    double act[MUS_COUNT] = {0}, a[MUS_COUNT];
    act[MUS_ADPO] = 1.0, act[MUS_FPL] = 0.3, act[MUS_FDP] = 1.0;
    pinch_scaled(&sp, act, 0.5, a, &out);
    assert_float_equal(a[MUS_ADPO], 0.2, 1e-12);
    assert_float_equal(a[MUS_FPL], 0.15, 1e-12);
    assert_float_equal(a[MUS_FDP], 0.2, 1e-12);
    assert_float_equal(a[MUS_APB], 0.0, 1e-12);
    assert_float_equal(out.hold_act[MUS_FDP], 0.2, 1e-12);
    assert_float_equal(out.hold_act[MUS_EI], 0.15, 1e-12);
    assert_float_equal(out.hold_act[MUS_DI1T], 0.2, 1e-12);
    assert_int_equal(out.index_rest, 1);
    assert_int_equal(sp.index_rest, 0); /* the spec given is left as it was */
}

/* one quiet hold at command c: is the index stable? its reading into *N (may be NULL) */
static int stable_at(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const double act[MUS_COUNT], double c,
                     double *N)
{
    struct exp_pinch_spec at;
    double a[MUS_COUNT];
    pinch_scaled(sp, act, c, a, &at);
    struct pinch_verdict v;
    struct hs_error err = {0};
    assert_int_equal(pinch_hold(rc, &at, "check", a, 0, 0, 0, &v, NULL, &err), HS_OK);
    if (N) *N = v.reading_N;
    return v.placed && !v.stopped && v.stable;
}

static void test_search_reads_the_strongest_held_command(void **state)
{
    (void)state;
    struct exp_pinch_spec sp;
    key_spec(&sp);
    struct exp_common com = {.dt_s = 0.001};
    snprintf(com.scene_name, sizeof com.scene_name, "effort");
    struct run_opts opt = {.quiet = 1};
    struct run_ctx rc = {.com = &com, .opt = &opt};
    double named[LP_NAMED][MUS_COUNT], act[MUS_COUNT];
    lateral_named_patterns(named);
    for (int u = 0; u < MUS_COUNT; u++) act[u] = named[2][u] + sp.hold_act[u]; /* the alternative with the hold */
    static struct pinch_found f;
    struct hs_error err = {0};
    assert_int_equal(pinch_strongest_held(&rc, &sp, act, 0, 0, &f, &err), HS_OK);
    const double c = f.scale;
    const int holds = f.holds;
    assert_int_equal(f.stops, 0);
    assert_true(f.have_end && f.verdict.stable); /* the hold kept is the one read */
    const double step = 1.0 / PN_EFFORT_GRID;
    assert_true(c > step / 4 && c < 1 - step / 4);
    double N = -1;
    assert_true(stable_at(&rc, &sp, act, c, &N));
    assert_true(N > 0.1);
    assert_float_equal(f.verdict.reading_N, N, 0); /* the search's hold is the one a hold of its own gives */
    for (int j = PN_EFFORT_GRID; j * step > c + 1e-9; j--) assert_false(stable_at(&rc, &sp, act, j * step, NULL));
    const double level = round(c / step) * step;
    if (fabs(c - level) < 1e-9) assert_false(stable_at(&rc, &sp, act, c + step / 2, NULL)); /* the halfway step */
    /* the holds tried: the levels from the top down to c's, and the halfway step */
    assert_int_equal(holds, PN_EFFORT_GRID - (int)floor(c / step + 1e-9) + 2); /* c < 1: the halfway step too */
}

static void test_bad_effort_refused(void **state)
{
    (void)state;
    char dir[256], path[300], errp[300];
    assert_non_null(make_tmp(dir, sizeof dir, "pinch_effort"));
    snprintf(path, sizeof path, "%s/s.cfg", dir);
    snprintf(errp, sizeof errp, "%s/err", dir);
    write_text_or_fail(path, "experiment = \"key_pinch\";\neffort = \"maximal\";\n");
    const char *args[] = {"check", path, NULL};
    const int st = handsim_run(args, errp, 60);
    char *msg = read_all(errp, NULL);
    if (st != 2 || !msg || !strstr(msg, "s.cfg:2: effort")) fail_msg("exit %d, message '%s'", st, msg ? msg : "");
    free(msg);
    remove_tree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_caps_then_scale),
        cmocka_unit_test(test_search_reads_the_strongest_held_command),
        cmocka_unit_test(test_bad_effort_refused),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
