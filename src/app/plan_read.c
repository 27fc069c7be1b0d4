/* plan_read.c: the profile and the plan files of handsim plan, read through scene.c (so every
 * complaint names file:line: key) into struct plan. Contract: on HS_OK every intervention, task and
 * object is checked (names, kinds, muscles, targets) and the profile's hand and the plan's parameter
 * list are held as libconfig text for the generated scenes and sweeps; what only the model or the
 * sweep loader can judge is checked later, on the generated files (plan_check_unit, sweep_load). */
#define _XOPEN_SOURCE 700 /* realpath */
#include "plan_internal.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the plan ------------------------------------------------------------------------------ */

const char *const plan_kind_names[] = {
    "tip_pinch", "reciprocal", "lateral_pinch", "palmar_grasp", "key_pinch_meter", "tip_pinch_meter", NULL};
/* what each task's figure is, its unit, and which way is better */
const char *const plan_kind_figure[] = {"posture error (RMS over the targeted joints)",
                                        "posture error (RMS over the targeted joints)",
                                        "pinch force with a stable IP",
                                        "objects held",
                                        "key pinch on the meter with the index stable",
                                        "tip pinch on the meter with the index stable"};
const char *const plan_kind_unit[] = {"deg", "deg", "N", "pct", "N", "N"};
const int plan_kind_higher_better[] = {0, 0, 1, 1, 1, 1};

int plan_kind_is_meter(enum plan_kind kind) { return kind == KIND_KEY_METER || kind == KIND_TIP_METER; }

int plan_kind_has_pattern(enum plan_kind kind) { return kind == KIND_LATERAL || plan_kind_is_meter(kind); }

static const char *const patterns[] = {"AdP", "FPL", "alternative", "optimized", NULL};

static int valid_name(const char *s)
{
    if (!s[0] || s[0] == '.') return 0;
    for (const char *p = s; *p; p++)
        if (!(*p == '_' || *p == '-' || *p == '.' || (*p >= '0' && *p <= '9') || (*p >= 'a' && *p <= 'z') ||
              (*p >= 'A' && *p <= 'Z')))
            return 0;
    return 1;
}

static int check_muscle(const char *m) { return hs_muscle_from_abbr(m); }

/* A file read through scene.c as a scene with no experiment of its own: "experiment" is appended
 * after its last line, so every line keeps its number. */
static int load_as_scene(const char *path, const char *data_dir, struct scene *sc, struct hs_error *err)
{
    size_t len = 0;
    char *text = fs_read_whole_file(path, &len);
    if (!text) return hs_fail(err, HS_EINPUT, path, 0, "", "cannot read the file: %s", strerror(errno));
    if (memchr(text, 0, len)) {
        free(text);
        return hs_fail(err, HS_EINPUT, path, 0, "", "binary data (NUL byte)");
    }
    static const char tail[] = "\nexperiment = \"plan\";\n";
    char *all = malloc(len + sizeof tail);
    if (!all) {
        free(text);
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    memcpy(all, text, len);
    memcpy(all + len, tail, sizeof tail);
    free(text);
    int r = scene_load_text(all, len + sizeof tail - 1, path, NULL, data_dir, sc, err);
    free(all);
    return r;
}

/* "interventions[1].name": where key of list element g is, as scene.c names it in its messages */
static const char *kn(const struct scene_node *g, const char *key)
{
    static char buf[4][192];
    static int next;
    char *b = buf[next++ % 4];
    const struct scene_node *up = g ? scene_node_parent(g) : NULL;
    const char *ln = up ? scene_node_name(up) : NULL;
    if (g && ln && (scene_node_type(up) == SCENE_LIST)) {
        const struct scene_node *upup = scene_node_parent(up);
        const char *gn = upup && scene_node_parent(upup) && (scene_node_type(scene_node_parent(upup)) == SCENE_LIST)
                             ? scene_node_name(scene_node_parent(upup))
                             : NULL;
        if (gn)
            snprintf(b, sizeof buf[0], "%s[%d].%s[%d].%s", gn, scene_node_index(upup), ln, scene_node_index(g), key);
        else snprintf(b, sizeof buf[0], "%s[%d].%s", ln, scene_node_index(g), key);
    } else snprintf(b, sizeof buf[0], "%s", key);
    return b;
}

static int read_surgeries(const struct scene *sc, const void *g, struct intervention *iv, struct hs_error *err)
{
    const struct scene_node *L = scene_group(sc, g, "surgeries");
    if (!L) return HS_OK;
    if (!(scene_node_type(L) == SCENE_LIST))
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(L), "surgeries",
                       "expected a list of groups ( { kind = ...; }, ... )");
    static const char *const keys[] = {"kind", "dof", "angle_deg", "muscle", "arms_cm", NULL};
    static const char *const kinds[] = {"zancolli_lasso", "intrinsicplasty", "fusion", "transfer", NULL};
    int r;
    for (int k = 0; k < scene_node_length(L); k++) {
        const struct scene_node *s = scene_list_elem(L, k);
        if (!(scene_node_type(s) == SCENE_GROUP))
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(s), "surgeries",
                           "entry %d is not a group { kind = ...; }", k + 1);
        char kind[32], dof[32], mus[32];
        if ((r = scene_check_keys(sc, s, "surgeries", keys, err))) return r;
        if ((r = scene_str(sc, s, "kind", NULL, kinds, kind, sizeof kind, err))) return r;
        if (strcmp(kind, "fusion") == 0) {
            double a;
            if ((r = scene_str(sc, s, "dof", NULL, NULL, dof, sizeof dof, err))) return r;
            if (hs_dof_from_name(dof) < 0)
                return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, s, "dof")), kn(s, "dof"),
                               "'%s' is not a DoF", dof);
            if ((r = scene_num(sc, s, "angle_deg", 0, -90, 120, 1, &a, err))) return r;
            if (strcmp(dof, "IP_flex") == 0) iv->ip_fused = 1, iv->ip_angle_deg = a;
        } else if (strcmp(kind, "transfer") == 0) {
            if ((r = scene_str(sc, s, "muscle", NULL, NULL, mus, sizeof mus, err))) return r;
            if (hs_muscle_from_abbr(mus) < 0)
                return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, s, "muscle")), kn(s, "muscle"),
                               "'%s' is not a muscle", mus);
            const void *arms = scene_group(sc, s, "arms_cm");
            if (!arms)
                return hs_fail(err, HS_EINPUT, sc->path, scene_line(s), kn(s, "arms_cm"),
                               "a transfer needs arms_cm = { DOF = cm; }");
            const char *dofs[DOF_COUNT + 1];
            for (int d = 0; d < DOF_COUNT; d++) dofs[d] = hs_dof_name[d];
            dofs[DOF_COUNT] = NULL;
            if ((r = scene_check_keys(sc, arms, "arms_cm", dofs, err))) return r;
            for (int d = 0; d < DOF_COUNT; d++) {
                double v;
                if ((r = scene_num(sc, arms, hs_dof_name[d], 0, -5, 5, 0, &v, err))) return r;
            }
        }
        if (iv->surgeries.n) plan_sb_add(&iv->surgeries, ", ");
        plan_emit_value(&iv->surgeries, s, 0);
    }
    return HS_OK;
}

static int read_interventions(const struct scene *sc, struct plan *p, struct hs_error *err)
{
    const struct scene_node *L = scene_group(sc, NULL, "interventions");
    if (!L || !(scene_node_type(L) == SCENE_LIST) || scene_node_length(L) < 1)
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(L), "interventions",
                       "%s (expected a list of groups ( { name = \"none\"; }, ... ))",
                       L ? "not a non-empty list" : "missing");
    if (scene_node_length(L) > PLAN_MAX_INTERVENTIONS)
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(L), "interventions", "%d entries, at most %d",
                       scene_node_length(L), PLAN_MAX_INTERVENTIONS);
    static const char *const keys[] = {"name", "surgeries", "lateral_pattern", "muscles", NULL};
    int r;
    for (int i = 0; i < scene_node_length(L); i++) {
        const struct scene_node *g = scene_list_elem(L, i);
        struct intervention *iv = &p->iv[p->nint++];
        iv->line = scene_line(g);
        if (!(scene_node_type(g) == SCENE_GROUP))
            return hs_fail(err, HS_EINPUT, sc->path, iv->line, "interventions",
                           "entry %d is not a group { name = ...; }", i + 1);
        if ((r = scene_check_keys(sc, g, "interventions", keys, err))) return r;
        if ((r = scene_str(sc, g, "name", NULL, NULL, iv->name, sizeof iv->name, err))) return r;
        const void *nm = scene_group(sc, g, "name");
        if (!valid_name(iv->name))
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(nm), kn(g, "name"),
                           "'%s': names may hold letters, digits, '_', '-' and '.' only (not starting with '.')",
                           iv->name);
        for (int j = 0; j < p->nint - 1; j++)
            if (strcmp(p->iv[j].name, iv->name) == 0)
                return hs_fail(err, HS_EINPUT, sc->path, scene_line(nm), kn(g, "name"),
                               "intervention '%s' appears twice", iv->name);
        if ((r = read_surgeries(sc, g, iv, err))) return r;
        if ((r = scene_str(sc, g, "lateral_pattern", iv->ip_fused ? "AdP" : "optimized", patterns, iv->pattern,
                           sizeof iv->pattern, err)))
            return r;
        if (!iv->ip_fused && (strcmp(iv->pattern, "AdP") == 0 || strcmp(iv->pattern, "FPL") == 0))
            return hs_fail(
                err, HS_EINPUT, sc->path, scene_line(scene_group(sc, g, "lateral_pattern")), kn(g, "lateral_pattern"),
                "'%s' is a pattern of the fused thumb: the intervention needs a fusion of IP_flex", iv->pattern);
        if ((r = scene_str_list(sc, g, "muscles", check_muscle, iv->muscles, MUS_COUNT, &iv->nmuscles, err))) return r;
        if (scene_group(sc, g, "muscles") && iv->nmuscles == 0)
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, g, "muscles")), kn(g, "muscles"),
                           "empty: name at least one muscle");
    }
    return HS_OK;
}

/* A posture task's targets and muscles (tip pinch, reciprocal): the seed paper's by default
 * (docs/experiments.md, finger), with the muscles the paper stimulates for each. */
static int read_finger_task(const struct scene *sc, const struct scene_node *g, struct task *t, struct hs_error *err)
{
    static const char *const target_keys[] = {"MCP", "PIP", "DIP", "MCP_add", NULL};
    static const double tip[4] = {40, 45, 15, NAN}, rec[4] = {90, 0, 0, NAN};
    int r;
    memcpy(t->target_deg, t->kind == KIND_TIP_PINCH ? tip : rec, sizeof tip);
    const void *tg = scene_group(sc, g, "target_deg");
    if (tg) {
        if ((r = scene_check_keys(sc, tg, "target_deg", target_keys, err))) return r;
        for (int d = 0; d < 4; d++) {
            t->target_deg[d] = NAN;
            if (scene_group(sc, tg, target_keys[d]) &&
                (r = scene_num(sc, tg, target_keys[d], 0, -90, 120, 1, &t->target_deg[d], err)))
                return r;
        }
        if (scene_node_length(tg) == 0)
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(tg), kn(g, "target_deg"),
                           "empty: name at least one DoF");
    }
    if ((r = scene_str_list(sc, g, "muscles", check_muscle, t->muscles, MUS_COUNT, &t->nmuscles, err))) return r;
    if (!t->nmuscles) {
        static const char *const tipm[] = {"FDS", "EI", "EDC", "PI1"}, *const recm[] = {"FDS", "EI"};
        t->nmuscles = t->kind == KIND_TIP_PINCH ? 4 : 2;
        for (int m = 0; m < t->nmuscles; m++)
            snprintf(t->muscles[m], 32, "%s", t->kind == KIND_TIP_PINCH ? tipm[m] : recm[m]);
    }
    return HS_OK;
}

/* A grasp's objects: the seed paper's light and medium cylinders, each near and far along the palm
 * (palmar_dynamic.cfg cases 1, 2, 4, 5), unless the task lists its own. */
static int read_grasp_task(const struct scene *sc, const struct scene_node *g, struct task *t, struct hs_error *err)
{
    static const char *const object_keys[] = {"diameter_cm", "mass_kg", "x_cm", "y_cm", "ei_act", NULL};
    const struct scene_node *O = scene_group(sc, g, "objects");
    if (!O) {
        static const struct grasp_object dflt[4] = {
            {4, 0.3, 9.5, 3.8, 0.08}, {4, 0.3, 13.5, 3.8, 0.25}, {6, 0.9, 10.5, 4.8, 0.18}, {6, 0.9, 14.5, 4.8, 0.35}};
        memcpy(t->obj, dflt, sizeof dflt);
        t->nobj = 4;
        return HS_OK;
    }
    if (!(scene_node_type(O) == SCENE_LIST) || scene_node_length(O) < 1 || scene_node_length(O) > PLAN_MAX_OBJECTS)
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(O), kn(g, "objects"),
                       "expected a list of 1 to %d groups ( { diameter_cm = 4.0; x_cm = 10.0; }, ... )",
                       PLAN_MAX_OBJECTS);
    int r;
    for (int k = 0; k < scene_node_length(O); k++) {
        const struct scene_node *e = scene_list_elem(O, k);
        struct grasp_object *ob = &t->obj[t->nobj++];
        if (!(scene_node_type(e) == SCENE_GROUP))
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(e), "objects", "entry %d is not a group", k + 1);
        if ((r = scene_check_keys(sc, e, "objects", object_keys, err))) return r;
        if ((r = scene_num(sc, e, "diameter_cm", 0, 1, 15, 1, &ob->diameter_cm, err))) return r;
        if ((r = scene_num(sc, e, "mass_kg", 0.3, 0.001, 50, 0, &ob->mass_kg, err))) return r;
        if ((r = scene_num(sc, e, "x_cm", 0, 0, 30, 1, &ob->x_cm, err))) return r;
        /* on the palm, as the paper's cylinders: y = 1.8 cm + the radius */
        if ((r = scene_num(sc, e, "y_cm", 1.8 + ob->diameter_cm / 2, -100, 100, 0, &ob->y_cm, err))) return r;
        if ((r = scene_num(sc, e, "ei_act", 0.2, 0, 1, 0, &ob->ei_act, err))) return r;
    }
    return HS_OK;
}

/* One task: its kind, the keys its kind accepts, its name (unique in the plan), its draws and the kind's own
 * keys. The meter tasks accept starts (the optimized pattern's, as the scene's), optimize and draws only. */
static int read_task(const struct scene *sc, const struct scene_node *g, struct plan *p, struct task *t,
                     struct hs_error *err)
{
    static const char *const finger_keys[] = {"kind",    "name",    "draws",  "target_deg",
                                              "muscles", "act_max", "starts", NULL};
    static const char *const lateral_keys[] = {"kind", "name", "draws", "starts", NULL};
    static const char *const meter_keys[] = {"kind", "name", "draws", "starts", "optimize", "effort", NULL};
    static const char *const grasp_keys[] = {"kind", "name", "draws", "act_max", "objects", NULL};
    char kind[32];
    int r;
    if ((r = scene_str(sc, g, "kind", NULL, plan_kind_names, kind, sizeof kind, err))) return r;
    for (int k = 0; plan_kind_names[k]; k++)
        if (strcmp(kind, plan_kind_names[k]) == 0) t->kind = (enum plan_kind)k;
    const char *const *keys = plan_kind_is_meter(t->kind) ? meter_keys
                              : t->kind == KIND_LATERAL   ? lateral_keys
                              : t->kind == KIND_GRASP     ? grasp_keys
                                                          : finger_keys;
    if ((r = scene_check_keys(sc, g, "tasks", keys, err))) return r;
    if ((r = scene_str(sc, g, "name", kind, NULL, t->name, sizeof t->name, err))) return r;
    if (!valid_name(t->name))
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(g), kn(g, "name"),
                       "'%s': letters, digits, '_', '-' and '.' only", t->name);
    for (int j = 0; j < p->ntask - 1; j++)
        if (strcmp(p->task[j].name, t->name) == 0)
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(g), kn(g, "name"),
                           "task '%s' appears twice (give each a name)", t->name);
    if ((r = scene_num(sc, g, "draws", p->draws, 1, PLAN_MAX_DRAWS, 0, &t->draws, err))) return r;
    if (t->draws != floor(t->draws))
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(scene_group(sc, g, "draws")), kn(g, "draws"),
                       "%g is not a whole number", t->draws);
    if ((r = scene_num(sc, g, "act_max", 1.0, 0.01, 1, 0, &t->act_max, err))) return r;
    if ((r = scene_num(sc, g, "starts", plan_kind_has_pattern(t->kind) ? 2 : 4, 1, 64, 0, &t->starts, err))) return r;
    int optimize = 1;
    if (plan_kind_is_meter(t->kind) && (r = scene_bool(sc, g, "optimize", 1, &optimize, err))) return r;
    t->no_search = !optimize;
    static const char *const efforts[] = {"full", "strongest_held", NULL};
    char effort[32] = "full";
    if (plan_kind_is_meter(t->kind) && (r = scene_str(sc, g, "effort", "full", efforts, effort, sizeof effort, err)))
        return r;
    t->effort_search = strcmp(effort, "strongest_held") == 0;
    if (t->kind == KIND_TIP_PINCH || t->kind == KIND_RECIPROCAL) return read_finger_task(sc, g, t, err);
    if (t->kind == KIND_GRASP) return read_grasp_task(sc, g, t, err);
    return HS_OK;
}

static int read_tasks(const struct scene *sc, struct plan *p, struct hs_error *err)
{
    const struct scene_node *L = scene_group(sc, NULL, "tasks");
    if (!L || !(scene_node_type(L) == SCENE_LIST) || scene_node_length(L) < 1)
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(L), "tasks",
                       "%s (expected a list of groups ( { kind = \"lateral_pinch\"; }, ... ))",
                       L ? "not a non-empty list" : "missing");
    if (scene_node_length(L) > PLAN_MAX_TASKS)
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(L), "tasks", "%d entries, at most %d", scene_node_length(L),
                       PLAN_MAX_TASKS);
    for (int i = 0; i < scene_node_length(L); i++) {
        const struct scene_node *g = scene_list_elem(L, i);
        struct task *t = &p->task[p->ntask++];
        if (!(scene_node_type(g) == SCENE_GROUP))
            return hs_fail(err, HS_EINPUT, sc->path, scene_line(g), "tasks", "entry %d is not a group { kind = ...; }",
                           i + 1);
        int r = read_task(sc, g, p, t, err);
        if (r) return r;
    }
    return HS_OK;
}

/* The profile: one hand group, kept as text for the generated scenes (passive_rows made absolute:
 * it is resolved beside the file that names it, which the generated scenes are not). */
int plan_read_profile(const char *path, const char *data_dir, struct plan *p, struct hs_error *err)
{
    static struct scene sc;
    int r = load_as_scene(path, data_dir, &sc, err);
    static const char *const keys[] = {"hand", "experiment", NULL};
    if (!r) r = scene_check_keys(&sc, NULL, "a profile", keys, err);
    const struct scene_node *h = r ? NULL : scene_group(&sc, NULL, "hand");
    if (!r && !h) r = hs_fail(err, HS_EINPUT, path, 0, "hand", "missing: a profile is one hand = { ... }; group");
    for (int i = 0; !r && i < scene_node_length(h); i++) {
        const struct scene_node *m = scene_node_elem(h, i);
        const char *name = scene_node_name(m);
        if (strcmp(name, "surgeries") == 0) {
            for (int k = 0; k < scene_node_length(m); k++) {
                if (k) plan_sb_add(&p->hand_surgeries, ", ");
                plan_emit_value(&p->hand_surgeries, scene_node_elem(m, k), 0);
            }
            continue;
        }
        plan_sb_add(&p->hand, "  %s = ", name);
        if (strcmp(name, "passive_rows") == 0 && scene_node_string(m)[0] != '/') {
            const char *f = scene_node_file(m);
            f = f ? f : path;
            const char *sl = strrchr(f, '/');
            char rel[PATH_MAX * 2], abs[PATH_MAX];
            snprintf(rel, sizeof rel, "%.*s%s%s", sl ? (int)(sl - f) : 1, sl ? f : ".", "/", scene_node_string(m));
            plan_emit_string(&p->hand, realpath(rel, abs) ? abs : rel);
        } else plan_emit_value(&p->hand, m, 0);
        plan_sb_add(&p->hand, ";\n");
    }
    scene_free(&sc);
    return r;
}

int plan_read_plan(const char *path, const char *data_dir, struct plan *p, struct hs_error *err)
{
    static struct scene sc;
    int r = load_as_scene(path, data_dir, &sc, err);
    static const char *const keys[] = {"title", "draws",      "seed",       "interventions",
                                       "tasks", "parameters", "experiment", NULL};
    if (!r) r = scene_check_keys(&sc, NULL, "a plan", keys, err);
    if (!r) r = scene_num(&sc, NULL, "draws", PLAN_DEFAULT_DRAWS, 1, PLAN_MAX_DRAWS, 0, &p->draws, err);
    if (!r && p->draws != floor(p->draws))
        r = hs_fail(err, HS_EINPUT, path, scene_line(scene_group(&sc, NULL, "draws")), "draws",
                    "%g is not a whole number", p->draws);
    if (!r) r = scene_num(&sc, NULL, "seed", 1, 0, 4294967295.0, 0, &p->seed, err);
    if (!r) r = scene_str(&sc, NULL, "title", sc.name, NULL, p->title, sizeof p->title, err);
    if (!r) r = read_interventions(&sc, p, err);
    if (!r) r = read_tasks(&sc, p, err);
    const struct scene_node *P = r ? NULL : scene_group(&sc, NULL, "parameters");
    /* no parameters: the units draw the registry of estimates (plan_registry_fix) */
    p->registry = !r && !P;
    p->ndraws = (int)p->draws;
    for (int t = 0; t < p->ntask; t++) p->task[t].ndraws = (int)p->task[t].draws;
    if (!r && P && (!(scene_node_type(P) == SCENE_LIST) || scene_node_length(P) < 1))
        r = hs_fail(err, HS_EINPUT, path, scene_line(P), "parameters",
                    "expected a non-empty list: the uncertain parameters, as a sweep's list ( { key = "
                    "\"hand.hand_length_cm\"; range = [18.0, 20.0]; }, ... ), or no parameters to draw the registry");
    if (!r && P) {
        plan_sb_goto_line(&p->params, scene_node_line(P));
        plan_sb_add(&p->params, "parameters = ");
        plan_emit_value(&p->params, P, 1);
        plan_sb_add(&p->params, ";\n");
    }
    scene_free(&sc);
    return r;
}

const char *const plan_protocol_scene[PLAN_NPROTOCOLS] = {"finger.cfg", "lateral_pinch.cfg", "palmar_dynamic.cfg",
                                                          "key_pinch.cfg", "tip_pinch.cfg"};

int plan_protocol_of(enum plan_kind kind)
{
    static const int proto[PLAN_NKINDS] = {0, 0, 1, 2, 3, 4};
    return proto[kind];
}

int plan_read_protocols(const char *data_dir, struct plan *p, struct hs_error *err)
{
    static const char *const drop[] = {"title",  "hand", "outputs",           "cases",
                                       "starts", "seed", "fusion_angles_deg", NULL};
    char inc[PATH_MAX], path[PATH_MAX + 64];
    snprintf(inc, sizeof inc, "%s/scenes", data_dir && data_dir[0] ? data_dir : ".");
    for (int i = 0; i < PLAN_NPROTOCOLS; i++) {
        snprintf(path, sizeof path, "%s/%s", inc, plan_protocol_scene[i]);
        struct scene_tree *tr = scene_tree_new(SCENE_TREE_SCENE, inc);
        if (!tr) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
        if (scene_tree_read(tr, path, NULL)) {
            const char *f = scene_tree_error_file(tr);
            int r = hs_fail(err, HS_EINPUT, f ? f : path, scene_tree_error_line(tr), "",
                            "the shipped scene a plan's units run cannot be read: %s", scene_tree_error_text(tr));
            scene_tree_free(tr);
            return r;
        }
        struct scene_node *root = scene_tree_root(tr);
        for (int d = 0; drop[d]; d++) scene_node_remove(root, drop[d]); /* absent: nothing to drop */
        char *text = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&text, &len);
        if (f) {
            scene_tree_write(tr, f);
            fclose(f);
        }
        scene_tree_free(tr);
        if (!text) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
        plan_sb_add(&p->protocol[i], "%s", text);
        free(text);
        if (p->protocol[i].oom) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    return HS_OK;
}

void plan_free(struct plan *p)
{
    for (int i = 0; i < PLAN_NPROTOCOLS; i++) free(p->protocol[i].p);
    free(p->params.p);
    free(p->hand.p);
    free(p->hand_surgeries.p);
    for (int i = 0; i < p->nint; i++) free(p->iv[i].surgeries.p);
}
