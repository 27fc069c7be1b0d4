/* experiment.c: the registry of experiments and what their runners share (experiment.h). */
#include "experiment.h"
#include "dynamics.h"
#include "exp_basic.h"
#include "exp_lateral.h"
#include "exp_optim.h"
#include "exp_palmar.h"
#include "exp_pinch.h"
#include "picture.h"
#include <stdlib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* An experiment: its spec's size, the reader that fills it from the inputs, the run that computes
 * from it, and what frees it (NULL: nothing owned). The adapters give the typed exp_X_read and
 * exp_X_run one signature for the table. */
struct entry {
    const char *name;
    const char *what;
    size_t spec_size;
    int (*read)(const struct exp_inputs *in, void *spec, struct hs_error *err);
    int (*run)(const void *spec, const struct run_ctx *rc, struct hs_error *err);
    void (*free)(void *spec);
    int (*cases)(const void *spec);                        /* the number of cases the run makes */
    const char *const *(*object_keys)(enum env_kind kind); /* the object keys it reads (check_object_keys) */
    const char *object_why;                                /* what it does instead of reading the others */
};

#define ADAPT(X)                                                                         \
    static int X##_read(const struct exp_inputs *in, void *spec, struct hs_error *err)   \
    {                                                                                    \
        return exp_##X##_read(in, spec, err);                                            \
    }                                                                                    \
    static int X##_run(const void *spec, const struct run_ctx *rc, struct hs_error *err) \
    {                                                                                    \
        return exp_##X##_run(spec, rc, err);                                             \
    }
ADAPT(simulate)
ADAPT(isometric)
ADAPT(sensitivity)
ADAPT(finger)
ADAPT(lateral_pinch)
ADAPT(palmar_fixed)
ADAPT(palmar_dynamic)
ADAPT(darling_cole)
ADAPT(key_pinch)
ADAPT(tip_pinch)

static void simulate_free(void *spec) { exp_simulate_free(spec); }

/* How many cases each run makes from its spec (what `handsim check` reports): the scene's cases where
 * the experiment runs them, else the ones it makes itself. */
static int simulate_cases(const void *s) { return ((const struct exp_simulate_spec *)s)->ncases; }
static int isometric_cases(const void *s)
{
    (void)s;
    return MUS_COUNT + 1;
} /* each muscle, and "extensor" */
static int sensitivity_cases(const void *s)
{
    (void)s;
    return MUS_COUNT;
}
static int finger_cases(const void *s) { return ((const struct exp_finger_spec *)s)->ncases; }
static int lateral_pinch_cases(const void *s)
{
    /* fused_AdP_<deg> and fused_FPL_<deg> at each fusion angle, the alternative, the optimized */
    return 2 * ((const struct exp_lateral_pinch_spec *)s)->nangles + 2;
}
static int palmar_fixed_cases(const void *s) { return ((const struct exp_palmar_fixed_spec *)s)->ncases; }
static int palmar_dynamic_cases(const void *s) { return ((const struct exp_palmar_dynamic_spec *)s)->ncases; }
static int darling_cole_cases(const void *s)
{
    (void)s;
    return 1;
} /* FDS_step */
/* fused_AdP_<deg> and fused_FPL_<deg> at each fusion angle, the alternative, the optimized */
static int key_pinch_cases(const void *s) { return exp_pinch_cases(&((const struct exp_key_pinch_spec *)s)->p); }
static int tip_pinch_cases(const void *s) { return exp_pinch_cases(&((const struct exp_tip_pinch_spec *)s)->p); }

#define ENTRY(X, what, fr, ok, why)                                                        \
    {                                                                                      \
#X, what, sizeof(struct exp_##X##_spec), X##_read, X##_run, fr, X##_cases, ok, why \
    }

/* The object keys each experiment reads. The palmar experiments build their cylinder from its size,
 * mass, length, height and pads (palmar_fixed places it itself); lateral_pinch's plane is the whole
 * object; the others have none. */
static const char *const *object_keys_palmar_fixed(enum env_kind kind)
{
    static const char *const k[] = {"kind", "diameter_cm", "mass_kg", "length_cm", "z_cm", "pads", NULL};
    (void)kind;
    return k;
}

static const char *const *object_keys_palmar_dynamic(enum env_kind kind)
{
    static const char *const k[] = {"kind", "diameter_cm", "mass_kg", "length_cm", "x_cm",
                                    "y_cm", "z_cm",        "pads",    NULL};
    (void)kind;
    return k;
}

static const char *const *object_keys_plane(enum env_kind kind)
{
    return object_keys_any(kind == ENV_PLANE ? kind : ENV_PLANE);
}

#define NO_OBJECT "its task has no object"
static const struct entry registry[] = {
    ENTRY(simulate, "a dynamic run under an activation schedule (the general tool)", simulate_free, object_keys_any,
          "its object's kind does not have it"),
    ENTRY(isometric, "maximum isometric force of each muscle with every joint at 0 deg", NULL, object_keys_none,
          NO_OBJECT),
    ENTRY(sensitivity, "each muscle alone 0..100%: which muscle moves which joint", NULL, object_keys_none, NO_OBJECT),
    ENTRY(finger, "tip pinch and reciprocal postures by position optimization", NULL, object_keys_none, NO_OBJECT),
    ENTRY(lateral_pinch, "thumb against a flat surface: fused IP, alternative, optimized", NULL, object_keys_plane,
          "its object is a plane: a point on it and its normal"),
    ENTRY(palmar_fixed, "activation needed to hold a cylinder", NULL, object_keys_palmar_fixed,
          "it places the cylinder against the thumb's proximal phalanx and the web space itself, so it reads no "
          "x_cm or y_cm, and its thumb's distal pad is the phalanx"),
    ENTRY(palmar_dynamic, "grasp and hold a movable cylinder", NULL, object_keys_palmar_dynamic,
          "its object is a cylinder on the table, and its thumb's distal pad is the phalanx"),
    ENTRY(darling_cole, "interaction torques in a fast FDS flexion", NULL, object_keys_none, NO_OBJECT),
    ENTRY(key_pinch, "pinch meter between the thumb's pad and the index's side: fused IP, alternative, optimized", NULL,
          object_keys_none, "its object is the pinch meter (the meter group)"),
    ENTRY(tip_pinch, "pinch meter between the thumb's and the index's distal pads: fused IP, alternative, optimized",
          NULL, object_keys_none, "its object is the pinch meter (the meter group)"),
};
#define NREG (sizeof registry / sizeof registry[0])

const char *const experiment_names[] = {
    "simulate",     "isometric", "sensitivity", "finger", "lateral_pinch", "palmar_fixed", "palmar_dynamic",
    "darling_cole", "key_pinch", "tip_pinch",   NULL};

const char *experiment_describe(const char *name)
{
    for (size_t i = 0; i < NREG; i++)
        if (strcmp(registry[i].name, name) == 0) return registry[i].what;
    return NULL;
}

const char *const experiment_root_keys[] = {"experiment", "title",        "hand",   "time_step_ms", "integrator",
                                            "duration_s", "wall_limit_s", "object", "outputs",      "cases",
                                            NULL};

static int merged_check(const struct exp_inputs *in, const void *group, const char *what, const char *const *a,
                        const char *const *b, const char *const *c, struct hs_error *err)
{
    const char *all[128];
    int n = 0;
    for (const char *const *l[3] = {a, b, c}, *const **p = l; p < l + 3; p++)
        for (int i = 0; *p && (*p)[i] && n < 127; i++) all[n++] = (*p)[i];
    all[n] = NULL;
    return scene_check_keys(in->sc, group, what, all, err);
}

int check_root_keys(const struct exp_inputs *in, const char *const *extra, struct hs_error *err)
{
    return merged_check(in, NULL, "the scene", experiment_root_keys, extra, NULL, err);
}

int check_case_keys(const struct exp_inputs *in, int c, const char *const *extra, struct hs_error *err)
{
    static const char *const base[] = {"name", "object", NULL};
    return merged_check(in, in->sc->case_setting[c], "a case", base, scene_case_hand_keys, extra, err);
}

int check_object_keys(const struct exp_inputs *in, const char *const *(*used)(enum env_kind kind), const char *who,
                      const char *why, struct hs_error *err)
{
    const struct scene *sc = in->sc;
    /* the scene's object: the keys of its own kind and of every case's kind (a case may change it) */
    const char *all[64];
    int n = 0;
    for (int c = -1; c < sc->ncases; c++) {
        const char *const *u = used(c < 0 ? sc->object.kind : in->case_object[c].kind);
        for (int i = 0; u && u[i] && n < 63; i++) {
            int seen = 0;
            for (int j = 0; j < n; j++) seen |= strcmp(all[j], u[i]) == 0;
            if (!seen) all[n++] = u[i];
        }
    }
    all[n] = NULL;
    int r = scene_refuse_unused(sc, scene_group(sc, NULL, "object"), n ? all : NULL, who, why, err);
    for (int c = 0; c < sc->ncases && !r; c++)
        r = scene_refuse_unused(sc, scene_group(sc, sc->case_setting[c], "object"), used(in->case_object[c].kind), who,
                                why, err);
    return r;
}

const char *const *object_keys_none(enum env_kind kind)
{
    (void)kind;
    return NULL;
}

const char *const *object_keys_any(enum env_kind kind)
{
    static const char *const none[] = {"kind", NULL};
    static const char *const fixed[] = {"kind", "diameter_cm", "length_cm",   "x_cm", "y_cm",
                                        "z_cm", "pads",        "lateral_pad", NULL};
    static const char *const free_[] = {"kind", "diameter_cm", "length_cm", "mass_kg",     "x_cm",
                                        "y_cm", "z_cm",        "pads",      "lateral_pad", NULL};
    static const char *const plane[] = {"kind", "x_cm", "y_cm", "z_cm", "normal", "pads", "lateral_pad", NULL};
    switch (kind) {
    case ENV_FIXED_CYLINDER: return fixed;
    case ENV_FREE_CYLINDER: return free_;
    case ENV_PLANE: return plane;
    default: return none;
    }
}

double scene_duration_or(const struct exp_inputs *in, double dflt_s)
{
    /* scene_load refuses an explicit duration_s <= 0, so 0 there means "not given" */
    return in->sc->duration_s > 0 ? in->sc->duration_s : dflt_s;
}

int experiment_has_case(const struct scene *sc, const char *name)
{
    for (int c = 0; c < sc->ncases; c++)
        if (strcmp(sc->case_name[c], name) == 0) return 1;
    return 0;
}

int run_wants(const struct run_ctx *rc, const char *case_name)
{
    return !rc->opt->only_case || strcmp(rc->opt->only_case, case_name) == 0;
}

int report(const struct run_ctx *rc, const char *case_name, const char *quantity, double value, const char *unit,
           struct hs_error *err)
{
    return out_result(rc->out, case_name, quantity, value, unit, err);
}

int load_scene_model(const struct scene *sc, int c, const struct model_spec *spec, struct hand_model *m,
                     struct hs_error *err)
{
    int r = model_load(m, spec, err);
    if (r != HS_EINPUT || err->file[0] || spec->nsurgeries == 0) return r;
    /* the model names no file: a surgery's complaint; the first prefix of the list that fails says which */
    struct model_spec part = *spec;
    for (int k = 0; k < spec->nsurgeries; k++) {
        struct hs_error e = {0};
        part.nsurgeries = k + 1;
        if (model_load(m, &part, &e) == HS_EINPUT && !e.file[0]) {
            scene_locate_surgery(sc, c, k, err);
            break;
        }
    }
    return r;
}

int check_duration(const struct exp_inputs *in, const void *group, double duration_s, struct hs_error *err)
{
    const void *at = scene_group(in->sc, group, "duration_s");
    if (!at) at = scene_group(in->sc, NULL, "time_step_ms");
    if (!(duration_s > 0))
        return hs_fail(err, HS_EINPUT, in->sc->path, scene_line(at), "duration_s",
                       "%g s: a run needs a duration above 0 (leave the key out for the experiment's default)",
                       duration_s);
    /* lround(duration / dt) steps are taken: a step longer than the run means none, or one that
     * overshoots it (the tolerance: the rounding of a duration written in decimal) */
    if (in->com.dt_s > duration_s * (1 + 1e-9))
        return hs_fail(err, HS_EINPUT, in->sc->path, scene_line(at), "time_step_ms",
                       "a step of %g ms is longer than the run's duration of %g s: no step would be taken",
                       1e3 * in->com.dt_s, duration_s);
    return HS_OK;
}

int check_posture(const struct exp_inputs *in, const void *group, const char *key, const struct hand_model *m,
                  const double q_rad[DOF_COUNT], struct hs_error *err)
{
    const void *g = scene_group(in->sc, group, key);
    for (int d = 0; d < DOF_COUNT; d++) {
        if (q_rad[d] >= m->stop_min_rad[d] && q_rad[d] <= m->stop_max_rad[d]) continue;
        const void *at = g ? scene_group(in->sc, g, hs_dof_name[d]) : NULL;
        char kn[96];
        snprintf(kn, sizeof kn, "%s.%s", key, hs_dof_name[d]);
        return hs_fail(err, HS_EINPUT, in->sc->path, scene_line(at ? at : g), kn,
                       "starting angle %g deg is outside the joint's stops [%g, %g] deg", q_rad[d] / HS_DEG,
                       m->stop_min_rad[d] / HS_DEG, m->stop_max_rad[d] / HS_DEG);
    }
    return HS_OK;
}

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Trajectory columns: angles and rates, activations, muscle forces, per-source moments, pad
 * normal and friction forces, object pose. */
enum { NTRAJ = 2 * DOF_COUNT + 2 * MUS_COUNT + 4 * DOF_COUNT + 2 * PAD_COUNT + 4 };

/* The columns, and the OpenSim state path of each coordinate's angle and speed (the joint and coordinate
 * names of the exported model, export_osim.c: /jointset/<joint>/<DoF>), for the .sto's state labels. */
static void traj_columns(char names[NTRAJ][48], enum traj_kind kinds[NTRAJ], char states[NTRAJ][48])
{
    int k = 0;
    for (int i = 0; i < NTRAJ; i++) states[i][0] = '\0';
    for (int d = 0; d < DOF_COUNT; d++, k++) {
        snprintf(names[k], 48, "%s", hs_dof_name[d]);
        kinds[k] = TRAJ_ANGLE_RAD;
        snprintf(states[k], 48, "/jointset/%s/%s", hs_joint_name[hs_dof_joint((enum hs_dof)d)], hs_dof_name[d]);
    }
    for (int d = 0; d < DOF_COUNT; d++, k++) {
        snprintf(names[k], 48, "%s", hs_dof_name[d]); /* .csv: <DoF>_rate_deg_s */
        kinds[k] = TRAJ_SPEED_RAD_S;
        snprintf(states[k], 48, "%s", states[d]);
    }
    for (int u = 0; u < MUS_COUNT; u++, k++) {
        snprintf(names[k], 48, "act_%s", hs_muscle_abbr[u]);
        kinds[k] = TRAJ_OTHER;
    }
    for (int u = 0; u < MUS_COUNT; u++, k++) {
        snprintf(names[k], 48, "force_%s_N", hs_muscle_abbr[u]);
        kinds[k] = TRAJ_OTHER;
    }
    static const char *const src[4] = {"muscle", "passive", "contact", "gravity"};
    for (int s = 0; s < 4; s++)
        for (int d = 0; d < DOF_COUNT; d++, k++) {
            snprintf(names[k], 48, "moment_%s_%s_Nm", src[s], hs_dof_name[d]);
            kinds[k] = TRAJ_OTHER;
        }
    for (int p = 0; p < PAD_COUNT; p++, k++) {
        snprintf(names[k], 48, "pad_%s_normal_N", hs_pad_name[p]);
        kinds[k] = TRAJ_OTHER;
    }
    for (int p = 0; p < PAD_COUNT; p++, k++) {
        snprintf(names[k], 48, "pad_%s_friction_N", hs_pad_name[p]);
        kinds[k] = TRAJ_OTHER;
    }
    static const char *const ob[4] = {"object_x_cm", "object_y_cm", "object_z_cm", "object_yaw_deg"};
    for (int i = 0; i < 4; i++, k++) {
        snprintf(names[k], 48, "%s", ob[i]);
        kinds[k] = TRAJ_OTHER;
    }
}

static void traj_values(const struct hand_state *s, double v[NTRAJ])
{
    int k = 0;
    /* angles and speeds in rad and rad/s (traj.c writes them in degrees to the .csv and .mot, in SI to
     * the .sto); the rest in file units, as the column names say: positions in cm, forces in N, moments
     * in N m, activations as fractions (0..1) */
    for (int d = 0; d < DOF_COUNT; d++) v[k++] = s->q_rad[d];
    for (int d = 0; d < DOF_COUNT; d++) v[k++] = s->qd_rad_s[d];
    for (int u = 0; u < MUS_COUNT; u++) v[k++] = s->act[u];
    for (int u = 0; u < MUS_COUNT; u++) v[k++] = s->muscle_force_N[u];
    const double *src[4] = {s->moment_muscle_Nm, s->moment_passive_Nm, s->moment_contact_Nm, s->moment_gravity_Nm};
    for (int i = 0; i < 4; i++)
        for (int d = 0; d < DOF_COUNT; d++) v[k++] = src[i][d];
    for (int p = 0; p < PAD_COUNT; p++) v[k++] = s->pad_normal_N[p];
    for (int p = 0; p < PAD_COUNT; p++) v[k++] = s->pad_friction_N[p];
    for (int i = 0; i < 3; i++) v[k++] = 100 * s->obj.centre_m[i];
    v[k++] = s->object_yaw_rad / HS_DEG;
}

int run_dynamic(const struct run_ctx *rc, struct sim *sim, const char *case_name, double duration_s, alpha_fn schedule,
                void *sched_ctx, int (*stop)(void *ctx, const struct sim *sim), int record, struct hs_error *err)
{
    struct traj *tr = NULL;
    const struct exp_common *com = rc->com;
    /* every reader checked its durations against the step (check_duration) */
    if (!(duration_s > 0) || com->dt_s > duration_s * (1 + 1e-9))
        return hs_fail(err, HS_EINTERNAL, "", 0, "duration_s",
                       "a run of %g s with a step of %g s was not refused "
                       "when the scene was read",
                       duration_s, com->dt_s);
    int r = HS_OK;
    if (record && com->want_trajectory) {
        /* the columns' names, only until traj_begin_states has copied them (on the heap: 9 kB) */
        struct {
            char names[NTRAJ][48], states[NTRAJ][48];
            enum traj_kind kinds[NTRAJ];
        } *col = malloc(sizeof *col);
        if (!col) return hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory");
        const char *np[NTRAJ], *sp[NTRAJ];
        traj_columns(col->names, col->kinds, col->states);
        for (int i = 0; i < NTRAJ; i++) np[i] = col->names[i], sp[i] = col->states[i][0] ? col->states[i] : NULL;
        /* an experiment with one run passes no case name: trajectory.csv; else trajectory_<case>.csv */
        tr = traj_begin_states(rc->out, case_name ? case_name : "", NTRAJ, np, col->kinds, sp, com->traj_formats, err);
        free(col);
        if (!tr) return err->status ? (int)err->status : HS_EINTERNAL;
    }
    const double dt = com->dt_s;
    /* the scene's scheme for the default integrator (a caller that chose the reference keeps it) */
    if (com->second_order && sim->integrator == SIM_JOINT_SPACE) sim->integrator = SIM_SECOND_ORDER;
    const long nsteps = lround(duration_s / dt);
    /* trajectory rows at outputs.trajectory_rate_hz (default 200 Hz: resolves the 33 ms activation and
     * the grasps' transients), or every step when the step is longer */
    const double rate = com->traj_rate_hz;
    const long every = dt * rate >= 1 ? 1 : lround(1.0 / (rate * dt));
    const struct frame_hook *fh = &rc->opt->frames;
    const int frame_once = fh->frame && fh->at_s >= 0;
    const double frame_dt = frame_once ? 0 : fh->frame && fh->fps > 0 ? 1.0 / fh->fps : 0;
    int frame_index = 0;
    double next_frame = frame_once ? fh->at_s : 0;
    char label[96];
    snprintf(label, sizeof label, "%s %s", com->scene_name, case_name ? case_name : "");
    struct progress *pg = progress_begin(label, duration_s, rc->opt->quiet);
    double v[NTRAJ];
    for (long i = 0; i <= nsteps && r == HS_OK; i++) {
        if (tr && i % every == 0) {
            traj_values(&sim->s, v);
            r = traj_row(tr, sim->s.t_s, v, err);
            if (r) break;
        }
        if ((frame_dt > 0 || (frame_once && frame_index == 0)) && sim->s.t_s >= next_frame - 1e-12) {
            char msg[256] = "";
            if (fh->frame(fh->ctx, sim, case_name, ++frame_index, msg, sizeof msg) != 0) {
                r = hs_fail(err, HS_EINTERNAL, "", 0, "frames", "%s", msg);
                break;
            }
            next_frame += frame_dt;
        }
        if (i == nsteps || (stop && stop(sched_ctx, sim))) break;
        if (schedule) schedule(sched_ctx, sim->s.t_s, sim->s.alpha);
        if (rc->opt->cancel && atomic_load_explicit(rc->opt->cancel, memory_order_relaxed)) {
            r = hs_fail(err, HS_ECANCELLED, "", 0, "", "cancelled at simulated t = %.4f s%s%s", sim->s.t_s,
                        case_name ? " in case " : "", case_name ? case_name : "");
            break;
        }
        r = sim_step(sim, dt, err);
        if (i % 256 == 0) {
            progress_update(pg, sim->s.t_s);
            if (com->wall_limit_s > 0 && wall_now() - rc->wall_start_s > com->wall_limit_s)
                r = hs_fail(err, HS_ENUMERIC, "", 0, "wall_limit_s",
                            "wall-clock limit of %g s reached at simulated t = %.4f s%s%s", com->wall_limit_s,
                            sim->s.t_s, case_name ? " in case " : "", case_name ? case_name : "");
        }
    }
    progress_end(pg);
    if (tr) {
        int r2 = traj_end(tr, r == HS_OK ? err : NULL);
        if (r == HS_OK) r = r2;
    }
    return r;
}

int run_still(const struct run_ctx *rc, const struct hand_model *m, const struct environment *env,
              const double q_rad[DOF_COUNT], const double act[MUS_COUNT], const char *case_name, struct hs_error *err)
{
    const struct frame_hook *fh = &rc->opt->frames;
    if (!fh->frame) return HS_OK;
    const struct environment none = environment_default();
    if (!env) env = &none;
    struct sim sim;
    int r = sim_init(&sim, m, env, q_rad, act, err);
    if (r) return r;
    /* a static posture has not stepped, so the pads' normal forces are computed here (at rest) */
    struct hand_pose p;
    kin_forward(m, sim.s.q_rad, &p);
    struct pad_contact pc[ENV_MAX_CONTACTS];
    int n = env_contacts(m, &sim.env, &p, NULL, &sim.s.obj, pc);
    for (int i = 0; i < n; i++) {
        int pad = pc[i].pad;
        double f = pc[i].force.force_N;
        sim.s.pad_normal_N[pad] = f;
        sim.s.pad_depth_m[pad] = pc[i].geom.depth_m;
        for (int k = 0; k < 3; k++) {
            sim.s.pad_force_N[pad][k] = f * pc[i].geom.normal[k];
            sim.s.pad_point_m[pad][k] = pc[i].geom.point[k];
        }
    }
    char msg[256] = "";
    if (fh->frame(fh->ctx, &sim, case_name, 0, msg, sizeof msg) != 0)
        r = hs_fail(err, HS_EINTERNAL, "", 0, "frames", "%s", msg);
    sim_free(&sim);
    return r;
}

/* The model of a spec loaded already (model k < n: specs[k]), or NULL: a model is a function of its spec and
 * the data files, equal bytes equal specs (finger's 13 cases: 7 hands, each load 5 % of a run). */
static const struct hand_model *loaded_as(const struct exp_inputs *in, const struct model_spec *specs, int n,
                                          const struct model_spec *spec)
{
    for (int k = 0; k < n; k++)
        if (memcmp(&specs[k], spec, sizeof *spec) == 0) return &in->models[k];
    return NULL;
}

/* A case that sets none of the hand's keys shares the scene's model: the same model spec loads
 * the same model. */
int exp_inputs_read(const struct scene *sc, const struct run_opts *opt, struct exp_inputs *in, struct hs_error *err)
{
    memset(in, 0, sizeof *in);
    in->sc = sc;
    struct exp_common *com = &in->com;
    snprintf(com->scene_name, sizeof com->scene_name, "%s", sc->name);
    snprintf(com->title, sizeof com->title, "%s", sc->title);
    com->dt_s = opt->dt_s > 0 ? opt->dt_s : sc->dt_s;
    com->second_order = sc->second_order;
    com->wall_limit_s = opt->wall_limit_s > 0 ? opt->wall_limit_s : sc->wall_limit_s;
    com->want_trajectory = sc->want_trajectory;
    com->traj_rate_hz = sc->traj_rate_hz;
    com->traj_formats = sc->traj_formats;
    in->models = calloc((size_t)sc->ncases + 1, sizeof *in->models);
    struct model_spec *specs = calloc((size_t)sc->ncases + 1, sizeof *specs);
    int r = HS_OK;
    if (!in->models || !specs) r = hs_fail(err, HS_EINTERNAL, "", 0, "models", "out of memory");
    else r = load_scene_model(sc, -1, &sc->hand, &in->models[0], err);
    in->hand = in->models;
    if (!r) specs[0] = sc->hand; /* models 0..c are loaded: a failed load ends the loop */
    for (int c = 0; c < sc->ncases && !r; c++) {
        struct model_spec *spec = &specs[c + 1];
        if ((r = scene_case_hand(sc, c, spec, err)) || (r = scene_case_object(sc, c, &in->case_object[c], err))) break;
        int own = 0;
        for (int k = 0; scene_case_hand_keys[k]; k++)
            own |= scene_group(sc, sc->case_setting[c], scene_case_hand_keys[k]) != NULL;
        in->case_hand[c] = own ? &in->models[c + 1] : in->hand;
        if (!own) continue;
        const struct hand_model *same = loaded_as(in, specs, c + 1, spec);
        if (same) in->models[c + 1] = *same;
        else r = load_scene_model(sc, c, spec, &in->models[c + 1], err);
    }
    free(specs);
    return r;
}

void exp_inputs_free(struct exp_inputs *in)
{
    free(in->models);
    in->models = NULL;
}

/* The scene read for its experiment: entry, inputs and spec (free with read_free). */
struct reading {
    const struct entry *e;
    struct exp_inputs in;
    void *spec;
};

static void read_free(struct reading *rd)
{
    if (rd->spec && rd->e->free) rd->e->free(rd->spec);
    free(rd->spec);
    exp_inputs_free(&rd->in);
    memset(rd, 0, sizeof *rd);
}

static int experiment_read(const struct scene *sc, const struct run_opts *opt, struct reading *rd, struct hs_error *err)
{
    memset(rd, 0, sizeof *rd);
    int r = exp_inputs_read(sc, opt, &rd->in, err);
    if (r) return r;
    for (size_t i = 0; i < NREG && !rd->e; i++)
        if (strcmp(registry[i].name, sc->experiment) == 0) rd->e = &registry[i];
    if (!rd->e) {
        char list[512] = "";
        size_t n = 0;
        for (size_t i = 0; i < NREG; i++)
            n += (size_t)snprintf(list + n, sizeof list - n, "%s%s", i ? ", " : "", registry[i].name);
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, NULL, "experiment")), "experiment",
                       "'%s' is not an experiment (expected one of: %s)", sc->experiment, list);
    }
    rd->spec = calloc(1, rd->e->spec_size);
    if (!rd->spec) return hs_fail(err, HS_EINTERNAL, "", 0, "spec", "out of memory");
    r = check_object_keys(&rd->in, rd->e->object_keys, rd->e->name, rd->e->object_why, err);
    return r ? r : rd->e->read(&rd->in, rd->spec, err);
}

int experiment_check(const struct scene *sc, const struct run_opts *opt, struct hs_error *err)
{
    return experiment_check_cases(sc, opt, NULL, err);
}

int experiment_check_cases(const struct scene *sc, const struct run_opts *opt, int *ncases, struct hs_error *err)
{
    struct reading rd;
    int r = experiment_read(sc, opt, &rd, err);
    if (!r && ncases) *ncases = rd.e->cases(rd.spec);
    read_free(&rd);
    return r;
}

int experiment_picture(const struct scene *sc, const struct run_opts *opt, struct picture *out, struct hs_error *err)
{
    struct reading rd;
    int r = experiment_read(sc, opt, &rd, err);
    if (!r) picture_fill(rd.e->name, rd.spec, out);
    read_free(&rd);
    return r;
}

/* The frame hook's picture callback, when it has one, handed the run's picture from its spec. */
static int hand_picture(const struct run_opts *opt, const struct reading *rd)
{
    if (!opt->frames.picture) return HS_OK;
    struct picture *pic = malloc(sizeof *pic);
    if (!pic) return HS_EINTERNAL;
    picture_fill(rd->e->name, rd->spec, pic);
    opt->frames.picture(opt->frames.picture_ctx, pic);
    free(pic);
    return HS_OK;
}

struct guarded_run {
    struct reading *rd;
    const struct run_ctx *rc;
    struct hs_error *err;
};
static int run_guarded(void *ctx)
{
    struct guarded_run *g = ctx;
    return g->rd->e->run(g->rd->spec, g->rc, g->err);
}


/* ": a, b, c" (the names the --case message accepts), cut with "..." past the buffer. */
static void list_names(char *buf, size_t n, int count, const char *(*name)(const void *ctx, int k), const void *ctx)
{
    size_t len = (size_t)snprintf(buf, n, ":");
    for (int k = 0; k < count && len < n; k++) {
        const char *nm = name(ctx, k);
        int dup = 0;
        for (int j = 0; j < k && !dup; j++) dup = strcmp(name(ctx, j), nm) == 0;
        if (dup) continue;
        if (len + strlen(nm) + 6 >= n) {
            snprintf(buf + len, n - len, " ...");
            return;
        }
        len += (size_t)snprintf(buf + len, n - len, "%s %s", len > 1 ? "," : "", nm);
    }
}

static const char *scene_case_name_at(const void *ctx, int k) { return ((const struct scene *)ctx)->case_name[k]; }

int experiment_run(const struct scene *sc, const struct run_opts *opt, struct out *out, struct hs_error *err)
{
    char names[400];
    if (opt->only_case && sc->ncases && !experiment_has_case(sc, opt->only_case)) {
        list_names(names, sizeof names, sc->ncases, scene_case_name_at, sc);
        return hs_fail(err, HS_EINPUT, sc->path, 0, "--case", "the scene has no case named '%s'; its cases%s",
                       opt->only_case, names);
    }
    struct reading rd;
    int r = experiment_read(sc, opt, &rd, err);
    if (!r && hand_picture(opt, &rd)) r = hs_fail(err, HS_EINTERNAL, "", 0, "frames", "out of memory");
    if (!r) {
        /* under dyn_guarded: a check of ODE's own ends the run with an error (the command line then
         * removes its staging folder and exits 4) instead of ODE's abort() */
        char unconverged[1024] = "";
        struct hs_error lost = {0};
        struct run_ctx rc = {&rd.in.com, opt, out, wall_now(), unconverged, sizeof unconverged, &lost};
        struct guarded_run g = {&rd, &rc, err};
        r = dyn_guarded(run_guarded, &g, err);
        /* every case it ran lost (lost.h): a numerical failure, not a run with nothing to say */
        if (!r && lost.status && out_result_count(out) == 0) *err = lost, r = (int)lost.status;
    }
    read_free(&rd);
    /* runners that make their own cases (isometric, lateral_pinch, sensitivity) report only the
     * one asked for; a runner of a scene without cases reports its one run whatever --case said,
     * so the reported case names decide */
    int found = 0;
    for (int k = 0; !r && opt->only_case && k < out_result_count(out) && !found; k++) {
        const char *cn = "";
        out_result_get(out, k, &cn, NULL, NULL, NULL);
        found = strcmp(cn, opt->only_case) == 0;
    }
    if (!r && opt->only_case && !found)
        return hs_fail(err, HS_EINPUT, sc->path, 0, "--case", "the %s experiment has no case named '%s'%s",
                       sc->experiment, opt->only_case, sc->ncases ? "" : " (the scene defines no cases)");
    return r;
}

/* The cylinder of case c must not start inside the palm (env_palm_box): the dynamics has no palm
 * body, so nothing would push it out, and the opened hand, which rests against the cylinder where
 * it would overlap it, cannot move the palm away. Deeper than ENV_PALM_TOUCH_M is an input error at
 * the position key whose change frees it soonest. The fingers' and thumb's capsules are not checked
 * here: the opened posture is solved with the cylinder as an obstacle, and a pad found deep in it
 * at the start is refused by the dynamics (sim.c, "the object starts inside the hand"). */
int exp_check_outside_palm(const struct scene *sc, int c, const struct hand_model *m, const struct environment *env,
                           struct hs_error *err)
{
    if (env->kind != ENV_FREE_CYLINDER && env->kind != ENV_FIXED_CYLINDER) return HS_OK;
    int axis;
    double depth_m = env_palm_overlap(m, env, &axis);
    if (!(depth_m > ENV_PALM_TOUCH_M)) return HS_OK;
    double lo[3], hi[3];
    env_palm_box(m, lo, hi);
    static const char *const key[3] = {"x_cm", "y_cm", "z_cm"};
    hs_fail(err, HS_EINPUT, sc->path, 0, key[axis],
            "%s%s: the %.1f cm cylinder at (%.2f, %.2f, %.2f) cm starts %.2f cm deep inside the palm (the box "
            "X %.2f..%.2f, Y %.2f..%.2f, Z %.2f..%.2f cm; up to %.1f mm counts as touching); the shortest way out "
            "is along %c",
            c >= 0 ? "case " : "the scene's object", c >= 0 ? sc->case_name[c] : "", 200 * env->radius_m,
            100 * env->centre_m[0], 100 * env->centre_m[1], 100 * env->centre_m[2], 100 * depth_m, 100 * lo[0],
            100 * hi[0], 100 * lo[1], 100 * hi[1], 100 * lo[2], 100 * hi[2], 1000 * ENV_PALM_TOUCH_M, "XYZ"[axis]);
    scene_locate_object(sc, c, key[axis], err);
    return HS_EINPUT;
}
