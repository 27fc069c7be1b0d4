/* env.h: the object a hand works against, and which pads touch it with what force. Pure: the
 * contacts are computed from the model, a pose, velocities and the object's state, for both the
 * static solver and the dynamic step.
 *
 * Shapes (docs/model.md, "Finger pads", "Friction" and "Contact geometry"): each phalanx pad is its segment's
 * capsule; the web space is the line of model.shapes (carried by the thumb metacarpal); in
 * lateral pinch the thumb distal pad is the sphere sector of model.shapes, and only the sector
 * touches (not the phalanx's capsule, whose tip reaches beyond the sphere). Objects: a cylinder
 * with its axis along Z (fixed, or free on a table), or a fixed plane. */
#ifndef HANDSIM_ENV_H
#define HANDSIM_ENV_H

#include "contact.h"
#include "kin.h"
#include "model.h"

enum env_kind { ENV_NONE, ENV_FIXED_CYLINDER, ENV_FREE_CYLINDER, ENV_PLANE, ENV_METER };

struct environment { /* start from environment_default() */
    enum env_kind kind;
    double centre_m[3]; /* cylinder: initial centre of mass; axis along Z */
    double radius_m, length_m, mass_kg;
    double plane_point_m[3]; /* plane: a point on it and its unit normal (out of the solid) */
    double plane_normal[3];
    int pad_enabled[PAD_COUNT]; /* which pads may touch the object */
    int lateral_pad;            /* 1: the thumb distal pad is the lateral-pinch sphere sector */
    int digit_contact;          /* 1: the thumb's pads touch the index's (env_contacts; any object kind) */
    /* ENV_METER, a pinch meter (docs/model.md, "The pinch meter"): a rigid block of this thickness between two
     * parallel faces, its centre at centre_m, sliding along the unit meter_axis (from the index's face
     * toward the thumb's), held in every other direction by the examiner (no rotation), mass_kg along the
     * slide, its weight carried by the examiner. The thumb's pads (web, TPP, TDP) touch the face at
     * centre + t/2 axis, the index's (IPP, IMP, IDP) the face at centre - t/2 axis; each face is a plane
     * disc (meter_face_radius_m). */
    double meter_axis[3];
    double meter_thickness_m;
    double meter_face_radius_m; /* each face is a disc of this radius about the axis: a pad touches it only
                                    where the contact point lies within it (the proximal segments, behind the
                                    face's plane, do not) */
};

/* The object's current placement and motion (a fixed object: its initial centre, at rest; the meter:
 * its centre and velocity along its axis). */
struct object_state {
    double centre_m[3];
    double vel_m_s[3];
    double omega_rad_s[3];
};

/* Contacts between the digits (digit_contact): each thumb pad that can meet the index (TPP, TDP) against
 * each index segment (IPP, IMP, IDP), both pads soft, in series (padseries.h). */
#define ENV_DIGIT_PAIRS 6
#define ENV_MAX_CONTACTS (PAD_COUNT + ENV_DIGIT_PAIRS)

struct pad_contact {
    int pad;                  /* enum hs_pad; for a digit contact the thumb's pad */
    int seg;                  /* the body that carries it */
    int other_pad, other_seg; /* a digit contact: the index's pad and segment; -1: the object (or world) */
    double share_m;           /* a digit contact: the thumb pad's share of the depth (loading branch) */
    struct contact_geom geom; /* depth, normal (object -> segment), point */
    double rate_m_per_s;      /* penetration rate, > 0 pressing in */
    double v_t_m_per_s[3];    /* tangential velocity of the pad relative to the object */
    struct pad_split split;   /* the law's depth-dependent parts at this depth (pad.h) */
    struct pad_eval force;    /* F_n at rate_m_per_s and its partial derivatives */
};

/* Pad contacts at pose p with joint rates qd (NULL: at rest). Returns the number touching,
 * written to out[0..ENV_MAX_CONTACTS-1]: first the pads against the object (at most PAD_COUNT, none
 * for ENV_NONE), then, with digit_contact, the thumb against the index. A digit contact is the
 * thumb pad's capsule (or the lateral sector) against the index segment's capsule: its normal points
 * from the index toward the thumb (the force on the thumb; the index takes its opposite at the same
 * point), its rate and tangential velocity are the thumb's relative to the index, and its law is the
 * two pads in series (pad_series_split, the thumb's pad as A). */
int env_contacts(const struct hand_model *m, const struct environment *e, const struct hand_pose *p,
                 const double qd_rad_s[DOF_COUNT], const struct object_state *obj,
                 struct pad_contact out[ENV_MAX_CONTACTS]);
/* env_contacts with each pad's rate-law core slope given (visco_core_slope, made once per run by the
 * step; NULL: made here): the same contacts */
int env_contacts_slopes(const struct hand_model *m, const struct environment *e, const struct hand_pose *p,
                        const double qd_rad_s[DOF_COUNT], const struct object_state *obj, const double *pad_core_slope,
                        struct pad_contact out[ENV_MAX_CONTACTS]);

/* The segment (enum hs_segment) that carries a pad: its body in the dynamics, and for the
 * phalanx pads the capsule of its axis and radius. */
int env_pad_segment(enum hs_pad pad);

/* The palm as a solid that an object may not start inside. The dynamics has no palm body (only the
 * pads touch the object), so a cylinder placed in the palm would pass through it unnoticed; the palmar
 * runner refuses such a start (exp_palmar.c, env_palm_overlap). An axis-aligned box in the palm frame,
 * from the model's own landmarks (docs/model.md, "Contact geometry"):
 *   X: from 0 (the wrist's centre) to the index MCP centre, base[DIGIT_INDEX].origin_m[0] (9.1 cm in
 *      the reference hand): the palm ends at the metacarpal heads, where the fingers' capsules begin;
 *   Y: from -y_p to y_p, y_p = the web line's palm end, shapes.web_palm_m[1] (1.0 cm: the palmar
 *      surface at the 2nd metacarpal head; the metacarpals' axes lie at Y = 0 with the index MCP
 *      centre, and the dorsal surface is taken as far on the other side);
 *   Z: from the radial border of the 2nd ray, shapes.web_palm_m[2] (2.9 cm), one hand breadth
 *      (hand_breadth_m, 9 cm: the breadth across the metacarpal heads) toward the ulnar side.
 * It scales with the hand as its landmarks do. */
void env_palm_box(const struct hand_model *m, double lo_m[3], double hi_m[3]);

/* A cylinder may reach this far into the palm box and still count as touching it: the box's faces
 * come from landmarks given to 1 mm (contact.tsv, bases.tsv), and the palm's skin and fat are
 * several mm of soft tissue that a held object presses into. */
#define ENV_PALM_TOUCH_M 1e-3

/* How deep the scene's cylinder (fixed or free, at its initial centre) starts inside the palm box,
 * m: > 0 overlap, <= 0 apart (contact_box_zcylinder_depth, with the cylinder's flat ends); *axis
 * (if not NULL) gets the palm-frame axis, 0 X, 1 Y, 2 Z, along which the shortest move frees it.
 * Any other object (a plane, none): -INFINITY and axis -1. */
double env_palm_overlap(const struct hand_model *m, const struct environment *e, int *axis);

/* Whether the object moves (a body in the dynamics with velocities in the implicit solve): the free
 * cylinder (vx, vy, yaw rate) and the meter (its slide). */
int env_object_moves(const struct environment *e);

/* The pinch meter's face that pad touches: its point and outward unit normal (toward the digit). */
void env_meter_face(const struct environment *e, const struct object_state *o, int pad, double point_m[3],
                    double normal[3]);

/* The defaults of a scene's object, to be changed field by field: no object (ENV_NONE), every pad
 * may touch, the phalanx pads as capsules (lateral_pad 0), a plane's normal +Z. */
struct environment environment_default(void);

/* The table's friction on a free cylinder standing on it (its base), as the dynamic step applies
 * it: a bounded damper per direction on the end-of-step velocity. Sliding along x and y, each
 * F = -clamp(c v, +-F_max), F_max = mu m g, c = F_max / v_th; spin about Z, T = -clamp(c_yaw w,
 * +-T_max), T_max = (2/3) mu m g R (the moment of a uniform pressure disc), c_yaw = T_max R / v_th
 * (the rim's speed over the threshold). g is the model's (the table is horizontal). ODE applies it
 * as motor rows (dynamics.c); the joint-space prediction of the pad forces solves it with them
 * (ratestep.c), so that both see the same object motion. */
struct table_friction {
    double F_max_N, c_N_s_per_m;         /* sliding, per direction */
    double T_max_Nm, c_yaw_Nm_s_per_rad; /* spin about Z */
    /* where each law reaches its bound, F_max / c and T_max / c_yaw (0: no law, a bound or a slope
     * being 0): made once here, read at every Newton iterate (ratestep.c) */
    double width_m_per_s, width_yaw_rad_per_s;
};
struct table_friction env_table_friction(const struct hand_model *m, double mu, double v_threshold_m_per_s,
                                         double mass_kg, double radius_m);

#endif
