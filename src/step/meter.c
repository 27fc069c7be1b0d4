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
