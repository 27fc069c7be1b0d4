/* exp_basic.c: the experiments that need no optimizer: simulate (a dynamic run under an
 * activation schedule), isometric (docs/experiments.md, "isometric") and darling_cole (a fast FDS
 * flexion from rest, docs/experiments.md, "darling_cole"). Their specs: exp_basic.h. */
#include "exp_basic.h"
#include "statics.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- activation schedules: piecewise linear in time, held beyond the ends -------------------- */

static void schedule_eval(const struct schedule *S, double t, double alpha[MUS_COUNT])
{
    for (int u = 0; u < MUS_COUNT; u++) {
        int n = S->n[u];
        if (!n) continue;
        const double *T = S->t_s[u], *A = S->a[u];
        if (t <= T[0]) alpha[u] = A[0];
        else if (t >= T[n - 1]) alpha[u] = A[n - 1];
        else
            for (int k = 1; k < n; k++)
                if (t < T[k]) {
                    alpha[u] = A[k - 1] + (A[k] - A[k - 1]) * (t - T[k - 1]) / (T[k] - T[k - 1]);
                    break;
                }
    }
}

/* activations = ( { muscle = "FDS"; t_s = [0.0, 0.1]; value = [0.0, 1.0]; }, ... ) */
static int read_schedule(const struct scene *sc, const void *group, struct schedule *S, struct hs_error *err)
{
    const void *L = scene_group(sc, group, "activations");
    if (!L) return HS_OK;
    for (int i = 0;; i++) {
        const void *e = scene_list_elem(L, i);
        if (!e) break;
        static const char *const keys[] = {"muscle", "t_s", "value", NULL};
        int r;
        if ((r = scene_check_keys(sc, e, "an activation schedule entry", keys, err))) return r;
        char mname[32];
        /* hs_muscle_abbr has no NULL terminator, so it cannot be scene_str's allowed list */
        if ((r = scene_str(sc, e, "muscle", NULL, NULL, mname, sizeof mname, err))) return r;
        int u = hs_muscle_from_abbr(mname), nt, na;
        if (u < 0)
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(e), "muscle",
                           "'%s' is not a muscle (FDP, FDS, ... DI1t)", mname);
        if ((r = scene_num_list(sc, e, "t_s", S->t_s[u], MAX_KNOTS, &nt, err))) return r;
        if ((r = scene_num_list(sc, e, "value", S->a[u], MAX_KNOTS, &na, err))) return r;
        if (nt < 1 || nt != na)
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(e), "t_s",
                           "%s: t_s and value need the same number (>= 1) of entries (%d and %d)", mname, nt, na);
        for (int k = 0; k < nt; k++) {
            if (S->a[u][k] < 0 || S->a[u][k] > 1)
                return hs_fail(err, HS_EINPUT, sc->path, scene_line(e), "value", "%s: activation %g outside 0..1",
                               mname, S->a[u][k]);
            if (k && !(S->t_s[u][k] > S->t_s[u][k - 1]))
                return hs_fail(err, HS_EINPUT, sc->path, scene_line(e), "t_s", "%s: times must increase", mname);
        }
        S->n[u] = nt;
    }
    return HS_OK;
}

/* The schedule and an excitation file together: the file drives the muscles it names. */
struct drive {
    const struct schedule *S;
    const struct excitation *E;
};

static void drive_eval(void *ctx, double t, double alpha[MUS_COUNT])
{
    const struct drive *d = ctx;
    schedule_eval(d->S, t, alpha);
    excitation_eval(d->E, t, alpha);
}

/* excitation_file = "FILE": a recorded pattern (excitation.h), relative to the scene file's folder unless
 * absolute. A muscle may be driven by the file or by activations, not both. */
static int read_excitation_file(const struct scene *sc, const void *group, const struct schedule *S,
                                struct excitation *E, struct hs_error *err)
{
    char name[512], path[1024];
    int r = scene_str(sc, group, "excitation_file", "", NULL, name, sizeof name, err);
    if (r || !name[0]) return r;
    const char *slash = strrchr(sc->path, '/');
    if (name[0] == '/' || !slash) snprintf(path, sizeof path, "%s", name);
    else snprintf(path, sizeof path, "%.*s/%s", (int)(slash - sc->path), sc->path, name);
    excitation_free(E);
    struct hs_error ferr = {0};
    if (excitation_load(path, 1.0, E, &ferr)) {
        /* the file's own error (file:line: column), and where the scene named it */
        char buf[600];
        hs_error_format(&ferr, buf, sizeof buf);
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, group, "excitation_file")),
                       "excitation_file", "%s", buf);
    }
    for (int c = 0; c < E->ncols; c++)
        if (S->n[E->muscle[c]])
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, group, "excitation_file")),
                           "excitation_file", "%s is driven by both %s and the activations list: give it one source",
                           hs_muscle_abbr[E->muscle[c]], path);
    return HS_OK;
}

static int read_initial(const struct scene *sc, const void *group, double q[DOF_COUNT], struct hs_error *err)
{
    const void *g = scene_group(sc, group, "initial_deg");
    if (!g) return HS_OK;
    const char *keys[DOF_COUNT + 1]; /* hs_dof_name has no NULL terminator; scene_check_keys needs one */
    for (int d = 0; d < DOF_COUNT; d++) keys[d] = hs_dof_name[d];
    keys[DOF_COUNT] = NULL;
    int r = scene_check_keys(sc, g, "initial_deg", keys, err);
    for (int d = 0; d < DOF_COUNT && !r; d++) {
        double v;
        r = scene_num(sc, g, hs_dof_name[d], q[d] / HS_DEG, -180, 180, 0, &v, err);
        q[d] = v * HS_DEG;
    }
    return r;
}

static int report_posture(const struct run_ctx *rc, const char *cn, const double q[DOF_COUNT], struct hs_error *err)
{
    int r = HS_OK;
    for (int d = 0; d < DOF_COUNT && !r; d++) r = report(rc, cn, hs_dof_short[d], q[d] / HS_DEG, "deg", err);
    return r;
}

/* A case's spec: the scene's activations, excitation file and starting posture, the case's over
 * them (c < 0: the scene without cases). */
static int read_simulate_case(const struct exp_inputs *in, int c, struct exp_simulate_case *k, struct hs_error *err)
{
    static const char *const case_extra[] = {"activations", "initial_deg", "duration_s", "excitation_file", NULL};
    const struct scene *sc = in->sc;
    const void *cg = c >= 0 ? sc->case_setting[c] : NULL;
    int r;
    if (c >= 0 && (r = check_case_keys(in, c, case_extra, err))) return r;
    snprintf(k->name, sizeof k->name, "%s", c >= 0 ? sc->case_name[c] : "run");
    k->own_trajectory = sc->ncases > 1;
    k->m = c >= 0 ? in->case_hand[c] : in->hand;
    k->env = c >= 0 ? in->case_object[c] : sc->object;
    memset(&k->S, 0, sizeof k->S);
    memset(k->q0_rad, 0, sizeof k->q0_rad);
    k->duration_s = scene_duration_or(in, 1.0);
    if ((r = read_schedule(sc, NULL, &k->S, err)) || (cg && (r = read_schedule(sc, cg, &k->S, err)))) return r;
    if ((r = read_excitation_file(sc, NULL, &k->S, &k->E, err)) ||
        (cg && (r = read_excitation_file(sc, cg, &k->S, &k->E, err))))
        return r;
    if ((r = read_initial(sc, NULL, k->q0_rad, err)) || (cg && (r = read_initial(sc, cg, k->q0_rad, err)))) return r;
    if (cg && (r = scene_num(sc, cg, "duration_s", k->duration_s, 0, 3600, 0, &k->duration_s, err))) return r;
    if ((r = check_duration(in, cg, k->duration_s, err))) return r;
    if ((r = exp_check_outside_palm(sc, c, k->m, &k->env, err))) return r;
    return check_posture(in, cg, "initial_deg", k->m, k->q0_rad, err);
}

int exp_simulate_read(const struct exp_inputs *in, struct exp_simulate_spec *spec, struct hs_error *err)
{
    static const char *const root_extra[] = {"activations", "initial_deg", "excitation_file", NULL};
    int r = check_root_keys(in, root_extra, err);
    spec->from_cases = in->sc->ncases > 0;
    spec->ncases = spec->from_cases ? in->sc->ncases : 1;
    for (int c = 0; c < spec->ncases && !r; c++) r = read_simulate_case(in, in->sc->ncases ? c : -1, &spec->c[c], err);
    return r;
}

void exp_simulate_free(struct exp_simulate_spec *spec)
{
    for (int c = 0; c < spec->ncases; c++) excitation_free(&spec->c[c].E);
}

int exp_simulate_run(const struct exp_simulate_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    int r = HS_OK;
    out_set_table_text(rc->out, rc->com->title,
                       "Final posture (deg), grip force of the index finger (N) and the object's position (cm).");
    for (int c = 0; c < spec->ncases && !r; c++) {
        const struct exp_simulate_case *k = &spec->c[c];
        const char *cn = k->name;
        /* a scene without cases reports its run whatever --case said (experiment_run decides) */
        if (spec->from_cases && !run_wants(rc, cn)) continue;
        double a0[MUS_COUNT] = {0};
        struct drive D = {&k->S, &k->E};
        drive_eval(&D, 0, a0);
        struct sim sim;
        if ((r = sim_init(&sim, k->m, &k->env, k->q0_rad, a0, err))) break;
        r = run_dynamic(rc, &sim, k->own_trajectory ? cn : NULL, k->duration_s, drive_eval, &D, NULL, 1, err);
        if (!r) r = report_posture(rc, cn, sim.s.q_rad, err);
        if (!r && k->env.kind != ENV_NONE) r = report(rc, cn, "grip", sim_index_grip_N(&sim.s), "N", err);
        if (!r && k->env.kind == ENV_FREE_CYLINDER) {
            r = report(rc, cn, "X", 100 * sim.s.obj.centre_m[0], "cm", err);
            if (!r) r = report(rc, cn, "Y", 100 * sim.s.obj.centre_m[1], "cm", err);
        }
        sim_free(&sim);
    }
    return r;
}

/* ---- isometric ----------------------------------------------------------------------------- */

int exp_isometric_read(const struct exp_inputs *in, struct exp_isometric_spec *spec, struct hs_error *err)
{
    spec->m = in->hand;
    return check_root_keys(in, NULL, err);
}

int exp_isometric_run(const struct exp_isometric_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    int r = HS_OK;
    out_set_table_text(rc->out, rc->com->title,
                       "Every joint fixed at 0 deg, each muscle alone at full activation. The model is calibrated "
                       "so that these equal the paper's F_iso (docs/model.md, \"Muscle-tendon units\"); the comparison "
                       "that matters is "
                       "with the in-vivo measurements of Ketchum and Thompson (N, mean +- sd): FDP 60.6 +- 25.9, "
                       "FDS 67.8 +- 23.2, extensor mechanism (EI + EDC) 58.7 +- 28.1, PI1 27.2 +- 11.5, "
                       "DI1 53.4 +- 24.7.");
    struct hand_model m = *spec->m; /* every joint locked: the isometric case's own copy */
    for (int d = 0; d < DOF_COUNT; d++) {
        m.fused[d] = 1;
        m.fused_rad[d] = 0;
    }
    const struct environment none = environment_default();
    double force[MUS_COUNT], q0[DOF_COUNT] = {0};
    for (int u = 0; u < MUS_COUNT && !r; u++) {
        double act[MUS_COUNT] = {0};
        act[u] = 1;
        struct static_result sr;
        if ((r = statics_solve(&m, &none, act, q0, &sr, err))) break;
        force[u] = sr.muscle_force_N[u];
        if (run_wants(rc, hs_muscle_abbr[u])) r = report(rc, hs_muscle_abbr[u], "force", force[u], "N", err);
    }
    if (!r && run_wants(rc, "extensor")) r = report(rc, "extensor", "force", force[MUS_EI] + force[MUS_EDC], "N", err);
    return r;
}

/* ---- darling_cole -------------------------------------------------------------------------- */

struct dc_track {
    double mcp_min, mcp_max, pip_min, pip_max, t_mcp_min_s;
};

static int dc_stop(void *ctx, const struct sim *sim)
{
    struct dc_track *k = ctx;
    if (sim->s.t_s <= 0.1 + 1e-12) {
        double mcp = sim->s.q_rad[DOF_MCP_FLEX], pip = sim->s.q_rad[DOF_PIP_FLEX];
        if (mcp < k->mcp_min) k->t_mcp_min_s = sim->s.t_s;
        k->mcp_min = fmin(k->mcp_min, mcp), k->mcp_max = fmax(k->mcp_max, mcp);
        k->pip_min = fmin(k->pip_min, pip), k->pip_max = fmax(k->pip_max, pip);
    }
    return 0;
}

static void dc_schedule(void *ctx, double t, double alpha[MUS_COUNT])
{
    (void)ctx, (void)t;
    alpha[MUS_FDS] = 1;
}

int exp_darling_cole_read(const struct exp_inputs *in, struct exp_darling_cole_spec *spec, struct hs_error *err)
{
    spec->m = in->hand;
    spec->duration_s = scene_duration_or(in, 0.3);
    int r = check_root_keys(in, NULL, err);
    return r ? r : check_duration(in, NULL, spec->duration_s, err);
}

int exp_darling_cole_run(const struct exp_darling_cole_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    out_set_table_text(
        rc->out, rc->com->title,
        "From rest with every muscle off, FDS alone steps to full activation at t = 0. Extremes of "
        "MCP and PIP flexion in the first 100 ms (deg), the starting posture and the time of the MCP minimum (s): a "
        "transient extension of the MCP while the "
        "PIP flexes is the interaction-torque effect (Darling and Cole) that a static model cannot show.");
    const struct hand_model *m = spec->m;
    const struct environment none = environment_default();
    /* start at the rest posture the passive moments and gravity hold with every muscle off */
    double q0[DOF_COUNT] = {0}, act[MUS_COUNT] = {0};
    struct static_result sr;
    int r = statics_solve(m, &none, act, q0, &sr, err);
    if (r) return r;
    struct sim sim;
    if ((r = sim_init(&sim, m, &none, sr.q_rad, act, err))) return r;
    struct dc_track k = {INFINITY, -INFINITY, INFINITY, -INFINITY, 0};
    r = run_dynamic(rc, &sim, NULL, spec->duration_s, dc_schedule, &k, dc_stop, 1, err);
    sim_free(&sim);
    const char *cn = "FDS_step";
    /* the starting posture, so that a reader sees whether the MCP dips below it (the transient
     * extension) and when */
    if (!r) r = report(rc, cn, "MCP_start", sr.q_rad[DOF_MCP_FLEX] / HS_DEG, "deg", err);
    if (!r) r = report(rc, cn, "PIP_start", sr.q_rad[DOF_PIP_FLEX] / HS_DEG, "deg", err);
    if (!r) r = report(rc, cn, "MCP_min_time", k.t_mcp_min_s, "s", err);
    if (!r) r = report(rc, cn, "MCP_min", k.mcp_min / HS_DEG, "deg", err);
    if (!r) r = report(rc, cn, "MCP_max", k.mcp_max / HS_DEG, "deg", err);
    if (!r) r = report(rc, cn, "PIP_min", k.pip_min / HS_DEG, "deg", err);
    if (!r) r = report(rc, cn, "PIP_max", k.pip_max / HS_DEG, "deg", err);
    return r;
}
