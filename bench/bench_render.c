/* bench_render.c: frames per second of the renderer at 640x480 including PNG encoding, for a typical
 * palmar-grasp scene whose index finger flexes a little more every frame (so no frame is a copy).
 * Not built by `make`; compile from the repository root:
 *   cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -ffp-contract=off -Irender bench/bench_render.c \
 *      build/libhandsim.a $(pkg-config --libs ode ccd nlopt libconfig libpng osmesa glu freetype2) -lm \
 *      -o build/bench_render
 * Run: ./build/bench_render [frames] [view] [out_dir]   (defaults: 200 side /tmp) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "render.h"

static void set3(double v[3], double x, double y, double z)
{
    v[0] = x;
    v[1] = y;
    v[2] = z;
}

/* Index finger of three phalanges (0.045, 0.027, 0.024 m, narrowing distally) flexed by angle_rad at
 * every joint in the X-Y plane with a ghost of a target posture, a thumb, a cylinder on a table, two
 * contact forces, three muscle lines and a caption: what a frame of the finger or grasp experiments
 * draws (the overlay strip included). */
static void scene(struct snapshot *s, double angle_rad, int frame)
{
    static const double LEN_M[3] = {0.045, 0.027, 0.024};
    static const float SKIN[3] = {0.93f, 0.78f, 0.68f};
    memset(s, 0, sizeof *s);
    set3(s->palm_centre, 0.0455, 0.0, -0.005);
    set3(s->palm_half_extent, 0.0455, 0.015, 0.035);
    double p[3] = {0.091, 0.0, 0.02}, heading = 0.0;
    for (int i = 0; i < 3; i++) {
        struct snap_capsule *c = &s->capsules[s->ncapsules++];
        heading += angle_rad;
        memcpy(c->p0, p, sizeof p);
        p[0] += LEN_M[i] * cos(heading);
        p[1] += LEN_M[i] * sin(heading);
        memcpy(c->p1, p, sizeof p);
        c->radius_m = 0.009 - 0.001 * i;
        c->radius1_m = i < 2 ? 0.008 - 0.001 * i : c->radius_m;
        c->part = SNAP_PART_INDEX;
        memcpy(c->rgb, SKIN, sizeof SKIN);
        struct snap_capsule *g = &s->capsules[s->ncapsules++];
        *g = *c;
        g->ghost = 1;
        g->p0[1] += 0.01 * i, g->p1[1] += 0.01 * (i + 1);
        struct snap_sphere *j = &s->spheres[s->nspheres++];
        memcpy(j->centre, c->p0, sizeof p);
        j->radius_m = 0.0095 - 0.001 * i;
        j->rgb[0] = 0.8f, j->rgb[1] = 0.6f, j->rgb[2] = 0.5f;
    }
    double t0[3] = {0.025, 0.015, 0.03}, t1[3] = {0.065, 0.035, 0.045}, t2[3] = {0.1, 0.045, 0.04};
    struct snap_capsule *c = &s->capsules[s->ncapsules++];
    memcpy(c->p0, t0, sizeof t0), memcpy(c->p1, t1, sizeof t1), c->radius_m = 0.011;
    memcpy(c->rgb, SKIN, sizeof SKIN);
    c = &s->capsules[s->ncapsules++];
    memcpy(c->p0, t1, sizeof t1), memcpy(c->p1, t2, sizeof t2), c->radius_m = 0.009;
    memcpy(c->rgb, SKIN, sizeof SKIN);
    s->object = SNAP_OBJECT_CYLINDER;
    set3(s->object_p0, 0.13, 0.05, -0.06);
    set3(s->object_p1, 0.13, 0.05, 0.06);
    s->object_radius_m = 0.03;
    s->table = 1;
    s->table_z_m = -0.06;
    s->narrows = 2;
    set3(s->arrows[0].point, 0.13, 0.02, 0.02);
    set3(s->arrows[0].force_N, 0.0, -2.5, 0.0);
    set3(s->arrows[1].point, 0.10, 0.045, 0.04);
    set3(s->arrows[1].force_N, 1.5, 0.5, 0.0);
    s->nlines = 3;
    for (int i = 0; i < 3; i++) {
        struct snap_line *l = &s->lines[i];
        l->npoints = 3;
        set3(l->points[0], 0.02, 0.01, 0.02 - 0.005 * i);
        set3(l->points[1], 0.09, 0.012, 0.02 - 0.005 * i);
        memcpy(l->points[2], s->capsules[i].p1, sizeof l->points[2]);
        l->activation = 0.5 * i;
    }
    snprintf(s->caption, sizeof s->caption,
             "bench  case %d  t = %.3f s  MCP %.1f\xC2\xB0  grip 2.50 N  cylinder moved 1.2 mm", frame, frame / 30.0,
             angle_rad * 180.0 / 3.14159265358979323846);
}

int main(int argc, char **argv)
{
    int frames = argc > 1 ? atoi(argv[1]) : 200;
    const char *view = argc > 2 ? argv[2] : "side";
    const char *dir = argc > 3 ? argv[3] : "/tmp";
    char err[256], path[4096];
    struct render_opts opts = {0};
    opts.width = 640;
    opts.height = 480;
    opts.view = view;
    struct renderer *r = renderer_create(opts.width, opts.height, err, sizeof err);
    if (!r) {
        fprintf(stderr, "bench_render: %s\n", err);
        return 1;
    }
    static struct snapshot s;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (int f = 0; f < frames; f++) {
        scene(&s, 0.6 * f / (frames > 1 ? frames - 1 : 1), f);
        snprintf(path, sizeof path, "%s/bench_render_%03d.png", dir, f);
        if (renderer_write_png(r, &s, &opts, path, err, sizeof err)) {
            fprintf(stderr, "bench_render: %s\n", err);
            renderer_destroy(r);
            return 1;
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    printf("%d frames of %dx%d (%s view, PNG level 2) in %.3f s: %.1f frames per second\n", frames, opts.width,
           opts.height, view, secs, frames / secs);
    renderer_destroy(r);
    return 0;
}
