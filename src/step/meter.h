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

/* The reading: the normal force through the block, the mean of the forces on its two faces (N). At rest
 * the two agree (the block is free along its slide); their difference is what the hold has not settled. */
double meter_reading_N(double thumb_side_N, double index_side_N);

#endif
