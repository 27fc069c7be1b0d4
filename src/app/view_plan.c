/* view_plan.c: handsim plan --viewer (view_plan.h; docs/viewer.md, "Plans"). A plan's figures come from
 * its units, sweeps of paired draws without trajectories; the view shows, for every intervention x task
 * (a grasp: x object), the one draw PLAN.md's pictures show, its median draw: the draw whose figure is
 * nearest the unit's median (the lowest such draw), so the hand the player moves has a figure inside the
 * table's band. That draw's scene (with its data folder, when the draw has one) runs again, here by
 * `handsim run --viewer` in its own process, with the unit's case when its sweep runs one (`case`: a key
 * pinch unit's pinch), into DIR/views/TASK/INTERVENTION/ (a grasp: .../objectK/): a run's folder with
 * its results.tsv, whose figure is the draw's, and its view.html. DIR/view.html lists those views, grouped
 * by task and named as PLAN.md names them (the task and intervention as in its table, then in its words,
 * with the draw and its figure), and shows the chosen one's player in a frame below (the sweep's selector
 * page, sweep_view.c). It also holds where the viewer's template is (view_template_path), so that the
 * plan, which the core links, can check it before it runs anything. */
#define _XOPEN_SOURCE 700 /* realpath, setenv */
#include "view_plan.h"
#include "view.h"
#include "fsutil.h"
#include "paths.h"
#include "stats.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int view_template_path(char *out, size_t n, struct hs_error *err)
{
    char dir[4096];
    hs_data_dir(dir, sizeof dir);
    if (snprintf(out, n, "%s/%s", dir, VIEW_TEMPLATE) >= (int)n)
        return hs_fail(err, HS_EINPUT, "", 0, "--viewer", "the data folder's path is too long");
    FILE *f = fopen(out, "rb");
    if (!f)
        return hs_fail(err, HS_EINPUT, out, 0, "--viewer",
                       "not found: the viewer is not built (make viewer builds it: "
                       "it needs node and npm, which make deps-viewer installs)");
    fclose(f);
    return HS_OK;
}

int plan_view_check(char *exe, size_t n, struct hs_error *err)
{
    char tpl[4200];
    if (view_template_path(tpl, sizeof tpl, err)) return err->status;
    if (hs_self_exe(exe, n)) return hs_fail(err, HS_EINTERNAL, "", 0, "--viewer", "cannot find this binary's path");
    /* handsim-core has no renderer, so it cannot write a view: the handsim beside it can */
    size_t len = strlen(exe);
    static const char core[] = "handsim-core";
    if (len >= sizeof core - 1 && strcmp(exe + len - (sizeof core - 1), core) == 0 &&
        (len == sizeof core - 1 || exe[len - sizeof core] == '/')) {
        exe[len - 5] = '\0'; /* less "-core" */
        if (access(exe, X_OK) != 0)
            return hs_fail(err, HS_EINPUT, exe, 0, "--viewer",
                           "handsim-core draws nothing and there is no handsim "
                           "beside it to write the views: run handsim plan");
    }
    return HS_OK;
}

/* One variant: the unit's folder (rel under the units' root) and the run of its median draw. */
struct variant {
    int t, i, k, draw; /* task, intervention, object (grasp; else 0), draw (-1: none ran) */
    char rel[256];     /* TASK/INTERVENTION[/objectK] */
    char runs[256];    /* the unit whose runs it shows: rel, or the unit it repeats (plan_unit_runs_of) */
    int shown;         /* 1: views/rel/view.html was written */
    char why[400];     /* else why not */
};

/* The case the unit's sweep runs alone (its `case`), into out[n]; "" when it runs every case. */
static void unit_case(const char *sweep_cfg, const char *data_dir, char *out, size_t n)
{
    struct sweep *sw = calloc(1, sizeof *sw); /* too large for the stack */
    struct hs_error e = {0};
    out[0] = '\0';
    if (sw && sweep_load(sweep_cfg, data_dir, sw, &e) == HS_OK) snprintf(out, n, "%s", sw->only_case);
    if (sw) sweep_free(sw);
    free(sw);
}

/* Run variant w's draw with --viewer into o's views/REL. */
static void run_variant(struct out *o, const char *exe, const char *uroot, const char *data_dir, struct variant *w)
{
    char unit[PATH_MAX], run[PATH_MAX], scene[PATH_MAX + 16], data[PATH_MAX + 16], cfg[PATH_MAX + 16], cn[64];
    char dest[PATH_MAX], log[PATH_MAX + 8], rel[300];
    snprintf(unit, sizeof unit, "%.3800s/%.250s", uroot, w->runs);
    snprintf(run, sizeof run, "%.4000s/sweep/runs/%04d", unit, w->draw);
    snprintf(scene, sizeof scene, "%s/scene.cfg", run);
    snprintf(data, sizeof data, "%s/data", run);
    snprintf(cfg, sizeof cfg, "%s/sweep.cfg", unit);
    unit_case(cfg, data_dir, cn, sizeof cn);
    snprintf(rel, sizeof rel, "views/%s", w->rel);
    out_path(o, rel, dest, sizeof dest);
    snprintf(log, sizeof log, "%s.log", dest);
    if (fs_mkdir_p(dest, 1, NULL, 0)) {
        snprintf(w->why, sizeof w->why, "cannot create %.120s: %s", rel, strerror(errno));
        return;
    }
    const char *args[12] = {"run", scene, "--viewer", "-o", dest, "--quiet"};
    int na = 6;
    if (cn[0]) args[na++] = "--case", args[na++] = cn;
    int st = plan_run_child(exe, args, log, access(data, F_OK) == 0 ? data : NULL);
    char page[PATH_MAX + 16];
    snprintf(page, sizeof page, "%s/view.html", dest);
    w->shown = st == 0 && access(page, R_OK) == 0;
    if (!w->shown) {
        char *e = fs_read_whole_file(log, NULL);
        snprintf(w->why, sizeof w->why, "handsim run --viewer exited %d: %.*s", st, e ? (int)strcspn(e, "\n") : 0,
                 e ? e : "");
        free(e);
    }
    remove(log);
}

/* an option's text: the task and the intervention as PLAN.md's table names them, then as its words do,
 * the object of a grasp, and the draw with its figure */
static void variant_label(const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                          const struct variant *w, char *out, size_t n)
{
    const struct task *tk = &p->task[w->t];
    char iw[512], obj[96] = "";
    plan_iv_words(p, tk, w->i, iw, sizeof iw);
    if (tk->kind == KIND_GRASP)
        snprintf(obj, sizeof obj, ", object %d: %.3g cm cylinder at x = %.3g cm", w->k + 1, tk->obj[w->k].diameter_cm,
                 tk->obj[w->k].x_cm);
    const double f = unit[w->t][w->i].fig[w->draw];
    const char *u = plan_kind_unit[tk->kind];
    snprintf(out, n, "%s · %s (%s)%s: draw %04d, the median draw: %.*f %s", tk->name, p->iv[w->i].name, iw, obj,
             w->draw, tk->kind == KIND_GRASP ? 0 : 2, f, strcmp(u, "pct") == 0 ? "%" : u);
}

/* DIR/view.html: the views grouped by task (sweep_view.c's selector page) */
static int write_page(struct out *o, const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                      const struct variant *w, int nw, struct hs_error *err)
{
    char path[PATH_MAX], *text = NULL;
    size_t len = 0;
    out_path(o, "view.html", path, sizeof path);
    FILE *f = open_memstream(&text, &len);
    if (!f) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    sweep_view_page_begin(f, p->title);
    int shown = 0, group = -1;
    for (int j = 0; j < nw; j++) {
        if (!w[j].shown) continue;
        if (w[j].t != group) {
            char tw[256];
            plan_task_words(p, &p->task[w[j].t], tw, sizeof tw);
            fputs(group >= 0 ? "</optgroup>\n<optgroup label=\"" : "<optgroup label=\"", f);
            fs_put_html_escaped(f, p->task[w[j].t].name);
            fputs(": ", f);
            fs_put_html_escaped(f, tw);
            fputs("\">\n", f);
            group = w[j].t;
        }
        char label[1024];
        variant_label(p, unit, &w[j], label, sizeof label);
        fputs("<option value=\"views/", f);
        fs_put_html_escaped(f, w[j].rel);
        fputs("/view.html\">", f);
        fs_put_html_escaped(f, label);
        fputs("</option>\n", f);
        shown++;
    }
    if (group >= 0) fputs("</optgroup>\n", f);
    char note[160];
    snprintf(note, sizeof note,
             "%d of %d runs have a view (each intervention x task at its median draw; PLAN.md "
             "says why any has none)",
             shown, nw);
    sweep_view_page_end(f, note);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        free(text);
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    int rc = sweep_util_write(path, text, len)
                 ? hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write: %s", strerror(errno))
                 : HS_OK;
    free(text);
    return rc;
}

/* PLAN.md's section on the views */
static void md_section(const struct plan *p, const struct variant *w, int nw, struct sbuf *md)
{
    int shown = 0;
    for (int j = 0; j < nw; j++) shown += w[j].shown;
    plan_sb_add(md,
                "\n## The runs in 3D\n\n[view.html](view.html) plays, in the 3D player (docs/viewer.md), each "
                "intervention x task (a grasp: each object) at its median draw, the draw the pictures show: %d of %d "
                "runs, chosen from a list by task and intervention. Each is `handsim run --viewer` of that draw's "
                "scene, in `views/TASK/INTERVENTION/` with its results.tsv, and plays the whole run: the hand, the "
                "object, the pads' forces and the muscles' activations against time.\n\n",
                shown, nw);
    for (int j = 0; j < nw; j++) {
        if (w[j].shown) continue;
        plan_sb_add(md, "- %s, %s", p->task[w[j].t].name, p->iv[w[j].i].name);
        if (p->task[w[j].t].kind == KIND_GRASP) plan_sb_add(md, ", object %d", w[j].k + 1);
        plan_sb_add(md, ": no view (%s).\n", w[j].draw < 0 ? "no draw ran" : w[j].why);
    }
    if (shown < nw) plan_sb_add(md, "\n");
}

int plan_view_write(struct out *o, const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                    const struct plan_summary *s, const char *uroot, struct sbuf *md, struct hs_error *err)
{
    char exe[PATH_MAX], data_dir[PATH_MAX];
    int rc = plan_view_check(exe, sizeof exe, err);
    if (rc) return rc;
    hs_data_dir(data_dir, sizeof data_dir);
    struct variant *w = calloc((size_t)PLAN_MAX_TASKS * PLAN_MAX_INTERVENTIONS * PLAN_MAX_OBJECTS, sizeof *w);
    if (!w) return hs_fail(err, HS_EINTERNAL, "", 0, "--viewer", "out of memory");
    int nw = 0;
    for (int t = 0; t < p->ntask; t++)
        for (int i = 0; i < p->nint; i++) {
            const struct task *tk = &p->task[t];
            const int nk = tk->kind == KIND_GRASP ? tk->nobj : 1;
            const int v = plan_median_draw(&unit[t][i], tk->ndraws, s->med[t][i]);
            for (int k = 0; k < nk; k++) {
                struct variant *x = &w[nw++];
                x->t = t, x->i = i, x->k = k, x->draw = v;
                plan_unit_rel(p, t, i, k, x->rel, sizeof x->rel);
                plan_unit_rel(p, t, plan_unit_runs_of(&unit[t][i], i), k, x->runs, sizeof x->runs);
                if (v >= 0) run_variant(o, exe, uroot, data_dir, x);
            }
        }
    rc = write_page(o, p, unit, w, nw, err);
    md_section(p, w, nw, md);
    free(w);
    return rc;
}
