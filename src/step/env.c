/* env.c: pad contacts against the object (see env.h). */
#include "env.h"
#include "meter.h"
#include "padseries.h"
#include <math.h>
#include <string.h>

struct environment environment_default(void)
{
    struct environment e;
    memset(&e, 0, sizeof e);
    e.kind = ENV_NONE;
    e.plane_normal[2] = 1;
    for (int p = 0; p < PAD_COUNT; p++) e.pad_enabled[p] = 1;
    return e;
}

int env_pad_segment(enum hs_pad pad)
{
    static const int seg[PAD_COUNT] = {SEG_THUMB_MC, SEG_THUMB_PP, SEG_THUMB_DP,
                                       SEG_INDEX_PP, SEG_INDEX_MP, SEG_INDEX_DP};
    return seg[pad];
}

/* The segment's axis from its origin a to its distal end b = a + L R e_x (kin_point of (0, 0, 0) and (L, 0, 0)
 * without the products by zero) */
static void seg_ends(const struct hand_model *m, const struct hand_pose *p, int s, double a[3], double b[3])
{
    const double L = m->seg[s].length_m, *o = p->seg[s].origin_m, *R = p->seg[s].R;
    for (int i = 0; i < 3; i++) a[i] = o[i], b[i] = o[i] + R[3 * i] * L;
}

int env_object_moves(const struct environment *e) { return e->kind == ENV_FREE_CYLINDER || e->kind == ENV_METER; }

void env_meter_face(const struct environment *e, const struct object_state *o, int pad, double point_m[3],
                    double normal[3])
{
    /* the thumb's pads (web, TPP, TDP) face +axis, the index's -axis */
    const double side = pad <= PAD_TDP ? 1 : -1;
    for (int i = 0; i < 3; i++) {
        normal[i] = side * e->meter_axis[i];
        point_m[i] = o->centre_m[i] + 0.5 * e->meter_thickness_m * normal[i];
    }
}

/* A contact with the meter's face plane counts only within the face's disc: the point's distance from
 * the meter's axis at most meter_face_radius_m. */
static void meter_face_restrict(const struct environment *e, const struct object_state *o, struct contact_geom *g)
{
    double r[3], along = 0, across2 = 0;
    for (int i = 0; i < 3; i++) r[i] = g->point[i] - o->centre_m[i], along += r[i] * e->meter_axis[i];
    for (int i = 0; i < 3; i++) {
        double c = r[i] - along * e->meter_axis[i];
        across2 += c * c;
    }
    if (!(across2 <= e->meter_face_radius_m * e->meter_face_radius_m)) g->touching = 0;
}

/* Where a capsule lying on a meter face presses it: the depth-weighted centroid of the part of its clipped axis
 * a-b that reaches into the face, u_c = int u d(u) du / int d(u) du with the depth d(u) = d0 + (d1 - d0) u linear
 * along the axis (a Winkler bed's resultant: the pressure follows the depth). The depth stays the deepest end's.
 * Without this the point was that deepest end, which for a phalanx lying across the face (nearly parallel to it,
 * where a pinch holds it) is the disc's rim, and jumped across the disc (2 face radii) as the tilt changed sign. */
static void meter_face_centroid(const double a[3], const double b[3], double r, const double x[3], const double n[3],
                                double s0, double s1, struct contact_geom *g)
{
    double d0 = r, d1 = r; /* depth of each end: r - height above the face */
    for (int i = 0; i < 3; i++) d0 -= (a[i] - x[i]) * n[i], d1 -= (b[i] - x[i]) * n[i];
    double u;
    if (d0 > 0 && d1 > 0) u = (d0 + 2 * d1) / (3 * (d0 + d1)); /* a trapezoid of depth */
    else if (d1 > 0) u = 1 - (d1 / (d1 - d0)) / 3; /* a triangle from the zero of d to b: a third in from b */
    else u = (d0 / (d0 - d1)) / 3;                 /* a triangle from a to the zero of d */
    double c[3];
    for (int i = 0; i < 3; i++) c[i] = a[i] + u * (b[i] - a[i]);
    struct contact_geom at = contact_sphere_plane(c, r, x, n);
    memcpy(g->point, at.point, sizeof g->point);
    g->seg_param = s0 + u * (s1 - s0);
}

static struct contact_geom against_object(const struct environment *e, const struct object_state *o, int pad,
                                          const double a[3], const double b[3], double r)
{
    if (e->kind == ENV_METER) {
        /* the part of the capsule's axis that lies over the face's disc, |perp(p(s) - c)|^2 <= R^2 with
         * p(s) = a + s (b - a), a quadratic A s^2 + 2 B s + C <= 0; its deepest end then touches the face */
        double x[3], n[3], w0[3], dw[3], al0 = 0, ald = 0;
        env_meter_face(e, o, pad, x, n);
        for (int i = 0; i < 3; i++)
            al0 += (a[i] - o->centre_m[i]) * e->meter_axis[i], ald += (b[i] - a[i]) * e->meter_axis[i];
        for (int i = 0; i < 3; i++)
            w0[i] = a[i] - o->centre_m[i] - al0 * e->meter_axis[i], dw[i] = b[i] - a[i] - ald * e->meter_axis[i];
        const double A = dw[0] * dw[0] + dw[1] * dw[1] + dw[2] * dw[2],
                     B = w0[0] * dw[0] + w0[1] * dw[1] + w0[2] * dw[2];
        const double C = w0[0] * w0[0] + w0[1] * w0[1] + w0[2] * w0[2] -
                         e->meter_face_radius_m * e->meter_face_radius_m;
        double s0 = 0, s1 = 1;
        if (A > 0) {
            const double disc = B * B - A * C;
            if (disc < 0) s0 = 1, s1 = 0;
            else s0 = fmax(0, (-B - sqrt(disc)) / A), s1 = fmin(1, (-B + sqrt(disc)) / A);
        } else if (C > 0) {
            s0 = 1, s1 = 0; /* parallel to the axis, outside the disc */
        }
        double a2[3], b2[3];
        for (int i = 0; i < 3; i++) a2[i] = a[i] + s0 * (b[i] - a[i]), b2[i] = a[i] + s1 * (b[i] - a[i]);
        struct contact_geom g = contact_capsule_plane(a2, b2, r, x, n);
        if (!(s1 >= s0)) g.touching = 0;
        else if (g.touching) meter_face_centroid(a2, b2, r, x, n, s0, s1, &g);
        /* the block's surface nearest the capsule: its own face (then the face's contact above), the rim, an
         * edge or the other face. Without it a pad slid off the disc went into the block through its side and
         * came back under the face centimetres deep. A pad on its face and over the edge or into the side at
         * once is pressed as deep as its deepest overlap with the block, at the face's centroid along the face's
         * normal (one contact per pad: where a pinch presses, not jumping to the edge it is tilted toward) */
        int feature;
        const struct contact_geom solid = meter_solid_contact(e, o, a, b, r, &feature);
        const int own = pad <= PAD_TDP ? METER_THUMB_FACE : METER_INDEX_FACE;
        /* the own face presses a capsule that came to the block through that face: not one clear of the block, nor
         * one whose axis lies past the block's mid-plane (height below its own face > h = thickness / 2), which came
         * round the rim or the other face as the block slid by the digit along its slide, and whose own face's plane
         * lay centimetres beyond it (a 3 cm "depth" for a block 1 cm thick); the block's surface nearest it then */
        if (solid.depth_m <= 0 || g.depth_m - r > 0.5 * e->meter_thickness_m) return solid;
        if (g.touching && g.depth_m > 0) {
            if ((feature == METER_RIM || feature == METER_EDGE) && solid.depth_m > g.depth_m) g.depth_m = solid.depth_m;
            return g;
        }
        return feature == own ? g : solid;
    }
    if (e->kind == ENV_PLANE) return contact_capsule_plane(a, b, r, e->plane_point_m, e->plane_normal);
    double c0[3] = {o->centre_m[0], o->centre_m[1], o->centre_m[2] - 0.5 * e->length_m};
    double c1[3] = {o->centre_m[0], o->centre_m[1], o->centre_m[2] + 0.5 * e->length_m};
    return contact_capsule_cylinder(a, b, r, c0, c1, e->radius_m);
}

static struct contact_geom sphere_against_object(const struct environment *e, const struct object_state *o,
                                                 const double c[3], double r)
{
    if (e->kind == ENV_METER) {
        double x[3], n[3];
        env_meter_face(e, o, PAD_TDP, x, n);
        struct contact_geom g = contact_sphere_plane(c, r, x, n);
        meter_face_restrict(e, o, &g);
        return g;
    }
    if (e->kind == ENV_PLANE) return contact_sphere_plane(c, r, e->plane_point_m, e->plane_normal);
    double c0[3] = {o->centre_m[0], o->centre_m[1], o->centre_m[2] - 0.5 * e->length_m};
    double c1[3] = {o->centre_m[0], o->centre_m[1], o->centre_m[2] + 0.5 * e->length_m};
    return contact_sphere_cylinder(c, r, c0, c1, e->radius_m);
}

/* The thumb pad's contact surface: the lateral sector (with lateral_pad, for TDP) or its capsule,
 * against the capsule a-b of radius r (the index segment, as a capsule: contact_capsule_cylinder clamps). */
static struct contact_geom thumb_against(const struct hand_model *m, const struct environment *e,
                                         const struct hand_pose *p, int pad, const double a[3], const double b[3],
                                         double r)
{
    int s = env_pad_segment((enum hs_pad)pad);
    if (pad == PAD_TDP && e->lateral_pad) {
        double c[3], axis[3];
        kin_point(p, s, m->shapes.lat_centre_m, c);
        for (int i = 0; i < 3; i++) axis[i] = p->seg[s].R[3 * i + 1];
        struct contact_geom g = contact_sphere_cylinder(c, m->shapes.lat_radius_m, a, b, r);
        contact_restrict_sector(&g, axis, m->shapes.lat_half_angle_rad);
        return g;
    }
    double t0[3], t1[3];
    seg_ends(m, p, s, t0, t1);
    return contact_capsule_cylinder(t0, t1, m->seg[s].radius_m, a, b, r);
}

/* Pad pad's law at a rate from its split: with the rate law's core slope when the step has it made once per run
 * (slope[PAD_COUNT], sim.c), else computed here (the same value). */
static struct pad_eval contact_force(const struct hand_model *m, int pad, const struct pad_split *sp,
                                     double rate_m_per_s, const double *slope)
{
    return slope ? pad_force_split_core(&m->pad[pad], sp, rate_m_per_s, slope[pad])
                 : pad_force_split(&m->pad[pad], sp, rate_m_per_s);
}

/* The digit contacts (thumb TPP, TDP against index IPP, IMP, IDP), appended at out[n...]. */
static int digit_contacts(const struct hand_model *m, const struct environment *e, const struct hand_pose *p,
                          const double qd[DOF_COUNT], const double *slope, struct pad_contact *out, int n)
{
    static const int thumb[2] = {PAD_TPP, PAD_TDP}, index[3] = {PAD_IPP, PAD_IMP, PAD_IDP};
    for (int i = 0; i < 3; i++) {
        int si = env_pad_segment((enum hs_pad)index[i]);
        double a[3], b[3];
        seg_ends(m, p, si, a, b);
        for (int t = 0; t < 2; t++) {
            struct contact_geom g = thumb_against(m, e, p, thumb[t], a, b, m->seg[si].radius_m);
            if (!g.touching || !(g.depth_m > 0)) continue;
            struct pad_contact *c = &out[n++];
            memset(c, 0, sizeof *c);
            c->pad = thumb[t], c->seg = env_pad_segment((enum hs_pad)thumb[t]);
            c->other_pad = index[i], c->other_seg = si;
            c->geom = g;
            if (qd) { /* the thumb's material point at the contact relative to the index's there */
                double vt[3], vi[3], rel[3];
                kin_point_velocity(p, (enum hs_segment)c->seg, g.point, qd, vt);
                kin_point_velocity(p, (enum hs_segment)si, g.point, qd, vi);
                for (int k = 0; k < 3; k++) rel[k] = vt[k] - vi[k];
                struct contact_motion mo = contact_point_relative_velocity(g.point, g.normal, rel, NULL, NULL, NULL);
                c->rate_m_per_s = mo.rate_m_per_s;
                memcpy(c->v_t_m_per_s, mo.v_t_m_per_s, sizeof mo.v_t_m_per_s);
            }
            /* both pads soft: the series law, with the thumb's pad's rate law (every pad's is the same) */
            c->split = pad_series_split(&m->pad[c->pad], &m->pad[c->other_pad], g.depth_m, &c->share_m);
            c->force = contact_force(m, c->pad, &c->split, c->rate_m_per_s, slope);
        }
    }
    return n;
}

int env_contacts(const struct hand_model *m, const struct environment *e, const struct hand_pose *p,
                 const double qd[DOF_COUNT], const struct object_state *obj, struct pad_contact out[ENV_MAX_CONTACTS])
{
    return env_contacts_slopes(m, e, p, qd, obj, NULL, out);
}

int env_contacts_slopes(const struct hand_model *m, const struct environment *e, const struct hand_pose *p,
                        const double qd[DOF_COUNT], const struct object_state *obj, const double *slope,
                        struct pad_contact out[ENV_MAX_CONTACTS])
{
    int n = 0;
    for (int pad = 0; pad < PAD_COUNT && e->kind != ENV_NONE; pad++) {
        if (!e->pad_enabled[pad]) continue;
        int s = env_pad_segment((enum hs_pad)pad);
        struct contact_geom g;
        if (pad == PAD_WEB) {
            double a[3], b[3];
            memcpy(a, m->shapes.web_palm_m, sizeof a);
            kin_point(p, s, m->shapes.web_thumb_m, b);
            if (e->kind == ENV_PLANE || e->kind == ENV_METER) {
                double x[3], nrm[3];
                if (e->kind == ENV_METER) env_meter_face(e, obj, pad, x, nrm);
                g = contact_capsule_plane(a, b, 0, e->kind == ENV_METER ? x : e->plane_point_m,
                                          e->kind == ENV_METER ? nrm : e->plane_normal);
                if (e->kind == ENV_METER) meter_face_restrict(e, obj, &g);
            } else {
                double c0[3] = {obj->centre_m[0], obj->centre_m[1], obj->centre_m[2] - 0.5 * e->length_m};
                double c1[3] = {obj->centre_m[0], obj->centre_m[1], obj->centre_m[2] + 0.5 * e->length_m};
                g = contact_line_cylinder(a, b, c0, c1, e->radius_m);
            }
        } else if (pad == PAD_TDP && e->lateral_pad) {
            double c[3], axis[3];
            kin_point(p, s, m->shapes.lat_centre_m, c);
            for (int i = 0; i < 3; i++) axis[i] = p->seg[s].R[3 * i + 1]; /* the pad direction, local +y */
            /* only the sector touches (docs/model.md: in lateral pinch the distal phalanx's contact surface
             * is the sphere sector): the phalanx's capsule, whose tip reaches beyond the sphere, is not
             * a contact shape here, or the contact would jump from the pad to the nail with the fused
             * angle */
            g = sphere_against_object(e, obj, c, m->shapes.lat_radius_m);
            contact_restrict_sector(&g, axis, m->shapes.lat_half_angle_rad);
        } else {
            double a[3], b[3];
            seg_ends(m, p, s, a, b);
            g = against_object(e, obj, pad, a, b, m->seg[s].radius_m);
        }
        if (!g.touching || !(g.depth_m > 0)) continue;
        struct pad_contact *c = &out[n++];
        memset(c, 0, sizeof *c);
        c->pad = pad;
        c->seg = s;
        c->other_pad = c->other_seg = -1;
        c->geom = g;
        if (qd) {
            /* the velocity of the segment's material point at the contact, from the joint rates (kin.h:
             * sum qd_d a_d x (x - c_d)), relative to the object's */
            double v[3];
            kin_point_velocity(p, (enum hs_segment)s, g.point, qd, v);
            int moving = env_object_moves(e);
            struct contact_motion mo = contact_point_relative_velocity(
                g.point, g.normal, v, moving ? obj->centre_m : NULL, moving ? obj->vel_m_s : NULL,
                moving ? obj->omega_rad_s : NULL);
            c->rate_m_per_s = mo.rate_m_per_s;
            memcpy(c->v_t_m_per_s, mo.v_t_m_per_s, sizeof mo.v_t_m_per_s);
        }
        /* the law's exponentials once per contact: the step reuses the split at other rates */
        c->split = pad_split(&m->pad[pad], g.depth_m);
        c->force = contact_force(m, pad, &c->split, c->rate_m_per_s, slope);
    }
    return e->digit_contact ? digit_contacts(m, e, p, qd, slope, out, n) : n;
}

void env_palm_box(const struct hand_model *m, double lo_m[3], double hi_m[3])
{
    const double *web = m->shapes.web_palm_m;
    lo_m[0] = 0, hi_m[0] = m->base[DIGIT_INDEX].origin_m[0];
    lo_m[1] = -fabs(web[1]), hi_m[1] = fabs(web[1]);
    hi_m[2] = web[2], lo_m[2] = web[2] - m->hand_breadth_m;
}

double env_palm_overlap(const struct hand_model *m, const struct environment *e, int *axis)
{
    if (axis) *axis = -1;
    if (e->kind != ENV_FIXED_CYLINDER && e->kind != ENV_FREE_CYLINDER) return -INFINITY;
    double lo[3], hi[3];
    env_palm_box(m, lo, hi);
    const double *c = e->centre_m;
    return contact_box_zcylinder_depth(lo, hi, c[0], c[1], e->radius_m, c[2] - 0.5 * e->length_m,
                                       c[2] + 0.5 * e->length_m, axis);
}

struct table_friction env_table_friction(const struct hand_model *m, double mu, double v_threshold_m_per_s,
                                         double mass_kg, double radius_m)
{
    struct table_friction tf = {0};
    const double g_down = -m->gravity_m_per_s2[2] > 0 ? -m->gravity_m_per_s2[2] : 0;
    tf.F_max_N = mu * mass_kg * g_down;
    tf.T_max_Nm = 2.0 / 3.0 * tf.F_max_N * radius_m;
    if (v_threshold_m_per_s > 0) {
        tf.c_N_s_per_m = tf.F_max_N / v_threshold_m_per_s;
        tf.c_yaw_Nm_s_per_rad = tf.T_max_Nm * radius_m / v_threshold_m_per_s;
    }
    const double c = tf.c_N_s_per_m, cy = tf.c_yaw_Nm_s_per_rad;
    tf.width_m_per_s = c > 0 && tf.F_max_N > 0 ? tf.F_max_N / c : 0;
    tf.width_yaw_rad_per_s = cy > 0 && tf.T_max_Nm > 0 ? tf.T_max_Nm / cy : 0;
    return tf;
}
