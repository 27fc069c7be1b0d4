/* test_pinch_place.c: the pinch meter is placed between the digits at the stated gap (exp_pinch.c pinch_place,
 * thumb_to_gap): the thumb's CMC flexion is moved until the capsules of its distal phalanx and of the index pad's
 * segment are thickness - 2 preload apart, so that each pad starts preload deep into its face.
 *   gap      key pinch with the index at the placing posture (the shipped scene) and at its rest under the full
 *            hold (a closed fist), and tip pinch: the gap at the place found is the wanted one within the search's
 *            0.05 deg step (under 0.1 mm here, on the wide side), the capsules' distance computed here from the segments' end points.
 *            Before, a posture whose gap was already wider than wanted was kept as it was (key pinch 11.4 mm for
 *            9 mm; the fist 37 mm), the meter floated between the digits touching neither, and the thumb struck it
 *            and drove the free block into the index's phalanges at about 1 m/s (in drawn hands of
 *            key_pinch_index_start = rest, a pad 3-4 cm "deep" and the whole draw lost);
 *   start    in those placements a dynamic hold's first step finds both the thumb's distal pad and the index pad
 *            pressing their faces (a meter placed in a wider gap touched neither). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "contact.h"
#include "exp_pinch.h"
#include "kin.h"
#include <math.h>
#include <stdio.h>

static const double KEY_DEG[DOF_COUNT] = {-5, 12, 20, 10, 60, 0, 20, 10};
static const double TIP_DEG[DOF_COUNT] = {-10, 0, 40, 20, 60, 0, 30, 0};

/* The distance between the capsules' axes less their radii: the thumb's distal phalanx and segment seg. */
static double capsule_gap(const double q[DOF_COUNT], int seg)
{
    struct hand_pose p;
    kin_forward(&M, q, &p);
    const double o[3] = {0, 0, 0}, ta[3] = {M.seg[SEG_THUMB_DP].length_m, 0, 0}, tb[3] = {M.seg[seg].length_m, 0, 0};
    double a0[3], a1[3], b0[3], b1[3];
    kin_point(&p, SEG_THUMB_DP, o, a0), kin_point(&p, SEG_THUMB_DP, ta, a1);
    kin_point(&p, seg, o, b0), kin_point(&p, seg, tb, b1);
    /* the nearest points of the two axes, by a fine sampling of both (independent of the contact's closed form) */
    double best = INFINITY;
    for (int i = 0; i <= 400; i++)
        for (int j = 0; j <= 400; j++) {
            double d2 = 0;
            for (int k = 0; k < 3; k++) {
                const double u = a0[k] + i / 400.0 * (a1[k] - a0[k]) - (b0[k] + j / 400.0 * (b1[k] - b0[k]));
                d2 += u * u;
            }
            best = fmin(best, d2);
        }
    return sqrt(best) - M.seg[SEG_THUMB_DP].radius_m - M.seg[seg].radius_m;
}

static void place(int tip, int rest, struct exp_pinch_spec *sp, struct environment *env, double q[DOF_COUNT])
{
    memset(sp, 0, sizeof *sp);
    sp->m = &M, sp->tip = tip, sp->index_pad = tip ? PAD_IDP : PAD_IMP, sp->preload_m = 5e-4, sp->index_rest = rest;
    for (int d = 0; d < DOF_COUNT; d++) sp->posture_rad[d] = (tip ? TIP_DEG : KEY_DEG)[d] * HS_DEG;
    const int hold[] = {MUS_FDP, MUS_EI, MUS_DI1P, MUS_DI1T};
    for (int i = 0; i < 4; i++) sp->hold_act[hold[i]] = 1; /* the scenes' index hold */
    struct hs_error err = {0};
    assert_int_equal(meter_load("scenes/hand/meter.tsv", &sp->meter, &err), HS_OK);
    assert_int_equal(pinch_place(sp, &M, env, q), 0);
}

static void test_placed_at_the_wanted_gap(void **state)
{
    (void)state;
    const int cfg[3][2] = {{0, 0}, {0, 1}, {1, 0}}; /* key at the posture, key at the index's rest, tip */
    const char *what[3] = {"key pinch, the index at the posture", "key pinch, the index at its rest", "tip pinch"};
    for (int c = 0; c < 3; c++) {
        struct exp_pinch_spec sp;
        struct environment env;
        double q[DOF_COUNT], q0[DOF_COUNT];
        place(cfg[c][0], cfg[c][1], &sp, &env, q);
        const double want = sp.meter.thickness_m - 2 * sp.preload_m;
        const double gap = capsule_gap(q, env_pad_segment((enum hs_pad)sp.index_pad));
        /* the posture's gap, before the thumb was moved (the index's angles as placed) */
        memcpy(q0, q, sizeof q0);
        q0[DOF_CMC_FLEX] = sp.posture_rad[DOF_CMC_FLEX];
        const double gap0 = capsule_gap(q0, env_pad_segment((enum hs_pad)sp.index_pad));
        print_message("%s: posture's gap %.2f mm, placed CMC_flex %.2f deg, gap %.3f mm, wanted %.3f mm\n", what[c],
                      1e3 * gap0, q[DOF_CMC_FLEX] / HS_DEG, 1e3 * gap, 1e3 * want);
        /* on the wide side of the crossing, within one 0.05 deg step of CMC flexion (0.06 mm here) */
        if (!(gap > want - 1e-5 && gap < want + 1e-4))
            fail_msg("%s: gap %.3f mm, wanted %.3f mm", what[c], 1e3 * gap, 1e3 * want);
    }
}

static void test_first_step_presses_both_faces(void **state)
{
    (void)state;
    for (int c = 0; c < 2; c++) { /* key pinch at the posture, then at the index's rest (the fist) */
        struct exp_pinch_spec sp;
        struct environment env;
        double q[DOF_COUNT], act[MUS_COUNT];
        place(0, c, &sp, &env, q);
        memcpy(act, sp.hold_act, sizeof act);
        struct sim sim;
        struct hs_error err = {0};
        assert_int_equal(sim_init(&sim, &M, &env, q, act, &err), HS_OK);
        assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
        const double th = sim.s.pad_depth_m[PAD_TDP], ix = sim.s.pad_depth_m[PAD_IMP];
        print_message("index %s: after 1 ms TDP %.3f mm, IMP %.3f mm into their faces\n", c ? "at rest" : "at posture",
                      1e3 * th, 1e3 * ix);
        assert_true(th > 1e-4 && ix > 1e-4);
        sim_free(&sim);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_placed_at_the_wanted_gap),
        cmocka_unit_test(test_first_step_presses_both_faces),
    };
    return cmocka_run_group_tests_name("pinch_place", tests, setup_model, NULL);
}
