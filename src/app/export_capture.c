/* export_capture.c: the run behind `handsim export`'s keyframes, schedule and passive-fit ranges
 * (export_capture.h). The frame hook sees the state at every step t_k = k dt before the step from t_k
 * is taken; the neural input the run applies from t_k on is the one the next call sees (the schedule
 * is evaluated just before each step), so each state is paired with its successor's input. */
#include "export_capture.h"
#include "experiment.h"
#include "output.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct capture {
    struct export_state *st;
    int n, cap;
    int done; /* a second run of the case began: only the first is taken */
    int overflow;
};

static int capture_frame(void *ctx, const struct sim *sim, const char *case_name, int index, char *msg, size_t n)
{
    struct capture *c = ctx;
    (void)case_name;
    if (index == 0 || c->done) return 0; /* a static case's still, or a later run */
    if (c->n > 0 && sim->s.t_s < c->st[c->n - 1].t_s) {
        c->done = 1;
        return 0;
    }
    if (c->n == c->cap) {
        int cap = c->cap ? 2 * c->cap : 4096;
        struct export_state *p = realloc(c->st, (size_t)cap * sizeof *p);
        if (!p) {
            snprintf(msg, n, "out of memory recording the run");
            return 1;
        }
        c->st = p, c->cap = cap;
    }
    struct export_state *e = &c->st[c->n++];
    const struct hand_state *s = &sim->s;
    e->t_s = s->t_s;
    memcpy(e->q_rad, s->q_rad, sizeof e->q_rad);
    memcpy(e->qd_rad_s, s->qd_rad_s, sizeof e->qd_rad_s);
    memcpy(e->act, s->act, sizeof e->act);
    memcpy(e->alpha, s->alpha, sizeof e->alpha); /* the input that led here; shifted below */
    memcpy(e->obj_centre_m, s->obj.centre_m, sizeof e->obj_centre_m);
    e->obj_yaw_rad = s->object_yaw_rad;
    memcpy(e->pad_depth_m, s->pad_depth_m, sizeof e->pad_depth_m);
    memcpy(e->pad_normal_N, s->pad_normal_N, sizeof e->pad_normal_N);
    e->grip_N = sim_index_grip_N(s);
    e->obj_vel_m_s[0] = s->obj.vel_m_s[0], e->obj_vel_m_s[1] = s->obj.vel_m_s[1];
    e->obj_omega_rad_s = s->obj.omega_rad_s[2];
    return 0;
}

/* Is the input of row j on the line from row a to row b (every unit, within 1e-12)? */
static int on_line(const struct export_state *st, int a, int b, int j)
{
    double w = (st[j].t_s - st[a].t_s) / (st[b].t_s - st[a].t_s);
    for (int u = 0; u < MUS_COUNT; u++) {
        double v = st[a].alpha[u] + w * (st[b].alpha[u] - st[a].alpha[u]);
        if (fabs(v - st[j].alpha[u]) > 1e-12) return 0;
    }
    return 1;
}

/* The schedule's knots: row 0, the last row, and every row where the line between knots would miss
 * a row: a piecewise linear schedule is its corners. */
static int schedule_knots(const struct export_state *st, int n, struct export_run *run, struct hs_error *err)
{
    run->sched_t_s[0] = st[0].t_s;
    memcpy(run->sched_alpha[0], st[0].alpha, sizeof run->sched_alpha[0]);
    run->nsched = 1;
    int last = 0;
    for (int i = 1; i < n; i++) {
        /* row i is a corner when the line from the last knot to row i + 1 misses a row in between */
        int keep = i == n - 1;
        for (int j = last + 1; !keep && j <= i; j++) keep = !on_line(st, last, i + 1, j);
        if (!keep) continue;
        if (run->nsched == EXPORT_SCHEDULE_MAX)
            return hs_fail(err, HS_EINPUT, "", 0, "export",
                           "the run's activation schedule has more than %d corners; the CSV would not be small",
                           EXPORT_SCHEDULE_MAX);
        run->sched_t_s[run->nsched] = st[i].t_s;
        memcpy(run->sched_alpha[run->nsched], st[i].alpha, sizeof run->sched_alpha[0]);
        run->nsched++;
        last = i;
    }
    return HS_OK;
}

int export_capture_run(const struct scene *sc, const char *case_name, const struct environment *env,
                       double rest_speed_m_s, struct export_run *run, struct hs_error *err)
{
    memset(run, 0, sizeof *run);
    struct capture c = {0};
    char dir[] = "/tmp/handsim-export-XXXXXX";
    if (!mkdtemp(dir)) return hs_fail(err, HS_EINTERNAL, "", 0, "export", "cannot make a folder for the run");
    char outdir[sizeof dir + 8];
    snprintf(outdir, sizeof outdir, "%s/run", dir);
    struct out *o = out_begin(outdir, sc->experiment, err);
    if (!o) {
        rmdir(dir);
        return err->status ? (int)err->status : HS_EINTERNAL;
    }
    struct run_opts opt = {.only_case = case_name, .quiet = 1};
    opt.frames.frame = capture_frame;
    opt.frames.ctx = &c;
    opt.frames.fps = 1 / sc->dt_s; /* every step */
    opt.frames.at_s = -1;
    struct scene copy = *sc;
    copy.want_trajectory = 0;
    int r = experiment_run(&copy, &opt, o, err);
    out_abort(o);
    rmdir(dir);
    if (r) {
        free(c.st);
        return r;
    }
    const int n = c.n;
    if (n < 2) {
        free(c.st);
        return HS_OK;
    } /* no dynamic run: nothing to add */
    /* the input applied from each state on is the one the next state was reached with */
    for (int i = 0; i + 1 < n; i++) memcpy(c.st[i].alpha, c.st[i + 1].alpha, sizeof c.st[i].alpha);
    run->duration_s = c.st[n - 1].t_s;
    run->have_start = 1, run->start = c.st[0];
    run->have_range = 1;
    for (int d = 0; d < DOF_COUNT; d++) run->q_min_rad[d] = INFINITY, run->q_max_rad[d] = -INFINITY;
    for (int i = 0; i < n; i++) {
        for (int d = 0; d < DOF_COUNT; d++) {
            run->q_min_rad[d] = fmin(run->q_min_rad[d], c.st[i].q_rad[d]);
            run->q_max_rad[d] = fmax(run->q_max_rad[d], c.st[i].q_rad[d]);
        }
        for (int u = 0; u < MUS_COUNT; u++)
            if (c.st[i].act[u] > run->act_max[u] || i == 0) {
                run->act_max[u] = c.st[i].act[u];
                memcpy(run->q_at_act_max_rad[u], c.st[i].q_rad, sizeof run->q_at_act_max_rad[u]);
            }
    }
    /* the hold: after the last step at which the free object moves faster than the rest speed */
    if (env->kind == ENV_FREE_CYLINDER) {
        int moving = -1;
        for (int i = 0; i < n; i++)
            if (hypot(c.st[i].obj_vel_m_s[0], c.st[i].obj_vel_m_s[1]) > rest_speed_m_s) moving = i;
        if (moving + 1 < n) run->have_hold = 1, run->hold = c.st[moving + 1];
    }
    r = schedule_knots(c.st, n, run, err);
    free(c.st);
    return r;
}
