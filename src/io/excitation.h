/* excitation.h: neural excitations recorded in a file, replayed into a run.
 *
 * FNS engineers record stimulation patterns as a time series per muscle. Two formats are read:
 *   - CSV: '#' comment lines, then a header "time_s,FDS,FDP,..." (or "time,..."), then one row per sample;
 *     cells separated by commas (or tabs).
 *   - OpenSim controls / storage (.sto, .mot): header lines up to "endheader", then a line of column
 *     labels starting with "time", then rows separated by tabs or spaces. The columns are actuator names;
 *     here they must be muscle abbreviations (FDP, FDS, ... DI1t; hand.h).
 * Times are in seconds and must increase strictly; values are excitations alpha (fractions of full
 * activation, 0..1, and at most the bound the caller states). Between rows the excitation is linearly
 * interpolated; before the first row it is the first row's value, after the last row it is held.
 * Every error names the file, the line and the column. The muscles a file names are driven by it; the
 * others keep whatever the scene gives them. */
#ifndef HANDSIM_EXCITATION_H
#define HANDSIM_EXCITATION_H

#include "error.h"
#include "hand.h"
#include <stddef.h>

struct excitation {
    int nrows;             /* samples, >= 1 */
    int ncols;             /* muscles the file drives, >= 1 */
    int muscle[MUS_COUNT]; /* [ncols] enum hs_muscle of each column */
    double *t_s;           /* [nrows] strictly increasing, s */
    double *alpha;         /* [nrows * ncols] row-major, 0..act_max */
};

/* Read path (format by content: a line "endheader" means OpenSim storage). act_max bounds every value.
 * Returns HS_OK and fills *out (free with excitation_free), or HS_EINPUT with err naming file:line: key. */
int excitation_load(const char *path, double act_max, struct excitation *out, struct hs_error *err);
/* The same from memory: text[0, len) read exactly as a file holding those bytes; path names it in
 * messages (the fuzz harness, tests/fuzz/fuzz_excitation.c). */
int excitation_load_text(const char *text, size_t len, const char *path, double act_max, struct excitation *out,
                         struct hs_error *err);
void excitation_free(struct excitation *e); /* accepts a zeroed or freed one */

/* alpha[m] for every muscle m the file drives, at time t_s (interpolated, held outside the rows).
 * Muscles the file does not name are left as they are. Pure. */
void excitation_eval(const struct excitation *e, double t_s, double alpha[MUS_COUNT]);

#endif
