/* api_sim.c: the public interface's simulations and saved states (include/handsim.h, "simulations"):
 * a simulation owns a copy of its model and a struct sim; every call that reaches ODE runs under
 * dyn_guarded, and a state is checked against the simulation before it is restored (api_internal.h
 * for what is shared with api.c). A simulation touches only its own struct and needs no lock. */
#include "api_internal.h"
#include "dynamics.h"
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* ---- simulations ----------------------------------------------------------------------------------- */
/* The calls that reach ODE run under dyn_guarded (dynamics.h): the context of each. */
struct sim_call {
    hs_sim *h;
    const struct environment *env;
    const double *q0, *act0;
    double dt_s;
    int nsteps;
    const struct sim_saved *in; /* restore */
    struct sim_saved *out;      /* save */
    struct hs_error *err;
};

static int call_init(void *ctx)
{
    struct sim_call *c = ctx;
    double zero[DOF_COUNT] = {0};
    return sim_init(&c->h->sim, &c->h->m, c->env, c->q0 ? c->q0 : zero, c->act0, c->err);
}

static int call_reset(void *ctx)
{
    struct sim_call *c = ctx;
    double zero[DOF_COUNT] = {0};
    return sim_reset(&c->h->sim, c->q0 ? c->q0 : zero, c->act0, c->err);
}

static int call_step(void *ctx)
{
    struct sim_call *c = ctx;
    for (int i = 0; i < c->nsteps; i++)
        if (sim_step(&c->h->sim, c->dt_s, c->err) != HS_OK) return c->err->status ? (int)c->err->status : HS_ENUMERIC;
    return HS_OK;
}

static int call_restore(void *ctx)
{
    struct sim_call *c = ctx;
    sim_set_state(&c->h->sim, c->in);
    return HS_OK;
}

static int call_save(void *ctx)
{
    struct sim_call *c = ctx;
    sim_get_state(&c->h->sim, c->out);
    return HS_OK;
}

/* fn under the guard; an ODE failure (HS_EINTERNAL from the guard, with "ODE" as its key) leaves
 * the simulation failed. */
static int guarded(hs_sim *h, int (*fn)(void *), struct sim_call *c)
{
    int r = dyn_guarded(fn, c, c->err);
    if (r == HS_EINTERNAL && strcmp(c->err->key, "ODE") == 0) h->failed = 1;
    return r;
}

/* A simulation that may be stepped: live and not failed. */
static int sim_usable(const hs_sim *s, const char *fn)
{
    if (!LIVE_SIM(s)) return dead(fn, "s");
    if (s->failed)
        return misuse(HS_EINTERNAL, "s",
                      "%s: the simulation failed inside the rigid-body engine; free it and create a new one", fn);
    return HS_OK;
}

hs_sim *hs_sim_create(const hs_model *m, const hs_scene *sc, int c, const double *q0, const double *act0)
{
    if (!LIVE_MODEL(m)) {
        dead("hs_sim_create", "m");
        return NULL;
    }
    if (sc && !LIVE_SCENE(sc)) {
        dead("hs_sim_create", "sc");
        return NULL;
    }
    if (check_fractions(act0, MUS_COUNT, "activation") || check_start(&m->m, q0)) return NULL;
    struct hs_error err = {0};
    struct environment env;
    if (case_object(sc, c, &env, &err)) {
        keep(&err);
        return NULL;
    }
    hs_sim *h = calloc(1, sizeof *h);
    if (!h) {
        misuse(HS_EINTERNAL, "", "hs_sim_create: out of memory");
        return NULL;
    }
    h->m = m->m;
    struct sim_call call = {.h = h, .env = &env, .q0 = q0, .act0 = act0, .err = &err};
    if (dyn_guarded(call_init, &call, &err)) {
        if (strcmp(err.key, "ODE") != 0) sim_free(&h->sim); /* after an ODE failure its world is not touched again */
        free(h);
        keep(&err);
        return NULL;
    }
    if (handle_add(h, HANDLE_SIM) != 0) {
        sim_free(&h->sim);
        free(h);
        misuse(HS_EINTERNAL, "", "hs_sim_create: out of memory registering the handle");
        return NULL;
    }
    return h;
}

void hs_sim_free(hs_sim *s)
{
    if (!handle_remove(s, HANDLE_SIM)) return;
    sim_free(&s->sim);
    free(s);
}

int hs_sim_reset(hs_sim *s, const double *q0, const double *act0)
{
    if (!LIVE_SIM(s)) return dead("hs_sim_reset", "s");
    int r = check_fractions(act0, MUS_COUNT, "activation");
    if (!r) r = check_start(&s->m, q0);
    if (r) return r;
    struct hs_error err = {0};
    struct sim_call call = {.h = s, .q0 = q0, .act0 = act0, .err = &err};
    s->failed = 0; /* a fresh world */
    return guarded(s, call_reset, &call) ? keep(&err) : HS_OK;
}

int hs_sim_set_excitation(hs_sim *s, int u, double e)
{
    if (!LIVE_SIM(s)) return dead("hs_sim_set_excitation", "s");
    if (u < 0 || u >= MUS_COUNT)
        return misuse(HS_EINPUT, "muscle", "%d is not a muscle index (0 to %d)", u, MUS_COUNT - 1);
    if (!(e >= 0 && e <= 1)) return misuse(HS_EINPUT, hs_muscle_abbr[u], "excitation %g is outside [0, 1]", e);
    s->sim.s.alpha[u] = e;
    return HS_OK;
}

int hs_sim_set_excitations(hs_sim *s, const double *e)
{
    if (!LIVE_SIM(s)) return dead("hs_sim_set_excitations", "s");
    if (!e) return misuse(HS_EINTERNAL, "excitations", "hs_sim_set_excitations: no values");
    int r = check_fractions(e, MUS_COUNT, "excitation");
    if (r) return r;
    memcpy(s->sim.s.alpha, e, sizeof s->sim.s.alpha);
    return HS_OK;
}

int hs_sim_step(hs_sim *s, double dt_s, int nsteps)
{
    int r = sim_usable(s, "hs_sim_step");
    if (r) return r;
    if (!(dt_s >= 1e-6 && dt_s <= 0.1))
        return misuse(HS_EINPUT, "dt_s", "%g s is not a time step in [1e-6, 0.1] s", dt_s);
    if (nsteps < 0) return misuse(HS_EINPUT, "nsteps", "%d steps: expected 0 or more", nsteps);
    struct hs_error err = {0};
    struct sim_call call = {.h = s, .dt_s = dt_s, .nsteps = nsteps, .err = &err};
    return guarded(s, call_step, &call) ? keep(&err) : HS_OK;
}

double hs_sim_time_s(const hs_sim *s) { return LIVE_SIM(s) ? s->sim.s.t_s : (dead("hs_sim_time_s", "s"), NAN); }
double hs_sim_grip_N(const hs_sim *s)
{
    return LIVE_SIM(s) ? sim_index_grip_N(&s->sim.s) : (dead("hs_sim_grip_N", "s"), NAN);
}

/* n values of the simulation's field at offset into out; NaN for a dead handle, so that a misuse
 * cannot pass for a state. */
static void copy_out(const hs_sim *s, const char *fn, size_t offset, int n, double *out)
{
    int ok = LIVE_SIM(s);
    if (!ok) dead(fn, "s");
    const double *from = ok ? (const double *)((const char *)&s->sim.s + offset) : NULL;
    for (int i = 0; out && i < n; i++) out[i] = ok ? from[i] : NAN;
}
#define GETTER(name, field, n)                                                    \
    void hs_sim_##name(const hs_sim *s, double *out)                              \
    {                                                                             \
        copy_out(s, "hs_sim_" #name, offsetof(struct hand_state, field), n, out); \
    }
GETTER(angles_rad, q_rad, DOF_COUNT)
GETTER(rates_rad_s, qd_rad_s, DOF_COUNT)
GETTER(excitations, alpha, MUS_COUNT)
GETTER(activations, act, MUS_COUNT)
GETTER(muscle_forces_N, muscle_force_N, MUS_COUNT)
GETTER(pad_normal_forces_N, pad_normal_N, PAD_COUNT)
GETTER(pad_friction_forces_N, pad_friction_N, PAD_COUNT)
GETTER(object_centre_m, obj.centre_m, 3)

hs_state *hs_state_create(void)
{
    hs_state *st = calloc(1, sizeof *st);
    if (!st) misuse(HS_EINTERNAL, "", "hs_state_create: out of memory");
    return registered(st, HANDLE_STATE, free);
}

void hs_state_free(hs_state *st)
{
    if (handle_remove(st, HANDLE_STATE)) free(st);
}

static struct hs_layout layout_of(const hs_sim *s)
{
    struct hs_layout L;
    memset(&L, 0, sizeof L);
    L.free_object = s->sim.env.kind == ENV_FREE_CYLINDER;
    if (L.free_object)
        L.object_m_kg[0] = s->sim.env.radius_m, L.object_m_kg[1] = s->sim.env.length_m,
        L.object_m_kg[2] = s->sim.env.mass_kg;
    for (int k = 0; k < SEG_COUNT; k++) L.seg_m[k][0] = s->m.seg[k].length_m, L.seg_m[k][1] = s->m.seg[k].radius_m;
    for (int d = 0; d < DOF_COUNT; d++)
        L.fused[d] = s->m.fused[d], L.fused_rad[d] = s->m.fused[d] ? s->m.fused_rad[d] : 0;
    return L;
}

void hs_sim_save(hs_sim *s, hs_state *st)
{
    if (sim_usable(s, "hs_sim_save")) return;
    if (!LIVE_STATE(st)) {
        dead("hs_sim_save", "st");
        return;
    }
    struct hs_error err = {0};
    struct sim_call call = {.h = s, .out = &st->s, .err = &err};
    if (guarded(s, call_save, &call)) {
        st->saved = 0;
        keep(&err);
        return;
    }
    st->layout = layout_of(s);
    st->saved = 1;
}

/* The saved state fits the simulation and every number in it is one ODE accepts: the same rigid
 * bodies (a free object or none, of the same size), the same segments and locked DoFs, finite
 * positions and velocities, and unit quaternions (|q| within 1e-6 of 1: what a save writes). */
static int check_state(const hs_sim *s, const hs_state *st)
{
    const struct hs_layout L = layout_of(s), *S = &st->layout;
    if (S->free_object != L.free_object)
        return misuse(HS_EINPUT, "st", "the state was saved %s a free object, the simulation has %s",
                      S->free_object ? "with" : "without", L.free_object ? "one" : "none");
    if (memcmp(S->object_m_kg, L.object_m_kg, sizeof L.object_m_kg) != 0)
        return misuse(HS_EINPUT, "st",
                      "the state's free object (diameter %.4g m, mass %.4g kg) is not the simulation's "
                      "(%.4g m, %.4g kg)",
                      2 * S->object_m_kg[0], S->object_m_kg[2], 2 * L.object_m_kg[0], L.object_m_kg[2]);
    for (int k = 0; k < SEG_COUNT; k++)
        if (memcmp(S->seg_m[k], L.seg_m[k], sizeof L.seg_m[k]) != 0)
            return misuse(HS_EINPUT, "st",
                          "the state was saved from another hand (segment %s: length %.4g m, here %.4g m)",
                          hs_segment_name[k], S->seg_m[k][0], L.seg_m[k][0]);
    for (int d = 0; d < DOF_COUNT; d++)
        if (S->fused[d] != L.fused[d] || S->fused_rad[d] != L.fused_rad[d])
            return misuse(HS_EINPUT, hs_dof_name[d], "the state's DoF layout differs: %s is %s there and %s here",
                          hs_dof_name[d], S->fused[d] ? "fused" : "free", L.fused[d] ? "fused" : "free");
    const int nbodies = SEG_COUNT + (L.free_object ? 1 : 0);
    for (int b = 0; b < nbodies; b++) {
        const double *x = st->s.bodies + 13 * b;
        double n2 = 0;
        for (int i = 0; i < 13; i++)
            if (!isfinite(x[i]))
                return misuse(HS_EINPUT, "st", "body %d of the state holds a value that is not finite", b);
        for (int i = 3; i < 7; i++) n2 += x[i] * x[i];
        if (!(fabs(sqrt(n2) - 1) <= 1e-6))
            return misuse(HS_EINPUT, "st",
                          "body %d of the state has an orientation quaternion of norm %.9g (expected 1)", b, sqrt(n2));
    }
    const struct hand_state *h = &st->s.s;
    for (int d = 0; d < DOF_COUNT; d++)
        if (!isfinite(h->q_rad[d]) || !isfinite(h->qd_rad_s[d]))
            return misuse(HS_EINPUT, hs_dof_name[d], "the state's angle or rate is not finite");
    if (!isfinite(h->t_s)) return misuse(HS_EINPUT, "st", "the state's time is not finite");
    int r = check_fractions(h->act, MUS_COUNT, "the state's activation");
    return r ? r : check_fractions(h->alpha, MUS_COUNT, "the state's excitation");
}

int hs_sim_restore(hs_sim *s, const hs_state *st)
{
    if (!LIVE_SIM(s)) return dead("hs_sim_restore", "s");
    if (!LIVE_STATE(st)) return dead("hs_sim_restore", "st");
    if (s->failed)
        return misuse(HS_EINTERNAL, "s", "hs_sim_restore: the simulation failed inside the rigid-body engine; free it");
    if (!st->saved) return misuse(HS_EINPUT, "st", "hs_sim_restore: the state was never saved (hs_sim_save)");
    int r = check_state(s, st);
    if (r) return r;
    struct hs_error err = {0};
    struct sim_call call = {.h = s, .in = &st->s, .err = &err};
    return guarded(s, call_restore, &call) ? keep(&err) : HS_OK;
}
