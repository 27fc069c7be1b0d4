/* scene.h: scene files (libconfig) -> a scene: names, file units, and the per-case settings the
 * experiment runners read. Keys carry their units (diameter_cm, time_step_ms); scenes/README.md
 * documents every key with its unit, range and default. Every error names file, line and key:
 * "scenes/x.cfg:12: hand.passive: 'severe' is not one of normal, intermediate, high".
 *
 * Unknown keys are errors (a typo must not silently fall back to a default). Each group's allowed
 * keys are listed where the group is read; the experiment runner lists the keys its cases may
 * hold. Values given in a case override the scene-level ones for that case. */
#ifndef HANDSIM_SCENE_H
#define HANDSIM_SCENE_H

#include "env.h"
#include "error.h"
#include "model.h"
#include <stddef.h>
#include <stdio.h>

#define SCENE_MAX_CASES 128

struct scene {
    char path[4096]; /* the scene file as given */
    char name[64];   /* its base name without .cfg: the default output folder name */
    char experiment[64];
    char title[256];
    struct model_spec hand;    /* scene-level hand */
    double dt_s;               /* time_step_ms, default 1 */
    int second_order;          /* integrator: 0 "backward_euler" (the default), 1 "extrapolated_euler" */
    double duration_s;         /* default: the experiment's */
    struct environment object; /* scene-level object (kind ENV_NONE when absent) */
    /* outputs */
    int want_trajectory, want_frames;
    double traj_rate_hz;   /* trajectory rows per simulated second (default 200) */
    unsigned traj_formats; /* TRAJ_CSV | TRAJ_MOT | TRAJ_STO (output.h; default csv and mot) */
    double fps;            /* frames per simulated second */
    int frame_w, frame_h;
    char view[32];
    double wall_limit_s; /* 0: none */
    int ncases;
    char case_name[SCENE_MAX_CASES][64];
    const void *case_setting[SCENE_MAX_CASES]; /* opaque libconfig settings of each case */
    const void *root;                          /* opaque: the root setting */
    void *cfg;                                 /* opaque: the config_t, owned */
    void *text;                                /* opaque: the expanded text and its line map (scene_include.h), owned */
};

/* Load and validate the scene-level part. data_dir is the repository root for the hand tables.
 * Returns HS_OK, or HS_EINPUT with err naming file:line: key. */
int scene_load(const char *path, const char *data_dir, struct scene *s, struct hs_error *err);
void scene_free(struct scene *s); /* accepts a zeroed or failed scene */

/* The resolved scene (includes expanded) as text, for the run record. Caller frees. */
char *scene_resolved_text(const struct scene *s);

/* ---- reading keys, for the experiment runners ------------------------------------------------ */
/* group: a case setting, a sub-group, or NULL for the root. Missing keys take dflt (required = 0);
 * numbers outside [lo, hi] are errors naming the line. Return HS_OK or HS_EINPUT. */
int scene_num(const struct scene *s, const void *group, const char *key, double dflt, double lo, double hi,
              int required, double *out, struct hs_error *err);
int scene_bool(const struct scene *s, const void *group, const char *key, int dflt, int *out, struct hs_error *err);
/* a string that must be one of allowed[] (NULL-terminated; NULL allowed = any) */
int scene_str(const struct scene *s, const void *group, const char *key, const char *dflt, const char *const *allowed,
              char *out, size_t n, struct hs_error *err);
/* a list (or array) of strings; each must satisfy check (may be NULL) which returns >= 0 if valid */
int scene_str_list(const struct scene *s, const void *group, const char *key, int (*check)(const char *),
                   char out[][32], int max, int *count, struct hs_error *err);
/* a list or array of numbers */
int scene_num_list(const struct scene *s, const void *group, const char *key, double *out, int max, int *count,
                   struct hs_error *err);
/* the i-th element of a list (NULL past its end) */
const void *scene_list_elem(const void *list, int i);
/* a sub-group (NULL when absent) */
const void *scene_group(const struct scene *s, const void *group, const char *key);
/* refuse keys of group not in allowed[] (NULL-terminated) */
int scene_check_keys(const struct scene *s, const void *group, const char *what, const char *const *allowed,
                     struct hs_error *err);
/* refuse the keys of group (a group setting; NULL: nothing to check) that an experiment does not use:
 * "file:line: object.x_cm: WHO does not use this key (WHY); it reads only a, b: remove it". used
 * NULL-terminated (NULL: it reads none). HS_OK or HS_EINPUT. */
int scene_refuse_unused(const struct scene *s, const void *group, const char *const *used, const char *who,
                        const char *why, struct hs_error *err);
/* where a setting is, for messages */
int scene_line(const void *setting);
/* A case's hand: the scene's hand with the case's overrides (passive, strength, surgeries ...).
 * Every case may carry the keys of scene_case_hand_keys. */
extern const char *const scene_case_hand_keys[];
int scene_case_hand(const struct scene *s, int c, struct model_spec *out, struct hs_error *err);
/* A case's object: the scene's object with the case's "object" group merged over it. */
int scene_case_object(const struct scene *s, int c, struct environment *out, struct hs_error *err);

/* scene_load of text[0..len) (NUL-terminated at len) in place of a file: name stands for the file
 * in messages and gives the scene's name; @include is looked up in include_dir. For callers that
 * hold a scene in memory (the fuzz harnesses: no file per input). */
int scene_load_text(const char *text, size_t len, const char *name, const char *include_dir, const char *data_dir,
                    struct scene *s, struct hs_error *err);

/* A surgery's error from the model (which knows the stops and which muscles are geometric, but not
 * the scene file) placed where surgery k of case c (-1: the scene's hand) is written: err's file,
 * line and key become the scene's, e.g. "scene.cfg:7: surgeries[0].angle_deg". */
void scene_locate_surgery(const struct scene *s, int c, int k, struct hs_error *err);

/* An error about where the object of case c (-1: the scene-level object) starts, placed at the key
 * that sets it: err's file, line and key become those of `key` (x_cm, y_cm or z_cm) in the case's
 * object group, else in the scene's object group, else of the object group itself (the key is then
 * at its default), e.g. "scenes/x.cfg:19: object.y_cm". */
void scene_locate_object(const struct scene *s, int c, const char *key, struct hs_error *err);

/* Every @include of the libconfig file path (and of the files it includes, recursively) names a
 * readable regular file, looked up as libconfig does: relative to include_dir. libconfig 1.5 exits
 * the process from its scanner on a folder and reports a missing file without its name, so this
 * runs before it reads: "file:line: @include: cannot open 'x.cfg' (looked for DIR/x.cfg: ...)". */
int scene_check_includes(const char *path, const char *include_dir, struct hs_error *err);
/* The same for text held in memory (name stands for the file in messages). */
int scene_check_includes_text(const char *text, size_t len, const char *name, const char *include_dir,
                              struct hs_error *err);

/* ---- settings as a tree: for the files that read, edit and write libconfig text -----------------
 * The sweep code reads sweep files, and writes each variant's scene (the base scene edited); handsim
 * plan writes its generated scenes and sweeps from the settings of its profile and plan. They reach
 * libconfig only through these, so that the scene reader (scene.c, scene_keys.c, scene_hand.c,
 * scene_node.c) stays its one user (Makefile, OWN_libconfig). A node is a setting of a tree or of a
 * loaded scene (the const void * settings above are nodes too). The functions mirror libconfig's: same
 * values, same lines, same text written. */
enum scene_type {
    SCENE_NONE,
    SCENE_GROUP,
    SCENE_INT,
    SCENE_INT64,
    SCENE_FLOAT,
    SCENE_STRING,
    SCENE_BOOL,
    SCENE_ARRAY,
    SCENE_LIST
};
struct scene_node;                                                     /* opaque: a libconfig setting */
enum scene_type scene_node_type(const struct scene_node *n);           /* SCENE_NONE for NULL */
int scene_node_length(const struct scene_node *n);                     /* members or elements; 0 for a value */
struct scene_node *scene_node_elem(const struct scene_node *n, int i); /* NULL past the end */
struct scene_node *scene_node_member(const struct scene_node *n, const char *name); /* NULL: absent */
struct scene_node *scene_node_parent(const struct scene_node *n);
int scene_node_index(const struct scene_node *n);        /* its place in its parent */
const char *scene_node_name(const struct scene_node *n); /* NULL for list elements and the root */
const char *scene_node_file(const struct scene_node *n); /* NULL when not known */
int scene_node_line(const struct scene_node *n);         /* 0 for NULL */
int scene_node_int(const struct scene_node *n);
long long scene_node_int64(const struct scene_node *n);
double scene_node_float(const struct scene_node *n);
int scene_node_bool(const struct scene_node *n);
const char *scene_node_string(const struct scene_node *n);
/* Setters: 0, or -1 when the node's type does not take the value. */
int scene_node_set_int(struct scene_node *n, int v);
int scene_node_set_float(struct scene_node *n, double v);
int scene_node_set_bool(struct scene_node *n, int v);
int scene_node_set_string(struct scene_node *n, const char *v);
/* A new member of group g of the type (NULL when it cannot be added); removing one: 0 or -1. */
struct scene_node *scene_node_add(struct scene_node *g, const char *name, enum scene_type type);
int scene_node_remove(struct scene_node *g, const char *name);

/* A tree read from a file or from text. style: how it is read and written back; SCENE_TREE_SWEEP, a
 * sweep file (read only); SCENE_TREE_SCENE, a scene (written as the run record's scene.cfg is: groups
 * "name :", braces on their own lines). include_dir: where libconfig resolves @include (NULL: none). */
enum scene_tree_style { SCENE_TREE_SWEEP, SCENE_TREE_SCENE };
struct scene_tree;
struct scene_tree *scene_tree_new(enum scene_tree_style style, const char *include_dir); /* NULL: no memory */
/* Read text (NUL-terminated) or, when text is NULL, the file path: 0, or -1 with the error below. */
int scene_tree_read(struct scene_tree *t, const char *path, const char *text);
const char *scene_tree_error_text(const struct scene_tree *t);
const char *scene_tree_error_file(const struct scene_tree *t); /* NULL: the file read */
int scene_tree_error_line(const struct scene_tree *t);
int scene_tree_error_is_io(const struct scene_tree *t); /* 1: the file could not be read */
struct scene_node *scene_tree_root(const struct scene_tree *t);
void scene_tree_write(const struct scene_tree *t, FILE *f);
void scene_tree_free(struct scene_tree *t); /* accepts NULL */

#endif
