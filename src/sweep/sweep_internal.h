/* sweep_internal.h: what the files of the sweep share (sweep.c reads a sweep file, sweep_variant.c
 * writes a variant's folder and scene, sweep_data.c its data tables; sweep.h is the public part). */
#ifndef HANDSIM_SWEEP_INTERNAL_H
#define HANDSIM_SWEEP_INTERNAL_H

#include "error.h"
#include "scene.h"
#include "sweep.h"
#include <stdint.h>

/* A setting's number (int, int64 or float) into *out: 0, or -1 when it is none or not finite. */
int sweep_get_num(const struct scene_node *m, double *out);
/* The number a target writes: value x gain, set over / scaling / added to the base value. */
double sweep_target_number(const struct sweep_target *t, double value, double base);
/* One random draw of parameter p from the generator s (random mode). */
struct stats_rng;
void sweep_draw(const struct sweep_param *p, struct stats_rng *s, struct sweep_value *out);
/* The base scene with variant v's scene targets applied: HS_OK and *cfg (the caller frees it with
 * scene_tree_free), or the error (a target's path that the base scene does not have: its line). */
int sweep_variant_scene(const struct sweep *sw, int v, struct scene_tree **cfg, struct hs_error *err);
/* Dry run of every data target of variant v on the tables of data_dir (nothing written). */
int sweep_check_data(const struct sweep *sw, int v, const char *data_dir, struct hs_error *err);
/* Target t's value v written into the variant's copy (under copy_root) of its table from orig_root. */
int sweep_data_apply(const struct sweep *sw, const char *copy_root, const char *orig_root, const struct sweep_target *t,
                     const struct sweep_value *v, struct hs_error *err);

/* mode = "registry": the registry's rows that apply to the base scene's experiment become the parameters and
 * the design's variants their values (sweep_registry.c). root: the sweep file's tree; dir: its folder. */
int sweep_registry_expand(struct sweep *sw, const struct scene_node *root, const char *dir, const char *data_dir,
                          struct hs_error *err);
/* Registry parameter p's value in variant v as a number: the value, or a choice's index. */
double sweep_registry_x(const struct sweep *sw, int v, int p);
/* A variant's data folder holding only links to the original data (a variant whose data targets are all at
 * their nominal: it runs on the original tables). 0, or -1 with errno. */
int sweep_data_links(const char *copy_root, const char *orig_root);

/* The figures of the ok variants (sweep_collect.c gathers them; sweep_bands.c turns a registry sweep's into
 * bands). */
struct sweep_figure {
    char exp[64], cas[64], qty[64], unit[32];
    int n, cap;
    double *val;
    int *var; /* the variant of each value */
};
struct sweep_figures {
    int n, cap, hint;
    struct sweep_figure *f;
    /* why a variant gave no figure, per variant (nvariants of them; NULL: no reason known): lines
       "CASE\tREASON\n", CASE "*" for every case (a failed run: its error) or a case the run lost
       (lost_line.h: its log.txt), REASON with its numbers as '#' so that like reasons count together */
    int nvariants;
    char **why;
};
/* from_nominal = { case; key; quantities; } and draws_set = { KEY = value; } of a registry sweep into sw
 * (sweep_nominal.c): HS_OK or the line's error. */
int sweep_nominal_read(struct sweep *sw, const struct scene_node *root, struct hs_error *err);
/* sw->nominal_val from the nominal's results.tsv (results_path): its case's figures of those names; inherited = 0 when
 * it reports none of them or has no results (it failed). */
void sweep_nominal_take(struct sweep *sw, const char *results_path);
/* Variant v's scene tree (v > 0 only) given draws_set's settings and, once the nominal is done, the group
 * `key = { Q = value; ... }` of its values (each replacing the base scene's own). HS_OK, or HS_EINTERNAL. */
int sweep_nominal_apply(const struct sweep *sw, int v, struct scene_tree *cfg, struct hs_error *err);
/* A path or name with a control character (sweep_slurm.c): it cannot go into a generated script or scene. */
int sweep_has_control(const char *s);
/* DIR/sweep.sbatch and DIR/collect.sh of sw (sweep_slurm.c): exe and data as the tasks' binary and HANDSIM_DATA,
 * draws and design (0: the file's) passed on to every task. */
int sweep_slurm_write(const struct sweep *sw, const char *dir, const char *exe, const char *data, int draws,
                      enum sweep_design design, const char *sweep_abs, int chunk, struct hs_error *err);
/* The reason case cas of variant v gave no figure (sweep_figures.why), into out: "" when none is known. */
void sweep_why_of(const struct sweep_figures *fs, int v, const char *cas, char *out, size_t n);
/* DIR/bands.tsv and DIR/bands.md of a registry sweep (sweep_bands.c, format there). */
int sweep_bands_write(const struct sweep *sw, const char *dir, const struct sweep_figures *fs, struct hs_error *err);

#endif
