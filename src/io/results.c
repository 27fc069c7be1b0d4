/* results.c: what a run reports (output.h): results.tsv with its check against the stamp
 * (out_validate), table.md, run.cfg and the stamp itself (out_write_stamp, the list of every entry:
 * owned.h), all written into the staging folder that publish.c publishes. */
#include "output.h"
#include "output_internal.h"
#include "owned.h"
#include "table.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* -0 prints as "-0"; a reported figure of zero should read 0. */
static double unsigned_zero(double v) { return v == 0.0 ? 0.0 : v; }

/* ---- results ------------------------------------------------------------------------------------- */

/* Row r's (quantity, case) against (q, c), as strcmp orders. */
static int key_cmp(const struct result_row *r, const char *q, const char *c)
{
    int k = strcmp(r->quantity, q);
    return k ? k : strcmp(r->case_name, c);
}

/* The first place in o->key_rows whose key is not below (q, c); with c NULL, in o->quantity_rows the first
 * whose quantity is not below q (bsearch gives a match, not the place a new key goes). */
static int lower_bound(const struct out *o, const char *q, const char *c)
{
    const int *ix = c ? o->key_rows : o->quantity_rows;
    int lo = 0, hi = c ? o->nrows : o->nquantities;
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        const struct result_row *r = &o->rows[ix[mid]];
        if ((c ? key_cmp(r, q, c) : strcmp(r->quantity, q)) < 0) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

static void insert_at(int *ix, int n, int at, int v)
{
    memmove(ix + at + 1, ix + at, (size_t)(n - at) * sizeof *ix);
    ix[at] = v;
}

/* Room for one row more: rows and both indices grown together. */
static int grow_rows(struct out *o)
{
    if (o->nrows < o->cap_rows) return 0;
    int cap = o->cap_rows ? 2 * o->cap_rows : 64;
    struct result_row *p = realloc(o->rows, (size_t)cap * sizeof *p);
    if (p) o->rows = p;
    int *k = p ? realloc(o->key_rows, (size_t)cap * sizeof *k) : NULL;
    if (k) o->key_rows = k;
    int *q = k ? realloc(o->quantity_rows, (size_t)cap * sizeof *q) : NULL;
    if (q) o->quantity_rows = q;
    if (!q) return -1;
    o->cap_rows = cap;
    return 0;
}

/* A quantity has one unit in every case, and a (case, quantity) is reported once. The rows of a quantity all
 * share the unit of its first row (a row that differs is refused), so that row decides the unit's complaint
 * (naming its case) and the sorted keys the repeat's: the answers of a scan of every earlier row, in log n. */
int out_result(struct out *o, const char *case_name, const char *quantity, double value, const char *unit,
               struct hs_error *err)
{
    char where[1024];
    if (!o) return hs_fail(err, HS_EINTERNAL, "", 0, "", "out_result without a run");
    out_final_path(o, "results.tsv", where, sizeof where);
    if (!case_name) case_name = "";
    if (!unit) unit = "";
    if (!quantity || !quantity[0])
        return hs_fail(err, HS_EINPUT, where, 0, "", "case '%s': empty quantity name", case_name);
    if (!out_is_clean_field(case_name) || !out_is_clean_field(quantity) || !out_is_clean_field(unit))
        return hs_fail(err, HS_EINPUT, where, 0, quantity,
                       "case name, quantity and unit must not hold a tab or a line break");
    if (!isfinite(value))
        return hs_fail(err, HS_ENUMERIC, where, 0, quantity, "case '%s', quantity '%s': non-finite value %g", case_name,
                       quantity, value);
    const int qat = lower_bound(o, quantity, NULL), kat = lower_bound(o, quantity, case_name);
    const struct result_row *first = qat < o->nquantities &&
                                             strcmp(o->rows[o->quantity_rows[qat]].quantity, quantity) == 0
                                         ? &o->rows[o->quantity_rows[qat]]
                                         : NULL;
    const int twice = kat < o->nrows && key_cmp(&o->rows[o->key_rows[kat]], quantity, case_name) == 0;
    if (first && strcmp(first->unit, unit) != 0 && strcmp(first->case_name, case_name) != 0)
        return hs_fail(err, HS_EINPUT, where, 0, quantity,
                       "quantity '%s' in unit '%s' for case '%s' but '%s' for case '%s'", quantity, unit, case_name,
                       first->unit, first->case_name);
    if (twice)
        return hs_fail(err, HS_EINPUT, where, 0, quantity, "case '%s', quantity '%s' reported twice", case_name,
                       quantity);
    if (grow_rows(o)) return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
    struct result_row r = {strdup(case_name), strdup(quantity), unsigned_zero(value), strdup(unit)};
    if (!r.case_name || !r.quantity || !r.unit) {
        free(r.case_name);
        free(r.quantity);
        free(r.unit);
        return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
    }
    insert_at(o->key_rows, o->nrows, kat, o->nrows);
    if (!first) insert_at(o->quantity_rows, o->nquantities++, qat, o->nrows);
    o->rows[o->nrows++] = r;
    return 0;
}

int out_result_count(const struct out *o) { return o ? o->nrows : 0; }

int out_result_get(const struct out *o, int i, const char **case_name, const char **quantity, double *value,
                   const char **unit)
{
    if (!o || i < 0 || i >= o->nrows) return -1;
    const struct result_row *r = &o->rows[i];
    if (case_name) *case_name = r->case_name;
    if (quantity) *quantity = r->quantity;
    if (value) *value = r->value;
    if (unit) *unit = r->unit;
    return 0;
}

/* results.tsv; its checksum goes into the stamp (publish.c, out_write_stamp), which out_validate
 * compares with it. */
int out_write_results(struct out *o, struct hs_error *err)
{
    char *text = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    if (!m) return hs_fail(err, HS_EINTERNAL, o->dir, 0, "", "out of memory");
    fputs("experiment\tcase\tquantity\tvalue\tunit\n", m);
    for (int i = 0; i < o->nrows; i++) {
        const struct result_row *r = &o->rows[i];
        fprintf(m, "%s\t%s\t%s\t%.6g\t%s\n", o->experiment, r->case_name, r->quantity, r->value, r->unit);
    }
    if (fclose(m) != 0 || !text) {
        free(text);
        return hs_fail(err, HS_EINTERNAL, o->dir, 0, "", "out of memory");
    }
    char path[4096];
    FILE *f = out_open_staged(o, "results.tsv", path, sizeof path, err);
    int rc = f ? 0 : (err ? (int)err->status : HS_EINTERNAL);
    if (f) {
        fwrite(text, 1, len, f);
        rc = out_close_staged(f, path, err);
    }
    o->results_sum = out_fnv1a64(text, len); /* for the stamp, which out_commit writes last */
    free(text);
    return rc;
}

/* The stamp, written last: the heading and results.tsv's record that out_validate reads, then a
 * record of every file and folder in staging (owned.h), so that a later run into dir can tell what
 * handsim published from what anybody added or changed since. The run's .lock goes with the folder
 * and is removed right after publication; it is listed as "any" in case a kill comes in between. */
int out_write_stamp(struct out *o, struct hs_error *err)
{
    char path[4096];
    FILE *f = out_open_staged(o, STAMP_NAME, path, sizeof path, err);
    if (!f) return err ? (int)err->status : HS_EINTERNAL;
    static const char *const skip[] = {STAMP_NAME, ".lock", ".lock-new", NULL};
    fprintf(f,
            STAMP_MAGIC
            "\n# handsim replaces this folder on a new run into it only while it holds nothing but the "
            "entries listed below, unchanged;\n# results.tsv is checked against the three lines that follow\n"
            "experiment\t%s\nrows\t%d\nresults_fnv1a64\t%016llx\nany\t-\t-\t.lock\n",
            o->experiment, o->nrows, o->results_sum);
    if (own_record_tree(f, o->staging, skip) != 0 && !ferror(f)) {
        int e = errno;
        fclose(f);
        return hs_fail(err, HS_EINTERNAL, o->staging, 0, "", "cannot list the run's files for its stamp: %s",
                       strerror(e));
    }
    return out_close_staged(f, path, err);
}

/* A row's (case, quantity) key, for finding a key that appears twice by sorting: n log n, where comparing
 * every row with every earlier one cost a sweep's parent seconds per experiment (sensitivity's 1377 rows,
 * read twice for each of 257 runs). */
struct row_key {
    const char *case_name, *quantity;
    int row;
};

static int row_key_cmp(const void *pa, const void *pb)
{
    const struct row_key *a = pa, *b = pb;
    int c = strcmp(a->case_name, b->case_name);
    if (c == 0) c = strcmp(a->quantity, b->quantity);
    return c != 0 ? c : (a->row > b->row) - (a->row < b->row);
}

/* The first row (in file order) whose (case, quantity) an earlier row has already: the row the check in
 * file order stops at. -1 if none; -2 out of memory. */
static int first_repeated_row(const struct table *t)
{
    if (t->nrows < 2) return -1;
    struct row_key *k = malloc((size_t)t->nrows * sizeof *k);
    if (!k) return -2;
    for (int r = 0; r < t->nrows; r++) k[r] = (struct row_key){table_cell(t, r, 1), table_cell(t, r, 2), r};
    qsort(k, (size_t)t->nrows, sizeof *k, row_key_cmp);
    int first = -1;
    for (int i = 1; i < t->nrows; i++)
        if (strcmp(k[i].case_name, k[i - 1].case_name) == 0 && strcmp(k[i].quantity, k[i - 1].quantity) == 0 &&
            (first < 0 || k[i].row < first))
            first = k[i].row;
    free(k);
    return first;
}

/* The rows of a results.tsv whose bytes the stamp vouches for (text[0, len), its header checked): each row's
 * experiment the run's, a quantity, a finite value, no (case, quantity) twice and as many rows as the stamp
 * says. Read by table.c, so a row with the wrong number of cells is refused at its line as every table is. */
static int validate_rows(const char *text, size_t len, const char *where, const char *exp, int rows,
                         struct hs_error *err)
{
    if (len && text[len - 1] != '\n') {
        int line = 1;
        for (size_t i = 0; i < len; i++) line += text[i] == '\n';
        return hs_fail(err, HS_EINPUT, where, line, "", "the last row has no line end (a truncated file)");
    }
    struct table *t = NULL;
    int rc = table_load_text(text, len, where, &t, err);
    const int repeated = rc == HS_OK ? first_repeated_row(t) : -1;
    if (repeated == -2) rc = hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
    for (int r = 0; rc == HS_OK && r < t->nrows; r++) {
        const int line = t->line[r];
        const char *c = table_cell(t, r, 1), *q = table_cell(t, r, 2), *val = table_cell(t, r, 3);
        char *end = NULL;
        size_t nv = strlen(val);
        double v = nv && nv <= 63 ? strtod(val, &end) : NAN;
        if (strcmp(table_cell(t, r, 0), exp) != 0)
            rc = hs_fail(err, HS_EINPUT, where, line, "experiment", "'%s', but the run was '%s'", table_cell(t, r, 0),
                         exp);
        else if (!q[0]) rc = hs_fail(err, HS_EINPUT, where, line, "quantity", "empty");
        else if (!(nv && nv <= 63) || *end || !isfinite(v))
            rc = hs_fail(err, HS_EINPUT, where, line, "value", "'%s' is not a finite number", val);
        else if (r >= rows) rc = hs_fail(err, HS_EINPUT, where, line, "", "more rows than the stamp's %d", rows);
        if (rc == HS_OK && r == repeated)
            rc = hs_fail(err, HS_EINPUT, where, line, "", "case '%s', quantity '%s' appears twice", c, q);
    }
    if (rc == HS_OK && t->nrows != rows)
        rc = hs_fail(err, HS_EINPUT, where, 0, "", "%d rows, but the run reported %d", t->nrows, rows);
    if (rc == HS_OK && rows < 1) rc = hs_fail(err, HS_EINPUT, where, 0, "", "no figures: the run reported nothing");
    table_free(t);
    return rc;
}

int out_validate(const char *dir, struct hs_error *err)
{
    char *sp = out_dup_printf("%s/" STAMP_NAME, dir), *rp = out_dup_printf("%s/results.tsv", dir);
    size_t len = 0;
    char *stamp = sp ? out_read_regular(sp, NULL) : NULL, *text = rp ? out_read_regular(rp, &len) : NULL;
    int rc = HS_OK, rows = -1;
    char exp[256] = "";
    unsigned long long sum = 0;
    const char *where = rp ? rp : dir;
    if (!sp || !rp) rc = hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
    else if (!stamp || strncmp(stamp, STAMP_MAGIC "\n", strlen(STAMP_MAGIC) + 1) != 0)
        rc = hs_fail(err, HS_EINPUT, sp, 0, "", "no handsim stamp: the folder was not published by a handsim run");
    else {
        const char *e = strstr(stamp, "\nexperiment\t"), *r = strstr(stamp, "\nrows\t"),
                   *h = strstr(stamp, "\nresults_fnv1a64\t");
        if (!e || !r || !h || sscanf(e + 12, "%255[^\n]", exp) != 1 || sscanf(r + 6, "%d", &rows) != 1 ||
            sscanf(h + 17, "%llx", &sum) != 1)
            rc = hs_fail(err, HS_EINPUT, sp, 0, "", "the stamp is damaged (experiment, rows or checksum missing)");
    }
    if (rc == HS_OK && !text) rc = hs_fail(err, HS_EINPUT, where, 0, "", "missing or unreadable");
    if (rc == HS_OK && out_fnv1a64(text, len) != sum)
        rc = hs_fail(err, HS_EINPUT, where, 0, "",
                     "is not the file the run wrote (its checksum differs from the stamp's): truncated or edited");
    static const char header[] = "experiment\tcase\tquantity\tvalue\tunit\n";
    if (rc == HS_OK && strncmp(text, header, sizeof header - 1) != 0)
        rc = hs_fail(err, HS_EINPUT, where, 1, "", "the header is not \"experiment case quantity value unit\"");
    if (rc == HS_OK) rc = validate_rows(text, len, where, exp, rows, err);
    free(stamp);
    free(text);
    free(sp);
    free(rp);
    return rc;
}

/* ---- table.md ------------------------------------------------------------------------------------ */

void out_set_table_body(struct out *o, const char *markdown)
{
    if (!o) return;
    free(o->body);
    o->body = markdown ? strdup(markdown) : NULL;
}

void out_set_table_text(struct out *o, const char *title, const char *note)
{
    if (!o) return;
    free(o->title);
    free(o->note);
    o->title = title ? strdup(title) : NULL;
    o->note = note ? strdup(note) : NULL;
}

/* A name in a markdown cell: '|' would end the cell. */
static void put_cell_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '|') fputc('\\', f);
        fputc(*s, f);
    }
}
static int print_table(const struct out *o, FILE *f)
{
    int n = o->nrows;
    const char **cases = malloc((size_t)(n ? n : 1) * sizeof *cases);
    const char **quants = malloc((size_t)(n ? n : 1) * sizeof *quants);
    const char **units = malloc((size_t)(n ? n : 1) * sizeof *units);
    int *cell = NULL;
    int nc = 0, nq = 0;
    if (!cases || !quants || !units) goto fail;
    for (int i = 0; i < n; i++) {
        if (out_find_name(cases, nc, o->rows[i].case_name) < 0) cases[nc++] = o->rows[i].case_name;
        if (out_find_name(quants, nq, o->rows[i].quantity) < 0) {
            units[nq] = o->rows[i].unit;
            quants[nq++] = o->rows[i].quantity;
        }
    }
    cell = malloc((size_t)(nc * nq > 0 ? nc * nq : 1) * sizeof *cell); /* row index per (case, quantity) */
    if (!cell) goto fail;
    for (int i = 0; i < nc * nq; i++) cell[i] = -1;
    for (int i = 0; i < n; i++)
        cell[out_find_name(cases, nc, o->rows[i].case_name) * nq + out_find_name(quants, nq, o->rows[i].quantity)] = i;

    if (o->body) {
        fprintf(f, "# %s\n\n%s", o->title ? o->title : o->experiment, o->body);
        nq = 0, nc = 0;
    } else fprintf(f, "# %s\n\n| case |", o->title ? o->title : o->experiment);
    for (int q = 0; q < nq; q++) {
        fputc(' ', f);
        put_cell_text(f, quants[q]);
        if (units[q][0]) {
            fputs(" (", f);
            put_cell_text(f, units[q]);
            fputc(')', f);
        }
        fputs(" |", f);
    }
    if (!o->body) {
        fputs("\n|---|", f);
        for (int q = 0; q < nq; q++) fputs("---|", f);
        fputc('\n', f);
    }
    for (int c = 0; c < nc; c++) {
        fputs("| ", f);
        put_cell_text(f, cases[c]);
        fputs(" |", f);
        for (int q = 0; q < nq; q++) {
            int r = cell[c * nq + q];
            if (r >= 0) fprintf(f, " %.4g |", unsigned_zero(o->rows[r].value));
            else fputs("  |", f);
        }
        fputc('\n', f);
    }
    if (o->note && o->note[0]) {
        size_t len = strlen(o->note);
        fprintf(f, "\n%s%s", o->note, o->note[len - 1] == '\n' ? "" : "\n");
    }
    free(cell);
    free(cases);
    free(quants);
    free(units);
    return 0;
fail:
    free(cell);
    free(cases);
    free(quants);
    free(units);
    return -1;
}

void out_print_table(const struct out *o, FILE *f)
{
    if (o && f && print_table(o, f) != 0) fputs("(table not printed: out of memory)\n", f);
}

int out_write_table(struct out *o, struct hs_error *err)
{
    char path[4096];
    FILE *f = out_open_staged(o, "table.md", path, sizeof path, err);
    if (!f) return err ? err->status : HS_EINTERNAL;
    if (print_table(o, f) != 0) {
        fclose(f);
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    return out_close_staged(f, path, err);
}

/* ---- run.cfg ------------------------------------------------------------------------------------- */

int out_record(struct out *o, const char *resolved_scene_text, const char *version, const char *gitrev,
               struct hs_error *err)
{
    if (!o) return hs_fail(err, HS_EINTERNAL, "", 0, "", "out_record without a run");
    char path[4096];
    FILE *f = out_open_staged(o, "run.cfg", path, sizeof path, err);
    if (!f) return err ? err->status : HS_EINTERNAL;
    /* '#' starts a comment in libconfig, so run.cfg stays a loadable scene. */
    fprintf(f, "# handsim %s (git %s)\n", version && version[0] ? version : "unknown",
            gitrev && gitrev[0] ? gitrev : "unknown");
    fprintf(f, "# experiment %s, resolved scene (every include expanded)\n", o->experiment);
    const char *text = resolved_scene_text ? resolved_scene_text : "";
    size_t len = strlen(text);
    fputs(text, f);
    if (len && text[len - 1] != '\n') fputc('\n', f);
    return out_close_staged(f, path, err);
}
