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

struct contact_geom meter_solid_contact(const struct environment *e, const struct object_state *o, const double a[3],
                                        const double b[3], double r_m, int *feature)
{
    /* the signed distance of a convex body is convex along a line: a golden-section search finds the
     * point of the capsule's axis nearest the block (or deepest in it); 60 steps shrink [0, 1] to 3e-13 */
    const double g = 0.5 * (sqrt(5.0) - 1);
    double lo = 0, hi = 1, n[3], p[3];
    int f;
    for (int k = 0; k < 60; k++) {
        const double s1 = hi - g * (hi - lo), s2 = lo + g * (hi - lo);
        double p1[3], p2[3];
        for (int i = 0; i < 3; i++) p1[i] = a[i] + s1 * (b[i] - a[i]), p2[i] = a[i] + s2 * (b[i] - a[i]);
        if (block_distance(e, o->centre_m, p1, n, &f) <= block_distance(e, o->centre_m, p2, n, &f)) hi = s2;
        else lo = s1;
    }
    const double s = 0.5 * (lo + hi);
    for (int i = 0; i < 3; i++) p[i] = a[i] + s * (b[i] - a[i]);
    struct contact_geom out;
    const double d = block_distance(e, o->centre_m, p, out.normal, feature);
    out.depth_m = r_m - d;
    out.touching = out.depth_m > 0;
    out.seg_param = s;
    /* midway between the capsule's surface (p - r n) and the block's (p - d n) */
    for (int i = 0; i < 3; i++) out.point[i] = p[i] - 0.5 * (r_m + d) * out.normal[i];
    return out;
}
