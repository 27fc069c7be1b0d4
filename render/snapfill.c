/* snapfill.c: a snapshot of the hand at a state (see snapfill.h). Segments are drawn as their
 * contact capsules, joints as spheres, the lateral-pinch pad as its sphere when the scene uses it,
 * contact forces as arrows at their points, muscles as their lines of action. */
#include "snapfill.h"
#include "kin.h"
#include "path.h"
#include <stdio.h>
#include <string.h>

void snapshot_fill(struct snapshot *o, const struct hand_model *m, const struct environment *env,
                   const struct hand_state *s, const char *caption)
{
    memset(o, 0, sizeof *o);
    struct hand_pose p;
    kin_forward(m, s->q_rad, &p);
    /* palm: from the wrist to the index MCP, a box the thickness of the metacarpals */
    const double *mcp = m->base[DIGIT_INDEX].origin_m;
    o->palm_centre[0] = 0.5 * mcp[0], o->palm_centre[1] = -0.002, o->palm_centre[2] = mcp[2] - 0.03;
    o->palm_half_extent[0] = 0.5 * mcp[0], o->palm_half_extent[1] = 0.012, o->palm_half_extent[2] = 0.045;
    static const float skin[3] = {0.87f, 0.72f, 0.62f}, thumbc[3] = {0.82f, 0.66f, 0.56f};
    for (int seg = 0; seg < SEG_COUNT; seg++) {
        struct snap_capsule *c = &o->capsules[o->ncapsules++];
        double tip[3] = {m->seg[seg].length_m, 0, 0}, zero[3] = {0, 0, 0};
        kin_point(&p, seg, zero, c->p0);
        kin_point(&p, seg, tip, c->p1);
        c->radius_m = m->seg[seg].radius_m;
        memcpy(c->rgb, hs_segment_digit((enum hs_segment)seg) == DIGIT_THUMB ? thumbc : skin, sizeof c->rgb);
        struct snap_sphere *j = &o->spheres[o->nspheres++];
        memcpy(j->centre, c->p0, sizeof j->centre);
        j->radius_m = 0.35 * m->seg[seg].radius_m;
        j->rgb[0] = 0.35f, j->rgb[1] = 0.35f, j->rgb[2] = 0.4f;
    }
    if (env && (env->kind == ENV_FIXED_CYLINDER || env->kind == ENV_FREE_CYLINDER)) {
        o->object = SNAP_OBJECT_CYLINDER;
        for (int i = 0; i < 3; i++) o->object_p0[i] = o->object_p1[i] = s->obj.centre_m[i];
        o->object_p0[2] -= 0.5 * env->length_m;
        o->object_p1[2] += 0.5 * env->length_m;
        o->object_radius_m = env->radius_m;
        if (env->kind == ENV_FREE_CYLINDER) { o->table = 1; o->table_z_m = o->object_p0[2]; }
    } else if (env && env->kind == ENV_PLANE) {
        o->object = SNAP_OBJECT_PLANE;
        memcpy(o->plane_point, env->plane_point_m, sizeof o->plane_point);
        memcpy(o->plane_normal, env->plane_normal, sizeof o->plane_normal);
        o->plane_half_size_m = 0.04;
    }
    for (int pad = 0; pad < PAD_COUNT && o->narrows < SNAP_MAX_ARROWS; pad++) {
        if (!(s->pad_normal_N[pad] > 0)) continue;
        struct snap_arrow *a = &o->arrows[o->narrows++];
        memcpy(a->point, s->pad_point_m[pad], sizeof a->point);
        memcpy(a->force_N, s->pad_force_N[pad], sizeof a->force_N);
    }
    struct path_eval pe;
    path_evaluate(m, &p, s->q_rad, &pe);
    for (int u = 0; u < MUS_COUNT && o->nlines < SNAP_MAX_LINES; u++) {
        if (!(s->act[u] > 0.005)) continue;
        struct snap_line *l = &o->lines[o->nlines++];
        l->npoints = 2;
        memcpy(l->points[0], pe.ends_m[u][0], sizeof l->points[0]);
        memcpy(l->points[1], pe.ends_m[u][1], sizeof l->points[1]);
        l->activation = s->act[u];
    }
    if (caption) snprintf(o->caption, sizeof o->caption, "%s", caption);
}
