/* scene_node.c: settings as a tree (scene.h): libconfig's settings and configurations under scene.h's
 * names, for the files that read, edit and write libconfig text (the sweeps, handsim plan). Part of the
 * scene reader (scene_internal.h). */
#include "scene.h"
#include "scene_include.h"
#include "scene_internal.h"
#include "scene_ints.h"
#include <libconfig.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- settings as a tree (scene.h): libconfig's functions under scene.h's names --------------------- */

#define N(n) ((config_setting_t *)(n))
#define CN(n) ((const config_setting_t *)(n))

static const int type_of_lib[] = {
    [CONFIG_TYPE_NONE] = SCENE_NONE,   [CONFIG_TYPE_GROUP] = SCENE_GROUP, [CONFIG_TYPE_INT] = SCENE_INT,
    [CONFIG_TYPE_INT64] = SCENE_INT64, [CONFIG_TYPE_FLOAT] = SCENE_FLOAT, [CONFIG_TYPE_STRING] = SCENE_STRING,
    [CONFIG_TYPE_BOOL] = SCENE_BOOL,   [CONFIG_TYPE_ARRAY] = SCENE_ARRAY, [CONFIG_TYPE_LIST] = SCENE_LIST,
};
static const int lib_of_type[] = {
    [SCENE_NONE] = CONFIG_TYPE_NONE,   [SCENE_GROUP] = CONFIG_TYPE_GROUP, [SCENE_INT] = CONFIG_TYPE_INT,
    [SCENE_INT64] = CONFIG_TYPE_INT64, [SCENE_FLOAT] = CONFIG_TYPE_FLOAT, [SCENE_STRING] = CONFIG_TYPE_STRING,
    [SCENE_BOOL] = CONFIG_TYPE_BOOL,   [SCENE_ARRAY] = CONFIG_TYPE_ARRAY, [SCENE_LIST] = CONFIG_TYPE_LIST,
};

enum scene_type scene_node_type(const struct scene_node *n)
{
    if (!n) return SCENE_NONE;
    int t = config_setting_type(CN(n));
    return t >= 0 && t < (int)(sizeof type_of_lib / sizeof *type_of_lib) ? (enum scene_type)type_of_lib[t] : SCENE_NONE;
}

int scene_node_length(const struct scene_node *n) { return config_setting_length(CN(n)); }
struct scene_node *scene_node_elem(const struct scene_node *n, int i)
{
    return i < 0 ? NULL : (struct scene_node *)config_setting_get_elem(CN(n), (unsigned)i);
}
struct scene_node *scene_node_member(const struct scene_node *n, const char *name)
{
    return (struct scene_node *)config_setting_get_member(CN(n), name);
}
struct scene_node *scene_node_parent(const struct scene_node *n)
{
    return (struct scene_node *)config_setting_parent(CN(n));
}
int scene_node_index(const struct scene_node *n) { return config_setting_index(CN(n)); }
const char *scene_node_name(const struct scene_node *n) { return config_setting_name(CN(n)); }
const char *scene_node_file(const struct scene_node *n) { return config_setting_source_file(CN(n)); }
int scene_node_line(const struct scene_node *n) { return scene_line(n); }
int scene_node_int(const struct scene_node *n) { return config_setting_get_int(CN(n)); }
long long scene_node_int64(const struct scene_node *n) { return (long long)config_setting_get_int64(CN(n)); }
double scene_node_float(const struct scene_node *n) { return config_setting_get_float(CN(n)); }
int scene_node_bool(const struct scene_node *n) { return config_setting_get_bool(CN(n)); }
const char *scene_node_string(const struct scene_node *n) { return config_setting_get_string(CN(n)); }
int scene_node_set_int(struct scene_node *n, int v) { return config_setting_set_int(N(n), v) == CONFIG_TRUE ? 0 : -1; }
int scene_node_set_float(struct scene_node *n, double v)
{
    return config_setting_set_float(N(n), v) == CONFIG_TRUE ? 0 : -1;
}
int scene_node_set_bool(struct scene_node *n, int v)
{
    return config_setting_set_bool(N(n), v) == CONFIG_TRUE ? 0 : -1;
}
int scene_node_set_string(struct scene_node *n, const char *v)
{
    return config_setting_set_string(N(n), v) == CONFIG_TRUE ? 0 : -1;
}
struct scene_node *scene_node_add(struct scene_node *g, const char *name, enum scene_type type)
{
    return (struct scene_node *)config_setting_add(N(g), name, lib_of_type[type]);
}
int scene_node_remove(struct scene_node *g, const char *name)
{
    return config_setting_remove(N(g), name) == CONFIG_TRUE ? 0 : -1;
}

struct scene_tree {
    config_t cfg;
    char wide_msg[256]; /* a number beyond 64 bits (scene_ints.h), when wide_line > 0 */
    int wide_line;
};

struct scene_tree *scene_tree_new(enum scene_tree_style style, const char *include_dir)
{
    struct scene_tree *t = malloc(sizeof *t);
    if (!t) return NULL;
    scene_config_prepare(&t->cfg, style == SCENE_TREE_SWEEP ? SCENE_READ_OPTIONS : SCENE_OPTIONS, include_dir);
    t->wide_line = 0;
    t->wide_msg[0] = '\0';
    return t;
}

int scene_tree_read(struct scene_tree *t, const char *path, const char *text)
{
    size_t len = 0;
    char *owned = text ? NULL : scene_read_file(path, &len);
    if (owned && memchr(owned, 0, len)) {
        free(owned);
        owned = NULL;
    } /* binary: config_read_file says so */
    if (!text && !owned) return config_read_file(&t->cfg, path) == CONFIG_TRUE ? 0 : -1;
    char *wide = NULL;
    struct scene_int_error we;
    const char *in = text ? text : owned;
    if (strncmp(in, "\xEF\xBB\xBF", 3) == 0) in += 3; /* a UTF-8 byte-order mark: no part of the first line */
    int w = scene_widen_ints(in, &wide, &we);
    free(owned);
    if (w) {
        t->wide_line = w == -1 ? we.line : 0;
        snprintf(t->wide_msg, sizeof t->wide_msg,
                 w == -1 ? "%s: %s is too large for a whole number (at most 64 bits)" : "out of memory", we.key,
                 we.literal);
        if (w == -2) t->wide_line = 0, snprintf(t->wide_msg, sizeof t->wide_msg, "out of memory");
        return -1;
    }
    int r = config_read_string(&t->cfg, wide) == CONFIG_TRUE ? 0 : -1;
    free(wide);
    return r;
}
const char *scene_tree_error_text(const struct scene_tree *t)
{
    return t->wide_msg[0] ? t->wide_msg : config_error_text(&t->cfg);
}
const char *scene_tree_error_file(const struct scene_tree *t)
{
    return t->wide_msg[0] ? NULL : config_error_file(&t->cfg);
}
int scene_tree_error_line(const struct scene_tree *t)
{
    return t->wide_msg[0] ? t->wide_line : config_error_line(&t->cfg);
}
int scene_tree_error_is_io(const struct scene_tree *t) { return config_error_type(&t->cfg) == CONFIG_ERR_FILE_IO; }
struct scene_node *scene_tree_root(const struct scene_tree *t)
{
    return (struct scene_node *)config_root_setting(&t->cfg);
}
void scene_tree_write(const struct scene_tree *t, FILE *f) { config_write(&t->cfg, f); }
void scene_tree_free(struct scene_tree *t)
{
    if (!t) return;
    config_destroy(&t->cfg);
    free(t);
}
