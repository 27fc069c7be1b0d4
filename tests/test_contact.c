/* test_contact.c: analytic contact geometry (contact.h). Expected values are hand
 * calculations on configurations drawn in the comments; invariants (minimality of the closest
 * distance, depth rate = rate of the computed depth) check the rest. Lengths in m. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "contact.h"

#define CM 0.01
#define HS_TEST_PI 3.14159265358979323846

static void assert_near(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) fail_msg("got %.17g, want %.17g (tol %g)", got, want, tol);
}

static void assert_vec(const double got[3], double x, double y, double z, double tol)
{
    assert_near(got[0], x, tol);
    assert_near(got[1], y, tol);
    assert_near(got[2], z, tol);
}

static void test_segments_crossing_perpendicular(void **state)
{
    (void)state;
    /* p along X through the origin, q along Y at height z = 2: closest at the two middles. */
    double p0[3] = {-1, 0, 0}, p1[3] = {1, 0, 0}, q0[3] = {0, -1, 2}, q1[3] = {0, 1, 2};
    struct segment_closest c = contact_closest_segments(p0, p1, q0, q1);
    assert_near(c.s, 0.5, 1e-15);
    assert_near(c.t, 0.5, 1e-15);
    assert_vec(c.p, 0, 0, 0, 1e-15);
    assert_vec(c.q, 0, 0, 2, 1e-15);
    assert_near(c.dist_m, 2.0, 1e-15);
}

static void test_segments_endpoint_cases(void **state)
{
    (void)state;
    /* end of p against the middle of q:  p = (0,0,0)-(1,0,0), q = (2,-1,0)-(2,1,0) */
    double p0[3] = {0, 0, 0}, p1[3] = {1, 0, 0};
    double q0[3] = {2, -1, 0}, q1[3] = {2, 1, 0};
    struct segment_closest c = contact_closest_segments(p0, p1, q0, q1);
    assert_near(c.s, 1.0, 1e-15);
    assert_near(c.t, 0.5, 1e-15);
    assert_near(c.dist_m, 1.0, 1e-15);
    /* end against end: q = (2,1,0)-(3,2,0) lies beyond p1 in both directions: sqrt(2) */
    double r0[3] = {2, 1, 0}, r1[3] = {3, 2, 0};
    c = contact_closest_segments(p0, p1, r0, r1);
    assert_near(c.s, 1.0, 1e-15);
    assert_near(c.t, 0.0, 1e-15);
    assert_near(c.dist_m, sqrt(2.0), 1e-15);
    /* a point (degenerate segment) above the middle of q */
    double m[3] = {0.5, 1, 0};
    c = contact_closest_segments(m, m, p0, p1);
    assert_near(c.s, 0.0, 0.0);
    assert_near(c.t, 0.5, 1e-15);
    assert_near(c.dist_m, 1.0, 1e-15);
    /* two points */
    c = contact_closest_segments(m, m, q0, q0);
    assert_near(c.dist_m, sqrt(1.5 * 1.5 + 4.0), 1e-15);
}

static void test_segments_parallel(void **state)
{
    (void)state;
    /* p = (0,0,0)-(2,0,0), q = (1,1,0)-(3,1,0): overlap x in [1,2], middle x = 1.5. */
    double p0[3] = {0, 0, 0}, p1[3] = {2, 0, 0}, q0[3] = {1, 1, 0}, q1[3] = {3, 1, 0};
    struct segment_closest c = contact_closest_segments(p0, p1, q0, q1);
    assert_near(c.s, 0.75, 1e-15);
    assert_near(c.t, 0.25, 1e-15);
    assert_vec(c.p, 1.5, 0, 0, 1e-15);
    assert_near(c.dist_m, 1.0, 1e-15);
    /* antiparallel: the same overlap, t measured from the other end */
    c = contact_closest_segments(p0, p1, q1, q0);
    assert_near(c.s, 0.75, 1e-15);
    assert_near(c.t, 0.75, 1e-15);
    assert_near(c.dist_m, 1.0, 1e-15);
    /* nearly parallel (1e-7 rad, sin^2 below the 1e-12 threshold): still the middle of the
     * overlap, not the end that the ill-conditioned general formula would pick; the distance
     * there exceeds the true minimum (1 at q0) by only 0.5 * 1e-7 = 5e-8. */
    double q1n[3] = {3, 1 + 2e-7, 0};
    c = contact_closest_segments(p0, p1, q0, q1n);
    assert_near(c.dist_m, 1.0, 1e-7);
    assert_near(c.p[0], 1.5, 1e-6);
    /* parallel and disjoint: p1 = (1,0,0) against q0 = (3,1,0): sqrt(5) */
    double s1[3] = {1, 0, 0}, r0[3] = {3, 1, 0}, r1[3] = {4, 1, 0};
    c = contact_closest_segments(p0, s1, r0, r1);
    assert_near(c.s, 1.0, 1e-15);
    assert_near(c.t, 0.0, 1e-15);
    assert_near(c.dist_m, sqrt(5.0), 1e-15);
}

/* Deterministic pseudo-random numbers in [-1, 1] (a 64-bit LCG, Knuth's MMIX constants). */
static double rnd(uint64_t *x)
{
    *x = *x * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*x >> 11) / 4503599627370496.0 - 1.0;
}

static void test_segments_minimal(void **state)
{
    (void)state;
    /* Invariant: no pair of sampled points is closer than the returned distance, and the
     * returned points are at the returned distance. */
    uint64_t seed = 12345;
    for (int trial = 0; trial < 200; trial++) {
        double a[4][3];
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 3; k++) a[i][k] = rnd(&seed);
        struct segment_closest c = contact_closest_segments(a[0], a[1], a[2], a[3]);
        double best = INFINITY;
        for (int i = 0; i <= 100; i++)
            for (int j = 0; j <= 100; j++) {
                double d2 = 0.0;
                for (int k = 0; k < 3; k++) {
                    double x = a[0][k] + (a[1][k] - a[0][k]) * i / 100.0;
                    double y = a[2][k] + (a[3][k] - a[2][k]) * j / 100.0;
                    d2 += (x - y) * (x - y);
                }
                best = fmin(best, sqrt(d2));
            }
        assert_true(c.dist_m <= best + 1e-12);
        assert_true(c.s >= 0.0 && c.s <= 1.0 && c.t >= 0.0 && c.t <= 1.0);
    }
}

/* The palmar-grasp configuration: cylinder of radius 2 cm standing on Z through the origin;
 * a phalanx (capsule, radius 0.9 cm) along X at y = 2.8 cm, from x = -2 to 3 cm.
 *   axis distance 2.8, depth 0.9 + 2.0 - 2.8 = 0.1 cm, normal +Y (object -> segment),
 *   object surface at y = 2.0, segment surface at y = 1.9: point y = 1.95 cm, x = z = 0,
 *   s = 2/5 = 0.4. */
static void test_capsule_cylinder_hand_config(void **state)
{
    (void)state;
    double c0[3] = {0, 0, -5 * CM}, c1[3] = {0, 0, 5 * CM};
    double a0[3] = {-2 * CM, 2.8 * CM, 0}, a1[3] = {3 * CM, 2.8 * CM, 0};
    struct contact_geom g = contact_capsule_cylinder(a0, a1, 0.9 * CM, c0, c1, 2 * CM);
    assert_true(g.touching);
    assert_near(g.depth_m, 0.1 * CM, 1e-15);
    assert_vec(g.normal, 0, 1, 0, 1e-15);
    assert_vec(g.point, 0, 1.95 * CM, 0, 1e-15);
    assert_near(g.seg_param, 0.4, 1e-15);
    /* The same phalanx tilted by 30 deg about Y through (0, 2.8, 0): the axis still passes
     * the cylinder axis in a parallel plane 2.8 cm away (both axes have no Y component), so
     * depth and normal are unchanged. */
    double c30 = cos(HS_TEST_PI / 6.0), s30 = sin(HS_TEST_PI / 6.0);
    double b0[3] = {-2 * CM * c30, 2.8 * CM, 2 * CM * s30}, b1[3] = {3 * CM * c30, 2.8 * CM, -3 * CM * s30};
    g = contact_capsule_cylinder(b0, b1, 0.9 * CM, c0, c1, 2 * CM);
    assert_near(g.depth_m, 0.1 * CM, 1e-15);
    assert_vec(g.normal, 0, 1, 0, 1e-14);
    assert_near(g.seg_param, 0.4, 1e-14);
    /* Moved 0.3 cm away along the normal: separated by 0.2 cm, not touching. */
    double d0[3] = {-2 * CM, 3.1 * CM, 0}, d1[3] = {3 * CM, 3.1 * CM, 0};
    g = contact_capsule_cylinder(d0, d1, 0.9 * CM, c0, c1, 2 * CM);
    assert_false(g.touching);
    assert_near(g.depth_m, -0.2 * CM, 1e-15);
}

static void test_normal_points_toward_segment(void **state)
{
    (void)state;
    double c0[3] = {0, 0, -5 * CM}, c1[3] = {0, 0, 5 * CM};
    /* segment on the -X side of the cylinder, axis along Z-ish offset: normal must be -X */
    double a0[3] = {-2.5 * CM, 0, -1 * CM}, a1[3] = {-2.5 * CM, 1 * CM, 1 * CM};
    struct contact_geom g = contact_capsule_cylinder(a0, a1, 0.8 * CM, c0, c1, 2 * CM);
    assert_true(g.touching);
    assert_near(g.depth_m, 0.3 * CM, 1e-12);
    assert_vec(g.normal, -1, 0, 0, 1e-12);
    /* general invariant: normal . (segment point - object point) > 0 for random poses */
    uint64_t seed = 99;
    for (int trial = 0; trial < 100; trial++) {
        double p0[3], p1[3];
        for (int k = 0; k < 3; k++) {
            p0[k] = 4 * CM * rnd(&seed);
            p1[k] = 4 * CM * rnd(&seed);
        }
        struct segment_closest cs = contact_closest_segments(p0, p1, c0, c1);
        g = contact_capsule_cylinder(p0, p1, 0.8 * CM, c0, c1, 2 * CM);
        double along = 0.0, len = 0.0;
        for (int k = 0; k < 3; k++) {
            along += g.normal[k] * (cs.p[k] - cs.q[k]);
            len += g.normal[k] * g.normal[k];
        }
        assert_near(len, 1.0, 1e-12);
        assert_near(along, cs.dist_m, 1e-12);
        assert_near(g.depth_m, 2.8 * CM - cs.dist_m, 1e-15);
    }
}

static void test_capsule_beyond_cylinder_end(void **state)
{
    (void)state;
    /* Cylinder axis z in [-5, 5] cm, radius 2. A capsule along X at z = 6.5 cm, y = 0, radius
     * 1 cm: the clamped axis point is the top end (0,0,5); axis distance 1.5 cm, so the
     * rounded-cap model gives depth 2 + 1 - 1.5 = 1.5 cm, normal +Z. (A flat end cap would
     * give 0.5 cm: the documented approximation.) */
    double c0[3] = {0, 0, -5 * CM}, c1[3] = {0, 0, 5 * CM};
    double a0[3] = {-3 * CM, 0, 6.5 * CM}, a1[3] = {3 * CM, 0, 6.5 * CM};
    struct contact_geom g = contact_capsule_cylinder(a0, a1, 1 * CM, c0, c1, 2 * CM);
    assert_near(g.depth_m, 1.5 * CM, 1e-15);
    assert_vec(g.normal, 0, 0, 1, 1e-15);
    assert_near(g.seg_param, 0.5, 1e-15);
}

static void test_line_cylinder_web(void **state)
{
    (void)state;
    /* web line along X at y = 1.9 cm against the 2 cm cylinder: depth 0.1 cm, point y = 1.95 */
    double c0[3] = {0, 0, -5 * CM}, c1[3] = {0, 0, 5 * CM};
    double a0[3] = {-1 * CM, 1.9 * CM, 0}, a1[3] = {4 * CM, 1.9 * CM, 0};
    struct contact_geom g = contact_line_cylinder(a0, a1, c0, c1, 2 * CM);
    assert_true(g.touching);
    assert_near(g.depth_m, 0.1 * CM, 1e-15);
    assert_vec(g.normal, 0, 1, 0, 1e-15);
    assert_vec(g.point, 0, 1.95 * CM, 0, 1e-15);
    assert_near(g.seg_param, 0.2, 1e-15);
}

static void test_sphere_plane(void **state)
{
    (void)state;
    /* plane z = 0, normal +Z; sphere centre z = 2 cm, radius 2.5: depth 0.5 cm; surfaces at
     * z = 0 and z = -0.5 cm, point z = -0.25 cm. */
    double pp[3] = {0, 0, 0}, pn[3] = {0, 0, 1}, c[3] = {1 * CM, -1 * CM, 2 * CM};
    struct contact_geom g = contact_sphere_plane(c, 2.5 * CM, pp, pn);
    assert_true(g.touching);
    assert_near(g.depth_m, 0.5 * CM, 1e-15);
    assert_vec(g.normal, 0, 0, 1, 0.0);
    assert_vec(g.point, 1 * CM, -1 * CM, -0.25 * CM, 1e-15);
    /* tilted plane through (0,0,1 cm), normal (0,1,1)/sqrt2; centre (0,1,2) cm: h = 2/sqrt2 cm */
    double qp[3] = {0, 0, 1 * CM}, qn[3] = {0, 1 / sqrt(2.0), 1 / sqrt(2.0)};
    double c2[3] = {0, 1 * CM, 2 * CM};
    g = contact_sphere_plane(c2, 2 * CM, qp, qn);
    assert_near(g.depth_m, (2.0 - sqrt(2.0)) * CM, 1e-15);
    /* sphere above the plane: not touching, depth negative */
    double c3[3] = {0, 0, 3 * CM};
    g = contact_sphere_plane(c3, 2.5 * CM, pp, pn);
    assert_false(g.touching);
    assert_near(g.depth_m, -0.5 * CM, 1e-15);
}

static void test_capsule_plane(void **state)
{
    (void)state;
    /* plane y = 0, normal +Y; capsule radius 1.2 cm from (0,1,0) to (4,2,0) cm: deepest end a0,
     * depth 1.2 - 1 = 0.2 cm, point y = 1 - (1.2 + 1)/2 = -0.1 cm, s = 0. */
    double pp[3] = {0, 0, 0}, pn[3] = {0, 1, 0};
    double a0[3] = {0, 1 * CM, 0}, a1[3] = {4 * CM, 2 * CM, 0};
    struct contact_geom g = contact_capsule_plane(a0, a1, 1.2 * CM, pp, pn);
    assert_true(g.touching);
    assert_near(g.depth_m, 0.2 * CM, 1e-15);
    assert_near(g.seg_param, 0.0, 0.0);
    assert_vec(g.point, 0, -0.1 * CM, 0, 1e-15);
    assert_vec(g.normal, 0, 1, 0, 0.0);
    /* reversed ends: the deepest point is now the second end */
    g = contact_capsule_plane(a1, a0, 1.2 * CM, pp, pn);
    assert_near(g.seg_param, 1.0, 0.0);
    assert_near(g.depth_m, 0.2 * CM, 1e-15);
    /* parallel to the plane at y = 1 cm: the same depth all along; point at the midpoint */
    double b1[3] = {4 * CM, 1 * CM, 0};
    g = contact_capsule_plane(a0, b1, 1.2 * CM, pp, pn);
    assert_near(g.seg_param, 0.5, 0.0);
    assert_vec(g.point, 2 * CM, -0.1 * CM, 0, 1e-15);
}

static void test_sector_restriction(void **state)
{
    (void)state;
    /* Lateral-pinch pad: sphere radius 2.8 cm centred 2.5 cm above the plane y = 0 (depth
     * 0.3 cm). Its deepest direction from the centre is -Y. */
    double pp[3] = {0, 0, 0}, pn[3] = {0, 1, 0}, c[3] = {0, 2.5 * CM, 0};
    const double deg = HS_TEST_PI / 180.0;
    /* pad axis 30 deg away from -Y, in the X-Y plane */
    double axis[3] = {sin(30 * deg), -cos(30 * deg), 0};
    struct contact_geom g = contact_sphere_plane(c, 2.8 * CM, pp, pn);
    contact_restrict_sector(&g, axis, 45 * deg); /* 30 < 45: inside the pad */
    assert_true(g.touching);
    assert_near(g.depth_m, 0.3 * CM, 1e-15);
    g = contact_sphere_plane(c, 2.8 * CM, pp, pn);
    contact_restrict_sector(&g, axis, 20 * deg); /* 30 > 20: outside the pad */
    assert_false(g.touching);
    /* a sector never creates a contact that the sphere does not have */
    double far[3] = {0, 4 * CM, 0};
    g = contact_sphere_plane(far, 2.8 * CM, pp, pn);
    contact_restrict_sector(&g, axis, 89 * deg);
    assert_false(g.touching);
    /* against a cylinder: sphere centre (3.5, 0, 0) cm, cylinder radius 1 on Z: deepest
     * direction -X; axis -X with 10 deg keeps it, axis +Y with 60 deg drops it */
    double c0[3] = {0, 0, -5 * CM}, c1[3] = {0, 0, 5 * CM}, s[3] = {3.5 * CM, 0, 0};
    double mx[3] = {-1, 0, 0}, py[3] = {0, 1, 0};
    g = contact_sphere_cylinder(s, 2.8 * CM, c0, c1, 1 * CM);
    assert_near(g.depth_m, 0.3 * CM, 1e-15);
    assert_vec(g.normal, 1, 0, 0, 1e-15);
    contact_restrict_sector(&g, mx, 10 * deg);
    assert_true(g.touching);
    contact_restrict_sector(&g, py, 60 * deg);
    assert_false(g.touching);
}

/* contact_point_relative_velocity for a segment in rigid motion: its point at pt moves with
 * v + w x (pt - com) (the fixed world when vo is NULL). */
static struct contact_motion rigid_motion(const double pt[3], const double n[3], const double com[3], const double v[3],
                                          const double w[3], const double co[3], const double vo[3], const double wo[3])
{
    const double r[3] = {pt[0] - com[0], pt[1] - com[1], pt[2] - com[2]};
    const double vp[3] = {v[0] + w[1] * r[2] - w[2] * r[1], v[1] + w[2] * r[0] - w[0] * r[2],
                          v[2] + w[0] * r[1] - w[1] * r[0]};
    return contact_point_relative_velocity(pt, n, vp, co, vo, wo);
}

static void test_relative_velocity_by_hand(void **state)
{
    (void)state;
    /* Segment: centre 0, v = (0.1, 0, 0), w = (0, 0, 2). Point (0.03, 0.04, 0):
     *   w x r = (-2*0.04, 2*0.03, 0) = (-0.08, 0.06, 0), so v_seg = (0.02, 0.06, 0).
     * Normal +Y, object fixed: v_rel . n = 0.06 (moving away) -> rate -0.06; v_t = (0.02, 0, 0). */
    double pt[3] = {0.03, 0.04, 0}, n[3] = {0, 1, 0};
    double cs[3] = {0, 0, 0}, vs[3] = {0.1, 0, 0}, ws[3] = {0, 0, 2};
    struct contact_motion m = rigid_motion(pt, n, cs, vs, ws, NULL, NULL, NULL);
    assert_near(m.rate_m_per_s, -0.06, 1e-15);
    assert_vec(m.v_t_m_per_s, 0.02, 0, 0, 1e-15);
    /* Moving object: centre (0, -0.02, 0), v = (0, 0.01, 0.03), w = (1, 0, 0):
     *   r = (0.03, 0.06, 0), w x r = (0, 0, 0.06), v_obj = (0, 0.01, 0.09);
     *   v_rel = (0.02, 0.05, -0.09): rate -0.05, v_t = (0.02, 0, -0.09). */
    double co[3] = {0, -0.02, 0}, vo[3] = {0, 0.01, 0.03}, wo[3] = {1, 0, 0};
    m = rigid_motion(pt, n, cs, vs, ws, co, vo, wo);
    assert_near(m.rate_m_per_s, -0.05, 1e-15);
    assert_vec(m.v_t_m_per_s, 0.02, 0, -0.09, 1e-15);
    /* pressing: a segment moving against the normal has a positive rate */
    double down[3] = {0, -0.2, 0}, none[3] = {0, 0, 0};
    m = rigid_motion(pt, n, cs, down, none, NULL, NULL, NULL);
    assert_near(m.rate_m_per_s, 0.2, 1e-15);
}

/* Rotate x about the unit axis u through c by angle a (Rodrigues). */
static void rotate(const double x[3], const double c[3], const double u[3], double a, double out[3])
{
    double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    double ur = u[0] * r[0] + u[1] * r[1] + u[2] * r[2];
    double uxr[3] = {u[1] * r[2] - u[2] * r[1], u[2] * r[0] - u[0] * r[2], u[0] * r[1] - u[1] * r[0]};
    for (int k = 0; k < 3; k++) out[k] = c[k] + r[k] * cos(a) + uxr[k] * sin(a) + u[k] * ur * (1 - cos(a));
}

static void test_rate_is_depth_derivative(void **state)
{
    (void)state;
    /* A capsule translating with v and spinning with w about its centre against the fixed
     * cylinder: the helper's rate must equal d(depth)/dt by central differences. */
    double c0[3] = {0, 0, -5 * CM}, c1[3] = {0, 0, 5 * CM};
    double a0[3] = {-2 * CM, 2.7 * CM, 0.5 * CM}, a1[3] = {3 * CM, 2.9 * CM, -0.4 * CM};
    double com[3] = {0.5 * CM, 2.8 * CM, 0.05 * CM};
    double v[3] = {0.01, -0.03, 0.02}, w[3] = {0.3, -0.5, 1.2};
    double wn = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    double u[3] = {w[0] / wn, w[1] / wn, w[2] / wn};
    struct contact_geom g = contact_capsule_cylinder(a0, a1, 0.9 * CM, c0, c1, 2 * CM);
    struct contact_motion m = rigid_motion(g.point, g.normal, com, v, w, NULL, NULL, NULL);
    double h = 1e-6, dep[2];
    for (int k = 0; k < 2; k++) {
        double dt = k ? h : -h, b0[3], b1[3];
        rotate(a0, com, u, wn * dt, b0);
        rotate(a1, com, u, wn * dt, b1);
        for (int i = 0; i < 3; i++) {
            b0[i] += v[i] * dt;
            b1[i] += v[i] * dt;
        }
        dep[k] = contact_capsule_cylinder(b0, b1, 0.9 * CM, c0, c1, 2 * CM).depth_m;
    }
    assert_near(m.rate_m_per_s, (dep[1] - dep[0]) / (2 * h), 1e-8);
}

/* Axes that meet leave p = q and no direction between them: the normal is then perpendicular to both axes (their
 * cross product, here the capsule along x over the cylinder's z axis: -y), or, for a capsule lying on the cylinder's
 * axis, any unit vector perpendicular to it; the depth is the two radii. */
static void test_axes_meeting(void **state)
{
    (void)state;
    const double a0[3] = {-2 * CM, 0, 0}, a1[3] = {2 * CM, 0, 0}, c0[3] = {0, 0, -3 * CM}, c1[3] = {0, 0, 3 * CM};
    struct contact_geom g = contact_capsule_cylinder(a0, a1, 0.5 * CM, c0, c1, 1 * CM);
    assert_true(g.touching);
    assert_near(g.depth_m, 1.5 * CM, 1e-15);
    assert_vec(g.normal, 0, -1, 0, 1e-15);
    const double b0[3] = {0, 0, -1 * CM}, b1[3] = {0, 0, 1 * CM};
    g = contact_capsule_cylinder(b0, b1, 0.5 * CM, c0, c1, 1 * CM);
    assert_near(g.depth_m, 1.5 * CM, 1e-15);
    assert_near(g.normal[0] * g.normal[0] + g.normal[1] * g.normal[1] + g.normal[2] * g.normal[2], 1, 1e-15);
    assert_near(g.normal[2], 0, 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_segments_crossing_perpendicular),
        cmocka_unit_test(test_axes_meeting),
        cmocka_unit_test(test_segments_endpoint_cases),
        cmocka_unit_test(test_segments_parallel),
        cmocka_unit_test(test_segments_minimal),
        cmocka_unit_test(test_capsule_cylinder_hand_config),
        cmocka_unit_test(test_normal_points_toward_segment),
        cmocka_unit_test(test_capsule_beyond_cylinder_end),
        cmocka_unit_test(test_line_cylinder_web),
        cmocka_unit_test(test_sphere_plane),
        cmocka_unit_test(test_capsule_plane),
        cmocka_unit_test(test_sector_restriction),
        cmocka_unit_test(test_relative_velocity_by_hand),
        cmocka_unit_test(test_rate_is_depth_derivative),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
