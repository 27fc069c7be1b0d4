/* test_snapfill.c: the renderer on the simulator's own structures: the model's postures filled into
 * snapshots (snapfill.c) and drawn, against hand calculations of where the phalanges and the object land. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "drawlist.h"
#include "experiment.h"
#include "overlay.h"
#include "present.h"
#include "text.h"
#include "frames.h"
#include "still.h"
#include "kin.h"
#include "model.h"
#include "render.h"
#include "scene.h"
#include "sim.h"
#include "snapfill.h"
#include "render_fixture.h"

/* The draw list of the loaded model at MCP 90, PIP 90, DIP 0 deg, against a hand calculation:
 * the index MCP at (9.1, 0, 2.0) cm; flexion rotates the long axis x toward the pad y (kin.h), so the
 * proximal phalanx (5.035 cm, scenes/hand) points along +Y and the middle one (2.717 cm) along -X.
 * The palm box spans X 0 .. 9.1, Y -1.5 .. 1.5, Z -3 .. 3 cm (snapfill.c). */
static void test_drawlist_model_posture(void **state)
{
    (void)state;
    char err[256] = "";
    const struct hand_model *m = load_model();
    struct hand_state *st = state_at(90, 90, 0);
    static struct snapshot snap;
    static struct drawlist dl;
    snapshot_fill(&snap, m, NULL, st, "known posture");
    struct render_opts o = opts_for("side", W, H);
    assert_int_equal(drawlist_build(&snap, &o, &dl, err, sizeof err), 0);
    const double pp_cm = 100 * m->seg[SEG_INDEX_PP].length_m, mp_cm = 100 * m->seg[SEG_INDEX_MP].length_m;
    assert_float_equal(pp_cm, 5.035, 0.002);
    assert_float_equal(mp_cm, 2.717, 0.002);
    const double want[2][2][3] = {{{0.091, 0.0, 0.02}, {0.091, 0.05035, 0.02}},
                                  {{0.091, 0.05035, 0.02}, {0.091 - 0.02717, 0.05035, 0.02}}};
    struct hand_pose p;
    kin_forward(m, st->q_rad, &p);
    int ncap = 0, found = 0;
    for (int i = 0; i < dl.nprims; i++) {
        const struct dl_prim *q = &dl.prims[i];
        if (q->kind == DL_BOX) { /* less the 1.5 cm edge rounding in X and Z */
            assert_float_equal(q->p0[0], 0.0455, 2e-4);
            assert_float_equal(q->p0[1], 0.0, 1e-12);
            assert_float_equal(q->p0[2], -0.005, 1e-12); /* Z = -1.5 z_MCP .. z_MCP, z_MCP = 2 cm */
            assert_float_equal(q->half_extent_m[0], 0.0455 - 0.015, 2e-4);
            assert_float_equal(q->half_extent_m[1], 0.015, 2e-4);
            assert_float_equal(q->half_extent_m[2], 0.025 - 0.015, 2e-4);
        }
        if (q->kind != DL_CAPSULE || q->part == SNAP_PART_PALM)
            continue;     /* the palm's index metacarpal is drawn after the phalanges */
        int seg = ncap++; /* capsules in segment order (snapfill.c) */
        assert_float_equal(q->radius_m, m->seg[seg].radius_m, 0);
        /* narrowing distally to the next phalanx's radius; the distal phalanges keep theirs (the pad) */
        int last = seg == SEG_THUMB_DP || seg == SEG_INDEX_DP;
        assert_float_equal(q->radius1_m,
                           last ? m->seg[seg].radius_m : fmin(m->seg[seg].radius_m, m->seg[seg + 1].radius_m), 0);
        assert_int_equal(q->part, seg <= SEG_THUMB_DP ? SNAP_PART_THUMB : SNAP_PART_INDEX);
        for (int k = 0; k < 3; k++) assert_float_equal(q->p0[k], p.seg[seg].origin_m[k], 1e-12);
        if (seg == SEG_INDEX_PP || seg == SEG_INDEX_MP) {
            const double(*w)[3] = want[seg - SEG_INDEX_PP];
            for (int k = 0; k < 3; k++) {
                assert_float_equal(q->p0[k], w[0][k], 3e-5);
                assert_float_equal(q->p1[k], w[1][k], 3e-5);
            }
            found++;
        }
        if (seg == SEG_INDEX_DP)
            for (int k = 0; k < 3; k++) assert_float_equal(q->p1[k], p.tip_m[DIGIT_INDEX][k], 1e-12);
    }
    assert_int_equal(ncap, SEG_COUNT);
    assert_int_equal(found, 2);
    /* the fitted camera keeps every corner of the view box inside the image */
    for (int c = 0; c < 8; c++) {
        double x[3], px, py;
        for (int k = 0; k < 3; k++) x[k] = (c >> k) & 1 ? snap.view_max_m[k] : snap.view_min_m[k];
        assert_int_equal(render_project(&o, &snap, x, &px, &py), 0);
        assert_true(px >= 0 && px <= W && py >= 0 && py <= H);
    }
    /* a muscle line only above 1 % activation, with the joints' points (FDP: origin, MCP, PIP, DIP, insertion) */
    st->act[MUS_FDP] = 0.009;
    snapshot_fill(&snap, m, NULL, st, NULL);
    assert_int_equal(snap.nlines, 0);
    st->act[MUS_FDP] = 0.5;
    snapshot_fill(&snap, m, NULL, st, NULL);
    assert_int_equal(snap.nlines, 1);
    assert_int_equal(snap.lines[0].npoints, 5);
    assert_float_equal(snap.lines[0].points[0][0], 0.0, 1e-9); /* an extrinsic flexor: from the wrist */
    free(st);
}

/* With the model and a fixed cylinder: the object's pixels are where its projection says, in the fitted
 * camera of every preset. */
static void test_model_object_projected(void **state)
{
    (void)state;
    char err[256] = "";
    const struct hand_model *m = load_model();
    struct hand_state *st = state_at(10, 10, 10);
    struct environment env;
    memset(&env, 0, sizeof env);
    env.kind = ENV_FIXED_CYLINDER;
    env.radius_m = 0.02;
    env.length_m = 0.10;
    set3(env.centre_m, 0.13, 0.06, -0.06); /* palmar of the finger, below it (-Z): not hidden */
    memcpy(st->obj.centre_m, env.centre_m, sizeof env.centre_m);
    static struct snapshot snap;
    snapshot_fill(&snap, m, &env, st, NULL);
    struct renderer *r = renderer_create(W, H, err, sizeof err);
    assert_non_null(r);
    static const char *const views[] = {"side", "palmar", "front"};
    for (int v = 0; v < 3; v++) {
        struct render_opts o = opts_for(views[v], W, H);
        uint8_t *img = draw(r, &snap, &o);
        /* the point of the cylinder nearest the eye on its axis' middle, and points well outside it */
        double near_pt[3] = {0.13, 0.06, -0.06}, px, py;
        if (v == 0) near_pt[2] = -0.06 + 0.049; /* side: the top cap, seen from +Z */
        if (v == 1) near_pt[1] = 0.06 + 0.019;  /* palmar: from +Y */
        if (v == 2) near_pt[0] = 0.13 + 0.019;  /* front: from +X */
        assert_int_equal(render_project(&o, &snap, near_pt, &px, &py), 0);
        assert_true(px >= 0 && px < W && py >= 0 && py < H);
        const uint8_t *p = px_at(img, W, px, py);
        assert_true(p[2] > p[0]); /* bluish-grey object, not skin (red highest) or background */
        assert_false(is_background(p));
        free(img);
    }
    renderer_destroy(r);
    free(st);
}

/* Two postures of the loaded model: the images differ where the finger moved and not at the palm's
 * far (wrist) end. */
static void test_model_postures_differ(void **state)
{
    (void)state;
    char err[256] = "";
    const struct hand_model *m = load_model();
    struct hand_state *a = state_at(0, 0, 0), *b = state_at(60, 80, 40);
    static struct snapshot sa, sb;
    snapshot_fill(&sa, m, NULL, a, NULL);
    snapshot_fill(&sb, m, NULL, b, NULL);
    assert_memory_equal(sa.view_min_m, sb.view_min_m, sizeof sa.view_min_m); /* the camera stays put */
    struct render_opts o = opts_for("side", W, H);
    struct renderer *r = renderer_create(W, H, err, sizeof err);
    uint8_t *ia = draw(r, &sa, &o), *ib = draw(r, &sb, &o);
    struct hand_pose pa;
    kin_forward(m, a->q_rad, &pa);
    double px, py, mid[3];
    for (int k = 0; k < 3; k++) mid[k] = 0.5 * (pa.seg[SEG_INDEX_MP].origin_m[k] + pa.tip_m[DIGIT_INDEX][k]);
    render_project(&o, &sa, mid, &px, &py); /* the straight finger's distal half */
    assert_false(is_background(px_at(ia, W, px, py)));
    assert_true(is_background(px_at(ib, W, px, py)));
    double wrist[3] = {0.004, -0.012, 0.0}; /* inside the palm near the wrist, dorsal: no finger there */
    render_project(&o, &sa, wrist, &px, &py);
    assert_memory_equal(px_at(ia, W, px, py), px_at(ib, W, px, py), 4);
    free(ia);
    free(ib);
    free(a);
    free(b);
    renderer_destroy(r);
}

/* LeakSanitizer (make asan): Mesa's OSMesa keeps ~0.5 kB per context it has made current (its
 * framebuffer records) after OSMesaDestroyContext. Measured bounded: the same for 1 frame and for
 * 50 frames of one renderer, so it is not ours and does not grow. Only frames inside libOSMesa are
 * suppressed; a leak of ours still fails. Unused in a build without the sanitizer. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\n"; }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_drawlist_model_posture),
        cmocka_unit_test(test_model_object_projected),
        cmocka_unit_test(test_model_postures_differ),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
