/* api.c: the public interface (include/handsim.h) over the internals: scene.h and model.h for
 * loading, sim.h for the dynamic run and its saved state, statics.h for the equilibrium posture,
 * experiment.h and output.h for a scene's run to its figures. Nothing here computes physics; it
 * checks arguments, owns memory and turns struct hs_error into the calling thread's error record.
 *
 * Why no lock around the work: loading, static solves, optimizations and hs_run keep all their
 * state in the call (the library holds no mutable static outside the few registries below, which
 * tests/test_globals.c holds it to), so two threads may load, solve and run at once. What is truly
 * process-wide has its own small guard: the data folder (found once, call_once), the cancel tokens'
 * free list (cancel_lock), the handle registry (handles.c), ODE's library state and error handlers
 * (dynamics.c), and the signal cleanup's list of active runs (out_cleanup.c). docs/api.md says which.
 *
 * Why the host survives: every handle is looked up in the registry of live handles (handles.h) before
 * it is read, so a freed or foreign pointer is refused and a second free does nothing; a saved state
 * is checked against the simulation it is restored into (its object and DoF layout, finite values,
 * unit quaternions) before ODE sees it; the calls that reach ODE run under dyn_guarded, so a check
 * of ODE's own unwinds to here instead of aborting; and the library installs no signal handler: a
 * run is stopped through an hs_cancel token, which the command line's handlers or a host's set. */
#define _GNU_SOURCE /* dladdr: where the shared library itself lies, to find its data folder */
#include "handsim.h"
#include "dynamics.h"
#include "error.h"
#include "handles.h"
#include "api_internal.h"
#include "experiment.h"
#include "model.h"
#include "output.h"
#include "paths.h"
#include "scene.h"
#include "sim.h"
#include "statics.h"
#include <dlfcn.h>
#include <errno.h>
#include <ftw.h>
#include <limits.h>
#include <math.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <threads.h>
#include <sys/stat.h>
#include <unistd.h>

#include "version.h"

/* The public indices are the internal ones: the header's enums are this order, fixed. */
#define SAME(a, b) ((int)(a) == (int)(b))
_Static_assert(SAME(HS_DOF_COUNT, DOF_COUNT) && SAME(HS_DOF_CMC_ADD, DOF_CMC_ADD) &&
                   SAME(HS_DOF_MCP_FLEX, DOF_MCP_FLEX) && SAME(HS_DOF_DIP_FLEX, DOF_DIP_FLEX),
               "DoF order");
_Static_assert(SAME(HS_MUSCLE_COUNT, MUS_COUNT) && SAME(HS_MUSCLE_FDS, MUS_FDS) && SAME(HS_MUSCLE_FPL, MUS_FPL) &&
                   SAME(HS_MUSCLE_EPB, MUS_EPB) && SAME(HS_MUSCLE_APB, MUS_APB) && SAME(HS_MUSCLE_DI1T, MUS_DI1T),
               "muscle order");
_Static_assert(SAME(HS_PAD_COUNT, PAD_COUNT) && SAME(HS_PAD_WEB, PAD_WEB) && SAME(HS_PAD_IPP, PAD_IPP) &&
                   SAME(HS_PAD_IDP, PAD_IDP),
               "pad order");
_Static_assert(SAME(HS_STATUS_INPUT, HS_EINPUT) && SAME(HS_STATUS_NUMERIC, HS_ENUMERIC) &&
                   SAME(HS_STATUS_INTERNAL, HS_EINTERNAL) && SAME(HS_STATUS_CANCELLED, HS_ECANCELLED),
               "statuses");

struct hs_cancel {
    atomic_int live;
    atomic_int requested;
    struct hs_cancel *next_free;
};
struct hs_result_row {
    char *case_name, *quantity, *unit;
    double value;
};
struct hs_results {
    int n;
    struct hs_result_row *row;
};

/* ---- the error record, one per thread -------------------------------------------------------------- */
static _Thread_local struct hs_error api_err;
static _Thread_local char api_msg[1400];

/* Keep err as the thread's record; returns its status. */
int keep(const struct hs_error *err)
{
    api_err = *err;
    if (api_err.status == HS_OK) api_err.status = HS_EINTERNAL; /* a failure always has a status */
    hs_error_format(&api_err, api_msg, sizeof api_msg);
    return (int)api_err.status;
}

/* A failure of the call itself (a bad argument): key names the function's argument. */
int misuse(enum hs_status st, const char *key, const char *fmt, ...)
{
    struct hs_error e = {0};
    e.status = st;
    snprintf(e.key, sizeof e.key, "%s", key);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e.msg, sizeof e.msg, fmt, ap);
    va_end(ap);
    return keep(&e);
}

/* A handle argument that is not a live handle of its kind (NULL, freed, or another kind of handle). */
int dead(const char *fn, const char *arg)
{
    return misuse(HS_EINTERNAL, arg, "%s: %s is not a live handle (NULL, already freed, or of another kind)", fn, arg);
}

/* h registered as a live handle of kind, or freed with free_fn and NULL when the registry is out of memory. */
void *registered(void *h, enum handle_kind kind, void (*free_fn)(void *))
{
    if (h && handle_add(h, kind) != 0) {
        free_fn(h);
        misuse(HS_EINTERNAL, "", "out of memory registering a handle");
        return NULL;
    }
    return h;
}

int hs_error_status(void) { return (int)api_err.status; }
const char *hs_error_message(void) { return api_msg; }
const char *hs_error_file(void) { return api_err.file; }
int hs_error_line(void) { return api_err.line; }
const char *hs_error_key(void) { return api_err.key; }

const char *hs_version(void) { return HANDSIM_VERSION; }

/* ---- the data folder, found once ------------------------------------------------------------------- */
static once_flag api_once = ONCE_FLAG_INIT;
static char api_data[PATH_MAX]; /* written once under api_once, then only read */

static int holds_data(const char *dir)
{
    char probe[PATH_MAX + 64];
    snprintf(probe, sizeof probe, "%s/scenes/hand/segments.tsv", dir);
    return access(probe, R_OK) == 0;
}

/* $HANDSIM_DATA; else beside the library: LIB/.. when it holds the hand tables (build/libhandsim.so in
 * the source tree), LIB/../share/handsim (PREFIX/lib, installed by make install); else where the
 * command line would look (paths.h: beside the program, else the current folder). A program linked
 * with the static library finds its data as the command line does. */
static void api_init(void)
{
    const char *env = getenv("HANDSIM_DATA");
    if (env && env[0]) {
        snprintf(api_data, sizeof api_data, "%s", env);
        return;
    }
    Dl_info info;
    char lib[PATH_MAX];
    if (dladdr((void *)hs_data_folder, &info) && info.dli_fname && realpath(info.dli_fname, lib)) {
        char *slash = strrchr(lib, '/');
        if (slash) *slash = '\0';
        char up[PATH_MAX + 32];
        snprintf(up, sizeof up, "%s/..", lib);
        char canon[PATH_MAX];
        if (holds_data(up) && realpath(up, canon)) {
            snprintf(api_data, sizeof api_data, "%s", canon);
            return;
        }
        snprintf(up, sizeof up, "%s/../share/handsim", lib);
        if (holds_data(up) && realpath(up, canon)) {
            snprintf(api_data, sizeof api_data, "%s", canon);
            return;
        }
    }
    hs_data_dir(api_data, sizeof api_data);
}

static void find_data(void) { call_once(&api_once, api_init); }

const char *hs_data_folder(void)
{
    call_once(&api_once, api_init);
    return api_data;
}

/* ---- names ----------------------------------------------------------------------------------------- */
static const char *const *names_of(int kind, int *count)
{
    switch (kind) {
    case HS_KIND_DOF: *count = DOF_COUNT; return hs_dof_name;
    case HS_KIND_MUSCLE: *count = MUS_COUNT; return hs_muscle_abbr;
    case HS_KIND_PAD: *count = PAD_COUNT; return hs_pad_name;
    default: *count = 0; return NULL;
    }
}

const char *hs_name_of(int kind, int i)
{
    int n;
    const char *const *names = names_of(kind, &n);
    return names && i >= 0 && i < n ? names[i] : NULL;
}

int hs_index_of(int kind, const char *name)
{
    int n;
    const char *const *names = names_of(kind, &n);
    for (int i = 0; names && name && i < n; i++)
        if (strcmp(names[i], name) == 0) return i;
    return -1;
}

/* ---- scenes ---------------------------------------------------------------------------------------- */
hs_scene *hs_scene_load(const char *path)
{
    if (!path) {
        misuse(HS_EINPUT, "path", "hs_scene_load: no scene file given");
        return NULL;
    }
    hs_scene *h = calloc(1, sizeof *h);
    if (!h) {
        misuse(HS_EINTERNAL, "", "%s: out of memory", path);
        return NULL;
    }
    struct hs_error err = {0};
    find_data();
    int r = scene_load(path, api_data, &h->sc, &err);
    if (r) scene_free(&h->sc);
    if (r) {
        keep(&err);
        free(h);
        return NULL;
    }
    return registered(h, HANDLE_SCENE, free);
}

/* What `handsim check` does (main.c): the reading a run makes before its first step, the hand
 * models and every key of the experiment, computing nothing. */
int hs_scene_check(const hs_scene *h)
{
    if (!LIVE_SCENE(h)) return dead("hs_scene_check", "sc");
    struct hs_error err = {0};
    struct run_opts opt = {.quiet = 1};
    opt.frames.at_s = -1;
    int r = experiment_check(&h->sc, &opt, &err);
    return r ? keep(&err) : HS_OK;
}

void hs_scene_free(hs_scene *sc)
{
    if (!handle_remove(sc, HANDLE_SCENE)) return; /* NULL, freed already, or not a scene: nothing to do */
    scene_free(&sc->sc);
    free(sc);
}

/* The getters of a dead scene give what they give for NULL, with the reason in the error record. */
static int scene_ok(const hs_scene *sc, const char *fn)
{
    if (LIVE_SCENE(sc)) return 1;
    dead(fn, "sc");
    return 0;
}
const char *hs_scene_experiment(const hs_scene *sc)
{
    return scene_ok(sc, "hs_scene_experiment") ? sc->sc.experiment : NULL;
}
int hs_scene_case_count(const hs_scene *sc) { return scene_ok(sc, "hs_scene_case_count") ? sc->sc.ncases : 0; }
double hs_scene_time_step_s(const hs_scene *sc) { return scene_ok(sc, "hs_scene_time_step_s") ? sc->sc.dt_s : 0; }
double hs_scene_duration_s(const hs_scene *sc) { return scene_ok(sc, "hs_scene_duration_s") ? sc->sc.duration_s : 0; }

const char *hs_scene_case_name(const hs_scene *sc, int c)
{
    return scene_ok(sc, "hs_scene_case_name") && c >= 0 && c < sc->sc.ncases ? sc->sc.case_name[c] : NULL;
}

int hs_scene_case_index(const hs_scene *sc, const char *name)
{
    if (!scene_ok(sc, "hs_scene_case_index")) return -1;
    for (int c = 0; name && c < sc->sc.ncases; c++)
        if (strcmp(sc->sc.case_name[c], name) == 0) return c;
    return -1;
}

/* The object of case c (-1: the scene's own), or none without a scene. */
int case_object(const hs_scene *sc, int c, struct environment *env, struct hs_error *err)
{
    if (!sc) {
        *env = environment_default();
        return HS_OK;
    }
    if (!LIVE_SCENE(sc))
        return hs_fail(err, HS_EINTERNAL, "", 0, "sc",
                       "the scene is not a live handle (already freed, or of another kind)");
    if (c < -1 || c >= sc->sc.ncases)
        return hs_fail(err, HS_EINPUT, sc->sc.path, 0, "case_index", "%d is not a case of the scene (it has %d)", c,
                       sc->sc.ncases);
    if (c >= 0) return scene_case_object(&sc->sc, c, env, err);
    *env = sc->sc.object;
    /* a scene with cases may leave its object to them (diameter and mass per case): then it names none
     * by itself, and a body of zero size must not reach the dynamics */
    const int cylinder = env->kind == ENV_FIXED_CYLINDER || env->kind == ENV_FREE_CYLINDER;
    if (cylinder && !(env->radius_m > 0 && env->length_m > 0 && (env->kind != ENV_FREE_CYLINDER || env->mass_kg > 0)))
        return hs_fail(err, HS_EINPUT, sc->sc.path, 0, "object",
                       "the scene's own object is incomplete (its cases complete it): give a case index");
    return HS_OK;
}

/* ---- models ---------------------------------------------------------------------------------------- */
hs_model *hs_model_load(const char *data_dir)
{
    hs_model *h = calloc(1, sizeof *h);
    if (!h) {
        misuse(HS_EINTERNAL, "", "hs_model_load: out of memory");
        return NULL;
    }
    struct model_spec spec;
    model_spec_default(&spec);
    struct hs_error err = {0};
    find_data();
    const char *dir = data_dir ? data_dir : api_data;
    size_t len = strlen(dir);
    int r = len < sizeof spec.data_dir
                ? HS_OK
                : hs_fail(&err, HS_EINPUT, "", 0, "data_dir", "the folder name is %zu characters long (at most %zu)",
                          len, sizeof spec.data_dir - 1);
    if (!r) memcpy(spec.data_dir, dir, len + 1);
    if (!r) r = model_load(&h->m, &spec, &err);
    if (r) {
        keep(&err);
        free(h);
        return NULL;
    }
    return registered(h, HANDLE_MODEL, free);
}

hs_model *hs_model_from_scene(const hs_scene *sc, int c)
{
    if (!LIVE_SCENE(sc)) {
        dead("hs_model_from_scene", "sc");
        return NULL;
    }
    struct hs_error err = {0};
    struct model_spec spec;
    if (c < -1 || c >= sc->sc.ncases) {
        hs_fail(&err, HS_EINPUT, sc->sc.path, 0, "case_index", "%d is not a case of the scene (it has %d)", c,
                sc->sc.ncases);
        keep(&err);
        return NULL;
    }
    hs_model *h = calloc(1, sizeof *h);
    if (!h) {
        misuse(HS_EINTERNAL, "", "hs_model_from_scene: out of memory");
        return NULL;
    }
    int r = c >= 0 ? scene_case_hand(&sc->sc, c, &spec, &err) : (spec = sc->sc.hand, HS_OK);
    if (!r) r = load_scene_model(&sc->sc, c, &spec, &h->m, &err);
    if (r) {
        keep(&err);
        free(h);
        return NULL;
    }
    return registered(h, HANDLE_MODEL, free);
}

void hs_model_free(hs_model *m)
{
    if (handle_remove(m, HANDLE_MODEL)) free(m);
}

int hs_model_set_activation_max(hs_model *m, int u, double a)
{
    if (!LIVE_MODEL(m)) return dead("hs_model_set_activation_max", "m");
    if (u < 0 || u >= MUS_COUNT)
        return misuse(HS_EINPUT, "muscle", "%d is not a muscle index (0 to %d)", u, MUS_COUNT - 1);
    if (!(a >= 0 && a <= 1)) return misuse(HS_EINPUT, hs_muscle_abbr[u], "activation_max %g is outside [0, 1]", a);
    m->m.act_cap_set[u] = 1;
    m->m.act_cap[u] = a;
    return HS_OK;
}

/* n fractions in [0, 1], or NULL; the message names the muscle, what names the argument. */
int check_fractions(const double *v, int n, const char *what)
{
    for (int i = 0; v && i < n; i++)
        if (!(v[i] >= 0 && v[i] <= 1))
            return misuse(HS_EINPUT, hs_muscle_abbr[i], "%s %g is outside [0, 1]", what, v[i]);
    return HS_OK;
}

static int check_angles(const double *q, const char *what)
{
    for (int d = 0; q && d < DOF_COUNT; d++)
        if (!isfinite(q[d])) return misuse(HS_EINPUT, hs_dof_name[d], "%s is not finite", what);
    return HS_OK;
}

/* A starting posture within every joint's hard stops: outside them the first step slams into a stop
 * and fails numerically (the experiments refuse it for the same reason, check_posture). */
int check_start(const struct hand_model *m, const double *q)
{
    int r = check_angles(q, "q0_rad");
    for (int d = 0; q && !r && d < DOF_COUNT; d++)
        if (q[d] < m->stop_min_rad[d] || q[d] > m->stop_max_rad[d])
            r = misuse(HS_EINPUT, hs_dof_name[d],
                       "q0_rad %.4g rad (%.1f deg) is outside the hard stops [%.1f, %.1f] deg", q[d], q[d] / HS_DEG,
                       m->stop_min_rad[d] / HS_DEG, m->stop_max_rad[d] / HS_DEG);
    return r;
}

int hs_static_posture(const hs_model *m, const hs_scene *sc, int c, const double *act, const double *q_guess,
                      double *q_out)
{
    if (!LIVE_MODEL(m)) return dead("hs_static_posture", "m");
    if (sc && !LIVE_SCENE(sc)) return dead("hs_static_posture", "sc");
    if (!act || !q_out) return misuse(HS_EINTERNAL, "", "hs_static_posture: act and q_out_rad are required");
    int r = check_fractions(act, MUS_COUNT, "activation");
    if (!r) r = check_angles(q_guess, "q_guess_rad");
    if (r) return r;
    struct hs_error err = {0};
    struct environment env;
    if ((r = case_object(sc, c, &env, &err))) return keep(&err);
    if (env.kind == ENV_FREE_CYLINDER) env.kind = ENV_FIXED_CYLINDER; /* held where it stands */
    double q0[DOF_COUNT] = {0};
    if (q_guess) memcpy(q0, q_guess, sizeof q0);
    struct static_result sr;
    r = statics_solve(&m->m, &env, act, q0, &sr, &err);
    if (r) return keep(&err);
    memcpy(q_out, sr.q_rad, sizeof sr.q_rad);
    if (!sr.converged) {
        hs_fail(&err, HS_ENUMERIC, "", 0, "statics",
                "the static solve did not balance (residual %.3g N m after %d iterations)", sr.residual_Nm,
                sr.iterations);
        return keep(&err);
    }
    return HS_OK;
}

/* ---- experiments ----------------------------------------------------------------------------------- */
static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st, (void)flag, (void)ftw;
    return remove(path);
}

void hs_results_free(hs_results *r)
{
    if (!handle_remove(r, HANDLE_RESULTS)) return;
    for (int i = 0; i < r->n; i++) free(r->row[i].case_name), free(r->row[i].quantity), free(r->row[i].unit);
    free(r->row);
    free(r);
}

/* A results struct not (yet) registered, freed whole. */
static void results_discard(hs_results *r)
{
    if (!r) return;
    for (int i = 0; i < r->n; i++) free(r->row[i].case_name), free(r->row[i].quantity), free(r->row[i].unit);
    free(r->row);
    free(r);
}

/* The figures o holds, copied (they live in o only until out_commit or out_abort). */
static hs_results *collect(const struct out *o, struct hs_error *err)
{
    hs_results *res = calloc(1, sizeof *res);
    int n = out_result_count(o);
    if (res && n > 0) res->row = calloc((size_t)n, sizeof *res->row);
    for (int i = 0; res && (n == 0 || res->row) && i < n; i++) {
        const char *c, *q, *u;
        double v;
        out_result_get(o, i, &c, &q, &v, &u);
        struct hs_result_row *row = &res->row[res->n++];
        row->case_name = strdup(c ? c : ""), row->quantity = strdup(q ? q : ""), row->unit = strdup(u ? u : "");
        row->value = v;
        if (!row->case_name || !row->quantity || !row->unit) break;
    }
    if (!res || (n > 0 && (!res->row || res->n < n || !res->row[n - 1].unit)) || handle_add(res, HANDLE_RESULTS) != 0) {
        results_discard(res);
        hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory gathering the results");
        return NULL;
    }
    return res;
}

/* ---- cancel tokens ---------------------------------------------------------------------------------- */
/* Process-wide by design: a token's memory is never given back to malloc (api_internal.h), so the
 * freed ones wait here for the next hs_cancel_create, under cancel_lock. */
static struct hs_cancel *cancel_free_list;
static mtx_t cancel_lock;
static once_flag cancel_once = ONCE_FLAG_INIT;
static void cancel_lock_init(void) { mtx_init(&cancel_lock, mtx_plain); }
static void list_lock(void)
{
    call_once(&cancel_once, cancel_lock_init);
    mtx_lock(&cancel_lock);
}
static void list_unlock(void) { mtx_unlock(&cancel_lock); }
enum { CANCEL_FREED = 0, CANCEL_LIVE = 0x5ca1ab1e };

hs_cancel *hs_cancel_create(void)
{
    list_lock();
    hs_cancel *c = cancel_free_list;
    if (c) cancel_free_list = c->next_free;
    list_unlock();
    if (!c && !(c = calloc(1, sizeof *c))) {
        misuse(HS_EINTERNAL, "", "hs_cancel_create: out of memory");
        return NULL;
    }
    c->next_free = NULL;
    atomic_store(&c->requested, 0);
    atomic_store(&c->live, CANCEL_LIVE);
    if (handle_add(c, HANDLE_CANCEL) != 0) {
        atomic_store(&c->live, CANCEL_FREED);
        misuse(HS_EINTERNAL, "", "hs_cancel_create: out of memory registering the handle");
        list_lock();
        c->next_free = cancel_free_list, cancel_free_list = c;
        list_unlock();
        return NULL;
    }
    return c;
}

void hs_cancel_free(hs_cancel *c)
{
    if (!handle_remove(c, HANDLE_CANCEL)) return;
    atomic_store(&c->live, CANCEL_FREED);
    list_lock();
    c->next_free = cancel_free_list, cancel_free_list = c;
    list_unlock();
}

/* No lock and no registry (a signal handler may call it): the token's own state, in memory that is
 * never freed, says whether it is live. */
int hs_cancel_request(hs_cancel *c)
{
    if (!c || atomic_load(&c->live) != CANCEL_LIVE) return HS_STATUS_INTERNAL;
    atomic_store(&c->requested, 1);
    return HS_STATUS_OK;
}

int hs_cancel_requested(const hs_cancel *c)
{
    if (!handle_live(c, HANDLE_CANCEL)) return dead("hs_cancel_requested", "c"), 0;
    return atomic_load(&((hs_cancel *)(uintptr_t)c)->requested) != 0;
}

int hs_cancel_reset(hs_cancel *c)
{
    if (!handle_live(c, HANDLE_CANCEL)) return dead("hs_cancel_reset", "c");
    atomic_store(&c->requested, 0);
    return HS_OK;
}

/* The run: a temporary folder's outputs, or out_dir's; the staging folder goes on
 * every path but a successful publication (out_abort). Under dyn_guarded (the run steps ODE). */
struct run_call {
    struct scene *sc;
    const char *case_name, *out_dir, *dir;
    const atomic_int *cancel;
    hs_results *res;
    struct hs_error *err;
};

static int call_run(void *ctx)
{
    struct run_call *c = ctx;
    struct hs_error *err = c->err;
    struct out *o = out_begin(c->dir, c->sc->experiment, err);
    int r = o ? HS_OK : (err->status ? (int)err->status : HS_EINTERNAL);
    if (!r && c->out_dir) {
        char *text = scene_resolved_text(c->sc);
        r = out_record(o, text ? text : "", HANDSIM_VERSION, HANDSIM_GITREV, err);
        free(text);
    }
    struct run_opts opt = {.only_case = c->case_name, .quiet = 1, .cancel = c->cancel};
    opt.frames.at_s = -1;
    if (!r) r = experiment_run(c->sc, &opt, o, err);
    if (!r && c->cancel && atomic_load(c->cancel))
        r = hs_fail(err, HS_ECANCELLED, "", 0, "", "the run was cancelled (hs_cancel_request)");
    if (!r && !(c->res = collect(o, err))) r = HS_EINTERNAL;
    if (o && (r || !c->out_dir)) out_abort(o);
    else if (o && (r = out_commit(o, err))) {
        hs_results_free(c->res);
        c->res = NULL;
    }
    return r;
}

hs_results *hs_run_cancellable(const hs_scene *h, const char *case_name, const char *out_dir, hs_cancel *cancel)
{
    if (!LIVE_SCENE(h)) {
        dead("hs_run", "sc");
        return NULL;
    }
    if (cancel && !handle_live(cancel, HANDLE_CANCEL)) {
        dead("hs_run_cancellable", "cancel");
        return NULL;
    }
    struct hs_error err = {0};
    char tmp[PATH_MAX] = "", dir[PATH_MAX + 8];
    if (!out_dir) {
        const char *t = getenv("TMPDIR");
        snprintf(tmp, sizeof tmp, "%s/handsim-run-XXXXXX", t && t[0] ? t : "/tmp");
        if (!mkdtemp(tmp)) {
            hs_fail(&err, HS_EINTERNAL, tmp, 0, "", "cannot make a temporary folder: %s", strerror(errno));
            keep(&err);
            return NULL;
        }
        snprintf(dir, sizeof dir, "%s/run", tmp);
    } else {
        snprintf(dir, sizeof dir, "%s", out_dir);
    }
    /* a shallow copy (the libconfig settings stay the scene's, only read) whose outputs the run may
     * adjust: without out_dir only the figures are wanted; frames need the renderer, which the
     * library does not hold. On the heap: a struct scene is large (16 kB). */
    struct scene *run_sc = malloc(sizeof *run_sc);
    int r = run_sc ? HS_OK : hs_fail(&err, HS_EINTERNAL, "", 0, "", "hs_run: out of memory");
    struct run_call call = {run_sc, case_name, out_dir, dir, cancel ? &cancel->requested : NULL, NULL, &err};
    if (run_sc) {
        *run_sc = h->sc;
        if (!out_dir) run_sc->want_trajectory = 0;
        run_sc->want_frames = 0;
        r = dyn_guarded(call_run, &call, &err);
        free(run_sc);
    }
    if (tmp[0]) nftw(tmp, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
    if (r) {
        keep(&err);
        return NULL;
    }
    return call.res;
}

hs_results *hs_run(const hs_scene *h, const char *case_name, const char *out_dir)
{
    return hs_run_cancellable(h, case_name, out_dir, NULL);
}

int hs_results_count(const hs_results *r) { return LIVE_RESULTS(r) ? r->n : (dead("hs_results_count", "r"), 0); }

int hs_results_get(const hs_results *r, int i, const char **case_name, const char **quantity, double *value,
                   const char **unit)
{
    if (!LIVE_RESULTS(r)) return dead("hs_results_get", "r");
    if (i < 0 || i >= r->n) return misuse(HS_EINPUT, "i", "row %d is not a result row (there are %d)", i, r->n);
    const struct hs_result_row *row = &r->row[i];
    if (case_name) *case_name = row->case_name;
    if (quantity) *quantity = row->quantity;
    if (value) *value = row->value;
    if (unit) *unit = row->unit;
    return HS_OK;
}

int hs_results_find(const hs_results *r, const char *case_name, const char *quantity, double *value)
{
    if (!LIVE_RESULTS(r)) return dead("hs_results_find", "r");
    for (int i = 0; case_name && quantity && i < r->n; i++)
        if (strcmp(r->row[i].case_name, case_name) == 0 && strcmp(r->row[i].quantity, quantity) == 0) {
            if (value) *value = r->row[i].value;
            return HS_OK;
        }
    return misuse(HS_EINPUT, quantity ? quantity : "", "no result for case '%s', quantity '%s'",
                  case_name ? case_name : "", quantity ? quantity : "");
}
