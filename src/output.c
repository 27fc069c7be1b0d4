/* output.c: one run's outputs (output.h): the staging folder, results.tsv, table.md, run.cfg, the
 * atomic publication of the folder and the SIGINT/SIGTERM cleanup. Trajectories are in traj.c,
 * the progress bar in progress.c.
 *
 * Publication (out_commit):
 *   1. results.tsv and table.md are written into "<dir>.staging-<pid>" (same parent as dir, so
 *      rename(2) moves it without copying and never crosses a file system);
 *   2. an existing dir is renamed to "<dir>.old-<pid>", the staging folder to dir, and the old
 *      folder is removed recursively. Step 2 runs with SIGINT/SIGTERM blocked, so dir is either the
 *      old outputs or the new ones, never missing because of an interrupt.
 * An existing dir is replaced only if it looks like handsim's: it holds results.tsv or run.cfg (or
 * is empty). Anything else is refused, at out_begin already (before the run spends its time) and
 * again at out_commit, so a typo in -o never deletes a user's folder.
 *
 * Signals: the handler may only call async-signal-safe functions (unlink, rmdir, _exit), so it
 * cannot list a folder. Every path that is created inside the staging folder is therefore
 * registered first (cleanup registry below), and the handler removes exactly those. Files that a
 * caller creates at a path obtained from out_path() are registered by out_path(), together with
 * "<path>.tmp" (png.c writes there first and renames); a file created in staging any other way
 * would make the final rmdir fail and leave the staging folder behind. */
#include "output.h"
#include "output_internal.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

struct result_row {
    char *case_name;
    char *quantity;
    double value;            /* in unit; finite */
    char *unit;
};

struct out {
    char *dir;               /* final folder, without trailing slashes */
    char *staging;           /* "<dir>.staging-<pid>" */
    char *experiment;
    char *title;             /* table.md heading; NULL: the experiment name */
    char *note;              /* table.md text below the table; NULL: none */
    char *body;              /* a runner's own markdown in place of the automatic table; NULL: none */
    struct result_row *rows;
    int nrows, cap_rows;
    char **traj_cases;       /* cases that already have a trajectory ("" for the unnamed one) */
    int ntraj_cases, cap_traj_cases;
    struct traj **open_trajs;   /* begun and not yet ended */
    int nopen, cap_open;
};

/* ---- cleanup registry (the only global state: what the signal handler needs) -------------------
 *
 * STYLE allows globals only for signal handling. The handler receives nothing but the signal
 * number, so the paths it removes must be reachable from a static object. Invariant: the registry
 * is only modified with SIGINT and SIGTERM blocked (signals_block), so the handler never sees a
 * half-grown array or a count ahead of its entries. staging is non-NULL exactly while a run is
 * active and the handlers are installed; one run at a time per process. */
static struct {
    const char *staging;            /* the active run's staging folder; NULL: no run */
    char **paths;                   /* files and folders inside staging, in creation order */
    size_t npaths, cap_paths;
    int installed_int, installed_term;
    struct sigaction old_int, old_term;
} g_cleanup;

/* Async-signal-safe only: unlink every registered path, rmdir them deepest first (creation order
 * reversed: children were registered after their parents), then the staging folder. */
static void on_signal(int sig)
{
    for (size_t i = 0; i < g_cleanup.npaths; i++)
        unlink(g_cleanup.paths[i]);
    for (size_t i = g_cleanup.npaths; i-- > 0;)
        rmdir(g_cleanup.paths[i]);
    if (g_cleanup.staging)
        rmdir(g_cleanup.staging);
    _exit(sig == SIGTERM ? 143 : 130);
}

static void signals_block(sigset_t *old)
{
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    sigprocmask(SIG_BLOCK, &s, old);
}

static void signals_restore(const sigset_t *old)
{
    sigprocmask(SIG_SETMASK, old, NULL);
}

/* Install the handler for sig unless the caller's environment ignores it (nohup, background jobs
 * of a non-interactive shell): an ignored signal stays ignored. */
static int install_one(int sig, struct sigaction *old)
{
    struct sigaction sa;
    if (sigaction(sig, NULL, old) != 0 || old->sa_handler == SIG_IGN)
        return 0;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    return sigaction(sig, &sa, NULL) == 0;
}

/* Call with signals blocked. */
static void cleanup_start(const char *staging)
{
    g_cleanup.staging = staging;
    g_cleanup.npaths = 0;
    g_cleanup.installed_int = install_one(SIGINT, &g_cleanup.old_int);
    g_cleanup.installed_term = install_one(SIGTERM, &g_cleanup.old_term);
}

/* Call with signals blocked: the run is over (published or removed); the handlers go. */
static void cleanup_stop(void)
{
    if (g_cleanup.installed_int)
        sigaction(SIGINT, &g_cleanup.old_int, NULL);
    if (g_cleanup.installed_term)
        sigaction(SIGTERM, &g_cleanup.old_term, NULL);
    g_cleanup.installed_int = g_cleanup.installed_term = 0;
    for (size_t i = 0; i < g_cleanup.npaths; i++)
        free(g_cleanup.paths[i]);
    free(g_cleanup.paths);
    g_cleanup.paths = NULL;
    g_cleanup.npaths = g_cleanup.cap_paths = 0;
    g_cleanup.staging = NULL;
}

/* Register path for removal by the handler; 0 on success, -1 when out of memory. */
static int cleanup_add(const char *path)
{
    sigset_t old;
    int rc = 0;
    char *copy = strdup(path);
    if (!copy)
        return -1;
    signals_block(&old);
    if (g_cleanup.npaths == g_cleanup.cap_paths) {
        size_t cap = g_cleanup.cap_paths ? 2 * g_cleanup.cap_paths : 32;
        char **p = realloc(g_cleanup.paths, cap * sizeof *p);
        if (!p)
            rc = -1;
        else {
            g_cleanup.paths = p;
            g_cleanup.cap_paths = cap;
        }
    }
    if (rc == 0)
        g_cleanup.paths[g_cleanup.npaths++] = copy;
    else
        free(copy);
    signals_restore(&old);
    return rc;
}

/* ---- small helpers ----------------------------------------------------------------------------- */

static char *dup_printf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static char *dup_printf(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0)
        return NULL;
    char *s = malloc((size_t)n + 1);
    if (!s)
        return NULL;
    va_start(ap, fmt);
    vsnprintf(s, (size_t)n + 1, fmt, ap);
    va_end(ap);
    return s;
}

/* A field of results.tsv or a name in table.md: no tab, no line break, no other control
 * character (they would split or garble a row). */
static int is_clean_field(const char *s)
{
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        if (*c < 0x20 || *c == 0x7f)
            return 0;
    return 1;
}

/* -0 prints as "-0"; a reported figure of zero should read 0. */
static double unsigned_zero(double v)
{
    return v == 0.0 ? 0.0 : v;
}

static int path_exists(const char *path, struct stat *st)
{
    return lstat(path, st) == 0;
}

/* Does an existing folder look like handsim's outputs (results.tsv or run.cfg inside), or is it
 * empty? 1 yes, 0 no, -1 it cannot be read (errno set). */
static int is_replaceable(const char *dir)
{
    struct stat st;
    char *p = dup_printf("%s/results.tsv", dir);
    char *q = dup_printf("%s/run.cfg", dir);
    int yes = p && q && (path_exists(p, &st) || path_exists(q, &st));
    free(p);
    free(q);
    if (yes)
        return 1;
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    int empty = 1;
    const struct dirent *e;
    while (empty && (e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0)
            empty = 0;
    closedir(d);
    return empty;
}

/* 0 if dir does not exist or may be replaced by a new run; otherwise an error naming it. */
static int check_target(const char *dir, struct hs_error *err)
{
    struct stat st;
    if (!path_exists(dir, &st))
        return errno == ENOENT ? 0
                               : hs_fail(err, HS_EINPUT, dir, 0, "", "cannot inspect the output folder: %s",
                                         strerror(errno));
    if (!S_ISDIR(st.st_mode))
        return hs_fail(err, HS_EINPUT, dir, 0, "",
                       "output path exists and is not a folder; refusing to replace it");
    int r = is_replaceable(dir);
    if (r < 0)
        return hs_fail(err, HS_EINPUT, dir, 0, "", "cannot read the existing output folder: %s",
                       strerror(errno));
    if (r == 0)
        return hs_fail(err, HS_EINPUT, dir, 0, "",
                       "folder exists and holds no results.tsv or run.cfg, so it is not a handsim output "
                       "folder; refusing to replace it (choose another -o or remove it yourself)");
    return 0;
}

/* mkdir -p of every parent of path (not path itself). */
static int make_parents(const char *path, struct hs_error *err)
{
    char *p = strdup(path);
    if (!p)
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    for (char *c = p + 1; *c; c++) {
        if (*c != '/')
            continue;
        *c = '\0';
        struct stat st;
        if (mkdir(p, 0777) != 0 && errno != EEXIST) {
            int rc = hs_fail(err, HS_EINPUT, p, 0, "", "cannot create folder: %s", strerror(errno));
            free(p);
            return rc;
        }
        if (stat(p, &st) != 0 || !S_ISDIR(st.st_mode)) {
            int rc = hs_fail(err, HS_EINPUT, p, 0, "", "exists and is not a folder");
            free(p);
            return rc;
        }
        *c = '/';
        while (c[1] == '/')
            c++;
    }
    free(p);
    return 0;
}

/* rm -r path without following symbolic links. On failure fills err with the path that failed. */
static int remove_tree(const char *path, struct hs_error *err)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return errno == ENOENT ? 0 : hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot remove: %s", strerror(errno));
    if (!S_ISDIR(st.st_mode)) {
        if (unlink(path) != 0 && errno != ENOENT)
            return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot remove: %s", strerror(errno));
        return 0;
    }
    DIR *d = opendir(path);
    if (!d)
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot list folder: %s", strerror(errno));
    int rc = 0;
    const struct dirent *e;
    while (rc == 0 && (e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char *child = dup_printf("%s/%s", path, e->d_name);
        rc = child ? remove_tree(child, err) : hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
        free(child);
    }
    closedir(d);
    if (rc == 0 && rmdir(path) != 0)
        rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot remove folder: %s", strerror(errno));
    return rc;
}

static void out_free(struct out *o)
{
    if (!o)
        return;
    for (int i = 0; i < o->nopen; i++)
        traj_orphan(o->open_trajs[i]);
    for (int i = 0; i < o->nrows; i++) {
        free(o->rows[i].case_name);
        free(o->rows[i].quantity);
        free(o->rows[i].unit);
    }
    for (int i = 0; i < o->ntraj_cases; i++)
        free(o->traj_cases[i]);
    free(o->traj_cases);
    free(o->open_trajs);
    free(o->rows);
    free(o->dir);
    free(o->staging);
    free(o->experiment);
    free(o->title);
    free(o->note);
    free(o->body);
    free(o);
}

/* ---- run lifecycle ----------------------------------------------------------------------------- */

struct out *out_begin(const char *dir, const char *experiment, struct hs_error *err)
{
    if (!dir || !dir[0]) {
        hs_fail(err, HS_EINPUT, "", 0, "", "no output folder given");
        return NULL;
    }
    if (!experiment || !experiment[0] || !is_clean_field(experiment)) {
        hs_fail(err, HS_EINPUT, dir, 0, "", "experiment name is empty or holds a tab or line break");
        return NULL;
    }
    if (g_cleanup.staging) {
        hs_fail(err, HS_EINTERNAL, dir, 0, "", "another run is still active (%s); one run at a time",
                g_cleanup.staging);
        return NULL;
    }
    struct out *o = calloc(1, sizeof *o);
    if (!o || !(o->dir = strdup(dir)) || !(o->experiment = strdup(experiment))) {
        out_free(o);
        hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
        return NULL;
    }
    size_t len = strlen(o->dir);
    while (len > 1 && o->dir[len - 1] == '/')
        o->dir[--len] = '\0';
    if (strcmp(o->dir, "/") == 0 || strcmp(o->dir, ".") == 0 || strcmp(o->dir, "..") == 0 ||
        (len >= 3 && strcmp(o->dir + len - 3, "/..") == 0) || (len >= 2 && strcmp(o->dir + len - 2, "/.") == 0)) {
        hs_fail(err, HS_EINPUT, dir, 0, "", "output folder must name a new or handsim-made folder, not '%s'", dir);
        out_free(o);
        return NULL;
    }
    if (check_target(o->dir, err) || make_parents(o->dir, err)) {
        out_free(o);
        return NULL;
    }
    o->staging = dup_printf("%s.staging-%ld", o->dir, (long)getpid());
    if (!o->staging) {
        out_free(o);
        hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
        return NULL;
    }
    /* mkdir and handler installation together, signals blocked: no instant where the folder
     * exists and an interrupt would not remove it. */
    sigset_t old;
    signals_block(&old);
    if (mkdir(o->staging, 0777) != 0) {
        int e = errno;
        signals_restore(&old);
        hs_fail(err, HS_EINPUT, o->staging, 0, "", "cannot create the staging folder: %s%s", strerror(e),
                e == EEXIST ? " (left by an earlier run with the same process id? remove it)" : "");
        out_free(o);
        return NULL;
    }
    cleanup_start(o->staging);
    signals_restore(&old);
    return o;
}

void out_abort(struct out *o)
{
    if (!o)
        return;
    sigset_t old;
    signals_block(&old);
    struct hs_error ignored;
    remove_tree(o->staging, &ignored);   /* best effort: nothing to report to after an abort */
    cleanup_stop();
    signals_restore(&old);
    out_free(o);
}

static int write_results(struct out *o, struct hs_error *err);
static int write_table(struct out *o, struct hs_error *err);

int out_commit(struct out *o, struct hs_error *err)
{
    if (!o)
        return hs_fail(err, HS_EINTERNAL, "", 0, "", "out_commit without a run");
    int rc = 0;
    if (o->nopen > 0)
        rc = hs_fail(err, HS_EINTERNAL, o->dir, 0, "",
                     "%d trajectory(ies) begun but not ended before the run was committed", o->nopen);
    if (rc == 0)
        rc = write_results(o, err);
    if (rc == 0)
        rc = write_table(o, err);
    if (rc) {
        out_abort(o);
        return rc;
    }

    char *old_dir = dup_printf("%s.old-%ld", o->dir, (long)getpid());
    if (!old_dir) {
        out_abort(o);
        return hs_fail(err, HS_EINTERNAL, o->dir, 0, "", "out of memory");
    }
    sigset_t old;
    signals_block(&old);
    struct stat st;
    int had_old = 0;
    rc = check_target(o->dir, err);   /* again: the folder may have appeared during the run */
    if (rc == 0 && path_exists(o->dir, &st)) {
        if (rename(o->dir, old_dir) != 0)
            rc = hs_fail(err, HS_EINTERNAL, o->dir, 0, "", "cannot move the previous outputs aside to %s: %s",
                         old_dir, strerror(errno));
        else
            had_old = 1;
    }
    if (rc == 0 && rename(o->staging, o->dir) != 0) {
        rc = hs_fail(err, HS_EINTERNAL, o->dir, 0, "", "cannot publish %s as the output folder: %s",
                     o->staging, strerror(errno));
        if (had_old)
            rename(old_dir, o->dir);   /* put the previous outputs back */
    }
    if (rc) {
        signals_restore(&old);
        free(old_dir);
        out_abort(o);
        return rc;
    }
    cleanup_stop();   /* published: an interrupt from now on must not touch it */
    if (had_old) {
        struct hs_error rm_err;
        if (remove_tree(old_dir, &rm_err))
            rc = hs_fail(err, HS_EINTERNAL, rm_err.file, 0, "",
                         "new outputs published in %s, but the previous ones could not all be removed "
                         "from %s: %s",
                         o->dir, old_dir, rm_err.msg);
    }
    signals_restore(&old);
    free(old_dir);
    out_free(o);
    return rc;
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
    if (cleanup_add(path) != 0)
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    return 0;
}

/* A path component list inside staging: relative, no "." or ".." component, no empty component,
 * no control character. */
static int is_safe_relative(const char *name)
{
    if (!name || !name[0] || name[0] == '/' || !is_clean_field(name))
        return 0;
    const char *c = name;
    while (*c) {
        const char *end = strchr(c, '/');
        size_t len = end ? (size_t)(end - c) : strlen(c);
        if (len == 0 || (len == 1 && c[0] == '.') || (len == 2 && c[0] == '.' && c[1] == '.'))
            return 0;
        c += len;
        if (*c == '/')
            c++;
        if (end && !*c)
            return 0;   /* trailing slash */
    }
    return 1;
}

const char *out_path(struct out *o, const char *name, char *buf, size_t n)
{
    if (!o || !buf || n == 0 || !is_safe_relative(name))
        return NULL;
    if ((size_t)snprintf(buf, n, "%s/%s", o->staging, name) >= n)
        return NULL;
    /* Subfolders of name: created (registered first, so the handler removes them). */
    size_t base = strlen(o->staging) + 1;
    for (char *c = buf + base; *c; c++) {
        if (*c != '/')
            continue;
        *c = '\0';
        int bad = cleanup_add(buf) != 0 || (mkdir(buf, 0777) != 0 && errno != EEXIST);
        *c = '/';
        if (bad)
            return NULL;
    }
    char tmp[4096];
    if ((size_t)snprintf(tmp, sizeof tmp, "%s.tmp", buf) >= sizeof tmp || cleanup_add(buf) != 0 ||
        cleanup_add(tmp) != 0)
        return NULL;
    return buf;
}

static FILE *open_staged(struct out *o, const char *name, char *path, size_t n, struct hs_error *err)
{
    if (out_stage_file(o, name, path, n, err))
        return NULL;
    FILE *f = fopen(path, "w");
    if (!f)
        hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot create: %s", strerror(errno));
    return f;
}

/* Close f, reporting any write error that happened on the way. */
static int close_staged(FILE *f, const char *path, struct hs_error *err)
{
    int bad = ferror(f);
    int e = errno;
    if (fclose(f) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    return bad ? hs_fail(err, HS_EINTERNAL, path, 0, "", "write failed: %s", strerror(e)) : 0;
}

/* ---- results ------------------------------------------------------------------------------------- */

int out_result(struct out *o, const char *case_name, const char *quantity, double value, const char *unit,
               struct hs_error *err)
{
    char where[1024];
    if (!o)
        return hs_fail(err, HS_EINTERNAL, "", 0, "", "out_result without a run");
    out_final_path(o, "results.tsv", where, sizeof where);
    if (!case_name)
        case_name = "";
    if (!unit)
        unit = "";
    if (!quantity || !quantity[0])
        return hs_fail(err, HS_EINPUT, where, 0, "", "case '%s': empty quantity name", case_name);
    if (!is_clean_field(case_name) || !is_clean_field(quantity) || !is_clean_field(unit))
        return hs_fail(err, HS_EINPUT, where, 0, quantity,
                       "case name, quantity and unit must not hold a tab or a line break");
    if (!isfinite(value))
        return hs_fail(err, HS_ENUMERIC, where, 0, quantity, "case '%s', quantity '%s': non-finite value %g",
                       case_name, quantity, value);
    for (int i = 0; i < o->nrows; i++) {
        const struct result_row *r = &o->rows[i];
        if (strcmp(r->quantity, quantity) != 0)
            continue;
        if (strcmp(r->case_name, case_name) == 0)
            return hs_fail(err, HS_EINPUT, where, 0, quantity, "case '%s', quantity '%s' reported twice",
                           case_name, quantity);
        if (strcmp(r->unit, unit) != 0)
            return hs_fail(err, HS_EINPUT, where, 0, quantity,
                           "quantity '%s' in unit '%s' for case '%s' but '%s' for case '%s'", quantity, unit,
                           case_name, r->unit, r->case_name);
    }
    if (o->nrows == o->cap_rows) {
        int cap = o->cap_rows ? 2 * o->cap_rows : 64;
        struct result_row *p = realloc(o->rows, (size_t)cap * sizeof *p);
        if (!p)
            return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
        o->rows = p;
        o->cap_rows = cap;
    }
    struct result_row r = {strdup(case_name), strdup(quantity), unsigned_zero(value), strdup(unit)};
    if (!r.case_name || !r.quantity || !r.unit) {
        free(r.case_name);
        free(r.quantity);
        free(r.unit);
        return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
    }
    o->rows[o->nrows++] = r;
    return 0;
}

int out_result_count(const struct out *o)
{
    return o ? o->nrows : 0;
}

int out_result_get(const struct out *o, int i, const char **case_name, const char **quantity, double *value,
                   const char **unit)
{
    if (!o || i < 0 || i >= o->nrows)
        return -1;
    const struct result_row *r = &o->rows[i];
    if (case_name)
        *case_name = r->case_name;
    if (quantity)
        *quantity = r->quantity;
    if (value)
        *value = r->value;
    if (unit)
        *unit = r->unit;
    return 0;
}

static int write_results(struct out *o, struct hs_error *err)
{
    char path[4096];
    FILE *f = open_staged(o, "results.tsv", path, sizeof path, err);
    if (!f)
        return err ? err->status : HS_EINTERNAL;
    fputs("experiment\tcase\tquantity\tvalue\tunit\n", f);
    for (int i = 0; i < o->nrows; i++) {
        const struct result_row *r = &o->rows[i];
        fprintf(f, "%s\t%s\t%s\t%.6g\t%s\n", o->experiment, r->case_name, r->quantity, r->value, r->unit);
    }
    return close_staged(f, path, err);
}

/* ---- table.md ------------------------------------------------------------------------------------ */

void out_set_table_body(struct out *o, const char *markdown)
{
    if (!o)
        return;
    free(o->body);
    o->body = markdown ? strdup(markdown) : NULL;
}

void out_set_table_text(struct out *o, const char *title, const char *note)
{
    if (!o)
        return;
    free(o->title);
    free(o->note);
    o->title = title ? strdup(title) : NULL;
    o->note = note ? strdup(note) : NULL;
}

/* A name in a markdown cell: '|' would end the cell. */
static void put_cell_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '|')
            fputc('\\', f);
        fputc(*s, f);
    }
}

/* Index of s in list[0..n), or -1. */
static int find_name(const char *const *list, int n, const char *s)
{
    for (int i = 0; i < n; i++)
        if (strcmp(list[i], s) == 0)
            return i;
    return -1;
}

/* The table: one row per case, one column per quantity, both in order of first appearance.
 * Returns 0, or -1 when out of memory (then the table is not printed). */
static int print_table(const struct out *o, FILE *f)
{
    int n = o->nrows;
    const char **cases = malloc((size_t)(n ? n : 1) * sizeof *cases);
    const char **quants = malloc((size_t)(n ? n : 1) * sizeof *quants);
    const char **units = malloc((size_t)(n ? n : 1) * sizeof *units);
    int *cell = NULL;
    int nc = 0, nq = 0;
    if (!cases || !quants || !units)
        goto fail;
    for (int i = 0; i < n; i++) {
        if (find_name(cases, nc, o->rows[i].case_name) < 0)
            cases[nc++] = o->rows[i].case_name;
        if (find_name(quants, nq, o->rows[i].quantity) < 0) {
            units[nq] = o->rows[i].unit;
            quants[nq++] = o->rows[i].quantity;
        }
    }
    cell = malloc((size_t)(nc * nq > 0 ? nc * nq : 1) * sizeof *cell);   /* row index per (case, quantity) */
    if (!cell)
        goto fail;
    for (int i = 0; i < nc * nq; i++)
        cell[i] = -1;
    for (int i = 0; i < n; i++)
        cell[find_name(cases, nc, o->rows[i].case_name) * nq + find_name(quants, nq, o->rows[i].quantity)] = i;

    if (o->body) {
        fprintf(f, "# %s\n\n%s", o->title ? o->title : o->experiment, o->body);
        nq = 0, nc = 0;
    } else
        fprintf(f, "# %s\n\n| case |", o->title ? o->title : o->experiment);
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
        for (int q = 0; q < nq; q++)
            fputs("---|", f);
        fputc('\n', f);
    }
    for (int c = 0; c < nc; c++) {
        fputs("| ", f);
        put_cell_text(f, cases[c]);
        fputs(" |", f);
        for (int q = 0; q < nq; q++) {
            int r = cell[c * nq + q];
            if (r >= 0)
                fprintf(f, " %.4g |", unsigned_zero(o->rows[r].value));
            else
                fputs("  |", f);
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
    if (o && f && print_table(o, f) != 0)
        fputs("(table not printed: out of memory)\n", f);
}

static int write_table(struct out *o, struct hs_error *err)
{
    char path[4096];
    FILE *f = open_staged(o, "table.md", path, sizeof path, err);
    if (!f)
        return err ? err->status : HS_EINTERNAL;
    if (print_table(o, f) != 0) {
        fclose(f);
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    return close_staged(f, path, err);
}

/* ---- run.cfg ------------------------------------------------------------------------------------- */

int out_record(struct out *o, const char *resolved_scene_text, const char *version, const char *gitrev,
               struct hs_error *err)
{
    if (!o)
        return hs_fail(err, HS_EINTERNAL, "", 0, "", "out_record without a run");
    char path[4096];
    FILE *f = open_staged(o, "run.cfg", path, sizeof path, err);
    if (!f)
        return err ? err->status : HS_EINTERNAL;
    /* '#' starts a comment in libconfig, so run.cfg stays a loadable scene. */
    fprintf(f, "# handsim %s (git %s)\n", version && version[0] ? version : "unknown",
            gitrev && gitrev[0] ? gitrev : "unknown");
    fprintf(f, "# experiment %s, resolved scene (every include expanded)\n", o->experiment);
    const char *text = resolved_scene_text ? resolved_scene_text : "";
    size_t len = strlen(text);
    fputs(text, f);
    if (len && text[len - 1] != '\n')
        fputc('\n', f);
    return close_staged(f, path, err);
}

/* ---- trajectory bookkeeping (traj.c does the rest) ------------------------------------------------ */

int out_claim_traj(struct out *o, const char *case_name, struct traj *t, struct hs_error *err)
{
    char where[1024];
    out_final_path(o, "trajectory.csv", where, sizeof where);
    if (find_name((const char *const *)o->traj_cases, o->ntraj_cases, case_name) >= 0)
        return hs_fail(err, HS_EINPUT, where, 0, "", "case '%s' already has a trajectory in this run", case_name);
    if (o->ntraj_cases == o->cap_traj_cases) {
        int cap = o->cap_traj_cases ? 2 * o->cap_traj_cases : 8;
        char **p = realloc(o->traj_cases, (size_t)cap * sizeof *p);
        if (!p)
            return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
        o->traj_cases = p;
        o->cap_traj_cases = cap;
    }
    if (o->nopen == o->cap_open) {
        int cap = o->cap_open ? 2 * o->cap_open : 8;
        struct traj **p = realloc(o->open_trajs, (size_t)cap * sizeof *p);
        if (!p)
            return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
        o->open_trajs = p;
        o->cap_open = cap;
    }
    char *c = strdup(case_name);
    if (!c)
        return hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
    o->traj_cases[o->ntraj_cases++] = c;
    o->open_trajs[o->nopen++] = t;
    return 0;
}

void out_release_traj(struct out *o, const struct traj *t)
{
    for (int i = 0; i < o->nopen; i++)
        if (o->open_trajs[i] == t) {
            o->open_trajs[i] = o->open_trajs[--o->nopen];
            return;
        }
}
