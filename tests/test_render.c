/* test_render.c: the renderer (render/). Where things land is checked against hand calculations of the
 * camera presets (drawlist.c: target (0.10, 0.02, 0) m, distance 0.6 m, 0.26 m seen vertically, so
 * tan(fovy/2) = 0.13/0.6 and 1 cm at the target is 0.01/0.13 * h/2 px); images are checked by where
 * they differ from the exact background colour, PNG files by reading them back with libpng. */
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

/* A frame written to disk is a PNG of the requested size whose pixels are the drawn frame's. */
static void test_png_file_valid(void **state)
{
    (void)state;
    char path[256], tmp[300], err[256] = "";
    snprintf(path, sizeof path, "/tmp/handsim_test_render_%ld.png", (long)getpid());
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    struct snapshot *s = full_scene(0.3);
    struct render_opts o = opts_for("side", 200, 150);
    struct renderer *r = renderer_create(o.width, o.height, err, sizeof err);
    assert_non_null(r);
    assert_int_equal(renderer_write_png(r, s, &o, path, err, sizeof err), 0);
    assert_int_not_equal(access(tmp, F_OK), 0); /* renamed away */

    unsigned char head[26];
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    assert_int_equal(fread(head, 1, sizeof head, f), sizeof head);
    fclose(f);
    assert_int_equal(png_sig_cmp(head, 0, 8), 0);
    assert_memory_equal(head + 12, "IHDR", 4);
    assert_int_equal(be32(head + 16), 200);
    assert_int_equal(be32(head + 20), 150);
    assert_int_equal(head[24], 8); /* bit depth */
    assert_int_equal(head[25], PNG_COLOR_TYPE_RGB);

    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    assert_true(png_image_begin_read_from_file(&img, path));
    assert_int_equal(img.width, 200);
    assert_int_equal(img.height, 150);
    img.format = PNG_FORMAT_RGBA;
    uint8_t *back = malloc(PNG_IMAGE_SIZE(img));
    assert_true(png_image_finish_read(&img, NULL, back, 0, NULL));
    uint8_t *frame = draw(r, s, &o);
    assert_memory_equal(back, frame, (size_t)200 * 150 * 4);
    free(back);
    free(frame);
    remove(path);
    renderer_destroy(r);
    free(s);
}

/* Failures are reported, and leave no file behind. */
static void test_png_errors(void **state)
{
    (void)state;
    char err[256] = "";
    struct snapshot *s = full_scene(0.0);
    struct render_opts o = opts_for("side", 64, 48);
    struct renderer *r = renderer_create(64, 48, err, sizeof err);
    assert_non_null(r);
    assert_int_not_equal(renderer_write_png(r, s, &o, "/nonexistent_dir_hs/x.png", err, sizeof err), 0);
    assert_non_null(strstr(err, "cannot create"));
    o.png_level = 12;
    err[0] = '\0';
    assert_int_not_equal(renderer_write_png(r, s, &o, "/tmp/hs_never.png", err, sizeof err), 0);
    assert_true(strlen(err) > 0);
    assert_int_not_equal(access("/tmp/hs_never.png", F_OK), 0);
    assert_int_not_equal(access("/tmp/hs_never.png.tmp", F_OK), 0);
    renderer_destroy(r);
    renderer_destroy(NULL);
    free(s);
}

/* The camera presets against hand calculations: 1 cm at the target is 0.01/0.13 * H/2 px. */
static void test_project_hand_calc(void **state)
{
    (void)state;
    const double cm_px = 0.01 / 0.13 * 240; /* for H = 480 */
    struct render_opts o = opts_for("side", 640, 480);
    double px = 0, py = 0, p[3];
    set3(p, 0.10, 0.02, 0.0);
    assert_int_equal(render_project(&o, NULL, p, &px, &py), 0);
    assert_float_equal(px, 320.0, 1e-9);
    assert_float_equal(py, 240.0, 1e-9);
    set3(p, 0.09, 0.02, 0.0); /* side: -X is to the right (fingertips left) */
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 + cm_px, 1e-9);
    assert_float_equal(py, 240.0, 1e-9);
    set3(p, 0.10, 0.01, 0.0); /* side: -Y (dorsal) is up */
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(py, 240.0 - cm_px, 1e-9);
    set3(p, 0.09, 0.02, 0.1); /* 0.1 m nearer the eye: scale 0.6/0.5 */
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 + cm_px * 0.6 / 0.5, 1e-9);
    set3(p, 0.10, 0.02, 1.0); /* behind the eye (z = 0.6) */
    assert_int_not_equal(render_project(&o, NULL, p, &px, &py), 0);

    o.view = "palmar"; /* +Z up, +X to the left */
    set3(p, 0.10, 0.02, 0.01);
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0, 1e-9);
    assert_float_equal(py, 240.0 - cm_px, 1e-9);
    set3(p, 0.11, 0.02, 0.0);
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 - cm_px, 1e-9);
    o.view = "front"; /* +Y (palmar) to the right, +Z up */
    set3(p, 0.10, 0.03, 0.0);
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 + cm_px, 1e-9);
    o.view_height_m = 0.13; /* zoom x2 */
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 + 2 * cm_px, 1e-9);
    o.view = "top";
    assert_int_not_equal(render_project(&o, NULL, p, &px, &py), 0);
}

/* The cylinder's pixels are where render_project puts it, and the background elsewhere. */
static void test_object_lands_where_projected(void **state)
{
    (void)state;
    char err[256] = "";
    struct snapshot *s = cylinder_only();
    struct render_opts o = opts_for("palmar", W, H);
    struct renderer *r = renderer_create(W, H, err, sizeof err);
    assert_non_null(r);
    o.pick = 1; /* the bodies without the overlay (its strip would cover the image's bottom rows) */
    uint8_t *img = draw(r, s, &o);
    o.pick = 0;
    uint8_t *lit = draw(r, s, &o);
    const double c[3] = {0.13, 0.05, -0.015}, rad = 0.03;
    /* inside: the axis, and 0.8 r either side of it on the near surface */
    const double in[][3] = {{c[0], c[1], c[2]},
                            {c[0] + 0.8 * rad, c[1], c[2]},
                            {c[0] - 0.8 * rad, c[1], c[2]},
                            {c[0], c[1], 0.015},
                            {c[0], c[1], -0.045}};
    /* outside: 1.25 r beside the axis, 1 cm beyond either end */
    const double out[][3] = {{c[0] + 1.25 * rad, c[1], c[2]},
                             {c[0] - 1.25 * rad, c[1], c[2]},
                             {c[0], c[1], 0.03},
                             {c[0], c[1], -0.06},
                             {0.02, 0.0, 0.0}};
    double px, py;
    for (size_t i = 0; i < sizeof in / sizeof in[0]; i++) {
        assert_int_equal(render_project(&o, s, in[i], &px, &py), 0);
        assert_true(px >= 0 && px < W && py >= 0 && py < H);
        assert_false(is_background(px_at(img, W, px, py)));
    }
    for (size_t i = 0; i < sizeof out / sizeof out[0]; i++) {
        assert_int_equal(render_project(&o, s, out[i], &px, &py), 0);
        assert_true(px >= 0 && px < W && py >= 0 && py < H);
        assert_true(is_background(px_at(img, W, px, py)));
    }
    /* The silhouette, exactly. The eye is at E = (0.10, 0.62, 0); in the X-Y plane the sight lines
     * touch the circle at T = C + r (cos(phi) u +- sin(phi) u_perp), u = (E - C)/|E - C|,
     * phi = acos(r/|E - C|). Along the row through the axis the first and last object pixels must be
     * those T project into (+-1 px for the anti-aliased edge). Along the column through the axis the
     * top and bottom rims' nearest points (C + r u at z = 0.02 and z = -0.05) bound the object. */
    double ex = 0.10 - c[0], ey = 0.62 - c[1], dist = sqrt(ex * ex + ey * ey);
    double ux = ex / dist, uy = ey / dist, phi = acos(rad / dist);
    double edge_px[2];
    for (int k = 0; k < 2; k++) {
        double sg = k ? -1.0 : 1.0;
        double t[3] = {c[0] + rad * (cos(phi) * ux - sg * sin(phi) * uy),
                       c[1] + rad * (cos(phi) * uy + sg * sin(phi) * ux), c[2]};
        assert_int_equal(render_project(&o, s, t, &edge_px[k], &py), 0);
    }
    double axis_px, axis_py;
    render_project(&o, s, c, &axis_px, &axis_py);
    int row = (int)axis_py, first = -1, last = -1;
    for (int x = 0; x < W; x++)
        if (!is_background(img + 4 * (row * W + x))) {
            if (first < 0) first = x;
            last = x;
        }
    assert_true(fabs(first - floor(fmin(edge_px[0], edge_px[1]))) <= 1.0);
    assert_true(fabs(last - floor(fmax(edge_px[0], edge_px[1]))) <= 1.0);
    const double rim_top[3] = {c[0] + rad * ux, c[1] + rad * uy, 0.02};
    const double rim_bottom[3] = {c[0] + rad * ux, c[1] + rad * uy, -0.05};
    double top_py, bottom_py;
    render_project(&o, s, rim_top, &px, &top_py);
    render_project(&o, s, rim_bottom, &px, &bottom_py);
    first = last = -1;
    for (int y = 0; y < H; y++)
        if (!is_background(img + 4 * (y * W + (int)axis_px))) {
            if (first < 0) first = y;
            last = y;
        }
    assert_true(fabs(first - floor(top_py)) <= 1.0);
    assert_true(fabs(last - floor(bottom_py)) <= 1.0);
    /* and the object is bluish-grey (OBJECT_RGB 0.55, 0.62, 0.75: blue channel highest) */
    render_project(&o, s, c, &px, &py);
    assert_int_equal(render_part_at(img, W, H, (int)px, (int)py), SNAP_PART_OBJECT);
    const uint8_t *p = px_at(lit, W, px, py);
    assert_true(p[2] > p[0] && p[2] > 60);
    free(lit);
    free(img);
    renderer_destroy(r);
    free(s);
}

struct box {
    double x0, y0, x1, y1;
};

/* Screen box of a capsule (the projected ends +- radius_px + margin). */
static struct box capsule_box(const struct render_opts *o, const struct snap_capsule *c, double rad_px)
{
    double ax, ay, bx, by;
    render_project(o, NULL, c->p0, &ax, &ay);
    render_project(o, NULL, c->p1, &bx, &by);
    struct box b = {fmin(ax, bx) - rad_px, fmin(ay, by) - rad_px, fmax(ax, bx) + rad_px, fmax(ay, by) + rad_px};
    return b;
}

static int in_box(const struct box *b, int x, int y)
{
    return x + 1 >= b->x0 && x <= b->x1 && y + 1 >= b->y0 && y <= b->y1;
}

/* Two postures: the images differ where the capsule moved and agree everywhere far from it. */
static void test_posture_difference(void **state)
{
    (void)state;
    char err[256] = "";
    struct snapshot *a = calloc(1, sizeof *a), *b;
    set3(a->palm_centre, 0.0455, 0.0, -0.005);
    set3(a->palm_half_extent, 0.0455, 0.015, 0.035);
    a->ncapsules = 1;
    set3(a->capsules[0].p0, 0.12, 0.0, 0.02);
    set3(a->capsules[0].p1, 0.165, 0.0, 0.02);
    a->capsules[0].radius_m = 0.009;
    a->capsules[0].rgb[0] = 0.9f;
    b = malloc(sizeof *b);
    memcpy(b, a, sizeof *a);
    set3(b->capsules[0].p1, 0.15, 0.04, 0.02); /* flexed towards +Y */
    struct render_opts o = opts_for("side", W, H);
    struct renderer *r = renderer_create(W, H, err, sizeof err);
    uint8_t *ia = draw(r, a, &o), *ib = draw(r, b, &o);
    /* radius in px at the capsule's depth (0.58 m): 0.009/0.58/(0.13/0.6) * H/2, plus 3 px margin */
    double rad_px = 0.009 / 0.58 / (0.13 / 0.6) * (H / 2.0) + 3.0;
    struct box ba = capsule_box(&o, &a->capsules[0], rad_px), bb = capsule_box(&o, &b->capsules[0], rad_px);
    int differ_in = 0, differ_out = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int d = memcmp(ia + 4 * (y * W + x), ib + 4 * (y * W + x), 4) != 0;
            if (in_box(&ba, x, y) || in_box(&bb, x, y)) differ_in += d;
            else differ_out += d;
        }
    assert_int_equal(differ_out, 0);
    assert_true(differ_in > 100);
    /* the old tip is capsule in a and background in b; the new tip the other way round */
    double px, py;
    render_project(&o, NULL, a->capsules[0].p1, &px, &py);
    assert_false(is_background(px_at(ia, W, px, py)));
    assert_true(is_background(px_at(ib, W, px, py)));
    render_project(&o, NULL, b->capsules[0].p1, &px, &py);
    assert_true(is_background(px_at(ia, W, px, py)));
    assert_false(is_background(px_at(ib, W, px, py)));
    free(ia);
    free(ib);
    free(a);
    free(b);
    renderer_destroy(r);
}

/* The draw list of a known snapshot, item by item. */
static void test_drawlist_known(void **state)
{
    (void)state;
    char err[256] = "";
    struct snapshot *s = cylinder_only();
    set3(s->palm_centre, 0.0455, 0.0, -0.005);
    set3(s->palm_half_extent, 0.0455, 0.015, 0.035);
    s->ncapsules = 2;
    set3(s->capsules[0].p0, 0.091, 0.0, 0.02);
    set3(s->capsules[0].p1, 0.136, 0.0, 0.02);
    set3(s->capsules[1].p0, 0.136, 0.0, 0.02);
    set3(s->capsules[1].p1, 0.16, 0.01, 0.02);
    s->capsules[0].radius_m = s->capsules[1].radius_m = 0.009;
    s->nspheres = 1;
    s->spheres[0].radius_m = 0.004;
    s->table = 1;
    s->table_z_m = -0.05;
    s->narrows = 3;
    set3(s->arrows[0].point, 0.14, 0.01, 0.02);
    set3(s->arrows[0].force_N, 0, 3.0, 0); /* 3 N: 1.2 cm at 0.4 cm per N */
    set3(s->arrows[1].point, 0.15, 0.01, 0.02);
    set3(s->arrows[1].force_N, -30.0, 0, 0);    /* 30 N: 12 cm, no cap */
    set3(s->arrows[2].point, 0.15, 0.01, 0.02); /* 0 N: no arrow */
    s->nlines = 3;
    for (int i = 0; i < 3; i++) {
        s->lines[i].npoints = 2;
        s->lines[i].activation = 0.5 * i;
    }
    struct render_opts o = opts_for("side", W, H);
    static struct drawlist dl;
    assert_int_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    assert_int_equal(dl.nprims, 1 + 4 + 1 + 1 + 2 + 1 + 2 + 3); /* the palm: a box and 4 edges */
    int n[DL_KIND_COUNT] = {0}, ncap = 0, narrow = 0, nline = 0, npalm = 0;
    for (int i = 0; i < dl.nprims; i++) {
        const struct dl_prim *p = &dl.prims[i];
        n[p->kind]++;
        if (p->kind == DL_CAPSULE && p->part == SNAP_PART_PALM) {
            /* an edge of the shrunk box, radius the half thickness: the slab stays within the palm box */
            assert_float_equal(p->radius_m, 0.015, 0);
            assert_float_equal(fabs(p->p0[0] - 0.0455), 0.0455 - 0.015, 1e-12);
            assert_float_equal(fabs(p->p0[2] + 0.005), 0.035 - 0.015, 1e-12);
            npalm++;
        } else if (p->kind == DL_CAPSULE) {
            assert_memory_equal(p->p0, s->capsules[ncap].p0, sizeof p->p0);
            assert_memory_equal(p->p1, s->capsules[ncap].p1, sizeof p->p1);
            assert_float_equal(p->radius_m, 0.009, 0);
            ncap++;
        } else if (p->kind == DL_ARROW) {
            const double want[2][3] = {{0.14, 0.022, 0.02}, {0.03, 0.01, 0.02}};
            assert_int_equal(p->layer, DL_LAYER_ARROW);
            for (int k = 0; k < 3; k++) assert_float_equal(p->p1[k], want[narrow][k], 1e-12);
            narrow++;
        } else if (p->kind == DL_POLYLINE) {
            assert_int_equal(p->layer, DL_LAYER_LINE);
            assert_float_equal(p->rgb[0], 0.5 * nline, 1e-6); /* blue 0 -> red 1 */
            assert_float_equal(p->rgb[1], 0.0, 0);
            assert_float_equal(p->rgb[2], 1.0 - 0.5 * nline, 1e-6);
            nline++;
        } else if (p->kind == DL_PLANE) {
            assert_float_equal(p->p0[0], 0.13, 1e-12); /* the table lies under the object */
            assert_float_equal(p->p0[1], 0.05, 1e-12);
            assert_float_equal(p->p0[2], -0.05, 0);
            assert_float_equal(p->normal[2], 1.0, 0);
        } else if (p->kind == DL_BOX) {
            /* the palm box less its half thickness (1.5 cm) in X and Z: the edge capsules round it */
            assert_float_equal(p->half_extent_m[0], 0.0455 - 0.015, 1e-12);
            assert_float_equal(p->half_extent_m[1], 0.015, 0);
            assert_float_equal(p->half_extent_m[2], 0.035 - 0.015, 1e-12);
        }
    }
    assert_int_equal(n[DL_BOX], 1);
    assert_int_equal(npalm, 4);
    assert_int_equal(n[DL_CYLINDER], 1);
    assert_int_equal(n[DL_PLANE], 1);
    assert_int_equal(n[DL_SPHERE], 1);
    assert_int_equal(ncap, 2);
    assert_int_equal(narrow, 2);
    assert_int_equal(nline, 3);
    /* side camera: 0.6 m along +Z from the target, dorsum (-Y) up */
    assert_float_equal(dl.camera.eye[2], 0.6, 1e-12);
    assert_float_equal(dl.camera.up[1], -1.0, 0);
    assert_float_equal(dl.camera.fovy_deg, 2 * atan(0.13 / 0.6) * 180 / 3.14159265358979323846, 1e-9);
    /* arrow scale options: 2 cm/N capped at 10 cm when a cap is asked for; by default 0.4 cm per N, none */
    o.arrow_m_per_N = 0.02;
    o.arrow_max_m = 0.10;
    assert_float_equal(dl_arrow_length_m(&o, 3.0), 0.06, 1e-12);
    assert_float_equal(dl_arrow_length_m(&o, 100.0), 0.10, 1e-12);
    assert_float_equal(dl_arrow_length_m(NULL, 2.5), 0.01, 1e-12);
    assert_float_equal(dl_arrow_length_m(NULL, 100.0), 0.4, 1e-12);
    float rgb[3];
    dl_activation_rgb(1.7, rgb); /* clamped */
    assert_float_equal(rgb[0], 1.0, 0);
    assert_float_equal(rgb[2], 0.0, 0);
    free(s);
}

/* Bad input is refused at the boundary with a message, never drawn. */
static void test_drawlist_rejects(void **state)
{
    (void)state;
    char err[256];
    static struct drawlist dl;
    struct snapshot *s = full_scene(0.2);
    struct render_opts o = opts_for("side", W, H);
    s->capsules[1].p1[1] = NAN;
    err[0] = '\0';
    assert_int_not_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    assert_non_null(strstr(err, "capsule"));
    assert_int_equal(dl.nprims, 0);
    s->capsules[1].p1[1] = 0.0;
    s->ncapsules = SNAP_MAX_CAPSULES + 1;
    assert_int_not_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    s->ncapsules = 1;
    s->lines[0].npoints = 1;
    assert_int_not_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    s->lines[0].npoints = 2;
    s->object = SNAP_OBJECT_PLANE; /* normal left at zero */
    assert_int_not_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    s->plane_normal[2] = 2.0; /* normalised by the draw list */
    assert_int_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    o.view = "top";
    assert_int_not_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    assert_non_null(strstr(err, "top"));

    struct renderer *r = renderer_create(W, H, err, sizeof err);
    uint8_t *img = malloc((size_t)W * H * 4);
    o.view = NULL;
    assert_int_not_equal(renderer_draw(r, NULL, &o, img, err, sizeof err), 0);
    o.width = 0;
    assert_int_not_equal(renderer_draw(r, s, &o, img, err, sizeof err), 0);
    assert_null(renderer_create(0, 10, err, sizeof err));
    free(img);
    renderer_destroy(r);
    free(s);
}

/* Same snapshot, same bytes: twice in one renderer (with another frame between) and in a second one. */
static void test_determinism(void **state)
{
    (void)state;
    char err[256] = "";
    struct snapshot *s = full_scene(0.4), *other = full_scene(1.0);
    struct render_opts o = opts_for("side", W, H);
    struct renderer *r1 = renderer_create(W, H, err, sizeof err), *r2 = renderer_create(100, 80, err, sizeof err);
    assert_non_null(r1);
    assert_non_null(r2);
    uint8_t *a = draw(r1, s, &o), *x = draw(r1, other, &o), *b = draw(r1, s, &o), *c = draw(r2, s, &o);
    assert_memory_equal(a, b, (size_t)W * H * 4);
    assert_memory_equal(a, c, (size_t)W * H * 4);
    assert_memory_not_equal(a, x, (size_t)W * H * 4);
    free(a);
    free(b);
    free(c);
    free(x);
    free(other);
    free(s);
    renderer_destroy(r1);
    renderer_destroy(r2);
}

/* Text: widths add up (a run's width is the sum of its glyphs' advances), and breaking happens at
 * word boundaries only, never between a number and its unit, and never past the width. */
static void test_text_breaks(void **state)
{
    (void)state;
    char err[256] = "";
    struct text_face *f = text_open(err, sizeof err);
    assert_non_null(f);
    int px = 16;
    int whi = text_width_px(f, "HI", 2, px), wsp = text_width_px(f, " ", 1, px);
    assert_true(whi > 0 && wsp > 0);
    assert_int_equal(text_width_px(f, "HI HI", 5, px), 2 * whi + wsp);
    assert_true(text_width_px(f, "HI", 2, 32) > whi); /* sized: twice the size, wider */
    const char *cap = "lateral_pinch  case optimized  t = 1.467 s  thumb pad on the index 15.16 N  MCP 40.1\xC2\xB0";
    /* the pieces that must stay whole, wherever the lines break */
    const char *whole[] = {"t = 1.467 s", "15.16 N", "MCP 40.1\xC2\xB0", "lateral_pinch"};
    int multi = 0;
    for (int maxw = 120; maxw <= 900; maxw += 7) {
        struct text_line ln[TEXT_MAX_LINES];
        int n = text_layout(f, cap, px, maxw, ln, TEXT_MAX_LINES);
        if (n < 0) continue; /* a piece wider than maxw: text_fit takes a smaller size */
        multi |= n > 1;
        /* nothing dropped: the lines' characters, spaces aside, are the text's */
        char all[256] = "", want[256] = "";
        size_t na = 0, nw = 0;
        for (int i = 0; i < n; i++) {
            assert_true(ln[i].width_px <= maxw);
            assert_int_equal(ln[i].width_px, text_width_px(f, cap + ln[i].start, ln[i].len, px));
            assert_true(ln[i].len > 0 && cap[ln[i].start] != ' ' && cap[ln[i].start + ln[i].len - 1] != ' ');
            for (size_t c = ln[i].start; c < ln[i].start + ln[i].len; c++)
                if (cap[c] != ' ') all[na++] = cap[c];
        }
        for (const char *c = cap; *c; c++)
            if (*c != ' ') want[nw++] = *c;
        assert_string_equal(all, want);
        for (size_t k = 0; k < sizeof whole / sizeof whole[0]; k++) {
            const char *at = strstr(cap, whole[k]);
            size_t a = (size_t)(at - cap), b = a + strlen(whole[k]);
            int inside = 0;
            for (int i = 0; i < n; i++) inside |= ln[i].start <= a && b <= ln[i].start + ln[i].len;
            if (!inside) fail_msg("width %d px: \"%s\" split across lines", maxw, whole[k]);
        }
    }
    assert_true(multi); /* the narrow widths did wrap */
    /* a forced break, and a piece too wide for the width */
    struct text_line ln[TEXT_MAX_LINES];
    assert_int_equal(text_layout(f, "a\nb", px, 500, ln, TEXT_MAX_LINES), 2);
    assert_int_equal(text_layout(f, "15.16 N", px, text_width_px(f, "15.16", 5, px), ln, TEXT_MAX_LINES), -1);
    int nl = 0, fit = text_fit(f, "15.16 N", px, 6, text_width_px(f, "15.16 N", 7, px) - 1, ln, 1, &nl);
    assert_true(fit > 0 && fit < px && nl == 1);
    text_close(f);
}

/* A caption never exceeds the image width at the sizes offered (--size 160x120 .. 4096x3072), and the
 * text changes only the caption's band: everything else is as without a caption. */
static void test_caption_fits(void **state)
{
    (void)state;
    char err[256] = "";
    struct text_face *f = text_open(err, sizeof err);
    assert_non_null(f);
    static const int SIZES[][2] = {{160, 120},   {320, 240},   {640, 480},   {800, 600}, {1280, 720},
                                   {1600, 1200}, {1920, 1080}, {4096, 3072}, {480, 640}};
    const char *cap = "palmar_dynamic  case d4_m0.9_lim100  t = 1.467 s  grip 15.16 N  cylinder moved 12.3 mm";
    for (size_t i = 0; i < sizeof SIZES / sizeof SIZES[0]; i++) {
        int w = SIZES[i][0], h = SIZES[i][1];
        struct text_line ln[3];
        int n = 0, px = overlay_caption_layout(f, cap, w, h, ln, &n);
        struct overlay_sizes z;
        overlay_sizes(w, h, 2, &z);
        assert_true(px > 0 && n >= 1 && n <= 3);
        for (int k = 0; k < n; k++)
            if (z.pad_px + ln[k].width_px > w - z.pad_px)
                fail_msg("%dx%d: caption line %d is %d px wide", w, h, k, ln[k].width_px);
        /* sized relative to the image (3.4 % of the height, at most 2.8 % of the width, at least 9 px),
         * and wrapping rather than shrinking wherever the caption fits in 3 lines */
        int want_px = (int)lround(fmax(9, fmin(0.034 * h, 0.028 * w)));
        assert_int_equal(z.caption_px, want_px);
        if (w >= 320) assert_int_equal(px, want_px);
    }
    text_close(f);
    struct snapshot *s = cylinder_only();
    struct render_opts o = opts_for("palmar", W, H);
    struct renderer *r = renderer_create(W, H, err, sizeof err);
    assert_non_null(r);
    uint8_t *plain = draw(r, s, &o);
    snprintf(s->caption, sizeof s->caption, "HI there  t = 0.250 s");
    uint8_t *text = draw(r, s, &o);
    struct overlay_sizes z;
    overlay_sizes(W, H, 2, &z);
    int changed = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int diff = memcmp(plain + 4 * (y * W + x), text + 4 * (y * W + x), 4) != 0;
            changed += diff;
            if (diff && (y >= z.top_px || x < z.pad_px / 2 || x >= W - z.pad_px))
                fail_msg("caption ink at (%d, %d), outside its band", x, y);
        }
    assert_true(changed > 50);
    free(plain);
    free(text);
    /* a caption filling all 256 bytes without a terminator is drawn, not overrun */
    memset(s->caption, 'x', sizeof s->caption);
    uint8_t *full = draw(r, s, &o);
    free(full);
    renderer_destroy(r);
    free(s);
}

/* The scale bar's length is the longest of 1, 2, 5, 10 cm that fits, and what the strip draws for it
 * matches the camera: at the side preset's fixed framing 1 cm is 0.01 / 0.13 * h / 2 px. */
static void test_scale_bar(void **state)
{
    (void)state;
    assert_int_equal(overlay_scale_cm(10.0, 100.0), 10);
    assert_int_equal(overlay_scale_cm(10.0, 99.0), 5);
    assert_int_equal(overlay_scale_cm(30.0, 100.0), 2);
    assert_int_equal(overlay_scale_cm(60.0, 100.0), 1);
    assert_int_equal(overlay_scale_cm(300.0, 100.0), 1);
    struct dl_camera cam;
    struct render_opts o = opts_for("side", 640, 480);
    assert_int_equal(dl_camera_for(&o, &cam, NULL, 0), 0);
    double a[3], b[3], ax, ay, bx, by, right[3], up[3], fwd[3];
    dl_camera_basis(&cam, right, up, fwd);
    for (int k = 0; k < 3; k++) a[k] = cam.target[k], b[k] = cam.target[k] + 0.01 * right[k];
    assert_int_equal(dl_project(&cam, 640, 480, a, &ax, &ay), 0);
    assert_int_equal(dl_project(&cam, 640, 480, b, &bx, &by), 0);
    assert_float_equal(bx - ax, 0.01 / 0.13 * 240, 1e-4);
}

/* One renderer serves frames of different sizes. */
static void test_size_change(void **state)
{
    (void)state;
    char err[256] = "";
    struct snapshot *s = cylinder_only();
    struct renderer *r = renderer_create(64, 64, err, sizeof err);
    struct render_opts o = opts_for("front", 200, 100);
    uint8_t *img = draw(r, s, &o);
    double px, py, c[3] = {0.13, 0.05, 0.0}, above[3] = {0.13, 0.05, 0.035};
    render_project(&o, s, above, &px, &py);
    assert_true(is_background(px_at(img, 200, px, py)));
    render_project(&o, s, c, &px, &py);
    assert_false(is_background(px_at(img, 200, px, py)));
    assert_true(is_background(px_at(img, 200, 2, 2))); /* no caption: the top left is background */
    free(img);
    renderer_destroy(r);
    free(s);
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
        cmocka_unit_test(test_png_file_valid),     cmocka_unit_test(test_png_errors),
        cmocka_unit_test(test_project_hand_calc),  cmocka_unit_test(test_object_lands_where_projected),
        cmocka_unit_test(test_posture_difference), cmocka_unit_test(test_drawlist_known),
        cmocka_unit_test(test_drawlist_rejects),   cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_text_breaks),        cmocka_unit_test(test_caption_fits),
        cmocka_unit_test(test_scale_bar),          cmocka_unit_test(test_size_change),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
