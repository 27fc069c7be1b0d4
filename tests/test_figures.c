/* test_figures.c: the pictures as figures. Contact arrows are in proportion to their force with no cap:
 * a 7.8 N and an 18.4 N pinch (the fused and the optimized lateral pinch) differ in length by their ratio,
 * in the draw list (0.4 cm per N, by hand) and on the screen (the green pixels' extent); the legend's arrow
 * stands for a round force that fits; "thumb" and "index" are written beside the digits' tips, and only
 * there. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drawlist.h"
#include "overlay.h"
#include "render.h"
#include "snapshot.h"

#define W 640
#define H 480

static void set3(double v[3], double x, double y, double z) { v[0] = x, v[1] = y, v[2] = z; }

static struct render_opts side(void)
{
    struct render_opts o;
    memset(&o, 0, sizeof o);
    o.width = W, o.height = H, o.view = "side";
    return o;
}

/* One arrow at the view's target pointing along palm X (across the side view's screen). */
static void one_arrow(struct snapshot *s, double force_N)
{
    memset(s, 0, sizeof *s);
    s->narrows = 1;
    set3(s->arrows[0].point, 0.10, 0.05, 0.0);
    set3(s->arrows[0].force_N, force_N, 0, 0);
}

static uint8_t *draw(const struct snapshot *s, const struct render_opts *o)
{
    char err[256] = "";
    struct renderer *r = renderer_create(o->width, o->height, err, sizeof err);
    if (!r) fail_msg("renderer_create: %s", err);
    uint8_t *img = malloc((size_t)o->width * (size_t)o->height * 4);
    assert_non_null(img);
    if (renderer_draw(r, s, o, img, err, sizeof err)) fail_msg("renderer_draw: %s", err);
    renderer_destroy(r);
    return img;
}

/* The horizontal extent (px) of the arrow's green in the rows above the legend strip. */
static int green_extent(const uint8_t *img)
{
    int x0 = W, x1 = -1;
    for (int y = 0; y < H * 3 / 4; y++)
        for (int x = 0; x < W; x++) {
            const uint8_t *p = img + 4 * ((size_t)y * W + (size_t)x);
            if (p[1] > 90 && p[1] > p[0] + 40 && p[1] > p[2] + 40) {
                if (x < x0) x0 = x;
                if (x > x1) x1 = x;
            }
        }
    return x1 >= x0 ? x1 - x0 + 1 : 0;
}

static void test_arrows_in_proportion(void **state)
{
    (void)state;
    static struct snapshot s;
    static struct drawlist dl;
    char err[256] = "";
    struct render_opts o = side();
    const double f_N[2] = {7.8, 18.4};
    double len_m[2], px[2];
    for (int i = 0; i < 2; i++) {
        one_arrow(&s, f_N[i]);
        assert_int_equal(drawlist_build(&s, &o, &dl, err, sizeof err), 0);
        int n = 0;
        for (int k = 0; k < dl.nprims; k++)
            if (dl.prims[k].kind == DL_ARROW) {
                const struct dl_prim *p = &dl.prims[k];
                len_m[i] = sqrt(pow(p->p1[0] - p->p0[0], 2) + pow(p->p1[1] - p->p0[1], 2) +
                                pow(p->p1[2] - p->p0[2], 2));
                n++;
            }
        assert_int_equal(n, 1);
        assert_float_equal(len_m[i], 0.004 * f_N[i], 1e-12); /* 0.4 cm per N: 3.12 cm and 7.36 cm */
        uint8_t *img = draw(&s, &o);
        px[i] = green_extent(img);
        free(img);
    }
    assert_float_equal(len_m[1] / len_m[0], 18.4 / 7.8, 1e-12);
    /* on the screen: the extent is the arrow's projected length (and the shaft's round tail end, the
     * same in both), so the difference of the extents is the difference of the lengths, 4.24 cm */
    double tail[3] = {0.10, 0.05, 0.0}, tip[3] = {0.10 + 0.0424, 0.05, 0.0}, ax, ay, bx, by;
    assert_int_equal(render_project(&o, &s, tail, &ax, &ay), 0);
    assert_int_equal(render_project(&o, &s, tip, &bx, &by), 0);
    double want_px = fabs(bx - ax);
    if (fabs((px[1] - px[0]) - want_px) > 3)
        fail_msg("arrows of 7.8 and 18.4 N: %g and %g px wide, their difference %g px, expected %g", px[0], px[1],
                 px[1] - px[0], want_px);
    assert_true(px[1] / px[0] > 0.85 * 18.4 / 7.8); /* nowhere near equal, as a cap made them */
    /* a cap only when asked for: 5 cm caps the 18.4 N arrow, not the 7.8 N one */
    o.arrow_max_m = 0.05;
    assert_float_equal(dl_arrow_length_m(&o, 18.4), 0.05, 1e-12);
    assert_float_equal(dl_arrow_length_m(&o, 7.8), 0.0312, 1e-12);
}

/* The legend's arrow: the largest of 50, 20, 10, 5, 2, 1 N whose arrow fits the room. */
static void test_arrow_key(void **state)
{
    (void)state;
    assert_int_equal(overlay_arrow_key_N(3.5, 40), 10); /* 10 N: 35 px; 20 N: 70 px */
    assert_int_equal(overlay_arrow_key_N(3.5, 35), 10);
    assert_int_equal(overlay_arrow_key_N(3.5, 34.9), 5);
    assert_int_equal(overlay_arrow_key_N(0.5, 40), 50);
    assert_int_equal(overlay_arrow_key_N(100, 40), 1); /* even 1 N is longer: 1 N */
}

/* A thumb and an index capsule side by side: the picture with their parts named differs from the one
 * with the same capsules of no part (SNAP_PART_OTHER) only near the two tips (the labels), and there by
 * dark text pixels near each. */
static void digits(struct snapshot *s, int named)
{
    memset(s, 0, sizeof *s);
    s->ncapsules = 2;
    set3(s->capsules[0].p0, 0.06, 0.03, 0.0); /* thumb: tip at x = 0.10 m, low on the screen */
    set3(s->capsules[0].p1, 0.10, 0.03, 0.0);
    set3(s->capsules[1].p0, 0.10, 0.07, 0.0); /* index: tip at x = 0.14 m */
    set3(s->capsules[1].p1, 0.14, 0.07, 0.0);
    for (int i = 0; i < 2; i++) {
        s->capsules[i].radius_m = 0.008;
        s->capsules[i].rgb[0] = 0.9f, s->capsules[i].rgb[1] = 0.7f, s->capsules[i].rgb[2] = 0.6f;
        s->capsules[i].part = named ? (i ? SNAP_PART_INDEX : SNAP_PART_THUMB) : SNAP_PART_OTHER;
    }
}

static void test_digit_labels(void **state)
{
    (void)state;
    static struct snapshot a, b;
    struct render_opts o = side();
    digits(&a, 1);
    digits(&b, 0);
    uint8_t *ia = draw(&a, &o), *ib = draw(&b, &o);
    double tx[2], ty[2];
    for (int d = 0; d < 2; d++) assert_int_equal(render_project(&o, &a, a.capsules[d].p1, &tx[d], &ty[d]), 0);
    double ppc = 0; /* px per cm at the tips */
    {
        double q[3] = {0.11, 0.03, 0.0}, qx, qy;
        assert_int_equal(render_project(&o, &a, q, &qx, &qy), 0);
        ppc = fabs(qx - tx[0]);
    }
    int near[2] = {0, 0}, far = 0, dark[2] = {0, 0};
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const uint8_t *p = ia + 4 * ((size_t)y * W + (size_t)x), *q = ib + 4 * ((size_t)y * W + (size_t)x);
            if (!memcmp(p, q, 3)) continue;
            int which = -1;
            for (int d = 0; d < 2; d++) /* within 4 cm of a tip: a label's reach (radius, gap, a word) */
                if (hypot(x + 0.5 - tx[d], y + 0.5 - ty[d]) < 4 * ppc)
                    which = which < 0
                                ? d
                                : (hypot(x + 0.5 - tx[d], y + 0.5 - ty[d]) < hypot(x + 0.5 - tx[!d], y + 0.5 - ty[!d])
                                       ? d
                                       : !d);
            if (which < 0) {
                far++;
                continue;
            }
            near[which]++;
            if (p[0] < 90 && p[1] < 90 && p[2] < 90) dark[which]++;
        }
    free(ia);
    free(ib);
    if (far) fail_msg("%d pixels differ away from the tips", far);
    for (int d = 0; d < 2; d++)
        if (dark[d] < 15)
            fail_msg("%s: %d pixels changed near its tip, %d of them text-dark", d ? "index" : "thumb", near[d],
                     dark[d]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_arrows_in_proportion),
        cmocka_unit_test(test_arrow_key),
        cmocka_unit_test(test_digit_labels),
    };
    return cmocka_run_group_tests_name("figures", tests, NULL, NULL);
}
