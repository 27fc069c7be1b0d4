/* snapshot.h: what the drawing code sees of a simulation at one instant. snapfill.c fills it from the
 * core's model and state (snapfill.h includes sim.h, snapfill.c kin.h and path.h); the drawing files
 * (render.c, drawlist.c, gl.c, overlay.c, text.c, png.c) read it and nothing else of the core, so they
 * include none of the core's headers. present.c and frames.c, which run and caption experiments for the
 * pictures, read the physics, io and study layers. The core never includes the renderer's headers
 * (the Makefile's layers). Palm frame, SI units (m, N). */
#ifndef HANDSIM_SNAPSHOT_H
#define HANDSIM_SNAPSHOT_H

#define SNAP_MAX_CAPSULES 16
#define SNAP_MAX_SPHERES 16
#define SNAP_MAX_ARROWS 32
#define SNAP_MAX_LINES 32
#define SNAP_MAX_LINE_POINTS 6

/* SNAP_OBJECT_METER: the pinch meter between the digits as the model has it: two disc faces of radius
 * object_radius_m at object_p0 (the face the index presses) and object_p1 (the thumb's), drawn as the
 * short cylinder between them in a colour of its own; it slides between the digits, so its ends move. */
enum snap_object_kind { SNAP_OBJECT_NONE, SNAP_OBJECT_CYLINDER, SNAP_OBJECT_PLANE, SNAP_OBJECT_METER };

/* Which body a shape belongs to: for the legend and for render_opts.pick (tests ask which body drew
 * a pixel). */
enum snap_part { SNAP_PART_OTHER, SNAP_PART_THUMB, SNAP_PART_INDEX, SNAP_PART_PALM, SNAP_PART_OBJECT, SNAP_PART_COUNT };

struct snap_capsule {    /* a phalanx: segment p0-p1 with rounded ends */
    double p0[3], p1[3]; /* m */
    double radius_m;     /* at p0 */
    double radius1_m;    /* at p1; 0: radius_m (a plain capsule). A phalanx narrows distally */
    float rgb[3];        /* 0..1 */
    int part;            /* enum snap_part */
    int ghost;           /* 1: drawn translucent (a target posture), not a body */
};

struct snap_sphere { /* a joint centre, or a soft-tissue mass of the palm */
    double centre[3];
    double radius_m;
    float rgb[3];
    int part; /* enum snap_part */
};

struct snap_arrow {    /* a contact force, drawn from point along force */
    double point[3];   /* m, where the force acts */
    double force_N[3]; /* N */
};

struct snap_line { /* a muscle's line of action, coloured by activation */
    int npoints;   /* 2..SNAP_MAX_LINE_POINTS */
    double points[SNAP_MAX_LINE_POINTS][3];
    double activation; /* 0..1 */
};

struct snapshot {
    /* the palm: a box, fixed */
    double palm_centre[3];      /* m */
    double palm_half_extent[3]; /* m, along palm-frame X, Y, Z */
    int ncapsules;
    struct snap_capsule capsules[SNAP_MAX_CAPSULES];
    int nspheres;
    struct snap_sphere spheres[SNAP_MAX_SPHERES];
    /* the object */
    enum snap_object_kind object;
    double object_p0[3], object_p1[3];      /* cylinder, meter: the two ends of its axis, m */
    double object_radius_m;                 /* cylinder; the meter's faces */
    double plane_point[3], plane_normal[3]; /* plane: a point and the unit normal */
    double plane_half_size_m;               /* drawn as a square of this half size around plane_point */
    int table;                              /* 1: draw a horizontal table (normal +Z) at table_z_m */
    double table_z_m;
    int narrows;
    struct snap_arrow arrows[SNAP_MAX_ARROWS];
    int contact_possible; /* 1: there is something to touch: the legend explains the arrows in every
                                    frame, also those before the first contact (no flicker in a video) */
    int nlines;
    struct snap_line lines[SNAP_MAX_LINES];
    /* framing (optional): the box the camera presets fit into the image, m. Left at zero (max <= min
     * on every axis) the presets use their fixed default framing (drawlist.c). snapfill.c fills it
     * from the hand's reach and the object's initial place, not from the posture, so the camera of a
     * video stays put while the finger moves. */
    double view_min_m[3], view_max_m[3];
    /* caption: lines separated by '\n', wrapped at word boundaries to the image width (never inside
     * a number and its unit: text.c); e.g. "scene  case 5\nt = 0.350 s  grip 4.56 N" */
    char caption[256];
    char note[96]; /* a legend line on how something is drawn ("" none), e.g. a digit posed under a pad */
};

#endif
