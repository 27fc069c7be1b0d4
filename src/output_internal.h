/* output_internal.h: what traj.c needs from output.c. Not part of the API (output.h); only
 * output.c and traj.c include it. */
#ifndef HANDSIM_OUTPUT_INTERNAL_H
#define HANDSIM_OUTPUT_INTERNAL_H

#include "output.h"

/* Path of staging/name into path[n], registered with the signal cleanup before the caller creates
 * the file, so an interrupted write still leaves nothing behind. name is a plain file name. */
int out_stage_file(struct out *o, const char *name, char *path, size_t n, struct hs_error *err);

/* The final path of a file, "<dir>/<name>", for error messages (the staging path is temporary). */
const char *out_final_path(const struct out *o, const char *name, char *buf, size_t n);

/* A trajectory of case_name ("" for none) starts: refused (HS_EINPUT) when that case already has
 * one in this run. o remembers t until out_release_traj, so that out_commit/out_abort can orphan it. */
int out_claim_traj(struct out *o, const char *case_name, struct traj *t, struct hs_error *err);
void out_release_traj(struct out *o, const struct traj *t);

/* The run ended while t was open: t->o becomes NULL and traj_end will fail instead of touching
 * freed memory. Defined in traj.c. */
void traj_orphan(struct traj *t);

#endif
