/* table.c: the tab-separated table reader and its write-back (see table.h for the format). A loaded
 * table keeps the bytes it was read from, so that table_write reproduces them exactly except the
 * rows whose cells table_set changed: comments, blank lines, column order, line endings and the
 * number formatting of every untouched cell stay as the file had them. */
#include "table.h"
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void table_free(struct table *t)
{
    if (!t) return;
    for (int i = 0; i < t->ncols; i++) free(t->cols[i]);
    for (int i = 0; i < t->nrows * t->ncols; i++) free(t->cells[i]);
    free(t->cols);
    free(t->cells);
    free(t->line);
    free(t->edited);
    free(t->src);
    free(t);
}

/* Split line in place at tabs; returns the count, fills at most max pointers. */
static int split_tabs(char *s, char **fields, int max)
{
    int n = 0;
    for (;;) {
        char *tab = strchr(s, '\t');
        if (n < max) fields[n] = s;
        n++;
        if (!tab) break;
        *tab = '\0';
        s = tab + 1;
    }
    return n;
}

static char *dupstr(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* The table held in memory in place of one file (table_memory_set); path "" = none. */
static _Thread_local struct {
    char path[1024];
    const char *text;
    size_t len;
} memory; /* per thread: a test's table replaces a file for its own loads only */

void table_memory_set(const char *path, const char *text, size_t len)
{
    snprintf(memory.path, sizeof memory.path, "%s", path && text ? path : "");
    memory.text = text;
    memory.len = len;
}

/* The parser behind both entries: f is the file or the memory buffer opened as a stream (fmemopen),
 * so a table reads line for line the same, with the same line numbers and messages, either way.
 * Closes f. */
static int load_stream(FILE *f, const char *path, unsigned options, struct table **out, struct hs_error *err)
{
    struct table *t = calloc(1, sizeof *t);
    if (!t) {
        fclose(f);
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    snprintf(t->path, sizeof t->path, "%s", path);
    char *buf = NULL;
    size_t cap = 0;
    ssize_t len;
    int lineno = 0, rc = HS_OK, rowcap = 0;
    size_t srccap = 0;
    const int MAXF = options & TABLE_WIDE ? TABLE_MAX_COLUMNS_WIDE : TABLE_MAX_COLUMNS;
    char *fields[TABLE_MAX_COLUMNS_WIDE];
    while ((len = getline(&buf, &cap, f)) >= 0) {
        lineno++;
        if (memchr(buf, '\0', (size_t)len)) {
            rc = hs_fail(err, HS_EINPUT, path, lineno, "", "binary data (NUL byte): not a text table");
            goto done;
        }
        /* the line as read, newline included, for table_write */
        if (t->srclen + (size_t)len + 1 > srccap) {
            size_t nc = srccap ? srccap : 4096;
            while (nc < t->srclen + (size_t)len + 1) nc *= 2;
            char *ns = realloc(t->src, nc);
            if (!ns) {
                rc = hs_fail(err, HS_EINTERNAL, path, lineno, "", "out of memory");
                goto done;
            }
            t->src = ns;
            srccap = nc;
        }
        memcpy(t->src + t->srclen, buf, (size_t)len);
        t->srclen += (size_t)len;
        t->src[t->srclen] = '\0';
        while (len > 0 && (buf[len - 1] == '\n' || buf[len - 1] == '\r')) buf[--len] = '\0';
        /* a UTF-8 byte-order mark (a spreadsheet's "UTF-8" export) is no part of the first column's name */
        if (lineno == 1 && len >= 3 && memcmp(buf, "\xEF\xBB\xBF", 3) == 0)
            memmove(buf, buf + 3, (size_t)(len -= 3) + 1);
        if (len == 0 || buf[0] == '#') continue;
        int n = split_tabs(buf, fields, MAXF);
        if (n > MAXF) {
            rc = hs_fail(err, HS_EINPUT, path, lineno, "", "more than %d columns", MAXF);
            goto done;
        }
        if (!t->cols) {
            t->cols = calloc((size_t)n, sizeof *t->cols);
            if (!t->cols) {
                rc = hs_fail(err, HS_EINTERNAL, path, lineno, "", "out of memory");
                goto done;
            }
            t->ncols = n;
            for (int i = 0; i < n; i++) {
                if (!fields[i][0]) {
                    rc = hs_fail(err, HS_EINPUT, path, lineno, "", "empty column name in header (column %d)", i + 1);
                    goto done;
                }
                for (int k = 0; k < i && !(options & TABLE_REPEATED_COLUMNS); k++)
                    if (strcmp(t->cols[k], fields[i]) == 0) {
                        rc = hs_fail(err, HS_EINPUT, path, lineno, fields[i], "duplicate column");
                        goto done;
                    }
                t->cols[i] = dupstr(fields[i]);
            }
            continue;
        }
        if (n != t->ncols) {
            rc = hs_fail(err, HS_EINPUT, path, lineno, "",
                         "%d cells, the header has %d columns (cells are separated by one tab)", n, t->ncols);
            goto done;
        }
        if (t->nrows == rowcap) {
            rowcap = rowcap ? 2 * rowcap : 16;
            char **c = realloc(t->cells, (size_t)rowcap * (size_t)t->ncols * sizeof *c);
            int *l = realloc(t->line, (size_t)rowcap * sizeof *l);
            if (c) t->cells = c;
            if (l) t->line = l;
            if (!c || !l) {
                rc = hs_fail(err, HS_EINTERNAL, path, lineno, "", "out of memory");
                goto done;
            }
        }
        for (int i = 0; i < n; i++) t->cells[t->nrows * t->ncols + i] = dupstr(fields[i]);
        t->line[t->nrows] = lineno;
        t->nrows++;
    }
    if (ferror(f)) rc = hs_fail(err, HS_EINPUT, path, lineno, "", "read error");
    else if (!t->cols)
        rc = hs_fail(err, HS_EINPUT, path, lineno, "", "no header line: the file is empty or only comments");
done:
    free(buf);
    fclose(f);
    if (rc != HS_OK) {
        table_free(t);
        return rc;
    }
    *out = t;
    return HS_OK;
}

static int load_text(const char *text, size_t len, const char *path, unsigned options, struct table **out,
                     struct hs_error *err)
{
    *out = NULL;
    /* "r" never writes the buffer (the cast through uintptr_t only drops const for fmemopen's
     * signature); a zero-length buffer reads as an empty file. */
    char empty[1] = ""; /* the stream is closed before this returns */
    FILE *f = len ? fmemopen((void *)(uintptr_t)text, len, "r") : fmemopen(empty, 0, "r");
    if (!f) return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot read the table from memory: %s", strerror(errno));
    return load_stream(f, path, options, out, err);
}

int table_load_text(const char *text, size_t len, const char *path, struct table **out, struct hs_error *err)
{
    return load_text(text, len, path, 0, out, err);
}

int table_load_opt(const char *path, unsigned options, struct table **out, struct hs_error *err)
{
    *out = NULL;
    if (memory.path[0] && strcmp(path, memory.path) == 0)
        return load_text(memory.text, memory.len, path, options, out, err);
    FILE *f = fopen(path, "rb");
    if (!f) return hs_fail(err, HS_EINPUT, path, 0, "", "cannot open: %s", strerror(errno));
    return load_stream(f, path, options, out, err);
}

int table_load(const char *path, struct table **out, struct hs_error *err) { return table_load_opt(path, 0, out, err); }

int table_col(const struct table *t, const char *name, struct hs_error *err)
{
    for (int i = 0; i < t->ncols; i++)
        if (strcmp(t->cols[i], name) == 0) return i;
    hs_fail(err, HS_EINPUT, t->path, 0, name, "missing column");
    return -1;
}

int table_col_last(const struct table *t, const char *name, struct hs_error *err)
{
    for (int i = t->ncols - 1; i >= 0; i--)
        if (strcmp(t->cols[i], name) == 0) return i;
    hs_fail(err, HS_EINPUT, t->path, 0, name, "missing column");
    return -1;
}

int table_find(const struct table *t, int col, const char *value)
{
    for (int r = 0; r < t->nrows; r++)
        if (strcmp(table_cell(t, r, col), value) == 0) return r;
    return -1;
}

const char *table_cell(const struct table *t, int row, int col) { return t->cells[row * t->ncols + col]; }

int table_double(const struct table *t, int row, int col, double *out, struct hs_error *err)
{
    const char *s = table_cell(t, row, col);
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (!s[0]) return hs_fail(err, HS_EINPUT, t->path, t->line[row], t->cols[col], "empty cell (expected a number)");
    if (*end || errno == ERANGE || !isfinite(v))
        return hs_fail(err, HS_EINPUT, t->path, t->line[row], t->cols[col], "'%s' is not a finite number", s);
    if (fabs(v) > TABLE_MAX_MAGNITUDE)
        return hs_fail(err, HS_EINPUT, t->path, t->line[row], t->cols[col],
                       "%g is beyond any physical value of a hand's data (at most %g in the tables' units)", v,
                       TABLE_MAX_MAGNITUDE);
    *out = v;
    return HS_OK;
}

int table_double_or(const struct table *t, int row, int col, double dflt, double *out, struct hs_error *err)
{
    if (!table_cell(t, row, col)[0]) {
        *out = dflt;
        return HS_OK;
    }
    return table_double(t, row, col, out, err);
}

int table_set(struct table *t, int row, int col, const char *text, struct hs_error *err)
{
    if (!t->edited && !(t->edited = calloc((size_t)t->nrows * (size_t)t->ncols, 1)))
        return hs_fail(err, HS_EINTERNAL, t->path, 0, "", "out of memory");
    char *d = dupstr(text);
    if (!d) return hs_fail(err, HS_EINTERNAL, t->path, 0, "", "out of memory");
    free(t->cells[row * t->ncols + col]);
    t->cells[row * t->ncols + col] = d;
    t->edited[row * t->ncols + col] = 1;
    return HS_OK;
}

int table_write(const struct table *t, FILE *f)
{
    int row = 0, lineno = 0;
    for (size_t at = 0; at < t->srclen;) {
        const char *line = t->src + at, *eol = memchr(line, '\n', t->srclen - at);
        size_t n = eol ? (size_t)(eol - line) : t->srclen - at; /* without the newline */
        lineno++;
        at += n + (eol != NULL);
        int is_row = row < t->nrows && t->line[row] == lineno, any = 0;
        for (int i = 0; is_row && t->edited && i < t->ncols; i++) any |= t->edited[row * t->ncols + i];
        if (is_row) row++;
        if (!any) {
            fwrite(line, 1, n + (eol != NULL), f);
            continue;
        }
        /* the cells (their trailing CRs were stripped on reading) and after them the CRs as they were,
         * but one less on a last line without a newline: what the sweep's former editor of the text
         * wrote, which this one replaces byte for byte */
        for (int i = 0; i < t->ncols; i++) {
            if (i) fputc('\t', f);
            fputs(table_cell(t, row - 1, i), f);
        }
        size_t crs = 0;
        while (crs < n && line[n - 1 - crs] == '\r') crs++;
        if (!eol && crs) crs--;
        for (size_t k = 0; k < crs; k++) fputc('\r', f);
        if (eol) fputc('\n', f);
    }
    return ferror(f) ? -1 : 0;
}
