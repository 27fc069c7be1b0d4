/* picture.h: what an experiment's pictures show, as plain data the study layer fills and the renderer
 * draws (render/present.c, render/frames.c): the view that shows the experiment's contact, the headline
 * figures its captions carry, and each case's target posture. The renderer knows no experiment by name:
 * an experiment's pictures change here (picture.c, one row per experiment), never in render/. An
 * experiment without a row gets picture_default: the side view and a caption of the scene's name, the
 * case and the time, with no figure. */
#ifndef HANDSIM_PICTURE_H
#define HANDSIM_PICTURE_H

#include "hand.h"
#include "scene.h"

/* A quantity a caption can show, each computed by the renderer from the simulation state at the
 * frame and printed after its label with its unit, "  <label> <value> <unit>":
 *   PIC_PAD_NORMAL_N     the normal force on pad `which` (enum hs_pad), "%.2f N"
 *   PIC_INDEX_GRIP_N     the index pads' normal forces summed (sim_index_grip_N), "%.2f N"
 *   PIC_OBJECT_MOVED_MM  how far the object's centre is from where it started, "%.1f mm"
 *   PIC_ACTIVATION_PCT   muscle `which`'s activation (enum hs_muscle), "%.0f %"
 *   PIC_INDEX_ANGLES     the index's MCP, PIP and DIP flexion, "  MCP 40.1°  PIP 45.0°  DIP 15.0°"
 *                        (no label: the joints name themselves)
 *   PIC_TARGET_ANGLES    the case's target MCP, PIP and DIP, "  (<label> 90°/0°/0°)", a joint the
 *                        target leaves free at its current angle; nothing when the case has no target */
enum picture_quantity {
    PIC_PAD_NORMAL_N,
    PIC_INDEX_GRIP_N,
    PIC_OBJECT_MOVED_MM,
    PIC_ACTIVATION_PCT,
    PIC_INDEX_ANGLES,
    PIC_TARGET_ANGLES,
};

struct picture_figure {
    enum picture_quantity what;
    int which;         /* the pad or the muscle, where the quantity has one */
    const char *label; /* the words before the value, e.g. "pinch force" */
};

#define PICTURE_MAX_FIGURES 4

/* An experiment's pictures. The view: "side", "palmar" or "front" (render.h), used unless the scene's
 * outputs.view or --view says otherwise. The figures: in caption order, after the scene's name, the
 * case and the time. */
struct picture_desc {
    const char *view;
    int nfigures;
    struct picture_figure figure[PICTURE_MAX_FIGURES];
};

/* A case's target posture, handed over from the experiment's spec (its reader parsed it): the joints
 * set[d] = 1 at q_rad[d], the others free. */
struct picture_target {
    char case_name[64];
    int set[DOF_COUNT];
    double q_rad[DOF_COUNT];
};

/* What a run's pictures show: its experiment's descriptor and the targets of its cases (ntargets of
 * them; none for an experiment without targets). */
struct picture {
    struct picture_desc desc;
    int ntargets;
    struct picture_target target[SCENE_MAX_CASES];
};

/* The side view and no figure: the descriptor of an experiment that has none of its own. */
extern const struct picture_desc picture_default;

/* The descriptor of the experiment of this name: its row in picture.c, else &picture_default. */
const struct picture_desc *picture_desc_of(const char *experiment);

/* The experiment's picture from its spec as its reader filled it (experiment.c's registry): the
 * descriptor, and the targets where the experiment has them. */
void picture_fill(const char *experiment, const void *spec, struct picture *out);

/* The experiment of picture.c's row i, NULL past the last row: the tests check that each names an
 * experiment of the registry (a misspelt row would leave its experiment on the default). */
const char *picture_row(int i);

#endif
