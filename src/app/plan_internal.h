/* plan_internal.h: what the files of `handsim plan` share (cmd_plan.c, plan_read.c, plan_text.c,
 * plan_units.c, plan_report.c; plan.h is the command's public part). The plan as read from the
 * profile and plan files, the growing text the generated scenes, sweeps and PLAN.md are written
 * into, and one unit's figures (an intervention x task sweep) as read back from its sweep.tsv. */
#ifndef HANDSIM_PLAN_INTERNAL_H
#define HANDSIM_PLAN_INTERNAL_H

#include "error.h"
#include "hand.h"
#include "output.h"
#include "plan.h"
#include "scene.h"
#include "sweep.h"
#include <limits.h>
#include <stddef.h>

#define PLAN_MAX_INTERVENTIONS 16
#define PLAN_MAX_TASKS 8
#define PLAN_MAX_OBJECTS 16
#define PLAN_MAX_DRAWS 1000
/* 64 paired draws by default: a comparison is then decisive (its 95% Wilson interval excludes 1/2)
 * once one intervention wins 40 of them (62.5%), and the 5% and 95% quantiles lie between the
 * fourth and fifth most extreme draws rather than on the first (docs/plan.md) */
#define PLAN_DEFAULT_DRAWS 64
#define PLAN_NPROTOCOLS 5

/* ---- growing text (plan_text.c) ------------------------------------------------------------ */

struct sbuf {
    char *p;
    size_t n, cap;
    int line; /* the line being written, 1-based */
    int oom;
};

/* printf into b (b->oom set, and nothing more written, when memory runs out) */
void plan_sb_add(struct sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* newlines until b's next character is on line (1-based); none when it is there or past it */
void plan_sb_goto_line(struct sbuf *b, int line);
/* a string as a libconfig string, quoted and escaped */
void plan_emit_string(struct sbuf *b, const char *v);
/* a number as a libconfig float ("%.17g", ".0" appended to an integer so that it stays a float) */
void plan_emit_number(struct sbuf *b, double v);
/* A setting's value written back as libconfig text; keep_lines: every member starts on the line it
 * had in its file (where the text so far allows), so that messages about the written text name the
 * lines the user wrote. */
void plan_emit_value(struct sbuf *b, const struct scene_node *s, int keep_lines);

/* ---- the plan (plan_read.c) ---------------------------------------------------------------- */

/* KIND_TIP_PINCH is the finger's tip-pinch posture (no force); KIND_KEY_METER and KIND_TIP_METER are key and tip
 * pinch on the pinch meter between the thumb and the index (the key_pinch and tip_pinch experiments), read as a
 * clinic reads them: the meter's force with the index stable */
enum plan_kind { KIND_TIP_PINCH, KIND_RECIPROCAL, KIND_LATERAL, KIND_GRASP, KIND_KEY_METER, KIND_TIP_METER };
#define PLAN_NKINDS 6
/* the kinds whose figure depends on the intervention's thumb pattern (lateral_pattern): a named case of the
 * experiment (plan_lateral_case) */
int plan_kind_has_pattern(enum plan_kind kind);
int plan_kind_is_meter(enum plan_kind kind);
/* the kinds' names in a plan file (NULL-terminated); what each task's figure is, its unit, and
 * which way is better */
extern const char *const plan_kind_names[];
extern const char *const plan_kind_figure[];
extern const char *const plan_kind_unit[];
extern const int plan_kind_higher_better[];

struct intervention {
    char name[48];
    int line;
    struct sbuf surgeries; /* its surgery groups as libconfig text, comma separated */
    int ip_fused;
    double ip_angle_deg;
    char pattern[16]; /* lateral pinch: AdP, FPL (both need an IP fusion), alternative, optimized */
    int nmuscles;     /* finger tasks: the stimulated muscles (0: the task's) */
    char muscles[MUS_COUNT][32];
};

struct grasp_object {
    double diameter_cm, mass_kg, x_cm, y_cm, ei_act;
};

struct task {
    char name[48];
    enum plan_kind kind;
    double target_deg[4]; /* MCP PIP DIP MCP_add; NaN: not a target */
    int nmuscles;
    char muscles[MUS_COUNT][32];
    double act_max, starts;
    double draws; /* the task's draws (key draws; default the plan's): every unit of the task has as
                                    many, so its draws stay paired; tasks may differ */
    int ndraws;   /* the draws each of its units holds: draws, or draws + 1 with the registry */
    int nobj;
    struct grasp_object obj[PLAN_MAX_OBJECTS];
    int no_search; /* a meter task's optimize = false (1; default 0): the alternative pattern where an intervention's
                      pattern is the optimized one (plan_task_pattern) */
    int effort_search; /* a meter task's effort = "strongest_held" (1; default "full", 0): each named pattern read at
                          its strongest held command (the experiment's effort key; docs/plan.md) */
};

struct plan {
    double draws, seed;
    int ndraws;   /* the plan's draws as each unit holds them: draws, or draws + 1 with the registry
                                    (its variant 0 is the hand with every estimate at its nominal value); a task
                                    with its own draws has its own count (task.ndraws) */
    int registry; /* 1: the plan names no parameters, its units draw the registry of estimates */
    int nfix;     /* the registry's rows the profile fixes (it states their keys), not drawn */
    char fix[64][64];
    int nfix_place; /* the registry's rows that place the index for the meter (meter.index_start, the index's angles
                       of meter.posture_deg): not drawn in a meter task with effort = "strongest_held", which places
                       the meter where the index stands under the pattern's own hold */
    char fix_place[16][64];
    int nint, ntask;
    struct intervention iv[PLAN_MAX_INTERVENTIONS];
    struct task task[PLAN_MAX_TASKS];
    struct sbuf params;                    /* "parameters = ( ... );" on the plan's own lines */
    struct sbuf hand;                      /* the profile's hand members, less surgeries */
    struct sbuf hand_surgeries;            /* the profile's own surgeries (kept before the intervention's) */
    struct sbuf protocol[PLAN_NPROTOCOLS]; /* finger.cfg, lateral_pinch.cfg, palmar_dynamic.cfg, key_pinch.cfg,
                                    tip_pinch.cfg as shipped, less the settings a unit's scene writes itself
                                    (plan_read_protocols) */
    char title[256];
    int viewer; /* --viewer: DIR/view.html, each unit's median draw in 3D (view_plan.c) */
};

/* The profile (one hand group, kept as text for the generated scenes) and the plan into p: HS_OK, or
 * HS_EINPUT with err at file:line: key. */
int plan_read_profile(const char *path, const char *data_dir, struct plan *p, struct hs_error *err);
int plan_read_plan(const char *path, const char *data_dir, struct plan *p, struct hs_error *err);
/* The shipped scenes each kind of task runs (data_dir/scenes/: finger.cfg for tip pinch and the
 * reciprocal posture, lateral_pinch.cfg, palmar_dynamic.cfg) into p->protocol, as libconfig text without
 * the settings a unit writes (title, hand, outputs, cases, starts, seed, fusion_angles_deg): a unit runs
 * the protocol `handsim run` runs, never a copy of it. HS_OK, or HS_EINPUT naming the scene. */
int plan_read_protocols(const char *data_dir, struct plan *p, struct hs_error *err);
/* With the registry (p->registry): the rows the profile fixes into p->fix, those whose keys include a hand
 * key the profile sets (hand_size when it states hand_length_cm), and p->ndraws. HS_OK, or the
 * registry's error at its file:line. */
int plan_registry_fix(const char *data_dir, struct plan *p, struct hs_error *err);
/* the experiment a kind of task runs (finger, lateral_pinch, palmar_dynamic, key_pinch, tip_pinch) */
const char *plan_kind_experiment(enum plan_kind kind);
/* the index into p->protocol of a kind of task, and the shipped scene of each index */
int plan_protocol_of(enum plan_kind kind);
extern const char *const plan_protocol_scene[PLAN_NPROTOCOLS];
void plan_free(struct plan *p);
/* The plan checked whole before anything runs or any folder is made (plan_check.c): every
 * intervention on every task, every parameter at the ends of what it draws. HS_OK, or the error at the
 * plan file's line (planfile: its name in messages). */
int plan_validate(const struct plan *p, const char *planfile, const char *data_dir, struct hs_error *err);

/* ---- generated scenes and sweeps (plan_text.c) --------------------------------------------- */

/* The scene of task t for intervention iv (object k alone for a grasp), and the unit's sweep file. */
void plan_scene_text(const struct plan *p, const struct task *t, const struct intervention *iv, int k, struct sbuf *b);
void plan_sweep_text(const struct plan *p, const struct task *t, const struct intervention *iv, struct sbuf *b);
/* the lateral pinch (or meter pinch) case that is the intervention's pinch: fused_AdP_<deg>, fused_FPL_<deg>,
 * alternative, optimized */
void plan_lateral_case(const struct task *t, const struct intervention *iv, char *out, size_t n);
/* The key-pinch pattern intervention iv runs in task t: its own, or the alternative in a meter task with optimize =
 * false where its own is the optimized one. */
const char *plan_task_pattern(const struct task *t, const struct intervention *iv);

/* ---- the units: their sweep.tsv, their figures, the processes (plan_units.c) ---------------- */

/* exe run with args (NULL-terminated, without the program) in its own process, stdout discarded, stderr into
 * log, HANDSIM_DATA set to data_dir unless NULL: the exit status, or -1 when it did not exit normally. */
int plan_run_child(const char *exe, const char *const *cargs, const char *log, const char *data_dir);

/* A unit's lost draws by why: the reason a run stopped numerically, its numbers written # so that like reasons count
 * together (the first PLAN_MAX_WHY reasons; the rest are counted in nlost_other). */
#define PLAN_MAX_WHY 4
struct plan_lost {
    int n;
    char why[320];
};

struct unit {
    double *fig;             /* [draws] the figure per draw (NaN: the draw failed) */
    double *raw;             /* [draws * 2 * PLAN_MAX_OBJECTS] force and ip_stable; or success per object; or the
                                    meter's pinch_force, index_stable, meter_held, feasible (PLAN_RAW_*) */
    int nruns, nruns_failed; /* the runs behind the figures (a grasp: draws x objects), and those that failed */
    int nruns_unreachable;   /* a grasp's runs whose object started where the drawn hand could not make room
                                  * for it ("the object cannot be reached"): counted as not held, not as failed */
    double *par;             /* [draws * npar] */
    int npar;
    char parname[SWEEP_MAX_PARAMS][128];
    int nfailed;
    /* a meter task's draws that score 0 N, by why (plan_finish_unit; docs/plan.md, "Pinch on the meter"): the
     * meter held but an index joint outside its range, the meter not held (squeezed out, or the faces unequal or
     * moving), no pattern the optimizer tried held it; and the meter held but pressed by another part of the digits
     * than the thumb's distal pad and the task's index pad (on_pads = 0: not the pinch asked for) */
    int n_unstable, n_not_held, n_no_pattern, n_off_pads;
    /* runs lost to a numerical stop (the run exited 3: a pad beyond its data, a state that ran away, a static solve
     * that did not converge), or whose one case was lost so (its "case NAME lost" line): that draw of the unit has
     * no figure and is left out of the comparisons it would enter (docs/plan.md, "Runs that fail") */
    int nruns_lost, nlost_other, nlost_why;
    struct plan_lost lost[PLAN_MAX_WHY];
    int copy_of; /* 1 + the intervention whose unit of this task has the same generated scene and sweep (the same
                    hand, case and draws: interventions that differ only where the task does not look), whose runs
                    are read; 0: this unit's own runs (plan_unit_copy_of) */
};

/* ---- the units' sweeps side by side (plan_pool.c) ------------------------------------------- */

/* One unit's sweep to run: its sweep file, its folder, its name in the progress lines, its draws. */
struct plan_job {
    char sweep_cfg[PATH_MAX + 460], sweep_dir[PATH_MAX + 420], rel[256];
    int draws;
};
/* The jobs' sweeps, procs at a time, each on procs processes (as handsim sweep --jobs): HS_OK when every sweep
 * ended 0 or 1 (a run failed: the unit's table tells an outcome from a failure); else the status that stopped them
 * into *stopped (a sweep's own error status, said already, or 128 + a stopping signal passed on to them all). */
int plan_pool_run(const struct plan_job *job, int njob, int procs, int quiet, int *stopped);

/* The first intervention before iv_i whose unit of task t (object k) would be generated the same as iv_i's, less the
 * names: its index, or i itself. The runs of such a unit are not repeated. */
int plan_unit_copy_of(const struct plan *p, const struct task *t, int i, int k);
/* The intervention whose runs unit u of intervention i reads (i, or the one it repeats). */
int plan_unit_runs_of(const struct unit *u, int i);

/* The unit's median draw among its draws (the task's own count): the draw nearest the median with a figure,
 * the lowest on a tie; -1 when no draw ran. */
int plan_median_draw(const struct unit *u, int draws, double med);
/* The folder of unit (task t, intervention i, object k) below the units' root: TASK/INTERVENTION, and
 * /objectK+1 for a grasp of two objects or more (cmd_plan.c makes them so). */
void plan_unit_rel(const struct plan *p, int t, int i, int k, char *rel, size_t n);
/* a meter unit's raw figures per draw */
enum { PLAN_RAW_FORCE, PLAN_RAW_STABLE, PLAN_RAW_HELD, PLAN_RAW_FEASIBLE, PLAN_RAW_ON_PADS };

/* One sweep's table tsv into u: the draws' parameter values and raw figures (object k of a grasp). */
int plan_read_unit(const char *tsv, const struct task *t, const struct intervention *iv, int draws, int k,
                   struct unit *u, struct hs_error *err);
/* Each draw's figure from the raw ones (u->fig, u->nfailed). */
void plan_finish_unit(const struct task *t, int draws, struct unit *u);
/* One picture by `handsim render` in its own process, HANDSIM_DATA=data_dir unless NULL: 0 when the
 * PNG was written; stderr into log. */
int plan_render_still(const char *scene, const char *case_name, const char *at_s, const char *png, const char *log,
                      const char *data_dir);
/* `handsim check` of a generated scene: 0, or HS_EINPUT with err at intervention iv's line of the plan. */
int plan_check_unit(const char *scene, const char *log, const char *planfile, const struct task *t,
                    const struct intervention *iv, int index, struct hs_error *err);

/* ---- the report (plan_report.c, plan_words.c) --------------------------------------------- */

/* What the report concludes from the units' figures (plan_report.c computes it). */
struct plan_summary {
    double med[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS]; /* the median over the draws that ran */
    double lo[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS];  /* its 5% and 95% quantiles */
    double hi[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS];
    struct plan_pair pair[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS][PLAN_MAX_INTERVENTIONS]; /* [t][i][j]: i against j */
    int rank[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS]; /* plan_rank_decisive of the task's clear wins */
    double meanrank[PLAN_MAX_INTERVENTIONS];
    int overall[PLAN_MAX_INTERVENTIONS];
    int counted; /* tasks in the mean rank (some figure exists) */
};
/* The technical part's "Lost draws": per task and intervention, the runs lost to a numerical stop and why (nothing
 * when none was). */
void plan_lost_section(const struct plan *p, const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                       struct sbuf *md);

/* Medians, bands, paired comparisons, decisive ranks, the mean and overall ranks of the units' figures
 * (plan_report.c; tests/test_plan_meter.c runs it on constructed units). */
void plan_summarize(const struct plan *p, const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                    struct plan_summary *s);

/* differences of a task's figure at most this large count as ties (docs/plan.md) */
extern const double plan_kind_tie[];

/* The bottom line of PLAN.md in plain words (no identifiers, no scientific notation): per task the
 * best interventions and the clearly worse ones with the draws that say so, then the overall order. */
void plan_bottom_line(const struct plan *p, const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                      const struct plan_summary *s, struct sbuf *md);
/* an intervention in plain words as task t sees it ("IP fusion at 20°, pinch by the adductor") */
void plan_iv_words(const struct plan *p, const struct task *t, int i, char *out, size_t n);
/* a task in plain words ("Key pinch") and its figure at value v in plain words ("about 5.8 N") */
void plan_task_words(const struct plan *p, const struct task *t, char *out, size_t n);
void plan_value_words(const struct task *t, double v, char *out, size_t n);

/* Medians, bands and ranks of every unit into o's results.tsv, and PLAN.md into md and o's folder
 * (with its stills, drawn from the scenes under uroot; ulabel names that folder in the text).
 * HS_OK or the error; md is the caller's to print and free either way. */
int plan_report(struct out *o, const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                const char *profile, const char *planfile, const char *uroot, const char *ulabel, struct sbuf *md,
                struct hs_error *err);

#endif
