/* output_internal.h: what the output files share and output.h does not show. Not part of the API;
 * only publish.c (the folder and its publication), out_cleanup.c (what a signal handler removes),
 * out_files.c (the staging folder's files), results.c (results.tsv, table.md, run.cfg) and traj.c
 * (trajectories) include it. */
#ifndef HANDSIM_OUTPUT_INTERNAL_H
#define HANDSIM_OUTPUT_INTERNAL_H

#include "output.h"
#include <signal.h>
#include <stdint.h>
#include <stdio.h>

/* The stamp's first line: what tells a folder handsim published from any other. */
#define STAMP_NAME ".handsim"
#define STAMP_MAGIC "# handsim output folder"

struct result_row {
    char *case_name;
    char *quantity;
    double value; /* in unit; finite */
    char *unit;
};

struct out {
    char *dir;      /* final folder, without trailing slashes */
    char *staging;  /* "<dir>.staging-XXXXXX" */
    char suffix[8]; /* its XXXXXX, also the name of the old folder during publication */
    int lock_fd;    /* staging/.lock, flock'ed while the run lives; -1: none */
    char *experiment;
    char *title; /* table.md heading; NULL: the experiment name */
    char *note;  /* table.md text below the table; NULL: none */
    char *body;  /* a runner's own markdown in place of the automatic table; NULL: none */
    struct result_row *rows;
    int nrows, cap_rows;
    int *key_rows;      /* the rows' indices sorted by (quantity, case): a repeat found in log n (results.c) */
    int *quantity_rows; /* the first row of each quantity, sorted by quantity: its unit, its case */
    int nquantities;
    char **traj_cases; /* cases that already have a trajectory ("" for the unnamed one) */
    int ntraj_cases, cap_traj_cases;
    struct out ***open_links; /* each begun, not yet ended trajectory's pointer to this run,
                                   set to NULL when the run ends first (traj.c then fails cleanly) */
    int nopen, cap_open;
    unsigned long long results_sum; /* FNV-1a 64 of results.tsv as written (the stamp records it) */
    char **clean;                   /* paths inside staging, in creation order, for the signal cleanup */
    size_t nclean, cap_clean;
    struct out *next_active; /* the next active run (out_cleanup.c's registry for the signal handler) */
};

/* ---- out_cleanup.c: the runs a signal handler cleans up --------------------------------------- */

/* Block (in this thread only) the signals whose handler calls out_signal_cleanup, the old mask into
 * *old; and restore it. */
void out_signals_block(sigset_t *old);
void out_signals_restore(const sigset_t *old);
/* Call with signals blocked: o's staging folder exists; o joins the active runs. */
void out_cleanup_start(struct out *o);
/* Call with signals blocked: o's run is over (published or removed); nothing is left to remove. */
void out_cleanup_stop(struct out *o);
/* Register path (inside o's staging folder) for removal by the handler; 0, or -1 when out of memory. */
int out_cleanup_add(struct out *o, const char *path);

/* ---- out_files.c: files in the staging folder, trajectories, helpers -------------------------- */

/* Path of staging/name into path[n], registered with the signal cleanup before the caller creates
 * the file, so an interrupted write still leaves nothing behind. name is a plain file name. */
int out_stage_file(struct out *o, const char *name, char *path, size_t n, struct hs_error *err);

/* The final path of a file, "<dir>/<name>", for error messages (the staging path is temporary). */
const char *out_final_path(const struct out *o, const char *name, char *buf, size_t n);

/* staging/name opened for writing (registered as out_stage_file does); NULL with err set. Closed
 * by out_close_staged, which reports a failed write against path. */
FILE *out_open_staged(struct out *o, const char *name, char *path, size_t n, struct hs_error *err);
int out_close_staged(FILE *f, const char *path, struct hs_error *err);

/* A trajectory of case_name ("" for none) starts: refused (HS_EINPUT) when that case already has
 * one in this run. link is the trajectory's pointer to this run: out_commit and out_abort set it to
 * NULL if the trajectory has not ended by then (an orphan, which then fails instead of touching
 * freed memory), until out_release_traj. */
int out_claim_traj(struct out *o, const char *case_name, struct out **link, struct hs_error *err);
void out_release_traj(struct out *o, struct out **link);

/* Helpers: a malloc'd printf; a field of results.tsv or a name in table.md (no control character);
 * FNV-1a 64; a whole regular file (not a link) into a malloc'd NUL-terminated buffer (NULL
 * otherwise); the index of s in list[0..n), or -1. */
char *out_dup_printf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
int out_is_clean_field(const char *s);
uint64_t out_fnv1a64(const char *s, size_t n);
char *out_read_regular(const char *path, size_t *len);
int out_find_name(const char *const *list, int n, const char *s);

/* ---- results.c: the files out_commit writes into the staging folder ------------------------- */

int out_write_results(struct out *o, struct hs_error *err); /* results.tsv */
int out_write_table(struct out *o, struct hs_error *err);   /* table.md */
int out_write_stamp(struct out *o, struct hs_error *err);   /* .handsim, last: every entry of staging (owned.h) */

#endif
