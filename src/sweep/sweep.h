/* sweep.h: parameter sweeps (scenes/sweeps/README.md). A sweep file names a base scene and the
 * parameters to vary; it expands into independent variants, each a complete scene file (includes
 * expanded) in DIR/runs/NNNN/scene.cfg that `handsim run` executes in its own process. The results
 * of every variant are aggregated into DIR/sweep.tsv (a row per variant, case and figure, with the
 * varied values as columns) and DIR/summary.md (statistics per case and figure).
 *
 * Two kinds of targets:
 *   scene keys   "hand.strength", "object.z_cm", "cases.[2].act_max", "cases.*.object.x_cm":
 *                a path through the base scene's groups ('.'), list elements ([N], 0-based, or *
 *                for every element). The last member is created when its parent group exists.
 *   data cells   "data:muscles/moment_arms.tsv:FPL:dof1": one cell of a data table (row chosen by
 *                its first column or by COLUMN=VALUE, e.g. abbr=FPL; '*' for every row or every
 *                numeric column). A variant with data
 *                targets gets its own data folder (DIR/runs/NNNN/data: symbolic links to the
 *                original files, the changed tables rewritten) and runs with HANDSIM_DATA set to it.
 * Each target applies the parameter's value by op: set (default), scale (multiply the base
 * value) or add (add to it); a target may carry a gain (value x gain is applied).
 *
 * Variants are numbered 0..n-1; grid mode orders them as nested loops with the first parameter
 * outermost; random mode draws every parameter of every variant from a generator seeded by the
 * sweep's seed (GSL's, stats.h); registry mode (enum sweep_design) takes its parameters from the
 * registry of estimates and its variants from a quasi-random design. Every process that expands a
 * sweep (the local runner, each Slurm array task, the collect step) finds the same variants. */
#ifndef HANDSIM_SWEEP_H
#define HANDSIM_SWEEP_H

#include "error.h"
#include "estimates.h"
#include "fsutil.h"
#include "owned.h"
#include <stddef.h>

#define SWEEP_MAX_PARAMS 64   /* a registry sweep draws every row that applies: up to 64 */
#define SWEEP_MAX_TARGETS 8   /* keys one parameter drives (its key plus its "with" list) */
#define SWEEP_MAX_VALUES 1024 /* entries of a values list, or steps of a range */
#define SWEEP_MAX_VARIANTS 100000
#define SWEEP_MAX_COLLECT 32

enum sweep_op { SWEEP_SET, SWEEP_SCALE, SWEEP_ADD, SWEEP_REST }; /* SWEEP_REST: a registry's op rest (estimates.h) */
enum sweep_vtype { SWEEP_NUM, SWEEP_INT, SWEEP_STR, SWEEP_BOOL };
enum sweep_source { SWEEP_VALUES, SWEEP_RANGE, SWEEP_NORMAL, SWEEP_UNIFORM, SWEEP_REGISTRY };
/* The design of a registry sweep (mode = "registry", scenes/estimates/README.md): variant 0 is the nominal
 * (every row at its shipped value, nothing applied); then
 *   SWEEP_RANK   draws 1..N: points of a quasi-random sequence (stats.h: Sobol up to 32 rows, a Latin hypercube
 *                beyond) through each row's inverse distribution function; rank correlations say what a
 *                figure hangs on. N + 1 variants.
 *   SWEEP_SOBOL  the A, B, AB_i design of Saltelli et al. (2010) from one sequence of 2d dimensions: A
 *                (variants 1..N), B (N+1..2N), AB_i (2N+1+iN ..): first-order and total Sobol indices.
 *                N (d + 2) + 1 variants.
 *   SWEEP_OAT    one row at a time at its far quantile (the alternative for a choice): variant 1 + i moves
 *                row i alone (the test that every row reaches the model). d + 1 variants. */
enum sweep_design { SWEEP_NO_DESIGN, SWEEP_RANK, SWEEP_SOBOL, SWEEP_OAT };

struct sweep_value {
    enum sweep_vtype type;
    double num;   /* SWEEP_NUM, SWEEP_INT, SWEEP_BOOL (0/1) */
    char str[64]; /* SWEEP_STR */
    int nominal;  /* 1: the shipped value, applied to nothing (a registry sweep's nominal) */
    int choice;   /* a registry choice row: the alternative's index (rank correlations) */
};

struct sweep_target {
    char key[256];                     /* as written */
    int is_data;                       /* 1: data:TABLE:ROW:COLUMN */
    char table[256], row[64], col[64]; /* data targets: table path relative to the data folder */
    enum sweep_op op;
    double gain;      /* value x gain is applied; 1 by default */
    int line;         /* sweep file line (a registry sweep: the registry file's line) */
    const char *file; /* NULL: the sweep file; a registry sweep: the registry file of the row */
};
/* The file a target's errors name. */
#define SWEEP_TFILE(sw, t) ((t)->file ? (t)->file : (sw)->path)

struct sweep_param {
    char name[128]; /* column name in sweep.tsv: "name", else the key */
    int line;
    enum sweep_source source;
    int ntargets;
    struct sweep_target target[SWEEP_MAX_TARGETS];
    int nvalues; /* SWEEP_VALUES, and SWEEP_RANGE after expansion into its steps */
    struct sweep_value *values;
    double lo, hi;       /* range, uniform; optional truncation of normal (-inf, inf: none) */
    double mean, sd;     /* normal */
    struct est_row *est; /* SWEEP_REGISTRY: the registry row drawn (owned) */
};

struct sweep {
    char path[1024];          /* the sweep file as given */
    char name[128];           /* its base name without .cfg */
    char base[2064];          /* base scene path, resolved relative to the sweep file */
    int random;               /* mode: 0 grid, 1 random (also a registry sweep: draws, no grid) */
    enum sweep_design design; /* mode = "registry": its design; SWEEP_NO_DESIGN otherwise */
    char experiment[64];      /* registry sweeps: the base scene's experiment, which rows apply to */
    char registry[1024];      /* registry sweeps: the folder of estimates read */
    char sequence[24];        /* registry sweeps: "sobol", "latin hypercube" or "none" */
    int draws;
    unsigned long long seed;
    int nparams;
    struct sweep_param param[SWEEP_MAX_PARAMS];
    int trajectories;                    /* 1: variants write their trajectories too (sweep key trajectories) */
    char only_case[64];                  /* sweep key case: every variant runs that case alone (run --case); "" all */
    int viewer;                          /* 1: variants write view.html (handsim run --viewer), and DIR/view.html lists
                                    them (sweep key viewer; sweep_view.c) */
    int ncollect;                        /* 0: every quantity */
    char collect[SWEEP_MAX_COLLECT][64]; /* fnmatch patterns of quantity names */
    int collect_line;                    /* sweep file line of collect */
    unsigned long long data_hash;        /* sweep_data_hash of the data folder, set by the caller (sweep_main) before
                                       variants are written: part of a variant's identity; 0: none */
    int chunk;                           /* variants per Slurm array task */
    char slurm_time[32], slurm_partition[64];
    int slurm_cpus;
    char nominal_case[64], nominal_key[64]; /* from_nominal (sweep_nominal.c): the nominal's case, the draws' key */
    int nnominal;                           /* from_nominal.quantities: their number (0: no from_nominal) */
    char nominal_qty[SWEEP_MAX_COLLECT][64];
    double nominal_val[SWEEP_MAX_COLLECT]; /* once variant 0 is done: its value of each quantity (NAN: not reported) */
    int inherited;  /* 1: some nominal_val is set: every draw's scene gets the group `key = { Q = value; ... };` */
    int ndraws_set; /* draws_set = { optimize = false; }: root settings of every draw's scene, not the nominal's */
    char draws_set_name[8][64];
    struct sweep_value draws_set_val[8];
    const struct own_ledger *own; /* the sweep folder's stamp (owned.h), where everything the sweep writes there
                                       is recorded; NULL: nothing is (a dry run) */
    int nvariants;
    struct sweep_value *value; /* [nvariants * nparams]: variant v's value of parameter p */
};

/* Read and expand a sweep file; every path of every target is checked against the base scene (and
 * the data tables under data_dir) before anything runs. Errors name the sweep file's line. */
int sweep_load(const char *path, const char *data_dir, struct sweep *sw, struct hs_error *err);
/* The same with the draws and design of a registry sweep overridden (the command line's --draws and
 * --design): draws 0 and design SWEEP_NO_DESIGN keep the file's. */
int sweep_load_with(const char *path, const char *data_dir, int draws, enum sweep_design design, struct sweep *sw,
                    struct hs_error *err);
/* The same for a sweep file's text held in memory (NUL-terminated at len); path names it in
 * messages and places it: the base scene and includes are looked up beside path. */
int sweep_load_text(const char *text, size_t len, const char *path, const char *data_dir, struct sweep *sw,
                    struct hs_error *err);
void sweep_free(struct sweep *sw); /* accepts a zeroed or failed sweep */

const struct sweep_value *sweep_value_of(const struct sweep *sw, int variant, int param);
/* The value as text: numbers "%.10g", strings as they are, bools true/false. */
void sweep_value_text(const struct sweep_value *v, char *out, size_t n);

/* DIR/view.html: the variants that have a view.html (viewer = true), to choose from (sweep_view.c).
 * HS_OK or a status. */
int sweep_view_write(const struct sweep *sw, const char *dir, struct hs_error *err);
/* That page's frame, for any list of runs to choose from (handsim plan --viewer writes one too): the head
 * titled `title` up to the list's opening, then (after the caller's <option> and <optgroup> elements,
 * each option's value a view.html relative to the page) a note beside the list, the frame that shows the
 * chosen run and the script that points it there. */
void sweep_view_page_begin(FILE *f, const char *title);
void sweep_view_page_end(FILE *f, const char *note);

/* Write variant v's folder dir (created): scene.cfg (the base scene with the variant's values,
 * includes expanded), variant.tsv (parameter and value per line) and, when it has data targets,
 * data/ (see above). *changed is set to 1 when scene.cfg or variant.tsv differ from what the
 * folder held (a stale result then must not be reused). data_dir: the original data folder.
 * scene.cfg holds no path: a variant is identified by its content (the resolved scene, its values
 * and the data tables' checksum), so the same sweep file named by another path (relative here,
 * absolute in a Slurm script) finds its variants done. */
int sweep_write_variant(const struct sweep *sw, int v, const char *dir, const char *data_dir, int *changed,
                        struct hs_error *err);
/* FNV-1a over the names and contents of the data tables (muscles/, scenes/hand/ of data_dir). */
unsigned long long sweep_data_hash(const char *data_dir);
/* Does the sweep change data tables (its variants then run with HANDSIM_DATA=DIR/runs/NNNN/data)? */
int sweep_variant_has_data(const struct sweep *sw);

/* Aggregate DIR/runs/NNNN/out/results.tsv of every variant into DIR/sweep.tsv and DIR/summary.md.
 * A variant counts as done only when its out/ passes out_validate (the run's stamp, every row
 * whole and finite); one that does not is "invalid" and rerun by the next sweep. *nfailed (failed
 * or invalid) and *nmissing (neither results nor error) may be NULL. A collect pattern that matches
 * no quantity the variants report is the sweep file's error (HS_EINPUT at its line); nothing is
 * written then. */
int sweep_collect(const struct sweep *sw, const char *dir, int *nfailed, int *nmissing, struct hs_error *err);

/* A file written whole through path.tmp and a rename (a link at path is replaced, not followed): 0 on
 * success, -1 with errno. (A whole file read, HTML text, mkdir -p and rm -r: fsutil.h.) */
int sweep_util_write(const char *path, const char *text, size_t len);
/* Can a Slurm script name this folder in its #SBATCH lines (letters, digits, spaces, /._+,=@:~-)? */
int sweep_slurm_path_ok(const char *dir);

/* `handsim sweep SWEEP -o DIR [--jobs N] [--quiet] [--slurm] [--chunk C] [--task T] [--collect]`.
 * Exit status: 0 every variant done; 1 some variant failed or is missing (listed in summary.md);
 * 2 bad input (file:line: key: message); 4 internal; 128 + signal when interrupted (SIGINT 130, SIGTERM 143, SIGHUP 129, SIGQUIT 131; rerun to resume). */
/* A registry parameter's values at the ends of what it draws (every alternative of a choice): at most n
 * into v, their count. */
int sweep_registry_ends(const struct sweep_param *q, struct sweep_value *v, int n);
int sweep_main(int argc, char **argv);
/* The same, for a caller whose outputs are not kept when the sweep is interrupted (handsim plan):
 * on_interrupt is the line said then instead of the sweep's own (NULL: the sweep's). */
int sweep_run_command(int argc, char **argv, const char *on_interrupt);
/* For the program's handler of SIGINT, SIGTERM, SIGHUP and SIGQUIT (the library installs none):
 * while a sweep runs its variants, it takes sig (no new variant starts, sig is forwarded to the
 * running ones, sweep_main returns 128 + sig) and returns 1; otherwise 0 and the handler does what
 * it does for a run. Async-signal-safe. */
int sweep_signal(int sig);

#endif
