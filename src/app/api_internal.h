/* api_internal.h: what the two halves of the public interface share: api.c (errors, scenes,
 * models, statics, runs, cancel tokens) and api_sim.c (simulations and their saved states). The
 * handle structs behind include/handsim.h's opaque names, and the checks every entry point makes. */
#ifndef HANDSIM_API_INTERNAL_H
#define HANDSIM_API_INTERNAL_H

#include "handsim.h"
#include "env.h"
#include "error.h"
#include "handles.h"
#include "model.h"
#include "scene.h"
#include "sim.h"

struct hs_scene {
    struct scene sc;
};
struct hs_model {
    struct hand_model m;
};
struct hs_sim {
    struct hand_model m; /* the simulation's own copy: sim.m points here */
    struct sim sim;
    int failed; /* 1: ODE stopped on a check of its own; only hs_sim_free is left */
};
/* What a state must match in the simulation it is restored into: its rigid bodies (the free object
 * or none, its size and mass), the segments' sizes and the locked (fused) DoFs. */
struct hs_layout {
    int free_object;
    double object_m_kg[3];      /* radius (m), length (m), mass (kg) */
    double seg_m[SEG_COUNT][2]; /* length, radius (m) */
    int fused[DOF_COUNT];
    double fused_rad[DOF_COUNT];
};
struct hs_state {
    int saved;
    struct hs_layout layout;
    struct sim_saved s;
};
/* A cancel token's memory is never given back to malloc (hs_cancel_free returns it to a free list):
 * hs_cancel_request, which a signal handler may call, then never touches freed memory and needs no
 * lock; it reads the token's state instead of the registry. */

#define LIVE_SCENE(h) handle_live((h), HANDLE_SCENE)
#define LIVE_MODEL(h) handle_live((h), HANDLE_MODEL)
#define LIVE_SIM(h) handle_live((h), HANDLE_SIM)
#define LIVE_STATE(h) handle_live((h), HANDLE_STATE)
#define LIVE_RESULTS(h) handle_live((h), HANDLE_RESULTS)

/* Keep err as the calling thread's record; returns its status. */
int keep(const struct hs_error *err);
/* A failure of the call itself (a bad argument): key names the function's argument. */
int misuse(enum hs_status st, const char *key, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* A handle argument that is not a live handle of its kind: HS_EINTERNAL naming fn and arg. */
int dead(const char *fn, const char *arg);
/* h registered as a live handle of kind, or freed with free_fn and NULL when the registry is out of memory. */
void *registered(void *h, enum handle_kind kind, void (*free_fn)(void *));
/* n fractions in [0, 1], or NULL; the message names the muscle, what names the argument. */
int check_fractions(const double *v, int n, const char *what);
/* A starting posture: finite and within every joint's hard stops (NULL: straight). */
int check_start(const struct hand_model *m, const double *q);
/* The object of scene sc's case c (-1: the scene's own), or none without a scene. */
int case_object(const hs_scene *sc, int c, struct environment *env, struct hs_error *err);

#endif
