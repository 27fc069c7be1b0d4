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
    double length_m;            /* joint centre to joint centre (tip for distal phalanges) */
    double radius_m;            /* half the diameter: cylinder for inertia, capsule for contact */
    double mass_kg;             /* rho pi r^2 L */
    double inertia_axial_kg_m2; /* m r^2 / 2, about the long axis */
    double inertia_trans_kg_m2; /* m (3 r^2 + L^2) / 12, about a transverse axis through the centre */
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
    int origin_seg; /* -1 = palm */
    double origin_m[3];
    int insertion_seg;
    double insertion_m[3];
};

/* Contact shapes other than the phalanx capsules (scenes/hand/contact.tsv). */
struct contact_shapes {
    double web_palm_m[3];   /* web-space line: end on the palm (palm frame) */
    double web_thumb_m[3];  /* end on the thumb metacarpal (its local frame) */
    double lat_centre_m[3]; /* lateral-pinch pad sphere centre, thumb_DP local frame */
    double lat_radius_m;
    double lat_half_angle_rad; /* sector about the pad direction (+y local) */
};

/* Surgeries, applied to the model once at load time (docs/model.md, "Surgeries"). */
enum surgery_kind { SURGERY_ZANCOLLI_LASSO, SURGERY_INTRINSICPLASTY, SURGERY_FUSION, SURGERY_TRANSFER };
#define MAX_SURGERIES 8
struct surgery {
    enum surgery_kind kind;
    int dof;            /* fusion: the locked DoF */
    double angle_rad;   /* fusion: its angle */
    int muscle;         /* transfer: the donor unit */
    int set[DOF_COUNT]; /* transfer: 1 where arm_m[] replaces the unit's moment arm */
    double arm_m[DOF_COUNT];
};

/* The reference hand: the lengths in the data tables (scenes/hand and muscles, in cm) are those of
 * a hand 19 cm long (HL) and 9 cm broad (HB); a scene's hand is scaled from it, x by HL/19 and
 * y, z by HB/9. The default hand is the reference hand. */
#define HS_REFERENCE_HAND_LENGTH_M 0.19
#define HS_REFERENCE_HAND_BREADTH_M 0.09

/* What a scene asks of the hand: which data, which size, which passive level, which surgeries. */
/* Muscle parameter sets: Table 2 of the seed paper (the default), or an alternative whose rows
 * (muscles/muscle_sets/<name>.tsv) replace b and C of the units they list. */
enum muscle_set { MUSCLE_SET_TABLE2, MUSCLE_SET_THENAR_JACOBSON1992, MUSCLE_SET_COUNT };
extern const char *const hs_muscle_set_name[MUSCLE_SET_COUNT + 1]; /* NULL-terminated */

struct model_spec {
    char data_dir[512];         /* repository root holding scenes/hand and muscles */
    enum muscle_set muscle_set; /* hand.muscle_set; MUSCLE_SET_TABLE2 by default */
    double hand_length_m;       /* default HS_REFERENCE_HAND_LENGTH_M */
    double hand_breadth_m;      /* default HS_REFERENCE_HAND_BREADTH_M */
    enum hs_passive_level passive_level;
    /* per-DoF passive level, where passive_dof_set[d] = 1 (a scene's hand.passive_dof) */
    int passive_dof_set[DOF_COUNT];
    enum hs_passive_level passive_dof_level[DOF_COUNT];
    char passive_rows[512]; /* "" or a passive.tsv-format file whose rows replace their DoFs last
                                    (hand.passive_rows, e.g. rows from handsim fit-passive) */
    double firing_period_s; /* 0: the muscle table's value */
    /* the activation each muscle can reach, where act_cap_set[u] = 1 (a scene's hand.activation_max:
       e.g. 0.4 for a weak stimulated muscle, 0 for a denervated one) */
    int act_cap_set[MUS_COUNT];
    double act_cap[MUS_COUNT]; /* [0, 1] */
    double strength_scale;     /* multiplies F0 and F_iso of every unit (1: as tabulated) */
    int nsurgeries;
    struct surgery surgery[MAX_SURGERIES];
};

void model_spec_default(struct model_spec *s);

struct hand_model {
    double hand_length_m, hand_breadth_m;
    double density_kg_per_m3;
    double gravity_m_per_s2[3]; /* (0, 0, -g) */
    struct segment_geom seg[SEG_COUNT];
    struct digit_base base[DIGIT_COUNT];
    double rom_min_rad[DOF_COUNT], rom_max_rad[DOF_COUNT];   /* physiological range */
    double stop_min_rad[DOF_COUNT], stop_max_rad[DOF_COUNT]; /* hard stops */
    /* joint fusion (a surgery): a fused DoF is locked at fused_rad */
    int fused[DOF_COUNT];
    double fused_rad[DOF_COUNT];
    /* muscles */
    int nmuscles_loaded; /* MUS_COUNT once the muscle tables are read */
    struct muscle_params muscle[MUS_COUNT];
    double moment_arm_m[MUS_COUNT][DOF_COUNT]; /* constant arms; 0 where the muscle does not cross */
    int geometric[MUS_COUNT];                  /* 1: moment arms from muscle_line (AdPo, AdPt, DI1t) */
    struct muscle_line line[MUS_COUNT];
    double line_length0_m[MUS_COUNT]; /* geometric units: line length at 0 deg */
    int act_cap_set[MUS_COUNT];       /* 1: activation of unit u is capped at act_cap[u] */
    double act_cap[MUS_COUNT];        /* [0, 1]; see model_activation */
    /* passive joint moments: the scene's level, then its per-DoF levels and passive_rows (model_spec) */
    enum hs_passive_level passive_level;
    struct passive_params passive[DOF_COUNT];
    /* pads, friction and contact shapes */
    struct pad_params pad[PAD_COUNT];
    double pad_depth_max_m[PAD_COUNT]; /* depth range of each pad's fit */
    struct friction_params friction;
    struct contact_shapes shapes;
};

/* The activation unit u actually reaches when a is commanded: a, or the unit's cap when a exceeds it
 * (a patient's weak or denervated muscle: model_spec.act_cap). Every force computed from an activation
 * (statics, the time step) goes through it. */
double model_activation(const struct hand_model *m, int u, double a);

/* The geometry part of a model (segments, bases, ranges) from the data folder `data_dir`
 * (the repository root: reads scenes/hand/segments.tsv, bases.tsv, joints.tsv), for a hand of the
 * given length and breadth. Muscles, passive moments and pads are left empty. */
int model_load_geometry(struct hand_model *m, const char *data_dir, double hand_length_m, double hand_breadth_m,
                        struct hs_error *err);

/* The whole model: geometry, muscles (muscles/ tables), passive moments at spec->passive_level
 * (scenes/hand/passive.tsv; per DoF passive_dof_level where set, then the rows of passive_rows), pads and friction, contact shapes; then the surgeries, in order. */
int model_load(struct hand_model *m, const struct model_spec *spec, struct hs_error *err);

/* One surgery as a transformation of a loaded model. */
int surgery_apply(struct hand_model *m, const struct surgery *s, struct hs_error *err);

#endif
