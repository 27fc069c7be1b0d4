/* scene_include.c: @include expansion with a search path and a line map (scene_include.h). */
#include "scene_include.h"
#include "fsutil.h"
#include <errno.h>
#include <limits.h>
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* libconfig's own limit on nested includes (scanctx.c, MAX_INCLUDE_DEPTH) */
#define INCLUDE_DEPTH_MAX 10
#define SCENE_TEXT_MAX ((size_t)1 << 26)

static int append(struct scene_text *t, const char *s, size_t n)
{
    size_t need = t->len + n + 1;
    if (need > SCENE_TEXT_MAX) return -1;
    if (need > t->cap) {
        size_t nc = t->cap ? t->cap : 1 << 14;
        while (nc < need) nc *= 2;
        char *b = realloc(t->text, nc);
        if (!b) return -1;
        t->text = b, t->cap = nc;
    }
    memcpy(t->text + t->len, s, n);
    t->len += n;
    t->text[t->len] = '\0';
    return 0;
}

static int add_seg(struct scene_text *t, int start, int line0, int file)
{
    if (t->nseg && t->seg[t->nseg - 1].start == start) t->nseg--; /* an empty segment: replaced */
    if (t->nseg == t->segcap) {
        int nc = t->segcap ? 2 * t->segcap : 16;
        struct scene_seg *s = realloc(t->seg, (size_t)nc * sizeof *s);
        if (!s) return -1;
        t->seg = s, t->segcap = nc;
    }
    t->seg[t->nseg].start = start, t->seg[t->nseg].line0 = line0, t->seg[t->nseg].file = file;
    t->nseg++;
    return 0;
}

static int add_file(struct scene_text *t, const char *path)
{
    char **f = realloc(t->files, (size_t)(t->nfiles + 1) * sizeof *f);
    if (!f) return -1;
    t->files = f;
    if (!(t->files[t->nfiles] = strdup(path))) return -1;
    return t->nfiles++;
}

char *scene_read_file(const char *path, size_t *len) { return fs_read_file_upto(path, SCENE_TEXT_MAX, len); }

static void dir_of(const char *path, char *out, size_t n)
{
    const char *sl = strrchr(path, '/');
    if (sl) snprintf(out, n, "%.*s", (int)(sl - path), path);
    else snprintf(out, n, ".");
}

struct ctx {
    struct scene_text *t;
    char topdir[PATH_MAX];
    const char *data_dir;
    int line; /* lines of expanded text so far */
    struct hs_error *err;
};

/* Find name for the file `from`: the first candidate that is a regular, readable file. */
static int resolve(struct ctx *c, const char *from, int at, const char *name, char *found, size_t n)
{
    char cand[4][PATH_MAX + 16], fromdir[PATH_MAX];
    int nc = 0;
    dir_of(from, fromdir, sizeof fromdir);
    if (name[0] == '/') snprintf(cand[nc++], sizeof cand[0], "%.*s", PATH_MAX, name);
    else {
        snprintf(cand[nc++], sizeof cand[0], "%.*s/%.*s", PATH_MAX / 2, c->topdir, PATH_MAX / 2, name);
        if (strcmp(fromdir, c->topdir))
            snprintf(cand[nc++], sizeof cand[0], "%.*s/%.*s", PATH_MAX / 2, fromdir, PATH_MAX / 2, name);
        if (c->data_dir && c->data_dir[0])
            snprintf(cand[nc++], sizeof cand[0], "%.*s/scenes/%.*s", PATH_MAX / 2, c->data_dir, PATH_MAX / 2, name);
    }
    char looked[4 * (PATH_MAX + 24)] = "";
    size_t ll = 0;
    for (int i = 0; i < nc; i++) {
        struct stat st;
        int there = stat(cand[i], &st) == 0;
        if (there && S_ISDIR(st.st_mode))
            return hs_fail(c->err, HS_EINPUT, from, at, "@include", "'%s' is a folder (%s), not a scene file", name,
                           cand[i]);
        if (there && S_ISREG(st.st_mode)) {
            FILE *f = fopen(cand[i], "rb");
            if (f) {
                fclose(f);
                size_t k = strlen(cand[i]);
                if (k >= n) return hs_fail(c->err, HS_EINPUT, from, at, "@include", "path too long: %s", cand[i]);
                memcpy(found, cand[i], k + 1);
                return HS_OK;
            }
        }
        ll += (size_t)snprintf(looked + ll, sizeof looked - ll, "%s%s", i ? ", " : "", cand[i]);
        if (ll >= sizeof looked) ll = sizeof looked - 1;
    }
    return hs_fail(c->err, HS_EINPUT, from, at, "@include", "cannot open '%s' (looked for %s: %s)", name, looked,
                   strerror(ENOENT));
}

static int expand(struct ctx *c, const char *path, const char *text, size_t len, int depth)
{
    int fi = add_file(c->t, path);
    if (fi < 0) return hs_fail(c->err, HS_EINTERNAL, path, 0, "", "out of memory");
    if (add_seg(c->t, c->line + 1, 1, fi)) return hs_fail(c->err, HS_EINTERNAL, path, 0, "", "out of memory");
    /* a UTF-8 byte-order mark (an editor's "UTF-8 with BOM") is no part of the first line */
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) text += 3, len -= 3;
    int line = 0, in_comment = 0;
    for (const char *l = text, *end = text + len; l < end;) {
        const char *eol = memchr(l, '\n', (size_t)(end - l));
        size_t n = eol ? (size_t)(eol - l) + 1 : (size_t)(end - l);
        const char *this_line = l;
        l += n;
        line++;
        /* Is this line an @include (outside a block comment)? */
        const char *p = this_line, *e = this_line + n, *q = NULL;
        int is_include = 0;
        if (in_comment) {
            const char *close = NULL;
            for (const char *k = p; k + 1 < e; k++)
                if (k[0] == '*' && k[1] == '/') {
                    close = k;
                    break;
                }
            if (close) {
                in_comment = 0;
                p = close + 2;
            } else p = e;
        }
        while (p < e && (*p == ' ' || *p == '\t')) p++;
        if (e - p >= 2 && p[0] == '/' && p[1] == '*') {
            int closed = 0;
            for (const char *k = p + 2; k + 1 < e; k++)
                if (k[0] == '*' && k[1] == '/') {
                    closed = 1;
                    break;
                }
            if (!closed) in_comment = 1;
        } else if (e - p > 8 && strncmp(p, "@include", 8) == 0) {
            p += 8;
            while (p < e && (*p == ' ' || *p == '\t')) p++;
            if (p < e && *p == '"') q = memchr(p + 1, '"', (size_t)(e - p - 1));
            is_include = q != NULL; /* malformed: left for libconfig's parser to report with its line */
        }
        if (!is_include) {
            if (append(c->t, this_line, n)) return hs_fail(c->err, HS_EINPUT, path, line, "", "scene text too large");
            if (this_line[n - 1] == '\n') c->line++;
            else if (append(c->t, "\n", 1) == 0) c->line++;
            continue;
        }
        char name[PATH_MAX], found[PATH_MAX + 16];
        snprintf(name, sizeof name, "%.*s", (int)(q - p - 1), p + 1);
        int rc = resolve(c, path, line, name, found, sizeof found);
        if (rc) return rc;
        if (depth + 1 >= INCLUDE_DEPTH_MAX)
            return hs_fail(c->err, HS_EINPUT, path, line, "@include",
                           "includes nested more than %d deep (an include loop?)", INCLUDE_DEPTH_MAX);
        size_t ilen = 0;
        char *itext = scene_read_file(found, &ilen);
        if (!itext)
            return hs_fail(c->err, HS_EINPUT, path, line, "@include", "cannot read '%s' (%s: %s)", name, found,
                           strerror(errno));
        if (memchr(itext, 0, ilen)) {
            free(itext);
            return hs_fail(c->err, HS_EINPUT, found, 0, "", "binary data (NUL byte): not a scene file");
        }
        rc = expand(c, found, itext, ilen, depth + 1);
        free(itext);
        if (rc) return rc;
        /* back in this file, at the next line */
        if (add_seg(c->t, c->line + 1, line + 1, fi))
            return hs_fail(c->err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    return HS_OK;
}

int scene_expand(const char *path, const char *text, size_t len, const char *data_dir, struct scene_text *out,
                 struct hs_error *err)
{
    memset(out, 0, sizeof *out);
    struct ctx c = {.t = out, .data_dir = data_dir, .err = err};
    dir_of(path, c.topdir, sizeof c.topdir);
    char *own = NULL;
    if (!text) {
        if (!(own = scene_read_file(path, &len)))
            return hs_fail(err, HS_EINPUT, path, 0, "", "cannot read the scene file (%s)", strerror(errno));
        text = own;
    }
    int rc = append(out, "", 0) ? hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory")
                                : expand(&c, path, text, len, 0);
    free(own);
    if (rc) scene_text_free(out);
    return rc;
}

void scene_text_free(struct scene_text *t)
{
    for (int i = 0; i < t->nfiles; i++) free(t->files[i]);
    free(t->files);
    free(t->seg);
    free(t->text);
    memset(t, 0, sizeof *t);
}

void scene_text_where(const struct scene_text *t, int line, const char **file, int *file_line)
{
    *file = t->nfiles ? t->files[0] : "";
    *file_line = line > 0 ? line : 0;
    if (line <= 0 || !t->nseg) return;
    int k = 0;
    for (int i = 0; i < t->nseg; i++)
        if (t->seg[i].start <= line) k = i;
    *file = t->files[t->seg[k].file];
    *file_line = t->seg[k].line0 + (line - t->seg[k].start);
}

/* scene_mixed_array_hint (scene_include.h): libconfig's arrays hold scalars only (no nesting), all
 * integers or all floats. */
int scene_mixed_array_hint(const char *text, int line, char *key, size_t nkey, char *fix, size_t nfix)
{
    const char *end = text;
    for (int l = 1; *end && l <= line; end++)
        if (*end == '\n') l++;
    /* libconfig's arrays hold scalars only (no nesting): the last '[' up to that line's end opens it */
    const char *open = NULL;
    for (const char *p = end; p > text && !open; p--)
        if (p[-1] == '[') open = p - 1;
    if (!open) return -1;
    const char *k = open;
    while (k > text && (k[-1] == ' ' || k[-1] == '\t' || k[-1] == '\n' || k[-1] == '=' || k[-1] == ':')) k--;
    const char *k0 = k;
    while (k0 > text && (isalnum((unsigned char)k0[-1]) || k0[-1] == '_' || k0[-1] == '-' || k0[-1] == '*')) k0--;
    if (k0 == k) return -1;
    snprintf(key, nkey, "%.*s", (int)(k - k0), k0);
    /* the first element written as a whole number: digits (a sign before them), no '.', 'e' or 'x' */
    for (const char *p = open + 1; *p && *p != ']';) {
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == ',') p++;
        const char *q = p;
        while (*q && *q != ',' && *q != ']' && *q != ' ' && *q != '\t' && *q != '\n' && *q != '\r') q++;
        int whole = q > p, digits = 0;
        for (const char *c = p; c < q; c++) {
            if (isdigit((unsigned char)*c)) digits = 1;
            else if (!(c == p && (*c == '-' || *c == '+'))) whole = 0;
        }
        if (whole && digits) {
            snprintf(fix, nfix,
                     "an array holds numbers of one kind, and this one mixes decimals with whole numbers: "
                     "write %.*s.0 for %.*s (every element with a decimal point)",
                     (int)(q - p), p, (int)(q - p), p);
            return 0;
        }
        p = q > p ? q : p + 1;
    }
    return -1;
}
