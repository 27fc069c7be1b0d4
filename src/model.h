/* model.h: the hand model, built once from data files and never changed during a run.
 * Everything here is SI (m, kg, s, N, rad) and indexed by the enums of hand.h; file units are
 * converted once, in model.c. A simulation, an optimizer evaluation or a frame takes
 * `const struct hand_model *` and its own state. */
#ifndef HANDSIM_MODEL_H
#define HANDSIM_MODEL_H

#include "error.h"
#include "hand.h"
#include "muscle.h"
#include "pad.h"
#include "passive.h"

struct segment_geom {
    double length_m;             /* joint centre to joint centre (tip for distal phalanges) */
    double radius_m;             /* half the diameter: cylinder for inertia, capsule for contact */
    double mass_kg;              /* rho pi r^2 L */
    double inertia_axial_kg_m2;  /* m r^2 / 2, about the long axis */
    double inertia_trans_kg_m2;  /* m (3 r^2 + L^2) / 12, about a transverse axis through the centre */
};

/* Where a chain starts. R0 columns: the proximal segment's local x (long), y (pad), z (flexion
 * axis = x cross y) at 0 deg, in the palm frame; row-major 3x3, R0[3*i + j] = component i of axis j. */
struct digit_base {
    double origin_m[3];
    double R0[9];
};

/* Geometric muscle line: origin and insertion, each on the palm (segment -1) or on a segment,
 * in that body's frame (palm frame, or segment-local: origin at the proximal joint centre,
 * x long, y pad, z flexion axis). */
struct muscle_line {
    int origin_seg;              /* -1 = palm */
    double origin_m[3];
    int insertion_seg;
    double insertion_m[3];
};

struct model_spec;               /* scene.h: what a scene asks of the hand */

struct hand_model {
    double hand_length_m, hand_breadth_m;
    double density_kg_per_m3;
    double gravity_m_per_s2[3];  /* (0, 0, -g) */
    struct segment_geom seg[SEG_COUNT];
    struct digit_base base[DIGIT_COUNT];
    double rom_min_rad[DOF_COUNT], rom_max_rad[DOF_COUNT];   /* physiological range */
    double stop_min_rad[DOF_COUNT], stop_max_rad[DOF_COUNT]; /* hard stops */
    /* joint fusion (a surgery): a fused DoF is locked at fused_rad */
    int fused[DOF_COUNT];
    double fused_rad[DOF_COUNT];
    /* muscles */
    int nmuscles_loaded;         /* MUS_COUNT once the muscle tables are read */
    struct muscle_params muscle[MUS_COUNT];
    double moment_arm_m[MUS_COUNT][DOF_COUNT];   /* constant arms; 0 where the muscle does not cross */
    int geometric[MUS_COUNT];                    /* 1: moment arms from muscle_line (AdPo, AdPt, DI1t) */
    struct muscle_line line[MUS_COUNT];
    /* passive joint moments at the level the scene chose */
    enum hs_passive_level passive_level;
    struct passive_params passive[DOF_COUNT];
    /* pads */
    struct pad_params pad[PAD_COUNT];
};

/* The geometry part of a model (segments, bases, ranges) from the data folder `data_dir`
 * (the repository root: reads scenes/hand/segments.tsv, bases.tsv, joints.tsv), for a hand of the
 * given length and breadth. Muscles, passive moments and pads are left empty. */
int model_load_geometry(struct hand_model *m, const char *data_dir, double hand_length_m,
                        double hand_breadth_m, struct hs_error *err);

#endif
