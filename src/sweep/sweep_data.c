/* sweep_data.c: a variant's data tables (data:TABLE:ROW:COLUMN targets). The variant's data folder
 * links to the original files and holds its own copy of each table it changes, written through
 * table.c (table_set, table_write), and the checksum of the data a run reads (sweep_data_hash).
 * Contract: the original tables are never written, and every line of a copy that no target names is
 * the original's byte for byte. */
#define _XOPEN_SOURCE 700 /* symlink, scandir */
#include "sweep_internal.h"
#include "estimates.h"
#include "sweep.h"
#include "table.h"
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- applying a value to a data table ------------------------------------------------------- */

/* Apply the target's value to the cells it names in table tb (loaded by table_load; table_write then
 * keeps comments, blank lines and every other cell byte for byte). */
static int data_edit(const struct sweep *sw, const struct sweep_target *t, const struct sweep_value *v,
                     struct table *tb, struct hs_error *err)
{
    /* "=VALUE" names no column to choose the row by (without this, no column matched and the row
     * test read the cell before the first) */
    if (t->row[0] == '=')
        return hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, t), t->line, t->key,
                       "%s: row '%s': COLUMN=VALUE needs the column's name before '='", t->table, t->row);
    /* ROW is the first column's value, or COLUMN=VALUE (muscles.tsv: abbr=FPL) */
    const char *rowval = t->row, *eq = strchr(t->row, '=');
    int keycol = 0, col = -1, matched = 0, rowseen = 0, rc = HS_OK;
    if (eq) {
        keycol = -1;
        for (int i = 0; i < tb->ncols; i++)
            if (strlen(tb->cols[i]) == (size_t)(eq - t->row) && memcmp(tb->cols[i], t->row, (size_t)(eq - t->row)) == 0)
                keycol = i;
        rowval = eq + 1;
        if (keycol < 0)
            return hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, t), t->line, t->key,
                           "%s has no column '%.*s' to choose the row by", t->table,
                           (int)(eq - t->row) < 63 ? (int)(eq - t->row) : 63, t->row);
    }
    if (strcmp(t->col, "*") != 0) {
        for (int i = 1; i < tb->ncols; i++)
            if (strcmp(tb->cols[i], t->col) == 0) col = i;
        if (col < 0)
            return hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, t), t->line, t->key,
                           "%s has no column '%s' (besides its first)", t->table, t->col);
    }
    for (int r = 0; r < tb->nrows && rc == HS_OK; r++) {
        if (strcmp(t->row, "*") != 0 && strcmp(table_cell(tb, r, keycol), rowval) != 0) continue;
        rowseen = 1;
        for (int i = 1; i < tb->ncols && rc == HS_OK; i++) {
            if (col >= 0 && i != col) continue;
            const char *cell = table_cell(tb, r, i);
            char *end = NULL, repl[64];
            double base = 0;
            int isnum = 0;
            if (cell[0] && strlen(cell) < 64) {
                base = strtod(cell, &end);
                isnum = !*end && isfinite(base);
            }
            if (col < 0 && !isnum) continue; /* '*': the numeric cells only (not notes) */
            if (v->type == SWEEP_STR) snprintf(repl, sizeof repl, "%s", v->str);
            else if (v->type == SWEEP_BOOL) snprintf(repl, sizeof repl, "%s", v->num != 0 ? "true" : "false");
            else if (t->op != SWEEP_SET && !isnum) {
                rc = hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, t), t->line, t->key,
                             "%s: row %s, column %d holds '%s', not a number to scale or add to", t->table,
                             table_cell(tb, r, 0), i + 1, cell);
                break;
            } else snprintf(repl, sizeof repl, "%.10g", sweep_target_number(t, v->num, base));
            if ((rc = table_set(tb, r, i, repl, err))) break;
            struct hs_error rerr = {0};
            if (t->op == SWEEP_REST && (rc = est_rest_move(tb, r, base, v->num * t->gain, &rerr))) {
                char why[1400];
                hs_error_format(&rerr, why, sizeof why);
                rc = hs_fail(err, (enum hs_status)rc, SWEEP_TFILE(sw, t), t->line, t->key, "%s", why);
                break;
            }
            matched++;
        }
    }
    if (rc == HS_OK && !rowseen)
        rc = hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, t), t->line, t->key,
                     "%s has no row '%s' (rows are named by their first column, or COLUMN=VALUE)", t->table, t->row);
    else if (rc == HS_OK && !matched)
        rc = hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, t), t->line, t->key,
                     "%s: no numeric cell matches row '%s', column '%s'", t->table, t->row, t->col);
    return rc;
}

/* Make copy a real folder holding links to every entry of orig (unless it already is one). At the
 * root (top = 1) only the data folders are linked, muscles/ and scenes/, and viewer/ (its built
 * template, which a variant's --viewer reads from its data folder): never the repository's out/ or
 * build folders, which may hold the sweep itself (a loop for tools that follow links). */
static int real_dir(const char *copy, const char *orig, int top)
{
    struct stat st;
    if (lstat(copy, &st) == 0 && S_ISDIR(st.st_mode)) return 0;
    if (lstat(copy, &st) == 0 && unlink(copy) != 0) return -1;
    if (mkdir(copy, 0777) != 0) return -1;
    DIR *d = opendir(orig);
    if (!d) return -1;
    struct dirent *e;
    int rc = 0;
    while ((e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        if (top && strcmp(e->d_name, "muscles") != 0 && strcmp(e->d_name, "scenes") != 0 &&
            strcmp(e->d_name, "viewer") != 0)
            continue;
        char a[PATH_MAX], b[PATH_MAX];
        snprintf(a, sizeof a, "%s/%s", orig, e->d_name);
        snprintf(b, sizeof b, "%s/%s", copy, e->d_name);
        if (symlink(a, b) != 0) rc = -1;
    }
    closedir(d);
    return rc;
}

int sweep_data_links(const char *copy_root, const char *orig_root) { return real_dir(copy_root, orig_root, 1); }

/* The variant's copy of table rel inside copy_root: every folder on the way made real (links to
 * the original entries beside it), the file itself rewritten. */
int sweep_data_apply(const struct sweep *sw, const char *copy_root, const char *orig_root, const struct sweep_target *t,
                     const struct sweep_value *v, struct hs_error *err)
{
    char copy[PATH_MAX], orig[PATH_MAX];
    snprintf(copy, sizeof copy, "%s", copy_root);
    snprintf(orig, sizeof orig, "%s", orig_root);
    if (real_dir(copy, orig, 1))
        return hs_fail(err, HS_EINTERNAL, copy, 0, t->key, "cannot make the variant's data folder: %s",
                       strerror(errno));
    char rel[256];
    snprintf(rel, sizeof rel, "%s", t->table);
    for (char *s = rel, *sl; (sl = strchr(s, '/')); s = sl + 1) {
        *sl = '\0';
        size_t lc = strlen(copy), lo = strlen(orig);
        snprintf(copy + lc, sizeof copy - lc, "/%s", s);
        snprintf(orig + lo, sizeof orig - lo, "/%s", s);
        if (real_dir(copy, orig, 0))
            return hs_fail(err, HS_EINTERNAL, copy, 0, t->key, "cannot make the variant's data folder: %s",
                           strerror(errno));
    }
    char file[PATH_MAX + 256];
    snprintf(file, sizeof file, "%s/%s", copy_root, t->table);
    struct table *tb = NULL;
    struct hs_error terr = {0};
    if (table_load(file, &tb, &terr))
        return hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, t), t->line, t->key, "cannot read %s/%s", orig_root, t->table);
    int rc = data_edit(sw, t, v, tb, err);
    char *edited = NULL;
    size_t len = 0;
    FILE *f = rc ? NULL : open_memstream(&edited, &len);
    if (!rc && !f) rc = hs_fail(err, HS_EINTERNAL, SWEEP_TFILE(sw, t), t->line, t->key, "out of memory");
    if (f) {
        int w = table_write(tb, f);
        if (fclose(f) || w) rc = hs_fail(err, HS_EINTERNAL, SWEEP_TFILE(sw, t), t->line, t->key, "out of memory");
    }
    table_free(tb);
    if (!rc && sweep_util_write(file, edited, len))
        rc = hs_fail(err, HS_EINTERNAL, file, 0, t->key, "cannot write: %s", strerror(errno));
    free(edited);
    return rc;
}

/* Dry run of every data target of variant v on the original tables: the paths, rows and columns
 * exist and hold numbers where needed. */
int sweep_check_data(const struct sweep *sw, int v, const char *data_dir, struct hs_error *err)
{
    for (int p = 0; p < sw->nparams; p++)
        for (int t = 0; t < sw->param[p].ntargets; t++) {
            const struct sweep_target *tg = &sw->param[p].target[t];
            if (!tg->is_data) continue;
            char path[PATH_MAX + 256];
            snprintf(path, sizeof path, "%s/%s", data_dir, tg->table);
            struct table *tb = NULL;
            struct hs_error terr = {0};
            if (table_load(path, &tb, &terr)) {
                char msg[1400];
                hs_error_format(&terr, msg, sizeof msg);
                return hs_fail(err, HS_EINPUT, SWEEP_TFILE(sw, tg), tg->line, tg->key, "data table: %s", msg);
            }
            int rc = data_edit(sw, tg, sweep_value_of(sw, v, p), tb, err);
            table_free(tb);
            if (rc) return rc;
        }
    return HS_OK;
}

/* FNV-1a (Fowler, Noll, Vo) over the names and contents of every file under dir, in name order
 * (links followed: a variant's data folder links to the originals). */
static void hash_tree(const char *dir, const char *rel, unsigned long long *h)
{
    struct dirent **names = NULL;
    int n = scandir(dir, &names, NULL, alphasort);
    for (int i = 0; i < n; i++) {
        const char *nm = names[i]->d_name;
        if (nm[0] != '.') {
            char path[PATH_MAX], sub[PATH_MAX];
            snprintf(path, sizeof path, "%s/%s", dir, nm);
            snprintf(sub, sizeof sub, "%s/%s", rel, nm);
            struct stat st;
            if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) hash_tree(path, sub, h);
            else if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) {
                size_t len = 0;
                char *text = fs_read_whole_file(path, &len);
                for (const char *c = sub; *c; c++) *h = (*h ^ (unsigned char)*c) * 0x100000001b3ULL;
                for (size_t k = 0; text && k < len; k++) *h = (*h ^ (unsigned char)text[k]) * 0x100000001b3ULL;
                free(text);
            }
        }
        free(names[i]);
    }
    free(names);
}

/* The checksum of the data a run reads: muscles/ and scenes/hand/ of the data folder. */
unsigned long long sweep_data_hash(const char *data_dir)
{
    unsigned long long h = 0xcbf29ce484222325ULL;
    static const char *const parts[] = {"muscles", "scenes/hand"};
    for (int i = 0; i < 2; i++) {
        char dir[PATH_MAX];
        snprintf(dir, sizeof dir, "%s/%s", data_dir, parts[i]);
        hash_tree(dir, parts[i], &h);
    }
    return h;
}
