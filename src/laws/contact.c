/* contact.c: analytic contact geometry (see contact.h for conventions and why analytic).
 *
 * Segment-segment closest points: Ericson, "Real-Time Collision Detection" (2005), sec. 5.1.9,
 * minimising |p0 + s d1 - q0 - t d2|^2 over the unit square, with a different treatment of
 * (nearly) parallel segments: the middle of the overlap instead of s = 0 (see below).
 * Swept-sphere contacts (capsule, cylinder side as a capsule, line, sphere) then follow from
 * the axis distance: depth = r_a + r_b - dist, normal along p - q. Plane contacts from the
 * signed distance h = (x - x_plane) . n: depth = r - h. */
#include "contact.h"
#include <math.h>
#include <stddef.h>

/* Below this sin^2 of the angle between two segments they are treated as parallel: at
 * 1e-12 (angle 1e-6 rad) the general formula's denominator is already dominated by rounding
 * for segments of cm length. */
#define PARALLEL_SIN2 1e-12
/* Axes closer than this (m) have no usable direction between them; far below any depth the
 * pads can reach (their radii are ~1 cm), so it only guards the division. */
#define DIST_EPS_M 1e-12

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void sub3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double clamp01(double x) { return x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x; }

/* A unit vector perpendicular to v (v nonzero): cross with the axis v is least aligned with. */
static void any_perpendicular(const double v[3], double out[3])
{
    double e[3] = {0.0, 0.0, 0.0};
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (fabs(v[i]) < fabs(v[k])) k = i;
    e[k] = 1.0;
    cross3(v, e, out);
    double n = sqrt(dot3(out, out));
    for (int i = 0; i < 3; i++) out[i] /= n;
}

struct segment_closest contact_closest_segments(const double p0[3], const double p1[3], const double q0[3],
                                                const double q1[3])
{
    double d1[3], d2[3], r[3];
    sub3(p1, p0, d1);
    sub3(q1, q0, d2);
    sub3(p0, q0, r);
    double a = dot3(d1, d1), e = dot3(d2, d2), f = dot3(d2, r);
    double s, t;
    if (a == 0.0 && e == 0.0) {
        s = t = 0.0; /* two points */
    } else if (a == 0.0) {
        s = 0.0; /* p is a point */
        t = clamp01(f / e);
    } else {
        double c = dot3(d1, r);
        if (e == 0.0) {
            t = 0.0; /* q is a point */
            s = clamp01(-c / a);
        } else {
            double b = dot3(d1, d2);
            double denom = a * e - b * b; /* = a e sin^2(angle) >= 0 */
            if (denom > PARALLEL_SIN2 * a * e) {
                s = clamp01((b * f - c * e) / denom);
            } else {
                /* Parallel: every s over the overlap of q's projection is a closest pair.
                 * Take the middle of that overlap on p (or the nearer end when the
                 * projections do not overlap), so the point is centred and continuous. */
                double sq0 = -c / a, sq1 = (b - c) / a; /* q0, q1 projected on p's line */
                double lo = fmin(sq0, sq1), hi = fmax(sq0, sq1);
                lo = clamp01(lo);
                hi = clamp01(hi);
                s = 0.5 * (lo + hi);
            }
            t = (b * s + f) / e;
            if (t < 0.0) {
                t = 0.0;
                s = clamp01(-c / a);
            } else if (t > 1.0) {
                t = 1.0;
                s = clamp01((b - c) / a);
            }
        }
    }
    struct segment_closest out;
    out.s = s;
    out.t = t;
    for (int i = 0; i < 3; i++) {
        out.p[i] = p0[i] + s * d1[i];
        out.q[i] = q0[i] + t * d2[i];
    }
    double dpq[3];
    sub3(out.p, out.q, dpq);
    out.dist_m = sqrt(dot3(dpq, dpq));
    return out;
}

/* Two swept spheres whose axes' closest points are p (segment a0-a1, radius ra) and q (object c0-c1, radius rb).
 * The axes' directions a1 - a0, c1 - c0 are used only when p = q leaves no direction (made there only). */
static struct contact_geom swept_pair(const struct segment_closest *cs, double ra, double rb, const double a0[3],
                                      const double a1[3], const double c0[3], const double c1[3])
{
    struct contact_geom g;
    double n[3];
    sub3(cs->p, cs->q, n);
    if (cs->dist_m > DIST_EPS_M) {
        for (int i = 0; i < 3; i++) n[i] /= cs->dist_m;
    } else {
        /* Axes intersect (a penetration of ra + rb, far outside the pads' data): any normal
         * perpendicular to both axes is as good as another; the sign is arbitrary. */
        double c[3], d_seg[3], d_obj[3];
        sub3(a1, a0, d_seg);
        sub3(c1, c0, d_obj);
        cross3(d_seg, d_obj, c);
        double cn = sqrt(dot3(c, c));
        if (cn > DIST_EPS_M) {
            for (int i = 0; i < 3; i++) n[i] = c[i] / cn;
        } else {
            const double *ref = dot3(d_obj, d_obj) > 0.0 ? d_obj : d_seg;
            if (dot3(ref, ref) > 0.0) {
                any_perpendicular(ref, n);
            } else {
                n[0] = 1.0;
                n[1] = 0.0;
                n[2] = 0.0; /* two coincident points */
            }
        }
    }
    g.depth_m = ra + rb - cs->dist_m;
    g.touching = g.depth_m > 0.0;
    for (int i = 0; i < 3; i++) {
        g.normal[i] = n[i];
        /* midpoint of the object's surface point q + rb n and the segment's p - ra n */
        g.point[i] = 0.5 * ((cs->q[i] + rb * n[i]) + (cs->p[i] - ra * n[i]));
    }
    g.seg_param = cs->s;
    return g;
}

struct contact_geom contact_capsule_cylinder(const double a0[3], const double a1[3], double ra_m, const double c0[3],
                                             const double c1[3], double rc_m)
{
    struct segment_closest cs = contact_closest_segments(a0, a1, c0, c1);
    return swept_pair(&cs, ra_m, rc_m, a0, a1, c0, c1);
}

struct contact_geom contact_line_cylinder(const double a0[3], const double a1[3], const double c0[3],
                                          const double c1[3], double rc_m)
{
    return contact_capsule_cylinder(a0, a1, 0.0, c0, c1, rc_m);
}

struct contact_geom contact_sphere_cylinder(const double centre[3], double radius_m, const double c0[3],
                                            const double c1[3], double rc_m)
{
    struct contact_geom g = contact_capsule_cylinder(centre, centre, radius_m, c0, c1, rc_m);
    g.seg_param = 0.0;
    return g;
}

/* Contact of the sphere of radius r centred at x with the plane, the segment parameter s. */
static struct contact_geom point_plane(const double x[3], double r, double s, const double plane_point[3],
                                       const double plane_n[3])
{
    struct contact_geom g;
    double dx[3];
    sub3(x, plane_point, dx);
    double h = dot3(dx, plane_n); /* height of the centre above the plane */
    g.depth_m = r - h;
    g.touching = g.depth_m > 0.0;
    for (int i = 0; i < 3; i++) {
        g.normal[i] = plane_n[i];
        /* surfaces: the plane at x - h n, the sphere at x - r n; midway is x - (r + h)/2 n */
        g.point[i] = x[i] - 0.5 * (r + h) * plane_n[i];
    }
    g.seg_param = s;
    return g;
}

struct contact_geom contact_capsule_plane(const double a0[3], const double a1[3], double ra_m,
                                          const double plane_point[3], const double plane_n[3])
{
    double d0[3], d1[3];
    sub3(a0, plane_point, d0);
    sub3(a1, plane_point, d1);
    double h0 = dot3(d0, plane_n), h1 = dot3(d1, plane_n);
    /* The height is linear along the axis, so its minimum is at an end, or everywhere. */
    double s = fabs(h0 - h1) <= DIST_EPS_M ? 0.5 : (h0 < h1 ? 0.0 : 1.0);
    double x[3];
    for (int i = 0; i < 3; i++) x[i] = a0[i] + s * (a1[i] - a0[i]);
    return point_plane(x, ra_m, s, plane_point, plane_n);
}

struct contact_geom contact_sphere_plane(const double centre[3], double radius_m, const double plane_point[3],
                                         const double plane_n[3])
{
    return point_plane(centre, radius_m, 0.0, plane_point, plane_n);
}

void contact_restrict_sector(struct contact_geom *g, const double axis[3], double half_angle_rad)
{
    /* The sphere's deepest point is centre - R normal: its direction is -normal. */
    if (-dot3(g->normal, axis) < cos(half_angle_rad)) g->touching = 0;
}

/* Velocity of the material point x of a body with centre com, velocity v, angular velocity w. */
static void point_velocity(const double x[3], const double com[3], const double v[3], const double w[3], double out[3])
{
    double r[3], wr[3];
    sub3(x, com, r);
    cross3(w, r, wr);
    out[0] = v[0] + wr[0], out[1] = v[1] + wr[1], out[2] = v[2] + wr[2];
}

struct contact_motion contact_point_relative_velocity(const double point[3], const double normal[3],
                                                      const double v_seg_point[3], const double com_obj[3],
                                                      const double v_obj[3], const double w_obj[3])
{
    double vrel[3];
    if (v_obj) {
        double vo[3];
        point_velocity(point, com_obj, v_obj, w_obj, vo);
        sub3(v_seg_point, vo, vrel);
    } else { /* the fixed world */
        vrel[0] = v_seg_point[0], vrel[1] = v_seg_point[1], vrel[2] = v_seg_point[2];
    }
    double vn = dot3(vrel, normal);
    struct contact_motion m;
    m.rate_m_per_s = -vn;
    m.v_t_m_per_s[0] = vrel[0] - vn * normal[0];
    m.v_t_m_per_s[1] = vrel[1] - vn * normal[1];
    m.v_t_m_per_s[2] = vrel[2] - vn * normal[2];
    return m;
}

double contact_box_zcylinder_depth(const double lo[3], const double hi[3], double cx, double cy, double rc_m, double z0,
                                   double z1, int *axis)
{
    /* X-Y: the disc against the rectangle */
    double dx = cx < lo[0] ? lo[0] - cx : cx > hi[0] ? cx - hi[0] : 0;
    double dy = cy < lo[1] ? lo[1] - cy : cy > hi[1] ? cy - hi[1] : 0;
    double xy;
    int ax;
    if (dx > 0 || dy > 0) {
        xy = rc_m - hypot(dx, dy);
        ax = dx >= dy ? 0 : 1;
    } else {
        double to_side_x = fmin(cx - lo[0], hi[0] - cx), to_side_y = fmin(cy - lo[1], hi[1] - cy);
        ax = to_side_x <= to_side_y ? 0 : 1;
        xy = rc_m + (ax == 0 ? to_side_x : to_side_y);
    }
    /* Z: the intervals */
    double zz = fmin(z1, hi[2]) - fmax(z0, lo[2]);
    double depth = xy;
    if (xy < 0 && zz < 0) depth = -hypot(xy, zz); /* apart both ways: the gap is the diagonal */
    else if (zz < xy) depth = zz, ax = 2;
    if (axis) *axis = ax;
    return depth;
}
