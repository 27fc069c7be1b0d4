/* test_lateral_pad.c: in lateral pinch the thumb touches the surface through its distal pad's
 * sphere sector only (docs/model.md, "Objects and tasks"; scenes/hand/contact.tsv), for every IP fusion
 * angle the surgical sweep offers (-10..50 deg), with the adductor and with FPL alone (the
 * "current" strategies of lateral_pinch). At every step of the settle where the pad carries a
 * force, its point lies on the sphere (midway between the sphere's surface and the plane: at
 * R - d/2 from the centre, straight below it along the normal) and inside the sector's cone; at
 * the end the pad still presses (the thumb has not slipped past the sector's rim, nor through the
 * surface). The scene's geometry: the plane z = 3.03 cm, normal +Z (scenes/lateral_pinch.cfg). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "kin.h"
#include "model.h"
#include "sim.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static struct environment surface(void)
{
    struct environment e;
    memset(&e, 0, sizeof e);
    e.kind = ENV_PLANE;
    e.plane_point_m[0] = 0.12, e.plane_point_m[1] = 0.02, e.plane_point_m[2] = 0.0303;
    e.plane_normal[2] = 1;
    e.pad_enabled[PAD_TDP] = 1;
    e.lateral_pad = 1;
    return e;
}

/* Settle 1.5 s at 1 ms from the straight thumb, IP fused at fusion_deg, the strategy's muscles at
 * full activation; check the contact at every step. Returns the largest angle (deg) between the
 * pad's direction and the contact direction seen. */
static double settle_on_sphere(int fpl, double fusion_deg)
{
    static struct hand_model m;
    m = M;
    struct surgery s = {.kind = SURGERY_FUSION, .dof = DOF_IP_FLEX, .angle_rad = fusion_deg * HS_DEG};
    struct hs_error err = {0};
    assert_int_equal(surgery_apply(&m, &s, &err), HS_OK);
    struct environment env = surface();
    double q0[DOF_COUNT] = {0};
    struct sim sim;
    assert_int_equal(sim_init(&sim, &m, &env, q0, NULL, &err), HS_OK);
    if (fpl) sim.s.alpha[MUS_FPL] = 1;
    else sim.s.alpha[MUS_ADPO] = sim.s.alpha[MUS_ADPT] = 1;
    const double R = m.shapes.lat_radius_m, cos_half = cos(m.shapes.lat_half_angle_rad);
    double worst_deg = 0;
    for (int i = 0; i < 1500; i++) {
        double q[DOF_COUNT]; /* the posture the step computes its contacts at */
        memcpy(q, sim.s.q_rad, sizeof q);
        assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
        if (!(sim.s.pad_normal_N[PAD_TDP] > 0)) continue;
        struct hand_pose p;
        kin_forward(&m, q, &p);
        double c[3], axis[3];
        kin_point(&p, SEG_THUMB_DP, m.shapes.lat_centre_m, c);
        for (int k = 0; k < 3; k++) axis[k] = p.seg[SEG_THUMB_DP].R[3 * k + 1];
        const double *x = sim.s.pad_point_m[PAD_TDP], d = sim.s.pad_depth_m[PAD_TDP];
        double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
        double dist = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (fabs(dist - (R - 0.5 * d)) > 1e-9)
            fail_msg("%s, fusion %g deg, t = %.3f s: the contact point is %.3f cm from the sphere's centre, not "
                     "R - d/2 = %.3f cm",
                     fpl ? "FPL" : "AdP", fusion_deg, sim.s.t_s, 100 * dist, 100 * (R - 0.5 * d));
        /* and straight below the centre: along the plane's normal */
        assert_float_equal(r[0] / dist, 0, 1e-9);
        assert_float_equal(r[1] / dist, 0, 1e-9);
        double cosang = (r[0] * axis[0] + r[1] * axis[1] + r[2] * axis[2]) / dist;
        double ang = acos(fmax(-1, fmin(1, cosang))) / HS_DEG;
        if (ang > worst_deg) worst_deg = ang;
        if (cosang < cos_half - 1e-9)
            fail_msg("%s, fusion %g deg, t = %.3f s: the contact point is %.1f deg from the pad's direction, outside "
                     "the sector",
                     fpl ? "FPL" : "AdP", fusion_deg, sim.s.t_s, ang);
    }
    if (!(sim.s.pad_normal_N[PAD_TDP] > 1))
        fail_msg("%s, fusion %g deg: the pad does not press at the end (%.3g N): the thumb left the sector",
                 fpl ? "FPL" : "AdP", fusion_deg, sim.s.pad_normal_N[PAD_TDP]);
    sim_free(&sim);
    return worst_deg;
}

static void test_sphere_only_over_fusion_range(void **state)
{
    (void)state;
    for (int fpl = 0; fpl < 2; fpl++)
        for (double a = -10; a <= 50; a += 10) {
            double w = settle_on_sphere(fpl, a);
            if (getenv("LATERAL_VERBOSE"))
                print_message("%s fusion %g: widest contact %.1f deg from the pad axis\n", fpl ? "FPL" : "AdP", a, w);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_only_over_fusion_range),
    };
    return cmocka_run_group_tests_name("lateral_pad", tests, setup_model, NULL);
}
