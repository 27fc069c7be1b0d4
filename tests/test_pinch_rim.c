/* test_pinch_rim.c: the pinch meter is a solid block, not two face discs (meter.h meter_solid_contact,
 * env.c). Before, a pad slid off a face's disc met nothing: it went into the block through its side (the
 * thumb's distal pad and the index's middle phalanx 3-7 mm in, with no force, in the holds below; in drawn
 * hands 8-18 mm, until it came back under the face deeper than its pad law's data and the run stopped).
 *   by hand   a capsule beside the rim, one over an edge, one over a face, one through the side: the depth,
 *             normal and point worked out here from the block's radius and half-thickness;
 *   holds     key and tip pinch from the placing posture (index_start = "posture", the index's angles no
 *             balance of its hold) with the three named thumb patterns and the index at 10 % DI1: after the
 *             first 10 ms no capsule is deeper in the solid block than its pad's contact depth + 1 mm
 *             (before the fix: 4.5 to 6.7 mm). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "exp_pinch.h"
#include "kin.h"
#include <math.h>
#include <stdio.h>

/* the meter at the origin, axis +Z, radius 1 cm, 1 cm thick (half-thickness 5 mm) */
static struct environment block(void)
{
    struct meter_params mp = {.thickness_m = 0.01, .mass_kg = 0.1, .face_radius_m = 0.01};
    const double c[3] = {0, 0, 0}, ax[3] = {0, 0, 1};
    struct environment e;
    assert_int_equal(meter_environment(&mp, c, ax, &e), 0);
    return e;
}

/* within 1e-7 (m, or of a unit normal): the search's point lies where the distance is flat, so it is found to
 * the square root of the rounding (a 0.1 um along the axis moves the depth by far less) */
static void near(double got, double want, const char *what)
{
    if (!(fabs(got - want) < 1e-7)) fail_msg("%s: %.9g, by hand %.9g", what, got, want);
}

static void check(const struct contact_geom *g, double depth_m, const double n[3], const double x[3])
{
    assert_true(g->touching);
    near(g->depth_m, depth_m, "depth");
    for (int i = 0; i < 3; i++) near(g->normal[i], n[i], "normal"), near(g->point[i], x[i], "point");
}

static void test_solid_by_hand(void **state)
{
    (void)state;
    const struct environment e = block();
    const struct object_state o = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    int face; /* enum meter_feature */
    /* beside the rim: axis along y at x = 15 mm, z = 1 mm, r = 8 mm: the rim is 5 mm away, depth 3 mm,
     * normal +x, the point midway between the capsule's surface (x = 7 mm) and the rim (10 mm) */
    const double a1[3] = {0.015, -0.02, 0.001}, b1[3] = {0.015, 0.02, 0.001};
    struct contact_geom g = meter_solid_contact(&e, &o, a1, b1, 0.008, &face);
    assert_int_equal(face, METER_RIM);
    check(&g, 0.003, (const double[3]){1, 0, 0}, (const double[3]){0.0085, 0, 0.001});
    /* over the thumb face's edge: the axis along y at x = 13 mm, z = 9 mm: 3 mm out and 4 mm up from the edge
     * circle (10 mm, 5 mm), 5 mm away; r = 8 mm: depth 3 mm, normal (3, 0, 4)/5 */
    const double a2[3] = {0.013, -0.02, 0.009}, b2[3] = {0.013, 0.02, 0.009};
    g = meter_solid_contact(&e, &o, a2, b2, 0.008, &face);
    assert_int_equal(face, METER_EDGE);
    check(&g, 0.003, (const double[3]){0.6, 0, 0.8}, (const double[3]){0.013 - 0.0065 * 0.6, 0, 0.009 - 0.0065 * 0.8});
    /* over the index's face (z < 0), within the disc: the face is nearest, -1 */
    const double a3[3] = {0.002, -0.005, -0.011}, b3[3] = {0.002, 0.005, -0.011};
    g = meter_solid_contact(&e, &o, a3, b3, 0.008, &face);
    assert_int_equal(face, METER_INDEX_FACE);
    near(g.depth_m, 0.002, "depth over the index's face");
    /* through the side, inside: axis along y at x = 8 mm, z = 0: 2 mm from the rim, 5 mm from either face, so
     * the rim is the way out: depth r + 2 mm, normal +x */
    const double a4[3] = {0.008, -0.003, 0}, b4[3] = {0.008, 0.003, 0};
    g = meter_solid_contact(&e, &o, a4, b4, 0.008, &face);
    assert_int_equal(face, METER_RIM);
    check(&g, 0.010, (const double[3]){1, 0, 0}, (const double[3]){0.008 - 0.5 * (0.008 - 0.002), 0, 0});
    /* clear of the block: not touching */
    const double a5[3] = {0.03, -0.02, 0}, b5[3] = {0.03, 0.02, 0};
    g = meter_solid_contact(&e, &o, a5, b5, 0.008, &face);
    assert_false(g.touching);
}

/* How deep the capsule a-b of radius r is in the solid block (m; <= 0: outside), sampled along its axis. */
static double solid_depth(const struct environment *e, const double c[3], const double a[3], const double b[3],
                          double r)
{
    double best = -1;
    for (int k = 0; k <= 40; k++) {
        double p[3], al = 0, rad2 = 0;
        for (int i = 0; i < 3; i++) p[i] = a[i] + k / 40.0 * (b[i] - a[i]) - c[i], al += p[i] * e->meter_axis[i];
        for (int i = 0; i < 3; i++) {
            const double w = p[i] - al * e->meter_axis[i];
            rad2 += w * w;
        }
        const double dx = sqrt(rad2) - e->meter_face_radius_m, dz = fabs(al) - 0.5 * e->meter_thickness_m;
        const double sd = dx > 0 || dz > 0 ? hypot(fmax(dx, 0), fmax(dz, 0)) : fmax(dx, dz);
        best = fmax(best, r - sd);
    }
    return best;
}

static void test_no_pad_through_the_side(void **state)
{
    (void)state;
    static const double tip_deg[DOF_COUNT] = {25, 8, -10, -10, 40, 0, 30, 10};
    static const double key_deg[DOF_COUNT] = {-5, 12, 20, 10, 60, 0, 20, 10};
    double named[LP_NAMED][MUS_COUNT];
    lateral_named_patterns(named);
    for (int tip = 0; tip < 2; tip++)
        for (int k = 0; k < LP_NAMED; k++) {
            struct exp_pinch_spec sp;
            memset(&sp, 0, sizeof sp);
            sp.m = &M, sp.tip = tip, sp.index_pad = tip ? PAD_IDP : PAD_IMP, sp.preload_m = 5e-4;
            for (int d = 0; d < DOF_COUNT; d++) sp.posture_rad[d] = (tip ? tip_deg : key_deg)[d] * HS_DEG;
            struct hs_error err = {0};
            assert_int_equal(meter_load("scenes/hand/meter.tsv", &sp.meter, &err), HS_OK);
            struct environment env;
            double q[DOF_COUNT], act[MUS_COUNT];
            assert_int_equal(pinch_place(&sp, &M, &env, q), 0);
            memcpy(act, named[k], sizeof act);
            act[MUS_DI1P] += 0.1, act[MUS_DI1T] += 0.1;
            struct sim sim;
            assert_int_equal(sim_init(&sim, &M, &env, q, act, &err), HS_OK);
            double worst = 0;
            int worst_pad = -1;
            for (int i = 0; i < 1500 && !pinch_meter_lost(&sim); i++) {
                if (sim_step(&sim, 1e-3, &err)) fail_msg("%s", err.msg);
                if (sim.s.t_s < 0.01) continue;
                struct hand_pose p;
                kin_forward(&M, sim.s.q_rad, &p);
                for (int pad = PAD_TPP; pad < PAD_COUNT; pad++) {
                    const int s = env_pad_segment((enum hs_pad)pad);
                    double a[3], b[3];
                    const double o[3] = {0, 0, 0}, t[3] = {M.seg[s].length_m, 0, 0};
                    kin_point(&p, s, o, a), kin_point(&p, s, t, b);
                    const double extra = solid_depth(&sim.env, sim.s.obj.centre_m, a, b, M.seg[s].radius_m) -
                                         sim.s.pad_depth_m[pad];
                    if (extra > worst) worst = extra, worst_pad = pad;
                }
            }
            print_message("%s pinch, pattern %d: deepest beyond its pad's contact %.2f mm (%s), hold ended %.3f s\n",
                          tip ? "tip" : "key", k, 1e3 * worst, worst_pad >= 0 ? hs_pad_name[worst_pad] : "-",
                          sim.s.t_s);
            assert_true(worst < 1e-3);
            sim_free(&sim);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_solid_by_hand),
        cmocka_unit_test(test_no_pad_through_the_side),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
