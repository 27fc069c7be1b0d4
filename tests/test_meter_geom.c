/* test_meter_geom.c: the pinch meter's solid block against a capsule (meter.h meter_solid_contact; docs/model.md,
 * "The pinch meter"): the point of the capsule's axis of least signed distance to the block, found by the
 * bracketing search on the distance's slope in src/step/meter.c, against an independent reference here:
 *   the signed distance of the solid cylinder from its clamped nearest point (outside |p - q| with q the point
 *   p's cylindrical coordinates clamped to rho <= R, |z| <= h; inside -min(R - rho, h - |z|)), minimised along
 *   the axis by a dense sampling of 4001 points and a 60-step golden section between the best sample's
 *   neighbours (d is convex along a line, so the minimum lies there).
 * Checked, on random poses around the block and on the named cases (inside it, along the rim, through the edge
 * circle, along and across the axis, parallel to a face), for two blocks (the shipped 1 cm x 1 cm radius, and
 * one thicker than wide, where the rim is nearest at the axis):
 *   - the distance at the point returned is the reference's at that point within 1e-15 m + 1e-13 relative (the
 *     point is where it says), and the reference's minimum within TOL_D_M (it is the minimum);
 *   - where the reference's minimum is sharp (d rises by more than 2 TOL_D_M within 1e-6 of it), the point's s
 *     is within 1e-6 of the reference's;
 *   - the normal is the unit vector from the nearest surface point outside, the nearest surface's inside, and the
 *     feature names that surface; depth = r - d; the point lies midway between the surfaces;
 *   - analytic cases: along the axis through the block d = -min(h, R) at the mid-plane (or the whole stretch);
 *     beside the rim at gap g, d = g; off the edge circle at distance g along its bisector, d = g. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "meter.h"
#include "rng.h"
#include <math.h>
#include <stdio.h>

/* the reference may differ from the search at a kink by the golden section's last bracket (3e-13 of a
 * segment of at most 6 cm: 2e-14 m) and by round-off in d; 1e-13 m (a tenth of a picometre) holds both and is
 * ten orders below the pad law's depths (0.1-5 mm) */
#define TOL_D_M 1e-13
#define N_DENSE 4001

struct block {
    double c[3], u[3], R, h;
    struct environment env;
    struct object_state obj;
};

static void block_make(struct block *k, const double c[3], const double axis[3], double R, double thick)
{
    struct meter_params mp = {.thickness_m = thick, .mass_kg = 0.1, .face_radius_m = R};
    assert_int_equal(meter_environment(&mp, c, axis, &k->env), 0);
    for (int i = 0; i < 3; i++) k->c[i] = c[i], k->u[i] = k->env.meter_axis[i], k->obj.centre_m[i] = c[i];
    k->R = R, k->h = 0.5 * thick;
}

/* the reference signed distance at p, its nearest-surface normal and feature (meter.h enum meter_feature) */
static double ref_distance(const struct block *k, const double p[3], double n[3], int *feature)
{
    double r[3], w[3], z = 0, rho = 0;
    for (int i = 0; i < 3; i++) r[i] = p[i] - k->c[i], z += r[i] * k->u[i];
    for (int i = 0; i < 3; i++) w[i] = r[i] - z * k->u[i], rho += w[i] * w[i];
    rho = sqrt(rho);
    const double sz = z >= 0 ? 1 : -1;
    if (rho <= k->R && fabs(z) <= k->h) { /* inside: the nearer of the rim and the face */
        const int radial = k->R - rho < k->h - fabs(z) && rho > 1e-12;
        for (int i = 0; i < 3; i++) n[i] = radial ? w[i] / rho : sz * k->u[i];
        *feature = radial ? METER_RIM : (int)sz;
        return -fmin(k->R - rho, k->h - fabs(z));
    }
    /* outside: q, the nearest point, is p's cylindrical coordinates clamped; p - q in those coordinates (a radial
     * and an axial part, so a point on the surface keeps its direction where p - q itself is round-off) */
    const double zc = fmax(-k->h, fmin(k->h, z)), rc = fmin(rho, k->R), er = rho - rc, ez = z - zc;
    const double d = sqrt(er * er + ez * ez);
    for (int i = 0; i < 3; i++) n[i] = (er * (rho > 0 ? w[i] / rho : 0) + ez * k->u[i]) / d;
    *feature = rho <= k->R ? (int)sz : fabs(z) <= k->h ? METER_RIM : METER_EDGE;
    return d;
}

static double ref_at(const struct block *k, const double a[3], const double b[3], double s)
{
    double p[3], n[3];
    int f;
    for (int i = 0; i < 3; i++) p[i] = a[i] + s * (b[i] - a[i]);
    return ref_distance(k, p, n, &f);
}

/* the reference minimum along a-b: dense samples, then a golden section between the best one's neighbours */
static double ref_min(const struct block *k, const double a[3], const double b[3], double *s_out)
{
    int best = 0;
    double dbest = INFINITY;
    for (int j = 0; j < N_DENSE; j++) {
        const double d = ref_at(k, a, b, (double)j / (N_DENSE - 1));
        if (d < dbest) dbest = d, best = j;
    }
    double lo = fmax(0, (best - 1.0) / (N_DENSE - 1)), hi = fmin(1, (best + 1.0) / (N_DENSE - 1));
    const double g = 0.5 * (sqrt(5.0) - 1);
    for (int it = 0; it < 60; it++) {
        const double s1 = hi - g * (hi - lo), s2 = lo + g * (hi - lo);
        if (ref_at(k, a, b, s1) <= ref_at(k, a, b, s2)) hi = s2;
        else lo = s1;
    }
    const double s = 0.5 * (lo + hi), d = ref_at(k, a, b, s);
    *s_out = d <= dbest ? s : (double)best / (N_DENSE - 1);
    return fmin(d, dbest);
}

struct tally {
    int poses, sharp, inside, edge, rim, face;
    double worst_d_m, worst_s;
};

/* one capsule a-b of radius r against the block: every check of the header; returns the search's d */
static double check_pose(const struct block *k, const double a[3], const double b[3], double r, struct tally *t)
{
    int feature;
    const struct contact_geom g = meter_solid_contact(&k->env, &k->obj, a, b, r, &feature);
    const double s = g.seg_param, d = r - g.depth_m;
    if (!(s >= 0 && s <= 1)) fail_msg("s = %.17g outside [0, 1]", s);
    double p[3], n_ref[3];
    int f_ref;
    for (int i = 0; i < 3; i++) p[i] = a[i] + s * (b[i] - a[i]);
    const double d_here = ref_distance(k, p, n_ref, &f_ref);
    if (!(fabs(d_here - d) <= 1e-15 + 1e-13 * fabs(d)))
        fail_msg("at s = %.17g the block's distance is %.17g m, the search says %.17g m", s, d_here, d);
    double s_ref, z = 0, rho2 = 0;
    const double d_ref = ref_min(k, a, b, &s_ref);
    for (int i = 0; i < 3; i++) z += (p[i] - k->c[i]) * k->u[i];
    for (int i = 0; i < 3; i++) rho2 += pow(p[i] - k->c[i] - z * k->u[i], 2);
    /* within 1e-12 m of the axis the block takes the face's normal (its radial direction is round-off): where the
     * rim is nearest there (a block thicker than wide, crossed in its mid-plane), d is the rim's within 1e-12 m */
    const double tol_m = TOL_D_M + (rho2 < 1e-24 ? 1e-12 : 0);
    if (!(d <= d_ref + tol_m))
        fail_msg("a = (%g %g %g) b = (%g %g %g): the search's minimum %.17g m at s %.17g, the reference's %.17g m "
                 "at s %.17g",
                 a[0], a[1], a[2], b[0], b[1], b[2], d, s, d_ref, s_ref);
    t->worst_d_m = fmax(t->worst_d_m, fabs(d - d_ref));
    /* a sharp minimum: the point is where it is */
    const double ds = 1e-6;
    if ((s_ref - ds < 0 || ref_at(k, a, b, s_ref - ds) > d_ref + 2 * TOL_D_M) &&
        (s_ref + ds > 1 || ref_at(k, a, b, s_ref + ds) > d_ref + 2 * TOL_D_M)) {
        t->sharp++;
        if (!(fabs(s - s_ref) <= ds)) fail_msg("a sharp minimum at s %.17g, the search's s %.17g", s_ref, s);
        t->worst_s = fmax(t->worst_s, fabs(s - s_ref));
    }
    /* the normal and the feature: skip points within 1e-9 m of a change of nearest surface, where either is right */
    double nn = 0, dot = 0;
    for (int i = 0; i < 3; i++) nn += g.normal[i] * g.normal[i], dot += g.normal[i] * n_ref[i];
    assert_true(fabs(nn - 1) < 1e-12);
    double p2[3], n2[3];
    int f2;
    int near_change = 0;
    for (int j = 0; j < 3 && !near_change; j++) {
        for (int sg = -1; sg <= 1; sg += 2) {
            for (int i = 0; i < 3; i++) p2[i] = p[i] + (i == j ? sg * 1e-9 : 0);
            ref_distance(k, p2, n2, &f2);
            near_change |= f2 != f_ref;
        }
    }
    if (!near_change) {
        if (!(dot > 1 - 1e-9))
            fail_msg("normal (%g %g %g), the reference's (%g %g %g); d %.17g m, feature %d (reference %d), s %.17g",
                     g.normal[0], g.normal[1], g.normal[2], n_ref[0], n_ref[1], n_ref[2], d, feature, f_ref, s);
        if (feature != f_ref) fail_msg("feature %d, the reference's %d (d %g m)", feature, f_ref, d);
    }
    t->inside += d < 0, t->edge += f_ref == METER_EDGE, t->rim += f_ref == METER_RIM,
        t->face += f_ref == 1 || f_ref == -1;
    for (int i = 0; i < 3; i++) {
        const double want = p[i] - 0.5 * (r + d) * g.normal[i];
        if (!(fabs(g.point[i] - want) < 1e-15)) fail_msg("point[%d] %.17g, midway %.17g", i, g.point[i], want);
    }
    assert_int_equal(g.touching, g.depth_m > 0);
    t->poses++;
    return d;
}

static void unit(double v[3])
{
    const double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++) v[i] /= l;
}

/* an orthonormal frame (e1, e2) perpendicular to u */
static void frame(const double u[3], double e1[3], double e2[3])
{
    const double t[3] = {fabs(u[0]) < 0.9 ? 1 : 0, fabs(u[0]) < 0.9 ? 0 : 1, 0};
    double dt = t[0] * u[0] + t[1] * u[1] + t[2] * u[2];
    for (int i = 0; i < 3; i++) e1[i] = t[i] - dt * u[i];
    unit(e1);
    e2[0] = u[1] * e1[2] - u[2] * e1[1], e2[1] = u[2] * e1[0] - u[0] * e1[2], e2[2] = u[0] * e1[1] - u[1] * e1[0];
}

/* the point c + x e1 + y e2 + z u */
static void at(const struct block *k, const double e1[3], const double e2[3], double x, double y, double z, double p[3])
{
    for (int i = 0; i < 3; i++) p[i] = k->c[i] + x * e1[i] + y * e2[i] + z * k->u[i];
}

static void random_block(struct block *k, uint64_t *rng, double R, double thick)
{
    double c[3], ax[3];
    for (int i = 0; i < 3; i++) c[i] = 0.05 * (rng_uniform(rng) - 0.5), ax[i] = rng_uniform(rng) - 0.5;
    block_make(k, c, ax, R, thick);
}

static void test_random_poses(void **state)
{
    (void)state;
    uint64_t rng = 0x6d657465723767ULL;
    const double shapes[2][2] = {{0.01, 0.01}, {0.008, 0.03}}; /* R, thickness (m): shipped; thicker than wide */
    for (int sh = 0; sh < 2; sh++) {
        struct tally t = {0};
        for (int n = 0; n < 4000; n++) {
            struct block k;
            random_block(&k, &rng, shapes[sh][0], shapes[sh][1]);
            double a[3], b[3], dir[3];
            const double reach = 2.5 * fmax(k.R, k.h), len = 0.005 + 0.04 * rng_uniform(&rng);
            for (int i = 0; i < 3; i++)
                a[i] = k.c[i] + reach * (2 * rng_uniform(&rng) - 1), dir[i] = rng_uniform(&rng) - 0.5;
            unit(dir);
            if (n % 4 == 1) /* through a random point inside the block */
                for (int i = 0; i < 3; i++)
                    a[i] = k.c[i] + 0.8 * fmin(k.R, k.h) * (2 * rng_uniform(&rng) - 1) - 0.5 * len * dir[i];
            for (int i = 0; i < 3; i++) b[i] = a[i] + len * dir[i];
            check_pose(&k, a, b, 0.008, &t);
        }
        print_message("block R %.0f mm, thickness %.0f mm: %d poses (%d inside, %d nearest a face, %d the rim, %d an "
                      "edge), %d with a sharp minimum; largest |d - d_ref| %.2g m, |s - s_ref| %.2g\n",
                      1e3 * shapes[sh][0], 1e3 * shapes[sh][1], t.poses, t.inside, t.face, t.rim, t.edge, t.sharp,
                      t.worst_d_m, t.worst_s);
        assert_true(t.inside > 400 && t.face > 100 && t.rim > 400 && t.edge > 400 && t.sharp > 2000);
    }
}

/* the named cases, each also with its analytic distance */
static void test_named_cases(void **state)
{
    (void)state;
    uint64_t rng = 0x6e616d6564ULL;
    const double shapes[2][2] = {{0.01, 0.01}, {0.008, 0.03}};
    for (int sh = 0; sh < 2; sh++) {
        struct tally t = {0};
        double worst_edge_m = -INFINITY;
        for (int n = 0; n < 200; n++) {
            struct block k;
            random_block(&k, &rng, shapes[sh][0], shapes[sh][1]);
            const double R = k.R, h = k.h, g = 0.003 * rng_uniform(&rng) + 1e-4, r = 0.008;
            double e1[3], e2[3], a[3], b[3], d;
            frame(k.u, e1, e2);
            /* along the axis, through the block from beyond one face to beyond the other: d = -min(h, R) */
            at(&k, e1, e2, 0, 0, -h - 0.004, a), at(&k, e1, e2, 0, 0, h + 0.006, b);
            d = check_pose(&k, a, b, r, &t);
            assert_true(fabs(d + fmin(h, R)) < 1e-15);
            /* across the axis in the mid-plane, a diameter and beyond: d = -min(h, R) */
            at(&k, e1, e2, -R - 0.002, 0, 0, a), at(&k, e1, e2, R + 0.003, 0, 0, b);
            d = check_pose(&k, a, b, r, &t); /* R < h: the rim's V at the axis, within the axis's 1e-12 m */
            assert_true(fabs(d + fmin(h, R)) < (R < h ? 1e-12 : 1e-15));
            /* parallel to a face above it, across the axis: d = g over the whole stretch above the disc */
            at(&k, e1, e2, -0.6 * R, 0.2 * R, h + g, a), at(&k, e1, e2, 0.7 * R, 0.2 * R, h + g, b);
            d = check_pose(&k, a, b, r, &t);
            assert_true(fabs(d - g) < 1e-15);
            /* beside the rim, parallel to the axis, at gap g (also touching it, g = 0, and 0.1 mm into it) */
            const double gaps[3] = {g, 0, -1e-4};
            for (int j = 0; j < 3; j++) {
                at(&k, e1, e2, R + gaps[j], 0, -0.7 * h, a), at(&k, e1, e2, R + gaps[j], 0, 0.4 * h, b);
                d = check_pose(&k, a, b, r, &t); /* inside, max(rho - R, |z| - h) is rho - R along the stretch */
                assert_true(fabs(d - gaps[j]) < 1e-15);
            }
            /* tangent to the rim's circle at gap g (perpendicular to the axis and to the radius): d = g at its middle */
            at(&k, e1, e2, R + g, -0.01, 0.3 * h, a), at(&k, e1, e2, R + g, 0.013, 0.3 * h, b);
            d = check_pose(&k, a, b, r, &t);
            assert_true(fabs(d - g) < 1e-15);
            /* off the edge circle by g along its bisector, tangent to the circle: d = g */
            const double q = g / sqrt(2.0);
            at(&k, e1, e2, R + q, -0.012, h + q, a), at(&k, e1, e2, R + q, 0.009, h + q, b);
            d = check_pose(&k, a, b, r, &t);
            assert_true(fabs(d - g) < 1e-15);
            /* through a point of the edge circle in a random direction: d <= 0 there */
            double dir[3], x[3];
            for (int i = 0; i < 3; i++) dir[i] = rng_uniform(&rng) - 0.5;
            unit(dir);
            at(&k, e1, e2, R, 0, n % 2 ? h : -h, x);
            for (int i = 0; i < 3; i++) a[i] = x[i] - 0.011 * dir[i], b[i] = x[i] + 0.017 * dir[i];
            d = check_pose(&k, a, b, r, &t); /* a kink where the axis only grazes the edge: d within its bracket */
            if (!(d <= TOL_D_M)) fail_msg("through the edge circle: d = %.3g m", d);
            worst_edge_m = fmax(worst_edge_m, d);
            /* an end on the axis beyond a face, the other end out past the rim */
            at(&k, e1, e2, 0, 0, h + g, a), at(&k, e1, e2, R + 0.01, 0.002, h + 2 * g, b);
            d = check_pose(&k, a, b, r, &t);
            assert_true(fabs(d - g) < 1e-15);
            /* wholly inside, in a random direction */
            for (int i = 0; i < 3; i++) dir[i] = rng_uniform(&rng) - 0.5;
            unit(dir);
            const double m = 0.3 * fmin(R, h);
            for (int i = 0; i < 3; i++) a[i] = k.c[i] - m * dir[i], b[i] = k.c[i] + m * dir[i];
            d = check_pose(&k, a, b, r, &t);
            assert_true(d < -0.6 * fmin(R, h));
        }
        print_message(
            "block R %.0f mm, thickness %.0f mm: %d named poses, %d with a sharp minimum; largest |d - d_ref| "
            "%.2g m, |s - s_ref| %.2g; through the edge circle d <= %.2g m\n",
            1e3 * shapes[sh][0], 1e3 * shapes[sh][1], t.poses, t.sharp, t.worst_d_m, t.worst_s, worst_edge_m);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_poses),
        cmocka_unit_test(test_named_cases),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
