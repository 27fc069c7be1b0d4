/* out_files.c: the files of a run's staging folder (output_internal.h): their paths, each registered
 * with the signal cleanup (out_cleanup.c) before it is created, their opening and closing, the
 * trajectories' bookkeeping (traj.c does the rest), and the small helpers the output files share. */
#include "output.h"
#include "output_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

/* ---- small helpers (output_internal.h) -------------------------------------------------------- */

char *out_dup_printf(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0) return NULL;
    char *s = malloc((size_t)n + 1);
    if (!s) return NULL;
    va_start(ap, fmt);
    vsnprintf(s, (size_t)n + 1, fmt, ap);
    va_end(ap);
    return s;
}

/* A field of results.tsv or a name in table.md: no tab, no line break, no other control
 * character (they would split or garble a row). */
int out_is_clean_field(const char *s)
{
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        if (*c < 0x20 || *c == 0x7f) return 0;
    return 1;
}
/* FNV-1a, 64 bit (Fowler, Noll, Vo): the stamp's record of the results.tsv it was written with,
 * so that a file truncated, edited or replaced afterwards is told from the run's own. */
uint64_t out_fnv1a64(const char *s, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t i = 0; i < n; i++) h = (h ^ (unsigned char)s[i]) * 0x100000001b3ULL;
    return h;
}

/* Whole regular file (not a link) into a malloc'd NUL-terminated buffer; NULL otherwise. */
char *out_read_regular(const char *path, size_t *len)
{
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return NULL;
    struct stat st;
    char *buf = NULL;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size < (1 << 28) &&
        (buf = malloc((size_t)st.st_size + 1)) != NULL) {
        size_t n = 0;
        ssize_t got;
        while (n < (size_t)st.st_size && (got = read(fd, buf + n, (size_t)st.st_size - n)) > 0) n += (size_t)got;
        buf[n] = '\0';
        if (len) *len = n;
    }
    close(fd);
    return buf;
}

/* Index of s in list[0..n), or -1. */
int out_find_name(const char *const *list, int n, const char *s)
{
    for (int i = 0; i < n; i++)
        if (strcmp(list[i], s) == 0) return i;
    return -1;
}
/* ---- files in the staging folder --------------------------------------------------------------- */

const char *out_final_path(const struct out *o, const char *name, char *buf, size_t n)
{
    snprintf(buf, n, "%s/%s", o ? o->dir : "", name);
    return buf;
}

int out_stage_file(struct out *o, const char *name, char *path, size_t n, struct hs_error *err)
{
    if ((size_t)snprintf(path, n, "%s/%s", o->staging, name) >= n)
        return hs_fail(err, HS_EINTERNAL, o->staging, 0, "", "path too long for %s", name);
    if (out_cleanup_add(o, path) != 0) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    return 0;
}

/* A path component list inside staging: relative, no "." or ".." component, no empty component,
 * no control character. */
static int is_safe_relative(const char *name)
{
    if (!name || !name[0] || name[0] == '/' || !out_is_clean_field(name)) return 0;
    const char *c = name;
    while (*c) {
        const char *end = strchr(c, '/');
        size_t len = end ? (size_t)(end - c) : strlen(c);
        if (len == 0 || (len == 1 && c[0] == '.') || (len == 2 && c[0] == '.' && c[1] == '.')) return 0;
        c += len;
        if (*c == '/') c++;
        if (end && !*c) return 0; /* trailing slash */
    }
    return 1;
}

const char *out_path(struct out *o, const char *name, char *buf, size_t n)
{
    if (!o || !buf || n == 0 || !is_safe_relative(name)) return NULL;
    if ((size_t)snprintf(buf, n, "%s/%s", o->staging, name) >= n) return NULL;
    /* Subfolders of name: created (registered first, so the handler removes them). */
    size_t base = strlen(o->staging) + 1;
    for (char *c = buf + base; *c; c++) {
        if (*c != '/') continue;
        *c = '\0';
        int bad = out_cleanup_add(o, buf) != 0 || (mkdir(buf, 0777) != 0 && errno != EEXIST);
        *c = '/';
        if (bad) return NULL;
    }
    char tmp[4096];
    if ((size_t)snprintf(tmp, sizeof tmp, "%s.tmp", buf) >= sizeof tmp || out_cleanup_add(o, buf) != 0 ||
        out_cleanup_add(o, tmp) != 0)
        return NULL;
    return buf;
}

FILE *out_open_staged(struct out *o, const char *name, char *path, size_t n, struct hs_error *err)
{
    if (out_stage_file(o, name, path, n, err)) return NULL;
    FILE *f = fopen(path, "w");
    if (!f) hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot create: %s", strerror(errno));
    return f;
}

/* Close f, reporting any write error that happened on the way. */
int out_close_staged(FILE *f, const char *path, struct hs_error *err)
{
    int bad = ferror(f);
    int e = errno;
    if (fclose(f) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    return bad ? hs_fail(err, HS_EINTERNAL, path, 0, "", "write failed: %s", strerror(e)) : 0;
}

/* ---- trajectory bookkeeping (traj.c does the rest) ------------------------------------------------ */

int out_claim_traj(struct out *o, const char *case_name, struct out **link, struct hs_error *err)
{
    char where[1024];
    out_final_path(o, "trajectory.csv", where, sizeof where);
    if (out_find_name((const char *const *)o->traj_cases, o->ntraj_cases, case_name) >= 0)
        return hs_fail(err, HS_EINPUT, where, 0, "", "case '%s' already has a trajectory in this run", case_name);
    if (o->ntraj_cases == o->cap_traj_cases) {
        int cap = o->cap_traj_cases ? 2 * o->cap_traj_cases : 8;
        char **p = realloc(o->traj_cases, (size_t)cap * sizeof *p);
        if (!p) return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
        o->traj_cases = p;
        o->cap_traj_cases = cap;
    }
    if (o->nopen == o->cap_open) {
        int cap = o->cap_open ? 2 * o->cap_open : 8;
        struct out ***p = realloc(o->open_links, (size_t)cap * sizeof *p);
        if (!p) return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
        o->open_links = p;
        o->cap_open = cap;
    }
    char *c = strdup(case_name);
    if (!c) return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
    o->traj_cases[o->ntraj_cases++] = c;
    o->open_links[o->nopen++] = link;
    return 0;
}

void out_release_traj(struct out *o, struct out **link)
{
    for (int i = 0; i < o->nopen; i++)
        if (o->open_links[i] == link) {
            o->open_links[i] = o->open_links[--o->nopen];
            return;
        }
}
