/* present.c: a frame's view, caption and target ghost from the picture its experiment handed over
 * (present.h, picture.h). Each quantity of a caption is computed here from the simulation state at the
 * frame; which ones, their labels and the view are the descriptor's, so a new experiment's pictures
 * need no edit in render/. A quantity the descriptor does not list is not printed. */
#include "present.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define DEG "\xC2\xB0" /* UTF-8 degree sign */

const char *present_view(const struct scene *sc, const struct picture_desc *d)
{
    const void *out = scene_group(sc, NULL, "outputs");
    if (out && scene_group(sc, out, "view")) return sc->view; /* the scene's, read and checked by scene_load */
    return d && d->view ? d->view : "side";
}

static const struct picture_target *target_of(const struct picture *pic, const char *case_name)
{
    for (int c = 0; pic && case_name && c < pic->ntargets; c++)
        if (strcmp(pic->target[c].case_name, case_name) == 0) return &pic->target[c];
    return NULL;
}

int present_target(const struct picture *pic, const char *case_name, const double q_rad[DOF_COUNT],
                   double q_target_rad[DOF_COUNT])
{
    const struct picture_target *t = target_of(pic, case_name);
    if (!t) return 0;
    memcpy(q_target_rad, q_rad, DOF_COUNT * sizeof q_rad[0]);
    int any = 0;
    for (int d = 0; d < DOF_COUNT; d++)
        if (t->set[d]) q_target_rad[d] = t->q_rad[d], any = 1;
    return any;
}

/* " MCP 40.1°  PIP 45.0°  DIP 15.0°" at q, appended to out */
static size_t angles(char *out, size_t n, size_t k, const double q[DOF_COUNT])
{
    static const int d[3] = {DOF_MCP_FLEX, DOF_PIP_FLEX, DOF_DIP_FLEX};
    static const char *const nm[3] = {"MCP", "PIP", "DIP"};
    for (int i = 0; i < 3 && k < n; i++)
        k += (size_t)snprintf(out + k, n - k, "  %s %.1f" DEG, nm[i], q[d[i]] / HS_DEG);
    return k;
}

/* One figure of the caption, appended at k (< n): the new length (>= n when cut). */
static size_t figure(char *out, size_t n, size_t k, const struct picture_figure *f, const struct picture *pic,
                     const char *case_name, const struct sim *sim)
{
    const struct hand_state *s = &sim->s;
    const char *label = f->label ? f->label : "";
    const int w = f->which;
    switch (f->what) {
    case PIC_PAD_NORMAL_N:
        if (w < 0 || w >= PAD_COUNT) return k;
        return k + (size_t)snprintf(out + k, n - k, "  %s %.2f N", label, s->pad_normal_N[w]);
    case PIC_INDEX_GRIP_N: return k + (size_t)snprintf(out + k, n - k, "  %s %.2f N", label, sim_index_grip_N(s));
    case PIC_OBJECT_MOVED_MM: {
        double dx = s->obj.centre_m[0] - sim->env.centre_m[0], dy = s->obj.centre_m[1] - sim->env.centre_m[1],
               dz = s->obj.centre_m[2] - sim->env.centre_m[2];
        return k + (size_t)snprintf(out + k, n - k, "  %s %.1f mm", label, 1000 * sqrt(dx * dx + dy * dy + dz * dz));
    }
    case PIC_ACTIVATION_PCT:
        if (w < 0 || w >= MUS_COUNT) return k;
        return k + (size_t)snprintf(out + k, n - k, "  %s %.0f %%", label, 100 * s->act[w]);
    case PIC_INDEX_ANGLES: return angles(out, n, k, s->q_rad);
    case PIC_TARGET_ANGLES: {
        double qt[DOF_COUNT];
        if (!present_target(pic, case_name, s->q_rad, qt)) return k;
        return k + (size_t)snprintf(out + k, n - k, "  (%s %.0f" DEG "/%.0f" DEG "/%.0f" DEG ")", label,
                                    qt[DOF_MCP_FLEX] / HS_DEG, qt[DOF_PIP_FLEX] / HS_DEG, qt[DOF_DIP_FLEX] / HS_DEG);
    }
    }
    return k;
}

void present_caption(const struct scene *sc, const struct picture *pic, const char *case_name, const struct sim *sim,
                     int index, char *out, size_t n)
{
    const char *cn = case_name && case_name[0] ? case_name : NULL;
    size_t k = (size_t)snprintf(out, n, "%s%s%s", sc->name, cn ? "  case " : "", cn ? cn : "");
    if (k < n) {
        if (index == 0) k += (size_t)snprintf(out + k, n - k, "  final posture");
        else k += (size_t)snprintf(out + k, n - k, "  t = %.3f s", sim->s.t_s);
    }
    const struct picture_desc *d = pic ? &pic->desc : &picture_default;
    for (int i = 0; i < d->nfigures && i < PICTURE_MAX_FIGURES && k < n; i++)
        k = figure(out, n, k, &d->figure[i], pic, case_name, sim);
}
