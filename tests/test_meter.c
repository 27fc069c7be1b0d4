/* test_meter.c: the pinch meter (meter.h, env.h ENV_METER; docs/model.md, "The pinch meter").
 *   hold      a tip pinch on the meter (thumb FPL and AdPo against the index held still): after 0.5 s its
 *             two faces carry forces within 2% of each other and it moves slower than 0.5 mm/s along its
 *             slide (the block is free along it: the faces agree only once it has settled, which is why they
 *             differ by more than 10% at 5 ms);
 *   by hand   every DoF fused but the thumb's MP, the faces frictionless and no gravity: at rest (3 s) the meter's
 *             reading is the MP moment of FPL and of the passive joint, divided by the lever of the face's
 *             normal about the MP axis, F = -(r_FPL F_FPL + M_passive) / ((x - c) x n . a);
 *   data      the meter table's errors name file, line and column.
 * The tip posture: the thumb distal pad facing the index distal pad, the thumb's CMC opened until the two
 * capsules are 9 mm apart, the 1 cm meter centred between them along their common normal. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "contact.h"
#include "kin.h"
#include "meter.h"
#include "passive.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static void seg_capsule(const struct hand_model *m, const struct hand_pose *p, int s, double a[3], double b[3])
{
    const double o[3] = {0, 0, 0}, t[3] = {m->seg[s].length_m, 0, 0};
    kin_point(p, s, o, a);
    kin_point(p, s, t, b);
}

/* The tip posture q and the meter between the distal pads (gap 9 mm: 0.5 mm into each pad at the start). */
static void tip_setup(const struct hand_model *m, double q[DOF_COUNT], struct environment *e)
{
    double deg[DOF_COUNT] = {-10, 0, 40, 20, 60, 0, 30, 0};
    struct contact_geom g = {0};
    struct hand_pose p;
    for (double c = -10; c > -40; c -= 0.25) {
        deg[DOF_CMC_FLEX] = c;
        for (int d = 0; d < DOF_COUNT; d++) q[d] = deg[d] * HS_DEG;
        kin_forward(m, q, &p);
        double a0[3], a1[3], b0[3], b1[3];
        seg_capsule(m, &p, SEG_THUMB_DP, a0, a1);
        seg_capsule(m, &p, SEG_INDEX_DP, b0, b1);
        g = contact_capsule_cylinder(a0, a1, m->seg[SEG_THUMB_DP].radius_m, b0, b1, m->seg[SEG_INDEX_DP].radius_m);
        if (-g.depth_m >= 0.009) break;
    }
    assert_true(-g.depth_m >= 0.009 && -g.depth_m < 0.0095);
    struct meter_params mp;
    struct hs_error err = {0};
    assert_int_equal(meter_load("scenes/hand/meter.tsv", &mp, &err), HS_OK);
    assert_true(fabs(mp.thickness_m - 0.01) < 1e-15 && fabs(mp.mass_kg - 0.1) < 1e-15 &&
                fabs(mp.face_radius_m - 0.01) < 1e-15);
    assert_int_equal(meter_environment(&mp, g.point, g.normal, e), 0);
}

static double slide_velocity(const struct sim *s)
{
    const double *v = s->s.obj.vel_m_s, *a = s->env.meter_axis;
    return v[0] * a[0] + v[1] * a[1] + v[2] * a[2];
}

static void test_hold_faces_agree(void **state)
{
    (void)state;
    double q[DOF_COUNT], a0[MUS_COUNT] = {0};
    struct environment e;
    tip_setup(&M, q, &e);
    struct sim sim;
    struct hs_error err = {0};
    /* the index held where it stands (fused): the meter's balance between a pressing thumb and a rigid index; whether
     * the index holds by its own muscles is the experiments' question, not the meter's */
    static struct hand_model R;
    R = M;
    for (int d = DOF_MCP_FLEX; d <= DOF_DIP_FLEX; d++) R.fused[d] = 1, R.fused_rad[d] = q[d];
    assert_int_equal(sim_init(&sim, &R, &e, q, a0, &err), HS_OK);
    sim.s.alpha[MUS_FPL] = 0.2, sim.s.alpha[MUS_ADPO] = 0.2;
    double early_thumb = 0, early_index = 0;
    for (int i = 1; i <= 500; i++) {
        if (sim_step(&sim, 1e-3, &err)) fail_msg("step %d: %s", i, err.msg);
        if (i == 5) early_thumb = sim.s.meter_thumb_N, early_index = sim.s.meter_index_N;
    }
    const double th = sim.s.meter_thumb_N, ix = sim.s.meter_index_N, v = slide_velocity(&sim);
    /* not settled at 5 ms: the comparison at the end is not one that holds at any time */
    assert_true(fabs(early_thumb - early_index) > 0.1 * early_thumb);
    if (!(th > 0.5)) fail_msg("the digits do not press the meter: %g N", th);
    if (!(fabs(th - ix) <= 0.02 * meter_reading_N(th, ix)))
        fail_msg("faces %.4f N (thumb) and %.4f N (index): more than 2%% apart", th, ix);
    if (!(fabs(v) < 5e-4)) fail_msg("the meter slides at %.3g mm/s", 1e3 * v);
    sim_free(&sim);
}

static void test_static_by_hand(void **state)
{
    (void)state;
    static struct hand_model F; /* the model with every DoF but MP fused, frictionless, without gravity */
    F = M;
    double q[DOF_COUNT], a0[MUS_COUNT] = {0};
    struct environment e;
    tip_setup(&F, q, &e);
    for (int d = 0; d < DOF_COUNT; d++) F.fused[d] = d != DOF_MP_FLEX, F.fused_rad[d] = q[d];
    F.friction.mu_pad = 0;
    F.gravity_m_per_s2[0] = F.gravity_m_per_s2[1] = F.gravity_m_per_s2[2] = 0;
    struct sim sim;
    struct hs_error err = {0};
    assert_int_equal(sim_init(&sim, &F, &e, q, a0, &err), HS_OK);
    sim.s.alpha[MUS_FPL] = 0.3;
    for (int i = 1; i <= 3000; i++)
        if (sim_step(&sim, 1e-3, &err)) fail_msg("step %d: %s", i, err.msg);
    /* the hand calculation at the final posture */
    struct hand_sources src;
    sim_sources_evaluate(&F, &e, sim.s.q_rad, NULL, &sim.s.obj, &src);
    const struct hand_pose *p = &src.pose;
    double n[3], x[3], mean, dmean, half;
    for (int i = 0; i < 3; i++) n[i] = e.meter_axis[i], x[i] = sim.s.pad_point_m[PAD_TDP][i]; /* thumb face: +axis */
    const double *c = p->centre_m[DOF_MP_FLEX], *a = p->axis[DOF_MP_FLEX];
    double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    double lever = (r[1] * n[2] - r[2] * n[1]) * a[0] + (r[2] * n[0] - r[0] * n[2]) * a[1] +
                   (r[0] * n[1] - r[1] * n[0]) * a[2];
    passive_split(&F.passive[DOF_MP_FLEX], sim.s.q_rad[DOF_MP_FLEX], &mean, &dmean, &half);
    const double r_fpl = src.paths.r_m[MUS_FPL][DOF_MP_FLEX], F_fpl = sim.s.muscle_force_N[MUS_FPL];
    const double want = -(r_fpl * F_fpl + mean) / lever;
    const double th = sim.s.meter_thumb_N, ix = sim.s.meter_index_N;
    print_message("MP %.2f deg: r_FPL %.2f mm, F_FPL %.2f N, M_passive %.4f N m, lever %.2f mm: %.4f N by hand, faces "
                  "%.4f and %.4f N\n",
                  sim.s.q_rad[DOF_MP_FLEX] / HS_DEG, 1e3 * r_fpl, F_fpl, mean, 1e3 * lever, want, th, ix);
    assert_true(want > 0.5);
    if (!(fabs(th - want) <= 0.02 * want && fabs(ix - want) <= 0.02 * want))
        fail_msg("the meter reads %.4f N (thumb face) and %.4f N (index face); by hand %.4f N", th, ix, want);
    sim_free(&sim);
}

static void test_meter_table_errors(void **state)
{
    (void)state;
    char path[] = "/tmp/test_meter_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    const char *text = "# comment\nthickness_cm\tmass_g\tface_radius_cm\n1.0\t-5\t1\n";
    assert_true(write(fd, text, strlen(text)) == (ssize_t)strlen(text));
    close(fd);
    struct meter_params mp;
    struct hs_error err = {0};
    assert_int_equal(meter_load(path, &mp, &err), HS_EINPUT);
    assert_int_equal(err.line, 3);
    assert_string_equal(err.key, "mass_g");
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hold_faces_agree),
        cmocka_unit_test(test_static_by_hand),
        cmocka_unit_test(test_meter_table_errors),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
