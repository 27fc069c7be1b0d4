/* estimates.h: the registry of estimates, every .tsv of scenes/estimates/ (format and the convention by which a data
 * file marks a value as an estimate: scenes/estimates/README.md). One row per quantity that no source fixes:
 * the keys it drives (scene keys or data cells data:TABLE:ROW:COLUMN, as sweep files write them, several
 * joined by " + " drawn as one value), how (set, scale or add), the value the shipped files hold, its
 * distribution and the source or reasoning for that range. make uncertainty draws every row that applies to
 * an experiment; the plan draws the rows its profile does not fix.
 *
 * Contract: a registry that loads has every row checked in form (name, experiment names, key syntax, op,
 * distribution and its parameters, nominal inside the range, a source); whether a key exists in a scene or
 * table is checked where it is applied (the sweep, against its base scene and data folder). Errors name the
 * registry file, its line and column: "scenes/estimates/model.tsv:12: distribution: ...". */
#ifndef HANDSIM_ESTIMATES_H
#define HANDSIM_ESTIMATES_H

#include "error.h"

#define EST_MAX_KEYS 8    /* keys one row drives (joined by " + ") */
#define EST_MAX_CHOICES 8 /* alternatives of a choice row */
#define EST_MAX_ROWS 256

/* EST_REST: a passive rest angle moved as the passive recipe moves it (passive.md, scripts/passive-table): every
 * row the key names gets rest_deg + the value, and its k and q solved again so that its range, its end moments
 * there, its steepness c = q x (distance from rest to that end), its loop fraction and its viscous time constant
 * stay. A plain add keeps the curve's shape instead, which also changes the end moments (model.tsv's header
 * says which rows use which). Keys: data:...passive.tsv:ROW:rest_deg only. */
enum est_op { EST_SET, EST_SCALE, EST_ADD, EST_REST };
enum est_dist { EST_UNIFORM, EST_LOGUNIFORM, EST_NORMAL, EST_CHOICE };

struct est_row {
    char name[64];     /* [a-z0-9_]+, unique over the folder */
    char applies[256]; /* "*" or experiment names separated by commas */
    int nkeys;
    char key[EST_MAX_KEYS][256]; /* as sweep files write them */
    enum est_op op;
    enum est_dist dist;
    double nominal; /* numeric rows: the shipped value (scale 1, add 0) */
    double a, b;    /* uniform, loguniform: low, high; normal: mean, sd (truncated at +-3 sd) */
    int nchoices;   /* choice rows: the alternatives, choice[0] the nominal */
    char choice[EST_MAX_CHOICES][64];
    char unit[32]; /* of the drawn value; "1" for a dimensionless scale */
    char source[600];
    char file[512]; /* where the row was read */
    int line;
};

struct est_registry {
    int nrows;
    struct est_row *row; /* [nrows], in file-name order, then line order */
};

/* A drawn value: a number, or the index of a choice row's alternative (its text: row->choice[choice]). */
struct est_value {
    int is_choice;
    double num;
    int choice;
};

/* The experiment names an applies cell may hold (`handsim list`; tests/test_estimates.c checks the two
 * agree), NULL-terminated. */
extern const char *const est_experiments[];

/* Every *.tsv of folder dir, in name order. An empty or missing folder is an error (a registry that
 * silently holds nothing would give bands narrower than what is unknown). reg is zeroed first; on
 * error it is freed. */
int est_load_dir(const char *dir, struct est_registry *reg, struct hs_error *err);
/* One registry file, its rows appended to reg (a name already in reg is an error). */
int est_load_file(const char *path, struct est_registry *reg, struct hs_error *err);
void est_free(struct est_registry *reg); /* accepts a zeroed registry */

/* Does row r apply to experiment? */
int est_applies(const struct est_row *r, const char *experiment);
const struct est_row *est_find(const struct est_registry *reg, const char *name);

/* The row's value at probability u of its distribution (0 < u < 1), by the inverse of its distribution
 * function: uniform lo + u (hi - lo); loguniform lo (hi/lo)^u; normal truncated at +-3 sd; choice the
 * alternative floor(u k). So points of a quasi-random sequence in (0, 1)^d become draws of d rows. */
struct est_value est_value_at(const struct est_row *r, double u);
struct est_value est_nominal(const struct est_row *r);
/* The value as text: "%.10g", or the alternative's text. */
void est_value_text(const struct est_row *r, const struct est_value *v, char *out, unsigned long n);

/* op rest on row r of a passive table (EST_REST): rest0, the row's rest_deg before the move (the caller has
 * written rest0 + s into it), moved by s deg, the row's four k, four q and viscous B written as the recipe gives
 * them at the new rest. HS_EINPUT (err names the table, line and column) when the row lacks those columns, has
 * unequal load and unload q, or the moved rest leaves the row's range. */
struct table;
int est_rest_move(struct table *tb, int r, double rest0, double s, struct hs_error *err);

#endif
