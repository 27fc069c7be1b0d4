/* still.h: `handsim render` (src/app/still.c). */
#ifndef HANDSIM_STILL_H
#define HANDSIM_STILL_H

#include "experiment.h"

/* handsim render: one picture of a scene at simulated time at_s, or (at_s < 0) the final posture of
 * a static case (its still; the dynamic confirmation run of the finger experiment draws nothing then). */
struct still_request {
    const char *only_case; /* --case, or NULL for a scene of one case (several: an input error) */
    double at_s;           /* s of simulated time, or < 0: a static case's final posture */
    int width, height;     /* px */
    const char *view;      /* NULL: the scene's, else the experiment's (present.h) */
    double dt_s;           /* 0: the scene's step */
    int quiet;
};

/* Runs the scene (its case) into a temporary folder beside png_path with the frame hook writing one
 * frame at the first step with t >= at_s (or only the still), moves that PNG (at_s < 0, or an
 * experiment without dynamic frames: the still) to png_path (folders created) and removes the
 * temporary folder. HS_OK, or a status with err filled. */
int frames_still(const struct scene *sc, const struct still_request *rq, const char *png_path, struct hs_error *err);

#endif
