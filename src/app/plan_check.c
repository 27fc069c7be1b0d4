/* plan_check.c: a plan checked whole before any unit runs or any folder is made (plan_internal.h,
 * plan_validate). What plan_read.c cannot judge alone, because only the model and the experiments
 * know it, is judged here on the units' generated scenes, in this process:
 *   - every intervention on every task's protocol (the surgeries against the model: stops, geometric
 *     muscles, the task's muscles), as the units' `handsim check` would;
 *   - every parameter at each end of what it can draw (a range's or uniform's lo and hi, a normal's
 *     min and max, or mean -+ 5 sd when it has none, every entry of a values list, a registry row's
 *     lowest and highest draw or every alternative: sweep_registry_ends), with the others
 *     at their first draw: an unknown key, or a value its key does not accept (hand_length_cm outside
 *     10..30 cm, a data cell a table refuses), is the plan's error at the parameter's line.
 * The generated files live in a temporary folder of their own (TMPDIR), removed on every return. */
#include "plan_internal.h"
#include "experiment.h"
#include "fsutil.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The scene text of task t and intervention iv into path; 0, or the error. */
static int write_scene(const struct plan *p, int t, int i, const char *path, struct hs_error *err)
{
    struct sbuf sc = {0};
    plan_scene_text(p, &p->task[t], &p->iv[i], 0, &sc);
    int rc = sc.oom ? hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory")
             : sweep_util_write(path, sc.p, sc.n)
                 ? hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write: %s", strerror(errno))
                 : HS_OK;
    free(sc.p);
    return rc;
}

/* Load and check a scene file as `handsim check` does, with the data folder data_dir. */
static int check_scene(const char *path, const char *data_dir, struct hs_error *e)
{
    static struct scene sc;
    memset(e, 0, sizeof *e);
    int rc = scene_load(path, data_dir, &sc, e);
    if (!rc) {
        struct run_opts opt = {.quiet = 1};
        opt.frames.at_s = -1;
        rc = experiment_check(&sc, &opt, e);
    }
    scene_free(&sc);
    return rc;
}

/* e's message without the generated file's place: "key: what is wrong" */
static void what(const struct hs_error *e, char *out, size_t n)
{
    snprintf(out, n, "%s%s%s", e->key, e->key[0] ? ": " : "", e->msg);
}

/* The values parameter q can take at the ends of its distribution: 1 to n of them into v. */
static int ends_of(const struct sweep_param *q, struct sweep_value *v, int n)
{
    int k = 0;
    if (q->source == SWEEP_VALUES) {
        for (int i = 0; i < q->nvalues && k < n; i++) v[k++] = q->values[i];
        return k;
    }
    if (q->source == SWEEP_REGISTRY) return sweep_registry_ends(q, v, n);
    double lo = q->lo, hi = q->hi;
    if (q->source == SWEEP_NORMAL) {
        if (!isfinite(lo)) lo = q->mean - 5 * q->sd;
        if (!isfinite(hi)) hi = q->mean + 5 * q->sd;
    }
    memset(v, 0, 2 * sizeof *v);
    v[0].type = v[1].type = SWEEP_NUM;
    v[0].num = lo, v[1].num = hi;
    return 2;
}

/* Parameter q of the unit sweep sw at each of its ends: variant 0's folder written into dir, its
 * scene checked. The first refusal is the plan's error at the parameter's line. */
static int check_param(struct sweep *sw, int q, const struct task *t, const char *dir, const char *data_dir,
                       const char *planfile, struct hs_error *err)
{
    static struct sweep_value ends[SWEEP_MAX_VALUES];
    int nend = ends_of(&sw->param[q], ends, SWEEP_MAX_VALUES);
    struct sweep_value *slot = &sw->value[q]; /* variant 0's value of q */
    const struct sweep_value keep = *slot;
    int rc = HS_OK;
    for (int k = 0; k < nend && !rc; k++) {
        *slot = ends[k];
        struct hs_error e = {0};
        int changed = 0;
        char vdir[PATH_MAX + 16], scene[PATH_MAX + 32], data[PATH_MAX + 32];
        snprintf(vdir, sizeof vdir, "%.4000s/v", dir);
        snprintf(scene, sizeof scene, "%s/scene.cfg", vdir);
        snprintf(data, sizeof data, "%s/data", vdir);
        int r = sweep_write_variant(sw, 0, vdir, data_dir, &changed, &e);
        if (!r) r = check_scene(scene, sweep_variant_has_data(sw) ? data : data_dir, &e);
        if (r) {
            char val[96], why[1200];
            sweep_value_text(&ends[k], val, sizeof val);
            /* the target the refusal is about: a data target whose table the message names, else the key */
            const struct sweep_target *tg = &sw->param[q].target[0];
            size_t fl = strlen(e.file);
            for (int x = 0; x < sw->param[q].ntargets; x++) {
                const struct sweep_target *d = &sw->param[q].target[x];
                size_t tl = strlen(d->table);
                if (d->is_data && fl > tl && strcmp(e.file + fl - tl, d->table) == 0 && e.file[fl - tl - 1] == '/')
                    tg = d;
            }
            if (strcmp(e.key, tg->key) == 0) snprintf(why, sizeof why, "%s", e.msg);
            else if (tg->is_data) snprintf(why, sizeof why, "%s, line %d: %s: %s", tg->table, e.line, e.key, e.msg);
            else what(&e, why, sizeof why);
            rc = hs_fail(err, r == HS_EINPUT ? HS_EINPUT : (enum hs_status)r, planfile, tg->line, tg->key,
                         "in task %s, at %s = %s (%s): %s", t->name, sw->param[q].name, val,
                         sw->param[q].source == SWEEP_VALUES ? "one of its values"
                         : k == 0                            ? "the low end of what it draws"
                                                             : "the high end of what it draws",
                         why);
        }
    }
    *slot = keep;
    return rc;
}

static int validate_in_tmp(const struct plan *p, const char *planfile, const char *data_dir, struct hs_error *err);

/* Task ti's unit sweep (with intervention 0) loaded from dir and every parameter checked. */
static int check_task_params(const struct plan *p, int ti, const char *dir, const char *data_dir, const char *planfile,
                             struct hs_error *err)
{
    char scene[PATH_MAX + 32], swp[PATH_MAX + 32];
    snprintf(scene, sizeof scene, "%.4000s/scene.cfg", dir);
    snprintf(swp, sizeof swp, "%.4000s/sweep.cfg", dir);
    int rc = write_scene(p, ti, 0, scene, err);
    struct sbuf st = {0};
    if (!rc) plan_sweep_text(p, &p->task[ti], &p->iv[0], &st);
    if (!rc && (st.oom || sweep_util_write(swp, st.p, st.n)))
        rc = hs_fail(err, HS_EINTERNAL, swp, 0, "", "cannot write: %s", strerror(errno));
    free(st.p);
    static struct sweep sw;
    if (!rc && sweep_load(swp, data_dir, &sw, err)) {
        /* the sweep file holds the plan's parameters on the plan's lines */
        if (strcmp(err->file, swp) == 0 || strncmp(err->file, dir, strlen(dir)) == 0)
            snprintf(err->file, sizeof err->file, "%s", planfile);
        return err->status ? (int)err->status : HS_EINPUT;
    }
    for (int q = 0; !rc && q < sw.nparams; q++) rc = check_param(&sw, q, &p->task[ti], dir, data_dir, planfile, err);
    sweep_free(&sw);
    return rc;
}

int plan_validate(const struct plan *p, const char *planfile, const char *data_dir, struct hs_error *err)
{
    /* The stopping signals wait while the temporary folder exists (a second or so): one that comes
     * meanwhile takes effect once it is removed, so an interrupted check leaves nothing behind. */
    sigset_t stop, old;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT), sigaddset(&stop, SIGTERM), sigaddset(&stop, SIGHUP), sigaddset(&stop, SIGQUIT);
    sigprocmask(SIG_BLOCK, &stop, &old);
    int rc = validate_in_tmp(p, planfile, data_dir, err);
    sigprocmask(SIG_SETMASK, &old, NULL);
    return rc;
}

static int validate_in_tmp(const struct plan *p, const char *planfile, const char *data_dir, struct hs_error *err)
{
    const char *td = getenv("TMPDIR");
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s/handsim-plan-check-XXXXXX", td && td[0] == '/' ? td : "/tmp");
    if (!mkdtemp(dir))
        return hs_fail(err, HS_EINTERNAL, dir, 0, "", "cannot make a temporary folder: %s", strerror(errno));
    int rc = HS_OK;
    /* the interventions, once per intervention and once per task (as the units would be checked) */
    for (int t = 0; t < p->ntask && !rc; t++)
        for (int i = 0; i < p->nint && !rc; i++) {
            if (t != 0 && i != 0) continue;
            char scene[PATH_MAX + 32];
            snprintf(scene, sizeof scene, "%.4000s/scene.cfg", dir);
            struct hs_error e;
            rc = write_scene(p, t, i, scene, err);
            if (!rc && (rc = check_scene(scene, data_dir, &e))) {
                char why[1200], key[64];
                what(&e, why, sizeof why);
                snprintf(key, sizeof key, "interventions[%d]", i);
                rc = hs_fail(err, rc == HS_EINPUT ? HS_EINPUT : (enum hs_status)rc, planfile, p->iv[i].line, key,
                             "in task %s: %s", p->task[t].name, why);
            }
        }
    for (int t = 0; t < p->ntask && !rc; t++) rc = check_task_params(p, t, dir, data_dir, planfile, err);
    fs_remove_tree(dir, NULL, 0);
    return rc;
}
