/* lost.h (study): a case lost to a numerical failure is reported as such, and the run goes on
 * (src/io/lost_line.h gives the line and why). */
#ifndef HANDSIM_STUDY_LOST_H
#define HANDSIM_STUDY_LOST_H
#include "experiment.h"
#include <stddef.h>

/* r, the status of case_name's computation with its error in err: HS_ENUMERIC (but the wall-clock
 * limit, which is the run's) makes the case lost: its line goes to stderr, err is cleared and HS_OK
 * returned, so the caller skips the case's figures and goes on (a run whose every case is lost ends with
 * the last one's error: run_ctx.lost). Any other status is returned as it is (bad input, cancellation,
 * internal errors and the wall-clock limit end the run). */
int case_lost(const struct run_ctx *rc, const char *case_name, int r, struct hs_error *err);
/* The same, and a lost case is named with its reason at the end of the table's note (note: the
 * experiment's note of note_size bytes, set again as the run's table text under its title). */
int case_lost_noted(const struct run_ctx *rc, const char *case_name, int r, char *note, size_t note_size,
                    struct hs_error *err);

#endif
