/* sweep_run.c: `handsim sweep` (sweep.h): prepare the variants' folders, run them as child
 * processes of the same binary across the local cores, write the Slurm job array, collect.
 *
 * Each variant runs as `handsim run DIR/runs/NNNN/scene.cfg -o DIR/runs/NNNN/out -q` in its own
 * process: a crash, a numerical failure or a hung variant never takes the others down, and the
 * output module's atomic publication means DIR/runs/NNNN/out/results.tsv exists only for a run
 * that succeeded. That file is the restart marker: a rerun skips such variants (unless the
 * variant's scene or values changed, which makes the folder stale and the result discarded).
 * A failed run's stderr is kept in DIR/runs/NNNN/error.txt with the exit status appended.
 *
 * Ctrl-C reaches the children through the terminal's process group (each removes its staging
 * folder); SIGTERM, SIGHUP or SIGQUIT to this process alone is forwarded to them. Either way no new
 * variant starts and the sweep exits 128 + signal (130, 143, 129, 131): rerunning the same command
 * resumes. The library installs no signal handler: the command line's (main.c) hands the signal to
 * sweep_signal while the variants run. */
#define _XOPEN_SOURCE 700 /* realpath */
#include "output.h"
#include "fsutil.h"
#include "paths.h"
#include "cliopt.h"
#include "sweep.h"
#include "sweep_internal.h"
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t g_signal; /* the signal that asked us to stop, or 0 */
static volatile sig_atomic_t g_pool;   /* 1 while run_pool runs the variants */

int sweep_signal(int sig)
{
    if (!g_pool) return 0;
    g_signal = sig;
    return 1;
}


static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}


static void usage(FILE *f)
{
    fprintf(
        f,
        "usage: handsim sweep SWEEP [-o DIR] [--jobs N] [--quiet]     run every variant here, then collect\n"
        "       handsim sweep SWEEP [-o DIR] --slurm [--chunk C]      write DIR/sweep.sbatch and DIR/collect.sh\n"
        "       handsim sweep SWEEP [-o DIR] --task T --chunk C       run variants T*C .. T*C+C-1 (a Slurm array "
        "task)\n"
        "       handsim sweep SWEEP [-o DIR] --collect                aggregate into DIR/sweep.tsv and DIR/summary.md\n"
        "A registry sweep (mode = \"registry\") also takes --draws N and --design rank|sobol|oat (over the file's)\n"
        "and writes DIR/bands.tsv and DIR/bands.md (scenes/estimates/README.md).\n"
        "DIR defaults to out/sweeps/<sweep name>; variant NNNN lives in DIR/runs/NNNN/. Finished variants are\n"
        "skipped when rerun. Sweep files: scenes/sweeps/README.md.\n"
        "exit status: 0 every variant done, 1 some failed or not run (see DIR/summary.md), 2 bad input,\n"
        "4 internal, 128+signal interrupted (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP; rerun to resume)\n");
}

/* ---- progress ------------------------------------------------------------------------------- */

struct bar {
    int on;
    const char *name;
    int total, done, failed;
    double start, last;
};

static void bar_draw(struct bar *b, int force)
{
    if (!b->on) return;
    double t = now_s();
    if (!force && t - b->last < 0.1) return;
    b->last = t;
    int w = 24, fill = b->total ? b->done * w / b->total : w;
    char bar[32];
    for (int i = 0; i < w; i++) bar[i] = i < fill ? '#' : '.';
    bar[w] = '\0';
    char eta[32] = "";
    if (b->done > 0 && b->done < b->total) {
        double s = (t - b->start) / b->done * (b->total - b->done);
        if (s >= 60) snprintf(eta, sizeof eta, " ETA %dm%02ds", (int)s / 60, (int)s % 60);
        else snprintf(eta, sizeof eta, " ETA %ds", (int)s + 1);
    }
    char failed[32] = "";
    if (b->failed) snprintf(failed, sizeof failed, ", %d failed", b->failed);
    fprintf(stderr, "\r%s [%s] %d/%d variants%s%s\033[K", b->name, bar, b->done, b->total, failed, eta);
    fflush(stderr);
}

static void bar_end(struct bar *b)
{
    if (b->on) fprintf(stderr, "\r\033[K");
}

/* ---- one variant ---------------------------------------------------------------------------- */

struct ctx {
    const struct sweep *sw;
    int draws; /* --draws and --design as given (0, none: the file's), for the Slurm scripts */
    enum sweep_design design;
    char exe[PATH_MAX];
    char dir[PATH_MAX];  /* the sweep's output folder */
    char data[PATH_MAX]; /* the original data folder */
    int quiet;
    int lock_fd;           /* the sweep folder, flock'ed while this sweep works there; -1: none */
    struct own_ledger own; /* its stamp (owned.h) */
};

static void run_dir(const struct ctx *c, int v, char *out, size_t n, const char *file)
{
    snprintf(out, n, "%.3800s/runs/%04d%s%.200s", c->dir, v % 1000000, file ? "/" : "", file ? file : "");
}

/* Start `handsim run` for variant v with stderr into runs/NNNN/stderr.txt; its pid, or -1. */
static pid_t launch(const struct ctx *c, int v, const char *cmd)
{
    char scene[PATH_MAX + 16], out[PATH_MAX + 16], errf[PATH_MAX + 16], data[PATH_MAX + 16];
    run_dir(c, v, scene, sizeof scene, "scene.cfg");
    run_dir(c, v, out, sizeof out, "out");
    run_dir(c, v, errf, sizeof errf, strcmp(cmd, "run") == 0 ? "stderr.txt" : "check.txt");
    run_dir(c, v, data, sizeof data, "data");
    /* what the child writes, recorded in the sweep's stamp before it exists (a kill of both leaves
     * only recorded entries) */
    if (own_note(c->sw->own, "any", errf) || (strcmp(cmd, "run") == 0 && own_note(c->sw->own, "run", out))) return -1;
    fflush(NULL);
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid != 0) return pid;
    /* The variant dies with the sweep: SIGTERM (it removes its staging folder and exits) when the
     * parent ends, even by SIGKILL. The parent may have died before prctl took effect: then this
     * process has been re-parented already, which getppid shows. */
    if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent) _exit(128 + SIGTERM);
    int fd = open(errf, O_WRONLY | O_CREAT | O_TRUNC, 0666), nul = open("/dev/null", O_RDWR);
    if (fd >= 0) dup2(fd, 2);
    if (nul >= 0) {
        dup2(nul, 0);
        dup2(nul, 1);
    }
    if (sweep_variant_has_data(c->sw)) setenv("HANDSIM_DATA", data, 1);
    else setenv("HANDSIM_DATA", c->data, 1);
    char exe[PATH_MAX + 8], a_run[] = "run", a_check[] = "check", a_o[] = "-o", a_q[] = "-q", a_r[] = "--results-only";
    snprintf(exe, sizeof exe, "%s", c->exe);
    /* a variant that draws nothing runs handsim-core beside this binary when there is one: the same
     * command line without the renderer, whose libraries cost each process as much CPU as a run */
    if (strcmp(cmd, "check") == 0 || !c->sw->trajectories) {
        char core[PATH_MAX + 8];
        const char *sl = strrchr(c->exe, '/'), *base = sl ? sl + 1 : c->exe;
        if (strcmp(base, "handsim-core") != 0 && snprintf(core, sizeof core, "%s-core", c->exe) < (int)sizeof core &&
            access(core, X_OK) == 0)
            snprintf(exe, sizeof exe, "%s", core);
    }
    if (strcmp(cmd, "run") == 0) {
        /* results only, unless the sweep file asks for trajectories: 64 variants of 1.5 s at 200 Hz are
         * tens of MB that nothing collects */
        char a_case[] = "--case", a_v[] = "--viewer", oc[sizeof c->sw->only_case];
        snprintf(oc, sizeof oc, "%s", c->sw->only_case);
        char *argv[10] = {exe, a_run, scene, a_o, out, a_q};
        int n = 6;
        if (!c->sw->trajectories) argv[n++] = a_r;
        else if (c->sw->viewer) argv[n++] = a_v;
        if (oc[0]) argv[n++] = a_case, argv[n++] = oc;
        argv[n] = NULL;
        execv(exe, argv);
    } else {
        char *argv[] = {exe, a_check, scene, NULL};
        execv(exe, argv);
    }
    fprintf(stderr, "handsim sweep: cannot run %s: %s\n", c->exe, strerror(errno));
    _exit(127);
}

/* Record how variant v ended: 0 ok, 1 failed, -1 interrupted (not counted, rerun resumes it). */
static int finish(const struct ctx *c, int v, int status)
{
    char errf[PATH_MAX + 16], final[PATH_MAX + 16];
    run_dir(c, v, errf, sizeof errf, "stderr.txt");
    int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    char outd[PATH_MAX + 16];
    run_dir(c, v, outd, sizeof outd, "out");
    struct hs_error verr = {0};
    int valid = code == 0 && out_validate(outd, &verr) == 0;
    if (valid) {
        struct stat st;
        run_dir(c, v, final, sizeof final, "log.txt");
        if (!(stat(errf, &st) == 0 && st.st_size > 0 && own_rename(c->sw->own, errf, final) == 0)) remove(errf);
        return 0;
    }
    int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    if (g_signal && (sig == g_signal || code == 128 + g_signal || sig == SIGINT || code == 130)) {
        remove(errf);
        return -1;
    }
    FILE *f = fopen(errf, "a");
    if (f) {
        if (sig) fprintf(f, "handsim sweep: `handsim run` of variant %04d was killed by signal %d\n", v, sig);
        else if (code == 0) {
            char why[1400];
            hs_error_format(&verr, why, sizeof why);
            fprintf(f, "handsim sweep: `handsim run` of variant %04d exited 0 but its results are not whole: %s\n", v,
                    why);
        } else fprintf(f, "handsim sweep: `handsim run` of variant %04d exited with status %d\n", v, code);
        fclose(f);
    }
    run_dir(c, v, final, sizeof final, "error.txt");
    own_rename(c->sw->own, errf, final);
    { /* failures are reported even with --quiet */
        char *e = fs_read_whole_file(final, NULL);
        const char *line = e ? e : "";
        size_t L = strcspn(line, "\n");
        fprintf(stderr, "%shandsim: variant %04d failed: %.*s\n", !c->quiet && isatty(2) ? "\r\033[K" : "", v, (int)L,
                line);
        free(e);
    }
    return 1;
}

/* Run the variants in list[0..n-1] with at most jobs at a time. */
static int run_pool(const struct ctx *c, const int *list, int n, int jobs, int *nfailed)
{
    struct bar b = {!c->quiet && isatty(2), c->sw->name, n, 0, 0, now_s(), 0};
    pid_t *pid = calloc((size_t)jobs, sizeof *pid);
    int *var = calloc((size_t)jobs, sizeof *var);
    if (!pid || !var) {
        free(pid);
        free(var);
        return HS_EINTERNAL;
    }
    int next = 0, running = 0, forwarded = 0;
    bar_draw(&b, 1);
    while (next < n || running > 0) {
        while (!g_signal && next < n && running < jobs) {
            int slot = 0;
            while (pid[slot]) slot++;
            pid_t p = launch(c, list[next], "run");
            if (p < 0) {
                fprintf(stderr, "handsim: cannot start a process: %s\n", strerror(errno));
                g_signal = SIGTERM;
                break;
            }
            pid[slot] = p, var[slot] = list[next++], running++;
        }
        if (running == 0) break;
        /* a signal to this process alone (kill, a closed ssh session's SIGHUP to the session leader,
         * a batch system's SIGTERM) is passed on to the running variants, once: each removes its
         * staging folder and exits */
        if (g_signal && !forwarded) {
            forwarded = 1;
            for (int s = 0; s < jobs; s++)
                if (pid[s]) kill(pid[s], g_signal);
        }
        int status;
        pid_t done = waitpid(-1, &status, 0);
        if (done < 0) {
            if (errno == EINTR) continue;
            break;
        }
        for (int s = 0; s < jobs; s++) {
            if (pid[s] != done) continue;
            pid[s] = 0, running--;
            int r = finish(c, var[s], status);
            if (r >= 0) b.done++;
            if (r > 0) b.failed++;
        }
        bar_draw(&b, 0);
    }
    bar_draw(&b, 1);
    bar_end(&b);
    free(pid);
    free(var);
    *nfailed = b.failed;
    return HS_OK;
}

/* `handsim check` on variant v's scene: a key the base scene does not know (a typo in the sweep
 * file creating hand.strenght) is the sweep file's error, reported at its line before anything
 * runs. Other complaints (a value out of range in this variant) are left to the run, which
 * reports them as that variant's failure. */
static int check_variant(const struct ctx *c, int v, struct hs_error *err)
{
    pid_t p = launch(c, v, "check");
    int status;
    if (p < 0) return hs_fail(err, HS_EINTERNAL, "", 0, "", "cannot start a process: %s", strerror(errno));
    while (waitpid(p, &status, 0) < 0 && errno == EINTR) {}
    char path[PATH_MAX + 16];
    run_dir(c, v, path, sizeof path, "check.txt");
    char *text = fs_read_whole_file(path, NULL);
    remove(path);
    int rc = HS_OK;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 2 && text && strstr(text, "unknown key")) {
        const struct sweep *sw = c->sw;
        int line = 0;
        const char *key = "";
        for (int q = 0; q < sw->nparams && !line; q++)
            for (int t = 0; t < sw->param[q].ntargets && !line; t++) {
                const struct sweep_target *tg = &sw->param[q].target[t];
                const char *leaf = strrchr(tg->key, '.');
                leaf = leaf ? leaf + 1 : tg->key;
                if (!tg->is_data && strstr(text, leaf)) line = tg->line, key = tg->key;
            }
        size_t L = strcspn(text, "\n");
        const char *msg = strncmp(text, "handsim: ", 9) == 0 ? text + 9 : text;
        if (msg != text) L -= 9;
        rc = hs_fail(err, HS_EINPUT, sw->path, line, key, "the scene does not accept this key (variant %04d: %.*s)", v,
                     (int)L, msg);
    }
    free(text);
    return rc;
}

/* ---- the sweep's folder ---------------------------------------------------------------------- */

/* The process that holds dir's lock, as its last "pid" line in the stamp says, if it is alive; 0 when
 * unknown (it may not have written it yet). */
static long lock_holder(const char *dir)
{
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%.4000s/" OWN_SWEEP_STAMP, dir);
    char *text = fs_read_whole_file(path, NULL);
    long pid = 0;
    for (const char *c = text; c && (c = strstr(c, "pid\t")) != NULL; c += 4)
        if (c == text || c[-1] == '\n') pid = strtol(c + 4, NULL, 10);
    free(text);
    return pid > 0 && (kill((pid_t)pid, 0) == 0 || errno == EPERM) ? pid : 0;
}

/* Take the sweep's folder dir: created when new (with its parents), locked (shared by the Slurm
 * tasks of one sweep, --task; exclusive otherwise), and checked to hold nothing but what a sweep
 * wrote there (owned.h: a folder is a sweep's by its stamp's records, never by the names of its
 * entries). Then its stamp is opened for the records of what this sweep writes. A second sweep
 * started into the same folder finds it locked and is refused with the holder's process id. The
 * lock is on the folder itself, so nothing is created in a folder that is then refused. */
static int claim_sweep_dir(struct ctx *c, const char *dir, int shared, int collect_only, struct hs_error *err)
{
    struct stat st;
    char failed[PATH_MAX];
    if (lstat(dir, &st) != 0) {
        if (errno != ENOENT) return hs_fail(err, HS_EINPUT, dir, 0, "-o", "%s", strerror(errno));
        if (fs_mkdir_p(dir, 1, failed, sizeof failed))
            return hs_fail(err, HS_EINPUT, failed, 0, "-o", "cannot create the folder: %s", strerror(errno));
        if (mkdir(dir, 0777) != 0 && errno != EEXIST)
            return hs_fail(err, HS_EINPUT, dir, 0, "-o", "cannot create the folder: %s", strerror(errno));
    } else if (!S_ISDIR(st.st_mode)) return hs_fail(err, HS_EINPUT, dir, 0, "-o", "exists and is not a folder");
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return hs_fail(err, HS_EINPUT, dir, 0, "-o", "cannot open the folder: %s", strerror(errno));
    if (flock(fd, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
        close(fd);
        long pid = 0;
        for (int i = 0; i < 100 && !pid; i++) { /* the holder writes its id once it has checked the folder */
            pid = lock_holder(dir);
            if (!pid) nanosleep(&(struct timespec){0, 50000000}, NULL);
        }
        if (pid)
            return hs_fail(err, HS_EINPUT, dir, 0, "-o",
                           "in use by PID %ld (another handsim sweep is writing there); "
                           "wait for it to end, or choose another folder",
                           pid);
        return hs_fail(err, HS_EINPUT, dir, 0, "-o",
                       "in use by another handsim sweep; wait for it to end, or choose another folder");
    }
    c->lock_fd = fd; /* (a file system without flock: on unlocked, as before) */
    char foreign[1024] = "", why[512] = "";
    /* --collect reads the variants' run folders and replaces nothing in them (it counts a damaged one as invalid) */
    int r = own_check_flags(dir, OWN_SWEEP_STAMP, collect_only ? OWN_SHALLOW : 0, foreign, sizeof foreign, why,
                            sizeof why);
    /* Slurm tasks of one sweep write side by side, each recording an entry before it makes it
     * (own_note, own_rename): an entry that appeared after this process read the stamp is recorded by
     * the time it reads the stamp again. A foreign entry stays foreign, so looking again for up to a
     * second only delays its refusal. */
    for (int k = 0; shared && r > 0 && k < 20; k++) {
        nanosleep(&(struct timespec){0, 50000000}, NULL);
        r = own_check_flags(dir, OWN_SWEEP_STAMP, collect_only ? OWN_SHALLOW : 0, foreign, sizeof foreign, why,
                            sizeof why);
    }
    if (r < 0) return hs_fail(err, HS_EINPUT, dir, 0, "-o", "cannot read the folder: %s", strerror(errno));
    if (r > 0)
        return hs_fail(err, HS_EINPUT, dir, 0, "-o",
                       "the folder holds '%s', which is not this sweep's (%s); a sweep writes only "
                       "into a new or empty folder, or one holding nothing but what handsim sweep "
                       "wrote there: choose another folder, or move that entry away",
                       foreign, why);
    static const char heading[] =
        "# handsim sweep folder: every entry a sweep writes here is recorded below (file SIZE "
        "FNV1A64 PATH, dir, link, any, run);\n# handsim sweep writes only into a folder holding "
        "nothing else, unchanged\n";
    char runs[PATH_MAX + 8];
    if (!realpath(dir, c->dir) || own_ledger_open(&c->own, c->dir, OWN_SWEEP_STAMP, heading))
        return hs_fail(err, HS_EINPUT, dir, 0, "-o", "cannot write the folder's stamp: %s", strerror(errno));
    char line[64];
    int n = snprintf(line, sizeof line, "pid\t%ld\n", (long)getpid());
    flock(c->own.fd, LOCK_EX);
    int w = (int)write(c->own.fd, line, (size_t)n);
    flock(c->own.fd, LOCK_UN);
    snprintf(runs, sizeof runs, "%s/runs", c->dir);
    if (w != n || own_note(&c->own, "dir", runs) || (mkdir(runs, 0777) != 0 && errno != EEXIST))
        return hs_fail(err, HS_EINPUT, runs, 0, "-o", "cannot create the folder: %s", strerror(errno));
    return HS_OK;
}

/* ---- the command ---------------------------------------------------------------------------- */

static int report(const struct hs_error *err)
{
    char buf[1400];
    hs_error_format(err, buf, sizeof buf);
    fprintf(stderr, "handsim: %s\n", buf);
    return err->status ? (int)err->status : 1;
}

static int sweep_main_in(int argc, char **argv, const char *on_interrupt, struct ctx *cp);

int sweep_main(int argc, char **argv) { return sweep_run_command(argc, argv, NULL); }

int sweep_run_command(int argc, char **argv, const char *on_interrupt)
{
    static struct ctx c;
    memset(&c, 0, sizeof c);
    c.lock_fd = -1;
    c.own.fd = -1;
    int rc = sweep_main_in(argc, argv, on_interrupt, &c);
    own_ledger_close(&c.own);
    if (c.lock_fd >= 0) close(c.lock_fd);
    return rc;
}

/* The command line of `handsim sweep`. */
struct sweep_args {
    const char *file, *outdir;
    int jobs, quiet, slurm, collect_only, task, chunk, draws;
    enum sweep_design design;
    char file_found[PATH_MAX];
};

/* Read the options and the sweep file's name into a: HS_OK, 1 (--help: done), or an error in err. */
static int parse_args(int argc, char **argv, struct sweep_args *a, struct hs_error *err)
{
    enum { O_CHUNK = 256, O_TASK, O_SLURM, O_COLLECT, O_DRAWS, O_DESIGN };
    static const struct option lo[] = {{"help", no_argument, 0, 'h'},
                                       {"out", required_argument, 0, 'o'},
                                       {"jobs", required_argument, 0, 'j'},
                                       {"chunk", required_argument, 0, O_CHUNK},
                                       {"task", required_argument, 0, O_TASK},
                                       {"quiet", no_argument, 0, 'q'},
                                       {"slurm", no_argument, 0, O_SLURM},
                                       {"collect", no_argument, 0, O_COLLECT},
                                       {"draws", required_argument, 0, O_DRAWS},
                                       {"design", required_argument, 0, O_DESIGN},
                                       {0, 0, 0, 0}};
    struct cli cl;
    a->task = -1;
    if (cli_begin(&cl, "sweep", argc, argv, "ho:j:q", lo, err)) return err->status;
    int ov, r = HS_OK;
    while (!r && (ov = cli_next(&cl, err)) != CLI_DONE) {
        switch (ov) {
        case CLI_ERROR: r = HS_EINPUT; break;
        case 'h':
            cli_end(&cl);
            usage(stdout);
            return 1;
        case 'o': a->outdir = cl.arg; break;
        case 'j': r = cli_int(cl.flag, cl.arg, 1, 4096, "a number of processes", &a->jobs, err); break;
        case O_CHUNK:
            r = cli_int(cl.flag, cl.arg, 1, SWEEP_MAX_VARIANTS, "a number of variants per job", &a->chunk, err);
            break;
        case O_TASK: r = cli_int(cl.flag, cl.arg, 0, SWEEP_MAX_VARIANTS, "a job's index", &a->task, err); break;
        case 'q': a->quiet = 1; break;
        case O_SLURM: a->slurm = 1; break;
        case O_COLLECT: a->collect_only = 1; break;
        case O_DRAWS: r = cli_int(cl.flag, cl.arg, 2, SWEEP_MAX_VARIANTS, "a number of draws", &a->draws, err); break;
        case O_DESIGN:
            if (strcmp(cl.arg, "rank") == 0) a->design = SWEEP_RANK;
            else if (strcmp(cl.arg, "sobol") == 0) a->design = SWEEP_SOBOL;
            else if (strcmp(cl.arg, "oat") == 0) a->design = SWEEP_OAT;
            else r = hs_fail(err, HS_EINPUT, "", 0, cl.flag, "expected rank, sobol or oat, not '%s'", cl.arg);
            break;
        default: break;
        }
    }
    char **ops;
    int nops = r ? 0 : cli_operands(&cl, &ops);
    if (nops > 1) r = hs_fail(err, HS_EINPUT, "", 0, ops[1], "one sweep file at a time (handsim sweep --help)");
    else if (nops == 1) hs_find_data_file(ops[0], a->file_found, sizeof a->file_found), a->file = a->file_found;
    cli_end(&cl);
    if (r) return r;
    if (a->file && (sweep_has_control(a->file) || (a->outdir && sweep_has_control(a->outdir))))
        return hs_fail(err, HS_EINPUT, "", 0, sweep_has_control(a->file) ? "sweep file" : "-o",
                       "holds a line break or control character: such a name cannot go into the variants' scene files "
                       "and scripts");
    if (a->slurm + a->collect_only + (a->task >= 0) > 1)
        return hs_fail(err, HS_EINPUT, "", 0, "--slurm", "--slurm, --task and --collect exclude one another");
    return HS_OK;
}

/* The variants of [from, to) that are not done (their folders written, stale results removed) into list. */
static int pending(const struct ctx *c, struct sweep *sw, int from, int to, int *list, int *nrun, int *nskip,
                   struct hs_error *err)
{
    *nrun = *nskip = 0;
    for (int v = from; v < to; v++) {
        char vd[PATH_MAX + 16], p[PATH_MAX + 32];
        run_dir(c, v, vd, sizeof vd, NULL);
        int changed = 0;
        if (sweep_write_variant(sw, v, vd, c->data, &changed, err)) return err->status;
        snprintf(p, sizeof p, "%s/out", vd);
        if (changed) fs_remove_tree(p, NULL, 0); /* a result of other values: never reused */
        /* done only if its results are the ones its run published, whole; anything else (a
         * truncated, edited or emptied results.tsv) is removed and run again */
        struct hs_error verr = {0};
        if (out_validate(p, &verr) == 0) {
            (*nskip)++;
            continue;
        }
        fs_remove_tree(p, NULL, 0);
        snprintf(p, sizeof p, "%s/error.txt", vd);
        remove(p);
        list[(*nrun)++] = v;
    }
    return HS_OK;
}

/* from_nominal (sweep_nominal.c): variant 0 first, alone, then its figures into the draws' scenes. A Slurm task
 * without variant 0 waits for task 0 to finish it: every task must write the same draws. HS_OK (the nominal's
 * failure counted in *nfailed), an error, or HS_ECANCELLED when a signal stopped it. */
static int nominal_first(struct ctx *c, struct sweep *sw, int from, int *nfailed, struct hs_error *err)
{
    char outd[PATH_MAX + 16], errf[PATH_MAX + 16], res[PATH_MAX + 32];
    run_dir(c, 0, outd, sizeof outd, "out");
    run_dir(c, 0, errf, sizeof errf, "error.txt");
    int list[1], nrun = 0, nskip = 0, rc = from == 0 ? pending(c, sw, 0, 1, list, &nrun, &nskip, err) : HS_OK;
    struct hs_error verr = {0};
    g_pool = 1;
    if (!rc && nrun && run_pool(c, list, 1, 1, nfailed)) rc = hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory");
    while (!rc && from > 0 && !g_signal && out_validate(outd, &verr) != 0 && access(errf, F_OK) != 0)
        nanosleep(&(struct timespec){2, 0}, NULL); /* task 0 runs the nominal */
    g_pool = 0;
    if (rc || g_signal) return rc ? rc : HS_ECANCELLED;
    snprintf(res, sizeof res, "%s/results.tsv", outd);
    sweep_nominal_take(sw, res);
    return HS_OK;
}

/* Run this machine's share of the variants (all, or --task's chunk): the exit status to return, or -1
 * to go on to the collect. */
static int run_local(struct ctx *c, struct sweep *sw, const struct sweep_args *a, int chunk, const char *on_interrupt,
                     int *nfailed)
{
    struct hs_error err = {0};
    int from = 0, to = sw->nvariants, jobs = a->jobs;
    if (a->task >= 0) {
        from = a->task * chunk;
        if (from >= sw->nvariants) {
            hs_fail(&err, HS_EINPUT, "", 0, "--task",
                    "task %d of chunk %d starts past the last variant (%d variants: tasks 0 to %d)", a->task, chunk,
                    sw->nvariants, (sw->nvariants + chunk - 1) / chunk - 1);
            return report(&err);
        }
        to = from + chunk < sw->nvariants ? from + chunk : sw->nvariants;
    }
    if (jobs == 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        jobs = n > 0 ? (int)n : 1;
    }
    int nominal_failed = 0;
    if (sw->nnominal) {
        int r = nominal_first(c, sw, from, &nominal_failed, &err);
        if (r == HS_ECANCELLED) {
            fprintf(stderr, "\nhandsim: %s\n",
                    on_interrupt ? on_interrupt : "sweep interrupted; run it again to resume");
            return 128 + g_signal;
        }
        if (r) return report(&err);
    }
    int *list = malloc((size_t)(to - from) * sizeof *list), nrun = 0, nskip = 0;
    if (!list) return report(&(struct hs_error){HS_EINTERNAL, "", 0, "", "out of memory"});
    if (pending(c, sw, from, to, list, &nrun, &nskip, &err)) {
        free(list);
        return report(&err);
    }
    /* From here a stopping signal is the sweep's (sweep_signal): the check's child writes into the
     * folder too, so a signal during it must not clean the folder up under it; it is taken, the
     * check finishes, and the pool then starts nothing. */
    g_pool = 1;
    /* the check runs a variant that applies its values (a registry sweep's variant 0 applies none) */
    int probe = nrun > 1 && sw->design && list[0] == 0 ? list[1] : nrun > 0 ? list[0] : -1;
    if (probe >= 0 && !g_signal && check_variant(c, probe, &err)) {
        g_pool = 0;
        free(list);
        return report(&err);
    }
    double t0 = now_s();
    if (jobs > nrun && nrun > 0) jobs = nrun;
    int rc = nrun ? run_pool(c, list, nrun, jobs, nfailed) : 0;
    g_pool = 0;
    free(list);
    *nfailed += nominal_failed;
    if (rc) return report(&(struct hs_error){HS_EINTERNAL, "", 0, "", "out of memory"});
    if (g_signal) {
        fprintf(stderr, "\nhandsim: %s\n",
                on_interrupt ? on_interrupt
                             : "sweep interrupted; run the same command again to "
                               "resume (finished variants are kept)");
        return 128 + g_signal;
    }
    if (!a->quiet)
        fprintf(stderr, "handsim: %s: ran %d variant%s in %.1f s on %d process%s (%d already done), %d failed\n",
                sw->name, nrun, nrun == 1 ? "" : "s", now_s() - t0, jobs, jobs == 1 ? "" : "es", nskip, *nfailed);
    return a->task >= 0 ? (*nfailed ? 1 : 0) : -1;
}

/* Load the sweep file and take its folder: HS_OK, or an error in err (sw freed). */
static int prepare(struct ctx *c, struct sweep *sw, const struct sweep_args *a, struct hs_error *err)
{
    c->sw = sw;
    c->quiet = a->quiet;
    hs_data_dir(c->data, sizeof c->data);
    char abs[PATH_MAX];
    if (realpath(c->data, abs)) snprintf(c->data, sizeof c->data, "%s", abs);
    if (hs_self_exe(c->exe, sizeof c->exe))
        return hs_fail(err, HS_EINTERNAL, "/proc/self/exe", 0, "", "cannot find the handsim binary");
    if (sweep_load_with(a->file, c->data, a->draws, a->design, sw, err)) return err->status;
    int r = HS_OK;
    if ((a->draws || a->design) && !sw->design)
        r = hs_fail(err, HS_EINPUT, a->file, 0, a->draws ? "--draws" : "--design",
                    "is for a registry sweep (mode = \"registry\")");
    c->draws = a->draws, c->design = a->design;
    sw->data_hash = sweep_data_hash(c->data);
    char dir[PATH_MAX], cwd[PATH_MAX];
    if (a->outdir) snprintf(dir, sizeof dir, "%s", a->outdir);
    else snprintf(dir, sizeof dir, "out/sweeps/%s", sw->name);
    if (!r && a->slurm &&
        (!sweep_slurm_path_ok(dir) || (dir[0] != '/' && (!getcwd(cwd, sizeof cwd) || !sweep_slurm_path_ok(cwd)))))
        r = hs_fail(err, HS_EINPUT, "", 0, "-o",
                    "a Slurm script cannot name this folder in its #SBATCH lines (letters, "
                    "digits, spaces and /._+,=@:~- only)");
    if (!r) r = claim_sweep_dir(c, dir, a->task >= 0, a->collect_only, err);
    if (r) {
        sweep_free(sw);
        return r;
    }
    sw->own = &c->own;
    return HS_OK;
}

static int sweep_main_in(int argc, char **argv, const char *on_interrupt, struct ctx *c)
{
    struct sweep_args a;
    memset(&a, 0, sizeof a);
    struct hs_error err = {0};
    int r = parse_args(argc, argv, &a, &err);
    if (r == 1) return 0; /* --help */
    if (r) return report(&err);
    if (!a.file) {
        usage(stderr);
        return 2;
    }
    static struct sweep sw;
    if (prepare(c, &sw, &a, &err)) return report(&err);
    const int chunk = a.chunk ? a.chunk : sw.chunk;
    int rc = 0;
    if (a.slurm) {
        char sweep_abs[PATH_MAX];
        if (!realpath(a.file, sweep_abs)) snprintf(sweep_abs, sizeof sweep_abs, "%s", a.file);
        if (sweep_slurm_write(&sw, c->dir, c->exe, c->data, c->draws, c->design, sweep_abs, chunk, &err))
            rc = report(&err);
        sweep_free(&sw);
        return rc;
    }
    int nfailed = 0, nmissing = 0;
    if (!a.collect_only && (rc = run_local(c, &sw, &a, chunk, on_interrupt, &nfailed)) >= 0) {
        sweep_free(&sw);
        return rc;
    }
    if (sweep_collect(&sw, c->dir, &nfailed, &nmissing, &err)) {
        sweep_free(&sw);
        return report(&err);
    }
    if (!a.quiet || nfailed || nmissing)
        fprintf(stderr, "handsim: wrote %s/sweep.tsv and %s/summary.md (%d variants: %d failed, %d not run)\n", c->dir,
                c->dir, sw.nvariants, nfailed, nmissing);
    sweep_free(&sw);
    return nfailed || nmissing ? 1 : 0;
}
