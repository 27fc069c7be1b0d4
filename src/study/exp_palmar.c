/* exp_palmar.c: palmar grasp of a cylinder (docs/experiments.md, "palmar_fixed", "palmar_dynamic").
 *
 * Required normal force (the seed paper's Eq. 6): support shared equally by thumb and fingers, and among
 * fingers equally by the index and the others, with 40% more in reality: 1.4 (W/4) = mu N, so
 * N = 1.4 m g / (4 mu). We use g = 9.80665 m/s^2 (the paper rounded g to 10, which gives its
 * N_req column 2% higher).
 *
 * palmar_fixed: the thumb is extended and abducted (EPB and APB) and the cylinder is placed where
 * it touches both the thumb's proximal phalanx and the web space at that thumb posture (its
 * approximate final position in a grasp). FDS is then recruited (bisection on its activation, each
 * step a static solve) until the index finger's total normal force reaches N; only if FDS at its
 * bound is not enough, FDP is recruited on top of it.
 * palmar_dynamic: the cylinder stands on the table at its initial position; the thumb is extended
 * and abducted, the finger opened by EI; at t = 0 FDS and FDP step to the activations palmar_fixed
 * finds for that cylinder (EI relaxes), and the grasp runs dynamically. Their specs: exp_palmar.h. */
#include "exp_palmar.h"
#include "exp_palmar_solve.h"
#include "kin.h"
#include "lost.h"
#include "statics.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define THUMB_OPEN_ACT 0.79 /* scenes/palmar_dynamic.cfg, thumb_epb_act: the opening criterion */

static double required_force_N(double mass_kg, double mu) { return 1.4 * mass_kg * HS_G_M_PER_S2 / (4 * mu); }

/* A start is sane when no pad presses beyond its data: scenes/hand/pads.tsv fits each pad's law up to
 * d_max, the depth at which its loading branch reaches 100 N (about the largest pinch of adult men); a
 * balance that needs more holds the object where no pad could take it. */
#define PAD_DATA_MAX_N 100.0

static int sane(const struct static_result *sr)
{
    for (int p = 0; p < PAD_COUNT; p++)
        if (!(sr->pad_normal_N[p] <= PAD_DATA_MAX_N)) return 0;
    return 1;
}

/* What holds a hand that cannot make room for an object: the joints at a hard stop and the pad that
 * presses hardest ("CMC_flex at its stop, TPP presses 47.9 N"). */
static void blocked(const struct hand_model *m, const struct static_result *sr, char *out, size_t n)
{
    size_t len = 0;
    out[0] = 0;
    for (int d = 0; d < DOF_COUNT && len < n; d++)
        if (!m->fused[d] && (sr->q_rad[d] <= m->stop_min_rad[d] + 1e-9 || sr->q_rad[d] >= m->stop_max_rad[d] - 1e-9))
            len += (size_t)snprintf(out + len, n - len, "%s%s", len ? ", " : "", hs_dof_name[d]);
    if (len && len < n) len += (size_t)snprintf(out + len, n - len, " at its stop, ");
    int pmax = 0;
    for (int p = 1; p < PAD_COUNT; p++)
        if (sr->pad_normal_N[p] > sr->pad_normal_N[pmax]) pmax = p;
    if (len < n) snprintf(out + len, n - len, "%s presses %.3g N", hs_pad_name[pmax], sr->pad_normal_N[pmax]);
}

/* The opened hand resting against the object at its start: the balance solved from q_free (the
 * balance without the object); where that does not converge (the object starts deep in a segment,
 * where the pad law's moments reach 1e12 N m), the object is brought in by continuation in its
 * position (statics_solve_object_continued) from each side in turn: palmar, distal, proximal,
 * dorsal. An object that none of them brings to its place is one the opened hand cannot make room
 * for (a joint at its stop, a pad pressed hard): an input error naming the place and what holds
 * the hand, not a numerical failure. */
static int against_object(const struct hand_model *m, const struct environment *ob, const double act[MUS_COUNT],
                          const double q_free[DOF_COUNT], const struct palmar_case *k, struct solve_log *lg,
                          struct static_result *sr, struct hs_error *err)
{
    /* palmar first (away from the palm), then distal, proximal and toward the palm */
    static const double away[4][3] = {{0, 1, 0}, {1, 0, 0}, {-1, 0, 0}, {0, -1, 0}};
    double short_m = 0;
    int r = statics_solve(m, ob, act, q_free, sr, err);
    for (int w = 0; w < 4 && !r && !(sr->converged && sane(sr)); w++) {
        struct static_result c;
        double sh;
        if ((r = statics_solve_object_continued(m, ob, act, q_free, away[w], &c, &sh, err))) break;
        if ((c.converged && sane(&c)) || w == 0 || c.residual_Nm < sr->residual_Nm) *sr = c, short_m = sh;
    }
    if (r) return r;
    if (!sane(sr) || (!sr->converged && !(sr->residual_Nm < STATIC_REPORT_MAX_NM))) {
        char why[160];
        blocked(m, sr, why, sizeof why);
        char how[96];
        if (short_m > 0)
            snprintf(how, sizeof how, "the hand's balance stops %.2f cm short of that place", 100 * short_m);
        else
            snprintf(how, sizeof how, "no balance with it there keeps every pad within its data (%.0f N)",
                     PAD_DATA_MAX_N);
        hs_fail(err, HS_EINPUT, "", 0, "object",
                "case %s: the object cannot be reached: the %.1f cm cylinder at (%.2f, %.2f) cm overlaps the opened "
                "hand, and brought in from any side %s (%s; residual %.3g N m); start it clear of the opened "
                "finger, thumb and web space",
                k->name, 200 * ob->radius_m, 100 * ob->centre_m[0], 100 * ob->centre_m[1], how, why, sr->residual_Nm);
        if (k->sc) scene_locate_object(k->sc, k->index, "x_cm", err);
        return HS_EINPUT;
    }
    palmar_log_solve(lg, act, sr, "the opened hand against the object");
    return HS_OK;
}

/* The static posture under the thumb openers (and EI) alone, no object. */
static int open_posture(const struct hand_model *m, const struct thumb_pose *tp, double ei,
                        const struct environment *obstacle, const struct palmar_case *k, double q[DOF_COUNT],
                        struct solve_log *lg, struct hs_error *err)
{
    double act[MUS_COUNT] = {0}, q0[DOF_COUNT] = {0};
    act[MUS_EPB] = tp->epb, act[MUS_APB] = tp->apb, act[MUS_EI] = ei;
    const struct environment none = environment_default();
    struct static_result sr;
    int r = palmar_case_solve(m, &none, act, q0, NULL, lg, &sr, "the opened hand", err);
    if (!r && obstacle) {
        /* where the opened hand would overlap the object standing at its start, it rests against
         * it instead: the same static balance with the object as an obstacle */
        struct environment ob = *obstacle;
        ob.kind = ENV_FIXED_CYLINDER;
        r = against_object(m, &ob, act, sr.q_rad, k, lg, &sr, err);
    }
    memcpy(q, sr.q_rad, sizeof sr.q_rad);
    return r;
}

/* Signed gaps (m) from a cylinder of radius R centred at (x, y) to the web line and to the thumb
 * proximal phalanx, at pose p. */
static void gaps(const struct hand_model *m, const struct hand_pose *p, double R, double x, double y, double z,
                 double len, double g[2])
{
    double c0[3] = {x, y, z - 0.5 * len}, c1[3] = {x, y, z + 0.5 * len}, b[3], a0[3], a1[3];
    double zero[3] = {0, 0, 0}, tip[3] = {m->seg[SEG_THUMB_PP].length_m, 0, 0};
    kin_point(p, SEG_THUMB_MC, m->shapes.web_thumb_m, b);
    struct contact_geom w = contact_line_cylinder(m->shapes.web_palm_m, b, c0, c1, R);
    kin_point(p, SEG_THUMB_PP, zero, a0);
    kin_point(p, SEG_THUMB_PP, tip, a1);
    struct contact_geom t = contact_capsule_cylinder(a0, a1, m->seg[SEG_THUMB_PP].radius_m, c0, c1, R);
    g[0] = -w.depth_m;
    g[1] = -t.depth_m;
}

/* The opening criterion's measure: how far (m) the cylinder env, at its start, is from the opened
 * thumb at posture q: the least gap to the web line and to the capsules of the thumb's proximal and
 * distal phalanges (their pads). Negative: it overlaps. */
static double thumb_clearance_m(const struct hand_model *m, const double q[DOF_COUNT], const struct environment *env)
{
    struct hand_pose p;
    kin_forward(m, q, &p);
    double g[2];
    gaps(m, &p, env->radius_m, env->centre_m[0], env->centre_m[1], env->centre_m[2], env->length_m, g);
    double c0[3] = {env->centre_m[0], env->centre_m[1], env->centre_m[2] - 0.5 * env->length_m};
    double c1[3] = {env->centre_m[0], env->centre_m[1], env->centre_m[2] + 0.5 * env->length_m};
    double zero[3] = {0, 0, 0}, tip[3] = {m->seg[SEG_THUMB_DP].length_m, 0, 0}, a0[3], a1[3];
    kin_point(&p, SEG_THUMB_DP, zero, a0);
    kin_point(&p, SEG_THUMB_DP, tip, a1);
    struct contact_geom d = contact_capsule_cylinder(a0, a1, m->seg[SEG_THUMB_DP].radius_m, c0, c1, env->radius_m);
    return fmin(fmin(g[0], g[1]), -d.depth_m);
}

/* Place the cylinder so that it just touches the web line and the thumb proximal phalanx: two
 * equations in (x, y), Newton from the initial guess (x0, y0). */
static int place_object(const struct hand_model *m, const double q[DOF_COUNT], struct environment *env, double x0,
                        double y0, struct hs_error *err)
{
    struct hand_pose p;
    kin_forward(m, q, &p);
    double x = x0, y = y0, g[2];
    const double R = env->radius_m, z = env->centre_m[2], L = env->length_m, h = 1e-7;
    for (int it = 0; it < 60; it++) {
        gaps(m, &p, R, x, y, z, L, g);
        if (fabs(g[0]) < 1e-8 && fabs(g[1]) < 1e-8) {
            env->centre_m[0] = x, env->centre_m[1] = y;
            return HS_OK;
        }
        double gx[2], gy[2];
        gaps(m, &p, R, x + h, y, z, L, gx);
        gaps(m, &p, R, x, y + h, z, L, gy);
        double J[2][2] = {{(gx[0] - g[0]) / h, (gy[0] - g[0]) / h}, {(gx[1] - g[1]) / h, (gy[1] - g[1]) / h}};
        double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
        if (fabs(det) < 1e-12) break;
        double dx = (-g[0] * J[1][1] + g[1] * J[0][1]) / det, dy = (-J[0][0] * g[1] + J[1][0] * g[0]) / det;
        double step = hypot(dx, dy);
        if (step > 0.01) {
            dx *= 0.01 / step;
            dy *= 0.01 / step;
        }
        x += dx, y += dy;
    }
    return hs_fail(err, HS_ENUMERIC, "", 0, "object",
                   "could not place the %.1f cm cylinder against the thumb and the web space (last gaps %.3g, %.3g cm)",
                   200 * R, 100 * g[0], 100 * g[1]);
}

/* passive_N: the index's normal force on the placed cylinder with FDS and FDP off (the relaxed finger
 * resting on it): how much of the hold the passive moments already give */
struct recruit {
    double fds, fdp, force_N, passive_N;
    int feasible;
    double q_rad[DOF_COUNT];
};

static double grip_at(const struct hand_model *m, const struct environment *env, const double base[MUS_COUNT],
                      double fds, double fdp, double q[DOF_COUNT], const struct solve_log *seed, struct solve_log *lg,
                      struct hs_error *err, int *rc)
{
    double act[MUS_COUNT];
    memcpy(act, base, sizeof act);
    act[MUS_FDS] = fds, act[MUS_FDP] = fdp;
    struct static_result sr;
    char what[96];
    snprintf(what, sizeof what, "FDS %.1f%% FDP %.1f%%", 100 * fds, 100 * fdp);
    *rc = palmar_case_solve(m, env, act, q, seed, lg, &sr, what, err);
    memcpy(q, sr.q_rad, sizeof sr.q_rad);
    return sr.grip_N;
}

/* FDS up to its bound, then FDP: the least activation that gives the index's normal force N. */
static int recruit(const struct hand_model *m, const struct environment *env, const double base[MUS_COUNT],
                   const double q_open[DOF_COUNT], double N, double bound, const struct solve_log *seed,
                   struct solve_log *lg, struct recruit *out, struct hs_error *err)
{
    int rc = HS_OK;
    double q[DOF_COUNT];
    memcpy(q, q_open, sizeof q);
    double fmax = grip_at(m, env, base, bound, 0, q, seed, lg, err, &rc);
    if (rc) return rc;
    int use_fdp = fmax < N;
    double lo = 0, hi = bound, fds = bound, fdp = 0;
    if (use_fdp) {
        double full = grip_at(m, env, base, bound, bound, q, seed, lg, err, &rc);
        if (rc) return rc;
        if (full < N) {
            out->fds = out->fdp = bound, out->force_N = full, out->feasible = 0;
            memcpy(out->q_rad, q, sizeof q);
            return HS_OK;
        }
    }
    /* bisection on the one activation being recruited; the grip grows with it */
    for (int it = 0; it < 40; it++) {
        double mid = 0.5 * (lo + hi);
        memcpy(q, q_open, sizeof q);
        double f = use_fdp ? grip_at(m, env, base, bound, mid, q, seed, lg, err, &rc)
                           : grip_at(m, env, base, mid, 0, q, seed, lg, err, &rc);
        if (rc) return rc;
        if (f >= N) hi = mid;
        else lo = mid;
        if (hi - lo < 1e-4) break;
    }
    if (use_fdp) fdp = hi;
    else fds = hi;
    memcpy(q, q_open, sizeof q);
    out->force_N = grip_at(m, env, base, fds, fdp, q, seed, lg, err, &rc);
    out->fds = fds, out->fdp = fdp, out->feasible = out->force_N >= N * (1 - 1e-3);
    memcpy(out->q_rad, q, sizeof q);
    return rc;
}

static int read_setup(const struct scene *sc, struct palmar_setup *ps, struct hs_error *err)
{
    int r;
    /* the cylinder's length and height are its own keys (object.length_cm, object.z_cm), which both
     * palmar experiments read; the root keys that once duplicated them are refused with the fix */
    static const char *const gone[2][2] = {{"object_length_cm", "length_cm"}, {"object_z_cm", "z_cm"}};
    for (int i = 0; i < 2; i++) {
        const void *g = scene_group(sc, NULL, gone[i][0]);
        if (g)
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(g), gone[i][0],
                           "no longer read: the cylinder's own object.%s is (write object = { %s = ...; })", gone[i][1],
                           gone[i][1]);
    }
    /* the thumb openers: by default the opening criterion's levels (scenes/palmar_dynamic.cfg says how
     * they were found: the lowest equal EPB and APB levels that start every Table 6 cylinder at least
     * 0.5 cm clear of the opened thumb) */
    if ((r = scene_num(sc, NULL, "thumb_epb_act", THUMB_OPEN_ACT, 0, 1, 0, &ps->tp.epb, err))) return r;
    return scene_num(sc, NULL, "thumb_apb_act", THUMB_OPEN_ACT, 0, 1, 0, &ps->tp.apb, err);
}

/* A case of either experiment: its keys, hand, object and bound (ei: also EI's activation). */
static int read_case(const struct exp_inputs *in, int c, int with_ei, struct palmar_case *k, struct hs_error *err)
{
    static const char *const fixed_extra[] = {"act_max", NULL}, *const dynamic_extra[] = {"act_max", "ei_act", NULL};
    const struct scene *sc = in->sc;
    const void *cg = sc->case_setting[c];
    int r = check_case_keys(in, c, with_ei ? dynamic_extra : fixed_extra, err);
    if (r) return r;
    snprintf(k->name, sizeof k->name, "%s", sc->case_name[c]);
    k->sc = sc, k->index = c;
    k->m = in->case_hand[c];
    k->env = in->case_object[c];
    if ((r = scene_num(sc, cg, "act_max", 1, 0.01, 1, 0, &k->act_max, err))) return r;
    k->ei_act = 0;
    if (with_ei && (r = scene_num(sc, cg, "ei_act", 0, 0, 1, 0, &k->ei_act, err))) return r;
    return HS_OK;
}

/* The palmar_fixed answer for the case's cylinder obj (its diameter, mass, length, height z_cm and
 * pads; fixed, wherever obj starts): placement, then recruitment. seed: the nearest converged case's
 * log (NULL: none); lg: this case's. */
static int fixed_case(const struct hand_model *m, const struct palmar_setup *ps, const struct environment *obj,
                      double bound, const struct solve_log *seed, struct solve_log *lg, struct recruit *out,
                      struct environment *env_out, struct hs_error *err)
{
    double q_open[DOF_COUNT];
    int r = open_posture(m, &ps->tp, 0, NULL, NULL, q_open, lg, err);
    if (r) return r;
    struct environment env = *obj;
    env.kind = ENV_FIXED_CYLINDER;
    const double diameter_m = 2 * obj->radius_m, mass_kg = obj->mass_kg;
    /* initial guess: against the web, a radius palmar of the palm and distal of the web line */
    if ((r = place_object(m, q_open, &env, 0.085 + 0.5 * diameter_m, 0.012 + 0.5 * diameter_m, err))) return r;
    double base[MUS_COUNT] = {0};
    base[MUS_EPB] = ps->tp.epb, base[MUS_APB] = ps->tp.apb;
    r = recruit(m, &env, base, q_open, required_force_N(mass_kg, m->friction.mu_pad), bound, seed, lg, out, err);
    if (r) return r;
    double q[DOF_COUNT];
    memcpy(q, q_open, sizeof q);
    out->passive_N = grip_at(m, &env, base, 0, 0, q, seed, lg, err, &r);
    if (r) return r;
    if (env_out) *env_out = env;
    return HS_OK;
}

/* The cases solved so far, for the nearest converged one (the same cylinder first: its placement,
 * hence its contacts, are the same; then the nearest in diameter, mass and bound). */
#define MAX_DONE 64
#define NOTE_SIZE 4096
struct done_case {
    double diameter_m, mass_kg, bound;
    struct solve_log lg;
};
/* One run's working memory (on the heap: the solves' logs are large): the table's note and the cases
 * solved so far, which later cases continue from. */
struct palmar_work {
    char note[NOTE_SIZE];
    struct done_case done[MAX_DONE];
};

static const struct solve_log *nearest_converged(const struct done_case *done, int ndone, double diameter_m,
                                                 double mass_kg, double bound)
{
    const struct solve_log *best = NULL;
    double best_d = INFINITY;
    for (int i = 0; i < ndone; i++) {
        if (!done[i].lg.converged || !done[i].lg.have_warm) continue;
        double d = 100 * fabs(done[i].diameter_m - diameter_m) / 0.5 + fabs(done[i].mass_kg - mass_kg) / 0.3 +
                   fabs(done[i].bound - bound) / 0.3; /* per 5 mm, 0.3 kg, 30% */
        if (d < best_d) best_d = d, best = &done[i].lg;
    }
    return best;
}

/* fixed_case for the cylinder env (its diameter and mass), by continuation from the nearest converged
 * case solved before it; the solved case joins done[*ndone] for the ones after it. */
/* A case's numerical failure names the case (the solves below do not know it): "case NAME: ...". */
static int case_failed(const char *experiment, const char *case_name, int r, struct hs_error *err)
{
    if (r == HS_ENUMERIC && err && strncmp(err->msg, experiment, strlen(experiment)) != 0) {
        char msg[sizeof err->msg + 200];
        snprintf(msg, sizeof msg, "%s case %s: %s", experiment, case_name, err->msg);
        size_t n = strlen(msg);
        if (n >= sizeof err->msg) n = sizeof err->msg - 1;
        memcpy(err->msg, msg, n);
        err->msg[n] = 0;
    }
    return r;
}

static int fixed_case_continued(struct done_case *done, int *ndone, const struct hand_model *m,
                                const struct palmar_setup *ps, const struct environment *env, double bound,
                                struct solve_log *lg, struct recruit *rec, struct environment *env_out,
                                struct hs_error *err)
{
    palmar_log_begin(lg);
    const double dia = 2 * env->radius_m, mass = env->mass_kg;
    const struct solve_log *seed = nearest_converged(done, *ndone, dia, mass, bound);
    int r = fixed_case(m, ps, env, bound, seed, lg, rec, env_out, err);
    if (!r && *ndone < MAX_DONE) done[(*ndone)++] = (struct done_case){dia, mass, bound, *lg};
    return r;
}

/* A case whose static solves did not all converge: said on stderr, and in the table's note. */
static void note_unconverged(const struct run_ctx *rc, const char *experiment, const char *cn,
                             const struct solve_log *lg, char *note, size_t n)
{
    fprintf(stderr,
            "handsim: note: %s case %s: a static solve did not converge (residual %.3g N m at %s), even by "
            "continuation from the nearest converged case; its figures are reported with converged = 0\n",
            experiment, cn, lg->residual_Nm, lg->where);
    size_t len = strlen(note);
    if (len + 1 < n)
        snprintf(note + len, n - len, " Not converged: case %s (residual %.3g N m at %s).", cn, lg->residual_Nm,
                 lg->where);
    (void)rc;
}

int exp_palmar_fixed_read(const struct exp_inputs *in, struct exp_palmar_fixed_spec *spec, struct hs_error *err)
{
    static const char *const extra[] = {"thumb_epb_act", "thumb_apb_act", "object_length_cm", "object_z_cm",
                                        NULL}; /* the last two: refused by read_setup with their fix */
    const struct scene *sc = in->sc;
    int r = check_root_keys(in, extra, err);
    if (r || (r = read_setup(sc, &spec->ps, err))) return r;
    spec->ncases = sc->ncases;
    for (int c = 0; c < sc->ncases; c++) {
        struct palmar_case *k = &spec->c[c];
        if ((r = read_case(in, c, 0, k, err))) return r;
        if (!(k->env.radius_m > 0) || !(k->env.mass_kg > 0))
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(sc->case_setting[c]), "object",
                           "case %s needs object = { diameter_cm; mass_kg; }", k->name);
    }
    return HS_OK;
}

int exp_palmar_fixed_run(const struct exp_palmar_fixed_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    const struct palmar_setup *ps = &spec->ps;
    const char *title = rc->com->title;
    struct palmar_work *w = malloc(sizeof *w);
    if (!w) return hs_fail(err, HS_EINTERNAL, "", 0, "", "palmar_fixed: out of memory");
    char *note = w->note;
    struct done_case *done = w->done;
    int r = HS_OK;
    snprintf(note, NOTE_SIZE,
             "Cylinder fixed against the thumb's proximal phalanx and the web space; FDS recruited, then FDP only if "
             "FDS at its bound is not enough, until the index finger's normal force reaches N = 1.4 m g / (4 mu) "
             "(Eq. 6). FDS, FDP in %%; force = the index's total normal force (N); feasible = reached within the "
             "bound; passive_force = the index's normal force with FDS and FDP off, the relaxed finger resting on the "
             "placed cylinder (N: the part of the hold the passive moments give); converged = every static solve of "
             "the case balanced to 1e-6 N m (by continuation from the "
             "nearest converged case where a plain solve stalled); residual = the largest moment left (N m). A case "
             "with converged = 0 is reported, not to be trusted.");
    out_set_table_text(rc->out, title, note);
    int ndone = 0;
    for (int c = 0; c < spec->ncases && !r; c++) {
        const struct palmar_case *k = &spec->c[c];
        const char *cn = k->name;
        if (!run_wants(rc, cn)) continue;
        const struct hand_model *m = k->m;
        struct environment env = k->env;
        const double bound = k->act_max;
        struct recruit rec;
        struct solve_log lg;
        const int rf = case_failed("palmar_fixed", cn,
                                   fixed_case_continued(done, &ndone, m, ps, &env, bound, &lg, &rec, &env, err), err);
        if (rf) { /* a case the model cannot solve is lost (lost.h); the others go on */
            r = case_lost_noted(rc, cn, rf, note, NOTE_SIZE, err);
            continue;
        }
        if (!lg.converged) {
            note_unconverged(rc, "palmar_fixed", cn, &lg, note, NOTE_SIZE);
            out_set_table_text(rc->out, title, note);
        }
        if (!r) r = report(rc, cn, "FDS", 100 * rec.fds, "pct", err);
        if (!r) r = report(rc, cn, "FDP", 100 * rec.fdp, "pct", err);
        if (!r) r = report(rc, cn, "feasible", rec.feasible, "bool", err);
        if (!r) r = report(rc, cn, "force", rec.force_N, "N", err);
        if (!r) r = report(rc, cn, "passive_force", rec.passive_N, "N", err);
        if (!r) r = report(rc, cn, "converged", lg.converged, "bool", err);
        if (!r) r = report(rc, cn, "residual", lg.residual_Nm, "N m", err);
        if (!r)
            r = run_still(rc, m, &env, rec.q_rad,
                          (const double[MUS_COUNT]){
                              [MUS_FDS] = rec.fds, [MUS_FDP] = rec.fdp, [MUS_EPB] = ps->tp.epb, [MUS_APB] = ps->tp.apb},
                          cn, err);
    }
    free(w);
    return r;
}

/* ---- palmar_dynamic ---------------------------------------------------------------------- */

struct grasp_sched {
    double fds, fdp, ei;
    struct thumb_pose tp;
    double rest_speed_m_s;
    double settle_s;  /* the last time the object moved faster than the rest speed */
    const char *name; /* the case */
};

static void grasp_schedule(void *ctx, double t, double alpha[MUS_COUNT])
{
    const struct grasp_sched *g = ctx;
    (void)t;
    alpha[MUS_EPB] = g->tp.epb, alpha[MUS_APB] = g->tp.apb;
    alpha[MUS_EI] = 0;
    alpha[MUS_FDS] = g->fds, alpha[MUS_FDP] = g->fdp;
}

static int grasp_watch(void *ctx, const struct sim *sim)
{
    struct grasp_sched *g = ctx;
    if (hypot(sim->s.obj.vel_m_s[0], sim->s.obj.vel_m_s[1]) > g->rest_speed_m_s) g->settle_s = sim->s.t_s;
    return 0;
}

int exp_palmar_dynamic_read(const struct exp_inputs *in, struct exp_palmar_dynamic_spec *spec, struct hs_error *err)
{
    static const char *const extra[] = {"thumb_epb_act", "thumb_apb_act",   "object_length_cm",
                                        "object_z_cm",   "rest_speed_cm_s", NULL};
    const struct scene *sc = in->sc;
    int r = check_root_keys(in, extra, err);
    if (r || (r = read_setup(sc, &spec->ps, err))) return r;
    double rest_speed_cm_s;
    if ((r = scene_num(sc, NULL, "rest_speed_cm_s", 0.5, 0.001, 100, 0, &rest_speed_cm_s, err))) return r;
    spec->rest_speed_m_s = 0.01 * rest_speed_cm_s;
    spec->duration_s = scene_duration_or(in, 2.0);
    spec->ncases = sc->ncases;
    for (int c = 0; c < sc->ncases; c++) {
        struct palmar_case *k = &spec->c[c];
        if ((r = read_case(in, c, 1, k, err))) return r;
        if (k->env.kind != ENV_FREE_CYLINDER)
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(sc->case_setting[c]), "object.kind",
                           "palmar_dynamic needs a free_cylinder");
        if ((r = exp_check_outside_palm(sc, c, k->m, &k->env, err))) return r;
    }
    /* every case's grasp runs duration_s */
    return check_duration(in, NULL, spec->duration_s, err);
}

/* The grasp at the scene's step; where it went numerically wrong after its start (sim.c: a rate or pad force ran
 * away, a pad pushed past its fitted depth within a step: at 1 ms the step was the cause in the registry draws'
 * losses, docs/uncertainty.md), again at half the step, twice at most. On HS_OK *sim is the end (caller frees). */
static int grasp_refined(const struct run_ctx *rc, const struct hand_model *m, const struct environment *env,
                         const double q[DOF_COUNT], const double a0[MUS_COUNT], double duration_s, struct sim *sim,
                         struct grasp_sched *g, char *note, struct hs_error *err)
{
    struct exp_common com = *rc->com;
    struct run_ctx fine = *rc;
    fine.com = &com;
    const struct grasp_sched g0 = *g;
    for (int halvings = 0;; halvings++) {
        int r = sim_init(sim, m, env, q, a0, err);
        if (r) return r;
        *g = g0;
        char traj[80]; /* a finer attempt's trajectory beside the one that ran away (one per name and run) */
        snprintf(traj, sizeof traj, "%s%s", g->name, halvings ? (halvings > 1 ? "_quarter_step" : "_half_step") : "");
        r = run_dynamic(&fine, sim, traj, duration_s, grasp_schedule, g, grasp_watch, 1, err);
        const int step_cause = strstr(err->msg, "smaller time step") || strstr(err->msg, " deep into the ");
        if (!(r == HS_ENUMERIC && sim->s.t_s > 0 && step_cause && halvings < 2)) {
            size_t len = strlen(note);
            if (!r && halvings && len + 1 < NOTE_SIZE)
                snprintf(note + len, NOTE_SIZE - len, " Case %s at a %g ms step (at %g ms it went wrong).", g->name,
                         1e3 * com.dt_s, 2e3 * com.dt_s);
            if (r) sim_free(sim);
            return r;
        }
        sim_free(sim);
        com.dt_s /= 2;
        memset(err, 0, sizeof *err);
    }
}

/* One case of palmar_dynamic: its palmar_fixed activations, the opened hand, the grasp; its figures. */
static int grasp_case(const struct exp_palmar_dynamic_spec *spec, const struct run_ctx *rc, const struct palmar_case *k,
                      struct palmar_work *w, int *ndone, struct hs_error *err)
{
    const struct palmar_setup *ps = &spec->ps;
    const char *cn = k->name;
    int r;
    const struct hand_model *m = k->m;
    struct environment env = k->env;
    const double bound = k->act_max, ei = k->ei_act;
    struct recruit rec;
    struct solve_log lg;
    if ((r = case_failed("palmar_dynamic", cn,
                         fixed_case_continued(w->done, ndone, m, ps, &env, bound, &lg, &rec, NULL, err), err)))
        return r;
    double q_open[DOF_COUNT], q_free[DOF_COUNT];
    /* the opened hand without the object, for the opening criterion's clearance */
    if ((r = case_failed("palmar_dynamic", cn, open_posture(m, &ps->tp, ei, NULL, NULL, q_free, &lg, err), err)))
        return r;
    const double clearance_m = thumb_clearance_m(m, q_free, &env);
    if ((r = case_failed("palmar_dynamic", cn, open_posture(m, &ps->tp, ei, &env, k, q_open, &lg, err), err))) return r;
    if (!lg.converged) {
        note_unconverged(rc, "palmar_dynamic", cn, &lg, w->note, NOTE_SIZE);
        out_set_table_text(rc->out, rc->com->title, w->note);
    }
    double a0[MUS_COUNT] = {0};
    a0[MUS_EPB] = ps->tp.epb, a0[MUS_APB] = ps->tp.apb, a0[MUS_EI] = ei;
    struct sim sim;
    struct grasp_sched g = {rec.fds, rec.fdp, ei, ps->tp, spec->rest_speed_m_s, 0, cn};
    r = grasp_refined(rc, m, &env, q_open, a0, spec->duration_s, &sim, &g, w->note, err);
    if (strstr(w->note, " ms step (at ")) out_set_table_text(rc->out, rc->com->title, w->note);
    double settle = g.settle_s;
    if (r) return r;
    const struct hand_state *s = &sim.s;
    double v = hypot(s->obj.vel_m_s[0], s->obj.vel_m_s[1]);
    int index_more_than_tip = s->pad_normal_N[PAD_IPP] > 0 || s->pad_normal_N[PAD_IMP] > 0;
    int thumb_side = s->pad_normal_N[PAD_WEB] > 0 || s->pad_normal_N[PAD_TPP] > 0 || s->pad_normal_N[PAD_TDP] > 0;
    int success = v <= spec->rest_speed_m_s && index_more_than_tip && thumb_side;
    /* residual moment about the object's axis: sum of (x - c) x (-F_pad), z component */
    double Mz = 0;
    for (int p = 0; p < PAD_COUNT; p++) {
        if (!(s->pad_normal_N[p] > 0)) continue;
        double rx = s->pad_point_m[p][0] - s->obj.centre_m[0], ry = s->pad_point_m[p][1] - s->obj.centre_m[1];
        Mz += rx * (-s->pad_force_N[p][1]) - ry * (-s->pad_force_N[p][0]);
    }
    if (!r) r = report(rc, cn, "success", success, "bool", err);
    if (!r) r = report(rc, cn, "FDS", 100 * rec.fds, "pct", err);
    if (!r) r = report(rc, cn, "FDP", 100 * rec.fdp, "pct", err);
    if (!r) r = report(rc, cn, "X", 100 * s->obj.centre_m[0], "cm", err);
    if (!r) r = report(rc, cn, "Y", 100 * s->obj.centre_m[1], "cm", err);
    if (!r) r = report(rc, cn, "grip", sim_index_grip_N(s), "N", err);
    if (!r) r = report(rc, cn, "residual_moment", 100 * Mz, "N cm", err);
    if (!r) r = report(rc, cn, "settle_time", settle, "s", err);
    if (!r) r = report(rc, cn, "thumb_clearance", 100 * clearance_m, "cm", err);
    if (!r) r = report(rc, cn, "converged", lg.converged, "bool", err);
    sim_free(&sim);
    return r;
}

int exp_palmar_dynamic_run(const struct exp_palmar_dynamic_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    const char *title = rc->com->title;
    struct palmar_work *w = malloc(sizeof *w);
    if (!w) return hs_fail(err, HS_EINTERNAL, "", 0, "", "palmar_dynamic: out of memory");
    char *note = w->note;
    int r = HS_OK;
    snprintf(note, NOTE_SIZE,
             "The cylinder stands on the table (friction 0.5) at its initial position; thumb extended and abducted, "
             "finger opened by EI (where the opened hand would overlap the cylinder it rests against it: the same "
             "static balance with the cylinder as an obstacle); at t = 0 FDS and FDP step to the palmar_fixed "
             "activations for that cylinder. FDS, FDP = those activations (pct); success = at the end the object is at "
             "rest and held by the index finger "
             "(more than its distal pad) and by the thumb or the web space; X, Y = final centre (cm); grip = the "
             "index's total normal force (N); residual_moment = net moment of the contact forces about the object's "
             "axis (N cm); settle_time = when the object comes to rest (s); converged = the static solves the case "
             "starts from (its palmar_fixed activations, the opened hand) all balanced; thumb_clearance = how far the "
             "cylinder's start is from the opened thumb (its proximal and distal pads and the web line; cm, negative: "
             "overlapping): the opening levels are the lowest at which it is at least 0.5 cm in every case.");
    out_set_table_text(rc->out, title, note);
    int ndone = 0;
    for (int c = 0; c < spec->ncases && !r; c++) {
        if (!run_wants(rc, spec->c[c].name)) continue;
        /* a case the model cannot compute is lost (lost.h); the others go on */
        r = case_lost_noted(rc, spec->c[c].name, grasp_case(spec, rc, &spec->c[c], w, &ndone, err), w->note, NOTE_SIZE,
                            err);
    }
    free(w);
    return r;
}
