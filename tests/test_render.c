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
#include "font.h"
#include "frames.h"
#include "kin.h"
#include "model.h"
#include "render.h"
#include "scene.h"
#include "sim.h"
#include "snapfill.h"

#define W 320
#define H 240

static void set3(double v[3], double x, double y, double z)
{
    v[0] = x;
    v[1] = y;
    v[2] = z;
}

static struct snapshot *cylinder_only(void)
{
    struct snapshot *s = calloc(1, sizeof *s);
    s->object = SNAP_OBJECT_CYLINDER;
    set3(s->object_p0, 0.13, 0.05, -0.05);   /* asymmetric about the target's z = 0: catches a flip */
    set3(s->object_p1, 0.13, 0.05, 0.02);
    s->object_radius_m = 0.03;
    return s;
}

/* A full scene: palm, three index phalanges, a thumb capsule, joint spheres, a cylinder on a table,
 * arrows, muscle lines, a caption. */
static struct snapshot *full_scene(double flex_rad)
{
    static const double LEN_M[3] = {0.045, 0.027, 0.024};
    struct snapshot *s = cylinder_only();
    set3(s->palm_centre, 0.0455, 0.0, -0.005);
    set3(s->palm_half_extent, 0.0455, 0.015, 0.035);
    double p[3] = {0.091, 0.0, 0.02}, heading = 0;
    for (int i = 0; i < 3; i++) {
        struct snap_capsule *c = &s->capsules[s->ncapsules++];
        heading += flex_rad;
        memcpy(c->p0, p, sizeof p);
        p[0] += LEN_M[i] * cos(heading);
        p[1] += LEN_M[i] * sin(heading);
        memcpy(c->p1, p, sizeof p);
        c->radius_m = 0.009;
        c->rgb[0] = 0.9f, c->rgb[1] = 0.75f, c->rgb[2] = 0.65f;
        struct snap_sphere *j = &s->spheres[s->nspheres++];
        memcpy(j->centre, c->p0, sizeof p);
        j->radius_m = 0.0095;
        j->rgb[0] = 0.8f;
    }
    struct snap_capsule *t = &s->capsules[s->ncapsules++];
    set3(t->p0, 0.025, 0.015, 0.03);
    set3(t->p1, 0.065, 0.035, 0.045);
    t->radius_m = 0.011;
    t->rgb[1] = 0.7f;
    s->table = 1;
    s->table_z_m = -0.05;
    s->narrows = 1;
    set3(s->arrows[0].point, 0.13, 0.02, 0.02);
    set3(s->arrows[0].force_N, 0, -2.0, 0);
    s->nlines = 1;
    s->lines[0].npoints = 2;
    set3(s->lines[0].points[0], 0.02, 0.01, 0.02);
    set3(s->lines[0].points[1], 0.15, 0.01, 0.02);
    s->lines[0].activation = 0.7;
    snprintf(s->caption, sizeof s->caption, "test t = 0.350 s  grip 4.56 N");
    return s;
}

static struct render_opts opts_for(const char *view, int w, int h)
{
    struct render_opts o;
    memset(&o, 0, sizeof o);
    o.width = w;
    o.height = h;
    o.view = view;
    return o;
}

static const uint8_t *px_at(const uint8_t *img, int w, double x, double y)
{
    int i = (int)floor(x), j = (int)floor(y);
    return img + 4 * ((size_t)j * (size_t)w + (size_t)i);
}

static int is_background(const uint8_t *p)
{
    return p[0] == RENDER_BACKGROUND_R && p[1] == RENDER_BACKGROUND_G && p[2] == RENDER_BACKGROUND_B &&
           p[3] == 255;
}

static uint8_t *draw(struct renderer *r, const struct snapshot *s, const struct render_opts *o)
{
    char err[256] = "";
    uint8_t *img = malloc((size_t)o->width * (size_t)o->height * 4);
    int rc = renderer_draw(r, s, o, img, err, sizeof err);
    if (rc)
        print_error("renderer_draw: %s\n", err);
    assert_int_equal(rc, 0);
    return img;
}

static uint32_t be32(const unsigned char *b)
{
    return ((uint32_t)b[0] << 24) | ((uint32_t)b[1] << 16) | ((uint32_t)b[2] << 8) | b[3];
}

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
    assert_int_not_equal(access(tmp, F_OK), 0);   /* renamed away */

    unsigned char head[26];
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    assert_int_equal(fread(head, 1, sizeof head, f), sizeof head);
    fclose(f);
    assert_int_equal(png_sig_cmp(head, 0, 8), 0);
    assert_memory_equal(head + 12, "IHDR", 4);
    assert_int_equal(be32(head + 16), 200);
    assert_int_equal(be32(head + 20), 150);
    assert_int_equal(head[24], 8);                 /* bit depth */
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
    const double cm_px = 0.01 / 0.13 * 240;   /* for H = 480 */
    struct render_opts o = opts_for("side", 640, 480);
    double px = 0, py = 0, p[3];
    set3(p, 0.10, 0.02, 0.0);
    assert_int_equal(render_project(&o, NULL, p, &px, &py), 0);
    assert_float_equal(px, 320.0, 1e-9);
    assert_float_equal(py, 240.0, 1e-9);
    set3(p, 0.09, 0.02, 0.0);                 /* side: -X is to the right (fingertips left) */
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 + cm_px, 1e-9);
    assert_float_equal(py, 240.0, 1e-9);
    set3(p, 0.10, 0.01, 0.0);                 /* side: -Y (dorsal) is up */
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(py, 240.0 - cm_px, 1e-9);
    set3(p, 0.09, 0.02, 0.1);                 /* 0.1 m nearer the eye: scale 0.6/0.5 */
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 + cm_px * 0.6 / 0.5, 1e-9);
    set3(p, 0.10, 0.02, 1.0);                 /* behind the eye (z = 0.6) */
    assert_int_not_equal(render_project(&o, NULL, p, &px, &py), 0);

    o.view = "palmar";                        /* +Z up, +X to the left */
    set3(p, 0.10, 0.02, 0.01);
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0, 1e-9);
    assert_float_equal(py, 240.0 - cm_px, 1e-9);
    set3(p, 0.11, 0.02, 0.0);
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 - cm_px, 1e-9);
    o.view = "front";                         /* +Y (palmar) to the right, +Z up */
    set3(p, 0.10, 0.03, 0.0);
    render_project(&o, NULL, p, &px, &py);
    assert_float_equal(px, 320.0 + cm_px, 1e-9);
    o.view_height_m = 0.13;                   /* zoom x2 */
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
    uint8_t *img = draw(r, s, &o);
    const double c[3] = {0.13, 0.05, -0.015}, rad = 0.03;
    /* inside: the axis, and 0.8 r either side of it on the near surface */
    const double in[][3] = {{c[0], c[1], c[2]}, {c[0] + 0.8 * rad, c[1], c[2]}, {c[0] - 0.8 * rad, c[1], c[2]},
                            {c[0], c[1], 0.015}, {c[0], c[1], -0.045}};
    /* outside: 1.25 r beside the axis, 1 cm beyond either end */
    const double out[][3] = {{c[0] + 1.25 * rad, c[1], c[2]}, {c[0] - 1.25 * rad, c[1], c[2]},
                             {c[0], c[1], 0.03}, {c[0], c[1], -0.06}, {0.02, 0.0, 0.0}};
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
    const uint8_t *p = px_at(img, W, px, py);
    assert_true(p[2] > p[0] && p[2] > 60);
    free(img);
    renderer_destroy(r);
    free(s);
}

struct box { double x0, y0, x1, y1; };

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
    set3(b->capsules[0].p1, 0.15, 0.04, 0.02);   /* flexed towards +Y */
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
            if (in_box(&ba, x, y) || in_box(&bb, x, y))
                differ_in += d;
            else
                differ_out += d;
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
    set3(s->arrows[0].force_N, 0, 3.0, 0);      /* 3 N: 3 cm */
    set3(s->arrows[1].point, 0.15, 0.01, 0.02);
    set3(s->arrows[1].force_N, -100.0, 0, 0);   /* 100 N: capped at 6 cm */
    set3(s->arrows[2].point, 0.15, 0.01, 0.02); /* 0 N: no arrow */
    s->nlines = 3;
    for (int i = 0; i < 3; i++) {
        s->lines[i].npoints = 2;
        s->lines[i].activation = 0.5 * i;
    }
    struct render_opts o = opts_for("side", W, H);
    static struct drawlist dl;
    assert_int_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    assert_int_equal(dl.nprims, 1 + 1 + 1 + 2 + 1 + 2 + 3);
    int n[DL_KIND_COUNT] = {0}, ncap = 0, narrow = 0, nline = 0;
    for (int i = 0; i < dl.nprims; i++) {
        const struct dl_prim *p = &dl.prims[i];
        n[p->kind]++;
        if (p->kind == DL_CAPSULE) {
            assert_memory_equal(p->p0, s->capsules[ncap].p0, sizeof p->p0);
            assert_memory_equal(p->p1, s->capsules[ncap].p1, sizeof p->p1);
            assert_float_equal(p->radius_m, 0.009, 0);
            ncap++;
        } else if (p->kind == DL_ARROW) {
            const double want[2][3] = {{0.14, 0.04, 0.02}, {0.09, 0.01, 0.02}};
            assert_int_equal(p->layer, DL_LAYER_ARROW);
            for (int k = 0; k < 3; k++)
                assert_float_equal(p->p1[k], want[narrow][k], 1e-12);
            narrow++;
        } else if (p->kind == DL_POLYLINE) {
            assert_int_equal(p->layer, DL_LAYER_LINE);
            assert_float_equal(p->rgb[0], 0.5 * nline, 1e-6);   /* blue 0 -> red 1 */
            assert_float_equal(p->rgb[1], 0.0, 0);
            assert_float_equal(p->rgb[2], 1.0 - 0.5 * nline, 1e-6);
            nline++;
        } else if (p->kind == DL_PLANE) {
            assert_float_equal(p->p0[0], 0.13, 1e-12);   /* the table lies under the object */
            assert_float_equal(p->p0[1], 0.05, 1e-12);
            assert_float_equal(p->p0[2], -0.05, 0);
            assert_float_equal(p->normal[2], 1.0, 0);
        } else if (p->kind == DL_BOX) {
            assert_float_equal(p->half_extent_m[2], 0.035, 0);
        }
    }
    assert_int_equal(n[DL_BOX], 1);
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
    /* arrow scale options: 2 cm/N capped at 10 cm */
    o.arrow_m_per_N = 0.02;
    o.arrow_max_m = 0.10;
    assert_float_equal(dl_arrow_length_m(&o, 3.0), 0.06, 1e-12);
    assert_float_equal(dl_arrow_length_m(&o, 100.0), 0.10, 1e-12);
    assert_float_equal(dl_arrow_length_m(NULL, 2.5), 0.025, 1e-12);
    float rgb[3];
    dl_activation_rgb(1.7, rgb);   /* clamped */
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
    s->object = SNAP_OBJECT_PLANE;   /* normal left at zero */
    assert_int_not_equal(drawlist_build(s, &o, &dl, err, sizeof err), 0);
    s->plane_normal[2] = 2.0;        /* normalised by the draw list */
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

/* The caption: the font's bits, and the text changes only the caption's corner of the image. */
static void test_caption(void **state)
{
    (void)state;
    char err[256] = "";
    for (int row = 0; row < 7; row++)
        assert_int_equal(font_pixel('H', 0, row), 1);   /* 'H': full left column 0x7F */
    assert_int_equal(font_pixel('H', 2, 3), 1);          /* the bar: 0x08 = row 3 */
    assert_int_equal(font_pixel('H', 2, 0), 0);
    assert_int_equal(font_pixel(' ', 2, 3), 0);
    assert_int_equal(font_pixel('\t', 0, 0), 0);
    struct snapshot *s = cylinder_only();
    struct render_opts o = opts_for("palmar", W, H);    /* H < 360: scale 1, origin (4, 4) */
    struct renderer *r = renderer_create(W, H, err, sizeof err);
    uint8_t *plain = draw(r, s, &o);
    snprintf(s->caption, sizeof s->caption, "HI");
    uint8_t *text = draw(r, s, &o);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int inside = x >= 4 && x < 4 + 2 * FONT_ADVANCE_X && y >= 4 && y < 4 + FONT_GLYPH_H;
            if (!inside)
                assert_memory_equal(plain + 4 * (y * W + x), text + 4 * (y * W + x), 4);
        }
    const uint8_t ink[4] = {25, 28, 38, 255};
    assert_memory_equal(px_at(text, W, 4, 4), ink, 4);      /* H, column 0, row 0 */
    assert_memory_equal(px_at(text, W, 4, 10), ink, 4);     /* H, column 0, row 6 */
    assert_true(is_background(px_at(text, W, 5, 4)));       /* H, column 1, row 0: blank */
    free(plain);
    free(text);
    /* a caption filling all 256 bytes without a terminator is drawn, not overrun */
    memset(s->caption, 'x', sizeof s->caption);
    uint8_t *full = draw(r, s, &o);
    free(full);
    renderer_destroy(r);
    free(s);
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
    assert_true(is_background(px_at(img, 200, 2, 98)));
    free(img);
    renderer_destroy(r);
    free(s);
}


/* ---- the renderer on the simulator's own structures (snapfill, frames) ---------------------------- */

static struct hand_model *load_model(void)
{
    static struct hand_model m;
    static int loaded;
    if (!loaded) {
        struct model_spec spec;
        struct hs_error err = {0};
        model_spec_default(&spec);   /* data from the repository root, where the tests run */
        int rc = model_load(&m, &spec, &err);
        if (rc)
            print_error("model_load: %s\n", err.msg);
        assert_int_equal(rc, 0);
        loaded = 1;
    }
    return &m;
}

static struct hand_state *state_at(double mcp_deg, double pip_deg, double dip_deg)
{
    struct hand_state *st = calloc(1, sizeof *st);
    st->q_rad[DOF_MCP_FLEX] = mcp_deg * HS_DEG;
    st->q_rad[DOF_PIP_FLEX] = pip_deg * HS_DEG;
    st->q_rad[DOF_DIP_FLEX] = dip_deg * HS_DEG;
    return st;
}

static void read_png(const char *path, int *w, int *h, uint8_t **rgba)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    assert_true(png_image_begin_read_from_file(&img, path));
    img.format = PNG_FORMAT_RGBA;
    *w = (int)img.width;
    *h = (int)img.height;
    *rgba = malloc(PNG_IMAGE_SIZE(img));
    assert_true(png_image_finish_read(&img, NULL, *rgba, 0, NULL));
}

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
        if (q->kind == DL_BOX) {
            assert_float_equal(q->p0[0], 0.0455, 2e-4);
            assert_float_equal(q->p0[1], 0.0, 1e-12);
            assert_float_equal(q->p0[2], 0.0, 1e-12);
            assert_float_equal(q->half_extent_m[0], 0.0455, 2e-4);
            assert_float_equal(q->half_extent_m[1], 0.015, 2e-4);
            assert_float_equal(q->half_extent_m[2], 0.030, 2e-4);
        }
        if (q->kind != DL_CAPSULE)
            continue;
        int seg = ncap++;   /* capsules in segment order (snapfill.c) */
        assert_float_equal(q->radius_m, m->seg[seg].radius_m, 0);
        for (int k = 0; k < 3; k++)
            assert_float_equal(q->p0[k], p.seg[seg].origin_m[k], 1e-12);
        if (seg == SEG_INDEX_PP || seg == SEG_INDEX_MP) {
            const double (*w)[3] = want[seg - SEG_INDEX_PP];
            for (int k = 0; k < 3; k++) {
                assert_float_equal(q->p0[k], w[0][k], 3e-5);
                assert_float_equal(q->p1[k], w[1][k], 3e-5);
            }
            found++;
        }
        if (seg == SEG_INDEX_DP)
            for (int k = 0; k < 3; k++)
                assert_float_equal(q->p1[k], p.tip_m[DIGIT_INDEX][k], 1e-12);
    }
    assert_int_equal(ncap, SEG_COUNT);
    assert_int_equal(found, 2);
    /* the fitted camera keeps every corner of the view box inside the image */
    for (int c = 0; c < 8; c++) {
        double x[3], px, py;
        for (int k = 0; k < 3; k++)
            x[k] = (c >> k) & 1 ? snap.view_max_m[k] : snap.view_min_m[k];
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
    assert_float_equal(snap.lines[0].points[0][0], 0.0, 1e-9);   /* an extrinsic flexor: from the wrist */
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
    set3(env.centre_m, 0.13, 0.06, -0.06);   /* palmar of the finger, below it (-Z): not hidden */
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
        if (v == 0) near_pt[2] = -0.06 + 0.049;          /* side: the top cap, seen from +Z */
        if (v == 1) near_pt[1] = 0.06 + 0.019;           /* palmar: from +Y */
        if (v == 2) near_pt[0] = 0.13 + 0.019;           /* front: from +X */
        assert_int_equal(render_project(&o, &snap, near_pt, &px, &py), 0);
        assert_true(px >= 0 && px < W && py >= 0 && py < H);
        const uint8_t *p = px_at(img, W, px, py);
        assert_true(p[2] > p[0]);   /* bluish-grey object, not skin (red highest) or background */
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
    assert_memory_equal(sa.view_min_m, sb.view_min_m, sizeof sa.view_min_m);   /* the camera stays put */
    struct render_opts o = opts_for("side", W, H);
    struct renderer *r = renderer_create(W, H, err, sizeof err);
    uint8_t *ia = draw(r, &sa, &o), *ib = draw(r, &sb, &o);
    struct hand_pose pa;
    kin_forward(m, a->q_rad, &pa);
    double px, py, mid[3];
    for (int k = 0; k < 3; k++)
        mid[k] = 0.5 * (pa.seg[SEG_INDEX_MP].origin_m[k] + pa.tip_m[DIGIT_INDEX][k]);
    render_project(&o, &sa, mid, &px, &py);   /* the straight finger's distal half */
    assert_false(is_background(px_at(ia, W, px, py)));
    assert_true(is_background(px_at(ib, W, px, py)));
    double wrist[3] = {0.004, -0.012, 0.0};   /* inside the palm near the wrist, dorsal: no finger there */
    render_project(&o, &sa, wrist, &px, &py);
    assert_memory_equal(px_at(ia, W, px, py), px_at(ib, W, px, py), 4);
    free(ia);
    free(ib);
    free(a);
    free(b);
    renderer_destroy(r);
}

/* The --frames path end to end in process: scenes/flex_demo.cfg at 4 frames per second and 96x64 px
 * writes frames/frame_00001.png ..., each a PNG of that size; in at_s mode exactly one frame. */
static void test_frames_hook_pngs(void **state)
{
    (void)state;
    char dir[256], path[600], msg[256] = "";
    static struct scene sc;
    struct hs_error err = {0};
    assert_int_equal(scene_load("scenes/flex_demo.cfg", ".", &sc, &err), 0);
    for (int mode = 0; mode < 2; mode++) {
        snprintf(dir, sizeof dir, "/tmp/handsim_test_frames_%ld_%d", (long)getpid(), mode);
        struct out *o = out_begin(dir, sc.experiment, &err);
        assert_non_null(o);
        struct run_opts opt;
        memset(&opt, 0, sizeof opt);
        opt.quiet = 1;
        assert_int_equal(frames_hook_create(&opt.frames, o, 96, 64, "side", 4.0, &sc, msg, sizeof msg), 0);
        assert_true(opt.frames.at_s < 0);   /* frames at fps unless asked otherwise */
        if (mode == 1)
            opt.frames.at_s = 0.7;
        int rc = experiment_run(&sc, &opt, o, &err);
        frames_hook_destroy(&opt.frames);
        assert_int_equal(rc, 0);
        assert_int_equal(out_commit(o, &err), 0);
        int n = 0;
        for (int i = 1; i < 100; i++) {
            snprintf(path, sizeof path, "%s/frames/frame_%05d.png", dir, i);
            if (access(path, F_OK) != 0)
                break;
            int w, h;
            uint8_t *img;
            read_png(path, &w, &h, &img);
            assert_int_equal(w, 96);
            assert_int_equal(h, 64);
            int ink = 0;
            for (int j = 0; j < w * h; j++)
                ink += !is_background(img + 4 * j);
            assert_true(ink > 100);   /* the hand is in the picture */
            free(img);
            n++;
            remove(path);
        }
        /* flex_demo lasts 1.5 s: frames at 0, 0.25, ..., 1.5 s; one frame in at_s mode */
        assert_int_equal(n, mode == 0 ? 7 : 1);
        char cmd[400];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        assert_int_equal(system(cmd), 0);
    }
    scene_free(&sc);
}

/* LeakSanitizer (make asan): Mesa's OSMesa keeps ~0.5 kB per context it has made current (its
 * framebuffer records) after OSMesaDestroyContext. Measured bounded: the same for 1 frame and for
 * 50 frames of one renderer, so it is not ours and does not grow. Only frames inside libOSMesa are
 * suppressed; a leak of ours still fails. Unused in a build without the sanitizer. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libOSMesa.so\n";
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_png_file_valid),
        cmocka_unit_test(test_png_errors),
        cmocka_unit_test(test_project_hand_calc),
        cmocka_unit_test(test_object_lands_where_projected),
        cmocka_unit_test(test_posture_difference),
        cmocka_unit_test(test_drawlist_known),
        cmocka_unit_test(test_drawlist_rejects),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_caption),
        cmocka_unit_test(test_size_change),
        cmocka_unit_test(test_drawlist_model_posture),
        cmocka_unit_test(test_model_object_projected),
        cmocka_unit_test(test_model_postures_differ),
        cmocka_unit_test(test_frames_hook_pngs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
