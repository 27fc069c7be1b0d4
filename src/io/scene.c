/* scene.c: a scene file (scene.h) loaded: its @includes expanded (scene_include.h), its text read by
 * libconfig, every setting placed back at the file and line it was written at, and the scene-level keys
 * (experiment, time step, outputs, cases) read into struct scene. The key readers are in scene_keys.c,
 * the hand, object and surgery groups in scene_hand.c, the settings as a tree in scene_node.c: these four
 * files are the scene reader, the only module that includes <libconfig.h> (Makefile, OWN_libconfig). */
#include "scene.h"
#include "paths.h"
#include "scene_include.h"
#include "scene_internal.h"
#include "scene_ints.h"
#include <libconfig.h>
#include <stdio.h>
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const hand_keys[] = {"hand_length_cm", "hand_breadth_cm",  "passive",  "passive_dof",
                                        "passive_rows",   "firing_period_ms", "strength", "activation_max",
                                        "surgeries",      "muscle_set",       NULL};
static const char *const output_keys[] = {
    "trajectory", "trajectory_rate_hz", "formats", "frames", "fps", "size", "view", NULL};

const config_setting_t *scene_root_or(const struct scene *s, const void *g)
{
    return g ? (const config_setting_t *)g : config_root_setting((const config_t *)s->cfg);
}

int scene_line(const void *setting)
{
    return setting ? (int)config_setting_source_line((const config_setting_t *)setting) : 0;
}

const char *scene_file_of(const struct scene *s, const config_setting_t *st)
{
    const char *f = st ? config_setting_source_file(st) : NULL;
    return f ? f : s->path;
}

/* "hand.passive" style name of key inside group g */
void scene_key_name(const config_setting_t *g, const char *key, char *out, size_t n)
{
    const char *gn = g ? config_setting_name(g) : NULL;
    if (gn && gn[0]) snprintf(out, n, "%s.%s", gn, key);
    else if (g && config_setting_parent(g) && config_setting_is_list(config_setting_parent(g))) {
        const char *pn = config_setting_name(config_setting_parent(g));
        snprintf(out, n, "%s[%d].%s", pn ? pn : "", config_setting_index(g), key);
    } else snprintf(out, n, "%s", key);
}

/* ---- the file ------------------------------------------------------------------------------ */

void scene_free(struct scene *s)
{
    if (s->cfg) {
        config_destroy((config_t *)s->cfg);
        free(s->cfg);
    }
    s->cfg = NULL;
    if (s->text) {
        scene_text_free(s->text);
        free(s->text);
    }
    s->text = NULL;
}

char *scene_resolved_text(const struct scene *s)
{
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    if (!f) return NULL;
    config_write((const config_t *)s->cfg, f);
    fclose(f);
    return buf;
}

/* The @includes of a scene or sweep file resolve as scene_include.h says; these check that they do
 * (the sweep code checks its files before it reads them). include_dir: unused, the folder of path is
 * the top folder. */
int scene_check_includes(const char *path, const char *include_dir, struct hs_error *err)
{
    (void)include_dir;
    char data[PATH_MAX];
    hs_data_dir(data, sizeof data);
    struct scene_text t;
    int rc = scene_expand(path, NULL, 0, data, &t, err);
    scene_text_free(&t);
    return rc;
}

int scene_check_includes_text(const char *text, size_t len, const char *name, const char *include_dir,
                              struct hs_error *err)
{
    (void)include_dir;
    char data[PATH_MAX];
    hs_data_dir(data, sizeof data);
    struct scene_text t;
    int rc = scene_expand(name, text, len, data, &t, err);
    scene_text_free(&t);
    return rc;
}

/* Every setting's file and line, from the expanded text's line map back to what the user wrote. */
static void relocate(config_setting_t *st, const struct scene_text *t)
{
    if (!st) return;
    const char *f;
    int l;
    scene_text_where(t, (int)st->line, &f, &l);
    st->file = f;
    st->line = (unsigned)l;
    if (config_setting_is_aggregate(st))
        for (int i = 0, n = config_setting_length(st); i < n; i++)
            relocate(config_setting_get_elem(st, (unsigned)i), t);
}

static int scene_parse(struct scene *s, const char *data_dir, struct hs_error *err);

static void scene_names(struct scene *s, const char *path)
{
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", path);
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(s->name, sizeof s->name, "%s", base);
    char *dot = strrchr(s->name, '.');
    if (dot) *dot = '\0';
}

void scene_config_prepare(config_t *cfg, int options, const char *include_dir)
{
    config_init(cfg);
    config_set_options(cfg, options);
    if (include_dir) config_set_include_dir(cfg, include_dir); /* libconfig 1.5 strdup()s it: never NULL */
}

static config_t *new_config(const char *include_dir)
{
    config_t *cfg = malloc(sizeof *cfg);
    if (cfg) scene_config_prepare(cfg, SCENE_OPTIONS, include_dir);
    return cfg;
}

/* Read the expanded text of a scene into s->cfg (s->text keeps the line map the settings point into). */
static int read_expanded(struct scene *s, const char *path, const char *text, size_t len, const char *data_dir,
                         struct hs_error *err)
{
    struct scene_text *t = calloc(1, sizeof *t);
    config_t *cfg = new_config(NULL);
    if (!t || !cfg) {
        free(t);
        free(cfg);
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    s->cfg = cfg;
    s->text = t;
    int rc = scene_expand(path, text, len, data_dir, t, err);
    if (rc) {
        scene_free(s);
        return rc;
    }
    char *wide = NULL;
    struct scene_int_error we;
    int w = scene_widen_ints(t->text, &wide, &we);
    if (w) {
        const char *f;
        int l;
        scene_text_where(t, we.line, &f, &l);
        rc = w == -2 ? hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory")
                     : hs_fail(err, HS_EINPUT, f, l, we.key, "%s is too large for a whole number (at most 64 bits)",
                               we.literal);
        scene_free(s);
        return rc;
    }
    int parsed = config_read_string(cfg, wide);
    free(wide);
    if (parsed != CONFIG_TRUE) {
        const char *f;
        int l;
        scene_text_where(t, config_error_line(cfg), &f, &l);
        char key[128], fix[300];
        const char *why = config_error_text(cfg);
        if (why && strstr(why, "mismatched element type") &&
            scene_mixed_array_hint(t->text, config_error_line(cfg), key, sizeof key, fix, sizeof fix) == 0)
            rc = hs_fail(err, HS_EINPUT, f, l, key, "%s", fix);
        else rc = hs_fail(err, HS_EINPUT, f, l, "", "%s", why);
        scene_free(s);
        return rc;
    }
    relocate(config_root_setting(cfg), t);
    return HS_OK;
}

int scene_load_text(const char *text, size_t len, const char *name, const char *include_dir, const char *data_dir,
                    struct scene *s, struct hs_error *err)
{
    (void)include_dir;
    scene_names(s, name);
    if (memchr(text, 0, len) || text[len] != '\0')
        return hs_fail(err, HS_EINPUT, name, 0, "", "binary data (NUL byte): not a scene file");
    int rc = read_expanded(s, name, text, len, data_dir, err);
    return rc ? rc : scene_parse(s, data_dir, err);
}

int scene_load(const char *path, const char *data_dir, struct scene *s, struct hs_error *err)
{
    scene_names(s, path);
    FILE *probe = fopen(path, "rb");
    if (!probe) return hs_fail(err, HS_EINPUT, path, 0, "", "cannot open the scene file");
    int c, nul = 0;
    while ((c = fgetc(probe)) != EOF)
        if (c == 0) {
            nul = 1;
            break;
        }
    fclose(probe);
    if (nul) return hs_fail(err, HS_EINPUT, path, 0, "", "binary data (NUL byte): not a scene file");
    if (strlen(path) >= PATH_MAX)
        return hs_fail(err, HS_EINPUT, "", 0, "", "the scene file's path is longer than %d characters", PATH_MAX - 1);
    int rc = read_expanded(s, path, NULL, 0, data_dir, err);
    return rc ? rc : scene_parse(s, data_dir, err);
}

/* The keys of a scene read into s (s->cfg holds the parsed file). */
static int scene_parse(struct scene *s, const char *data_dir, struct hs_error *err)
{
    config_t *cfg = s->cfg;
    const config_setting_t *root = config_root_setting(cfg);
    s->root = root;
    int rc;
    if ((rc = scene_str(s, root, "experiment", NULL, NULL, s->experiment, sizeof s->experiment, err))) return rc;
    if ((rc = scene_str(s, root, "title", s->name, NULL, s->title, sizeof s->title, err))) return rc;
    model_spec_default(&s->hand);
    snprintf(s->hand.data_dir, sizeof s->hand.data_dir, "%s", data_dir);
    const config_setting_t *hg = config_setting_get_member(root, "hand");
    if (hg) {
        if ((rc = scene_check_keys(s, hg, "hand", hand_keys, err))) return rc;
        if ((rc = scene_read_hand(s, hg, &s->hand, err))) return rc;
    }
    double v;
    if ((rc = scene_num(s, root, "time_step_ms", 1.0, 0.001, 1000, 0, &v, err))) return rc;
    s->dt_s = 0.001 * v;
    /* the dynamic step's scheme (docs/model.md, "Second-order step"); backward Euler unless asked */
    static const char *const integrators[] = {"backward_euler", "extrapolated_euler", NULL};
    char integrator[32];
    if ((rc = scene_str(s, root, "integrator", "backward_euler", integrators, integrator, sizeof integrator, err)))
        return rc;
    s->second_order = strcmp(integrator, integrators[1]) == 0;
    if ((rc = scene_num(s, root, "duration_s", 0, 0, 3600, 0, &s->duration_s, err))) return rc;
    /* 0 is the "not given" of s->duration_s (the experiment's default), so an explicit 0 would
     * silently mean the default; a step longer than the duration would take no step at all */
    const config_setting_t *dm = config_setting_get_member(root, "duration_s");
    if (dm && !(s->duration_s > 0))
        FAIL(err, s, root, dm, "duration_s",
             "%g s: a run needs a duration above 0 (leave the key out for the "
             "experiment's default)",
             s->duration_s);
    if (dm && s->dt_s > s->duration_s * (1 + 1e-9))
        FAIL(err, s, root,
             config_setting_get_member(root, "time_step_ms") ? config_setting_get_member(root, "time_step_ms") : dm,
             "time_step_ms", "a step of %g ms is longer than the run's duration of %g s: no step would be taken",
             1e3 * s->dt_s, s->duration_s);
    if ((rc = scene_num(s, root, "wall_limit_s", 0, 0, 1e6, 0, &s->wall_limit_s, err))) return rc;
    s->object = environment_default();
    const config_setting_t *og = config_setting_get_member(root, "object");
    if (og) {
        if ((rc = scene_read_object(s, og, &s->object, err))) return rc;
    }
    s->fps = 30;
    s->traj_rate_hz = 200;
    s->traj_formats = 1 | 2; /* csv and mot: output.h TRAJ_CSV | TRAJ_MOT */
    s->frame_w = 640, s->frame_h = 480;
    snprintf(s->view, sizeof s->view, "side");
    const config_setting_t *out = config_setting_get_member(root, "outputs");
    if (out) {
        static const char *const views[] = {"side", "palmar", "front", NULL};
        char size[32];
        if ((rc = scene_check_keys(s, out, "outputs", output_keys, err))) return rc;
        if ((rc = scene_bool(s, out, "trajectory", 1, &s->want_trajectory, err))) return rc;
        if ((rc = scene_bool(s, out, "frames", 0, &s->want_frames, err))) return rc;
        if ((rc = scene_num(s, out, "trajectory_rate_hz", 200, 1, 1e6, 0, &s->traj_rate_hz, err))) return rc;
        if (config_setting_get_member(out, "formats")) {
            static const char *const fmts[] = {"csv", "mot", "sto"};
            char got[3][32];
            int nf = 0;
            if ((rc = scene_str_list(s, out, "formats", NULL, got, 3, &nf, err))) return rc;
            s->traj_formats = 0;
            for (int i = 0; i < nf; i++) {
                int k = 0;
                while (k < 3 && strcmp(got[i], fmts[k])) k++;
                if (k == 3)
                    FAIL(err, s, out, config_setting_get_member(out, "formats"), "formats",
                         "'%s' is not a trajectory format (csv, mot, sto)", got[i]);
                s->traj_formats |= 1u << k;
            }
            if (!s->traj_formats)
                FAIL(err, s, out, config_setting_get_member(out, "formats"), "formats",
                     "empty: name at least one of csv, mot, sto (or set trajectory = false)");
        }
        if ((rc = scene_num(s, out, "fps", 30, 1, 10000, 0, &s->fps, err))) return rc;
        if ((rc = scene_str(s, out, "view", "side", views, s->view, sizeof s->view, err))) return rc;
        if ((rc = scene_str(s, out, "size", "640x480", NULL, size, sizeof size, err))) return rc;
        int used = -1;
        if (sscanf(size, "%dx%d%n", &s->frame_w, &s->frame_h, &used) != 2 || used < 0 || size[used] != '\0' ||
            s->frame_w < 16 || s->frame_h < 16 || s->frame_w > 8192 || s->frame_h > 8192)
            FAIL(err, s, out, config_setting_get_member(out, "size"), "size", "'%s' is not WIDTHxHEIGHT (16..8192)",
                 size);
    } else s->want_trajectory = 1;
    const config_setting_t *cases = config_setting_get_member(root, "cases");
    if (cases) {
        if (!config_setting_is_list(cases))
            FAIL(err, s, root, cases, "cases", "expected a list of groups ( { name = \"1\"; ... }, ... )");
        int n = config_setting_length(cases);
        if (n > SCENE_MAX_CASES) FAIL(err, s, root, cases, "cases", "%d cases, at most %d", n, SCENE_MAX_CASES);
        for (int i = 0; i < n; i++) {
            const config_setting_t *e = config_setting_get_elem(cases, (unsigned)i);
            if (!config_setting_is_group(e))
                FAIL(err, s, root, cases, "cases", "case %d is not a group { ... }", i + 1);
            char nm[64];
            if ((rc = scene_str(s, e, "name", NULL, NULL, nm, sizeof nm, err))) return rc;
            for (const char *p = nm; *p; p++)
                if (!(p[0] == '_' || p[0] == '-' || p[0] == '.' || (p[0] >= '0' && p[0] <= '9') ||
                      (p[0] >= 'a' && p[0] <= 'z') || (p[0] >= 'A' && p[0] <= 'Z')))
                    FAIL(err, s, e, config_setting_get_member(e, "name"), "name",
                         "'%s': case names may hold letters, digits, '_', '-' and '.' only", nm);
            /* case names become file and folder names (trajectory_<case>.csv, frames/<case>/): "..",
             * "." or a hidden name would leave or hide in the output folder */
            if (!nm[0]) FAIL(err, s, e, config_setting_get_member(e, "name"), "name", "empty: a case needs a name");
            if (nm[0] == '.')
                FAIL(err, s, e, config_setting_get_member(e, "name"), "name",
                     "'%s': a case name may not start with '.' (it names files in the output folder)", nm);
            for (int k = 0; k < s->ncases; k++)
                if (strcmp(s->case_name[k], nm) == 0)
                    FAIL(err, s, e, config_setting_get_member(e, "name"), "name", "case '%s' appears twice", nm);
            snprintf(s->case_name[s->ncases], sizeof s->case_name[0], "%s", nm);
            s->case_setting[s->ncases++] = e;
        }
    }
    /* a scene-level object is complete by itself unless cases fill it in (scene_case_object checks those) */
    if (og && s->ncases == 0 && (rc = scene_check_object(s, og, &s->object, err))) return rc;
    return HS_OK;
}
