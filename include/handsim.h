/* handsim.h: the public C interface of libhandsim, the simulator of the human thumb and index
 * finger. Everything a program needs to load a hand and a scene, drive a simulation step by step,
 * read and write its state, and run a scene's experiment to its reported figures; nothing of the
 * internal structures (every handle is opaque).
 *
 * Units: SI throughout (m, kg, s, N, N m, rad), and every name that carries a quantity says its
 * unit (angles_rad, forces_N, dt_s). Activations and excitations are fractions 0..1.
 *
 * Indices: degrees of freedom, muscles and pads are addressed by the enums below (their order is
 * that of the data tables and part of this interface); hs_name_of / hs_index_of convert to and
 * from the names the scene files and results use ("MCP_flex", "FDS", "IDP").
 *
 * Errors: a function that can fail returns a status (HS_STATUS_OK = 0, else the exit status the
 * command line would give: 2 bad input, 3 numerical failure, 4 internal) or NULL, and leaves the
 * reason in the calling thread's error record: hs_error_message() is the line the command line
 * prints after "handsim: ", "file:line: key: what is wrong" (line and key omitted where they do not
 * apply), and hs_error_file/line/key give its parts.
 *
 * Handles: every handle is checked against the library's registry of live handles before it is
 * read: a call with NULL, a freed handle or a handle of another kind returns HS_STATUS_INTERNAL (NULL,
 * 0 or NaN for a getter, NaN in every value of an output array) with the reason in the error record,
 * and a second free does nothing. The library never ends its host: it installs no signal handler,
 * checks every state and argument before the rigid-body engine (ODE) sees it, and turns a check of
 * ODE's own into an error return (HS_STATUS_INTERNAL, key "ODE"; the simulation must then be freed).
 *
 * Threads: handles are not locked. One hs_sim (or hs_state) must be used by one thread at a time;
 * two simulations in two threads share no mutable state and give bit for bit what they give one
 * after the other. hs_model and hs_scene are read-only once loaded (except hs_model_set_*, which
 * must not run while another thread uses that model) and may be shared by simulations in several
 * threads. Loading and checking (hs_model_load, hs_model_from_scene, hs_scene_load, hs_scene_check),
 * hs_static_posture and hs_run keep their state in the call: they are safe from any thread and run in
 * parallel, each giving what it gives alone (docs/api.md, "What is global").
 *
 * Ownership: every hs_X_create/load returns a handle the caller frees with the matching hs_X_free
 * (which accepts NULL). A simulation keeps its own copy of the model it was made from, so the model
 * may be freed or changed afterwards. Strings returned as const char * belong to the handle (or to
 * the thread's error record) and live until it is freed (or the thread's next failing call). */
#ifndef HANDSIM_PUBLIC_H
#define HANDSIM_PUBLIC_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The only symbols libhandsim.so exports are the ones marked so. */
#if defined(__GNUC__)
#define HS_API __attribute__((visibility("default")))
#else
#define HS_API
#endif

/* The version of this header; hs_version() gives the library's (the same string when the program
 * runs with the library it was built against). The shared library's soname carries the major
 * version: libhandsim.so.HS_VERSION_MAJOR. Within one major version functions are only added. */
#define HS_VERSION_MAJOR 0
#define HS_VERSION_MINOR 1
#define HS_VERSION_PATCH 0
#define HS_VERSION_STRING "0.1.0"
HS_API const char *hs_version(void);

/* ---- statuses and the error record -------------------------------------------------------------- */
enum {
    HS_STATUS_OK = 0,
    HS_STATUS_INPUT = 2,    /* bad input: a file, a key, an argument */
    HS_STATUS_NUMERIC = 3,  /* a run failed numerically (non-finite state, a solve that did not converge) */
    HS_STATUS_INTERNAL = 4, /* out of memory, a file that cannot be written, misuse of a handle */
    HS_STATUS_CANCELLED = 5 /* the run was cancelled through its hs_cancel token */
};
/* The calling thread's last error (status HS_STATUS_OK and "" when nothing failed yet). */
HS_API int hs_error_status(void);
HS_API const char *hs_error_message(void); /* "file:line: key: message" */
HS_API const char *hs_error_file(void);    /* "" when no file is concerned */
HS_API int hs_error_line(void);            /* 1-based; 0 when not applicable */
HS_API const char *hs_error_key(void);     /* "" when not applicable */

/* ---- names and indices --------------------------------------------------------------------------- */
enum hs_dof_index {
    HS_DOF_CMC_FLEX,
    HS_DOF_CMC_ADD,
    HS_DOF_MP_FLEX,
    HS_DOF_IP_FLEX, /* thumb */
    HS_DOF_MCP_FLEX,
    HS_DOF_MCP_ADD,
    HS_DOF_PIP_FLEX,
    HS_DOF_DIP_FLEX, /* index */
    HS_DOF_COUNT
};
enum hs_muscle_index {
    HS_MUSCLE_FDP,
    HS_MUSCLE_FDS,
    HS_MUSCLE_EI,
    HS_MUSCLE_EDC,
    HS_MUSCLE_PI1,
    HS_MUSCLE_DI1P,
    HS_MUSCLE_FPL,
    HS_MUSCLE_FPB,
    HS_MUSCLE_EPL,
    HS_MUSCLE_EPB,
    HS_MUSCLE_APL,
    HS_MUSCLE_APB,
    HS_MUSCLE_ADPO,
    HS_MUSCLE_ADPT,
    HS_MUSCLE_DI1T,
    HS_MUSCLE_COUNT
};
/* web space, thumb proximal and distal, index proximal, middle and distal phalanx pads */
enum hs_pad_index { HS_PAD_WEB, HS_PAD_TPP, HS_PAD_TDP, HS_PAD_IPP, HS_PAD_IMP, HS_PAD_IDP, HS_PAD_COUNT };
enum hs_kind { HS_KIND_DOF, HS_KIND_MUSCLE, HS_KIND_PAD };
/* The name of index i of a kind ("MCP_flex", "FDS", "IDP"), NULL when out of range; static storage. */
HS_API const char *hs_name_of(int kind, int i);
/* The index of a name, or -1 (no error record: a lookup, not a failure). */
HS_API int hs_index_of(int kind, const char *name);

/* ---- scenes --------------------------------------------------------------------------------------- */
typedef struct hs_scene hs_scene;
/* Load a scene file (libconfig, scenes/README.md) and check its scene-level keys; its @include and the hand tables are
 * found in the data folder: $HANDSIM_DATA, else the folder the library was installed for
 * (PREFIX/share/handsim next to PREFIX/lib, or the source tree holding build/libhandsim.so), else
 * the current folder. NULL on error (status 2, "scene.cfg:12: hand.passive: ..."). */
HS_API hs_scene *hs_scene_load(const char *path);
/* The rest of what `handsim check` checks: every case's hand and object and the experiment's own
 * keys (hs_scene_load reads the scene-level part only; hs_run reads the same before it computes).
 * HS_STATUS_OK, or the status and message `handsim check` would give. */
HS_API int hs_scene_check(const hs_scene *sc);
HS_API void hs_scene_free(hs_scene *sc);
HS_API const char *hs_scene_experiment(const hs_scene *sc); /* e.g. "palmar_dynamic" */
HS_API int hs_scene_case_count(const hs_scene *sc);
HS_API const char *hs_scene_case_name(const hs_scene *sc, int case_index); /* NULL when out of range */
HS_API int hs_scene_case_index(const hs_scene *sc, const char *case_name); /* -1 when absent */
/* The scene's time step (time_step_ms, default 1 ms) and duration (duration_s; 0 when the scene
 * leaves it to its experiment), in s. */
HS_API double hs_scene_time_step_s(const hs_scene *sc);
HS_API double hs_scene_duration_s(const hs_scene *sc);
/* The data folder the library reads (see hs_scene_load); static storage. */
HS_API const char *hs_data_folder(void);

/* ---- models ----------------------------------------------------------------------------------------- */
typedef struct hs_model hs_model;
/* The default hand (19 x 9 cm, normal passive moments) from the data folder data_dir (NULL: the
 * library's, see hs_scene_load). NULL on error. */
HS_API hs_model *hs_model_load(const char *data_dir);
/* The hand of a scene's case: the scene's hand with the case's overrides (passive level, strength,
 * activation caps, surgeries); case_index -1: the scene-level hand. NULL on error. */
HS_API hs_model *hs_model_from_scene(const hs_scene *sc, int case_index);
HS_API void hs_model_free(hs_model *m);
/* The activation muscle u can reach (a weak or denervated muscle: 0 denervated, 1 none): a higher
 * command acts as this value in the statics and the time step. Applies to simulations created
 * afterwards. HS_STATUS_INPUT for a bad index or a value outside [0, 1]. */
HS_API int hs_model_set_activation_max(hs_model *m, int muscle, double activation_max);

/* The static equilibrium posture under constant activations act[HS_MUSCLE_COUNT] (muscles, passive
 * moments, gravity and the pads against the case's object held fixed; sc NULL or case_index -1 with
 * no scene-level object: no object), from the guess q_guess_rad (NULL: the straight posture) into
 * q_out_rad[HS_DOF_COUNT]. HS_STATUS_NUMERIC when the solve does not balance (q_out_rad then holds
 * the posture closest to balance found). */
HS_API int hs_static_posture(const hs_model *m, const hs_scene *sc, int case_index, const double *act,
                             const double *q_guess_rad, double *q_out_rad);

/* ---- simulations ------------------------------------------------------------------------------------- */
typedef struct hs_sim hs_sim;
/* A dynamic run of model m (copied) against the object of scene sc's case case_index (sc NULL: no
 * object; case_index -1: the scene-level object), starting at rest at posture q0_rad[HS_DOF_COUNT]
 * (NULL: straight; within every joint's hard stops) with activations act0[HS_MUSCLE_COUNT] (NULL: 0)
 * in steady state; the excitations start equal to act0. The time step is the caller's (hs_sim_step).
 * NULL on error. */
HS_API hs_sim *hs_sim_create(const hs_model *m, const hs_scene *sc, int case_index, const double *q0_rad,
                             const double *act0);
HS_API void hs_sim_free(hs_sim *s);
/* Back to time 0 at rest at q0_rad with act0 (NULL: as above), the same model and object. */
HS_API int hs_sim_reset(hs_sim *s, const double *q0_rad, const double *act0);
/* The neural excitations (0..1) that drive the activations from the next step on: one muscle, or
 * all HS_MUSCLE_COUNT. HS_STATUS_INPUT for a bad index or a value outside [0, 1]. */
HS_API int hs_sim_set_excitation(hs_sim *s, int muscle, double excitation);
HS_API int hs_sim_set_excitations(hs_sim *s, const double *excitations);
/* nsteps steps of dt_s (1e-6 to 0.1 s; the scenes use 1e-3). HS_STATUS_NUMERIC with time, body
 * and quantity when the state turns non-finite or runs away; the state is then the failed step's. */
HS_API int hs_sim_step(hs_sim *s, double dt_s, int nsteps);

/* The state after the last step (or at the start). Each writes its count of values into out. */
HS_API double hs_sim_time_s(const hs_sim *s);
HS_API void hs_sim_angles_rad(const hs_sim *s, double *out);            /* HS_DOF_COUNT */
HS_API void hs_sim_rates_rad_s(const hs_sim *s, double *out);           /* HS_DOF_COUNT */
HS_API void hs_sim_excitations(const hs_sim *s, double *out);           /* HS_MUSCLE_COUNT */
HS_API void hs_sim_activations(const hs_sim *s, double *out);           /* HS_MUSCLE_COUNT */
HS_API void hs_sim_muscle_forces_N(const hs_sim *s, double *out);       /* HS_MUSCLE_COUNT, last step */
HS_API void hs_sim_pad_normal_forces_N(const hs_sim *s, double *out);   /* HS_PAD_COUNT, last step */
HS_API void hs_sim_pad_friction_forces_N(const hs_sim *s, double *out); /* HS_PAD_COUNT, last step */
HS_API void hs_sim_object_centre_m(const hs_sim *s, double *out);       /* 3, palm frame; a fixed object's centre */
/* The grip: the index finger pads' total normal force on the object (N), last step. */
HS_API double hs_sim_grip_N(const hs_sim *s);

/* A simulation's complete state as a value (the hand's and the rigid bodies'): restored into the
 * same simulation or one created from the same model, object and scene, the steps that follow are
 * those the saved one took after the save, bit for bit. */
typedef struct hs_state hs_state;
HS_API hs_state *hs_state_create(void);
HS_API void hs_state_free(hs_state *st);
HS_API void hs_sim_save(hs_sim *s, hs_state *st); /* not const: the save renormalises the bodies' orientations */
/* HS_STATUS_INPUT, before ODE sees anything, for a state never saved or one that does not fit s: saved with
 * a free object into a simulation without one or the other way round, from a hand of other segments or
 * other fused DoFs, or holding a non-finite value or an orientation quaternion whose norm is not 1. */
HS_API int hs_sim_restore(hs_sim *s, const hs_state *st);

/* ---- experiments --------------------------------------------------------------------------------------- */
typedef struct hs_results hs_results;
/* Run the scene's experiment (every case, or only case_name) as `handsim run` does, quietly. out_dir
 * NULL: only the figures are kept (no trajectories, nothing left on disk: the run writes into a
 * temporary folder under $TMPDIR, removed before returning); else the run publishes out_dir exactly as
 * `handsim run -o out_dir` (results.tsv, table.md, run.cfg, trajectories). NULL on error. The library
 * installs no signal handler: a signal's default action (SIGINT, SIGTERM end the process) stays the
 * host's. To stop a run cleanly, use hs_run_cancellable. */
HS_API hs_results *hs_run(const hs_scene *sc, const char *case_name, const char *out_dir);

/* A cancel token: hs_run_cancellable polls it (between steps of the dynamic runs and evaluations of the
 * optimizations) and, once it is requested, stops the run, removes its staging and temporary folders
 * (out_dir is left as it was) and returns NULL with HS_STATUS_CANCELLED. */
typedef struct hs_cancel hs_cancel;
HS_API hs_cancel *hs_cancel_create(void);
HS_API void hs_cancel_free(hs_cancel *c);
/* Ask the run that holds c to stop. Safe from any thread and from a signal handler (one atomic store,
 * no lock, no allocation): a program maps SIGINT or SIGTERM to it. HS_STATUS_INTERNAL for a token that
 * is not live (it is freed, or NULL). */
HS_API int hs_cancel_request(hs_cancel *c);
HS_API int hs_cancel_requested(const hs_cancel *c); /* 1 once requested, until hs_cancel_reset */
HS_API int hs_cancel_reset(hs_cancel *c);
/* hs_run, stopped when cancel (NULL: never) is requested. A token already requested stops the run at
 * its first poll. */
HS_API hs_results *hs_run_cancellable(const hs_scene *sc, const char *case_name, const char *out_dir,
                                      hs_cancel *cancel);
HS_API void hs_results_free(hs_results *r);
HS_API int hs_results_count(const hs_results *r);
/* Row i in the order reported: case, quantity ("grip"), value, unit ("N"); any output may be NULL.
 * HS_STATUS_INPUT when i is out of range. */
HS_API int hs_results_get(const hs_results *r, int i, const char **case_name, const char **quantity, double *value,
                          const char **unit);
/* The value of (case, quantity) into *value; HS_STATUS_INPUT when there is no such row. */
HS_API int hs_results_find(const hs_results *r, const char *case_name, const char *quantity, double *value);

#ifdef __cplusplus
}
#endif

#endif
