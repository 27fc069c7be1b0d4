/* gl.c: the only OSMesa/GL user (gl.h). Fixed-function OpenGL 1.x on Mesa's software rasteriser:
 * every primitive is a unit shape compiled once into a display list (sphere, open and closed
 * cylinder, cone) and placed by one matrix, so a frame is a few dozen glCallList calls.
 *
 * Lighting: two directional lights fixed to the camera (a key light from the upper left, a weak fill
 * from the lower right) and a global ambient term, so every view preset is lit the same way. Normals
 * of the non-uniformly scaled unit shapes are fixed by GL_NORMALIZE (GL uses the inverse transpose).
 * Planes are lit on both sides (two-sided lighting): the table may be seen from below. Back faces of
 * the closed solids are culled (half the rasteriser's work on spheres and tubes; the images are the
 * same), not those of planes or of the arrows' open shafts.
 *
 * A phalanx narrows distally: its capsule is two spheres joined by a cone frustum drawn per frame
 * (SLICES facets, normals of the cone's side). The object's cylinder has OBJECT_SLICES facets, so
 * its outline stays round at 1600 px (a facet spans 3.75 degrees). Ghosts (a target posture) are
 * blended at GHOST_ALPHA over the solids, once per pixel (a depth pass first). In pick mode every primitive is
 * flat, unlit, in the colour that names its part (gl.h), and only the solids are drawn. */
#include "gl.h"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glu.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SUPERSAMPLE 2
#define SLICES 24
#define STACKS 16
#define OBJECT_SLICES 96
#define GHOST_ALPHA 0.38f

enum { LIST_SPHERE, LIST_HEMISPHERE, LIST_CYLINDER, LIST_CONE, LIST_OBJECT_CYLINDER, LIST_COUNT };

struct gl_ctx {
    OSMesaContext ctx;
    uint8_t *buf;     /* SUPERSAMPLE*w x SUPERSAMPLE*h RGBA, bottom row first (OSMesa's default) */
    int buf_w, buf_h; /* px of buf */
    GLuint lists;     /* LIST_COUNT consecutive display lists; 0 until the first draw */
};

static int fail(char *err, size_t errn, const char *msg)
{
    if (err && errn) snprintf(err, errn, "render (gl): %s", msg);
    return 1;
}

struct gl_ctx *gl_create(char *err, size_t errn)
{
    struct gl_ctx *g = calloc(1, sizeof *g);
    if (!g) {
        fail(err, errn, "out of memory");
        return NULL;
    }
    g->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!g->ctx) {
        fail(err, errn, "OSMesaCreateContextExt failed (is libosmesa6 installed?)");
        free(g);
        return NULL;
    }
    return g;
}

void gl_destroy(struct gl_ctx *g)
{
    if (!g) return;
    if (OSMesaGetCurrentContext() == g->ctx)
        OSMesaMakeCurrent(NULL, NULL, 0, 0, 0); /* unbind first: Mesa may keep a current context alive */
    OSMesaDestroyContext(g->ctx);               /* frees the display lists with it */
    free(g->buf);
    free(g);
}

/* The unit half sphere z >= 0 (pole at +Z), SLICES x STACKS / 2 facets, unit normals, front faces
 * outward (counter-clockwise seen from outside). A capsule's ends are these: the other halves would
 * lie inside the cone and only cost the rasteriser. */
static void hemisphere(void)
{
    const double PI_ = 3.14159265358979323846;
    for (int j = 0; j < STACKS / 2; j++) {
        double a0 = PI_ / 2 * j / (STACKS / 2), a1 = PI_ / 2 * (j + 1) / (STACKS / 2);
        glBegin(GL_QUAD_STRIP);
        for (int i = 0; i <= SLICES; i++) {
            double t = 2 * PI_ * i / SLICES, c = cos(t), sn = sin(t);
            /* the upper ring first: counter-clockwise seen from outside */
            double p1[3] = {cos(a1) * c, cos(a1) * sn, sin(a1)}, p0[3] = {cos(a0) * c, cos(a0) * sn, sin(a0)};
            glNormal3dv(p1);
            glVertex3dv(p1);
            glNormal3dv(p0);
            glVertex3dv(p0);
        }
        glEnd();
    }
}

/* The unit shapes, along +Z from z = 0 to z = 1, radius 1. Caps face outwards. */
static int build_lists(struct gl_ctx *g)
{
    GLUquadric *q = gluNewQuadric();
    if (!q) return 1;
    gluQuadricNormals(q, GLU_SMOOTH);
    g->lists = glGenLists(LIST_COUNT);
    if (g->lists == 0) {
        gluDeleteQuadric(q);
        return 1;
    }
    glNewList(g->lists + LIST_HEMISPHERE, GL_COMPILE);
    hemisphere();
    glEndList();
    glNewList(g->lists + LIST_SPHERE, GL_COMPILE);
    gluSphere(q, 1.0, SLICES, STACKS);
    glEndList();
    glNewList(g->lists + LIST_CYLINDER, GL_COMPILE);
    gluCylinder(q, 1.0, 1.0, 1.0, SLICES, 1);
    glEndList();
    glNewList(g->lists + LIST_OBJECT_CYLINDER, GL_COMPILE);
    gluCylinder(q, 1.0, 1.0, 1.0, OBJECT_SLICES, 1);
    glPushMatrix();
    glTranslated(0, 0, 1);
    gluDisk(q, 0.0, 1.0, OBJECT_SLICES, 1);
    glPopMatrix();
    glPushMatrix();
    glRotated(180.0, 1, 0, 0);
    gluDisk(q, 0.0, 1.0, OBJECT_SLICES, 1);
    glPopMatrix();
    glEndList();
    glNewList(g->lists + LIST_CONE, GL_COMPILE);
    gluCylinder(q, 1.0, 0.0, 1.0, SLICES, 1);
    glPushMatrix();
    glRotated(180.0, 1, 0, 0);
    gluDisk(q, 0.0, 1.0, SLICES, 1);
    glPopMatrix();
    glEndList();
    gluDeleteQuadric(q);
    return 0;
}

/* The frame of the axis a -> b: n along it (unit), u and v unit and perpendicular to it with
 * u x v = n; d = b - a. 0, or 1 when a and b coincide. */
static int axis_frame(const double a[3], const double b[3], double d[3], double n[3], double u[3], double v[3])
{
    for (int k = 0; k < 3; k++) d[k] = b[k] - a[k];
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (len < 1e-12) return 1;
    for (int k = 0; k < 3; k++) n[k] = d[k] / len;
    double seed[3] = {0, 0, 0};
    seed[fabs(n[0]) < 0.6 ? 0 : (fabs(n[1]) < 0.6 ? 1 : 2)] = 1.0;
    u[0] = n[1] * seed[2] - n[2] * seed[1], u[1] = n[2] * seed[0] - n[0] * seed[2],
    u[2] = n[0] * seed[1] - n[1] * seed[0];
    double ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; k++) u[k] /= ul;
    v[0] = n[1] * u[2] - n[2] * u[1], v[1] = n[2] * u[0] - n[0] * u[2], v[2] = n[0] * u[1] - n[1] * u[0];
    return 0;
}

/* Draw unit shape `list` stretched from a to b with radius r: columns u r, v r, b - a, a, with
 * u, v unit, perpendicular to the axis and u x v along it (a proper rotation, so faces stay outward). */
static void draw_along(const struct gl_ctx *g, int list, const double a[3], const double b[3], double r)
{
    double d[3], n[3], u[3], v[3];
    if (axis_frame(a, b, d, n, u, v)) return;
    GLdouble m[16] = {u[0] * r, u[1] * r, u[2] * r, 0, v[0] * r, v[1] * r, v[2] * r, 0,
                      d[0],     d[1],     d[2],     0, a[0],     a[1],     a[2],     1};
    glPushMatrix();
    glMultMatrixd(m);
    glCallList(g->lists + (GLuint)list);
    glPopMatrix();
}

/* The side of a cone frustum from a (radius ra) to b (radius rb), SLICES facets with smooth normals
 * (tilted by the slope (ra - rb) / length so the shading matches the cone). */
static void draw_frustum(const double a[3], const double b[3], double ra, double rb)
{
    double d[3], n[3], u[3], v[3];
    if (axis_frame(a, b, d, n, u, v)) return;
    double slope = (ra - rb) / sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    glBegin(GL_QUAD_STRIP);
    for (int i = 0; i <= SLICES; i++) {
        double ang = 2.0 * 3.14159265358979323846 * i / SLICES, c = cos(ang), sn = sin(ang);
        double radial[3] = {c * u[0] + sn * v[0], c * u[1] + sn * v[1], c * u[2] + sn * v[2]};
        glNormal3d(radial[0] + slope * n[0], radial[1] + slope * n[1], radial[2] + slope * n[2]);
        /* b before a: the strip's quads are then counter-clockwise seen from outside (front faces,
         * which two-sided lighting lights with the normal as given) */
        glVertex3d(b[0] + rb * radial[0], b[1] + rb * radial[1], b[2] + rb * radial[2]);
        glVertex3d(a[0] + ra * radial[0], a[1] + ra * radial[1], a[2] + ra * radial[2]);
    }
    glEnd();
}

static void draw_sphere(const struct gl_ctx *g, const double c[3], double r)
{
    glPushMatrix();
    glTranslated(c[0], c[1], c[2]);
    glScaled(r, r, r);
    glCallList(g->lists + LIST_SPHERE);
    glPopMatrix();
}

/* A capsule's end: the half sphere of radius r at c facing away from the other end `from` (unit
 * shape: the half sphere along +Z, placed by draw_along's frame with the axis scaled to r). */
static void draw_cap(const struct gl_ctx *g, const double c[3], const double from[3], double r)
{
    double d[3] = {c[0] - from[0], c[1] - from[1], c[2] - from[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (len < 1e-12) {
        draw_sphere(g, c, r);
        return;
    }
    double tip[3] = {c[0] + d[0] / len * r, c[1] + d[1] / len * r, c[2] + d[2] / len * r};
    draw_along(g, LIST_HEMISPHERE, c, tip, r);
}

static void draw_box(const double c[3], const double h[3])
{
    static const int FACE_AXIS[6] = {0, 0, 1, 1, 2, 2};
    glBegin(GL_QUADS);
    for (int f = 0; f < 6; f++) {
        int ax = FACE_AXIS[f], a1 = (ax + 1) % 3, a2 = (ax + 2) % 3;
        double s = (f % 2) ? -1.0 : 1.0;
        double nrm[3] = {0, 0, 0};
        nrm[ax] = s;
        glNormal3dv(nrm);
        /* corners counter-clockwise seen from outside: (a1, a2) = (-,-) (+,-) (+,+) (-,+), swapped for s < 0 */
        static const double C1[4] = {-1, 1, 1, -1}, C2[4] = {-1, -1, 1, 1};
        for (int k = 0; k < 4; k++) {
            int kk = s > 0 ? k : 3 - k;
            double p[3];
            p[ax] = c[ax] + s * h[ax];
            p[a1] = c[a1] + C1[kk] * h[a1];
            p[a2] = c[a2] + C2[kk] * h[a2];
            glVertex3dv(p);
        }
    }
    glEnd();
}

static void draw_plane(const struct dl_prim *p)
{
    const double *n = p->normal;
    double seed[3] = {0, 0, 0};
    seed[fabs(n[0]) < 0.6 ? 0 : (fabs(n[1]) < 0.6 ? 1 : 2)] = 1.0;
    double u[3] = {n[1] * seed[2] - n[2] * seed[1], n[2] * seed[0] - n[0] * seed[2], n[0] * seed[1] - n[1] * seed[0]};
    double ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; k++) u[k] *= p->half_size_m / ul;
    double v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
    static const double S[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    glBegin(GL_QUADS);
    glNormal3dv(n);
    for (int k = 0; k < 4; k++)
        glVertex3d(p->p0[0] + S[k][0] * u[0] + S[k][1] * v[0], p->p0[1] + S[k][0] * u[1] + S[k][1] * v[1],
                   p->p0[2] + S[k][0] * u[2] + S[k][1] * v[2]);
    glEnd();
}

static void draw_arrow(const struct gl_ctx *g, const struct dl_prim *p)
{
    double d[3] = {p->p1[0] - p->p0[0], p->p1[1] - p->p0[1], p->p1[2] - p->p0[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (len < 1e-12) return;
    double head = p->head_length_m < len ? p->head_length_m : len;
    double base[3];
    for (int k = 0; k < 3; k++) base[k] = p->p1[k] - d[k] / len * head;
    draw_along(g, LIST_CYLINDER, p->p0, base, p->radius_m);
    draw_along(g, LIST_CONE, base, p->p1, p->head_radius_m);
}

static void draw_prim(const struct gl_ctx *g, const struct dl_prim *p, int pick)
{
    if (pick) {
        uint8_t c[3];
        gl_pick_rgb(p->part, c);
        glColor3ub(c[0], c[1], c[2]);
    } else if (p->layer == DL_LAYER_GHOST) {
        glColor4f(p->rgb[0], p->rgb[1], p->rgb[2], GHOST_ALPHA);
    } else {
        glColor3fv(p->rgb);
    }
    switch (p->kind) {
    case DL_CAPSULE:
        if (fabs(p->radius1_m - p->radius_m) < 1e-9) draw_along(g, LIST_CYLINDER, p->p0, p->p1, p->radius_m);
        else draw_frustum(p->p0, p->p1, p->radius_m, p->radius1_m);
        draw_cap(g, p->p0, p->p1, p->radius_m);
        draw_cap(g, p->p1, p->p0, p->radius1_m);
        break;
    case DL_SPHERE: draw_sphere(g, p->p0, p->radius_m); break;
    case DL_BOX: draw_box(p->p0, p->half_extent_m); break;
    case DL_CYLINDER: draw_along(g, LIST_OBJECT_CYLINDER, p->p0, p->p1, p->radius_m); break;
    case DL_ARROW: draw_arrow(g, p); break;
    case DL_PLANE:
        /* every solid is closed with its faces counter-clockwise seen from outside: the back faces are
     * hidden behind the front ones, so the rasteriser may skip them */
        glCullFace(GL_BACK);
        glFrontFace(GL_CCW);
        glEnable(GL_CULL_FACE); /* a plane may be seen from either side */
        draw_plane(p);
        glEnable(GL_CULL_FACE);
        break;
    case DL_POLYLINE:
        glLineWidth((GLfloat)(p->width_px * SUPERSAMPLE));
        glBegin(GL_LINE_STRIP);
        for (int i = 0; i < p->npoints; i++) glVertex3dv(p->points[i]);
        glEnd();
        break;
    case DL_KIND_COUNT: break;
    }
}

static void setup(const struct dl_camera *cam, int w, int h, const uint8_t bg[3])
{
    static const GLfloat KEY_DIR[4] = {-0.3f, 0.8f, 1.0f, 0.0f}, KEY[4] = {0.72f, 0.72f, 0.72f, 1};
    static const GLfloat FILL_DIR[4] = {0.5f, -0.4f, 0.6f, 0.0f}, FILL[4] = {0.3f, 0.3f, 0.32f, 1};
    static const GLfloat AMBIENT[4] = {0.32f, 0.32f, 0.32f, 1}, SPEC[4] = {0.25f, 0.25f, 0.25f, 1};
    static const GLfloat NONE[4] = {0, 0, 0, 1};
    glViewport(0, 0, w, h);
    glClearColor(bg[0] / 255.0f, bg[1] / 255.0f, bg[2] / 255.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    gluPerspective(cam->fovy_deg, (double)w / (double)h, cam->near_m, cam->far_m);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glLightfv(GL_LIGHT0, GL_POSITION, KEY_DIR); /* eye space: the modelview is the identity here */
    glLightfv(GL_LIGHT0, GL_DIFFUSE, KEY);
    glLightfv(GL_LIGHT0, GL_SPECULAR, KEY);
    glLightfv(GL_LIGHT1, GL_POSITION, FILL_DIR);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, FILL);
    glLightfv(GL_LIGHT1, GL_SPECULAR, NONE);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, AMBIENT);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, SPEC);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 32.0f);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    glEnable(GL_LIGHT0);
    glEnable(GL_LIGHT1);
    glEnable(GL_NORMALIZE);
    glShadeModel(GL_SMOOTH);
    /* every solid is closed with its faces counter-clockwise seen from outside: the back faces are
     * hidden behind the front ones, so the rasteriser may skip them */
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glEnable(GL_CULL_FACE);
    glDepthFunc(GL_LESS);
    gluLookAt(cam->eye[0], cam->eye[1], cam->eye[2], cam->target[0], cam->target[1], cam->target[2], cam->up[0],
              cam->up[1], cam->up[2]);
}

static void draw_layer(const struct gl_ctx *g, const struct drawlist *dl, enum dl_layer layer, int pick)
{
    for (int i = 0; i < dl->nprims; i++)
        if (dl->prims[i].layer == layer) draw_prim(g, &dl->prims[i], pick);
}

void gl_pick_rgb(int part, uint8_t rgb[3])
{
    rgb[0] = (uint8_t)(20 + 40 * part);
    rgb[1] = 10;
    rgb[2] = 10;
}

int gl_pick_part(const uint8_t rgb[3])
{
    for (int part = 0; part < SNAP_PART_COUNT; part++) {
        uint8_t c[3];
        gl_pick_rgb(part, c);
        if (rgb[0] == c[0] && rgb[1] == c[1] && rgb[2] == c[2]) return part;
    }
    return -1;
}

/* Box filter 2x2 -> 1 with rounding, flipping OSMesa's bottom-up rows to top row first. */
static void downsample(const uint8_t *src, int w, int h, uint8_t *dst)
{
    size_t sw = (size_t)w * SUPERSAMPLE * 4;
    for (int y = 0; y < h; y++) {
        const uint8_t *r0 = src + (size_t)(SUPERSAMPLE * (h - 1 - y) + 1) * sw;
        const uint8_t *r1 = src + (size_t)(SUPERSAMPLE * (h - 1 - y)) * sw;
        uint8_t *out = dst + (size_t)y * (size_t)w * 4;
        for (int x = 0; x < w; x++) {
            for (int c = 0; c < 3; c++) {
                unsigned s = r0[8 * x + c] + r0[8 * x + 4 + c] + r1[8 * x + c] + r1[8 * x + 4 + c];
                out[4 * x + c] = (uint8_t)((s + 2) / 4);
            }
            out[4 * x + 3] = 255;
        }
    }
}

int gl_draw(struct gl_ctx *g, const struct drawlist *dl, int w, int h, const uint8_t bg[3], int pick, uint8_t *rgba_out,
            char *err, size_t errn)
{
    int bw = SUPERSAMPLE * w, bh = SUPERSAMPLE * h;
    if (!g || !dl || !rgba_out || w <= 0 || h <= 0) return fail(err, errn, "bad arguments");
    if (bw != g->buf_w || bh != g->buf_h) {
        uint8_t *nb = realloc(g->buf, (size_t)bw * (size_t)bh * 4);
        if (!nb) return fail(err, errn, "out of memory for the frame buffer");
        g->buf = nb;
        g->buf_w = bw;
        g->buf_h = bh;
    }
    if (!OSMesaMakeCurrent(g->ctx, g->buf, GL_UNSIGNED_BYTE, bw, bh))
        return fail(err, errn, "OSMesaMakeCurrent failed (image too large?)");
    if (g->lists == 0 && build_lists(g)) return fail(err, errn, "cannot build display lists");
    setup(&dl->camera, bw, bh, bg);
    glEnable(GL_DEPTH_TEST);
    if (pick) {
        glDisable(GL_LIGHTING);
        draw_layer(g, dl, DL_LAYER_SOLID, 1);
    } else {
        glEnable(GL_LIGHTING);
        draw_layer(g, dl, DL_LAYER_SOLID, 0);
        /* ghosts: their depth first (no colour), then their colour blended where they are the
         * nearest surface, so overlapping shapes of one ghost are tinted once, not twice */
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        draw_layer(g, dl, DL_LAYER_GHOST, 0);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthFunc(GL_LEQUAL);
        glDepthMask(GL_FALSE);
        draw_layer(g, dl, DL_LAYER_GHOST, 0);
        glDepthMask(GL_TRUE);
        glDepthFunc(GL_LESS);
        glDisable(GL_BLEND);
        glClear(GL_DEPTH_BUFFER_BIT); /* overlays: see drawlist.h */
        glDisable(GL_CULL_FACE);      /* an arrow's shaft is an open tube: its tail end shows inside */
        draw_layer(g, dl, DL_LAYER_ARROW, 0);
        glDisable(GL_LIGHTING);
        glDisable(GL_DEPTH_TEST);
        draw_layer(g, dl, DL_LAYER_LINE, 0);
    }
    glFinish();
    GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        if (err && errn) snprintf(err, errn, "render (gl): GL error 0x%x", (unsigned)e);
        return 1;
    }
    downsample(g->buf, w, h, rgba_out);
    return 0;
}
