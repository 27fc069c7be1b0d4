/* plan_registry.c: a plan that names no parameters draws the registry of estimates (scenes/estimates/,
 * src/io/estimates.h): each unit's sweep is of mode "registry", so it draws every row that applies to
 * the task's experiment, with the same quasi-random design in every unit of the task (the draws stay
 * paired). Rows the patient profile fixes are held at their nominal: a row is fixed when one of its keys
 * is a hand key the profile states (the profile's hand_length_cm fixes hand_size, its hand_breadth_cm
 * hand_breadth_ratio, its muscle_set the muscle set's choice). What the profile states is this
 * patient's; what it does not state stays as uncertain as the registry says (a hand key a row scales is
 * then written into the units' hand at its shipped value, for the row to move). */
#include "plan_internal.h"
#include "estimates.h"
#include "scene.h"
#include <stdio.h>
#include <string.h>

const char *plan_kind_experiment(enum plan_kind kind)
{
    static const char *const name[PLAN_NKINDS] = {"finger",         "finger",    "lateral_pinch",
                                                  "palmar_dynamic", "key_pinch", "tip_pinch"};
    return name[kind];
}

/* Does the profile's hand text (plan_read_profile writes a member per line: "  NAME = value;") set
 * member name? */
static int profile_sets(const struct plan *p, const char *name)
{
    const size_t n = strlen(name);
    for (const char *l = p->hand.p; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL)
        if (strncmp(l, "  ", 2) == 0 && strncmp(l + 2, name, n) == 0 && strncmp(l + 2 + n, " = ", 3) == 0) return 1;
    return 0;
}

/* A row that scales or adds to a hand key needs that key in the unit's scene. When the profile does not
 * state it, the unit's hand gets the shipped value (scenes/hand/default.cfg, the hand every shipped
 * scene includes and the one the model assumes for an unstated key), written after the profile's own
 * members: the same hand, now with a number the row can move. */
static int add_shipped_hand_key(const char *data_dir, struct plan *p, const char *key, struct hs_error *err)
{
    char inc[1100], path[1200];
    snprintf(inc, sizeof inc, "%.1000s/scenes", data_dir && data_dir[0] ? data_dir : ".");
    snprintf(path, sizeof path, "%s/hand/default.cfg", inc);
    struct scene_tree *tr = scene_tree_new(SCENE_TREE_SCENE, inc);
    if (!tr) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    int rc = HS_OK;
    const struct scene_node *h = NULL, *m = NULL;
    if (scene_tree_read(tr, path, NULL) == 0) h = scene_node_member(scene_tree_root(tr), "hand");
    if (h) m = scene_node_member(h, key);
    if (!m)
        rc = hs_fail(err, HS_EINPUT, path, 0, key,
                     "the registry scales hand.%s, which neither the profile nor the "
                     "shipped hand states",
                     key);
    else {
        plan_sb_add(&p->hand, "  %s = ", key);
        plan_emit_value(&p->hand, m, 0);
        plan_sb_add(&p->hand, ";   # the shipped value (scenes/hand/default.cfg): a registry row draws it\n");
    }
    scene_tree_free(tr);
    return rc;
}

/* A row that places the index for the meter: meter.index_start, or an index angle of meter.posture_deg. */
static int places_index(const struct est_row *r)
{
    static const char *const keys[] = {"meter.index_start",          "meter.posture_deg.MCP_flex",
                                       "meter.posture_deg.MCP_add",  "meter.posture_deg.PIP_flex",
                                       "meter.posture_deg.DIP_flex", NULL};
    for (int k = 0; k < r->nkeys; k++)
        for (int j = 0; keys[j]; j++)
            if (strcmp(r->key[k], keys[j]) == 0) return 1;
    return 0;
}

int plan_registry_fix(const char *data_dir, struct plan *p, struct hs_error *err)
{
    p->nfix = 0;
    p->ndraws = (int)p->draws + (p->registry ? 1 : 0);
    for (int t = 0; t < p->ntask; t++) p->task[t].ndraws = (int)p->task[t].draws + (p->registry ? 1 : 0);
    if (!p->registry) return HS_OK;
    char dir[1100];
    snprintf(dir, sizeof dir, "%.1000s/scenes/estimates", data_dir && data_dir[0] ? data_dir : ".");
    struct est_registry reg;
    int rc = est_load_dir(dir, &reg, err);
    if (rc) return rc;
    p->nfix_place = 0;
    for (int i = 0; i < reg.nrows && p->nfix_place < (int)(sizeof p->fix_place / sizeof p->fix_place[0]); i++)
        if (places_index(&reg.row[i]))
            snprintf(p->fix_place[p->nfix_place++], sizeof p->fix_place[0], "%s", reg.row[i].name);
    for (int i = 0; i < reg.nrows; i++) {
        const struct est_row *r = &reg.row[i];
        int fixed = 0;
        for (int k = 0; k < r->nkeys && !fixed; k++)
            fixed = strncmp(r->key[k], "hand.", 5) == 0 && !strchr(r->key[k] + 5, '.') &&
                    profile_sets(p, r->key[k] + 5);
        if (!fixed) continue;
        if (p->nfix == (int)(sizeof p->fix / sizeof p->fix[0])) {
            rc = hs_fail(err, HS_EINPUT, r->file, r->line, "name", "the profile fixes more than %d registry rows",
                         (int)(sizeof p->fix / sizeof p->fix[0]));
            break;
        }
        snprintf(p->fix[p->nfix++], sizeof p->fix[0], "%s", r->name);
    }
    /* then (the fixes judged on the profile as written) the hand keys the drawn rows move */
    for (int i = 0; i < reg.nrows && !rc; i++) {
        const struct est_row *r = &reg.row[i];
        int fixed = 0;
        for (int k = 0; k < p->nfix; k++) fixed |= strcmp(p->fix[k], r->name) == 0;
        for (int k = 0; k < r->nkeys && !fixed && !rc; k++)
            if (r->op != EST_SET && strncmp(r->key[k], "hand.", 5) == 0 && !strchr(r->key[k] + 5, '.') &&
                !profile_sets(p, r->key[k] + 5))
                rc = add_shipped_hand_key(data_dir, p, r->key[k] + 5, err);
    }
    est_free(&reg);
    return rc;
}
