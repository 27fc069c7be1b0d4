/* exp_pinch.c: key and tip pinch on the pinch meter held between the thumb and the index (docs/experiments.md,
 * "key_pinch and tip_pinch"; the meter: docs/model.md, "The pinch meter"). The index is free, held by its own
 * muscles; the thumb's pads and the index's touch the meter and each other (digit contact).
 * Every case is a dynamic hold on the meter, free along its slide: the pads' friction on the faces takes part
 * in the balance, and the reading is the normal force through the block once it has come to rest. The hold
 * starts from the static balance of the hand and the meter (statics_solve_meter) where that balance exists,
 * else from the placing posture (a dynamic start from the placing posture under full activation slams the
 * digits into the block). Its spec: exp_pinch.h. */
#include "exp_pinch.h"
#include "contact.h"
#include "kin.h"
#include "lost.h"
#include "statics.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PN_STILL_M_S 5e-4 /* the meter holds still: slower than 0.5 mm/s along its slide at the end */
#define PN_FACES_REL 0.02 /* its two faces agree within 2 % of the reading */

int exp_pinch_cases(const struct exp_pinch_spec *spec) { return 2 * spec->nangles + 2; }

/* ---- reading ------------------------------------------------------------------------------- */

static int read_posture(const struct scene *sc, const void *g, double q[DOF_COUNT], struct hs_error *err)
{
    if (!g) return HS_OK;
    const char *keys[DOF_COUNT + 1];
    for (int d = 0; d < DOF_COUNT; d++) keys[d] = hs_dof_name[d];
    keys[DOF_COUNT] = NULL;
    int r = scene_check_keys(sc, g, "meter.posture_deg", keys, err);
    for (int d = 0; d < DOF_COUNT && !r; d++) {
        double v;
        r = scene_num(sc, g, hs_dof_name[d], q[d] / HS_DEG, -180, 180, 0, &v, err);
        q[d] = v * HS_DEG;
    }
    return r;
}

static int read_placement(const struct scene *sc, const void *g, struct exp_pinch_spec *sp, struct hs_error *err)
{
    double c[3], a[3];
    int nc = 0, na = 0, r;
    if ((r = scene_num_list(sc, g, "centre_cm", c, 3, &nc, err)) || (r = scene_num_list(sc, g, "axis", a, 3, &na, err)))
        return r;
    if (!nc && !na) return HS_OK;
    const void *at = scene_group(sc, g, nc ? "centre_cm" : "axis");
    if (nc != 3 || na != 3)
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(at), nc != 3 ? "meter.centre_cm" : "meter.axis",
                       "the meter is placed by both centre_cm and axis, three numbers each (or by neither: then "
                       "it is placed between the digits at posture_deg)");
    double len = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!(len > 1e-9))
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, g, "axis")), "meter.axis",
                       "the axis (from the index's face toward the thumb's) must not be zero");
    for (int i = 0; i < 3; i++) sp->centre_m[i] = 0.01 * c[i], sp->axis[i] = a[i] / len;
    sp->placed = 1;
    return HS_OK;
}

/* meter = { thickness_cm; mass_g; face_radius_cm; index_pad; posture_deg = {..}; preload_mm; centre_cm; axis; } */
static int read_meter(const struct exp_inputs *in, struct exp_pinch_spec *sp, struct hs_error *err)
{
    static const char *const keys[] = {"thickness_cm", "mass_g",    "face_radius_cm", "index_pad",   "posture_deg",
                                       "preload_mm",   "centre_cm", "axis",           "index_start", NULL};
    const struct scene *sc = in->sc;
    char path[600];
    snprintf(path, sizeof path, "%s/scenes/hand/meter.tsv", in->sc->hand.data_dir);
    int r = meter_load(path, &sp->meter, err);
    if (r) return r;
    const void *g = scene_group(sc, NULL, "meter");
    if (g && (r = scene_check_keys(sc, g, "meter", keys, err))) return r;
    double v;
    if ((r = scene_num(sc, g, "thickness_cm", 100 * sp->meter.thickness_m, 0.2, 10, 0, &v, err))) return r;
    sp->meter.thickness_m = 0.01 * v;
    if ((r = scene_num(sc, g, "mass_g", 1e3 * sp->meter.mass_kg, 1, 2000, 0, &v, err))) return r;
    sp->meter.mass_kg = 1e-3 * v;
    if ((r = scene_num(sc, g, "face_radius_cm", 100 * sp->meter.face_radius_m, 0.3, 5, 0, &v, err))) return r;
    sp->meter.face_radius_m = 0.01 * v;
    if ((r = scene_num(sc, g, "preload_mm", 1e3 * sp->preload_m, 0, 2, 0, &v, err))) return r;
    sp->preload_m = 1e-3 * v;
    static const char *const ipads[] = {"IPP", "IMP", "IDP", NULL};
    char pad[32];
    if ((r = scene_str(sc, g, "index_pad", hs_pad_name[sp->index_pad], ipads, pad, sizeof pad, err))) return r;
    sp->index_pad = hs_pad_from_name(pad);
    static const char *const starts[] = {"rest", "posture", NULL};
    char start[16];
    if ((r = scene_str(sc, g, "index_start", sp->index_rest ? "rest" : "posture", starts, start, sizeof start, err)))
        return r;
    sp->index_rest = !strcmp(start, "rest");
    if ((r = read_posture(sc, g ? scene_group(sc, g, "posture_deg") : NULL, sp->posture_rad, err))) return r;
    if ((r = check_posture(in, g, "posture_deg", in->hand, sp->posture_rad, err))) return r;
    return g ? read_placement(sc, g, sp, err) : HS_OK;
}

/* index_hold = { DI1p = 0.3; ... }: the index muscles only, 0..1 */
static int read_hold(const struct scene *sc, struct exp_pinch_spec *sp, struct hs_error *err)
{
    static const char *const keys[] = {"FDP", "FDS", "EI", "EDC", "PI1", "DI1p", "DI1t", NULL};
    const void *g = scene_group(sc, NULL, "index_hold");
    if (!g) return HS_OK;
    int r = scene_check_keys(sc, g, "index_hold", keys, err);
    for (int i = 0; keys[i] && !r; i++) {
        int u = hs_muscle_from_abbr(keys[i]);
        r = scene_num(sc, g, keys[i], sp->hold_act[u], 0, 1, 0, &sp->hold_act[u], err);
    }
    return r;
}

static int read_free(const struct scene *sc, struct exp_pinch_spec *sp, struct hs_error *err)
{
    char om[MUS_COUNT][32];
    int r = scene_str_list(sc, NULL, "optimize_muscles", hs_muscle_from_abbr, om, PN_MAX_FREE, &sp->nfree, err);
    if (r) return r;
    if (!sp->nfree) {
        /* the thumb's five and the index's holders: the first dorsal interosseous, the flexors and the
         * extensors (EI or EDC balances FDP at the PIP and DIP; without one no hold was found) */
        static const char *const dflt[] = {"FPL",  "FPB", "APB", "AdPo", "AdPt", "DI1p",
                                           "DI1t", "FDS", "FDP", "EI",   "EDC"};
        for (int i = 0; i < 11; i++) snprintf(om[i], 32, "%s", dflt[i]);
        sp->nfree = 11;
    }
    for (int i = 0; i < sp->nfree; i++) sp->free_muscle[i] = hs_muscle_from_abbr(om[i]);
    return HS_OK;
}

static int pinch_read(const struct exp_inputs *in, struct exp_pinch_spec *sp, int tip, struct hs_error *err)
{
    static const char *const extra[] = {
        "meter",  "index_hold",     "fusion_angles_deg", "settle_s", "optimize_muscles", "starts",
        "eval_s", "optimize_start", "continue_evals",    "optimize", "effort",           NULL};
    const struct scene *sc = in->sc;
    const char *who = tip ? "tip_pinch" : "key_pinch";
    int r = check_root_keys(in, extra, err);
    if (r) return r;
    if (scene_group(sc, NULL, "cases"))
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, NULL, "cases")), "cases",
                       "%s makes its own cases (fused_AdP_<deg>, fused_FPL_<deg>, alternative, optimized): remove "
                       "the list",
                       who);
    if ((r = check_object_keys(in, object_keys_none, who, "its object is the meter (the meter group)", err))) return r;
    memset(sp, 0, sizeof *sp);
    sp->m = in->hand;
    sp->tip = tip;
    sp->preload_m = 5e-4;
    /* where the meter sits by default: tip, the distal pads facing each other; key, the thumb's distal pad on the
     * radial side of the index's middle phalanx (the postures of tests/test_digit_contact.c) */
    static const double tip_deg[DOF_COUNT] = {-10, 0, 40, 20, 60, 0, 30, 0};
    static const double key_deg[DOF_COUNT] = {-20, 20, 50, 20, 60, 0, 50, 20};
    for (int d = 0; d < DOF_COUNT; d++) sp->posture_rad[d] = (tip ? tip_deg : key_deg)[d] * HS_DEG;
    sp->index_pad = tip ? PAD_IDP : PAD_IMP;
    sp->index_rest = 1; /* the default: the index where its own hold holds it (docs/experiments.md) */
    if ((r = read_hold(sc, sp, err)) || (r = read_meter(in, sp, err)) || (r = read_free(sc, sp, err)) ||
        (r = pinch_opt_read(sc, sp, err)))
        return r;
    if ((r = scene_num_list(sc, NULL, "fusion_angles_deg", sp->fusion_deg, PN_MAX_ANGLES, &sp->nangles, err))) return r;
    if (!sp->nangles) sp->fusion_deg[0] = 0, sp->fusion_deg[1] = 20, sp->nangles = 2;
    for (int a = 0; a < sp->nangles; a++) {
        if (!(sp->fusion_deg[a] >= in->hand->stop_min_rad[DOF_IP_FLEX] / HS_DEG &&
              sp->fusion_deg[a] <= in->hand->stop_max_rad[DOF_IP_FLEX] / HS_DEG))
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, NULL, "fusion_angles_deg")),
                           "fusion_angles_deg", "%g deg is outside the IP's stops", sp->fusion_deg[a]);
        sp->fusion_rad[a] = sp->fusion_deg[a] * HS_DEG;
    }
    double starts;
    if ((r = scene_num(sc, NULL, "settle_s", 1.5, 0.1, 60, 0, &sp->settle_s, err))) return r;
    if ((r = scene_num(sc, NULL, "starts", 2, 1, 64, 0, &starts, err))) return r;
    if ((r = scene_num(sc, NULL, "eval_s", fmin(5, sp->settle_s), 0.1, 5, 0, &sp->eval_s, err))) return r;
    sp->nstarts = (int)starts;
    static const char *const efforts[] = {"full", "strongest_held", NULL};
    char effort[32];
    if ((r = scene_str(sc, NULL, "effort", "full", efforts, effort, sizeof effort, err))) return r;
    sp->effort_search = !strcmp(effort, "strongest_held");
    struct environment e;
    double q[DOF_COUNT];
    if (pinch_place(sp, in->hand, &e, q))
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, NULL, "meter")), "meter.posture_deg",
                       "no thumb CMC flexion within its stops opens a %.2f cm gap between the thumb's distal pad "
                       "and the index's %s at this posture%s: give another posture_deg, or centre_cm and axis",
                       100 * (sp->meter.thickness_m - 2 * sp->preload_m), hs_pad_name[sp->index_pad],
                       sp->index_rest ? " (the index at its rest under index_hold; or index_start = \"posture\")" : "");
    if ((r = check_duration(in, NULL, sp->eval_s, err))) return r;
    return check_duration(in, NULL, sp->settle_s, err);
}

int exp_key_pinch_read(const struct exp_inputs *in, struct exp_key_pinch_spec *spec, struct hs_error *err)
{
    return pinch_read(in, &spec->p, 0, err);
}

int exp_tip_pinch_read(const struct exp_inputs *in, struct exp_tip_pinch_spec *spec, struct hs_error *err)
{
    return pinch_read(in, &spec->p, 1, err);
}

/* ---- placing the meter --------------------------------------------------------------------- */

static struct contact_geom digit_gap(const struct hand_model *m, const double q[DOF_COUNT], int index_seg)
{
    struct hand_pose p;
    kin_forward(m, q, &p);
    double a0[3], a1[3], b0[3], b1[3];
    const double o[3] = {0, 0, 0}, ta[3] = {m->seg[SEG_THUMB_DP].length_m, 0, 0},
                 tb[3] = {m->seg[index_seg].length_m, 0, 0};
    kin_point(&p, SEG_THUMB_DP, o, a0), kin_point(&p, SEG_THUMB_DP, ta, a1);
    kin_point(&p, index_seg, o, b0), kin_point(&p, index_seg, tb, b1);
    return contact_capsule_cylinder(a0, a1, m->seg[SEG_THUMB_DP].radius_m, b0, b1, m->seg[index_seg].radius_m);
}

/* The index's rest under its hold alone (the thumb's muscles off, nothing touching): where the examiner finds the
 * index when the gauge is brought to it. Its angles into q (the thumb's stay). -1 when the balance does not
 * converge. */
static int index_rest(const struct exp_pinch_spec *sp, const struct hand_model *m, double q[DOF_COUNT])
{
    const struct environment none = environment_default();
    struct static_result sr;
    struct hs_error err = {0};
    /* hold_act holds index muscles only (read_hold) */
    const int ok = statics_solve(m, &none, sp->hold_act, q, &sr, &err) == HS_OK && sr.converged;
    for (int d = DOF_MCP_FLEX; d <= DOF_DIP_FLEX && ok; d++) q[d] = sr.q_rad[d];
    return ok ? 0 : -1;
}

/* The thumb's CMC flexion moved from the posture's to where the capsules of its distal phalanx and of the index
 * pad's segment are want_m apart: the CMC flexion nearest the posture's, within the stops, where the gap crosses
 * want_m, taken on its wide side (gap >= want_m, within one 0.05 deg step). The gap at the posture may be narrower
 * (the thumb opens) or wider (it closes). Before, only a narrower gap was brought to want_m: a wider one was kept,
 * and the meter, centred in it, touched neither pad (the shipped key pinch's gap was 11.4 mm for a 9 mm want; an
 * index curled at its rest under a full hold stood 3-4.6 cm off), so the thumb struck the free block and drove
 * it along its slide into the index's phalanges at about 1 m/s. q[CMC_flex] and *g at the place found; -1 when the
 * gap is narrower than want_m at the posture and opens to it nowhere within the stops. */
static int thumb_to_gap(const struct hand_model *m, double q[DOF_COUNT], int seg, double want_m, struct contact_geom *g)
{
    const double c0 = q[DOF_CMC_FLEX], step = 0.05 * HS_DEG;
    const int wide0 = -digit_gap(m, q, seg).depth_m >= want_m;
    double best = NAN, closest = c0, closest_m = INFINITY;
    for (int dir = -1; dir <= 1; dir += 2) {
        double prev = c0;
        for (double c = c0; c >= m->stop_min_rad[DOF_CMC_FLEX] && c <= m->stop_max_rad[DOF_CMC_FLEX]; c += dir * step) {
            q[DOF_CMC_FLEX] = c;
            const double gap_m = -digit_gap(m, q, seg).depth_m;
            const int wide = gap_m >= want_m;
            if (gap_m < closest_m) closest_m = gap_m, closest = c;
            if (wide != wide0) {
                const double at = wide0 ? prev : c;
                if (isnan(best) || fabs(at - c0) < fabs(best - c0)) best = at;
                break;
            }
            prev = c;
        }
    }
    /* a gap wider everywhere: the thumb as near as its CMC flexion takes it, the meter centred in what is left (the
     * pads that far clear of their faces: the hold closes it; before, the posture's own wider gap was kept) */
    if (isnan(best) && wide0) best = closest;
    q[DOF_CMC_FLEX] = isnan(best) ? c0 : best;
    *g = digit_gap(m, q, seg);
    return isnan(best) ? -1 : 0;
}

int pinch_place(const struct exp_pinch_spec *sp, const struct hand_model *m, struct environment *env,
                double q[DOF_COUNT])
{
    memcpy(q, sp->posture_rad, DOF_COUNT * sizeof *q);
    for (int d = 0; d < DOF_COUNT; d++)
        if (m->fused[d]) q[d] = m->fused_rad[d];
    if (sp->index_rest && !sp->placed && index_rest(sp, m, q)) return -1;
    const double want_m = sp->meter.thickness_m - 2 * sp->preload_m;
    struct contact_geom g = {0};
    if (sp->placed) {
        if (meter_environment(&sp->meter, sp->centre_m, sp->axis, env)) return -1;
    } else {
        const int seg = env_pad_segment((enum hs_pad)sp->index_pad);
        if (thumb_to_gap(m, q, seg, want_m, &g) || meter_environment(&sp->meter, g.point, g.normal, env)) return -1;
    }
    env->digit_contact = 1;
    return 0;
}

/* ---- the cases ----------------------------------------------------------------------------- */

struct pn_case {
    char name[64];
    double act[MUS_COUNT];
    int fused;
    double fusion_rad;
};

void pinch_judge(const struct exp_pinch_spec *sp, const struct hand_model *m, const struct hand_state *s,
                 const struct environment *env, struct pinch_verdict *v)
{
    /* a face's figure is the axial force on its half of the block, which friction on the block's rim can make
     * negative (a digit dragging the block as it is squeezed out: a lost meter sliding at 0.1-1 m/s); a gauge reads
     * the compression between its halves and never a tension, so the reading is 0 there */
    const double th = s->meter_thumb_N, ix = s->meter_index_N, reading = fmax(0, meter_reading_N(th, ix));
    v->placed = 1;
    v->reading_N = reading;
    v->held = fabs(pinch_slide_m_s(s, env)) < PN_STILL_M_S && fabs(th - ix) <= PN_FACES_REL * reading && th > 0 &&
              ix > 0;
    v->on_pads = pinch_pad_share(s, PAD_TDP) > PN_ON_PADS && pinch_pad_share(s, sp->index_pad) > PN_ON_PADS;
    v->stable = v->held && v->on_pads;
    for (int d = DOF_MCP_FLEX; d <= DOF_DIP_FLEX; d++)
        v->stable &= s->q_rad[d] >= m->rom_min_rad[d] && s->q_rad[d] <= m->rom_max_rad[d];
}

int pinch_report_end(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const char *cn,
                     const struct pinch_end *e, const struct pinch_verdict *v, struct hs_error *err)
{
    const struct hand_state *s = &e->s;
    const double th = s->meter_thumb_N, ix = s->meter_index_N;
    const double slide = pinch_slide_m_s(s, &e->env);
    const int static_start = e->static_start;
    const double moved_m = pinch_meter_moved_m(s, &e->env);
    const double tshare = pinch_pad_share(s, PAD_TDP), ishare = pinch_pad_share(s, sp->index_pad);
    const double dF = s->digit_force_N[0] * s->digit_force_N[0] + s->digit_force_N[1] * s->digit_force_N[1] +
                      s->digit_force_N[2] * s->digit_force_N[2];
    int r = report(rc, cn, "pinch_force", v->reading_N, "N", err);
    if (!r) r = report(rc, cn, "thumb_side_N", th, "N", err);
    if (!r) r = report(rc, cn, "index_side_N", ix, "N", err);
    if (!r) r = report(rc, cn, "index_stable", v->stable, "bool", err);
    if (!r) r = report(rc, cn, "meter_held", v->held, "bool", err);
    if (!r) r = report(rc, cn, "on_pads", v->on_pads, "bool", err);
    if (!r) r = report(rc, cn, "thumb_pad_share", 100 * tshare, "pct", err);
    if (!r) r = report(rc, cn, "index_pad_share", 100 * ishare, "pct", err);
    if (!r) r = report(rc, cn, "meter_slide", 1e3 * moved_m, "mm", err);
    if (!r) r = report(rc, cn, "hold_time", s->t_s, "s", err);
    if (!r) r = report(rc, cn, "meter_speed", 1e3 * fabs(slide), "mm/s", err);
    if (!r) r = report(rc, cn, "digit_contact", sqrt(dF), "N", err);
    if (!r) r = report(rc, cn, "static_start", static_start, "bool", err);
    for (int d = 0; d < DOF_COUNT && !r; d++) r = report(rc, cn, hs_dof_short[d], s->q_rad[d] / HS_DEG, "deg", err);
    return r;
}

static int stop_lost(void *ctx, const struct sim *sim)
{
    (void)ctx;
    return pinch_meter_lost(sim);
}

static int hold_fuse(struct hand_model *m, double angle_rad, struct hs_error *err)
{
    struct surgery s = {.kind = SURGERY_FUSION, .dof = DOF_IP_FLEX, .angle_rad = angle_rad};
    return surgery_apply(m, &s, err);
}

static int hold_on(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const struct hand_model *m,
                   const char *name, const double act[MUS_COUNT], int report, struct pinch_verdict *v,
                   struct pinch_end *end, struct hs_error *err)
{
    struct environment env;
    double q[DOF_COUNT], off = 0;
    struct pinch_verdict mine;
    if (!v) v = &mine;
    memset(v, 0, sizeof *v);
    if (pinch_place(sp, m, &env, q))
        return report ? hs_fail(err, HS_EINTERNAL, "", 0, "meter", "the meter was placed when read") : HS_OK;
    v->placed = 1;
    struct static_result sr;
    int r = statics_solve_meter(m, &env, act, q, &sr, &off, err);
    if (r) return r;
    const int static_start = sr.converged;
    if (static_start) {
        memcpy(q, sr.q_rad, sizeof q);
        for (int i = 0; i < 3; i++) env.centre_m[i] += off * env.meter_axis[i];
    }
    /* a quiet hold (a search's evaluation): no trajectory, no frame, no progress */
    struct exp_common com = *rc->com;
    struct run_opts opt = *rc->opt;
    struct run_ctx quiet = *rc;
    com.want_trajectory = 0, opt.frames.frame = NULL, opt.quiet = 1;
    quiet.com = &com, quiet.opt = &opt;
    struct sim sim;
    if ((r = sim_init(&sim, m, &env, q, act, err))) return r;
    r = run_dynamic(report ? rc : &quiet, &sim, name, sp->settle_s, NULL, NULL, stop_lost, report, err);
    if (!r) pinch_judge(sp, m, &sim.s, &sim.env, v);
    /* a quiet hold the model stops numerically gives no reading (v->stopped = 1), and the search goes on: at t = 0
     * the meter was seated into a pad (no gauge can be placed there); later, a pad pushed through a face. The
     * wall-clock limit is the run's, and ends it. */
    if (!report && r == HS_ENUMERIC && strcmp(err->key, "wall_limit_s") != 0) {
        v->placed = sim.s.t_s > 0;
        v->stopped = 1;
        memset(err, 0, sizeof *err);
        r = HS_OK;
    }
    if (!r && (report || end) && !v->stopped) {
        struct pinch_end *e = end ? end : malloc(sizeof *e);
        if (!e) r = hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory for the hold's end");
        else {
            e->s = sim.s, e->env = sim.env, e->static_start = static_start;
            if (report) r = pinch_report_end(rc, sp, name, e, v, err);
            if (!end) free(e);
        }
    }
    sim_free(&sim);
    return r;
}

int pinch_hold(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const char *name, const double act[MUS_COUNT],
               int fused, double fusion_rad, int report, struct pinch_verdict *v, struct pinch_end *end,
               struct hs_error *err)
{
    struct hand_model *mp = malloc(sizeof *mp); /* the case's hand (the IP fused): too large for the stack */
    if (!mp) return hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory for the case's hand");
    *mp = *sp->m;
    int r = fused ? hold_fuse(mp, fusion_rad, err) : HS_OK;
    if (!r) r = hold_on(rc, sp, mp, name, act, report, v, end, err);
    free(mp);
    return r;
}

/* A named case: its hold at its command, or (effort = "strongest_held") at its strongest held command: the search's
 * own hold of that command, whose end is reported as it is when the run records no trajectory and draws no frame
 * (the same steps a reported hold takes), else that hold again, recorded. */
static int hold_case(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const struct pn_case *k,
                     struct hs_error *err)
{
    if (!sp->effort_search) return pinch_hold(rc, sp, k->name, k->act, k->fused, k->fusion_rad, 1, NULL, NULL, err);
    struct pinch_found *f = malloc(sizeof *f);
    struct exp_pinch_spec *at = malloc(sizeof *at);
    int r = f && at ? HS_OK : hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory for the case's search");
    if (!r) r = pinch_strongest_held(rc, sp, k->act, k->fused, k->fusion_rad, f, err);
    double act[MUS_COUNT];
    if (!r) pinch_scaled(sp, k->act, f->scale, act, at);
    if (!r && f->have_end && !rc->com->want_trajectory && !rc->opt->frames.frame)
        r = pinch_report_end(rc, at, k->name, &f->end, &f->verdict, err);
    else if (!r) r = pinch_hold(rc, at, k->name, act, k->fused, k->fusion_rad, 1, NULL, NULL, err);
    if (!r) r = report(rc, k->name, "effort", 100 * f->scale, "pct", err);
    if (!r) r = report(rc, k->name, "effort_holds", f->holds, "count", err);
    if (!r) r = report(rc, k->name, "effort_stops", f->stops, "count", err);
    free(at), free(f);
    return r;
}

/* The named thumb patterns of lateral pinch (AdP alone, FPL alone, the alternative), each with the index hold. */
static void named_patterns(const struct exp_pinch_spec *sp, double named[LP_NAMED][MUS_COUNT])
{
    lateral_named_patterns(named);
    for (int k = 0; k < LP_NAMED; k++)
        for (int u = 0; u < MUS_COUNT; u++) named[k][u] += sp->hold_act[u];
}

static int pinch_run(const struct exp_pinch_spec *sp, const struct run_ctx *rc, struct hs_error *err)
{
    char note[3072];
    snprintf(
        note, sizeof note,
        "%s on the pinch meter (%.1f cm thick, %g g, free along its slide, held across it) between the thumb's "
        "distal pad and the index's %s, the index free and held by its own muscles. pinch_force = the meter's "
        "reading, the mean of thumb_side_N and index_side_N (the normal forces on its two faces, N) at the end "
        "of a %.1f s hold; meter_held = both faces pressed, within 2 %%, the meter slower than 0.5 mm/s "
        "(meter_speed); on_pads = the thumb's distal pad and the index's %s each press more than half of their face "
        "(thumb_pad_share, index_pad_share, pct; meter_slide = how far the meter slid from its place, mm, + toward "
        "the thumb); index_stable = held on the pads with every index joint within its range; hold_time = when the "
        "hold "
        "ended (before its end: the meter was squeezed out, both faces 0); digit_contact = force between the "
        "digits themselves (N); static_start = the hold started from the static balance of hand and meter (1) "
        "or from the placing posture (0); the posture (deg). Named cases add the index hold to the thumb's "
        "pattern; optimized: the listed thumb and index muscles' pattern that maximises the reading of a dynamic "
        "hold with the meter held on the pads and the index within its range (eval_force, N; feasible = 0: no pattern "
        "held it): one local optimum of several (optima, optima_spread), which one decided by round-off, so the "
        "reading is known to about a tenth (round-off alone spread it over 7 %% on the key pinch, 12 %% on the tip "
        "pinch) "
        "and its muscle split is not determined (docs/experiments.md).%s",
        sp->tip ? "Tip pinch" : "Key pinch", 100 * sp->meter.thickness_m, 1e3 * sp->meter.mass_kg,
        sp->tip ? "distal pad" : (sp->index_pad == PAD_IMP ? "middle phalanx (radial side)" : "phalanx"), sp->settle_s,
        hs_pad_name[sp->index_pad],
        sp->effort_search ? " effort = strongest_held: each named case is read at the strongest command (effort, pct "
                            "of its whole pattern as the hand's caps allow; 100, 75, 50, 25 down to the first "
                            "held, then one halfway above) whose hold keeps the index stable, the meter placed where "
                            "the index stands under that command's hold (effort_holds: the holds tried, effort_stops: "
                            "those the model could not compute or place; index_stable = 0: none held)."
                          : "");
    out_set_table_text(rc->out, rc->com->title, note);
    double named[LP_NAMED][MUS_COUNT];
    named_patterns(sp, named);
    struct pn_case k;
    int r = HS_OK;
    for (int which = 0; which < 2 && !r; which++)
        for (int a = 0; a < sp->nangles && !r; a++) {
            memset(&k, 0, sizeof k);
            snprintf(k.name, sizeof k.name, "fused_%s_%g", which ? "FPL" : "AdP", sp->fusion_deg[a]);
            if (!run_wants(rc, k.name)) continue;
            memcpy(k.act, named[which], sizeof k.act);
            k.fused = 1, k.fusion_rad = sp->fusion_rad[a];
            r = case_lost_noted(rc, k.name, hold_case(rc, sp, &k, err), note, sizeof note, err);
        }
    if (!r && run_wants(rc, "alternative")) {
        memset(&k, 0, sizeof k);
        snprintf(k.name, sizeof k.name, "alternative");
        memcpy(k.act, named[2], sizeof k.act);
        r = case_lost_noted(rc, k.name, hold_case(rc, sp, &k, err), note, sizeof note, err);
    }
    if (!r && run_wants(rc, "optimized") && sp->no_search) /* said as a lost case, so that a sweep says why */
        return case_lost_noted(rc, "optimized",
                               hs_fail(err, HS_ENUMERIC, "", 0, "optimize",
                                       "false: the optimized case's search (about a minute of CPU) is not run"),
                               note, sizeof note, err);
    if (!r && run_wants(rc, "optimized")) {
        struct environment env;
        double q[DOF_COUNT];
        struct pinch_opt_result res;
        if (pinch_place(sp, sp->m, &env, q)) return hs_fail(err, HS_EINTERNAL, "", 0, "meter", "not placed");
        double thumb[LP_NAMED][MUS_COUNT];
        lateral_named_patterns(thumb);
        if ((r = pinch_optimize(sp, &env, q, (const double(*)[MUS_COUNT])thumb, LP_NAMED, rc->com->dt_s,
                                rc->opt->cancel, &res, err)))
            return r;
        /* a continued search that found nothing has not shown that no pattern holds the meter: the case is lost,
         * so that a sweep counts the draw as failed (with this reason), not as a draw where nothing holds */
        if (res.continued && !res.feasible)
            return case_lost_noted(rc, "optimized",
                                   hs_fail(err, HS_ENUMERIC, "", 0, "optimize_start",
                                           "the continued search (%d holds from it) found no pattern that holds the "
                                           "meter; the full search (without optimize_start) may find one",
                                           res.evaluations),
                                   note, sizeof note, err);
        memset(&k, 0, sizeof k);
        snprintf(k.name, sizeof k.name, "optimized");
        memcpy(k.act, res.act, sizeof k.act);
        if (!res.feasible) {
            fprintf(stderr,
                    "handsim: note: case optimized: none of the optimizer's patterns (%d holds) held the meter\n",
                    res.evaluations);
            r = report(rc, k.name, "feasible", 0, "bool", err);
            return r ? r : report(rc, k.name, "evaluations", res.evaluations, "count", err);
        }
        /* its hold first: a hold the numerics stop loses the case whole (no feasible = 1 without its reading) */
        const int rh = pinch_hold(rc, sp, k.name, k.act, 0, 0, 1, NULL, NULL, err);
        if (rh == HS_ENUMERIC) return case_lost_noted(rc, k.name, rh, note, sizeof note, err);
        r = rh ? rh : report(rc, k.name, "feasible", 1, "bool", err);
        for (int i = 0; i < sp->nfree && !r; i++) {
            const double a = res.act[sp->free_muscle[i]];
            r = report(rc, k.name, hs_muscle_abbr[sp->free_muscle[i]], fabs(a) < 1e-8 ? 0 : 100 * a, "pct", err);
        }
        if (!r) r = report(rc, k.name, "eval_force", res.reading_N, "N", err);
        if (!r && res.continued) { /* a sweep's draw (optimize_start): no certificate, the holds it took */
            r = report(rc, k.name, "evaluations", res.evaluations, "count", err);
            return r ? r : report(rc, k.name, "continued", 1, "bool", err);
        }
        if (!r) r = report(rc, k.name, "converged", res.converged, "bool", err);
        if (!r) r = report(rc, k.name, "optima", res.optima, "count", err);
        if (!r) r = report(rc, k.name, "optima_spread", res.optima_spread_N, "N", err);
    }
    return r;
}

int exp_key_pinch_run(const struct exp_key_pinch_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    return pinch_run(&spec->p, rc, err);
}

int exp_tip_pinch_run(const struct exp_tip_pinch_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    return pinch_run(&spec->p, rc, err);
}
