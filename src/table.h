/* table.h: tab-separated data tables (muscles/, scenes/hand/).
 *
 * Format: UTF-8 text; lines starting with '#' are comments (sources, reasoning); blank lines
 * are skipped; the first other line is the header of column names (units in the names:
 * length_cm, F0_N); every following line is a row with exactly as many tab-separated cells.
 * An empty cell is allowed and reads as "missing". A NUL byte, a row with the wrong number of
 * cells, a duplicate column (unless TABLE_REPEATED_COLUMNS), more than TABLE_MAX_COLUMNS columns (unless
 * TABLE_WIDE) or a missing file is an input error naming file, line and column. Every tab-separated file
 * the program reads back goes through here: the data tables, a run's results.tsv, a sweep's sweep.tsv. */
#ifndef HANDSIM_TABLE_H
#define HANDSIM_TABLE_H

#include "error.h"
#include <stddef.h>
#include <stdio.h>

struct table {
    char path[512];
    int ncols;
    char **cols; /* [ncols] column names */
    int nrows;
    char **cells; /* [nrows * ncols], row-major; "" when the cell is empty */
    int *line;    /* [nrows] 1-based line number of each row in the file */
    char *src;    /* the bytes the table was read from, NUL-terminated (table_write) */
    size_t srclen;
    unsigned char *edited; /* [nrows * ncols] 1: changed by table_set; NULL until the first change */
};

/* Load a table. Returns HS_OK and *out, or an error status with err filled; *out is NULL then. */
int table_load(const char *path, struct table **out, struct hs_error *err);
/* The same with options (bits): TABLE_REPEATED_COLUMNS accepts a header that names a column twice
 * (table_col finds the first, table_col_last the last: a sweep's table, whose parameter columns a user
 * names, may repeat a name of its fixed columns); TABLE_WIDE up to TABLE_MAX_COLUMNS_WIDE columns instead
 * of TABLE_MAX_COLUMNS (a sweep's table has a column per parameter). table_load is options 0. */
#define TABLE_MAX_COLUMNS 64
#define TABLE_MAX_COLUMNS_WIDE 1024
enum { TABLE_REPEATED_COLUMNS = 1, TABLE_WIDE = 2 };
int table_load_opt(const char *path, unsigned options, struct table **out, struct hs_error *err);
/* The same from memory: text[0, len) (no NUL terminator needed) read exactly as a file holding
 * those bytes; path only names the table in messages and in t->path. */
int table_load_text(const char *text, size_t len, const char *path, struct table **out, struct hs_error *err);
/* One table held in memory in place of a file: until cleared (text NULL), table_load of exactly
 * this path (the string the loaders build, e.g. DIR/scenes/hand/passive.tsv) reads text[0, len)
 * instead of opening the file. So a harness hands one table to model_load and the other loaders
 * without writing a file per input; the binary never sets it. The text is not copied (it must
 * outlive the loads), and setting it while another thread loads tables is a data race. */
void table_memory_set(const char *path, const char *text, size_t len);
void table_free(struct table *t); /* accepts NULL */

/* Column index by name; -1 and an error naming the file when absent. */
int table_col(const struct table *t, const char *name, struct hs_error *err);
/* The last column of that name (the same as table_col unless TABLE_REPEATED_COLUMNS let it repeat). */
int table_col_last(const struct table *t, const char *name, struct hs_error *err);
/* Row index whose cell in column col equals value; -1 (no error filled) when none. */
int table_find(const struct table *t, int col, const char *value);
const char *table_cell(const struct table *t, int row, int col);
/* The largest magnitude a number in a data table may have. Not a model parameter but a guard: the
 * tables' units are the hand's (cm, N, s, deg, N m, per rad), the largest value they ship is a force
 * of 102 N, and 1e6 of any of these units is no hand's (a 10 km tendon, a 1000 t force): such a cell is
 * a typo or an overflow (1e300) and must be refused at its line, not reach the solver. */
#define TABLE_MAX_MAGNITUDE 1e6

/* Parse a cell as a finite double of magnitude at most TABLE_MAX_MAGNITUDE. Empty, malformed or
 * larger cells are errors (file:line: column: ...). */
int table_double(const struct table *t, int row, int col, double *out, struct hs_error *err);
/* Same, with a default for an empty cell. */
int table_double_or(const struct table *t, int row, int col, double dflt, double *out, struct hs_error *err);

/* ---- write-back: change cells, write the table out (sweep variants' data tables) -------------- */
/* Cell (row, col) becomes text (copied; no tab or line break in it). HS_EINTERNAL when out of memory. */
int table_set(struct table *t, int row, int col, const char *text, struct hs_error *err);
/* The table as it was read, byte for byte, except the rows holding a changed cell: those are written
 * as their cells joined by tabs, the line's ending (CR LF or LF) kept. So comments, blank lines,
 * column order and the formatting of every other number survive. 0, or -1 on a write error. */
int table_write(const struct table *t, FILE *f);

#endif
