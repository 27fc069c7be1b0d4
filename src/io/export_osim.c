/* export_osim.c: the hand as an OpenSim 4 model (.osim), for playing a run's trajectory.mot.
 *
 * Bodies and frames as in export_mjcf.c: a body's frame is handsim's segment frame (origin at the
 * proximal joint centre, x along the segment, y toward the pad, z the flexion axis), its mass and
 * inertia the solid cylinder of dynamics.c. The coordinates carry hs_dof_name, the angle columns of
 * trajectory.mot (traj.c), and the hard stops as their ranges; a fused DoF is a locked coordinate at
 * its angle.
 *  - Universal joints (thumb CMC, index MCP): a UniversalJoint, which rotates about the x axis of its
 *    frames and then about the new y axis. Its frames are turned by C, whose columns are the segment's
 *    z, y and -x (x' = z, y' = y, z' = x' cross y'), so that C Rx(a) C^T = Rz(a) and C Ry(b) C^T = Ry(b):
 *    the parent frame at the base origin with orientation R0 C in the palm (ground), the child frame
 *    with orientation C in the segment, and R = R0 C Rx(q_flex) Ry(q_add) C^T = R0 Rz(q_flex) Ry(q_add),
 *    kin.h's chain. The first coordinate is the flexion, the second the adduction.
 *  - Hinges: a PinJoint (rotation about the z axis of its frames) from (L_parent, 0, 0) in the parent.
 * OpenSim's offset frames take orientation as body-fixed X-Y-Z angles: R0 = Rx(a) Ry(b) Rz(c) gives
 * b = asin R0[0][2], a = atan2(-R0[1][2], R0[2][2]), c = atan2(-R0[0][1], R0[0][0]).
 *
 * Y up (OpenSim's convention, gravity along -Y): the palm is a body welded to the ground with its frame
 * (handsim's world: +X distal, +Y palmar, +Z radial, gravity -Z) turned by Rx(-90 deg), which maps
 * handsim's Z onto OpenSim's Y; every other frame hangs from the palm as in handsim.
 *
 * Muscles: the 15 units as Thelen2003Muscle with F0 (max_isometric_force), the optimal fibre length and
 * tendon slack length of muscles/tendons.tsv (scaled with the hand), pennation 0. A geometric unit's path
 * is its origin and insertion, as in handsim (exact at every posture); a constant-arm unit's path is two
 * points per joint it crosses, laid so that its arms at the rest posture are handsim's
 * (export_osim_path.c). Five intrinsics have no fibre length in the table: the export gives them the mean
 * of the intrinsic fibre lengths it has (FPB and APB), a placeholder named in the file's comment. The
 * Thelen curves are OpenSim's, not handsim's spring law (muscle.h): the muscles are there for OpenSim's
 * tools (static optimization, CMC), not to reproduce handsim's forces.
 *
 * A scene's cylinder: body "object" (a solid cylinder along handsim's Z), on a PlanarJoint to the palm
 * when free (the table holds it upright: x, y and the yaw about Z, coordinates object_x, object_y,
 * object_yaw), welded when fixed. No contact: OpenSim's contact forces have no cylinder. */
#include "export_internal.h"
#include "hand.h"
#include <math.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#define N(v) export_num(v)

/* R = Rx(a) Ry(b) Rz(c) -> (a, b, c); at b = +-90 deg only a + c or a - c is defined: a = 0 there, and
 * R's second row is (sin c, cos c, 0). "+ 0.0" writes a negative zero as 0. */
static void xyz_body_fixed(const double R[9], double out[3])
{
    double s = R[2] > 1 ? 1 : R[2] < -1 ? -1 : R[2];
    out[1] = asin(s);
    if (fabs(s) > 1 - 1e-12) {
        out[0] = 0;
        out[2] = atan2(R[3], R[4]);
    } else {
        out[0] = atan2(-R[5], R[8]);
        out[2] = atan2(-R[1], R[0]);
    }
    for (int i = 0; i < 3; i++) out[i] += 0.0;
}

static void coordinate(FILE *f, const struct hand_model *m, int d, const char *ind)
{
    double dflt = m->fused[d] ? m->fused_rad[d] : 0;
    fprintf(f,
            "%s<Coordinate name=\"%s\">\n%s  <motion_type>rotational</motion_type>\n"
            "%s  <default_value>%s</default_value>\n%s  <default_speed_value>0</default_speed_value>\n"
            "%s  <range>%s %s</range>\n%s  <clamped>true</clamped>\n%s  <locked>%s</locked>\n"
            "%s</Coordinate>\n",
            ind, hs_dof_name[d], ind, ind, N(dflt), ind, ind, N(m->stop_min_rad[d]), N(m->stop_max_rad[d]), ind, ind,
            m->fused[d] ? "true" : "false", ind);
}

static void offset_frame(FILE *f, const char *name, const char *parent, const double t[3], const double o[3])
{
    fprintf(f,
            "          <PhysicalOffsetFrame name=\"%s\">\n            <socket_parent>%s</socket_parent>\n"
            "            <translation>%s %s %s</translation>\n"
            "            <orientation>%s %s %s</orientation>\n          </PhysicalOffsetFrame>\n",
            name, parent, N(t[0]), N(t[1]), N(t[2]), N(o[0]), N(o[1]), N(o[2]));
}

static void joint(FILE *f, const struct hand_model *m, int j)
{
    int s = (int)hs_joint_segment((enum hs_joint)j);
    int d = (int)hs_joint_first_dof((enum hs_joint)j);
    int universal = j == JOINT_CMC || j == JOINT_MCP;
    char pname[96], cname[96], ppath[96], cpath[96];
    if (universal)
        snprintf(pname, sizeof pname, "palm_%s", hs_joint_name[j]), snprintf(ppath, sizeof ppath, "/bodyset/palm");
    else
        snprintf(pname, sizeof pname, "%s_%s", hs_segment_name[s - 1], hs_joint_name[j]),
            snprintf(ppath, sizeof ppath, "/bodyset/%s", hs_segment_name[s - 1]);
    snprintf(cname, sizeof cname, "%s_%s", hs_segment_name[s], hs_joint_name[j]);
    snprintf(cpath, sizeof cpath, "/bodyset/%s", hs_segment_name[s]);
    double zero[3] = {0, 0, 0}, t[3] = {0, 0, 0}, o[3] = {0, 0, 0}, oc[3] = {0, 0, 0};
    if (universal) {
        /* C: columns z, y, -x of the segment frame (row-major) */
        static const double C[9] = {0, 0, -1, 0, 1, 0, 1, 0, 0};
        const struct digit_base *b = &m->base[hs_segment_digit((enum hs_segment)s)];
        double R0C[9];
        for (int i = 0; i < 3; i++) {
            t[i] = b->origin_m[i];
            for (int k = 0; k < 3; k++)
                R0C[3 * i + k] = b->R0[3 * i] * C[k] + b->R0[3 * i + 1] * C[3 + k] + b->R0[3 * i + 2] * C[6 + k];
        }
        xyz_body_fixed(R0C, o);
        xyz_body_fixed(C, oc);
    } else {
        t[0] = m->seg[s - 1].length_m;
    }
    fprintf(f,
            "      <%s name=\"%s\">\n        <socket_parent_frame>%s</socket_parent_frame>\n"
            "        <socket_child_frame>%s</socket_child_frame>\n        <coordinates>\n",
            universal ? "UniversalJoint" : "PinJoint", hs_joint_name[j], pname, cname);
    coordinate(f, m, d, "          ");
    if (universal) coordinate(f, m, d + 1, "          ");
    fprintf(f, "        </coordinates>\n        <frames>\n");
    offset_frame(f, pname, ppath, t, o);
    offset_frame(f, cname, cpath, zero, universal ? oc : zero);
    fprintf(f, "        </frames>\n      </%s>\n", universal ? "UniversalJoint" : "PinJoint");
}

static void body(FILE *f, const struct hand_model *m, int s)
{
    const struct segment_geom *g = &m->seg[s];
    double Ia = g->mass_kg * g->radius_m * g->radius_m / 2;
    double It = g->mass_kg * (3 * g->radius_m * g->radius_m + g->length_m * g->length_m) / 12;
    fprintf(f,
            "      <Body name=\"%s\">\n        <mass>%s</mass>\n        <mass_center>%s 0 0</mass_center>\n"
            "        <inertia>%s %s %s 0 0 0</inertia>\n",
            hs_segment_name[s], N(g->mass_kg), N(g->length_m / 2), N(Ia), N(It), N(It));
    /* the segment drawn as its cylinder: OpenSim's cylinder lies along y of its frame, so the frame at
     * the middle of the segment is turned by -90 deg about z (y onto x) */
    fprintf(f,
            "        <components>\n          <PhysicalOffsetFrame name=\"%s_shaft\">\n"
            "            <socket_parent>..</socket_parent>\n"
            "            <translation>%s 0 0</translation>\n"
            "            <orientation>0 0 -1.5707963267948966</orientation>\n"
            "            <attached_geometry>\n              <Cylinder name=\"%s_shape\">\n"
            "                <socket_frame>..</socket_frame>\n"
            "                <radius>%s</radius>\n                <half_height>%s</half_height>\n"
            "              </Cylinder>\n            </attached_geometry>\n"
            "          </PhysicalOffsetFrame>\n        </components>\n      </Body>\n",
            hs_segment_name[s], N(g->length_m / 2), hs_segment_name[s], N(g->radius_m), N(g->length_m / 2));
}

static const char *frame_path(int seg, char *buf, size_t n)
{
    if (seg < 0) snprintf(buf, n, "/bodyset/palm");
    else snprintf(buf, n, "/bodyset/%s", hs_segment_name[seg]);
    return buf;
}

/* A body's mass block: mass, centre, inertia (Ixx Iyy Izz 0 0 0 about the centre). */
static void mass_props(FILE *f, double mass, const double c[3], const double I[3])
{
    fprintf(f,
            "        <mass>%s</mass>\n        <mass_center>%s %s %s</mass_center>\n"
            "        <inertia>%s %s %s 0 0 0</inertia>\n",
            N(mass), N(c[0]), N(c[1]), N(c[2]), N(I[0]), N(I[1]), N(I[2]));
}

/* The palm: the box of env_palm_box (the model's landmarks), of the hand's density, drawn as a Brick. */
static void palm_body(FILE *f, const struct hand_model *m)
{
    double lo[3], hi[3], c[3], h[3], I[3];
    env_palm_box(m, lo, hi);
    for (int i = 0; i < 3; i++) c[i] = (lo[i] + hi[i]) / 2, h[i] = (hi[i] - lo[i]) / 2;
    double mass = m->density_kg_per_m3 * 8 * h[0] * h[1] * h[2];
    /* a box of half-lengths h: I_x = m (h_y^2 + h_z^2)/3 about its centre, and so on */
    I[0] = mass * (h[1] * h[1] + h[2] * h[2]) / 3, I[1] = mass * (h[0] * h[0] + h[2] * h[2]) / 3;
    I[2] = mass * (h[0] * h[0] + h[1] * h[1]) / 3;
    fprintf(f, "      <Body name=\"palm\">\n");
    mass_props(f, mass, c, I);
    fprintf(
        f,
        "        <components>\n          <PhysicalOffsetFrame name=\"palm_box\">\n"
        "            <socket_parent>..</socket_parent>\n            <translation>%s %s %s</translation>\n"
        "            <orientation>0 0 0</orientation>\n            <attached_geometry>\n"
        "              <Brick name=\"palm_shape\">\n                <socket_frame>..</socket_frame>\n"
        "                <half_lengths>%s %s %s</half_lengths>\n              </Brick>\n"
        "            </attached_geometry>\n          </PhysicalOffsetFrame>\n        </components>\n      </Body>\n",
        N(c[0]), N(c[1]), N(c[2]), N(h[0]), N(h[1]), N(h[2]));
}

static int has_object(const struct environment *env)
{
    return env && (env->kind == ENV_FREE_CYLINDER || env->kind == ENV_FIXED_CYLINDER);
}

/* The cylinder along the palm's Z (handsim's vertical): OpenSim draws a Cylinder along y, so its frame
 * is turned by +90 deg about x (y onto z). */
static void object_body(FILE *f, const struct environment *env)
{
    const double r = env->radius_m, L = env->length_m, mass = env->kind == ENV_FREE_CYLINDER ? env->mass_kg : 1;
    double c[3] = {0, 0, 0},
           I[3] = {mass * (3 * r * r + L * L) / 12, mass * (3 * r * r + L * L) / 12, mass * r * r / 2};
    fprintf(f, "      <Body name=\"object\">\n");
    mass_props(f, mass, c, I);
    fprintf(f,
            "        <components>\n          <PhysicalOffsetFrame name=\"object_axis\">\n"
            "            <socket_parent>..</socket_parent>\n            <translation>0 0 0</translation>\n"
            "            <orientation>1.5707963267948966 0 0</orientation>\n            <attached_geometry>\n"
            "              <Cylinder name=\"object_shape\">\n                <socket_frame>..</socket_frame>\n"
            "                <radius>%s</radius>\n                <half_height>%s</half_height>\n"
            "              </Cylinder>\n            </attached_geometry>\n          </PhysicalOffsetFrame>\n"
            "        </components>\n      </Body>\n",
            N(r), N(L / 2));
}

static void translational(FILE *f, const char *name, const char *ind)
{
    fprintf(f,
            "%s<Coordinate name=\"%s\">\n%s  <motion_type>translational</motion_type>\n"
            "%s  <default_value>0</default_value>\n%s  <range>-0.5 0.5</range>\n%s</Coordinate>\n",
            ind, name, ind, ind, ind, ind);
}

/* The palm welded to the ground, turned Y up; the object on the palm at its start. */
static void palm_and_object_joints(FILE *f, const struct environment *env)
{
    double zero[3] = {0, 0, 0}, yup[3] = {-1.5707963267948966, 0, 0};
    fprintf(f, "      <WeldJoint name=\"palm_weld\">\n        <socket_parent_frame>ground_palm</socket_parent_frame>\n"
               "        <socket_child_frame>palm_origin</socket_child_frame>\n        <frames>\n");
    offset_frame(f, "ground_palm", "/ground", zero, yup);
    offset_frame(f, "palm_origin", "/bodyset/palm", zero, zero);
    fprintf(f, "        </frames>\n      </WeldJoint>\n");
    if (!has_object(env)) return;
    const int free_obj = env->kind == ENV_FREE_CYLINDER;
    const char *kind = free_obj ? "PlanarJoint" : "WeldJoint";
    fprintf(f,
            "      <%s name=\"object_%s\">\n        <socket_parent_frame>palm_table</socket_parent_frame>\n"
            "        <socket_child_frame>object_centre</socket_child_frame>\n",
            kind, free_obj ? "table" : "fixed");
    if (free_obj) {
        /* PlanarJoint: rotation about z, then translation along x and y, of its frames */
        fprintf(f, "        <coordinates>\n          <Coordinate name=\"object_yaw\">\n"
                   "            <motion_type>rotational</motion_type>\n            <default_value>0</default_value>\n"
                   "            <range>-3.14159 3.14159</range>\n          </Coordinate>\n");
        translational(f, "object_x", "          ");
        translational(f, "object_y", "          ");
        fprintf(f, "        </coordinates>\n");
    }
    fprintf(f, "        <frames>\n");
    offset_frame(f, "palm_table", "/bodyset/palm", env->centre_m, zero);
    offset_frame(f, "object_centre", "/bodyset/object", zero, zero);
    fprintf(f, "        </frames>\n      </%s>\n", kind);
}

/* The placeholder optimal fibre length of the units the table gives none: the mean of the intrinsic
 * units' that it gives (FPB, APB), 0 if none. */
static double fibre_placeholder_m(const struct hand_model *m)
{
    double sum = 0;
    int n = 0;
    for (int u = 0; u < MUS_COUNT; u++)
        if (m->muscle[u].fibre_length_m > 0 && m->muscle[u].tendon_slack_m < 0.05)
            sum += m->muscle[u].fibre_length_m, n++;
    return n ? sum / n : 0;
}

static void path_point(FILE *f, const char *name, int seg, const double pos[3])
{
    char fp[96];
    fprintf(f,
            "                <PathPoint name=\"%s\">\n                  <socket_parent_frame>%s</socket_parent_frame>\n"
            "                  <location>%s %s %s</location>\n                </PathPoint>\n",
            name, frame_path(seg, fp, sizeof fp), N(pos[0]), N(pos[1]), N(pos[2]));
}

static void muscle(FILE *f, const struct hand_model *m, int u, double placeholder_m)
{
    const struct muscle_params *p = &m->muscle[u];
    struct osim_path path = {0};
    if (m->geometric[u]) {
        const struct muscle_line *l = &m->line[u];
        path.n = 2, path.seg[0] = l->origin_seg, path.seg[1] = l->insertion_seg;
        memcpy(path.pos_m[0], l->origin_m, sizeof path.pos_m[0]);
        memcpy(path.pos_m[1], l->insertion_m, sizeof path.pos_m[1]);
    } else if (!osim_path_points(m, u, &path)) {
        return;
    }
    double lf = p->fibre_length_m > 0 ? p->fibre_length_m : placeholder_m;
    fprintf(f,
            "        <Thelen2003Muscle name=\"%s\">\n          <min_control>0</min_control>\n"
            "          <max_control>%s</max_control>\n          <max_isometric_force>%s</max_isometric_force>\n"
            "          <optimal_fiber_length>%s</optimal_fiber_length>\n"
            "          <tendon_slack_length>%s</tendon_slack_length>\n"
            "          <pennation_angle_at_optimal>0</pennation_angle_at_optimal>\n"
            "          <activation_time_constant>%s</activation_time_constant>\n"
            "          <deactivation_time_constant>%s</deactivation_time_constant>\n"
            "          <GeometryPath name=\"path\">\n            <PathPointSet>\n              <objects>\n",
            hs_muscle_abbr[u], N(model_activation(m, u, 1.0)), N(p->F0_N), N(lf), N(p->tendon_slack_m),
            N(p->activation_tau_s), N(p->activation_tau_s));
    for (int k = 0; k < path.n; k++) {
        char name[64];
        snprintf(name, sizeof name, "%s_p%d", hs_muscle_abbr[u], k + 1);
        path_point(f, name, path.seg[k], path.pos_m[k]);
    }
    fprintf(f, "              </objects>\n            </PathPointSet>\n          </GeometryPath>\n"
               "        </Thelen2003Muscle>\n");
}

int export_osim(FILE *f, const struct hand_model *m, const struct environment *env, const char *source,
                struct hs_error *err)
{
    const double placeholder = fibre_placeholder_m(m);
    fprintf(f,
            "%s (OpenSim 4) of %s: hand %.4g cm x %.4g cm; coordinates as trajectory.mot's columns;\n"
            "     Y up (the palm welded to the ground turned by -90 deg about X: handsim's Z is OpenSim's Y).\n"
            "     Muscles: Thelen2003Muscle, F0 and lengths from muscles/ (scaled with the hand), pennation 0;\n"
            "     path points give handsim's moment arms at the rest posture (docs/export.md).\n"
            "     No fibre length in the table, placeholder %.4g cm (the mean of FPB's and APB's):",
            EXPORT_SIGNATURE, source, 100 * m->hand_length_m, 100 * m->hand_breadth_m, 100 * placeholder);
    for (int u = 0; u < MUS_COUNT; u++)
        if (!(m->muscle[u].fibre_length_m > 0)) fprintf(f, " %s", hs_muscle_abbr[u]);
    fprintf(f, ". -->\n<OpenSimDocument Version=\"40000\">\n  <Model name=\"handsim\">\n");
    fprintf(f, "    <credits>handsim export</credits>\n    <length_units>meters</length_units>\n"
               "    <force_units>N</force_units>\n");
    /* handsim's gravity (0, 0, -g) in the palm frame is (0, -g, 0) in the ground after Rx(-90 deg) */
    fprintf(f, "    <gravity>%s %s %s</gravity>\n", N(m->gravity_m_per_s2[0]), N(m->gravity_m_per_s2[2]),
            N(-m->gravity_m_per_s2[1]));
    fprintf(f, "    <Ground name=\"ground\"/>\n    <BodySet name=\"bodyset\">\n      <objects>\n");
    palm_body(f, m);
    for (int s = 0; s < SEG_COUNT; s++) body(f, m, s);
    if (has_object(env)) object_body(f, env);
    fprintf(f, "      </objects>\n    </BodySet>\n    <JointSet name=\"jointset\">\n      <objects>\n");
    palm_and_object_joints(f, env);
    /* parents before children */
    static const int order[JOINT_COUNT] = {JOINT_CMC, JOINT_MP, JOINT_IP, JOINT_MCP, JOINT_PIP, JOINT_DIP};
    for (int k = 0; k < JOINT_COUNT; k++) joint(f, m, order[k]);
    fprintf(f, "      </objects>\n    </JointSet>\n    <ForceSet name=\"forceset\">\n      <objects>\n");
    for (int u = 0; u < MUS_COUNT; u++) muscle(f, m, u, placeholder);
    fprintf(f, "      </objects>\n    </ForceSet>\n  </Model>\n</OpenSimDocument>\n");
    if (ferror(f))
        return hs_fail(err, HS_EINTERNAL, "", 0, "", "write failed: %s",
                       strerror(errno)); /* the caller names the file */
    return HS_OK;
}
