/* snapfill.c: a snapshot of the hand at a state (see snapfill.h). Segments are drawn as their
 * contact capsules narrowing distally, joints as knuckles (add_digits), contact forces as arrows at
 * their points, muscles as their lines of action (those active above 1 %), the palm as a slab with
 * the index metacarpal and the thenar eminence (add_palm_masses).
 *
 * Palm (palm frame: origin at the wrist's centre, +X distal, +Y palmar, +Z radial): the index MCP
 * sits at (9.1, 0, 2.0) cm for the default hand and the third metacarpal runs along Z = 0, so the
 * metacarpals span about Z = -3 .. +3 cm (the index's half breadth beyond its MCP on the radial
 * side, the same on the ulnar side of the third metacarpal: 1.5 x the index MCP's Z; the slab stops
 * at the index MCP's Z and the index metacarpal, drawn as a capsule, rounds that border), from the wrist
 * (X = 0) to the MCP line, about 3 cm thick centred on Y = 0 (the metacarpal heads lie on the
 * mid-thickness plane, scenes/hand/bases.tsv). Everything scales with the model through the MCP's
 * position.
 *
 * Muscle lines: the geometric units (AdPo, AdPt, DI1t) are drawn origin to insertion as the model
 * has them. The others have constant moment arms and no path in the model; for the picture each is
 * drawn from its origin (the wrist for the extrinsic muscles, 3 cm proximal of the first joint it
 * crosses for the intrinsic ones) through one point beside each joint it crosses, offset from the
 * joint centre by its moment arms (flexion arm toward the pad side, adduction arm toward -flexion
 * axis ... see joint_point), to a point 40 % along the last segment it moves. So a flexor runs on
 * the palmar side, an extensor on the dorsal side, and the interossei cross palmar to the MCP and
 * dorsal to the PIP, as their arms say.
 *
 * Framing: the view box is the union of the palm, the capsules at the current posture and at the
 * corners of the ranges (0 and the range maximum at every flexion DoF, adduction at 0 and both ends
 * of its range), and the
 * object at its initial place (env), so it depends on the model and the environment only (plus a
 * posture beyond that reach, rarely). */
#include "snapfill.h"
#include "kin.h"
#include "path.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define MUSCLE_MIN_ACT 0.01 /* draw muscles active above 1 % */
#define INTRINSIC_ORIGIN_M 0.03

static void grow(double lo[3], double hi[3], const double p[3], double r)
{
    for (int k = 0; k < 3; k++) {
        if (p[k] - r < lo[k]) lo[k] = p[k] - r;
        if (p[k] + r > hi[k]) hi[k] = p[k] + r;
    }
}

static void grow_pose(double lo[3], double hi[3], const struct hand_model *m, const double q[DOF_COUNT])
{
    struct hand_pose p;
    kin_forward(m, q, &p);
    for (int seg = 0; seg < SEG_COUNT; seg++) {
        double a[3], b[3], tip[3] = {m->seg[seg].length_m, 0, 0}, zero[3] = {0, 0, 0};
        kin_point(&p, seg, zero, a);
        kin_point(&p, seg, tip, b);
        grow(lo, hi, a, m->seg[seg].radius_m);
        grow(lo, hi, b, m->seg[seg].radius_m);
    }
}

static int is_flexion(int d) { return d != DOF_CMC_ADD && d != DOF_MCP_ADD; }

/* The reach box: every combination of 0 and the range maximum at the flexion DoFs, each with the
 * adduction DoFs at 0 and at both ends of their ranges (a run whose APL abducts the thumb takes it
 * to its range's end: without those corners the box, and so the camera, would jump after frame 0). */
static void reach_box(const struct hand_model *m, double lo[3], double hi[3])
{
    int flex[DOF_COUNT], nflex = 0;
    for (int d = 0; d < DOF_COUNT; d++)
        if (is_flexion(d)) flex[nflex++] = d;
    for (int bits = 0; bits < (1 << nflex); bits++)
        for (int a = 0; a < 9; a++) { /* CMC_add and MCP_add each at min, 0, max */
            double q[DOF_COUNT] = {0};
            for (int i = 0; i < nflex; i++)
                if (bits & (1 << i)) q[flex[i]] = m->rom_max_rad[flex[i]] > 0 ? m->rom_max_rad[flex[i]] : 0;
            static const int ADD[2] = {DOF_CMC_ADD, DOF_MCP_ADD};
            for (int k = 0, c = a; k < 2; k++, c /= 3)
                q[ADD[k]] = c % 3 == 0 ? 0 : c % 3 == 1 ? m->rom_min_rad[ADD[k]] : m->rom_max_rad[ADD[k]];
            grow_pose(lo, hi, m, q);
        }
}

static int is_extrinsic(int u)
{
    return u == MUS_FDP || u == MUS_FDS || u == MUS_EI || u == MUS_EDC || u == MUS_FPL || u == MUS_EPL ||
           u == MUS_EPB || u == MUS_APL;
}

static void col(const double R[9], int j, double out[3])
{
    for (int i = 0; i < 3; i++) out[i] = R[3 * i + j];
}

/* The point beside joint centre c where a tendon with flexion arm rf and adduction arm ra passes:
 * c + rf * pad - ra * zflex (a positive flexion arm lies on the pad side, tendon pulling
 * proximally; a positive adduction arm lies toward -z of the adduction rotation, which carries the
 * long axis toward -z: kin.h), pad being the mean pad direction of the two bodies the joint joins. */
static void joint_point(const double c[3], const double pad_a[3], const double pad_b[3], const double zf[3], double rf,
                        double ra, double out[3])
{
    double pad[3] = {pad_a[0] + pad_b[0], pad_a[1] + pad_b[1], pad_a[2] + pad_b[2]};
    double n = sqrt(pad[0] * pad[0] + pad[1] * pad[1] + pad[2] * pad[2]);
    for (int k = 0; k < 3; k++) out[k] = c[k] + (n > 0 ? rf * pad[k] / n : 0) - ra * zf[k];
}

/* A drawn path for a muscle with constant moment arms; 0 when it crosses no joint. */
static int nominal_path(const struct hand_model *m, const struct hand_pose *p, int u, struct snap_line *l)
{
    const double *arm = m->moment_arm_m[u];
    int digit = -1;
    for (int d = 0; d < DOF_COUNT && digit < 0; d++)
        if (arm[d] != 0) digit = (int)hs_dof_digit((enum hs_dof)d);
    if (digit < 0) return 0;
    const int d0 = digit * DOFS_PER_DIGIT; /* flex, add (universal joint), then two hinges */
    const int seg0 = digit == DIGIT_THUMB ? SEG_THUMB_MC : SEG_INDEX_PP;
    /* joints in order: the universal (d0, d0+1), then d0+2, d0+3; the body each moves is seg0+j */
    double rf[3] = {arm[d0], arm[d0 + 2], arm[d0 + 3]}, ra[3] = {arm[d0 + 1], 0, 0};
    int first = -1, last = -1;
    for (int j = 0; j < 3; j++)
        if (rf[j] != 0 || ra[j] != 0) {
            if (first < 0) first = j;
            last = j;
        }
    double base_long[3], base_pad[3];
    col(m->base[digit].R0, 0, base_long);
    col(m->base[digit].R0, 1, base_pad);
    int n = 0;
    /* origin: proximal of the first joint along the body before it */
    {
        double long_axis[3], pad[3], c[3];
        if (first == 0) {
            memcpy(long_axis, base_long, sizeof long_axis);
            memcpy(pad, base_pad, sizeof pad);
            memcpy(c, m->base[digit].origin_m, sizeof c);
        } else {
            col(p->seg[seg0 + first - 1].R, 0, long_axis);
            col(p->seg[seg0 + first - 1].R, 1, pad);
            memcpy(c, p->seg[seg0 + first].origin_m, sizeof c);
        }
        double back = INTRINSIC_ORIGIN_M;
        if (is_extrinsic(u) && first == 0 && long_axis[0] > 0.2)
            back = c[0] / long_axis[0]; /* back to the wrist line X = 0 */
        double side = rf[first] != 0 ? rf[first] : 0;
        for (int k = 0; k < 3; k++) l->points[n][k] = c[k] - back * long_axis[k] + side * pad[k];
        n++;
    }
    for (int j = first; j <= last; j++) {
        if (rf[j] == 0 && ra[j] == 0) continue;
        double pad_prox[3], pad_dist[3], zf[3];
        if (j == 0) memcpy(pad_prox, base_pad, sizeof pad_prox);
        else col(p->seg[seg0 + j - 1].R, 1, pad_prox);
        col(p->seg[seg0 + j].R, 1, pad_dist);
        col(p->seg[seg0 + j].R, 2, zf);
        joint_point(p->seg[seg0 + j].origin_m, pad_prox, pad_dist, zf, rf[j], ra[j], l->points[n++]);
    }
    {
        int s = seg0 + last;
        double local[3] = {0.4 * m->seg[s].length_m, rf[last], -ra[last]};
        kin_point(p, s, local, l->points[n++]);
    }
    l->npoints = n;
    return 1;
}

/* Every phalanx as a capsule narrowing distally to the next phalanx's radius (the distal phalanx
 * keeps its own: the pad is there), with a knuckle at each joint: a sphere 4 % wider than the
 * phalanx in a darker tone, so CMC, MP and IP (MCP, PIP, DIP) read as joints. The drawing is at most
 * the contact capsule's size (the knuckles aside), so no contact looks deeper than it is. ghost 1:
 * the capsules only, translucent, no knuckles (a target posture). */
static void add_digits(struct snapshot *o, const struct hand_model *m, const struct hand_pose *p, const float skin[3],
                       const float thumbc[3], int ghost)
{
    static const float ghostc[3] = {0.35f, 0.47f, 0.78f};
    for (int seg = 0; seg < SEG_COUNT && o->ncapsules < SNAP_MAX_CAPSULES; seg++) {
        int thumb = hs_segment_digit((enum hs_segment)seg) == DIGIT_THUMB;
        struct snap_capsule *c = &o->capsules[o->ncapsules++];
        double tip[3] = {m->seg[seg].length_m, 0, 0}, zero[3] = {0, 0, 0};
        kin_point(p, seg, zero, c->p0);
        kin_point(p, seg, tip, c->p1);
        c->radius_m = m->seg[seg].radius_m;
        int last = seg == SEG_THUMB_DP || seg == SEG_INDEX_DP;
        c->radius1_m = !last && m->seg[seg + 1].radius_m < c->radius_m ? m->seg[seg + 1].radius_m : c->radius_m;
        c->part = thumb ? SNAP_PART_THUMB : SNAP_PART_INDEX;
        c->ghost = ghost;
        memcpy(c->rgb, ghost ? ghostc : thumb ? thumbc : skin, sizeof c->rgb);
        if (ghost || o->nspheres >= SNAP_MAX_SPHERES) continue;
        struct snap_sphere *j = &o->spheres[o->nspheres++];
        memcpy(j->centre, c->p0, sizeof j->centre);
        j->radius_m = 1.04 * m->seg[seg].radius_m;
        j->part = c->part;
        for (int k = 0; k < 3; k++) j->rgb[k] = 0.86f * c->rgb[k];
    }
}

/* The palm's soft shapes over the box: the index metacarpal (wrist to MCP, as thick as the proximal
 * phalanx, on the box's radial edge) and the thenar eminence (two spheres along the thumb
 * metacarpal's proximal half, palmar of it, radius 0.9 x the metacarpal's), for the eye only: the
 * model's contact bodies are the phalanges (and the web pad). */
static void add_palm_masses(struct snapshot *o, const struct hand_model *m, const struct hand_pose *p, double zs)
{
    static const float palm[3] = {0.85f, 0.69f, 0.59f};
    if (o->ncapsules < SNAP_MAX_CAPSULES) {
        struct snap_capsule *c = &o->capsules[o->ncapsules++];
        memcpy(c->p1, m->base[DIGIT_INDEX].origin_m, sizeof c->p1);
        memcpy(c->p0, c->p1, sizeof c->p0);
        c->p0[0] = 0.15 * c->p1[0];
        c->radius_m = 0.9 * m->seg[SEG_INDEX_PP].radius_m;
        c->radius1_m = m->seg[SEG_INDEX_PP].radius_m;
        c->part = SNAP_PART_PALM;
        memcpy(c->rgb, palm, sizeof c->rgb);
    }
    double r = 0.9 * m->seg[SEG_THUMB_MC].radius_m;
    for (int i = 0; i < 2 && o->nspheres < SNAP_MAX_SPHERES; i++) {
        double local[3] = {(0.15 + 0.25 * i) * m->seg[SEG_THUMB_MC].length_m, 0.5 * r, 0};
        struct snap_sphere *t = &o->spheres[o->nspheres++];
        kin_point(p, SEG_THUMB_MC, local, t->centre);
        /* no deeper into the palm's thickness than its palmar face */
        if (t->centre[1] < 0.75 * zs - r) t->centre[1] = 0.75 * zs - r;
        t->radius_m = r;
        t->part = SNAP_PART_PALM;
        memcpy(t->rgb, palm, sizeof t->rgb);
    }
}

void snapshot_add_ghost(struct snapshot *o, const struct hand_model *m, const double q_rad[DOF_COUNT])
{
    struct hand_pose p;
    kin_forward(m, q_rad, &p);
    static const float unused[3] = {0, 0, 0};
    int n0 = o->ncapsules;
    add_digits(o, m, &p, unused, unused, 1);
    /* only the index's phalanges: the target is the index finger's posture */
    int k = n0;
    for (int i = n0; i < o->ncapsules; i++)
        if (o->capsules[i].part == SNAP_PART_INDEX) o->capsules[k++] = o->capsules[i];
    o->ncapsules = k;
}

/* A plane met by the thumb's lateral pad (env.h, lateral_pad; normal +Z at z = z_MCP + the proximal
 * phalanx's radius) is the index's radial side wherever the thumb lands on it, and flexion turns the index
 * about Z, keeping that side at that height. The index takes no part in the model's contact (its
 * simulated posture drifts, unactuated), so it is drawn in the flexion posture that puts its axis
 * under the thumb's contact point (the thumb tip before contact): the proximal phalanx pointed at it
 * when within reach, else the middle phalanx through it (two-link inverse kinematics in the X-Y
 * plane, the PIP flexing), else pointed at it; adduction and DIP at 0. So the picture's finger is
 * where the model's surface is, and the thumb pad is seen on its radial side. */
static void lateral_index_posture(const struct hand_model *m, const struct hand_state *s, double q[DOF_COUNT])
{
    double c[3];
    if (s->pad_normal_N[PAD_TDP] > 0) {
        memcpy(c, s->pad_point_m[PAD_TDP], sizeof c);
    } else {
        struct hand_pose p;
        kin_forward(m, s->q_rad, &p);
        memcpy(c, p.tip_m[DIGIT_THUMB], sizeof c);
    }
    const double *mcp = m->base[DIGIT_INDEX].origin_m;
    double dx = c[0] - mcp[0], dy = c[1] - mcp[1], D = sqrt(dx * dx + dy * dy);
    double L1 = m->seg[SEG_INDEX_PP].length_m, L2 = m->seg[SEG_INDEX_MP].length_m, phi = atan2(dy, dx);
    q[DOF_MCP_ADD] = q[DOF_DIP_FLEX] = q[DOF_PIP_FLEX] = 0;
    q[DOF_MCP_FLEX] = phi;
    if (D > L1 && D - L1 <= 0.9 * L2) {
        double sd = fmin(0.9 * L2, D - L1 + 0.3 * L2); /* C at sd along the middle phalanx */
        double alpha = acos(fmax(-1, fmin(1, (L1 * L1 + D * D - sd * sd) / (2 * L1 * D))));
        double beta = acos(fmax(-1, fmin(1, (L1 * L1 + sd * sd - D * D) / (2 * L1 * sd))));
        q[DOF_MCP_FLEX] = phi - alpha;
        q[DOF_PIP_FLEX] = 3.14159265358979323846 - beta;
    }
}

/* The pinch meter (env.h ENV_METER): its faces at centre -/+ thickness / 2 along its slide (the index's,
 * then the thumb's), centred where the block is now (it slides), with a legend line of its size; the
 * view box holds it where it was placed. */
static void add_meter(struct snapshot *o, const struct environment *env, const struct object_state *obj, double lo[3],
                      double hi[3])
{
    o->object = SNAP_OBJECT_METER;
    const double half = 0.5 * env->meter_thickness_m;
    for (int i = 0; i < 3; i++) {
        o->object_p0[i] = obj->centre_m[i] - half * env->meter_axis[i];
        o->object_p1[i] = obj->centre_m[i] + half * env->meter_axis[i];
    }
    o->object_radius_m = env->meter_face_radius_m;
    grow(lo, hi, env->centre_m, half + env->meter_face_radius_m);
    snprintf(o->note, sizeof o->note, "pinch meter: its two faces, discs %.1f cm across, %.1f cm apart",
             200 * env->meter_face_radius_m, 100 * env->meter_thickness_m);
}

void snapshot_fill(struct snapshot *o, const struct hand_model *m, const struct environment *env,
                   const struct hand_state *s, const char *caption)
{
    memset(o, 0, sizeof *o);
    double q[DOF_COUNT];
    memcpy(q, s->q_rad, sizeof q);
    if (env && env->kind == ENV_PLANE && env->lateral_pad) {
        lateral_index_posture(m, s, q);
        snprintf(o->note, sizeof o->note,
                 "index posed under the thumb pad: its radial side is the model's pinch surface");
    }
    struct hand_pose p;
    kin_forward(m, q, &p);
    /* palm: a slab from the wrist to the MCP line, Z = -1.5 z_MCP .. z_MCP (its radial border is the
     * index metacarpal: add_palm_masses), 1.5 z_MCP (3 cm) thick about Y = 0 */
    const double *mcp = m->base[DIGIT_INDEX].origin_m;
    const double zs = fabs(mcp[2]) > 1e-3 ? fabs(mcp[2]) : 0.02;
    o->palm_centre[0] = 0.5 * mcp[0], o->palm_centre[1] = 0, o->palm_centre[2] = -0.25 * zs;
    o->palm_half_extent[0] = 0.5 * mcp[0], o->palm_half_extent[1] = 0.75 * zs, o->palm_half_extent[2] = 1.25 * zs;
    static const float skin[3] = {0.87f, 0.72f, 0.62f}, thumbc[3] = {0.82f, 0.66f, 0.56f};
    add_digits(o, m, &p, skin, thumbc, 0);
    add_palm_masses(o, m, &p, zs);
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        lo[k] = o->palm_centre[k] - o->palm_half_extent[k];
        hi[k] = o->palm_centre[k] + o->palm_half_extent[k];
    }
    reach_box(m, lo, hi);
    grow_pose(lo, hi, m, q);
    if (env && (env->kind == ENV_FIXED_CYLINDER || env->kind == ENV_FREE_CYLINDER)) {
        o->object = SNAP_OBJECT_CYLINDER;
        for (int i = 0; i < 3; i++) o->object_p0[i] = o->object_p1[i] = s->obj.centre_m[i];
        o->object_p0[2] -= 0.5 * env->length_m;
        o->object_p1[2] += 0.5 * env->length_m;
        o->object_radius_m = env->radius_m;
        if (env->kind == ENV_FREE_CYLINDER) {
            o->table = 1;
            o->table_z_m = o->object_p0[2];
        }
        double e0[3], e1[3];
        memcpy(e0, env->centre_m, sizeof e0);
        memcpy(e1, env->centre_m, sizeof e1);
        e0[2] -= 0.5 * env->length_m;
        e1[2] += 0.5 * env->length_m;
        grow(lo, hi, e0, env->radius_m);
        grow(lo, hi, e1, env->radius_m);
    } else if (env && env->kind == ENV_METER) {
        add_meter(o, env, &s->obj, lo, hi);
    } else if (env && env->kind == ENV_PLANE && env->lateral_pad) {
        /* a lateral_pad plane stands in for the index's radial side, which the index finger's own
         * capsules draw (docs/experiments.md); a drawn plane would hide the finger it stands for */
        grow(lo, hi, env->plane_point_m, 0.01);
    } else if (env && env->kind == ENV_PLANE) {
        o->object = SNAP_OBJECT_PLANE;
        memcpy(o->plane_point, env->plane_point_m, sizeof o->plane_point);
        memcpy(o->plane_normal, env->plane_normal, sizeof o->plane_normal);
        o->plane_half_size_m = 0.04;
        grow(lo, hi, env->plane_point_m, 0.01);
    }
    o->contact_possible = env && env->kind != ENV_NONE;
    memcpy(o->view_min_m, lo, sizeof lo);
    memcpy(o->view_max_m, hi, sizeof hi);
    for (int pad = 0; pad < PAD_COUNT && o->narrows < SNAP_MAX_ARROWS; pad++) {
        if (!(s->pad_normal_N[pad] > 0)) continue;
        struct snap_arrow *a = &o->arrows[o->narrows++];
        memcpy(a->point, s->pad_point_m[pad], sizeof a->point);
        memcpy(a->force_N, s->pad_force_N[pad], sizeof a->force_N);
    }
    struct path_eval pe;
    path_evaluate(m, &p, q, &pe);
    for (int u = 0; u < MUS_COUNT && o->nlines < SNAP_MAX_LINES; u++) {
        if (!(s->act[u] > MUSCLE_MIN_ACT)) continue;
        struct snap_line *l = &o->lines[o->nlines];
        if (m->geometric[u]) {
            l->npoints = 2;
            memcpy(l->points[0], pe.ends_m[u][0], sizeof l->points[0]);
            memcpy(l->points[1], pe.ends_m[u][1], sizeof l->points[1]);
        } else if (!nominal_path(m, &p, u, l)) {
            continue;
        }
        l->activation = s->act[u];
        o->nlines++;
    }
    if (caption) snprintf(o->caption, sizeof o->caption, "%s", caption);
}
