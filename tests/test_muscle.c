/* test_muscle.c: the muscle data files (the muscles/ tables) and what the model derives from them: the
 * parameters each row gives, the thenar_jacobson1992 set's derivation, the sign of the geometric muscles'
 * moments at the 0 posture (frames as fixed by the integrator, see muscles/geometric.tsv) and their arms
 * over the joints' ranges, and the hand-size rule. The muscle-tendon law itself (src/laws/muscle.c) is
 * tested in test_muscle_law.c. Run from the repository root (make runs it there). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "hand.h"
#include "model.h"
#include "kin.h"
#include "muscle.h"
#include "path.h"
#include "table.h"

static void assert_close(double got, double want, double rel_tol, const char *what)
{
    double tol = rel_tol * fmax(fabs(want), 1e-300);
    if (!(fabs(got - want) <= tol)) {
        print_error("%s: got %.12g, want %.12g (rel tol %g)\n", what, got, want, rel_tol);
        fail();
    }
}

/* ---- data files ---- */

static struct table *load(const char *name)
{
    char path[256];
    struct table *t = NULL;
    struct hs_error err = {0};
    const char *prefix[] = {"", "../../"}; /* repository root, or build/tests */
    for (int i = 0; i < 2 && !t; i++) {
        snprintf(path, sizeof path, "%smuscles/%s", prefix[i], name);
        if (table_load(path, &t, &err) != HS_OK) t = NULL;
    }
    if (!t) {
        print_error("cannot load muscles/%s: %s\n", name, err.msg);
        fail();
    }
    return t;
}

static double num(const struct table *t, int row, const char *col)
{
    struct hs_error err = {0};
    int c = table_col(t, col, &err);
    assert_true(c >= 0);
    double v = NAN;
    assert_int_equal(table_double(t, row, c, &v, &err), HS_OK);
    return v;
}

static void test_data_files_derive(void **state)
{
    (void)state;
    struct table *m = load("muscles.tsv"), *t = load("tendons.tsv"), *ma = load("moment_arms.tsv");
    struct hs_error err = {0};
    int mabbr = table_col(m, "abbr", &err), tabbr = table_col(t, "abbr", &err);
    assert_int_equal(m->nrows, MUS_COUNT);
    assert_int_equal(t->nrows, MUS_COUNT);
    assert_int_equal(ma->nrows, MUS_COUNT - 3); /* the geometric muscles have no row */
    for (int i = 0; i < MUS_COUNT; i++) {
        assert_string_equal(table_cell(m, i, mabbr), hs_muscle_abbr[i]); /* enum order */
        int j = table_find(t, tabbr, hs_muscle_abbr[i]);
        assert_true(j >= 0);
        struct muscle_params p = {0};
        p.F0_N = num(m, i, "F0_N");
        p.Fiso_N = num(m, i, "Fiso_N");
        p.a_per_s = num(m, i, "a_per_s");
        p.b_per_m_s = num(m, i, "b_per_cm_s") * 100.0; /* 1/(cm s) -> 1/(m s) */
        p.C_s_per_m = num(m, i, "C_s_per_cm") * 100.0; /* s/cm -> s/m */
        p.firing_period_s = num(m, i, "firing_period_s");
        p.activation_tau_s = num(m, i, "activation_tau_s");
        p.tendon_slack_m = num(t, j, "tendon_slack_cm") / 100.0;
        p.tendon_strain = num(t, j, "tendon_strain");
        assert_int_equal(muscle_params_derive(&p), 0);
        assert_true(p.Fiso_N < p.F0_N); /* docs/model.md, "Muscle-tendon units": ascending limb at 0 deg */
        assert_close(muscle_force_static(&p, 1.0, p.e0_m, NULL), p.Fiso_N, 1e-12, "calibration");
        if (i == MUS_FDS) { /* the one row converted by hand above */
            assert_close(p.Km_N_per_m, 607.104, 1e-12, "FDS Km from file");
            assert_close(p.Kt_N_per_m, 6455.08337816, 1e-9, "FDS Kt from file");
        }
        assert_close(p.firing_period_s, 0.080, 0.0, "T_F");
        assert_close(p.activation_tau_s, 0.033, 0.0, "tau");
    }
    table_free(m);
    table_free(t);
    table_free(ma);
}

/* ---- geometric muscles: moment signs at the 0 posture ---- */

typedef struct {
    double x, y, z;
} v3;
static v3 v(double x, double y, double z)
{
    v3 r = {x, y, z};
    return r;
}
static v3 add(v3 a, v3 b) { return v(a.x + b.x, a.y + b.y, a.z + b.z); }
static v3 sub(v3 a, v3 b) { return v(a.x - b.x, a.y - b.y, a.z - b.z); }
static v3 scl(v3 a, double s) { return v(a.x * s, a.y * s, a.z * s); }
static double dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static v3 cross(v3 a, v3 b) { return v(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
static v3 unit(v3 a) { return scl(a, 1.0 / sqrt(dot(a, a))); }
static double len(v3 a) { return sqrt(dot(a, a)); }
/* rotate p about the axis u (unit) through c by angle t (Rodrigues) */
static v3 rot(v3 p, v3 c, v3 u, double t)
{
    v3 r = sub(p, c);
    v3 out = add(add(scl(r, cos(t)), scl(cross(u, r), sin(t))), scl(u, dot(u, r) * (1.0 - cos(t))));
    return add(c, out);
}

struct frames {
    v3 cmc, mp, mcp, el, ep, f;
};

/* The 0 posture (cm): thumb CMC (2.5, 1.5, 3.0), e_long ~ (0.72, 0.60, 0.34), e_pad ~ (0.26, 0.22,
 * -0.94) made orthogonal to e_long, f = e_long x e_pad; MP = CMC + 4.77 e_long; index MCP (9.1, 0, 2),
 * index_PP frame = palm axes. */
static struct frames zero_posture(void)
{
    struct frames F;
    F.cmc = v(2.5, 1.5, 3.0);
    F.el = unit(v(0.72, 0.60, 0.34));
    v3 ep = v(0.26, 0.22, -0.94);
    F.ep = unit(sub(ep, scl(F.el, dot(ep, F.el))));
    F.f = cross(F.el, F.ep);
    F.mp = add(F.cmc, scl(F.el, 4.77));
    F.mcp = v(9.1, 0.0, 2.0);
    return F;
}

static v3 point(const struct frames *F, const char *body, v3 p)
{
    if (strcmp(body, "palm") == 0) return p;
    if (strcmp(body, "index_PP") == 0) return add(F->mcp, p);
    v3 base = strcmp(body, "thumb_MC") == 0 ? F->cmc : strcmp(body, "thumb_PP") == 0 ? F->mp : v(NAN, NAN, NAN);
    return add(base, add(scl(F->el, p.x), add(scl(F->ep, p.y), scl(F->f, p.z))));
}

/* Moment per unit tension about a DoF axis u through joint c, of a muscle pulling the distal point
 * d toward the proximal point o; and the same from the length, -dL/dtheta (rotating d). */
static double moment(v3 o, v3 d, v3 c, v3 u) { return dot(cross(sub(d, c), unit(sub(o, d))), u); }
static double moment_from_length(v3 o, v3 d, v3 c, v3 u)
{
    double h = 1e-6;
    return -(len(sub(o, rot(d, c, u, h))) - len(sub(o, rot(d, c, u, -h)))) / (2.0 * h);
}

static void test_geometric_attachment_signs(void **state)
{
    (void)state;
    struct table *g = load("geometric.tsv");
    struct hs_error err = {0};
    int cabbr = table_col(g, "abbr", &err), cob = table_col(g, "origin_body", &err);
    int cib = table_col(g, "insertion_body", &err);
    struct frames F = zero_posture();
    assert_true(fabs(dot(F.f, v(-0.64, 0.77, 0.0)) - 1.0) < 0.01); /* f as the integrator states */
    assert_int_equal(g->nrows, 3);
    for (int i = 0; i < g->nrows; i++) {
        const char *abbr = table_cell(g, i, cabbr);
        v3 o = point(&F, table_cell(g, i, cob),
                     v(num(g, i, "origin_x_cm"), num(g, i, "origin_y_cm"), num(g, i, "origin_z_cm")));
        v3 d = point(&F, table_cell(g, i, cib),
                     v(num(g, i, "insertion_x_cm"), num(g, i, "insertion_y_cm"), num(g, i, "insertion_z_cm")));
        assert_true(isfinite(o.x) && isfinite(d.x));
        assert_true(len(sub(o, d)) > 1.0); /* a muscle, not a point */
        if (strcmp(abbr, "AdPo") == 0 || strcmp(abbr, "AdPt") == 0) {
            assert_string_equal(table_cell(g, i, cib), "thumb_PP");
            double add_cmc = moment(o, d, F.cmc, F.ep); /* CMC adduction axis: e_pad */
            double flex_mp = moment(o, d, F.mp, F.f);   /* MP flexion axis: f */
            print_message("%s: line %.2f cm, CMC add %.3f cm, CMC flex %.3f cm, MP flex %.3f cm\n", abbr,
                          len(sub(o, d)), add_cmc, moment(o, d, F.cmc, F.f), flex_mp);
            /* Published roles (Smutz et al., J Biomech 31:565, 1998, tendon excursion in 7 cadaver hands):
             * "the adductor pollicis was a major flexor as well as an adductor" at the CMC. So: both arms
             * positive, flexion the larger, and larger than that of the pure flexor FPL (0.83 cm at CMC
             * flexion, the paper's Table 3); its MP flexion arm of the order of the short flexor's (FPB,
             * 1.0 cm in Table 3): 0.3 to 1.5 cm. */
            double flex_cmc = moment(o, d, F.cmc, F.f);
            assert_true(add_cmc > 0.1);
            assert_true(flex_cmc > add_cmc);
            assert_true(flex_cmc > 0.83 && flex_cmc < 4.0);
            assert_true(flex_mp > 0.3 && flex_mp < 1.5);
            assert_close(add_cmc, moment_from_length(o, d, F.cmc, F.ep), 1e-6, "CMC add = -dL/dtheta");
            assert_close(flex_mp, moment_from_length(o, d, F.mp, F.f), 1e-6, "MP flex = -dL/dtheta");
        } else {
            assert_string_equal(abbr, "DI1t");
            assert_string_equal(table_cell(g, i, cib), "index_PP");
            v3 y_pp = v(0, 1, 0), z_pp = v(0, 0, 1); /* MCP adduction about +y, flexion about +z */
            double add_mcp = moment(o, d, F.mcp, y_pp);
            print_message("DI1t: line %.2f cm, MCP add %.3f cm, MCP flex %.3f cm\n", len(sub(o, d)), add_mcp,
                          moment(o, d, F.mcp, z_pp));
            /* The two heads of the first dorsal interosseous insert together on the radial base of the
             * proximal phalanx and the hood, so DI1t's MCP arms should be of the order of the parallel
             * head's in the paper's Table 3 (DI1p: ab/adduction -0.61 cm, flexion 0.37 cm): abduction
             * 0.4 to 1.2 cm, flexion 0 to 0.8 cm. */
            double flex_mcp = moment(o, d, F.mcp, z_pp);
            assert_true(add_mcp < -0.4 && add_mcp > -1.2); /* abduction, toward +Z (radial) */
            assert_true(flex_mcp > 0.0 && flex_mcp < 0.8);
            assert_close(add_mcp, moment_from_length(o, d, F.mcp, y_pp), 1e-6, "MCP add = -dL/dtheta");
            /* the convention itself: +adduction (about +y) moves the fingertip toward -Z */
            assert_true(rot(v(14.0, 0, 2.0), F.mcp, y_pp, 0.1).z < 2.0);
        }
    }
    /* and for the thumb: +adduction (about e_pad) moves the tip toward -f, +flexion (about f) toward e_pad */
    v3 tip = add(F.cmc, scl(F.el, 10.0));
    assert_true(dot(sub(rot(tip, F.cmc, F.ep, 0.1), tip), F.f) < 0.0);
    assert_true(dot(sub(rot(tip, F.cmc, F.f, 0.1), tip), F.ep) > 0.0);
    table_free(g);
}


static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The thenar_jacobson1992 set's b and C follow from the tables as its header derives them: k = the
 * median over the Lieber-length units of (1/(b T_F)) / L_fo (muscles.tsv, tendons.tsv), then
 * b = 1/(k L_fo T_F) with the set's fibre lengths and C = b/75. A changed table or a mistyped cell
 * fails here. Then the model loaded with the set carries those b and C for FPB and APB only, and
 * their excess length at 0 deg follows (e0 = F_iso (1/Km + 1/Kt), Km = F0 b T_F). */
static void test_thenar_set_derivation(void **state)
{
    (void)state;
    struct table *m = load("muscles.tsv"), *t = load("tendons.tsv"), *set = load("muscle_sets/thenar_jacobson1992.tsv");
    struct hs_error err = {0};
    int cabbr = table_col(m, "abbr", &err), csrc = table_col(m, "length_src", &err), tabbr = table_col(t, "abbr", &err);
    double k[MUS_COUNT];
    int nk = 0;
    for (int i = 0; i < m->nrows; i++) {
        if (strcmp(table_cell(m, i, csrc), "lieber") != 0) continue;
        int j = table_find(t, tabbr, table_cell(m, i, cabbr));
        assert_true(j >= 0);
        double range_cm = 1 / (num(m, i, "b_per_cm_s") * num(m, i, "firing_period_s"));
        k[nk++] = range_cm / num(t, j, "fibre_length_cm");
    }
    assert_int_equal(nk, 7); /* FDP FDS EI EDC FPL EPL APL */
    qsort(k, (size_t)nk, sizeof *k, cmp_d);
    const double kmed = k[nk / 2];
    assert_float_equal(kmed, 1.606, 0.001); /* the header's figure */
    int sabbr = table_col(set, "abbr", &err);
    assert_int_equal(set->nrows, 2);
    for (int r = 0; r < set->nrows; r++) {
        const char *abbr = table_cell(set, r, sabbr);
        assert_true(strcmp(abbr, "FPB") == 0 || strcmp(abbr, "APB") == 0);
        double b = 1 / (kmed * num(set, r, "fibre_length_cm") * 0.080);
        assert_float_equal(num(set, r, "b_per_cm_s"), b, 0.0006);
        assert_float_equal(num(set, r, "C_s_per_cm"), num(set, r, "b_per_cm_s") / 75, 0.00006);
    }
    /* the model with the set, against the default */
    static struct hand_model a, d;
    struct model_spec sp;
    model_spec_default(&sp);
    snprintf(sp.data_dir, sizeof sp.data_dir, "%s", access("muscles/muscles.tsv", R_OK) == 0 ? "." : "../..");
    assert_int_equal(model_load(&d, &sp, &err), HS_OK);
    sp.muscle_set = MUSCLE_SET_THENAR_JACOBSON1992;
    assert_int_equal(model_load(&a, &sp, &err), HS_OK);
    for (int u = 0; u < MUS_COUNT; u++) {
        const struct muscle_params *pa = &a.muscle[u], *pd = &d.muscle[u];
        if (u != MUS_FPB && u != MUS_APB) {
            assert_float_equal(pa->b_per_m_s, pd->b_per_m_s, 0);
            assert_float_equal(pa->C_s_per_m, pd->C_s_per_m, 0);
            continue;
        }
        int r = table_find(set, sabbr, hs_muscle_abbr[u]);
        assert_float_equal(pa->b_per_m_s, 100 * num(set, r, "b_per_cm_s"), 1e-9);
        double Km = pa->F0_N * pa->b_per_m_s * pa->firing_period_s,
               Kt = pa->F0_N / (pa->tendon_strain * pa->tendon_slack_m);
        assert_float_equal(pa->e0_m, pa->Fiso_N * (1 / Km + 1 / Kt), 1e-12);
        assert_true(pa->e0_m > 0.03 && pd->e0_m < 0.004); /* ~4 cm of working range against Table 2's 0.35 cm */
    }
    table_free(m);
    table_free(t);
    table_free(set);
}

/* The hand-size rule (docs/model.md, "Hand size"): along the digits by HL/19, across them by HB/9.
 * A hand scaled by s = 1.13 in length and breadth has every moment arm scaled by s, constant or of a
 * straight-line muscle, at the 0 posture and at a flexed one, a transfer's included; a hand 13 %
 * longer at the same breadth has the same constant and transfer arms (a moment arm is a distance
 * across the digit), and longer segments and tendons. */
static void hand_at(struct hand_model *m, double HL_m, double HB_m)
{
    struct model_spec sp;
    struct hs_error err = {0};
    model_spec_default(&sp);
    snprintf(sp.data_dir, sizeof sp.data_dir, "%s", access("muscles/muscles.tsv", R_OK) == 0 ? "." : "../..");
    sp.hand_length_m = HL_m, sp.hand_breadth_m = HB_m;
    sp.nsurgeries = 1;
    memset(&sp.surgery[0], 0, sizeof sp.surgery[0]);
    sp.surgery[0].kind = SURGERY_TRANSFER;
    sp.surgery[0].muscle = MUS_FDS;
    sp.surgery[0].set[DOF_PIP_FLEX] = 1;
    sp.surgery[0].arm_m[DOF_PIP_FLEX] = 0.003; /* 0.3 cm, written for the reference hand */
    assert_int_equal(model_load(m, &sp, &err), HS_OK);
}

static void arms_at(const struct hand_model *m, double q_deg, double r[MUS_COUNT][DOF_COUNT])
{
    double q[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) q[d] = q_deg * HS_DEG;
    struct hand_pose p;
    static struct path_eval pe;
    kin_forward(m, q, &p);
    path_evaluate(m, &p, q, &pe);
    memcpy(r, pe.r_m, sizeof pe.r_m);
}

static void test_hand_size_rule(void **state)
{
    (void)state;
    static struct hand_model d, s, l;
    const double k = 1.13;
    hand_at(&d, 0.19, 0.09);
    hand_at(&s, 0.19 * k, 0.09 * k);
    hand_at(&l, 0.19 * k, 0.09);
    static const double postures_deg[2] = {0, 30};
    for (int i = 0; i < 2; i++) {
        static double rd[MUS_COUNT][DOF_COUNT], rs[MUS_COUNT][DOF_COUNT], rl[MUS_COUNT][DOF_COUNT];
        arms_at(&d, postures_deg[i], rd);
        arms_at(&s, postures_deg[i], rs);
        arms_at(&l, postures_deg[i], rl);
        for (int u = 0; u < MUS_COUNT; u++)
            for (int q = 0; q < DOF_COUNT; q++) {
                assert_float_equal(rs[u][q], k * rd[u][q], 1e-12);
                if (!d.geometric[u]) assert_float_equal(rl[u][q], rd[u][q], 1e-15);
            }
        assert_float_equal(rd[MUS_FDS][DOF_PIP_FLEX], 0.003, 1e-15);
        assert_float_equal(rs[MUS_FDS][DOF_PIP_FLEX], 0.003 * k, 1e-15);
    }
    for (int g = 0; g < SEG_COUNT; g++) {
        assert_float_equal(s.seg[g].length_m, k * d.seg[g].length_m, 1e-15);
        assert_float_equal(s.seg[g].radius_m, k * d.seg[g].radius_m, 1e-15);
        assert_float_equal(l.seg[g].radius_m, d.seg[g].radius_m, 1e-15);
    }
    for (int u = 0; u < MUS_COUNT; u++)
        assert_float_equal(l.muscle[u].tendon_slack_m, k * d.muscle[u].tendon_slack_m, 1e-15);
    assert_float_equal(s.shapes.lat_radius_m, k * d.shapes.lat_radius_m, 1e-15);
    assert_float_equal(l.shapes.lat_radius_m, d.shapes.lat_radius_m, 1e-15);
    assert_float_equal(l.shapes.web_palm_m[0], k * d.shapes.web_palm_m[0], 1e-15);
    assert_float_equal(l.shapes.web_palm_m[1], d.shapes.web_palm_m[1], 1e-15);
}

/* The three straight-line muscles over their joints' ranges of motion (joints.tsv rom), not only at 0 deg
 * (one DoF swept at a time, the others at 0): every moment arm path_evaluate gives is -dL/dtheta of the
 * line's length (central differences of path_line_length, an independent computation), and the roles
 * hold where the anatomy is clear. AdPo and AdPt flex the CMC over all of its flexion range and adduct
 * it over all of its adduction range (Smutz et al. 1998: "a major flexor as well as an adductor"), and
 * flex the MP; DI1t abducts the index MCP from 0 to 70 deg of MCP flexion. Beyond that (geometric.tsv
 * header) the straight lines reach the limit of their validity: as the MCP flexes, the proximal
 * phalanx's abduction axis turns toward DI1t's line of pull and its arm falls to zero near 79 deg, then
 * reverses by at most 0.25 cm at 90 deg; AdPt's MP arm does the same beyond 77 deg of MP flexion. The
 * reversal is an artefact of a line with no wrapping over the joint (the tendon of DI1t runs in the
 * extensor hood, held radial of the joint by the sagittal band); the test pins its size. */
static double line_arm(const struct hand_model *m, int u, int dof, double q_deg, double *fd)
{
    double q[DOF_COUNT] = {0}, h = 1e-6;
    struct hand_pose p;
    static struct path_eval pe;
    q[dof] = q_deg * HS_DEG;
    kin_forward(m, q, &p);
    path_evaluate(m, &p, q, &pe);
    double qp[DOF_COUNT] = {0}, qm[DOF_COUNT] = {0};
    qp[dof] = q[dof] + h, qm[dof] = q[dof] - h;
    struct hand_pose pp, pm;
    kin_forward(m, qp, &pp);
    kin_forward(m, qm, &pm);
    *fd = -(path_line_length(m, &pp, (enum hs_muscle)u) - path_line_length(m, &pm, (enum hs_muscle)u)) / (2 * h);
    return pe.r_m[u][dof];
}

static void test_geometric_arms_over_range(void **state)
{
    (void)state;
    static struct hand_model m;
    hand_at(&m, 0.19, 0.09);
    static const struct {
        int u, dof;
        double lo_deg, hi_deg, sign;
    } role[] = {
        {MUS_ADPO, DOF_CMC_FLEX, -25, 45, 1}, {MUS_ADPT, DOF_CMC_FLEX, -25, 45, 1}, {MUS_ADPO, DOF_CMC_ADD, -28, 15, 1},
        {MUS_ADPT, DOF_CMC_ADD, -28, 15, 1},  {MUS_ADPO, DOF_MP_FLEX, -10, 80, 1},  {MUS_ADPT, DOF_MP_FLEX, -10, 70, 1},
        {MUS_DI1T, DOF_MCP_ADD, -15, 42, -1}, {MUS_DI1T, DOF_MCP_FLEX, 0, 70, 1},
    };
    for (size_t i = 0; i < sizeof role / sizeof role[0]; i++)
        for (double a = role[i].lo_deg; a <= role[i].hi_deg + 1e-9; a += 5) {
            double fd, r = line_arm(&m, role[i].u, role[i].dof, a, &fd);
            assert_float_equal(r, fd, 1e-7);
            if (!(role[i].sign * r > 0))
                fail_msg("%s at %s %.0f deg: arm %.3f cm", hs_muscle_abbr[role[i].u], hs_dof_name[role[i].dof], a,
                         100 * r);
        }
    /* DI1t's MCP abduction arm over MCP flexion: abduction (negative) to 70 deg, falling toward zero,
     * and within 0.25 cm of zero beyond (the straight line's limit, above) */
    double prev = -1;
    for (double a = 0; a <= 90 + 1e-9; a += 5) {
        double q[DOF_COUNT] = {0};
        struct hand_pose p;
        static struct path_eval pe;
        q[DOF_MCP_FLEX] = a * HS_DEG;
        kin_forward(&m, q, &p);
        path_evaluate(&m, &p, q, &pe);
        double r = pe.r_m[MUS_DI1T][DOF_MCP_ADD];
        if (a <= 70) assert_true(r < 0);
        else assert_true(fabs(r) < 0.0025);
        assert_true(r > prev - 1e-12); /* the abduction arm shrinks monotonically with flexion */
        prev = r;
    }
    /* AdPt's MP arm beyond 70 deg: within 0.1 cm of zero */
    double fd;
    assert_true(fabs(line_arm(&m, MUS_ADPT, DOF_MP_FLEX, 80, &fd)) < 0.001);
}

/* Every line muscle's arm about every DoF on random postures over the stops' range: -dL/dtheta by central
 * differences of path_line_length, and exactly 0 about the DoFs that move neither end (path_evaluate visits only
 * those that move one; the output is filled with NaN first, so an entry it left unwritten shows). */
static void test_geometric_arms_every_dof(void **state)
{
    (void)state;
    static struct hand_model m;
    hand_at(&m, 0.19, 0.09);
    uint64_t x = 9;
    for (int trial = 0; trial < 30; trial++) {
        double q[DOF_COUNT];
        for (int d = 0; d < DOF_COUNT; d++) {
            x = x * 6364136223846793005ull + 1442695040888963407ull;
            q[d] = m.stop_min_rad[d] + (double)(x >> 11) / 9007199254740992.0 * (m.stop_max_rad[d] - m.stop_min_rad[d]);
        }
        struct hand_pose p;
        static struct path_eval pe;
        for (int u = 0; u < MUS_COUNT; u++)
            for (int d = 0; d < DOF_COUNT; d++) pe.r_m[u][d] = NAN;
        kin_forward(&m, q, &p);
        path_evaluate(&m, &p, q, &pe);
        for (int u = 0; u < MUS_COUNT; u++) {
            if (!m.geometric[u]) continue;
            for (int d = 0; d < DOF_COUNT; d++) {
                double qp[DOF_COUNT], qm[DOF_COUNT];
                struct hand_pose pp, pm;
                memcpy(qp, q, sizeof qp), memcpy(qm, q, sizeof qm);
                qp[d] += 1e-6, qm[d] -= 1e-6;
                kin_forward(&m, qp, &pp), kin_forward(&m, qm, &pm);
                const double fd = -(path_line_length(&m, &pp, (enum hs_muscle)u) -
                                    path_line_length(&m, &pm, (enum hs_muscle)u)) /
                                  2e-6;
                if (!(fabs(pe.r_m[u][d] - fd) <= 1e-8))
                    fail_msg("trial %d %s about %s: arm %.12g m, -dL/dq %.12g", trial, hs_muscle_abbr[u],
                             hs_dof_name[d], pe.r_m[u][d], fd);
                const int os = m.line[u].origin_seg, is = m.line[u].insertion_seg;
                if (!(os >= 0 && kin_dof_moves((enum hs_dof)d, (enum hs_segment)os)) &&
                    !(is >= 0 && kin_dof_moves((enum hs_dof)d, (enum hs_segment)is)))
                    assert_true(pe.r_m[u][d] == 0);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_data_files_derive),         cmocka_unit_test(test_geometric_attachment_signs),
        cmocka_unit_test(test_thenar_set_derivation),     cmocka_unit_test(test_hand_size_rule),
        cmocka_unit_test(test_geometric_arms_over_range), cmocka_unit_test(test_geometric_arms_every_dof),
    };
    return cmocka_run_group_tests_name("muscle", tests, NULL, NULL);
}
