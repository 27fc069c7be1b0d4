/* excitation.c: excitation files (CSV or OpenSim storage) -> struct excitation (see excitation.h).
 * What other programs write is read as they write it: a UTF-8 byte-order mark at the start (Excel's
 * "CSV UTF-8") is skipped, and OpenSim 4's column labels, the component path "/forceset/FDS", name the
 * muscle FDS as OpenSim 3's plain "FDS" does. */
#include "excitation.h"
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_CELLS (MUS_COUNT + 1)

/* Split line (modified in place) at any of seps; runs of separators count as one when collapse is set
 * (OpenSim pads with spaces), not for CSV (an empty cell is an error there). Returns the cell count, or
 * MAX_CELLS + 1 when there are too many. */
static int split(char *line, const char *seps, int collapse, char *cell[MAX_CELLS])
{
    int n = 0;
    char *p = line;
    line[strcspn(line, "\r\n")] = 0;
    for (;;) {
        if (collapse) p += strspn(p, seps);
        if (!*p && (collapse || n == 0)) break;
        if (n == MAX_CELLS) return MAX_CELLS + 1;
        cell[n++] = p;
        p += strcspn(p, seps);
        if (!*p) break;
        *p++ = 0;
    }
    for (int i = 0; i < n; i++) { /* trim spaces around CSV cells */
        while (*cell[i] == ' ') cell[i]++;
        char *e = cell[i] + strlen(cell[i]);
        while (e > cell[i] && e[-1] == ' ') *--e = 0;
    }
    return n;
}

/* Drop a UTF-8 byte-order mark at the start of line (the first line of a file); its length then. */
static ssize_t skip_bom(char *line, ssize_t len)
{
    if (len >= 3 && memcmp(line, "\xEF\xBB\xBF", 3) == 0) {
        memmove(line, line + 3, (size_t)len - 2); /* with the NUL */
        return len - 3;
    }
    return len;
}

/* The muscle a column label names: "FDS", or OpenSim 4's "/forceset/FDS"; -1 when none. */
static int muscle_of_label(const char *label)
{
    static const char prefix[] = "/forceset/";
    if (strncmp(label, prefix, sizeof prefix - 1) == 0) label += sizeof prefix - 1;
    return hs_muscle_from_abbr(label);
}

static int parse_num(const char *s, double *out)
{
    char *end;
    *out = strtod(s, &end);
    return *s && !*end && isfinite(*out);
}

static int fail(struct hs_error *err, const char *path, int line, const char *key, const char *msg, const char *what)
{
    return hs_fail(err, HS_EINPUT, path, line, key, "%s%s", msg, what ? what : "");
}

/* The reader behind both entries: f is the file or the memory buffer (fmemopen); closes f. */
static int load_stream(FILE *f, const char *path, double act_max, struct excitation *out, struct hs_error *err)
{
    /* one pass to tell the format: OpenSim storage has an "endheader" line */
    char *line = NULL;
    size_t cap = 0;
    int sto = 0, first = 1;
    ssize_t got;
    while ((got = getline(&line, &cap, f)) > 0) {
        if (first) skip_bom(line, got), first = 0;
        line[strcspn(line, "\r\n")] = 0;
        if (strcmp(line, "endheader") == 0) {
            sto = 1;
            break;
        }
    }
    rewind(f);
    const char *seps = sto ? " \t" : ",\t";
    int lineno = 0, in_header = sto, have_cols = 0, rc = HS_OK;
    size_t rows_cap = 0;
    char *cell[MAX_CELLS];
    ssize_t len;
    while ((len = getline(&line, &cap, f)) > 0) {
        lineno++;
        if (lineno == 1) len = skip_bom(line, len);
        if ((size_t)len != strlen(line)) {
            rc = fail(err, path, lineno, "", "a NUL byte: not a text file", NULL);
            break;
        }
        if (in_header) {
            line[strcspn(line, "\r\n")] = 0;
            if (strcmp(line, "endheader") == 0) in_header = 0;
            continue;
        }
        if (line[0] == '#' || line[strspn(line, " \t\r\n")] == 0) continue;
        int n = split(line, seps, sto, cell);
        if (n > MAX_CELLS) {
            rc = fail(err, path, lineno, "", "more columns than there are muscles", NULL);
            break;
        }
        if (!have_cols) {
            if (n < 2 || (strcmp(cell[0], "time") && strcmp(cell[0], "time_s"))) {
                rc = fail(err, path, lineno, n ? cell[0] : "",
                          "the first column must be time (s), then one column per "
                          "muscle (FDP, FDS, ... DI1t)",
                          NULL);
                break;
            }
            for (int c = 1; c < n && !rc; c++) {
                int m = muscle_of_label(cell[c]);
                if (m < 0)
                    rc = fail(err, path, lineno, cell[c],
                              "is not a muscle (FDP FDS EI EDC PI1 DI1p FPL FPB EPL "
                              "EPB APL APB AdPo AdPt DI1t, or OpenSim 4's /forceset/FDS ...)",
                              NULL);
                for (int k = 1; k < c && !rc; k++)
                    if (out->muscle[k - 1] == m) rc = fail(err, path, lineno, cell[c], "appears twice", NULL);
                out->muscle[c - 1] = m;
            }
            if (rc) break;
            out->ncols = n - 1;
            have_cols = 1;
            continue;
        }
        if (n != out->ncols + 1) {
            char what[64];
            snprintf(what, sizeof what, " (%d cells, the header has %d)", n, out->ncols + 1);
            rc = fail(err, path, lineno, "", "wrong number of cells", what);
            break;
        }
        if ((size_t)out->nrows == rows_cap) {
            rows_cap = rows_cap ? 2 * rows_cap : 256;
            double *t = realloc(out->t_s, rows_cap * sizeof *t);
            if (t) out->t_s = t;
            double *a = realloc(out->alpha, rows_cap * out->ncols * sizeof *a);
            if (a) out->alpha = a;
            if (!t || !a) {
                rc = hs_fail(err, HS_EINTERNAL, path, lineno, "", "out of memory");
                break;
            }
        }
        double t;
        if (!parse_num(cell[0], &t)) {
            rc = fail(err, path, lineno, "time", "not a finite number: ", cell[0]);
            break;
        }
        if (out->nrows && !(t > out->t_s[out->nrows - 1])) {
            char what[96];
            snprintf(what, sizeof what, " (%g s after %g s)", t, out->t_s[out->nrows - 1]);
            rc = fail(err, path, lineno, "time", "times must increase from row to row", what);
            break;
        }
        out->t_s[out->nrows] = t;
        for (int c = 0; c < out->ncols && !rc; c++) {
            double v;
            const char *name = hs_muscle_abbr[out->muscle[c]];
            if (!parse_num(cell[c + 1], &v)) {
                rc = fail(err, path, lineno, name, "not a finite number: ", cell[c + 1]);
                break;
            }
            if (v < 0 || v > act_max) {
                rc = hs_fail(err, HS_EINPUT, path, lineno, name,
                             "excitation %g outside 0..%g (fraction of full "
                             "activation, at most the case's bound)",
                             v, act_max);
                break;
            }
            out->alpha[(size_t)out->nrows * out->ncols + c] = v;
        }
        if (rc) break;
        out->nrows++;
    }
    if (!rc && !have_cols) rc = fail(err, path, lineno, "", "no header line (time_s, then muscle names)", NULL);
    if (!rc && out->nrows == 0) rc = fail(err, path, lineno, "", "no rows: at least one sample is needed", NULL);
    free(line);
    fclose(f);
    if (rc) excitation_free(out);
    return rc;
}

int excitation_load(const char *path, double act_max, struct excitation *out, struct hs_error *err)
{
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "r");
    if (!f) return hs_fail(err, HS_EINPUT, path, 0, "", "cannot open the excitation file");
    return load_stream(f, path, act_max, out, err);
}

int excitation_load_text(const char *text, size_t len, const char *path, double act_max, struct excitation *out,
                         struct hs_error *err)
{
    memset(out, 0, sizeof *out);
    /* "r" never writes the buffer (the cast through uintptr_t only drops const for fmemopen's
     * signature); an empty text reads as an empty file */
    char empty[1] = ""; /* load_stream closes the stream before this returns */
    FILE *f = len ? fmemopen((void *)(uintptr_t)text, len, "r") : fmemopen(empty, 0, "r");
    if (!f) return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot read the excitation from memory");
    return load_stream(f, path, act_max, out, err);
}

void excitation_free(struct excitation *e)
{
    free(e->t_s);
    free(e->alpha);
    memset(e, 0, sizeof *e);
}

void excitation_eval(const struct excitation *e, double t_s, double alpha[MUS_COUNT])
{
    if (e->nrows == 0) return;
    int n = e->nrows, lo = 0;
    double w = 0; /* weight of row lo + 1 */
    if (t_s >= e->t_s[n - 1]) lo = n - 1;
    else if (t_s > e->t_s[0]) {
        int hi = n - 1; /* invariant: t[lo] <= t < t[hi] */
        while (hi - lo > 1) {
            int mid = lo + (hi - lo) / 2;
            if (e->t_s[mid] <= t_s) lo = mid;
            else hi = mid;
        }
        w = (t_s - e->t_s[lo]) / (e->t_s[hi] - e->t_s[lo]);
    }
    const double *a0 = e->alpha + (size_t)lo * e->ncols;
    for (int c = 0; c < e->ncols; c++) alpha[e->muscle[c]] = w > 0 ? a0[c] + w * (a0[c + e->ncols] - a0[c]) : a0[c];
}
