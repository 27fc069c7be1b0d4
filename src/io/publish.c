/* publish.c: one run's output folder (output.h): the staging folder, the stamp, the atomic
 * publication, and the removal of dead runs' leftovers. What a signal handler removes is kept in
 * out_cleanup.c (out_signal_cleanup), the paths of files in the staging folder and the trajectories'
 * bookkeeping in out_files.c. What goes into the folder: results.tsv, table.md and run.cfg in results.c,
 * trajectories in traj.c, the progress bar in progress.c.
 *
 * Publication (out_commit):
 *   1. results.tsv, table.md and last the stamp .handsim are written into "<dir>.staging-XXXXXX"
 *      (fs_mkdtemp: a unique name, mode 0777 less the umask; same parent as dir, so rename(2)
 *      moves it without copying and never crosses a file system);
 *   2. holding the publication lock (flock on the parent folder: concurrent runs on one -o take
 *      turns, the later one replacing the earlier), an existing dir is renamed to
 *      "<dir>.old-XXXXXX", the staging folder to dir, and the old folder is removed recursively.
 *      Step 2 runs with the handled signals blocked, so dir is either the old outputs or the new
 *      ones, never missing because of an interrupt.
 * An existing dir is replaced only when it holds nothing but what handsim published there, unchanged
 * (owned.h: the stamp's records), or is empty. Anything else is refused naming the first foreign
 * entry, at out_begin already (before the run spends its time) and again at out_commit.
 *
 * Live or dead: each staging folder holds a file .lock that its run keeps locked (flock) until it
 * ends. A process that is killed outright (SIGKILL, an out-of-memory kill, a power cut) cannot clean
 * up, but the kernel drops its lock; the next out_begin on the same folder finds staging folders
 * whose .lock it can lock and removes them. Leftover "<dir>.old-*" folders (a kill during step 2)
 * are removed under the publication lock, which every publisher holds while such a folder exists.
 *
 * Signals: the library installs no handler (a library must not take its host's signals); the
 * command line's handler (main.c) calls out_signal_cleanup, and a program using the library stops a
 * run through its cancel token instead (api.c), which unwinds to out_abort. A handler may only call
 * async-signal-safe functions (unlink, rmdir), so it cannot list a folder. Every path that is created inside the staging folder is therefore
 * registered first (out_cleanup.c's registry), and the handler removes exactly those. Files that a
 * caller creates at a path obtained from out_path() are registered by out_path(), together with
 * "<path>.tmp" (png.c writes there first and renames); a file created in staging any other way
 * would make the final rmdir fail and leave the staging folder behind (then reclaimed by the next
 * run, as above). */
#include "output.h"
#include "output_internal.h"
#include "fsutil.h"
#include "owned.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <threads.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

static int path_exists(const char *path, struct stat *st) { return lstat(path, st) == 0; }

/* May an existing folder be replaced: every entry in it is one that handsim published there and
 * has not changed since (owned.h: the stamp lists them with their checksums), or it is empty? 1 yes,
 * 0 no (the first foreign entry in foreign[n], why in why[wn]), -1 it cannot be read (errno set). A
 * results.tsv or run.cfg alone proves nothing: a user's project folder may hold files of those names;
 * nor does a stamp alone: a user may have added a notebook beside it, or copied a run's folder
 * (stamp included) and worked in the copy. */
static int is_replaceable(const char *dir, char *foreign, size_t n, char *why, size_t wn)
{
    int r = own_check(dir, STAMP_NAME, foreign, n, why, wn);
    return r < 0 ? -1 : r == 0;
}

static int lock_parent(const char *dir);

/* 0 if dir does not exist or may be replaced by a new run; otherwise an error naming it. locked: the
 * caller holds the publication lock (flock is per open file: taking it again here would wait forever). */
static int check_target_locked(const char *dir, int locked, struct hs_error *err)
{
    struct stat st;
    if (!path_exists(dir, &st))
        return errno == ENOENT
                   ? 0
                   : hs_fail(err, HS_EINPUT, dir, 0, "", "cannot inspect the output folder: %s", strerror(errno));
    if (!S_ISDIR(st.st_mode))
        return hs_fail(err, HS_EINPUT, dir, 0, "", "output path exists and is not a folder; refusing to replace it");
    char foreign[1024] = "", why[512] = "";
    int r = is_replaceable(dir, foreign, sizeof foreign, why, sizeof why);
    if (r == 0 && !locked) {
        /* Read without the publication lock, a folder that another run is swapping in (its old one
         * moved aside, the new one renamed into place) can look stampless for an instant: look again
         * while holding the lock, when no publication is under way. */
        int fd = lock_parent(dir);
        r = path_exists(dir, &st) ? is_replaceable(dir, foreign, sizeof foreign, why, sizeof why) : 1;
        if (fd >= 0) close(fd);
    }
    if (r < 0 && errno == ENOENT)
        return 0; /* gone meanwhile (without the publication lock: another run moved it aside) */
    if (r < 0)
        return hs_fail(err, HS_EINPUT, dir, 0, "", "cannot read the existing output folder: %s", strerror(errno));
    if (r == 0)
        return hs_fail(err, HS_EINPUT, dir, 0, "",
                       "the folder holds '%s', which is not handsim's (%s); a run replaces only a folder holding "
                       "nothing but what handsim published there: choose another -o, or move that entry away",
                       foreign, why);
    return 0;
}

static int check_target(const char *dir, struct hs_error *err) { return check_target_locked(dir, 0, err); }

/* mkdir -p of every parent of path (not path itself). */
static int make_parents(const char *path, struct hs_error *err)
{
    char failed[PATH_MAX];
    if (fs_mkdir_p(path, 1, failed, sizeof failed) == 0) return 0;
    if (errno == ENOTDIR) return hs_fail(err, HS_EINPUT, failed, 0, "", "exists and is not a folder");
    return hs_fail(err, HS_EINPUT, failed, 0, "", "cannot create folder: %s", strerror(errno));
}

/* rm -r path without following symbolic links. On failure fills err with the path that failed. */
static int remove_tree(const char *path, struct hs_error *err)
{
    char failed[PATH_MAX];
    if (fs_remove_tree(path, failed, sizeof failed) == 0) return 0;
    return hs_fail(err, HS_EINTERNAL, failed, 0, "", "cannot remove: %s", strerror(errno));
}

static void out_free(struct out *o)
{
    if (!o) return;
    if (o->lock_fd >= 0) close(o->lock_fd);                      /* releases the flock */
    for (int i = 0; i < o->nopen; i++) *o->open_links[i] = NULL; /* the trajectory outlives its run: an orphan */
    for (int i = 0; i < o->nrows; i++) {
        free(o->rows[i].case_name);
        free(o->rows[i].quantity);
        free(o->rows[i].unit);
    }
    for (int i = 0; i < o->ntraj_cases; i++) free(o->traj_cases[i]);
    free(o->traj_cases);
    free(o->open_links);
    free(o->rows);
    free(o->key_rows);
    free(o->quantity_rows);
    free(o->dir);
    free(o->staging);
    free(o->experiment);
    free(o->title);
    free(o->note);
    free(o->body);
    free(o);
}

/* ---- live and dead runs ------------------------------------------------------------------------ */

/* dir's parent folder and last component (both malloc'd); -1 when out of memory. */
static int split_dir(const char *dir, char **parent, char **base)
{
    const char *sl = strrchr(dir, '/');
    *parent = sl ? (sl == dir ? strdup("/") : strndup(dir, (size_t)(sl - dir))) : strdup(".");
    *base = strdup(sl ? sl + 1 : dir);
    if (*parent && *base) return 0;
    free(*parent);
    free(*base);
    return -1;
}

/* Remove the siblings of dir named "<base><infix>..." whose run is over: for staging folders,
 * those whose .lock this process can lock (a live run holds its lock; a killed one lost it with
 * its life); with need_lock 0, every one (old folders: the caller holds the publication lock). A
 * staging folder without .lock (a run of an older handsim, or one a moment from taking its lock)
 * is left alone. Best effort: what cannot be removed stays for the next run. */
static void reclaim(const char *dir, const char *infix, int need_lock)
{
    char *parent, *base;
    if (split_dir(dir, &parent, &base)) return;
    char *prefix = out_dup_printf("%s%s", base, infix);
    DIR *d = prefix ? opendir(parent) : NULL;
    const struct dirent *e;
    while (d && (e = readdir(d)) != NULL) {
        if (strncmp(e->d_name, prefix, strlen(prefix)) != 0) continue;
        char *path = out_dup_printf("%s/%s", parent, e->d_name);
        char *lock = path ? out_dup_printf("%s/.lock", path) : NULL;
        if (lock) {
            struct hs_error ignored;
            int fd = need_lock ? open(lock, O_RDWR | O_NOFOLLOW | O_CLOEXEC) : -1;
            if (!need_lock) remove_tree(path, &ignored);
            else if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0) remove_tree(path, &ignored);
            if (fd >= 0) close(fd);
        }
        free(lock);
        free(path);
    }
    if (d) closedir(d);
    free(prefix);
    free(parent);
    free(base);
}

/* Take the staging folder's lock: created as .lock-new, locked, then renamed to .lock, so that a
 * reclaiming process never finds a .lock that nobody holds yet. When the file system has no flock
 * (some network file systems) the run goes on without: its staging folder is then never
 * reclaimed by others, which is safe. Call with signals blocked, after cleanup_start. */
static void take_staging_lock(struct out *o)
{
    char *fresh = out_dup_printf("%s/.lock-new", o->staging);
    char *lock = out_dup_printf("%s/.lock", o->staging);
    o->lock_fd = -1;
    if (fresh && lock && out_cleanup_add(o, fresh) == 0 && out_cleanup_add(o, lock) == 0) {
        int fd = open(fresh, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0 && rename(fresh, lock) == 0) o->lock_fd = fd;
        else if (fd >= 0) {
            close(fd);
            unlink(fresh);
        }
    }
    free(fresh);
    free(lock);
}

/* Lock the folder that holds dir against other publications into it (flock on the folder
 * itself: no extra file). Blocks until the lock is free; the handlers still run meanwhile (signals
 * are not blocked yet), so Ctrl-C while waiting cleans up as usual. Returns the descriptor to close,
 * or -1 when the file system cannot lock (then publication goes on unserialised, as before). */
static int lock_parent(const char *dir)
{
    char *parent, *base;
    if (split_dir(dir, &parent, &base)) return -1;
    int fd = open(parent, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    free(parent);
    free(base);
    if (fd < 0) return -1;
    int r;
    while ((r = flock(fd, LOCK_EX)) != 0 && errno == EINTR) {}
    if (r != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

/* ---- run lifecycle ----------------------------------------------------------------------------- */

struct out *out_begin(const char *dir, const char *experiment, struct hs_error *err)
{
    if (!dir || !dir[0]) {
        hs_fail(err, HS_EINPUT, "", 0, "", "no output folder given");
        return NULL;
    }
    if (!experiment || !experiment[0] || !out_is_clean_field(experiment)) {
        hs_fail(err, HS_EINPUT, dir, 0, "", "experiment name is empty or holds a tab or line break");
        return NULL;
    }
    struct out *o = calloc(1, sizeof *o);
    if (o) o->lock_fd = -1;
    if (!o || !(o->dir = strdup(dir)) || !(o->experiment = strdup(experiment))) {
        out_free(o);
        hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
        return NULL;
    }
    size_t len = strlen(o->dir);
    while (len > 1 && o->dir[len - 1] == '/') o->dir[--len] = '\0';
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
    /* Again, holding the publication lock: unlocked, a publication under way could rename dir
     * between our looking at it and into it. Then the staging folders of dead runs go. */
    int pfd = lock_parent(o->dir);
    int bad = check_target(o->dir, err);
    if (!bad) reclaim(o->dir, ".staging-", 1); /* what runs killed outright left behind */
    if (pfd >= 0) close(pfd);
    if (bad) {
        out_free(o);
        return NULL;
    }
    o->staging = out_dup_printf("%s.staging-XXXXXX", o->dir);
    if (!o->staging) {
        out_free(o);
        hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
        return NULL;
    }
    /* the folder, handler installation and the lock together, signals blocked: no instant where the
     * folder exists and an interrupt would not remove it. */
    sigset_t old;
    out_signals_block(&old);
    if (fs_mkdtemp(o->staging) != 0) {
        int e = errno;
        out_signals_restore(&old);
        hs_fail(err, HS_EINPUT, o->staging, 0, "", "cannot create the staging folder: %s", strerror(e));
        out_free(o);
        return NULL;
    }
    snprintf(o->suffix, sizeof o->suffix, "%s", o->staging + strlen(o->staging) - 6);
    out_cleanup_start(o);
    take_staging_lock(o);
    out_signals_restore(&old);
    return o;
}

void out_abort(struct out *o)
{
    if (!o) return;
    sigset_t old;
    out_signals_block(&old);
    struct hs_error ignored;
    remove_tree(o->staging, &ignored); /* best effort: nothing to report to after an abort */
    out_cleanup_stop(o);
    out_signals_restore(&old);
    out_free(o);
}

int out_commit(struct out *o, struct hs_error *err)
{
    if (!o) return hs_fail(err, HS_EINTERNAL, "", 0, "", "out_commit without a run");
    int rc = 0;
    if (o->nopen > 0)
        rc = hs_fail(err, HS_EINTERNAL, o->dir, 0, "",
                     "%d trajectory(ies) begun but not ended before the run was committed", o->nopen);
    if (rc == 0) rc = out_write_results(o, err);
    if (rc == 0) rc = out_write_table(o, err);
    if (rc == 0) rc = out_write_stamp(o, err);
    if (rc) {
        out_abort(o);
        return rc;
    }

    char *old_dir = out_dup_printf("%s.old-%s", o->dir, o->suffix);
    char *lock_in_dir = out_dup_printf("%s/.lock", o->dir);
    if (!old_dir || !lock_in_dir) {
        free(old_dir);
        free(lock_in_dir);
        out_abort(o);
        return hs_fail(err, HS_EINTERNAL, o->dir, 0, "", "out of memory");
    }
    int pfd = lock_parent(o->dir);
    sigset_t old;
    out_signals_block(&old);
    if (pfd >= 0) reclaim(o->dir, ".old-", 0); /* a publication killed half-way */
    struct stat st;
    int had_old = 0;
    rc = check_target_locked(o->dir, pfd >= 0, err); /* again: the folder may have appeared during the run */
    if (rc == 0 && path_exists(o->dir, &st)) {
        if (rename(o->dir, old_dir) != 0)
            rc = hs_fail(err, HS_EINTERNAL, o->dir, 0, "", "cannot move the previous outputs aside to %s: %s", old_dir,
                         strerror(errno));
        else had_old = 1;
    }
    if (rc == 0 && rename(o->staging, o->dir) != 0) {
        rc = hs_fail(err, HS_EINTERNAL, o->dir, 0, "", "cannot publish %s as the output folder: %s", o->staging,
                     strerror(errno));
        if (had_old) rename(old_dir, o->dir); /* put the previous outputs back */
    }
    if (rc) {
        out_signals_restore(&old);
        if (pfd >= 0) close(pfd);
        free(old_dir);
        free(lock_in_dir);
        out_abort(o);
        return rc;
    }
    out_cleanup_stop(o); /* published: an interrupt from now on must not touch it */
    unlink(lock_in_dir); /* the run's lock went with the folder; the published folder needs none */
    if (had_old) {
        struct hs_error rm_err;
        if (remove_tree(old_dir, &rm_err))
            rc = hs_fail(err, HS_EINTERNAL, rm_err.file, 0, "",
                         "new outputs published in %s, but the previous ones could not all be removed "
                         "from %s: %s",
                         o->dir, old_dir, rm_err.msg);
    }
    out_signals_restore(&old);
    if (pfd >= 0) close(pfd);
    free(old_dir);
    free(lock_in_dir);
    out_free(o);
    return rc;
}
