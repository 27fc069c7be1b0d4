/* meter.c: the pinch meter's data and reading (see meter.h). */
#include "meter.h"
#include "table.h"
#include <math.h>

int meter_load(const char *path, struct meter_params *out, struct hs_error *err)
{
    struct table *t;
    int rc = table_load(path, &t, err);
    if (rc != HS_OK) return rc;
    static const char *const names[3] = {"thickness_cm", "mass_g", "face_radius_cm"};
    static const double to_si[3] = {0.01, 0.001, 0.01}; /* cm -> m, g -> kg, cm -> m */
    double v[3] = {0, 0, 0};
    if (t->nrows != 1)
        rc = hs_fail(err, HS_EINPUT, t->path, t->nrows ? t->line[1] : 0, "",
                     "%d data rows; the meter table has exactly one", t->nrows);
    for (int i = 0; i < 3 && rc == HS_OK; i++) {
        int c = table_col(t, names[i], err);
        if (c < 0) {
            rc = HS_EINPUT;
            break;
        }
        rc = table_double(t, 0, c, &v[i], err);
        if (rc == HS_OK && !(v[i] > 0))
            rc = hs_fail(err, HS_EINPUT, t->path, t->line[0], names[i], "%g: must be positive", v[i]);
    }
    if (rc == HS_OK)
        out->thickness_m = v[0] * to_si[0], out->mass_kg = v[1] * to_si[1], out->face_radius_m = v[2] * to_si[2];
    table_free(t);
    return rc;
}

int meter_environment(const struct meter_params *mp, const double centre_m[3], const double axis[3],
                      struct environment *out)
{
    double len = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    if (!(len > 0) || !isfinite(len)) return -1;
    *out = environment_default();
    out->kind = ENV_METER;
    out->mass_kg = mp->mass_kg;
    out->meter_thickness_m = mp->thickness_m;
    out->meter_face_radius_m = mp->face_radius_m;
    for (int i = 0; i < 3; i++) out->centre_m[i] = centre_m[i], out->meter_axis[i] = axis[i] / len;
    return 0;
}

double meter_reading_N(double thumb_side_N, double index_side_N) { return 0.5 * (thumb_side_N + index_side_N); }

/* The block's signed distance at p (m; < 0 inside) and its outward normal there. The block is the solid
 * cylinder of radius R = face_radius and half-thickness h about the meter's axis a through its centre c:
 * with z = (p - c).a and w = p - c - z a, dx = |w| - R and dz = |z| - h, outside
 * d = |(max(dx, 0), max(dz, 0))| (the rim where dz <= 0, a face where dx <= 0, the edge circle where both
 * are positive), inside d = max(dx, dz). *feature: the nearest one, METER_THUMB_FACE or METER_INDEX_FACE (the
 * sign of z), METER_RIM or METER_EDGE. */
static double block_distance(const struct environment *e, const double c[3], const double p[3], double n_out[3],
                             int *feature)
{
    double r[3], w[3], z = 0, rho2 = 0;
    for (int i = 0; i < 3; i++) r[i] = p[i] - c[i], z += r[i] * e->meter_axis[i];
    for (int i = 0; i < 3; i++) w[i] = r[i] - z * e->meter_axis[i], rho2 += w[i] * w[i];
    const double rho = sqrt(rho2), sz = z >= 0 ? 1 : -1;
    const double dx = rho - e->meter_face_radius_m, dz = fabs(z) - 0.5 * e->meter_thickness_m;
    const double ex = dx > 0 ? dx : 0, ez = dz > 0 ? dz : 0;
    const int outside = dx > 0 || dz > 0;
    const double d = outside ? sqrt(ex * ex + ez * ez) : fmax(dx, dz);
    /* the weights of the radial and the axial direction in the normal */
    double kr, kz;
    if (outside) kr = ex / d, kz = ez / d;
    else kr = dx > dz ? 1 : 0, kz = 1 - kr;
    if (!(rho > 1e-12)) kr = 0, kz = 1; /* on the axis: only a face can be nearest */
    for (int i = 0; i < 3; i++) n_out[i] = kr * (rho > 1e-12 ? w[i] / rho : 0) + kz * sz * e->meter_axis[i];
    *feature = kr == 0 ? (int)sz : kz == 0 ? METER_RIM : METER_EDGE;
    return d;
}

/* One point p(s) = a + s (b - a) of the capsule's axis: the block's signed distance d there, its slope along the
 * axis dd/ds = n.(b - a) (n the gradient of d: the outward normal outside; inside, the normal of the surface
 * nearest, which is what block_distance returns), the feature and the smooth piece of d(s) it lies on (the
 * feature; an edge circle's piece also by the face it borders, whose sign the normal's axial part carries). */
struct axis_sample {
    double s, d_m, slope_m, n[3];
    int feature, piece;
};

static struct axis_sample axis_sample_at(const struct environment *e, const double c[3], const double a[3],
                                         const double ab[3], double s)
{
    struct axis_sample q = {.s = s};
    double p[3], nz = 0;
    for (int i = 0; i < 3; i++) p[i] = a[i] + s * ab[i];
    q.d_m = block_distance(e, c, p, q.n, &q.feature);
    q.slope_m = q.n[0] * ab[0] + q.n[1] * ab[1] + q.n[2] * ab[2];
    for (int i = 0; i < 3; i++) nz += q.n[i] * e->meter_axis[i];
    q.piece = q.feature == METER_EDGE && nz < 0 ? 3 : q.feature;
    return q;
}

/* The next point inside the bracket lo < s* < hi (slope < 0 at lo, > 0 at hi). On one smooth piece, the secant
 * on the slope (the root of the line through (s_lo, g_lo) and (s_hi, g_hi)): exact for a quadratic d, superlinear
 * on a smooth one. Across pieces, where the minimum is often the kink where two surfaces' distances cross
 * (inside the block: the face's depth against the rim's), the crossing of the two tangents,
 * d_lo + g_lo (s - s_lo) = d_hi + g_hi (s - s_hi): exact where both pieces are linear (a face, the mid-plane's
 * V), quadratic near a kink of curved ones. The point is kept at least tol/2 from either end, so a search
 * closing from one side steps past s* and closes the bracket. */
static double axis_next_s(const struct axis_sample *lo, const struct axis_sample *hi, double tol)
{
    double s;
    if (lo->piece == hi->piece) s = lo->s - lo->slope_m * (hi->s - lo->s) / (hi->slope_m - lo->slope_m);
    else s = (hi->d_m - lo->d_m + lo->slope_m * lo->s - hi->slope_m * hi->s) / (lo->slope_m - hi->slope_m);
    if (!(s >= lo->s + 0.5 * tol)) s = lo->s + 0.5 * tol; /* also a NaN from a slope that underflowed */
    if (s > hi->s - 0.5 * tol) s = hi->s - 0.5 * tol;
    return s;
}

/* The point of the axis (s in [0, 1]) of least signed distance to the block. d(s) is convex (the signed distance
 * of a convex body along a line), so its slope rises through [0, 1] and the minimum is where the slope changes
 * sign: at an end if it does not, else inside a bracket [lo, hi] that each sample shrinks (axis_next_s, with a
 * bisection when two samples have not halved the bracket). It stops when the bracket is narrower than
 * AXIS_TOL_S, or at a sample whose slope is below AXIS_FLAT x |b - a|: by convexity, d(s') >= d(s) + g(s)(s' - s),
 * so d there is within AXIS_FLAT |b - a| (5e-14 m for a 5 cm phalanx) of the minimum. Where the minimum is not
 * unique (an axis exactly parallel to a face or to the rim: d constant along a stretch), that is a point of the
 * stretch, as the golden-section search this replaced gave one chosen by roundoff. */
#define AXIS_TOL_S 1e-12
#define AXIS_FLAT 1e-12
static struct axis_sample axis_nearest(const struct environment *e, const double c[3], const double a[3],
                                       const double b[3])
{
    double ab[3];
    for (int i = 0; i < 3; i++) ab[i] = b[i] - a[i];
    const double flat_m = AXIS_FLAT * sqrt(ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]);
    struct axis_sample lo = axis_sample_at(e, c, a, ab, 0), hi = axis_sample_at(e, c, a, ab, 1);
    if (lo.slope_m >= -flat_m) return lo; /* rising (or flat) from the first end */
    if (hi.slope_m <= flat_m) return hi;  /* falling to the second */
    double width_before = 1;              /* the bracket's width two samples ago */
    for (int k = 0; k < 200 && hi.s - lo.s > AXIS_TOL_S; k++) {
        double s = axis_next_s(&lo, &hi, AXIS_TOL_S);
        if (k % 2 == 1) {
            if (hi.s - lo.s > 0.5 * width_before) s = 0.5 * (lo.s + hi.s);
            width_before = hi.s - lo.s;
        }
        const struct axis_sample m = axis_sample_at(e, c, a, ab, s);
        if (fabs(m.slope_m) <= flat_m) return m;
        if (m.slope_m < 0) lo = m;
        else hi = m;
    }
    return lo.d_m <= hi.d_m ? lo : hi;
}

struct contact_geom meter_solid_contact(const struct environment *e, const struct object_state *o, const double a[3],
                                        const double b[3], double r_m, int *feature)
{
    const struct axis_sample q = axis_nearest(e, o->centre_m, a, b);
    struct contact_geom out;
    double p[3];
    for (int i = 0; i < 3; i++) p[i] = a[i] + q.s * (b[i] - a[i]), out.normal[i] = q.n[i];
    *feature = q.feature;
    out.depth_m = r_m - q.d_m;
    out.touching = out.depth_m > 0;
    out.seg_param = q.s;
    /* midway between the capsule's surface (p - r n) and the block's (p - d n) */
    for (int i = 0; i < 3; i++) out.point[i] = p[i] - 0.5 * (r_m + q.d_m) * out.normal[i];
    return out;
}
