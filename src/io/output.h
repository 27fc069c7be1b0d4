/* output.h: everything a run writes (docs/outputs.md), and nothing else. Implemented in publish.c
 * (the staging folder, the stamp, publication), out_cleanup.c (what a signal handler removes),
 * out_files.c (the staging folder's files), results.c (results.tsv, table.md, run.cfg) and traj.c
 * (trajectories, which depend on the run, never the other way round).
 *
 * A run writes into a staging folder next to its output folder and only publishes it when the run
 * succeeded: out_commit() replaces DIR by the staged folder in one rename, so a failed or
 * interrupted run leaves no half-written results.tsv and old outputs are never mixed with new ones
 * (the previous DIR is removed only once the new one is complete). Every file inside is written
 * whole; values are checked finite before they are written: a NaN never reaches a result.
 *
 * Files:
 *   results.tsv     header "experiment\tcase\tquantity\tvalue\tunit", one row per reported figure
 *   table.md        the same figures as a human-readable table: one row per case, one column per
 *                   quantity (with its unit in the header), in the order they were first added
 *   trajectory.csv  time series: "time_s" then the columns declared at traj_begin
 *   trajectory.mot  OpenSim motion file (joint angles in degrees, inDegrees=yes), same rows
 *   trajectory.sto  OpenSim states file (coordinate values in rad, speeds in rad/s), same rows
 *   run.cfg         the record of the run: the resolved scene, handsim version and git revision
 *   .handsim        the stamp: marks the folder as published by handsim (the only kind a new run
 *                   replaces) and records the experiment, row count and checksum of results.tsv
 * A scene with several cases that each have a time series writes trajectory files per case:
 * trajectory_<case>.csv and so on. */
#ifndef HANDSIM_OUTPUT_H
#define HANDSIM_OUTPUT_H

#include "error.h"
#include <stddef.h>
#include <stdio.h>

struct out; /* one run's outputs */

/* Start a run that publishes to dir (created if needed, with parents). Refuses (HS_EINPUT) an
 * existing dir that handsim did not publish. Removes staging folders of dead runs on dir. Installs
 * no signal handler (the library never does): a program's handler calls out_signal_cleanup. */
struct out *out_begin(const char *dir, const char *experiment, struct hs_error *err);
/* Remove the active run's staging folder and everything registered in it, as far as that can be
 * done without listing a folder: async-signal-safe (unlink, rmdir), for the command line's handler
 * of SIGINT, SIGTERM, SIGHUP and SIGQUIT, which then exits 128 + signal. Does nothing when no run is
 * active. */
void out_signal_cleanup(void);
/* Abandon: remove the staging folder (also what the signal handlers do). Accepts NULL. */
void out_abort(struct out *o);
/* Write results.tsv and table.md into staging, then publish staging as dir. Frees o. */
int out_commit(struct out *o, struct hs_error *err);

/* Did a handsim run publish dir, and is its results.tsv the one that run wrote? Checks the stamp
 * (.handsim: experiment, row count, checksum of results.tsv), then every row: the contract's
 * header, five fields, the stamp's experiment, a finite value, no (case, quantity) twice, at least
 * one row. 0 when all hold; otherwise HS_EINPUT with the file, line and what is wrong in err. */
int out_validate(const char *dir, struct hs_error *err);

/* Path of a file inside the staging folder (for frames/ and other extra files). */
const char *out_path(struct out *o, const char *name, char *buf, size_t n);

/* One reported figure. Non-finite values are refused: HS_ENUMERIC naming case and quantity. */
int out_result(struct out *o, const char *case_name, const char *quantity, double value, const char *unit,
               struct hs_error *err);
/* Number of result rows so far, and read one back (for printing the table to the terminal). */
int out_result_count(const struct out *o);
/* Row i (0 <= i < out_result_count) in the order added; any output pointer may be NULL. The strings
 * belong to o and live until out_commit/out_abort. Returns 0, or -1 when i is out of range. */
int out_result_get(const struct out *o, int i, const char **case_name, const char **quantity, double *value,
                   const char **unit);

/* A title and a free-text note (either may be NULL) for table.md, above and below the table. */
void out_set_table_text(struct out *o, const char *title, const char *note);
/* A runner's own table layout (markdown) in place of the automatic one (one row per case, one
 * column per quantity), for experiments whose figures do not fit it. results.tsv is unchanged. */
void out_set_table_body(struct out *o, const char *markdown);
/* The markdown of table.md (title, table, note) printed to f: what the terminal shows. */
void out_print_table(const struct out *o, FILE *f);

/* The run record: text of the resolved scene, plus version and git revision lines. */
int out_record(struct out *o, const char *resolved_scene_text, const char *version, const char *gitrev,
               struct hs_error *err);

/* Time series. Column kinds decide which files a column goes to, in which unit, under which label. The
 * .mot is a motion (coordinate angles in degrees); the .sto an OpenSim states file in SI units: each
 * coordinate's value (rad) and speed (rad/s) under its state name <state>/value and <state>/speed, where
 * <state> is the coordinate's path in the model (/jointset/<joint>/<coordinate>, given at
 * traj_begin_states; else the column's name). */
enum traj_kind {
    TRAJ_ANGLE_RAD,   /* given in rad: .csv in deg (<name>_deg), .mot in deg (<name>), .sto in rad */
    TRAJ_SPEED_RAD_S, /* given in rad/s: .csv in deg/s (<name>_rate_deg_s), .sto in rad/s */
    TRAJ_OTHER
}; /* written as is to the .csv only (its unit in its name) */
struct traj;
/* Which files a trajectory writes (any combination; traj_begin writes all three). */
enum { TRAJ_CSV = 1, TRAJ_MOT = 2, TRAJ_STO = 4, TRAJ_ALL = 7 };
struct traj *traj_begin(struct out *o, const char *case_name, int ncols, const char *const *names,
                        const enum traj_kind *kinds, struct hs_error *err);
struct traj *traj_begin_formats(struct out *o, const char *case_name, int ncols, const char *const *names,
                                const enum traj_kind *kinds, unsigned formats, struct hs_error *err);
/* The same, with each column's OpenSim state path (states[i], e.g. "/jointset/MCP/MCP_flex", for the
 * angle and speed columns; NULL entries and a NULL states: the column's name). */
struct traj *traj_begin_states(struct out *o, const char *case_name, int ncols, const char *const *names,
                               const enum traj_kind *kinds, const char *const *states, unsigned formats,
                               struct hs_error *err);
int traj_row(struct traj *t, double time_s, const double *values, struct hs_error *err);
int traj_end(struct traj *t, struct hs_error *err); /* finishes its .csv .mot .sto; frees t */

/* Progress on stderr: a bar with the simulated time and an ETA when stderr is a terminal and
 * quiet is 0; nothing otherwise. */
struct progress;
struct progress *progress_begin(const char *label, double total, int quiet);
void progress_update(struct progress *p, double done);
void progress_end(struct progress *p); /* clears the line; accepts NULL */
/* What total counts when it is not simulated seconds (e.g. "evaluations"), and a note appended to
 * the line (e.g. "best 1.05 deg^2"). Both accept NULL p. */
void progress_unit(struct progress *p, const char *unit);
void progress_note(struct progress *p, const char *note);

#endif
