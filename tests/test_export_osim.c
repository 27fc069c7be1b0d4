/* test_export_osim.c: the OpenSim export's muscles, checked without OpenSim (which is not available
 * here) by this file's own reading of the .osim (libxml2) and its own kinematics of OpenSim's joints
 * (WeldJoint: none; UniversalJoint: about x of its frames, then the new y; PinJoint: about z; a body's
 * frame = parent body * parent offset * joint * child offset^-1). The moment arms a muscle's path points
 * imply, -dL/dq by central differences of the polyline's length, are handsim's at the rest posture; the
 * 15 units are Thelen2003Muscle with the model's F0, fibre and tendon slack lengths and pennation 0; the
 * palm and the object are bodies; the controls .sto has one column per muscle. Links libxml2 (the
 * tests only). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "handsim_run.h"
#include "osim_frames.h"
#include "kin.h"
#include "path.h"
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xpath.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char tmpdir[256], osim[400], sto[400];
static xmlDocPtr doc;
static xmlXPathContextPtr xp;

static int setup(void **state)
{
    if (!make_tmp(tmpdir, sizeof tmpdir, "test-export-osim")) return -1;
    if (setup_model(state)) return -1;
    char errp[400];
    snprintf(osim, sizeof osim, "%s/grasp.osim", tmpdir);
    snprintf(sto, sizeof sto, "%s/grasp_controls.sto", tmpdir);
    snprintf(errp, sizeof errp, "%s/grasp.err", tmpdir);
    const char *a[] = {"export", "--osim", osim, "scenes/palmar_dynamic.cfg", "--case", "4", NULL};
    if (handsim_run(a, errp, 120) != 0) return -1;
    doc = xmlReadFile(osim, NULL, XML_PARSE_NONET);
    if (!doc) return -1;
    xp = xmlXPathNewContext(doc);
    return xp ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    xmlXPathFreeContext(xp);
    xmlFreeDoc(doc);
    xmlCleanupParser();
    remove_tree(tmpdir);
    return 0;
}

/* ---- reading the file ------------------------------------------------------------------------ */

static xmlNodeSetPtr nodes(const char *expr, xmlXPathObjectPtr *keep)
{
    *keep = xmlXPathEvalExpression((const xmlChar *)expr, xp);
    if (!*keep) fail_msg("bad XPath %s", expr);
    return (*keep)->nodesetval;
}

static int count(const char *expr)
{
    xmlXPathObjectPtr o;
    xmlNodeSetPtr s = nodes(expr, &o);
    int n = s ? s->nodeNr : 0;
    xmlXPathFreeObject(o);
    return n;
}

/* The text of the child element `name` of node n (NULL: none). */
static const char *child_text(xmlNodePtr n, const char *name)
{
    for (xmlNodePtr c = n->children; c; c = c->next)
        if (c->type == XML_ELEMENT_NODE && strcmp((const char *)c->name, name) == 0)
            return c->children ? (const char *)c->children->content : "";
    return NULL;
}

static double child_num(xmlNodePtr n, const char *name)
{
    const char *t = child_text(n, name);
    if (!t) fail_msg("<%s> has no <%s>", n->name, name);
    return strtod(t, NULL);
}

static void child_vec(xmlNodePtr n, const char *name, double v[3])
{
    const char *t = child_text(n, name);
    if (!t || sscanf(t, "%lf %lf %lf", &v[0], &v[1], &v[2]) != 3) fail_msg("<%s>/<%s>: not 3 numbers", n->name, name);
}

static xmlNodePtr child_elem(xmlNodePtr n, const char *name)
{
    for (xmlNodePtr c = n->children; c; c = c->next)
        if (c->type == XML_ELEMENT_NODE && strcmp((const char *)c->name, name) == 0) return c;
    return NULL;
}

static const char *attr(xmlNodePtr n, const char *name)
{
    static char buf[8][128];
    static int k;
    xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
    char *b = buf[k++ % 8];
    snprintf(b, 128, "%s", v ? (const char *)v : "");
    xmlFree(v);
    return b;
}

/* ---- OpenSim's kinematics, as its documentation states it -------------------------------------- */

#define MAX_BODIES 16
struct frame {
    double R[9], o[3];
}; /* x_ground = R x_local + o */


static void compose(const struct frame *a, const struct frame *b, struct frame *out)
{
    struct frame t;
    mat_mul(a->R, b->R, t.R);
    for (int i = 0; i < 3; i++)
        t.o[i] = a->o[i] + a->R[3 * i] * b->o[0] + a->R[3 * i + 1] * b->o[1] + a->R[3 * i + 2] * b->o[2];
    *out = t;
}

static void invert(const struct frame *a, struct frame *out)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) out->R[3 * i + j] = a->R[3 * j + i];
    for (int i = 0; i < 3; i++)
        out->o[i] = -(out->R[3 * i] * a->o[0] + out->R[3 * i + 1] * a->o[1] + out->R[3 * i + 2] * a->o[2]);
}

struct bodies {
    int n;
    char name[MAX_BODIES][64];
    struct frame X[MAX_BODIES];
};

static int body_index(struct bodies *B, const char *path)
{
    const char *name = strcmp(path, "/ground") == 0 ? "ground" : strncmp(path, "/bodyset/", 9) == 0 ? path + 9 : NULL;
    if (!name) fail_msg("frame path %s", path);
    for (int i = 0; i < B->n; i++)
        if (strcmp(B->name[i], name) == 0) return i;
    fail_msg("no body %s", name);
    return -1;
}

/* The value of a coordinate: handsim's DoF of that name, 0 for the object's. */
static double coord_value(const char *name, const double q[DOF_COUNT])
{
    for (int d = 0; d < DOF_COUNT; d++)
        if (strcmp(name, hs_dof_name[d]) == 0) return q[d];
    return 0;
}

/* Every body's frame in the ground at posture q: the joints in file order (parents first). */
static void pose(const double q[DOF_COUNT], struct bodies *B)
{
    xmlXPathObjectPtr ob, oj;
    xmlNodeSetPtr bs = nodes("//BodySet/objects/Body", &ob), js = nodes("//JointSet/objects/*", &oj);
    B->n = 1;
    snprintf(B->name[0], sizeof B->name[0], "ground");
    memset(&B->X[0], 0, sizeof B->X[0]);
    B->X[0].R[0] = B->X[0].R[4] = B->X[0].R[8] = 1;
    for (int i = 0; i < bs->nodeNr && B->n < MAX_BODIES; i++)
        snprintf(B->name[B->n++], sizeof B->name[0], "%s", attr(bs->nodeTab[i], "name"));
    for (int i = 0; i < js->nodeNr; i++) {
        xmlNodePtr j = js->nodeTab[i];
        const char *type = (const char *)j->name;
        xmlNodePtr frames = child_elem(j, "frames"), f[2] = {NULL, NULL};
        int nf = 0;
        for (xmlNodePtr c = frames->children; c; c = c->next)
            if (c->type == XML_ELEMENT_NODE && nf < 2) f[nf++] = c;
        assert_int_equal(nf, 2); /* parent offset, then child offset (by their sockets below) */
        struct frame off[2];
        int body[2];
        for (int k = 0; k < 2; k++) {
            double o[3];
            child_vec(f[k], "translation", off[k].o);
            child_vec(f[k], "orientation", o);
            euler_xyz(o, off[k].R);
            body[k] = body_index(B, child_text(f[k], "socket_parent"));
        }
        assert_string_equal(child_text(j, "socket_parent_frame"), attr(f[0], "name"));
        assert_string_equal(child_text(j, "socket_child_frame"), attr(f[1], "name"));
        double c[2] = {0, 0};
        xmlNodePtr cs = child_elem(j, "coordinates");
        int nc = 0;
        for (xmlNodePtr k = cs ? cs->children : NULL; k; k = k->next)
            if (k->type == XML_ELEMENT_NODE && nc < 2) c[nc++] = coord_value(attr(k, "name"), q);
        struct frame J = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};
        if (strcmp(type, "UniversalJoint") == 0) {
            double A[9], Bm[9];
            rot_axis(0, c[0], A), rot_axis(1, c[1], Bm);
            mat_mul(A, Bm, J.R);
        } else if (strcmp(type, "PinJoint") == 0) {
            rot_axis(2, c[0], J.R);
        } else if (strcmp(type, "PlanarJoint") != 0 && strcmp(type, "WeldJoint") != 0) {
            fail_msg("joint type %s", type);
        }
        struct frame t, inv;
        compose(&B->X[body[0]], &off[0], &t);
        compose(&t, &J, &t);
        invert(&off[1], &inv);
        compose(&t, &inv, &B->X[body[1]]);
    }
    xmlXPathFreeObject(ob);
    xmlXPathFreeObject(oj);
}

/* The length of muscle node mus's path at posture q. */
static double path_length(xmlNodePtr mus, const double q[DOF_COUNT])
{
    static struct bodies B;
    pose(q, &B);
    xmlNodePtr set = child_elem(child_elem(child_elem(mus, "GeometryPath"), "PathPointSet"), "objects");
    double prev[3], L = 0;
    int n = 0;
    for (xmlNodePtr p = set->children; p; p = p->next) {
        if (p->type != XML_ELEMENT_NODE) continue;
        assert_string_equal((const char *)p->name, "PathPoint");
        double loc[3], x[3];
        child_vec(p, "location", loc);
        const struct frame *F = &B.X[body_index(&B, child_text(p, "socket_parent_frame"))];
        for (int i = 0; i < 3; i++)
            x[i] = F->o[i] + F->R[3 * i] * loc[0] + F->R[3 * i + 1] * loc[1] + F->R[3 * i + 2] * loc[2];
        if (n++)
            L += sqrt((x[0] - prev[0]) * (x[0] - prev[0]) + (x[1] - prev[1]) * (x[1] - prev[1]) +
                      (x[2] - prev[2]) * (x[2] - prev[2]));
        memcpy(prev, x, sizeof prev);
    }
    assert_true(n >= 2);
    return L;
}

/* r = -dL/dq by central differences (h = 1e-6 rad: truncation ~ h^2 L''' and round-off ~ 1e-16 L/h, both
 * below 1e-10 m for paths of 10 cm). */
static double arm_m(xmlNodePtr mus, const double q[DOF_COUNT], int d)
{
    const double h = 1e-6;
    double qp[DOF_COUNT], qm[DOF_COUNT];
    memcpy(qp, q, sizeof qp), memcpy(qm, q, sizeof qm);
    qp[d] += h, qm[d] -= h;
    return -(path_length(mus, qp) - path_length(mus, qm)) / (2 * h);
}

static xmlNodePtr muscle_node(int u, xmlXPathObjectPtr *keep)
{
    char e[128];
    snprintf(e, sizeof e, "//ForceSet/objects/Thelen2003Muscle[@name=\"%s\"]", hs_muscle_abbr[u]);
    xmlNodeSetPtr s = nodes(e, keep);
    if (!s || s->nodeNr != 1) fail_msg("no Thelen2003Muscle %s", hs_muscle_abbr[u]);
    return s->nodeTab[0];
}

/* ---- the tests ------------------------------------------------------------------------------- */

/* Moment-arm tolerance at the rest posture: 1e-8 m (1e-6 cm), far above the differences' error (1e-10 m)
 * and far below the 0.01 cm the data tables give the arms to. */
#define ARM_TOL_M 1e-8

/* The path's arms at the rest posture (each DoF at its passive rest angle) are handsim's, for every unit
 * at every DoF, including the zeros (a unit that does not cross a DoF must not act on it). */
static void test_osim_arms_at_rest_are_handsims(void **state)
{
    (void)state;
    double q[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) q[d] = M.passive[d].rest_rad;
    struct hand_pose p;
    static struct path_eval pe;
    kin_forward(&M, q, &p);
    path_evaluate(&M, &p, q, &pe);
    double worst = 0;
    int nonzero = 0;
    for (int u = 0; u < MUS_COUNT; u++) {
        xmlXPathObjectPtr keep;
        xmlNodePtr mus = muscle_node(u, &keep);
        for (int d = 0; d < DOF_COUNT; d++) {
            double r = arm_m(mus, q, d);
            if (fabs(r - pe.r_m[u][d]) > ARM_TOL_M)
                print_error("%s at %s: path %.6f cm, handsim %.6f cm\n", hs_muscle_abbr[u], hs_dof_name[d], 100 * r,
                            100 * pe.r_m[u][d]);
            worst = fmax(worst, fabs(r - pe.r_m[u][d]));
            nonzero += fabs(pe.r_m[u][d]) > 1e-4;
        }
        xmlXPathFreeObject(keep);
    }
    print_message("osim arms at the rest posture: largest difference from handsim %.2e cm over %d nonzero arms\n",
                  100 * worst, nonzero);
    assert_true(nonzero >= 40);
    assert_true(worst < ARM_TOL_M);
}

/* Away from the rest posture: a geometric unit's path is handsim's line (its arms agree at any posture);
 * a constant-arm unit's straight pieces turn with the joint, so its arms drift from handsim's constant
 * ones. Measured here at +-20 deg from rest in each DoF alone, for docs/export.md (in cm, and relative
 * where handsim's arm is 0.5 cm or more); bounded so that a construction that makes it worse is seen. */
static void test_osim_arms_away_from_rest(void **state)
{
    (void)state;
    double rest[DOF_COUNT], worst_rel = 0, worst_cm = 0;
    char where[96] = "";
    for (int d = 0; d < DOF_COUNT; d++) rest[d] = M.passive[d].rest_rad;
    static struct path_eval pe;
    for (int u = 0; u < MUS_COUNT; u++) {
        xmlXPathObjectPtr keep;
        xmlNodePtr mus = muscle_node(u, &keep);
        for (int d = 0; d < DOF_COUNT; d++)
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                double q[DOF_COUNT];
                memcpy(q, rest, sizeof q);
                q[d] += sgn * 20 * HS_DEG;
                struct hand_pose p;
                kin_forward(&M, q, &p);
                path_evaluate(&M, &p, q, &pe);
                for (int k = 0; k < DOF_COUNT; k++) {
                    double r = arm_m(mus, q, k), h = pe.r_m[u][k], e = fabs(r - h);
                    if (M.geometric[u]) {
                        assert_true(e < ARM_TOL_M);
                        continue;
                    }
                    if (100 * e > worst_cm)
                        worst_cm = 100 * e, snprintf(where, sizeof where, "%s at %s, %s %+d deg", hs_muscle_abbr[u],
                                                     hs_dof_name[k], hs_dof_name[d], 20 * sgn);
                    if (fabs(h) >= 0.005) worst_rel = fmax(worst_rel, e / fabs(h));
                }
            }
        xmlXPathFreeObject(keep);
    }
    print_message("osim arms 20 deg from rest: constant-arm units within %.3f cm of handsim (worst %s), within "
                  "%.0f%% where handsim's arm is 0.5 cm or more; geometric units exact\n",
                  worst_cm, where, 100 * worst_rel);
    assert_true(worst_cm < 0.5 && worst_rel < 0.5);
}

/* The 15 units as Thelen2003Muscle with the model's F0, optimal fibre length (the placeholder where the
 * table has none, named in the comment), tendon slack length, pennation 0. */
static void test_osim_muscle_parameters(void **state)
{
    (void)state;
    assert_int_equal(count("//ForceSet/objects/Thelen2003Muscle"), MUS_COUNT);
    assert_int_equal(count("//ForceSet/objects/*"), MUS_COUNT);
    double sum = 0;
    int n = 0;
    for (int u = 0; u < MUS_COUNT; u++)
        if (M.muscle[u].fibre_length_m > 0 && M.muscle[u].tendon_slack_m < 0.05) sum += M.muscle[u].fibre_length_m, n++;
    assert_int_equal(n, 2); /* FPB and APB: the intrinsics with a transcribed fibre length */
    char *text = read_all(osim, NULL);
    for (int u = 0; u < MUS_COUNT; u++) {
        xmlXPathObjectPtr keep;
        xmlNodePtr mus = muscle_node(u, &keep);
        const struct muscle_params *mp = &M.muscle[u];
        assert_float_equal(child_num(mus, "max_isometric_force"), mp->F0_N, 1e-12);
        assert_float_equal(child_num(mus, "tendon_slack_length"), mp->tendon_slack_m, 1e-15);
        assert_float_equal(child_num(mus, "pennation_angle_at_optimal"), 0, 0);
        double lf = child_num(mus, "optimal_fiber_length");
        if (mp->fibre_length_m > 0) {
            assert_float_equal(lf, mp->fibre_length_m, 1e-15);
        } else {
            assert_float_equal(lf, sum / n, 1e-15);
            char want[16];
            snprintf(want, sizeof want, " %s", hs_muscle_abbr[u]);
            const char *c = strstr(text, "placeholder");
            assert_non_null(c);
            assert_true(strstr(c, want) && strstr(c, want) < strstr(text, "-->"));
        }
        xmlXPathFreeObject(keep);
    }
    free(text);
    /* FDS's values by hand: F0 72 N, fibre 8.35 cm, slack 33.8 cm (muscles/, the reference hand) */
    xmlXPathObjectPtr keep;
    xmlNodePtr fds = muscle_node(MUS_FDS, &keep);
    assert_float_equal(child_num(fds, "max_isometric_force"), 72, 1e-12);
    assert_float_equal(child_num(fds, "optimal_fiber_length"), 0.0835, 1e-12);
    assert_float_equal(child_num(fds, "tendon_slack_length"), 0.338, 1e-12);
    xmlXPathFreeObject(keep);
}

/* The palm and the object are bodies; the object stands on the table's plane (a PlanarJoint about the
 * palm's Z, OpenSim's vertical); Y up. */
static void test_osim_palm_object_y_up(void **state)
{
    (void)state;
    assert_int_equal(count("//BodySet/objects/Body[@name=\"palm\"]"), 1);
    assert_int_equal(count("//BodySet/objects/Body[@name=\"object\"]"), 1);
    assert_int_equal(count("//Body[@name=\"palm\"]//Brick"), 1);
    assert_int_equal(count("//PlanarJoint[@name=\"object_table\"]//Coordinate"), 3);
    xmlXPathObjectPtr keep;
    xmlNodeSetPtr obj = nodes("//BodySet/objects/Body[@name=\"object\"]", &keep);
    assert_float_equal(child_num(obj->nodeTab[0], "mass"), 0.9, 1e-12);
    xmlXPathFreeObject(keep);
    /* the object's axis is OpenSim's Y (vertical) at the default pose */
    double q[DOF_COUNT] = {0};
    static struct bodies B;
    pose(q, &B);
    const struct frame *F = &B.X[body_index(&B, "/bodyset/object")];
    assert_float_equal(F->R[3 * 1 + 2], 1, 1e-12); /* the body's z (handsim's vertical) along ground Y */
    xmlNodeSetPtr g = nodes("//Model/gravity", &keep);
    double gv[3];
    assert_int_equal(sscanf((const char *)g->nodeTab[0]->children->content, "%lf %lf %lf", &gv[0], &gv[1], &gv[2]), 3);
    xmlXPathFreeObject(keep);
    assert_true(gv[0] == 0 && gv[2] == 0 && gv[1] < -9.8);
}

/* The controls .sto: OpenSim's Storage header, the time column and one column per muscle of the model,
 * nRows rows of values in [0, 1]. */
static void test_osim_controls_sto(void **state)
{
    (void)state;
    FILE *f = fopen(sto, "r");
    assert_non_null(f);
    char line[2048];
    int nrows = -1, ncols = -1, rows = 0, header = 1;
    while (fgets(line, sizeof line, f)) {
        if (header) {
            sscanf(line, "nRows=%d", &nrows);
            sscanf(line, "nColumns=%d", &ncols);
            if (strncmp(line, "endheader", 9) == 0) {
                header = 0;
                assert_non_null(fgets(line, sizeof line, f));
                char want[1024] = "time";
                for (int u = 0; u < MUS_COUNT; u++) strcat(want, "\t"), strcat(want, hs_muscle_abbr[u]);
                assert_int_equal(strncmp(line, want, strlen(want)), 0);
            }
            continue;
        }
        char *p = line;
        double t = strtod(p, &p);
        assert_true(t >= 0);
        for (int u = 0; u < MUS_COUNT; u++) {
            double v = strtod(p, &p);
            assert_true(v >= 0 && v <= 1);
        }
        rows++;
    }
    fclose(f);
    assert_int_equal(ncols, MUS_COUNT + 1);
    assert_int_equal(rows, nrows);
    assert_true(rows >= 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_osim_arms_at_rest_are_handsims),
        cmocka_unit_test(test_osim_arms_away_from_rest),
        cmocka_unit_test(test_osim_muscle_parameters),
        cmocka_unit_test(test_osim_palm_object_y_up),
        cmocka_unit_test(test_osim_controls_sto),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
