/* scene_keys.c: the key readers of scene.h (scene_num, scene_str, scene_str_list ..., scene_check_keys):
 * a key of a group read with its type and range checked, every refusal naming file:line: key. Part of
 * the scene reader (scene_internal.h). */
#include "scene.h"
#include "scene_internal.h"
#include <libconfig.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

int scene_check_keys(const struct scene *s, const void *group, const char *what, const char *const *allowed,
                     struct hs_error *err)
{
    const config_setting_t *g = scene_root_or(s, group);
    if (!config_setting_is_group(g)) FAIL(err, s, g, NULL, what, "expected a group { ... }");
    int n = config_setting_length(g);
    for (int i = 0; i < n; i++) {
        const config_setting_t *m = config_setting_get_elem(g, (unsigned)i);
        const char *name = config_setting_name(m);
        int ok = 0;
        for (int k = 0; allowed[k]; k++)
            if (strcmp(allowed[k], name) == 0) ok = 1;
        if (!ok) {
            char list[1024] = "";
            size_t len = 0;
            for (int k = 0; allowed[k]; k++)
                len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", k ? ", " : "", allowed[k]);
            FAIL(err, s, g, m, name, "unknown key in %s (expected one of: %s)", what, list);
        }
    }
    return HS_OK;
}

int scene_refuse_unused(const struct scene *s, const void *group, const char *const *used, const char *who,
                        const char *why, struct hs_error *err)
{
    if (!group) return HS_OK;
    const config_setting_t *g = group;
    int n = config_setting_is_group(g) ? config_setting_length(g) : 0;
    for (int i = 0; i < n; i++) {
        const config_setting_t *m = config_setting_get_elem(g, (unsigned)i);
        const char *name = config_setting_name(m);
        int ok = 0;
        for (int k = 0; used && used[k]; k++)
            if (strcmp(used[k], name) == 0) ok = 1;
        if (ok) continue;
        char list[512] = "";
        size_t len = 0;
        for (int k = 0; used && used[k] && len < sizeof list; k++)
            len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", k ? ", " : "", used[k]);
        FAIL(err, s, g, m, name, "%s does not use this key (%s); it reads %s%s: remove it", who, why,
             used && used[0] ? "only " : "none", list);
    }
    return HS_OK;
}

const void *scene_group(const struct scene *s, const void *group, const char *key)
{
    const config_setting_t *m = config_setting_get_member(scene_root_or(s, group), key);
    return m;
}

/* v as %g, or in full when it is a whole number below 1e18 (%g would show 4294967297 as 4.29497e+09). */
static const char *num_text(double v, char buf[32])
{
    if (v == floor(v) && fabs(v) < 1e18) snprintf(buf, 32, "%.0f", v);
    else snprintf(buf, 32, "%g", v);
    return buf;
}

int scene_num(const struct scene *s, const void *group, const char *key, double dflt, double lo, double hi,
              int required, double *out, struct hs_error *err)
{
    const config_setting_t *g = scene_root_or(s, group);
    const config_setting_t *m = config_setting_get_member(g, key);
    if (!m) {
        if (required) FAIL(err, s, g, NULL, key, "missing (expected a number in [%g, %g])", lo, hi);
        *out = dflt;
        return HS_OK;
    }
    int t = config_setting_type(m);
    double v;
    if (t == CONFIG_TYPE_FLOAT) v = config_setting_get_float(m);
    else if (t == CONFIG_TYPE_INT || t == CONFIG_TYPE_INT64)
        v = (double)config_setting_get_int64(m); /* 64-bit: see widen_ints */
    else FAIL(err, s, g, m, key, "wrong type (expected a number in [%g, %g])", lo, hi);
    if (!isfinite(v) || v < lo || v > hi) {
        char vs[32], ls[32], hs[32]; /* a whole number as written (4294967297, not 4.29497e+09) */
        FAIL(err, s, g, m, key, "%s is out of range (expected %s to %s)", num_text(v, vs), num_text(lo, ls),
             num_text(hi, hs));
    }
    *out = v;
    return HS_OK;
}

int scene_bool(const struct scene *s, const void *group, const char *key, int dflt, int *out, struct hs_error *err)
{
    const config_setting_t *g = scene_root_or(s, group);
    const config_setting_t *m = config_setting_get_member(g, key);
    if (!m) {
        *out = dflt;
        return HS_OK;
    }
    if (config_setting_type(m) != CONFIG_TYPE_BOOL) FAIL(err, s, g, m, key, "wrong type (expected true or false)");
    *out = config_setting_get_bool(m);
    return HS_OK;
}

int scene_str(const struct scene *s, const void *group, const char *key, const char *dflt, const char *const *allowed,
              char *out, size_t n, struct hs_error *err)
{
    const config_setting_t *g = scene_root_or(s, group);
    const config_setting_t *m = config_setting_get_member(g, key);
    const char *v = dflt;
    if (m) {
        if (config_setting_type(m) != CONFIG_TYPE_STRING) FAIL(err, s, g, m, key, "wrong type (expected a \"string\")");
        v = config_setting_get_string(m);
    }
    if (!v) FAIL(err, s, g, NULL, key, "missing (expected a \"string\")");
    if (allowed) {
        int ok = 0;
        char list[512] = "";
        size_t len = 0;
        for (int k = 0; allowed[k]; k++) {
            if (strcmp(allowed[k], v) == 0) ok = 1;
            len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", k ? ", " : "", allowed[k]);
        }
        if (!ok) FAIL(err, s, g, m, key, "'%s' is not one of %s", v, list);
    }
    if (strlen(v) >= n) FAIL(err, s, g, m, key, "too long (at most %zu characters)", n - 1);
    snprintf(out, n, "%s", v);
    return HS_OK;
}

/* scene_str over one of hand.h's name tables, which have n entries and no NULL terminator. */
int scene_str_name(const struct scene *s, const config_setting_t *g, const char *key, const char *dflt,
                   const char *const *names, int n, char *out, size_t len, struct hs_error *err)
{
    const char *list[32 + 1];
    if (n > 32) n = 32;
    for (int i = 0; i < n; i++) list[i] = names[i];
    list[n] = NULL;
    return scene_str(s, g, key, dflt, list, out, len, err);
}

static int is_seq(const config_setting_t *m) { return config_setting_is_list(m) || config_setting_is_array(m); }

int scene_str_list(const struct scene *s, const void *group, const char *key, int (*check)(const char *),
                   char out[][32], int max, int *count, struct hs_error *err)
{
    const config_setting_t *g = scene_root_or(s, group);
    const config_setting_t *m = config_setting_get_member(g, key);
    *count = 0;
    if (!m) return HS_OK;
    if (!is_seq(m)) FAIL(err, s, g, m, key, "wrong type (expected a list of strings [\"a\", \"b\"])");
    int n = config_setting_length(m);
    if (n > max) FAIL(err, s, g, m, key, "%d entries, at most %d", n, max);
    for (int i = 0; i < n; i++) {
        const config_setting_t *e = config_setting_get_elem(m, (unsigned)i);
        if (config_setting_type(e) != CONFIG_TYPE_STRING) FAIL(err, s, g, m, key, "entry %d is not a string", i + 1);
        const char *v = config_setting_get_string(e);
        if (check && check(v) < 0) FAIL(err, s, g, m, key, "unknown name '%s'", v);
        snprintf(out[i], 32, "%s", v);
    }
    *count = n;
    return HS_OK;
}

int scene_num_list(const struct scene *s, const void *group, const char *key, double *out, int max, int *count,
                   struct hs_error *err)
{
    const config_setting_t *g = scene_root_or(s, group);
    const config_setting_t *m = config_setting_get_member(g, key);
    *count = 0;
    if (!m) return HS_OK;
    if (!is_seq(m)) FAIL(err, s, g, m, key, "wrong type (expected a list of numbers [1.0, 2.0])");
    int n = config_setting_length(m);
    if (n > max) FAIL(err, s, g, m, key, "%d entries, at most %d", n, max);
    for (int i = 0; i < n; i++) {
        const config_setting_t *e = config_setting_get_elem(m, (unsigned)i);
        int t = config_setting_type(e);
        if (t == CONFIG_TYPE_FLOAT) out[i] = config_setting_get_float(e);
        else if (t == CONFIG_TYPE_INT || t == CONFIG_TYPE_INT64) out[i] = (double)config_setting_get_int64(e);
        else FAIL(err, s, g, m, key, "entry %d is not a number", i + 1);
        if (!isfinite(out[i])) FAIL(err, s, g, m, key, "entry %d is not finite", i + 1);
    }
    *count = n;
    return HS_OK;
}

/* The i-th element of a list setting (NULL past the end): for runners that walk lists of groups. */
const void *scene_list_elem(const void *list, int i)
{
    const config_setting_t *L = list;
    if (!L || i < 0 || i >= config_setting_length(L)) return NULL;
    return config_setting_get_elem(L, (unsigned)i);
}
