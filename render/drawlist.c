/* drawlist.c: snapshot -> primitives and camera (see drawlist.h). Pure: no GL, no I/O.
 *
 * Framing. With a view box in the snapshot (snapfill.c fills it with the hand's reach and the object),
 * every preset looks at the box's centre along its direction from VIEW_DISTANCE_M away (farther if
 * the box is deep) and opens the field of view just enough that all eight corners of the box land
 * inside the image with FIT_MARGIN to spare, between the caption's rows at the top and the legend's
 * strip at the bottom (overlay.h). The box
 * depends on the model and the object, not on the posture, so a video's camera stays put. Without a
 * box (or with opts->view_height_m set, which fixes the height seen through the target) the fixed
 * default applies: the point VIEW_TARGET_M seen from VIEW_DISTANCE_M, view_height_m (default 0.26 m)
 * vertically through it. A 0.6 m distance keeps perspective mild (depth differences of a few cm
 * change the image scale by a few per cent).
 *
 * The front view (the paper's) looks along -X from distal of the index fingertip, which is then the
 * nearest thing to the eye; the side view looks along -Z (from the radial side), the palmar view
 * along -Y. */
#include "drawlist.h"
#include "overlay.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const double VIEW_TARGET_M[3] = {0.10, 0.02, 0.0};
#define VIEW_DISTANCE_M 0.6
#define PI 3.14159265358979323846
#define VIEW_HEIGHT_DEFAULT_M 0.26
#define NEAR_M 0.1
#define FAR_M 1.5
/* Arrows are in proportion to their force, with no cap by default: a cap made a 7.8 N and an 18.4 N pinch
 * look alike. 0.4 cm per N keeps the largest pinches (about 20 N) within a finger's length of the pad. */
#define ARROW_M_PER_N_DEFAULT 0.004
#define ARROW_SHAFT_RADIUS_M 0.0012
#define ARROW_HEAD_RADIUS_M 0.003
#define ARROW_HEAD_MAX_M 0.008
#define TABLE_HALF_SIZE_M 0.30 /* fills the fitted views: no strip of background beside the table */
#define PLANE_HALF_SIZE_DEFAULT_M 0.05
#define LINE_WIDTH_PX 2.0
#define FIT_MARGIN 1.12 /* the box's projected half size times this fills half the image */

static const float PALM_RGB[3] = {0.87f, 0.72f, 0.62f};
static const float OBJECT_RGB[3] = {0.55f, 0.62f, 0.75f};
static const float METER_RGB[3] = {0.45f, 0.47f,
                                   0.50f}; /* a gauge's grey steel, apart from the skin and the cylinders' blue */
static const float TABLE_RGB[3] = {0.93f, 0.90f, 0.84f};
static const float PLANE_RGB[3] = {0.74f, 0.80f, 0.77f};
static const float ARROW_RGB[3] = {0.10f, 0.62f, 0.20f};

static int fail(char *err, size_t errn, const char *msg, int index)
{
    if (err && errn) {
        if (index >= 0) snprintf(err, errn, "render: %s (item %d)", msg, index);
        else snprintf(err, errn, "render: %s", msg);
    }
    return 1;
}

static int finite3(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const double a[3], const double b[3], double out[3])
{
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(out, c, sizeof c);
}

static void normalize3(double v[3])
{
    double n = sqrt(dot3(v, v));
    if (n > 0) {
        v[0] /= n;
        v[1] /= n;
        v[2] /= n;
    }
}

double dl_arrow_length_m(const struct render_opts *opts, double force_N)
{
    double per_N = opts && opts->arrow_m_per_N > 0 ? opts->arrow_m_per_N : ARROW_M_PER_N_DEFAULT;
    double len_m = per_N * fabs(force_N);
    return opts && opts->arrow_max_m > 0 && len_m > opts->arrow_max_m ? opts->arrow_max_m : len_m;
}

void dl_activation_rgb(double activation, float rgb[3])
{
    double a = activation;
    if (!(a > 0)) a = 0; /* also catches NaN */
    if (a > 1) a = 1;
    rgb[0] = (float)a;
    rgb[1] = 0.0f;
    rgb[2] = (float)(1.0 - a);
}

static int view_axes(const char *view, double dir[3], double up[3], char *err, size_t errn)
{
    if (strcmp(view, "side") == 0) {
        /* from +Z; up = -Y puts the dorsum up, so right = fwd x up = (-Z) x (-Y) = -X */
        double d[3] = {0, 0, 1}, u[3] = {0, -1, 0};
        memcpy(dir, d, sizeof d);
        memcpy(up, u, sizeof u);
    } else if (strcmp(view, "palmar") == 0) {
        double d[3] = {0, 1, 0}, u[3] = {0, 0, 1}; /* right = (-Y) x Z = -X */
        memcpy(dir, d, sizeof d);
        memcpy(up, u, sizeof u);
    } else if (strcmp(view, "front") == 0) {
        double d[3] = {1, 0, 0}, u[3] = {0, 0, 1}; /* right = (-X) x Z = +Y */
        memcpy(dir, d, sizeof d);
        memcpy(up, u, sizeof u);
    } else {
        if (err && errn) snprintf(err, errn, "render: unknown view \"%s\" (side, palmar, front)", view);
        return 1;
    }
    return 0;
}

int dl_camera_for(const struct render_opts *opts, struct dl_camera *cam, char *err, size_t errn)
{
    const char *view = opts && opts->view ? opts->view : "side";
    double vh_m = opts && opts->view_height_m != 0 ? opts->view_height_m : VIEW_HEIGHT_DEFAULT_M;
    double dir[3], up[3];
    if (!isfinite(vh_m) || vh_m <= 0 || vh_m > 10) return fail(err, errn, "view_height_m must be in (0, 10] m", -1);
    if (view_axes(view, dir, up, err, errn)) return 1;
    for (int k = 0; k < 3; k++) {
        cam->target[k] = VIEW_TARGET_M[k];
        cam->eye[k] = VIEW_TARGET_M[k] + VIEW_DISTANCE_M * dir[k];
        cam->up[k] = up[k];
    }
    cam->fovy_deg = 2.0 * atan(0.5 * vh_m / VIEW_DISTANCE_M) * 180.0 / PI;
    cam->near_m = NEAR_M;
    cam->far_m = FAR_M;
    return 0;
}

static int has_view_box(const struct snapshot *s)
{
    if (!s || !finite3(s->view_min_m) || !finite3(s->view_max_m)) return 0;
    for (int k = 0; k < 3; k++)
        if (!(s->view_max_m[k] > s->view_min_m[k])) return 0;
    return 1;
}

int dl_camera_fit(const struct render_opts *opts, const struct snapshot *s, struct dl_camera *cam, char *err,
                  size_t errn)
{
    if (!has_view_box(s) || (opts && opts->view_height_m != 0)) return dl_camera_for(opts, cam, err, errn);
    const char *view = opts && opts->view ? opts->view : "side";
    double dir[3], up[3], c[3], half[3];
    if (view_axes(view, dir, up, err, errn)) return 1;
    for (int k = 0; k < 3; k++) {
        c[k] = 0.5 * (s->view_min_m[k] + s->view_max_m[k]);
        half[k] = 0.5 * (s->view_max_m[k] - s->view_min_m[k]);
    }
    if (half[0] > 5 || half[1] > 5 || half[2] > 5) return fail(err, errn, "view box larger than 10 m", -1);
    double depth = fabs(dir[0]) * half[0] + fabs(dir[1]) * half[1] + fabs(dir[2]) * half[2];
    double dist = VIEW_DISTANCE_M > 3 * depth ? VIEW_DISTANCE_M : 3 * depth;
    int w = opts && opts->width > 0 ? opts->width : 640, h = opts && opts->height > 0 ? opts->height : 480;
    double aspect = (double)w / (double)h;
    for (int k = 0; k < 3; k++) {
        cam->target[k] = c[k];
        cam->eye[k] = c[k] + dist * dir[k];
        cam->up[k] = up[k];
    }
    cam->fovy_deg = 90; /* for the basis only */
    double right[3], tu[3], fwd[3];
    dl_camera_basis(cam, right, tu, fwd);
    /* keep the caption's rows and the legend's strip free: the box fits between them, the target
     * shifted to match */
    struct overlay_sizes ov;
    overlay_sizes(w, h, 2, &ov);
    double top = ov.top_px, bottom = ov.bottom_px;
    if (top + bottom > 0.4 * h) {
        double k = 0.4 * h / (top + bottom);
        top *= k;
        bottom *= k;
    }
    double frac_v = 1.0 - (top + bottom) / h; /* the fraction of the height the box may use */
    double tx = 0, ty = 0;                    /* tan of the half angles the box needs */
    for (int corner = 0; corner < 8; corner++) {
        double d[3];
        for (int k = 0; k < 3; k++) d[k] = c[k] + ((corner >> k) & 1 ? half[k] : -half[k]) - cam->eye[k];
        double z = dot3(d, fwd);
        if (!(z > 1e-6)) return fail(err, errn, "view box reaches behind the camera", -1);
        double ax = fabs(dot3(d, right)) / z, ay = fabs(dot3(d, tu)) / z;
        if (ax > tx) tx = ax;
        if (ay > ty) ty = ay;
    }
    double t = FIT_MARGIN * fmax(ty / frac_v, tx / aspect);
    if (!(t > 1e-6)) t = 0.13 / VIEW_DISTANCE_M;
    /* move the target so the box sits centred between the caption and the strip: the image centre
     * is (top - bottom) / 2 px above the centre of the free rows */
    double shift = (top - bottom) / h * t * dist;
    for (int k = 0; k < 3; k++) {
        cam->target[k] += shift * tu[k];
        cam->eye[k] += shift * tu[k];
    }
    cam->fovy_deg = 2.0 * atan(t) * 180.0 / PI;
    cam->near_m = dist - 2 * depth - 0.05 > 0.02 ? dist - 2 * depth - 0.05 : 0.02;
    cam->far_m = dist + 2 * depth + 0.6;
    return 0;
}

void dl_camera_basis(const struct dl_camera *cam, double right[3], double up[3], double fwd[3])
{
    for (int k = 0; k < 3; k++) fwd[k] = cam->target[k] - cam->eye[k];
    normalize3(fwd);
    cross3(fwd, cam->up, right);
    normalize3(right);
    cross3(right, fwd, up);
}

int dl_project(const struct dl_camera *cam, int w_px, int h_px, const double world[3], double *px, double *py)
{
    double right[3], up[3], fwd[3], d[3];
    if (w_px <= 0 || h_px <= 0 || !finite3(world)) return 1;
    dl_camera_basis(cam, right, up, fwd);
    for (int k = 0; k < 3; k++) d[k] = world[k] - cam->eye[k];
    double z = dot3(d, fwd);
    if (!(z > 1e-9)) return 1;
    double t = tan(0.5 * cam->fovy_deg * PI / 180.0);
    double aspect = (double)w_px / (double)h_px;
    double ndc_x = dot3(d, right) / (z * t * aspect);
    double ndc_y = dot3(d, up) / (z * t);
    *px = 0.5 * (ndc_x + 1.0) * w_px;
    *py = 0.5 * (1.0 - ndc_y) * h_px;
    return 0;
}

static struct dl_prim *push(struct drawlist *out, enum dl_kind kind, enum dl_layer layer, const float rgb[3])
{
    struct dl_prim *p = &out->prims[out->nprims++]; /* DL_MAX_PRIMS bounds every snapshot */
    memset(p, 0, sizeof *p);
    p->kind = kind;
    p->layer = layer;
    memcpy(p->rgb, rgb, sizeof p->rgb);
    return p;
}

static int check_counts(const struct snapshot *s, char *err, size_t errn)
{
    if (s->ncapsules < 0 || s->ncapsules > SNAP_MAX_CAPSULES)
        return fail(err, errn, "ncapsules out of range", s->ncapsules);
    if (s->nspheres < 0 || s->nspheres > SNAP_MAX_SPHERES) return fail(err, errn, "nspheres out of range", s->nspheres);
    if (s->narrows < 0 || s->narrows > SNAP_MAX_ARROWS) return fail(err, errn, "narrows out of range", s->narrows);
    if (s->nlines < 0 || s->nlines > SNAP_MAX_LINES) return fail(err, errn, "nlines out of range", s->nlines);
    return 0;
}

/* The palm as a slab with rounded edges, within the snapshot's palm box exactly: the box shrunk in
 * X and Z by its half thickness (Y), and a capsule of that radius along each of the shrunk box's four
 * edges around Y (the capsules' ends round the corners). A box with sharp edges reads as a brick. */
static void add_palm(const struct snapshot *s, struct drawlist *out)
{
    double h[3], r;
    for (int k = 0; k < 3; k++) h[k] = fabs(s->palm_half_extent[k]);
    r = h[1];
    if (r > h[0]) r = h[0];
    if (r > h[2]) r = h[2];
    struct dl_prim *p = push(out, DL_BOX, DL_LAYER_SOLID, PALM_RGB);
    p->part = SNAP_PART_PALM;
    memcpy(p->p0, s->palm_centre, sizeof p->p0);
    p->half_extent_m[0] = h[0] - r;
    p->half_extent_m[1] = h[1];
    p->half_extent_m[2] = h[2] - r;
    if (!(r > 0)) return;
    static const int SX[4] = {-1, 1, 1, -1}, SZ[4] = {-1, -1, 1, 1};
    for (int e = 0; e < 4; e++) {
        int n = (e + 1) % 4;
        struct dl_prim *c = push(out, DL_CAPSULE, DL_LAYER_SOLID, PALM_RGB);
        c->part = SNAP_PART_PALM;
        c->p0[0] = s->palm_centre[0] + SX[e] * (h[0] - r), c->p0[2] = s->palm_centre[2] + SZ[e] * (h[2] - r);
        c->p1[0] = s->palm_centre[0] + SX[n] * (h[0] - r), c->p1[2] = s->palm_centre[2] + SZ[n] * (h[2] - r);
        c->p0[1] = c->p1[1] = s->palm_centre[1];
        c->radius_m = c->radius1_m = r;
    }
}

static int add_scenery(const struct snapshot *s, struct drawlist *out, char *err, size_t errn)
{
    if (!finite3(s->palm_centre) || !finite3(s->palm_half_extent)) return fail(err, errn, "palm box not finite", -1);
    if (s->palm_half_extent[0] > 0 || s->palm_half_extent[1] > 0 || s->palm_half_extent[2] > 0) add_palm(s, out);
    double table_xy[2] = {VIEW_TARGET_M[0], VIEW_TARGET_M[1]};
    if (has_view_box(s)) {
        table_xy[0] = 0.5 * (s->view_min_m[0] + s->view_max_m[0]);
        table_xy[1] = 0.5 * (s->view_min_m[1] + s->view_max_m[1]);
    }
    if (s->object == SNAP_OBJECT_CYLINDER || s->object == SNAP_OBJECT_METER) {
        if (!finite3(s->object_p0) || !finite3(s->object_p1) || !isfinite(s->object_radius_m) ||
            s->object_radius_m <= 0)
            return fail(err, errn, "cylinder object: ends or radius not finite and positive", -1);
        const float *rgb = s->object == SNAP_OBJECT_METER ? METER_RGB : OBJECT_RGB;
        struct dl_prim *p = push(out, DL_CYLINDER, DL_LAYER_SOLID, rgb);
        p->part = SNAP_PART_OBJECT;
        memcpy(p->p0, s->object_p0, sizeof p->p0);
        memcpy(p->p1, s->object_p1, sizeof p->p1);
        p->radius_m = s->object_radius_m;
        table_xy[0] = 0.5 * (s->object_p0[0] + s->object_p1[0]);
        table_xy[1] = 0.5 * (s->object_p0[1] + s->object_p1[1]);
    } else if (s->object == SNAP_OBJECT_PLANE) {
        double n[3];
        memcpy(n, s->plane_normal, sizeof n);
        if (!finite3(s->plane_point) || !finite3(n) || dot3(n, n) < 1e-12 || !isfinite(s->plane_half_size_m) ||
            s->plane_half_size_m < 0)
            return fail(err, errn, "plane object: point, normal or half size invalid", -1);
        normalize3(n);
        struct dl_prim *p = push(out, DL_PLANE, DL_LAYER_SOLID, PLANE_RGB);
        p->part = SNAP_PART_OBJECT;
        memcpy(p->p0, s->plane_point, sizeof p->p0);
        memcpy(p->normal, n, sizeof n);
        p->half_size_m = s->plane_half_size_m > 0 ? s->plane_half_size_m : PLANE_HALF_SIZE_DEFAULT_M;
    } else if (s->object != SNAP_OBJECT_NONE) {
        return fail(err, errn, "unknown object kind", (int)s->object);
    }
    if (s->table) {
        if (!isfinite(s->table_z_m)) return fail(err, errn, "table_z_m not finite", -1);
        struct dl_prim *p = push(out, DL_PLANE, DL_LAYER_SOLID, TABLE_RGB);
        p->p0[0] = table_xy[0];
        p->p0[1] = table_xy[1];
        p->p0[2] = s->table_z_m;
        p->normal[2] = 1.0;
        p->half_size_m = TABLE_HALF_SIZE_M;
    }
    return 0;
}

static int add_bodies(const struct snapshot *s, struct drawlist *out, char *err, size_t errn)
{
    for (int i = 0; i < s->ncapsules; i++) {
        const struct snap_capsule *c = &s->capsules[i];
        if (!finite3(c->p0) || !finite3(c->p1) || !isfinite(c->radius_m) || c->radius_m < 0 ||
            !isfinite(c->radius1_m) || c->radius1_m < 0 || c->part < 0 || c->part >= SNAP_PART_COUNT)
            return fail(err, errn, "capsule ends, radii or part invalid", i);
        struct dl_prim *p = push(out, DL_CAPSULE, c->ghost ? DL_LAYER_GHOST : DL_LAYER_SOLID, c->rgb);
        p->part = c->part;
        memcpy(p->p0, c->p0, sizeof p->p0);
        memcpy(p->p1, c->p1, sizeof p->p1);
        p->radius_m = c->radius_m;
        p->radius1_m = c->radius1_m > 0 ? c->radius1_m : c->radius_m;
    }
    for (int i = 0; i < s->nspheres; i++) {
        const struct snap_sphere *c = &s->spheres[i];
        if (!finite3(c->centre) || !isfinite(c->radius_m) || c->radius_m < 0 || c->part < 0 ||
            c->part >= SNAP_PART_COUNT)
            return fail(err, errn, "sphere centre, radius or part invalid", i);
        struct dl_prim *p = push(out, DL_SPHERE, DL_LAYER_SOLID, c->rgb);
        p->part = c->part;
        memcpy(p->p0, c->centre, sizeof p->p0);
        p->radius_m = c->radius_m;
    }
    return 0;
}

static int add_overlays(const struct snapshot *s, const struct render_opts *opts, struct drawlist *out, char *err,
                        size_t errn)
{
    for (int i = 0; i < s->narrows; i++) {
        const struct snap_arrow *a = &s->arrows[i];
        if (!finite3(a->point) || !finite3(a->force_N)) return fail(err, errn, "arrow point or force not finite", i);
        double f_N = sqrt(dot3(a->force_N, a->force_N));
        double len_m = dl_arrow_length_m(opts, f_N);
        if (len_m <= 1e-6) continue; /* no force, no arrow: a zero-length cone would be a dot of noise */
        struct dl_prim *p = push(out, DL_ARROW, DL_LAYER_ARROW, ARROW_RGB);
        for (int k = 0; k < 3; k++) {
            p->p0[k] = a->point[k];
            p->p1[k] = a->point[k] + a->force_N[k] / f_N * len_m;
        }
        p->radius_m = ARROW_SHAFT_RADIUS_M;
        p->head_length_m = 0.35 * len_m < ARROW_HEAD_MAX_M ? 0.35 * len_m : ARROW_HEAD_MAX_M;
        p->head_radius_m = ARROW_HEAD_RADIUS_M;
    }
    for (int i = 0; i < s->nlines; i++) {
        const struct snap_line *l = &s->lines[i];
        if (l->npoints < 2 || l->npoints > SNAP_MAX_LINE_POINTS || !isfinite(l->activation))
            return fail(err, errn, "muscle line: npoints not 2..6 or activation not finite", i);
        float rgb[3];
        dl_activation_rgb(l->activation, rgb);
        struct dl_prim *p = push(out, DL_POLYLINE, DL_LAYER_LINE, rgb);
        p->npoints = l->npoints;
        for (int j = 0; j < l->npoints; j++) {
            if (!finite3(l->points[j])) return fail(err, errn, "muscle line point not finite", i);
            memcpy(p->points[j], l->points[j], sizeof p->points[j]);
        }
        p->width_px = LINE_WIDTH_PX;
    }
    return 0;
}

int drawlist_build(const struct snapshot *s, const struct render_opts *opts, struct drawlist *out, char *err,
                   size_t errn)
{
    if (!s || !out) return fail(err, errn, "NULL snapshot or draw list", -1);
    out->nprims = 0;
    if (dl_camera_fit(opts, s, &out->camera, err, errn)) return 1;
    if (opts && ((opts->arrow_m_per_N != 0 && !(opts->arrow_m_per_N > 0 && isfinite(opts->arrow_m_per_N))) ||
                 (opts->arrow_max_m != 0 && !(opts->arrow_max_m > 0 && isfinite(opts->arrow_max_m)))))
        return fail(err, errn, "arrow_m_per_N and arrow_max_m must be positive and finite (or 0)", -1);
    if (check_counts(s, err, errn) || add_scenery(s, out, err, errn) || add_bodies(s, out, err, errn) ||
        add_overlays(s, opts, out, err, errn)) {
        out->nprims = 0;
        return 1;
    }
    return 0;
}
