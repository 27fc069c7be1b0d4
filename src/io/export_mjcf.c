/* export_mjcf.c: the hand as a MuJoCo model (MJCF), mirroring dynamics.c body for body.
 *
 * Frames. Each segment's MuJoCo body frame is handsim's segment frame (kin.h): origin at the proximal
 * joint centre, x along the segment, y toward the pad, z the flexion axis. A proximal segment sits at
 * its digit's base origin with the base's R0 as its orientation (written as xyaxes, the first two
 * columns of R0, so no angle conversion rounds it); a further segment sits at (L_parent, 0, 0) in its
 * parent. MuJoCo applies the joints of a body in order, each about its axis in the frame the previous
 * ones left, so the universal joint's two hinges, flexion about z then adduction about y, give
 * R = R0 Rz(q_flex) Ry(q_add), kin.h's chain, and a hinge about z gives R_k = R_{k-1} Rz(q_k).
 * Both engines take 0 rad as the straight reference posture.
 *
 * Mass. dynamics.c gives each segment the solid cylinder of its length and radius along its x axis
 * (dMassSetCylinderTotal): centre of mass at (L/2, 0, 0), principal moments m r^2/2 about x and
 * m (3 r^2 + L^2)/12 about y and z. The same numbers are written as <inertial>, so the geoms carry
 * no mass (inertiafromgeom="false").
 *
 * Stops. ODE's hard stops become joint ranges; a fused DoF is held at its angle by a joint equality.
 * MuJoCo's limits and equalities are soft constraints, ODE's are rigid: both are written as stiff as
 * MuJoCo keeps stable (STIFF_SOLIMP).
 *
 * Muscles. A constant-moment-arm unit is a fixed tendon L = sum_i (-r_i) q_i (a flexor shortens as
 * the joint flexes, path.h), a geometric unit a spatial tendon through its origin and insertion sites.
 * Either way handsim's excess length is e = e0 + L - L(0). Its actuator has activation dynamics
 * dA/dt = (u - A)/tau (dyntype filter: handsim's first-order activation, muscle.h) and the force
 * A (g0 + g1 L) of export_muscle_gain: -A K1 e, handsim's static force at full activation, clamped at
 * 0 (no pushing). Not exported: the force-velocity term, the activation dependence of the series
 * stiffness (handsim's K(A) = A Km Kt/(A Km + Kt) is A K1 only at A = 0 and 1). The constant-arm units
 * also get two sites, at the ends of the nominal line the renderer draws (path.c), to be seen.
 *
 * Contact. Segments whose pad may touch the object are capsules of the segment's axis and radius (the
 * phalanx pads of env.h), with the pad friction coefficient; MuJoCo's soft contact replaces handsim's
 * viscoelastic pad law. The hand's geoms never touch one another (contype 1, conaffinity 0), as in
 * handsim, except the thumb's and the index's phalanges when the scene has contact between the digits
 * (explicit pairs, digit_pairs); the web-space line has no MuJoCo counterpart and is left out.
 *
 * The object (a scene's): a fixed cylinder or plane is a world geom. A free cylinder stands on
 * handsim's table: no vertical motion, no tilt (dynamics.c's rigid table rows), so it has two slide
 * joints (x, y) and a hinge about z instead of a free joint, with the table's dry friction as joint
 * frictionloss: mu m g on each slide and the spin torque of a uniform pressure disc, (2/3) mu m g R. */
#include "export.h"
#include "export_internal.h"
#include "hand.h"
#include "kin.h"
#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <errno.h>
#include <string.h>

#define N(v) export_num(v)

/* ODE's stops and locks are rigid; MuJoCo's are soft, their stiffness set by a time constant (solref,
 * which MuJoCo raises to no less than 2 dt for stability) and an impedance (solimp: the fraction of the
 * constraint force it applies, from the first value at no violation to the second at the third, in m or
 * rad). The stiffest stable choice: the time constant 2 dt, the impedance 0.99 to 0.999 within 1 mrad. */
#define STIFF_SOLIMP "0.99 0.999 0.001"
#define MJCF_NOSLIP_ITERATIONS 5

const char *export_num(double v)
{
    static _Thread_local char slot[EXPORT_NUM_SLOTS][32];
    static _Thread_local int next;
    char *b = slot[next];
    next = (next + 1) % EXPORT_NUM_SLOTS;
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(b, 32, "%.*g", prec, v);
        if (strtod(b, NULL) == v) break;
    }
    if (strcmp(b, "-0") == 0) snprintf(b, 32, "0");
    return b;
}

void export_muscle_gain_at(const struct hand_model *m, int u, double A_op, double e_op_m, double *g0_N,
                           double *g1_N_per_m, double *g2_N_s_per_m)
{
    const struct muscle_params *p = &m->muscle[u];
    /* K(A)/A = Km Kt/(A Km + Kt): handsim's static stiffness per unit activation at A (muscle.h) */
    double K_per_A = p->Km_N_per_m * p->Kt_N_per_m / (A_op * p->Km_N_per_m + p->Kt_N_per_m);
    double L0 = m->geometric[u] ? m->line_length0_m[u] : 0;
    *g0_N = -K_per_A * (p->e0_m - L0);
    *g1_N_per_m = -K_per_A;
    if (g2_N_s_per_m) *g2_N_s_per_m = -K_per_A * p->C_s_per_m * e_op_m;
}

void export_muscle_gain(const struct hand_model *m, int u, double *g0_N, double *g1_N_per_m)
{
    export_muscle_gain_at(m, u, 1.0, 0, g0_N, g1_N_per_m, NULL);
}

/* The two sites of unit u: body (-1: the world, i.e. the palm) and local position. For a geometric
 * unit its origin and insertion; for a constant-arm unit the ends of path.c's nominal line, from 3 cm
 * proximal of the first joint crossed to 0.3 L into the segment of the last, palmar for a flexor of
 * the first joint crossed and dorsal for an extensor. Returns 0 when the unit crosses no joint. */
static int muscle_sites(const struct hand_model *m, int u, int seg[2], double pos_m[2][3])
{
    if (m->geometric[u]) {
        seg[0] = m->line[u].origin_seg, seg[1] = m->line[u].insertion_seg;
        memcpy(pos_m[0], m->line[u].origin_m, sizeof pos_m[0]);
        memcpy(pos_m[1], m->line[u].insertion_m, sizeof pos_m[1]);
        return 1;
    }
    int first = -1, last = -1;
    for (int d = 0; d < DOF_COUNT; d++)
        if (m->moment_arm_m[u][d] != 0) {
            if (first < 0) first = d;
            last = d;
        }
    if (first < 0) return 0;
    int s_in = (int)hs_joint_segment(hs_dof_joint((enum hs_dof)last));
    int s_first = (int)hs_joint_segment(hs_dof_joint((enum hs_dof)first));
    double side = m->moment_arm_m[u][first] > 0 ? 1 : -1;
    seg[0] = s_first, seg[1] = s_in;
    double o[3] = {-0.03, side * m->seg[s_first].radius_m, 0};
    double i[3] = {0.3 * m->seg[s_in].length_m, side * m->seg[s_in].radius_m, 0};
    memcpy(pos_m[0], o, sizeof o);
    memcpy(pos_m[1], i, sizeof i);
    return 1;
}

static void sites_on(FILE *f, const struct hand_model *m, int body, const char *indent)
{
    static const char *const end_name[2] = {"origin", "insertion"};
    for (int u = 0; u < MUS_COUNT; u++) {
        int seg[2];
        double pos[2][3];
        if (!muscle_sites(m, u, seg, pos)) continue;
        for (int k = 0; k < 2; k++)
            if (seg[k] == body)
                fprintf(f, "%s<site name=\"%s_%s\" pos=\"%s %s %s\" size=\"0.001\"/>\n", indent, hs_muscle_abbr[u],
                        end_name[k], N(pos[k][0]), N(pos[k][1]), N(pos[k][2]));
    }
}

/* Does a pad of segment s touch the object (a scene with none: every phalanx capsule may touch)? */
static int capsule_touches(const struct environment *env, int s)
{
    for (int p = 0; p < PAD_COUNT; p++) {
        if (p == PAD_WEB || env_pad_segment((enum hs_pad)p) != s) continue;
        if (env && env->lateral_pad && p == PAD_TDP) return 0; /* the sphere sector touches instead */
        return !env || env->kind == ENV_NONE || env->pad_enabled[p];
    }
    return 0;
}

/* What the writers of one export share: the model, its object, the step, a run of the case (NULL:
 * none) and the passive fits. */
struct mjcf_ctx {
    const struct hand_model *m;
    const struct environment *env;
    double dt_s;
    const struct export_run *run;
    struct export_passive_fit fit[DOF_COUNT];
};

/* The pad depth a segment's capsule is shrunk by: handsim's penetration of its pad at the hold, so
 * that at the hold's contact force MuJoCo's stiff contact (CONTACT_SOLIMP) meets the object where
 * handsim's pad law balances it (0 without a hold, or where the pad does not touch then). */
/* Why the radius and not MuJoCo's gap (a contact that acts only beyond an overlap of gap): with the
 * full-radius capsules and gap = the depth, MuJoCo's convex collision works 3-7 mm deep, its contact
 * normals and points move, and case 4's held grip came out 10.8% above handsim's (5.0% this way). */
static double capsule_shrink_m(const struct mjcf_ctx *c, int s)
{
    if (!c->run || !c->run->have_hold) return 0;
    for (int p = 0; p < PAD_COUNT; p++)
        if (p != PAD_WEB && env_pad_segment((enum hs_pad)p) == s && c->run->hold.pad_normal_N[p] > 0)
            return fmax(0, c->run->hold.pad_depth_m[p]);
    return 0;
}

/* The web space: handsim's line of radius 0 from a palm point to a point on the thumb metacarpal
 * (env.c), which pivots about its palm end as the thumb moves. MuJoCo has no such shape: a capsule of
 * radius WEB_RADIUS_M carried by thumb_MC along the line at the reference posture (the hold, else the
 * start, else 0 deg), its axis moved away from the object by the hold's web depth plus the radius, so
 * that at the hold it meets the object where handsim's web law balances it. Exact at that posture;
 * the palm end moves with the thumb as the line's would not. */
#define WEB_RADIUS_M 0.001
static void web_capsule(FILE *f, const struct mjcf_ctx *c, const char *ind)
{
    const struct hand_model *m = c->m;
    const struct environment *env = c->env;
    if (!env || env->kind == ENV_NONE || !env->pad_enabled[PAD_WEB]) return;
    const struct export_state *ref = !c->run              ? NULL
                                     : c->run->have_hold  ? &c->run->hold
                                     : c->run->have_start ? &c->run->start
                                                          : NULL;
    double q[DOF_COUNT] = {0}, a[3], b[3], shift[3] = {0, 0, 0};
    if (ref) memcpy(q, ref->q_rad, sizeof q);
    struct hand_pose p;
    kin_forward(m, q, &p);
    memcpy(a, m->shapes.web_palm_m, sizeof a);
    kin_point(&p, SEG_THUMB_MC, m->shapes.web_thumb_m, b);
    if (c->run && c->run->have_hold && c->run->hold.pad_normal_N[PAD_WEB] > 0 && env->kind != ENV_PLANE) {
        const double *o = c->run->hold.obj_centre_m;
        double c0[3] = {o[0], o[1], o[2] - 0.5 * env->length_m}, c1[3] = {o[0], o[1], o[2] + 0.5 * env->length_m};
        struct contact_geom g = contact_line_cylinder(a, b, c0, c1, env->radius_m);
        for (int i = 0; i < 3; i++) shift[i] = g.normal[i] * (g.depth_m + WEB_RADIUS_M);
    }
    /* both ends in thumb_MC's frame: R^T (x - origin) */
    const struct seg_pose *sp = &p.seg[SEG_THUMB_MC];
    double loc[2][3];
    for (int e = 0; e < 2; e++) {
        const double *x = e ? b : a;
        for (int j = 0; j < 3; j++) {
            loc[e][j] = 0;
            for (int i = 0; i < 3; i++) loc[e][j] += sp->R[3 * i + j] * (x[i] + shift[i] - sp->origin_m[i]);
        }
    }
    fprintf(f,
            "%s<geom name=\"web\" type=\"capsule\" fromto=\"%s %s %s %s %s %s\" size=\"%s\" contype=\"1\" "
            "conaffinity=\"0\" rgba=\"0.9 0.7 0.6 0.6\"/>\n",
            ind, N(loc[0][0]), N(loc[0][1]), N(loc[0][2]), N(loc[1][0]), N(loc[1][1]), N(loc[1][2]), N(WEB_RADIUS_M));
}

static void segment_body(FILE *f, const struct mjcf_ctx *c, int s, int depth)
{
    const struct hand_model *m = c->m;
    const struct environment *env = c->env;
    const double dt_s = c->dt_s;
    char ind[32];
    int n = 2 + 2 * depth;
    memset(ind, ' ', (size_t)n);
    ind[n] = '\0';
    const struct segment_geom *g = &m->seg[s];
    int digit = (int)hs_segment_digit((enum hs_segment)s);
    int proximal = s == SEG_THUMB_MC || s == SEG_INDEX_PP;
    if (proximal) {
        const double *R = m->base[digit].R0; /* columns: local x, y, z */
        fprintf(f, "%s<body name=\"%s\" pos=\"%s %s %s\" xyaxes=\"%s %s %s %s %s %s\">\n", ind, hs_segment_name[s],
                N(m->base[digit].origin_m[0]), N(m->base[digit].origin_m[1]), N(m->base[digit].origin_m[2]), N(R[0]),
                N(R[3]), N(R[6]), N(R[1]), N(R[4]), N(R[7]));
    } else {
        fprintf(f, "%s<body name=\"%s\" pos=\"%s 0 0\">\n", ind, hs_segment_name[s], N(m->seg[s - 1].length_m));
    }
    /* the solid cylinder of dynamics.c (dMassSetCylinderTotal along x) */
    double I_axial = g->mass_kg * g->radius_m * g->radius_m / 2;
    double I_trans = g->mass_kg * (3 * g->radius_m * g->radius_m + g->length_m * g->length_m) / 12;
    fprintf(f, "%s  <inertial pos=\"%s 0 0\" mass=\"%s\" diaginertia=\"%s %s %s\"/>\n", ind, N(g->length_m / 2),
            N(g->mass_kg), N(I_axial), N(I_trans), N(I_trans));
    for (int d = 0; d < DOF_COUNT; d++) {
        if (hs_joint_segment(hs_dof_joint((enum hs_dof)d)) != (enum hs_segment)s) continue;
        int add = d == DOF_CMC_ADD || d == DOF_MCP_ADD;
        const struct export_passive_fit *pf = &c->fit[d];
        fprintf(f,
                "%s  <joint name=\"%s\" type=\"hinge\" pos=\"0 0 0\" axis=\"%s\" limited=\"true\" "
                "range=\"%s %s\" solreflimit=\"%s 1\" solimplimit=\"%s\" stiffness=\"%s\" springref=\"%s\" "
                "damping=\"%s\" frictionloss=\"%s\" solreffriction=\"%s 1\"/>\n",
                ind, hs_dof_name[d], add ? "0 1 0" : "0 0 1", N(m->stop_min_rad[d]), N(m->stop_max_rad[d]), N(2 * dt_s),
                STIFF_SOLIMP, N(pf->k_Nm_per_rad), N(pf->ref_rad), N(pf->b_Nm_s_per_rad), N(pf->frictionloss_Nm),
                N(2 * dt_s));
    }
    int touch = capsule_touches(env, s);
    fprintf(f,
            "%s  <geom name=\"%s\" type=\"capsule\" fromto=\"0 0 0 %s 0 0\" size=\"%s\" contype=\"%d\" "
            "conaffinity=\"0\" rgba=\"%s\"/>\n",
            ind, hs_segment_name[s], N(g->length_m), N(g->radius_m - capsule_shrink_m(c, s)), touch,
            touch ? "0.85 0.65 0.55 1" : "0.75 0.6 0.52 1");
    if (s == SEG_THUMB_DP && env && env->lateral_pad && env->kind != ENV_NONE && env->pad_enabled[PAD_TDP])
        fprintf(f,
                "%s  <geom name=\"lateral_pad\" type=\"sphere\" pos=\"%s %s %s\" size=\"%s\" "
                "contype=\"1\" conaffinity=\"0\" rgba=\"0.9 0.5 0.5 0.6\"/>\n",
                ind, N(m->shapes.lat_centre_m[0]), N(m->shapes.lat_centre_m[1]), N(m->shapes.lat_centre_m[2]),
                N(m->shapes.lat_radius_m));
    char inner[40];
    snprintf(inner, sizeof inner, "%s  ", ind);
    if (s == SEG_THUMB_MC) web_capsule(f, c, inner);
    sites_on(f, m, s, inner);
    if (s != SEG_THUMB_DP && s != SEG_INDEX_DP) segment_body(f, c, s + 1, depth + 1);
    fprintf(f, "%s</body>\n", ind);
}

static void object_xml(FILE *f, const struct hand_model *m, const struct environment *env)
{
    const double *c = env->centre_m;
    const double r = env->radius_m, L = env->length_m;
    if (env->kind == ENV_FIXED_CYLINDER) {
        fprintf(f,
                "    <geom name=\"object\" type=\"cylinder\" pos=\"%s %s %s\" size=\"%s %s\" "
                "contype=\"0\" conaffinity=\"1\" rgba=\"0.4 0.55 0.8 1\"/>\n",
                N(c[0]), N(c[1]), N(c[2]), N(r), N(L / 2));
    } else if (env->kind == ENV_PLANE) {
        const double *p = env->plane_point_m, *n = env->plane_normal;
        fprintf(f,
                "    <geom name=\"object\" type=\"plane\" pos=\"%s %s %s\" zaxis=\"%s %s %s\" "
                "size=\"0.2 0.2 0.01\" contype=\"0\" conaffinity=\"1\" rgba=\"0.4 0.55 0.8 1\"/>\n",
                N(p[0]), N(p[1]), N(p[2]), N(n[0]), N(n[1]), N(n[2]));
    } else if (env->kind == ENV_FREE_CYLINDER) {
        double g_down = -m->gravity_m_per_s2[2] > 0 ? -m->gravity_m_per_s2[2] : 0;
        double slide_N = m->friction.mu_table * env->mass_kg * g_down;
        double spin_Nm = 2.0 / 3.0 * slide_N * r;
        /* the solid cylinder along z (dynamics.c: dMassSetCylinderTotal, direction 3) */
        double I_axial = env->mass_kg * r * r / 2, I_trans = env->mass_kg * (3 * r * r + L * L) / 12;
        fprintf(f,
                "    <geom name=\"table\" type=\"plane\" pos=\"%s %s %s\" size=\"0.2 0.2 0.01\" "
                "contype=\"0\" conaffinity=\"0\" rgba=\"0.8 0.8 0.75 1\"/>\n",
                N(c[0]), N(c[1]), N(c[2] - L / 2));
        fprintf(f, "    <body name=\"object\" pos=\"%s %s %s\">\n", N(c[0]), N(c[1]), N(c[2]));
        fprintf(f, "      <inertial pos=\"0 0 0\" mass=\"%s\" diaginertia=\"%s %s %s\"/>\n", N(env->mass_kg),
                N(I_trans), N(I_trans), N(I_axial));
        fprintf(f, "      <joint name=\"object_x\" type=\"slide\" axis=\"1 0 0\" frictionloss=\"%s\"/>\n", N(slide_N));
        fprintf(f, "      <joint name=\"object_y\" type=\"slide\" axis=\"0 1 0\" frictionloss=\"%s\"/>\n", N(slide_N));
        fprintf(f, "      <joint name=\"object_yaw\" type=\"hinge\" axis=\"0 0 1\" frictionloss=\"%s\"/>\n",
                N(spin_Nm));
        fprintf(f,
                "      <geom name=\"object\" type=\"cylinder\" size=\"%s %s\" contype=\"0\" conaffinity=\"1\" "
                "rgba=\"0.4 0.55 0.8 1\"/>\n",
                N(r), N(L / 2));
        fprintf(f, "    </body>\n");
    }
}

/* Contact between the digits (env.h digit_contact): the thumb's proximal and distal phalanges against the
 * index's three, as explicit pairs (a pair collides whatever the geoms' contype and conaffinity, which keep the
 * hand's geoms off one another otherwise), with the pads' friction. handsim's two soft pads in series
 * (padseries.h) become MuJoCo's stiff contact between the capsules, each shrunk by its pad's share of the
 * overlap at the hold (capsule_shrink_m: the run's state records each digit's share as its pad depth), so that
 * the stiff contact meets where the pads balance. */
static void digit_pairs(FILE *f, const struct hand_model *m, const struct environment *env)
{
    if (!env || !env->digit_contact) return;
    static const int thumb[2] = {SEG_THUMB_PP, SEG_THUMB_DP}, index[3] = {SEG_INDEX_PP, SEG_INDEX_MP, SEG_INDEX_DP};
    fprintf(f, "  <contact>\n");
    for (int t = 0; t < 2; t++)
        for (int i = 0; i < 3; i++) {
            const char *g1 = thumb[t] == SEG_THUMB_DP && env->lateral_pad ? "lateral_pad" : hs_segment_name[thumb[t]];
            fprintf(f,
                    "    <pair name=\"digits_%s_%s\" geom1=\"%s\" geom2=\"%s\" condim=\"3\" friction=\"%s %s 0.005 "
                    "0.0001 0.0001\"/>\n",
                    hs_segment_name[thumb[t]], hs_segment_name[index[i]], g1, hs_segment_name[index[i]],
                    N(m->friction.mu_pad), N(m->friction.mu_pad));
        }
    fprintf(f, "  </contact>\n");
}

/* The palm (env_palm_box: the model's own landmarks, the box the palmar runner keeps a cylinder out of)
 * as a world geom that touches the object, as the capsules do. handsim's dynamics has no palm body: a
 * start inside it is refused, and a grasp that pressed the object into it would pass through. */
static void palm_geom(FILE *f, const struct hand_model *m)
{
    double lo[3], hi[3];
    env_palm_box(m, lo, hi);
    fprintf(f,
            "    <geom name=\"palm\" type=\"box\" pos=\"%s %s %s\" size=\"%s %s %s\" contype=\"1\" conaffinity=\"0\" "
            "rgba=\"0.78 0.62 0.54 0.5\"/>\n",
            N((lo[0] + hi[0]) / 2), N((lo[1] + hi[1]) / 2), N((lo[2] + hi[2]) / 2), N((hi[0] - lo[0]) / 2),
            N((hi[1] - lo[1]) / 2), N((hi[2] - lo[2]) / 2));
}

int export_mjcf(FILE *f, const struct hand_model *m, const struct environment *env, double dt_s,
                const struct export_run *run, const char *source, struct hs_error *err)
{
    struct mjcf_ctx c = {0};
    c.m = m, c.env = env, c.dt_s = dt_s, c.run = run;
    for (int d = 0; d < DOF_COUNT; d++) {
        double lo, hi;
        export_passive_range(m, run, d, &lo, &hi);
        export_passive_fit(&m->passive[d], lo, hi, run && run->have_hold ? run->hold.q_rad[d] : NAN, &c.fit[d]);
    }
    fprintf(f,
            "%s (MuJoCo MJCF) of %s: hand %.4g cm x %.4g cm; SI units, angles in rad;\n"
            "     docs/export.md says what is and is not the same as in handsim.\n",
            EXPORT_SIGNATURE, source, 100 * m->hand_length_m, 100 * m->hand_breadth_m);
    mjcf_comment_passive(f, m, c.fit, run && run->have_range, run && run->have_hold);
    mjcf_comment_run(f, env, run);
    fprintf(f, "-->\n<mujoco model=\"handsim\">\n");
    fprintf(f, "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n");
    /* noslip: MuJoCo's soft friction lets a held contact creep (about 2 mm/s in palmar_dynamic case 4's
     * hold); its no-slip pass removes that creep, as handsim's pads, which slide below v_th = 0.01 cm/s
     * only, have none to speak of */
    fprintf(f, "  <option timestep=\"%s\" gravity=\"%s %s %s\" noslip_iterations=\"%d\"/>\n", N(dt_s),
            N(m->gravity_m_per_s2[0]), N(m->gravity_m_per_s2[1]), N(m->gravity_m_per_s2[2]), MJCF_NOSLIP_ITERATIONS);
    fprintf(f, "  <statistic center=\"0.1 0.03 0.02\" extent=\"0.25\"/>\n");
    /* contacts as stiff as the stops (the pads' compliance is in the capsules' radii: capsule_shrink_m) */
    fprintf(f, "  <default>\n    <geom friction=\"%s 0.005 0.0001\" solref=\"%s 1\" solimp=\"%s\"/>\n  </default>\n",
            N(m->friction.mu_pad), N(2 * dt_s), STIFF_SOLIMP);
    fprintf(f, "  <worldbody>\n");
    fprintf(f, "    <light pos=\"0.1 0.3 0.5\" dir=\"0 -0.5 -1\"/>\n");
    palm_geom(f, m);
    sites_on(f, m, -1, "    ");
    segment_body(f, &c, SEG_THUMB_MC, 1);
    segment_body(f, &c, SEG_INDEX_PP, 1);
    if (env && env->kind != ENV_NONE) object_xml(f, m, env);
    fprintf(f, "  </worldbody>\n");
    digit_pairs(f, m, env);
    int nfused = 0;
    for (int d = 0; d < DOF_COUNT; d++) nfused += m->fused[d] != 0;
    if (nfused) {
        fprintf(f, "  <equality>\n");
        for (int d = 0; d < DOF_COUNT; d++)
            if (m->fused[d])
                fprintf(f,
                        "    <joint name=\"%s_fused\" joint1=\"%s\" polycoef=\"%s 0 0 0 0\" solref=\"%s 1\" "
                        "solimp=\"%s\"/>\n",
                        hs_dof_name[d], hs_dof_name[d], N(m->fused_rad[d]), N(2 * dt_s), STIFF_SOLIMP);
        fprintf(f, "  </equality>\n");
    }
    fprintf(f, "  <tendon>\n");
    int have[MUS_COUNT];
    for (int u = 0; u < MUS_COUNT; u++) {
        int seg[2];
        double pos[2][3];
        have[u] = muscle_sites(m, u, seg, pos);
        if (!have[u]) {
            fprintf(f, "    <!-- %s crosses no joint: no tendon -->\n", hs_muscle_abbr[u]);
        } else if (m->geometric[u]) {
            fprintf(f,
                    "    <spatial name=\"%s\" width=\"0.001\">\n      <site site=\"%s_origin\"/>\n"
                    "      <site site=\"%s_insertion\"/>\n    </spatial>\n",
                    hs_muscle_abbr[u], hs_muscle_abbr[u], hs_muscle_abbr[u]);
        } else {
            fprintf(f, "    <fixed name=\"%s\">\n", hs_muscle_abbr[u]);
            for (int d = 0; d < DOF_COUNT; d++)
                if (m->moment_arm_m[u][d] != 0)
                    fprintf(f, "      <joint joint=\"%s\" coef=\"%s\"/>\n", hs_dof_name[d], N(-m->moment_arm_m[u][d]));
            fprintf(f, "    </fixed>\n");
        }
    }
    fprintf(f, "  </tendon>\n  <actuator>\n");
    for (int u = 0; u < MUS_COUNT; u++) {
        if (!have[u]) continue;
        double g0, g1, g2;
        export_muscle_gain_at(m, u, export_operating_activation(run, u), export_operating_excess(m, run, u), &g0, &g1,
                              &g2);
        /* ctrl: the neural input, up to the unit's activation cap (model_activation); force bound: the
         * bound that matters is 0 (no pushing), the other is far beyond any force a unit reaches */
        fprintf(f,
                "    <general name=\"%s\" tendon=\"%s\" dyntype=\"filter\" dynprm=\"%s\" gaintype=\"affine\" "
                "gainprm=\"%s %s %s\" biastype=\"none\" ctrllimited=\"true\" ctrlrange=\"0 %s\" "
                "forcelimited=\"true\" forcerange=\"-1e6 0\"/>\n",
                hs_muscle_abbr[u], hs_muscle_abbr[u], N(m->muscle[u].activation_tau_s), N(g0), N(g1), N(g2),
                N(model_activation(m, u, 1.0)));
    }
    fprintf(f, "  </actuator>\n");
    mjcf_keyframes(f, m, env, run);
    fprintf(f, "</mujoco>\n");
    if (ferror(f))
        return hs_fail(err, HS_EINTERNAL, "", 0, "", "write failed: %s",
                       strerror(errno)); /* the caller names the file */
    return HS_OK;
}
