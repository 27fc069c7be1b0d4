/* cmd_plan.c: `handsim plan PROFILE PLAN -o DIR` (plan.h, docs/plan.md).
 *
 * How it works. The profile (one `hand = { ... };` group) and the plan are read through scene.c, so
 * every complaint names file:line: key. For each task and intervention a scene is generated: the
 * profile's hand with the intervention's surgeries appended to its own, and the task's experiment
 * (finger for the two postures, lateral_pinch, palmar_dynamic over the task's objects, key_pinch and
 * tip_pinch on the pinch meter). Each scene gets a sweep file: of the registry of estimates, or whose
 * parameter list is the plan's own, written on the same lines as in the plan (so that the sweep
 * loader's messages, relocated to the plan's file, name the plan's lines), with the task's draws and
 * the plan's seed. The sweeps run through sweep_main (local processes);
 * their sweep.tsv files give one figure per draw, from which the table is made.
 *
 * The files: this one holds the command (its options, where the units live, running them, the run
 * record: one struct plan_run, a function per step); plan_read.c the profile and plan, plan_text.c the generated text, plan_units.c the units'
 * tables, statistics and child processes, plan_report.c the ranking and PLAN.md (plan_internal.h). */
#define _XOPEN_SOURCE 700 /* realpath */
#include "plan.h"
#include "plan_internal.h"
#include "view_plan.h"
#include "fsutil.h"
#include "output.h"
#include "owned.h"
#include "paths.h"
#include "cliopt.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- the command --------------------------------------------------------------------------- */

static void usage(FILE *f)
{
    fprintf(
        f,
        "usage: handsim plan PROFILE PLAN -o DIR [--jobs N] [--slurm | --collect] [--viewer] [--quiet]\n"
        "  Compare a patient's candidate interventions per task draw by draw (paired draws of what is estimated:\n"
        "  the registry of estimates, or the plan's parameters), with each pair's probability of one beating the\n"
        "  other and its 95%% Wilson interval, ranked only where that is decisive (docs/plan.md). PROFILE: a file\n"
        "  with one hand = { ... }; group (scenes/README.md, \"Patient profile\"); PLAN: interventions, tasks,\n"
        "  draws (default 64), and optionally parameters and seed. Every intervention x task is a sweep in "
        "DIR/units/.\n"
        "  -o DIR      the output folder (published whole: PLAN.md with its bottom line first, results.tsv,\n"
        "              comparisons.tsv, table.md, stills/, units/)\n"
        "  --jobs N    processes at a time (default: the online cores)\n"
        "  --slurm     write the sweeps with their Slurm scripts into DIR.units/ and DIR.units/submit.sh, which\n"
        "              submits them and then the plan's collect step (DIR.units/plan-collect.sh); nothing runs here\n"
        "  --collect   read the sweeps of DIR.units/ (done) and publish DIR\n"
        "  --viewer    also DIR/view.html: each intervention x task at its median draw in the 3D player, chosen\n"
        "              from a list (docs/viewer.md; needs make viewer)\n"
        "  --quiet     no progress lines\n"
        "exit status: 0 done, 1 some draws failed (PLAN.md counts them), 2 bad input (file:line: key: what is\n"
        "wrong), 4 internal, 128+signal interrupted\n");
}

static int report_err(const struct hs_error *err)
{
    char buf[1400];
    hs_error_format(err, buf, sizeof buf);
    fprintf(stderr, "handsim: %s\n", buf);
    return err->status ? (int)err->status : 1;
}

/* The absolute path path will have (its parent resolved; the parent may not exist yet: then the
 * current folder is prefixed to a relative path). */
static void abs_path_of(const char *path, char *out, size_t n)
{
    char parent[PATH_MAX], r[PATH_MAX], cwd[PATH_MAX];
    snprintf(parent, sizeof parent, "%s", path);
    char *sl = strrchr(parent, '/');
    const char *base = sl ? sl + 1 : path;
    if (sl) *sl = '\0';
    if (realpath(sl ? (parent[0] ? parent : "/") : ".", r))
        snprintf(out, n, "%.3000s/%.1000s", strcmp(r, "/") ? r : "", base);
    else if (path[0] != '/' && getcwd(cwd, sizeof cwd)) snprintf(out, n, "%.3000s/%.1000s", cwd, path);
    else snprintf(out, n, "%s", path);
}

/* --slurm: everything the scripts will name checked before anything is written (a refused name leaves
 * nothing behind): the units' folder in the sweeps' #SBATCH lines, and the paths the plan's own
 * scripts quote. */
static int slurm_names_ok(const char *uroot, const char *const *q, int nq, struct hs_error *err)
{
    char ua[PATH_MAX];
    abs_path_of(uroot, ua, sizeof ua);
    if (!sweep_slurm_path_ok(ua))
        return hs_fail(err, HS_EINPUT, ua, 0, "--slurm",
                       "a Slurm script cannot name this folder in its #SBATCH lines "
                       "(letters, digits, spaces and /._+,=@:~- only)");
    for (int k = 0; k < nq; k++)
        if (strchr(q[k], '\'') || strpbrk(q[k], "\n\r"))
            return hs_fail(err, HS_EINPUT, q[k], 0, "--slurm",
                           "a path with a quote or line break cannot go into the scripts");
    return HS_OK;
}

/* --slurm: DIR.units made (or taken again, when it holds nothing but what a plan's --slurm recorded
 * there: owned.h) with its stamp opened for the records of what this run writes. *created: it is
 * new (so a later refusal removes it whole). */
static int claim_units(const char *uroot, struct own_ledger *l, int *created, struct hs_error *err)
{
    struct stat st;
    char foreign[1024] = "", why[512] = "", abs[PATH_MAX];
    *created = lstat(uroot, &st) != 0;
    if (!*created) {
        if (!S_ISDIR(st.st_mode)) return hs_fail(err, HS_EINPUT, uroot, 0, "-o", "exists and is not a folder");
        int r = own_check(uroot, OWN_PLAN_STAMP, foreign, sizeof foreign, why, sizeof why);
        if (r < 0) return hs_fail(err, HS_EINPUT, uroot, 0, "-o", "cannot read the folder: %s", strerror(errno));
        if (r > 0)
            return hs_fail(err, HS_EINPUT, uroot, 0, "-o",
                           "the folder holds '%s', which is not this plan's (%s): choose "
                           "another -o, or move that entry away",
                           foreign, why);
    } else if (fs_mkdir_p(uroot, 0, NULL, 0))
        return hs_fail(err, HS_EINPUT, uroot, 0, "-o", "cannot create the folder: %s", strerror(errno));
    static const char heading[] =
        "# the units of a handsim plan run by Slurm: every entry handsim plan --slurm writes here is "
        "recorded below;\n# it writes only into a folder holding nothing else, unchanged\n";
    if (!realpath(uroot, abs) || own_ledger_open(l, abs, OWN_PLAN_STAMP, heading))
        return hs_fail(err, HS_EINPUT, uroot, 0, "-o", "cannot write the folder's stamp: %s", strerror(errno));
    snprintf(l->root, sizeof l->root, "%s", uroot); /* the paths below are built from uroot as given */
    return HS_OK;
}

/* Record every folder of rel under the units' root (task, intervention, objectK). */
static int note_dirs(const struct own_ledger *l, const char *uroot, const char *rel)
{
    char p[PATH_MAX + 300];
    int n = snprintf(p, sizeof p, "%s/", uroot);
    for (const char *c = rel; n > 0 && (size_t)n < sizeof p; c++) {
        if (*c == '/' || !*c) {
            p[n] = '\0';
            if (own_note(l, "dir", p)) return -1;
            if (!*c) break;
        }
        p[n++] = *c;
    }
    return 0;
}

/* ---- one run of the command: its options, where its units live, the units, the outcome ------- */

enum plan_mode { MODE_LOCAL, MODE_SLURM, MODE_COLLECT };

struct plan_run {
    const char *profile, *planfile, *outdir, *jobs;
    int quiet, viewer;
    enum plan_mode mode;
    char prof_found[PATH_MAX], plan_found[PATH_MAX], data[PATH_MAX], plan_abs[PATH_MAX], prof_abs[PATH_MAX];
    struct plan p;
    struct out *o; /* the published folder (local and --collect) */
    char uroot[PATH_MAX], ulabel[PATH_MAX];
    struct own_ledger ledger; /* --slurm: DIR.units' stamp */
    int units_created;
    struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS];
    int any_failed;
    struct sbuf submit; /* --slurm: every unit's array and collect job, then the plan's collect */
    struct hs_error err;
};

/* The options and operands into r: 0 to go on, else the exit status (-1: --help, printed). */
static int parse_args(struct plan_run *r, int argc, char **argv)
{
    enum { O_SLURM = 256, O_COLLECT, O_VIEWER };
    static const struct option lo[] = {{"help", no_argument, 0, 'h'},        {"out", required_argument, 0, 'o'},
                                       {"jobs", required_argument, 0, 'j'},  {"quiet", no_argument, 0, 'q'},
                                       {"slurm", no_argument, 0, O_SLURM},   {"collect", no_argument, 0, O_COLLECT},
                                       {"viewer", no_argument, 0, O_VIEWER}, {0, 0, 0, 0}};
    struct hs_error *err = &r->err;
    struct cli c;
    if (cli_begin(&c, "plan", argc, argv, "ho:j:q", lo, err)) return report_err(err);
    int v, rc = HS_OK, njobs = 0;
    while (!rc && (v = cli_next(&c, err)) != CLI_DONE) {
        if (v == CLI_ERROR) rc = HS_EINPUT;
        else if (v == 'h') {
            cli_end(&c);
            usage(stdout);
            return -1;
        } else if (v == 'o') r->outdir = c.arg;
        else if (v == 'j') {
            rc = cli_int(c.flag, c.arg, 1, 4096, "a number of processes", &njobs, err);
            r->jobs = c.arg;
        } else if (v == 'q') r->quiet = 1;
        else if (v == O_VIEWER) r->viewer = 1;
        else if (v == O_SLURM || v == O_COLLECT) {
            const enum plan_mode m = v == O_SLURM ? MODE_SLURM : MODE_COLLECT;
            if (r->mode != MODE_LOCAL && r->mode != m)
                rc = hs_fail(err, HS_EINPUT, "", 0, c.flag, "--slurm and --collect exclude one another");
            r->mode = m;
        }
    }
    char **ops;
    int nops = rc ? 0 : cli_operands(&c, &ops);
    if (nops > 2) rc = hs_fail(err, HS_EINPUT, "", 0, ops[2], "one profile and one plan (handsim plan --help)");
    if (!rc && nops >= 1) hs_find_data_file(ops[0], r->prof_found, sizeof r->prof_found), r->profile = r->prof_found;
    if (!rc && nops >= 2) hs_find_data_file(ops[1], r->plan_found, sizeof r->plan_found), r->planfile = r->plan_found;
    cli_end(&c);
    if (rc) return report_err(err);
    if (!r->profile || !r->planfile || !r->outdir) {
        usage(stderr);
        return 2;
    }
    char view_exe[PATH_MAX]; /* --viewer: the template built and a binary that draws, before anything runs */
    if (r->viewer && plan_view_check(view_exe, sizeof view_exe, err)) return report_err(err);
    return 0;
}

/* The profile, the plan, the shipped protocols and the registry's fixed rows, all checked (plan_validate) before
 * anything is written: HS_OK or the error in r->err. */
static int read_inputs(struct plan_run *r)
{
    struct plan *p = &r->p;
    hs_data_dir(r->data, sizeof r->data);
    p->viewer = r->viewer;
    int rc = plan_read_profile(r->profile, r->data, p, &r->err);
    if (!rc) rc = plan_read_plan(r->planfile, r->data, p, &r->err);
    if (!rc) rc = plan_read_protocols(r->data, p, &r->err);
    if (!rc) rc = plan_registry_fix(r->data, p, &r->err);
    if (!rc && !p->params.oom && !p->hand.oom && r->mode != MODE_COLLECT)
        rc = plan_validate(p, r->planfile, r->data, &r->err);
    if (!rc && (p->params.oom || p->hand.oom)) rc = hs_fail(&r->err, HS_EINTERNAL, "", 0, "", "out of memory");
    if (!realpath(r->planfile, r->plan_abs)) snprintf(r->plan_abs, sizeof r->plan_abs, "%s", r->planfile);
    if (!realpath(r->profile, r->prof_abs)) snprintf(r->prof_abs, sizeof r->prof_abs, "%s", r->profile);
    return rc;
}

/* Where the units live: inside the published folder when they run here; beside it, in DIR.units/, with --slurm
 * (the jobs write there, long after this process) and --collect (which reads them). */
static int open_units_root(struct plan_run *r)
{
    struct hs_error *err = &r->err;
    if (r->mode == MODE_LOCAL) {
        if (!(r->o = out_begin(r->outdir, "plan", err))) return err->status ? (int)err->status : HS_EINTERNAL;
        out_path(r->o, "units", r->uroot, sizeof r->uroot);
        snprintf(r->ulabel, sizeof r->ulabel, "units");
        return HS_OK;
    }
    char od[PATH_MAX];
    snprintf(od, sizeof od, "%s", r->outdir);
    size_t L = strlen(od);
    while (L > 1 && od[L - 1] == '/') od[--L] = '\0';
    if (snprintf(r->uroot, sizeof r->uroot, "%s.units", od) >= (int)sizeof r->uroot) r->uroot[0] = '\0';
    const char *base = strrchr(r->uroot, '/');
    snprintf(r->ulabel, sizeof r->ulabel, "%s", base ? base + 1 : r->uroot);
    char stamp[PATH_MAX + 32];
    snprintf(stamp, sizeof stamp, "%s/" OWN_PLAN_STAMP, r->uroot);
    int rc = HS_OK;
    if (r->mode == MODE_SLURM) {
        char exe[PATH_MAX] = "", dabs[PATH_MAX], oabs[PATH_MAX];
        hs_self_exe(exe, sizeof exe);
        if (!realpath(r->data, dabs)) snprintf(dabs, sizeof dabs, "%s", r->data);
        abs_path_of(od, oabs, sizeof oabs);
        const char *q[5] = {dabs, exe, r->prof_abs, r->plan_abs, oabs};
        rc = slurm_names_ok(r->uroot, q, 5, err);
        if (!rc) rc = claim_units(r->uroot, &r->ledger, &r->units_created, err);
    } else if (access(stamp, F_OK) != 0)
        rc = hs_fail(err, HS_EINPUT, r->uroot, 0, "--collect",
                     "no plan units here: run handsim plan with --slurm and "
                     "the jobs of its submit.sh first");
    if (!rc && r->mode == MODE_COLLECT && !(r->o = out_begin(r->outdir, "plan", err))) rc = err->status;
    return rc;
}

/* One unit's scene and sweep file: written into dir (or, with --collect, found there as this profile and plan
 * make them), and the sweep loaded as a check (a bad parameter is the plan's error at its line). */
static int prepare_unit(struct plan_run *r, int t, int i, int k, const char *rel, const char *dir)
{
    const struct plan *p = &r->p;
    struct hs_error *err = &r->err;
    char path[PATH_MAX + 460];
    struct sbuf sc = {0}, sw = {0};
    int rc = HS_OK;
    plan_scene_text(p, &p->task[t], &p->iv[i], k, &sc);
    plan_sweep_text(p, &p->task[t], &p->iv[i], &sw);
    if (sc.oom || sw.oom) rc = hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
    if (!rc && r->mode == MODE_COLLECT) {
        /* the units must be the ones this profile and plan make */
        snprintf(path, sizeof path, "%s/scene.cfg", dir);
        char *was = fs_read_whole_file(path, NULL);
        snprintf(path, sizeof path, "%s/sweep.cfg", dir);
        char *was_sw = fs_read_whole_file(path, NULL);
        if (!was || !was_sw || strcmp(was, sc.p) || strcmp(was_sw, sw.p))
            rc = hs_fail(err, HS_EINPUT, dir, 0, "--collect",
                         "%s: the profile or the plan changed since --slurm wrote this "
                         "unit (or it is missing): run --slurm and the jobs again",
                         rel);
        free(was);
        free(was_sw);
    } else if (!rc) {
        if (fs_mkdir_p(dir, 0, NULL, 0) || note_dirs(&r->ledger, r->uroot, rel))
            rc = hs_fail(err, HS_EINTERNAL, dir, 0, "", "cannot create: %s", strerror(errno));
        snprintf(path, sizeof path, "%s/scene.cfg", dir);
        if (!rc && own_write(&r->ledger, path, sc.p, sc.n))
            rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write: %s", strerror(errno));
        snprintf(path, sizeof path, "%s/sweep.cfg", dir);
        if (!rc && own_write(&r->ledger, path, sw.p, sw.n))
            rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write: %s", strerror(errno));
    }
    free(sc.p);
    free(sw.p);
    snprintf(path, sizeof path, "%s/sweep.cfg", dir);
    static struct sweep check;
    if (!rc && r->mode != MODE_COLLECT && sweep_load(path, r->data, &check, err)) {
        /* the sweep file holds the plan's parameters on the plan's lines */
        if (strcmp(err->file, path) == 0)
            snprintf(err->file, sizeof err->file, "%.*s", (int)sizeof err->file - 1, r->planfile);
        rc = err->status ? (int)err->status : HS_EINPUT;
    }
    sweep_free(&check);
    /* (the model's own checks of every intervention and parameter: plan_validate, in read_inputs) */
    return rc;
}

/* One unit's sweep, set going: queued for the pool (local; its folder recorded in the plan's stamp first), scheduled
 * (--slurm: the sweep writes its scripts, and submit.sh gets its lines) or nothing to do (--collect). HS_OK, the
 * error, or (*stopped) the sweep's own exit status, said already. */
static int queue_unit(struct plan_run *r, int t, const char *rel, const char *dir, struct plan_job *job, int *njob,
                      int *stopped)
{
    struct plan_job j = {.draws = r->p.task[t].ndraws};
    snprintf(j.sweep_dir, sizeof j.sweep_dir, "%s/sweep", dir);
    snprintf(j.sweep_cfg, sizeof j.sweep_cfg, "%s/sweep.cfg", dir);
    snprintf(j.rel, sizeof j.rel, "%s", rel);
    if (r->mode == MODE_COLLECT) return HS_OK;
    /* a stopped plan keeps nothing: its folder is published whole or not at all */
    if (own_note(&r->ledger, "sweep", j.sweep_dir))
        return hs_fail(&r->err, HS_EINTERNAL, j.sweep_dir, 0, "", "cannot record it: %s", strerror(errno));
    if (r->mode == MODE_LOCAL) {
        job[(*njob)++] = j;
        return HS_OK;
    }
    const char *cargs[8] = {j.sweep_cfg, "-o", j.sweep_dir, "--quiet", "--slurm", NULL};
    char *args[8]; /* sweep_main's type; it does not write the strings (memcpy: no const cast) */
    memcpy(args, cargs, sizeof args);
    int s = sweep_run_command(5, args, "plan interrupted: nothing is kept; run the same command again to start over");
    if (s != 0) {
        *stopped = s;
        return s;
    }
    plan_sb_add(&r->submit,
                "jid=$(sbatch --parsable '%s/sweep/sweep.sbatch')\n"
                "deps=\"$deps:$(sbatch --parsable --dependency=afterany:$jid '%s/sweep/collect.sh')\"\n",
                rel, rel);
    return HS_OK;
}

/* Unit (t, i)'s figures: the sweep table of intervention src's unit (src == i: its own; else the unit it repeats),
 * whose folder is rel, dir (local and --collect: after its sweep ended). */
static int read_unit(struct plan_run *r, int t, int i, int src, int k, const char *rel, const char *dir)
{
    const struct plan *p = &r->p;
    char path[PATH_MAX + 460];
    snprintf(path, sizeof path, "%s/sweep/sweep.tsv", dir);
    if (r->mode == MODE_COLLECT && access(path, F_OK) != 0)
        return hs_fail(&r->err, HS_EINPUT, path, 0, "--collect",
                       "%s has not been collected yet (its sweep's collect.sh)", rel);
    int rc = plan_read_unit(path, &p->task[t], &p->iv[src], p->task[t].ndraws, k, &r->unit[t][i], &r->err);
    if (!rc) r->any_failed |= r->unit[t][i].nruns_failed > 0;
    return rc;
}

/* The processes the units' sweeps take: --jobs, or the online cores. */
static int pool_procs(const struct plan_run *r)
{
    long n = r->jobs ? atol(r->jobs) : sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 && n <= 4096 ? (int)n : 1;
}

/* The folder of unit (t, i, object k) under the units' root (rel) and its path (dir). */
static void unit_dir(const struct plan_run *r, int t, int i, int k, char *rel, size_t nrel, char *dir, size_t ndir)
{
    plan_unit_rel(&r->p, t, i, k, rel, nrel);
    snprintf(dir, ndir, "%s/%s", r->uroot, rel);
}

/* A unit whose scene and sweep are those of intervention src's unit (plan_unit_copy_of): its runs are src's, read from
 * there, and its folder says so (same_as.txt beside its scene.cfg and sweep.cfg). */
static int read_copy(struct plan_run *r, int t, int i, int src, int k, const char *dir)
{
    const struct plan *p = &r->p;
    const struct task *tk = &p->task[t];
    char path[PATH_MAX + 700], from[256], from_dir[PATH_MAX + 300];
    unit_dir(r, t, src, k, from, sizeof from, from_dir, sizeof from_dir);
    if (r->mode != MODE_COLLECT) {
        struct sbuf note = {0};
        plan_sb_add(&note,
                    "This unit's scene.cfg and sweep.cfg are those of %s/%s/ but for the intervention's name: the same "
                    "hand, case and draws, as %s and %s differ only where task %s does not look. handsim plan ran "
                    "them once; this unit's figures are that unit's runs (docs/plan.md, \"Units that repeat "
                    "another\").\n",
                    r->ulabel, from, p->iv[i].name, p->iv[src].name, tk->name);
        snprintf(path, sizeof path, "%s/same_as.txt", dir);
        const int w = note.oom || own_write(&r->ledger, path, note.p, note.n);
        free(note.p);
        if (w) return hs_fail(&r->err, HS_EINTERNAL, path, 0, "", "cannot write: %s", strerror(errno));
    }
    return r->mode == MODE_SLURM ? HS_OK : read_unit(r, t, i, src, k, from, from_dir);
}

/* Every unit, task by task (a grasp: one per object): each written and checked before any runs, the sweeps run
 * (side by side, plan_pool_run) or scheduled, then their tables read; a unit that repeats another's scene and sweep
 * reads that one's runs. */
static int run_units(struct plan_run *r, int *stopped)
{
    const struct plan *p = &r->p;
    plan_sb_add(
        &r->submit,
        "#!/bin/bash\n# Submit every sweep of the plan %s to Slurm, then the plan's collect step once they are all\n"
        "# done (it publishes the plan's folder). Without Slurm: run each unit's sweep/sweep.sbatch with\n"
        "# SLURM_ARRAY_TASK_ID=0.. and its sweep/collect.sh by hand, then bash plan-collect.sh.\nset -eu\n"
        "cd \"$(dirname \"$0\")\"\ndeps=\"\"\n",
        r->plan_abs);
    struct plan_job *job = calloc((size_t)PLAN_MAX_TASKS * PLAN_MAX_INTERVENTIONS * PLAN_MAX_OBJECTS, sizeof *job);
    if (!job) return hs_fail(&r->err, HS_EINTERNAL, "", 0, "", "out of memory");
    int rc = HS_OK, njob = 0;
    char rel[256], dir[PATH_MAX + 300];
    for (int t = 0; t < p->ntask && !rc; t++)
        for (int i = 0; i < p->nint && !rc; i++) {
            /* a grasp's objects differ in the task only: the interventions' hands decide for all of them */
            const int src = plan_unit_copy_of(p, &p->task[t], i, 0);
            r->unit[t][i].copy_of = src != i ? src + 1 : 0;
            const int nk = p->task[t].kind == KIND_GRASP ? p->task[t].nobj : 1;
            for (int k = 0; k < nk && !rc; k++) {
                unit_dir(r, t, i, k, rel, sizeof rel, dir, sizeof dir);
                rc = prepare_unit(r, t, i, k, rel, dir);
                if (!rc && src == i) rc = queue_unit(r, t, rel, dir, job, &njob, stopped);
            }
        }
    if (!rc && njob) rc = plan_pool_run(job, njob, pool_procs(r), r->quiet, stopped);
    free(job);
    for (int t = 0; t < p->ntask && !rc; t++)
        for (int i = 0; i < p->nint && !rc; i++) {
            const int src = plan_unit_runs_of(&r->unit[t][i], i);
            const int nk = p->task[t].kind == KIND_GRASP ? p->task[t].nobj : 1;
            for (int k = 0; k < nk && !rc; k++) {
                unit_dir(r, t, i, k, rel, sizeof rel, dir, sizeof dir);
                if (src != i) rc = read_copy(r, t, i, src, k, dir);
                else if (r->mode != MODE_SLURM) rc = read_unit(r, t, i, i, k, rel, dir);
            }
            plan_finish_unit(&p->task[t], p->task[t].ndraws, &r->unit[t][i]);
        }
    return rc;
}

/* --slurm: the plan's own collect script (this binary, the data folder, the profile, the plan and DIR by absolute
 * path; every path was checked for quotes and line breaks before anything was written) and submit.sh. */
static int write_slurm_scripts(struct plan_run *r)
{
    struct hs_error *err = &r->err;
    char exe[PATH_MAX] = "", dabs[PATH_MAX], oabs[PATH_MAX + 8], ub[PATH_MAX];
    hs_self_exe(exe, sizeof exe);
    if (!realpath(r->data, dabs)) snprintf(dabs, sizeof dabs, "%s", r->data);
    if (realpath(r->uroot, ub)) {
        size_t n = strlen(ub);
        snprintf(oabs, sizeof oabs, "%.*s", n > 6 ? (int)(n - 6) : 0, ub); /* DIR.units less ".units" */
    } else snprintf(oabs, sizeof oabs, "%s", r->outdir);
    struct sbuf col = {0};
    plan_sb_add(
        &col,
        "#!/bin/bash\n# The plan's collect step: reads the units' sweep.tsv and publishes the plan's folder.\nset -u\n"
        "export HANDSIM_DATA='%s'\nexec '%s' plan '%s' '%s' -o '%s' --collect --quiet%s\n",
        dabs, exe, r->prof_abs, r->plan_abs, oabs, r->viewer ? " --viewer" : "");
    plan_sb_add(&r->submit,
                "sbatch --dependency=afterany$deps --job-name=handsim-plan-collect --ntasks=1 --cpus-per-task=1 "
                "--output=plan-collect.log plan-collect.sh\n");
    char sp[PATH_MAX + 32];
    int rc = HS_OK;
    snprintf(sp, sizeof sp, "%s/plan-collect.sh", r->uroot);
    if (col.oom || own_write(&r->ledger, sp, col.p, col.n) || chmod(sp, 0777 & ~fs_umask()))
        rc = hs_fail(err, HS_EINTERNAL, sp, 0, "", "cannot write: %s", strerror(errno));
    snprintf(sp, sizeof sp, "%s/submit.sh", r->uroot);
    if (!rc && (r->submit.oom || own_write(&r->ledger, sp, r->submit.p, r->submit.n) || chmod(sp, 0777 & ~fs_umask())))
        rc = hs_fail(err, HS_EINTERNAL, sp, 0, "", "cannot write: %s", strerror(errno));
    snprintf(sp, sizeof sp, "%s/plan-collect.log", r->uroot); /* Slurm writes it (submit.sh's --output) */
    if (!rc && own_note(&r->ledger, "any", sp))
        rc = hs_fail(err, HS_EINTERNAL, sp, 0, "", "cannot record it: %s", strerror(errno));
    free(col.p);
    return rc;
}

/* PLAN.md and the tables into the staging folder, the run record (the profile and the plan as they were read),
 * then the folder published; PLAN.md printed unless quiet. */
static int publish(struct plan_run *r, const char *version, const char *gitrev)
{
    struct sbuf md = {0}, rec = {0};
    int rc = plan_report(r->o, &r->p, r->unit, r->profile, r->planfile, r->uroot, r->ulabel, &md, &r->err);
    char *pt = fs_read_whole_file(r->profile, NULL), *pl = fs_read_whole_file(r->planfile, NULL);
    plan_sb_add(&rec, "# handsim plan %s %s\n# ---- profile %s\n%s\n# ---- plan %s\n%s\n", r->prof_abs, r->plan_abs,
                r->prof_abs, pt ? pt : "", r->plan_abs, pl ? pl : "");
    free(pt);
    free(pl);
    if (!rc) rc = out_record(r->o, rec.p ? rec.p : "", version, gitrev, &r->err);
    free(rec.p);
    if (!r->quiet && !rc) fwrite(md.p, 1, md.n, stdout), fflush(stdout);
    free(md.p);
    if (!rc) rc = out_commit(r->o, &r->err);
    else out_abort(r->o);
    r->o = NULL;
    return rc;
}

static void plan_run_free(struct plan_run *r)
{
    for (int t = 0; t < r->p.ntask; t++)
        for (int i = 0; i < r->p.nint; i++) free(r->unit[t][i].fig), free(r->unit[t][i].par), free(r->unit[t][i].raw);
    free(r->submit.p);
    plan_free(&r->p);
}

int plan_main(int argc, char **argv, const char *version, const char *gitrev)
{
    static struct plan_run r; /* the plan and its units: too large for the stack */
    memset(&r, 0, sizeof r);
    r.ledger.fd = -1;
    int rc = parse_args(&r, argc, argv);
    if (rc) return rc < 0 ? 0 : rc;
    if ((rc = read_inputs(&r)) || (rc = open_units_root(&r))) {
        plan_run_free(&r);
        return report_err(&r.err);
    }
    int stopped = 0;
    rc = run_units(&r, &stopped);
    if (!rc && r.mode == MODE_SLURM) rc = write_slurm_scripts(&r);
    own_ledger_close(&r.ledger);
    if (rc && r.units_created) fs_remove_tree(r.uroot, NULL, 0); /* refused or stopped: nothing left behind */
    if (rc) {
        out_abort(r.o);
        plan_run_free(&r);
        return stopped ? stopped : report_err(&r.err); /* a stopped sweep has said why */
    }
    if (r.mode == MODE_SLURM) {
        plan_run_free(&r);
        if (!r.quiet)
            fprintf(stderr, "handsim: wrote the plan's sweeps into %s/; submit them with: bash %s/submit.sh\n", r.uroot,
                    r.uroot);
        return 0;
    }
    rc = publish(&r, version, gitrev);
    plan_run_free(&r);
    if (rc) return report_err(&r.err);
    if (!r.quiet) fprintf(stderr, "handsim: wrote %s/PLAN.md\n", r.outdir);
    return r.any_failed ? 1 : 0;
}
