/* exp_pinch.h: key and tip pinch on the pinch meter between the thumb and the index (exp_pinch.c, the
 * optimized case in exp_pinch_opt.c; docs/experiments.md, "key_pinch and tip_pinch"). Both read the same
 * spec: exp_key_pinch_read and exp_tip_pinch_read differ only in the defaults of where the meter sits. */
#ifndef HANDSIM_EXP_PINCH_H
#define HANDSIM_EXP_PINCH_H

#include "experiment.h"
#include "meter.h"

#define PN_MAX_ANGLES 8
#define PN_MAX_FREE 12

struct exp_pinch_spec {
    const struct hand_model *m;    /* the scene's hand */
    int tip;                       /* 0: key pinch (thumb on the radial side of an index phalanx), 1: tip */
    struct meter_params meter;     /* meter.thickness_cm, mass_g, face_radius_cm (default scenes/hand/meter.tsv) */
    int index_pad;                 /* meter.index_pad: the index pad (enum hs_pad) the meter's index face rests on */
    double posture_rad[DOF_COUNT]; /* meter.posture_deg: where the meter is placed (rad) */
    double preload_m;              /* meter.preload_mm: each pad's depth into the meter at placement (m) */
    int index_rest;                /* meter.index_start = "rest" (1): the index placed where its hold holds it
                                          (its static rest under index_hold, no contact), else "posture" (0): at
                                          posture_deg's index angles */
    int placed;                    /* 1: meter.centre_cm and meter.axis given (else found from the posture) */
    double centre_m[3], axis[3];   /* meter.centre_cm (palm frame, m), meter.axis (unit, index -> thumb) */
    double hold_act[MUS_COUNT];    /* index_hold: the index's holding muscles in the named cases, 0..1 */
    int nangles;                   /* fusion_angles_deg (default 0, 20) */
    double fusion_deg[PN_MAX_ANGLES], fusion_rad[PN_MAX_ANGLES];
    double settle_s; /* settle_s: each case's dynamic hold (0.1..60 s, default 1.5) */
    int nstarts;     /* starts (1..64, default 2) */
    double eval_s;   /* eval_s: the optimizer's hold per evaluation (0.1..5 s, default settle_s) */
    int nfree;       /* optimize_muscles (thumb and index) */
    int free_muscle[PN_MAX_FREE];
    int continued;               /* optimize_start given: the optimized case continues from it (pinch_optimize) */
    double start_act[MUS_COUNT]; /* optimize_start: the free muscles' start, 0..1 (a sweep's nominal optimum) */
    int continue_evals; /* continue_evals: the continued search's bound in SLSQP evaluations (0: 40 + 8 nfree) */
    int no_search;      /* optimize = false: the optimized case is not run (a sweep's draws: draws_set) */
    int effort_search;  /* effort = "strongest_held" (1): each named case read at its strongest held command
                           (exp_pinch_scale.c); "full" (0, the default): at its command as named */
};
struct exp_key_pinch_spec {
    struct exp_pinch_spec p;
};
struct exp_tip_pinch_spec {
    struct exp_pinch_spec p;
};

int exp_key_pinch_read(const struct exp_inputs *in, struct exp_key_pinch_spec *spec, struct hs_error *err);
int exp_key_pinch_run(const struct exp_key_pinch_spec *spec, const struct run_ctx *rc, struct hs_error *err);
int exp_tip_pinch_read(const struct exp_inputs *in, struct exp_tip_pinch_spec *spec, struct hs_error *err);
int exp_tip_pinch_run(const struct exp_tip_pinch_spec *spec, const struct run_ctx *rc, struct hs_error *err);
/* the cases a run makes: fused_AdP_<deg>, fused_FPL_<deg>, alternative, optimized */
int exp_pinch_cases(const struct exp_pinch_spec *spec);

/* The meter's environment for the spec (placed, or found from the posture, the index's angles first replaced by
 * its rest under index_hold when index_rest: the thumb's CMC flexion moved (opened or closed, exp_pinch.c thumb_to_gap)
 * until the thumb's distal capsule and the index pad's capsule are thickness - 2 preload apart, the meter
 * centred between them along their common normal), with contact between the digits; q_rad: the placing
 * posture. -1 when no CMC flexion within the stops opens that gap, or the index's rest does not converge. */
int pinch_place(const struct exp_pinch_spec *spec, const struct hand_model *m, struct environment *env,
                double q_rad[DOF_COUNT]);

/* The meter is lost: neither face pressed and the block 3 cm from its place along its slide (squeezed out from
 * between the digits; nothing along its slide will stop it). A hold ends there. */
int pinch_meter_lost(const struct sim *sim);
/* How far the meter has slid from its place along its slide (m, + toward the thumb). */
double pinch_meter_moved_m(const struct hand_state *s, const struct environment *env);
/* The meter's speed along its slide (m/s, + toward the thumb). */
double pinch_slide_m_s(const struct hand_state *s, const struct environment *env);

/* A hold without outputs (the optimizer's evaluation): from q at rest, act steady, duration_s at step dt_s,
 * ended early when the meter is lost. HS_OK, or the step's error (a pad pushed through a face). */
struct pinch_hold {
    double thumb_N, index_N, slide_m_s, q_rad[DOF_COUNT];
    double thumb_share, index_share; /* pinch_pad_share of the thumb's distal pad and of the index pad */
    double reading_mean_N;           /* the reading's mean over the whole hold (0 after a loss) */
    double pressed_mean_N;           /* the mean of the lesser face's force over the whole hold */
    int lost;
};
/* The share of a face's normal force that pad carries (0..1; 0 when the face is not pressed): a pinch is the one
 * asked for when the thumb's distal pad and the spec's index pad each carry most of their face's force, not the
 * web or another phalanx the meter has slid onto. */
double pinch_pad_share(const struct hand_state *s, int pad);
#define PN_ON_PADS 0.5 /* "most": each named pad carries more than half of its face's force */
int pinch_hold_quiet(const struct hand_model *m, const struct environment *env, int index_pad,
                     const double q[DOF_COUNT], const double act[MUS_COUNT], double duration_s, double dt_s,
                     struct pinch_hold *out, struct hs_error *err);

/* The optimized case (exp_pinch_opt.c): the free muscles' pattern that maximises the meter's reading at the end of
 * a dynamic hold of eval_s from the placing posture (the model of the cases themselves, friction included: a
 * static, friction-free model cannot hold a jointed digit on a flat face), subject to the meter held: both faces
 * pressed (0.1 N), within 2 % of each other, the block slower than 5 mm/s, each face pressed mostly by the named
 * pad (pinch_pad_share above PN_ON_PADS); every index joint within its range;
 * the thumb's IP within its range, and both faces pressed on average over the hold (0.1 N). A lost hold scores
 * its mean reading over the hold (a slope toward holds that last). Starts: the named thumb patterns (named:
 * the thumb's alone) with the index hold at several levels (exp_pinch_opt.c pinch_starts),
 * and Sobol points. */
struct pinch_opt_result {
    double act[MUS_COUNT];
    double reading_N;      /* the evaluation hold's reading at act (N) */
    int converged, optima; /* the certificate (optimize.h) */
    double optima_spread_N;
    int evaluations;
    int feasible;  /* 0: no start held the meter (act, reading: unset) */
    int continued; /* 1: the continued search (converged, optima, optima_spread_N: not computed) */
};
/* optimize_start = { FPL = 11.06; ... } (pct of the listed free muscles; a muscle left out starts at 0) and
 * continue_evals: the continued search (exp_pinch_opt.c, pinch_continue); optimize (default true). Read after
 * optimize_muscles. */
int pinch_opt_read(const struct scene *sc, struct exp_pinch_spec *sp, struct hs_error *err);
int pinch_optimize(const struct exp_pinch_spec *spec, const struct environment *env, const double q0[DOF_COUNT],
                   const double named[][MUS_COUNT], int nnamed, double dt_s, const atomic_int *cancel,
                   struct pinch_opt_result *out, struct hs_error *err);

/* The verdict on a hold's end (report_hold's): held = both faces pressed, within 2 % of each other, the block
 * slower than 0.5 mm/s; on_pads = the thumb's distal pad and the spec's index pad each press most of their face;
 * stable = held on the pads with every index joint within its range. placed = 0: the meter could not be placed
 * for that hold (pinch_hold; nothing else set); stopped = 1: a quiet hold the model stopped numerically (no
 * reading; placed = 0 when at its first step, the meter seated into a pad). */
struct pinch_verdict {
    double reading_N;
    int placed, held, on_pads, stable, stopped;
};
void pinch_judge(const struct exp_pinch_spec *sp, const struct hand_model *m, const struct hand_state *s,
                 const struct environment *env, struct pinch_verdict *v);
/* What a hold's report reads: its end state, its environment (the meter's place), whether it started from the
 * static balance. */
struct pinch_end {
    struct hand_state s;
    struct environment env;
    int static_start;
};
/* The case's figures of a hold's end (pinch_force, the faces, index_stable, ..., the posture) under name. */
int pinch_report_end(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const char *name,
                     const struct pinch_end *e, const struct pinch_verdict *v, struct hs_error *err);

/* One named case's hold (exp_pinch.c): act commanded on the case's hand (the IP fused at fusion_rad when fused),
 * the meter placed by sp, the static balance of hand and meter as its start where it exists, settle_s of
 * dynamics. report: reported under name through rc (trajectory and frames as the run asks), else quiet (nothing
 * written, no frame). Its verdict into v (may be NULL), its end into end (may be NULL; set when the hold
 * computed: v->placed and not v->stopped). A meter that cannot be placed is HS_EINTERNAL when
 * reported (it was placed when read), v->placed = 0 when quiet; a quiet hold's numerical stop is v->stopped
 * (HS_OK), a reported one the run's error as for every case. */
int pinch_hold(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const char *name, const double act[MUS_COUNT],
               int fused, double fusion_rad, int report, struct pinch_verdict *v, struct pinch_end *end,
               struct hs_error *err);

/* effort = "strongest_held" (exp_pinch_scale.c): a clinic's pinch reading is the strongest effort the patient
 * holds. An FNS patient's effort is the command that scales the stimulator's whole pattern, so a named case is
 * read at the command c in (0, 1] of its pattern (each muscle at c x the activation it reaches under the hand's
 * caps, the thumb's and the index hold's alike) whose hold the index holds (index_stable), the strongest tried, the
 * meter placed at each command where the index stands under that command's index hold (its rest under the
 * scaled hold, the thumb opened to the meter's thickness; placed by centre_cm and axis when the scene gives
 * them). The commands tried: PN_EFFORT_GRID levels 1, 0.75, 0.5, 0.25 down to the first held, then one halfway above
 * it; a command whose meter cannot be placed or whose hold the model stops numerically gives no reading. */
#define PN_EFFORT_GRID 4
struct pinch_found {
    double scale; /* the command read; when none held, the strongest that computed (1 when none computed) */
    int holds;    /* the holds tried */
    int stops;    /* those that gave no reading */
    int have_end; /* 1: end and verdict are that command's hold (0: no command computed) */
    struct pinch_verdict verdict;
    struct pinch_end end;
};
int pinch_strongest_held(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const double act[MUS_COUNT],
                         int fused, double fusion_rad, struct pinch_found *out, struct hs_error *err);
/* The command c's pattern and placing spec: act_out[u] = c x model_activation(act[u]); out = sp with the index
 * placed at its rest under the scaled hold (index_start = rest). */
void pinch_scaled(const struct exp_pinch_spec *sp, const double act[MUS_COUNT], double c, double act_out[MUS_COUNT],
                  struct exp_pinch_spec *out);

#endif
