/* render_fixture.h: what the renderer's tests share (test_render.c, test_snapfill.c, test_frames.c):
 * small snapshots drawn by hand (cylinder_only, full_scene), render options, pixel probes, drawing and
 * reading back a PNG, the default model loaded once, and a quiet run into a fresh staging folder.
 * Header-only; include after cmocka.h. */
#ifndef HANDSIM_TEST_RENDER_FIXTURE_H
#define HANDSIM_TEST_RENDER_FIXTURE_H

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "experiment.h"
#include "model.h"
#include "render.h"
#include "sim.h"
#include "snapshot.h"


#define W 320
#define H 240

static inline void set3(double v[3], double x, double y, double z)
{
    v[0] = x;
    v[1] = y;
    v[2] = z;
}

static inline struct snapshot *cylinder_only(void)
{
    struct snapshot *s = calloc(1, sizeof *s);
    s->object = SNAP_OBJECT_CYLINDER;
    set3(s->object_p0, 0.13, 0.05, -0.05); /* asymmetric about the target's z = 0: catches a flip */
    set3(s->object_p1, 0.13, 0.05, 0.02);
    s->object_radius_m = 0.03;
    return s;
}

/* A full scene: palm, three index phalanges, a thumb capsule, joint spheres, a cylinder on a table,
 * arrows, muscle lines, a caption. */
static inline struct snapshot *full_scene(double flex_rad)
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

static inline struct render_opts opts_for(const char *view, int w, int h)
{
    struct render_opts o;
    memset(&o, 0, sizeof o);
    o.width = w;
    o.height = h;
    o.view = view;
    return o;
}

static inline const uint8_t *px_at(const uint8_t *img, int w, double x, double y)
{
    int i = (int)floor(x), j = (int)floor(y);
    return img + 4 * ((size_t)j * (size_t)w + (size_t)i);
}

static inline int is_background(const uint8_t *p)
{
    return p[0] == RENDER_BACKGROUND_R && p[1] == RENDER_BACKGROUND_G && p[2] == RENDER_BACKGROUND_B && p[3] == 255;
}

static inline uint8_t *draw(struct renderer *r, const struct snapshot *s, const struct render_opts *o)
{
    char err[256] = "";
    uint8_t *img = malloc((size_t)o->width * (size_t)o->height * 4);
    int rc = renderer_draw(r, s, o, img, err, sizeof err);
    if (rc) print_error("renderer_draw: %s\n", err);
    assert_int_equal(rc, 0);
    return img;
}

static inline uint32_t be32(const unsigned char *b)
{
    return ((uint32_t)b[0] << 24) | ((uint32_t)b[1] << 16) | ((uint32_t)b[2] << 8) | b[3];
}

/* A quiet run of scene sc into a fresh staging folder /tmp/handsim_test_<tag>_<pid>_<n>: the options
 * zeroed but quiet, the folder's out (the caller commits or aborts it). */
static inline struct out *begin_run(const struct scene *sc, const char *tag, int n, struct run_opts *opt, char dir[128])
{
    struct hs_error err = {0};
    snprintf(dir, 128, "/tmp/handsim_test_%s_%ld_%d", tag, (long)getpid(), n);
    memset(opt, 0, sizeof *opt);
    opt->quiet = 1;
    struct out *o = out_begin(dir, sc->experiment, &err);
    if (!o) fail_msg("out_begin %s: %s", dir, err.msg);
    return o;
}


static inline struct hand_model *load_model(void)
{
    static struct hand_model m;
    static int loaded;
    if (!loaded) {
        struct model_spec spec;
        struct hs_error err = {0};
        model_spec_default(&spec); /* data from the repository root, where the tests run */
        int rc = model_load(&m, &spec, &err);
        if (rc) print_error("model_load: %s\n", err.msg);
        assert_int_equal(rc, 0);
        loaded = 1;
    }
    return &m;
}

static inline struct hand_state *state_at(double mcp_deg, double pip_deg, double dip_deg)
{
    struct hand_state *st = calloc(1, sizeof *st);
    st->q_rad[DOF_MCP_FLEX] = mcp_deg * HS_DEG;
    st->q_rad[DOF_PIP_FLEX] = pip_deg * HS_DEG;
    st->q_rad[DOF_DIP_FLEX] = dip_deg * HS_DEG;
    return st;
}

static inline void read_png(const char *path, int *w, int *h, uint8_t **rgba)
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

#endif
