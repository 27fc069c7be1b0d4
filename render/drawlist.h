/* drawlist.h: snapshot + view options -> primitives in world coordinates (palm frame, m) with colours,
 * plus the camera. Pure (no GL, no I/O), so tests can check what will be drawn and where it lands
 * without rendering. render/gl.c turns a draw list into pixels; it adds no geometry of its own.
 *
 * Drawing order (gl.c keeps it): solids (DL_LAYER_SOLID) with depth test; ghosts (DL_LAYER_GHOST:
 * a target posture) translucent, depth-tested against the solids but not writing depth; then the
 * depth buffer is cleared and overlays drawn: arrows (DL_LAYER_ARROW) depth-tested among themselves, then muscle
 * polylines (DL_LAYER_LINE) on top of everything. Contact forces point into the finger they push and
 * muscle lines run inside it, so depth-testing them against the solids would hide them. */
#ifndef HANDSIM_DRAWLIST_H
#define HANDSIM_DRAWLIST_H

#include <stddef.h>

#include "render.h"

enum dl_kind {
    DL_CAPSULE,  /* segment p0-p1 with spherical ends, radius_m at p0 and radius1_m at p1 (a cone between) */
    DL_SPHERE,   /* centre p0, radius_m */
    DL_BOX,      /* axis-aligned: centre p0, half_extent_m (the palm: with four edge capsules) */
    DL_CYLINDER, /* closed (flat caps): axis p0-p1, radius_m */
    DL_ARROW,    /* from p0 (tail) to p1 (tip): shaft of radius_m, a cone head */
    DL_POLYLINE, /* npoints points, drawn width_px wide (output pixels), unlit */
    DL_PLANE,    /* a square of half size half_size_m around p0, unit normal `normal` */
    DL_KIND_COUNT
};

enum dl_layer { DL_LAYER_SOLID, DL_LAYER_GHOST, DL_LAYER_ARROW, DL_LAYER_LINE };

#define DL_MAX_POINTS SNAP_MAX_LINE_POINTS
#define DL_MAX_PRIMS (8 + SNAP_MAX_CAPSULES + SNAP_MAX_SPHERES + SNAP_MAX_ARROWS + SNAP_MAX_LINES)

struct dl_prim {
    enum dl_kind kind;
    enum dl_layer layer;
    float rgb[3];                    /* 0..1 */
    int part;                        /* enum snap_part: which body (render_opts.pick) */
    double p0[3], p1[3];             /* m (see dl_kind for their meaning) */
    double radius_m;                 /* capsule (at p0), sphere, cylinder, arrow shaft */
    double radius1_m;                /* capsule at p1 */
    double head_length_m;            /* arrow: length of the cone head */
    double head_radius_m;            /* arrow: radius of the cone's base */
    double half_extent_m[3];         /* box */
    double normal[3];                /* plane, unit */
    double half_size_m;              /* plane */
    int npoints;                     /* polyline: 2..DL_MAX_POINTS */
    double points[DL_MAX_POINTS][3]; /* polyline, m */
    double width_px;                 /* polyline */
};

/* A pinhole camera looking from eye at target; up is a unit vector perpendicular to eye->target. */
struct dl_camera {
    double eye[3], target[3], up[3]; /* m, m, unit */
    double fovy_deg;                 /* vertical field of view, degrees */
    double near_m, far_m;            /* clip distances from the eye, m */
};

struct drawlist {
    struct dl_camera camera;
    int nprims;
    struct dl_prim prims[DL_MAX_PRIMS];
};

/* Arrow length for a force magnitude: m_per_N * |F|, capped at max_m (the options' defaults apply). */
double dl_arrow_length_m(const struct render_opts *opts, double force_N);

/* Muscle line colour for an activation: blue (0, 0, 1) at 0 to red (1, 0, 0) at 1, linear, clamped. */
void dl_activation_rgb(double activation, float rgb[3]);

/* The camera of a view preset ("side", "palmar", "front"; NULL means "side"). 0, or non-zero and a
 * message for an unknown view or a bad view_height_m. */
int dl_camera_for(const struct render_opts *opts, struct dl_camera *cam, char *err, size_t errn);

/* The camera for a snapshot: fitted to its view box (drawlist.c, "Framing") when it has one and
 * opts->view_height_m is 0, else dl_camera_for's fixed framing. 0, or non-zero and a message. */
int dl_camera_fit(const struct render_opts *opts, const struct snapshot *s, struct dl_camera *cam, char *err,
                  size_t errn);

/* Build the draw list. Checks every number of the snapshot is finite and every count in range.
 * 0, or non-zero with a message. */
int drawlist_build(const struct snapshot *s, const struct render_opts *opts, struct drawlist *out, char *err,
                   size_t errn);

/* Project a world point for a camera and an image of w x h px (see render_project for the pixel
 * convention). 0, or non-zero when the point is not in front of the eye. */
int dl_project(const struct dl_camera *cam, int w_px, int h_px, const double world[3], double *px, double *py);

/* The camera's orthonormal basis: right, true up, and forward (eye towards target). */
void dl_camera_basis(const struct dl_camera *cam, double right[3], double up[3], double fwd[3]);

#endif
