/* scene_internal.h: what the files of the scene reader share (scene.c the file and its top-level keys,
 * scene_keys.c the key readers, scene_hand.c the hand, object and surgery groups, scene_node.c libconfig's
 * settings under scene.h's names). Not part of scene.h: these take libconfig's own types, and only the
 * scene reader's files may include <libconfig.h> (Makefile, OWN_libconfig). */
#ifndef HANDSIM_SCENE_INTERNAL_H
#define HANDSIM_SCENE_INTERNAL_H

#include "scene.h"
#include <libconfig.h>
#include <stddef.h>

/* group, or the root setting of s when group is NULL */
const config_setting_t *scene_root_or(const struct scene *s, const void *g);
/* the file a setting was written in (its @include's, scene_include.h), else the scene's path */
const char *scene_file_of(const struct scene *s, const config_setting_t *st);
/* "hand.passive" style name of key inside group g ("surgeries[0].kind" for a list element's) */
void scene_key_name(const config_setting_t *g, const char *key, char *out, size_t n);

/* Fail with HS_EINPUT at setting st (else group g) of s: "file:line: group.key: message". */
#define FAIL(err, s, g, st, key, ...)                                                               \
    do {                                                                                            \
        char kn_[160];                                                                              \
        scene_key_name((g), (key), kn_, sizeof kn_);                                                \
        const config_setting_t *w_ = (st) ? (st) : (g);                                             \
        return hs_fail((err), HS_EINPUT, scene_file_of((s), w_), scene_line(w_), kn_, __VA_ARGS__); \
    } while (0)

/* scene_str over one of hand.h's name tables, which have n entries and no NULL terminator. */
int scene_str_name(const struct scene *s, const config_setting_t *g, const char *key, const char *dflt,
                   const char *const *names, int n, char *out, size_t len, struct hs_error *err);

/* scene_hand.c: the hand keys of group g over h (values absent from g keep h's); the object group g
 * over e; a complete object (a cylinder's size, a free one's mass, a plane's normal). */
int scene_read_hand(const struct scene *s, const config_setting_t *g, struct model_spec *h, struct hs_error *err);
int scene_read_object(const struct scene *s, const config_setting_t *g, struct environment *e, struct hs_error *err);
int scene_check_object(const struct scene *s, const config_setting_t *g, const struct environment *e,
                       struct hs_error *err);

/* How scenes are read and written back (the run record's scene.cfg, a sweep variant's scene):
 * groups as "name :", braces on their own lines. A sweep file is only read, without those two. */
#define SCENE_READ_OPTIONS (CONFIG_OPTION_AUTOCONVERT | CONFIG_OPTION_SEMICOLON_SEPARATORS)
#define SCENE_OPTIONS \
    (SCENE_READ_OPTIONS | CONFIG_OPTION_COLON_ASSIGNMENT_FOR_GROUPS | CONFIG_OPTION_OPEN_BRACE_ON_SEPARATE_LINE)

/* config_init with the options, and the include folder when given */
void scene_config_prepare(config_t *cfg, int options, const char *include_dir);

#endif
