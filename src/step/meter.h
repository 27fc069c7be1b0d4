/* meter.h: the pinch meter of key and tip pinch (docs/model.md, "The pinch meter"): its data (scenes/hand/
 * meter.tsv) and its reading. The block itself is an object of the environment (env.h ENV_METER), a body
 * in the dynamics on a slider joint (dynamics.c), and one velocity in the implicit solve (implicit.h). */
#ifndef HANDSIM_METER_H
#define HANDSIM_METER_H

#include "env.h"
#include "error.h"

struct meter_params {
    double thickness_m, mass_kg, face_radius_m;
};

/* Read the one-row meter table (thickness_cm, mass_g, face_radius_cm), all > 0. Errors name file:line and column. */
int meter_load(const char *path, struct meter_params *out, struct hs_error *err);

/* An environment holding the meter between the digits: centre (m) and the unit axis from the index's face
 * toward the thumb's (normalised here; a zero axis is refused: -1). Every pad may touch it. */
int meter_environment(const struct meter_params *mp, const double centre_m[3], const double axis[3],
                      struct environment *out);

/* The capsule a-b of radius r_m against the solid block (a cylinder of radius face_radius and the meter's
 * thickness about its axis, at the object's centre o): the point of the capsule's axis nearest the block
 * (or deepest in it), its depth r_m - d (d the block's signed distance there), the block's outward normal
 * there and the point midway between the surfaces; *feature: which surface is nearest there. A pad whose part
 * over the disc presses its face keeps the face's own contact (env.c: pressed at that part's centroid, as deep
 * as this one where it is deeper); this one is what a pad meets beside the block or over an edge, which the
 * faces alone let a pad pass through. */
enum meter_feature { METER_INDEX_FACE = -1, METER_RIM = 0, METER_THUMB_FACE = 1, METER_EDGE = 2 };
struct contact_geom meter_solid_contact(const struct environment *e, const struct object_state *o, const double a[3],
                                        const double b[3], double r_m, int *feature);

/* The reading: the normal force through the block, the mean of the forces on its two faces (N). At rest
 * the two agree (the block is free along its slide); their difference is what the hold has not settled. */
double meter_reading_N(double thumb_side_N, double index_side_N);

#endif
