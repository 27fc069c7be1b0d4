/* picture.c: each experiment's pictures (picture.h), one row per experiment; an experiment without a
 * row gets picture_default. The views show each experiment's contact:
 *   lateral_pinch   palmar: looking at the palm, the thumb's distal pad presses on the index's radial
 *                   (upper) side, the index drawn under it (render/snapfill.c, for a plane that stands
 *                   for the index's side); the contact and its force (along Z) are in the image plane,
 *                   not hidden behind the thumb.
 *   palmar_*        side: down the cylinder's axis, the thumb and index wrapping its section and the web
 *                   space between them (from distal, "front", the cylinder hides the fingers).
 *   finger, simulate, darling_cole   side: the index's flexion plane.
 *   key_pinch       palmar, as lateral_pinch: the meter between the thumb's pad and the index's radial side;
 *   tip_pinch       side: the two distal pads in the index's flexion plane.
 * Headline figures: the lateral pinch's force (the thumb distal pad's normal force on the index), the
 * palmar grasps' grip (the index's normal force on the cylinder) with the muscles that hold it
 * (palmar_fixed) or how far the free cylinder has moved (palmar_dynamic), the finger's joint angles
 * against its case's target (handed over from its spec: exp_finger_targets), the others' joint
 * angles. */
#include "picture.h"
#include "exp_optim.h"
#include <string.h>

const struct picture_desc picture_default = {"side", 0, {{0}}};

static void finger_targets(const void *spec, struct picture *out) { exp_finger_targets(spec, out); }

static const struct {
    const char *experiment;
    struct picture_desc desc;
    void (*targets)(const void *spec, struct picture *out); /* NULL: its cases have no target */
} ROWS[] = {
    {"lateral_pinch", {"palmar", 1, {{PIC_PAD_NORMAL_N, PAD_TDP, "pinch force"}}}, NULL},
    {"palmar_fixed",
     {"side",
      3,
      {{PIC_INDEX_GRIP_N, 0, "grip"}, {PIC_ACTIVATION_PCT, MUS_FDS, "FDS"}, {PIC_ACTIVATION_PCT, MUS_FDP, "FDP"}}},
     NULL},
    {"palmar_dynamic", {"side", 2, {{PIC_INDEX_GRIP_N, 0, "grip"}, {PIC_OBJECT_MOVED_MM, 0, "cylinder moved"}}}, NULL},
    {"finger", {"side", 2, {{PIC_INDEX_ANGLES, 0, NULL}, {PIC_TARGET_ANGLES, 0, "target"}}}, finger_targets},
    {"simulate", {"side", 1, {{PIC_INDEX_ANGLES, 0, NULL}}}, NULL},
    {"darling_cole", {"side", 1, {{PIC_INDEX_ANGLES, 0, NULL}}}, NULL},
    /* the pinch meter between the digits: the thumb's distal pad's normal force (on the meter's thumb face, with
     * any push of the index itself) and the index pads' (on its other face) */
    {"key_pinch", {"palmar", 2, {{PIC_PAD_NORMAL_N, PAD_TDP, "thumb pad"}, {PIC_INDEX_GRIP_N, 0, "index pads"}}}, NULL},
    {"tip_pinch", {"side", 2, {{PIC_PAD_NORMAL_N, PAD_TDP, "thumb pad"}, {PIC_INDEX_GRIP_N, 0, "index pads"}}}, NULL},
};
#define NROWS (sizeof ROWS / sizeof ROWS[0])

static int row_of(const char *experiment)
{
    for (size_t i = 0; experiment && i < NROWS; i++)
        if (strcmp(ROWS[i].experiment, experiment) == 0) return (int)i;
    return -1;
}

const struct picture_desc *picture_desc_of(const char *experiment)
{
    int i = row_of(experiment);
    return i < 0 ? &picture_default : &ROWS[i].desc;
}

void picture_fill(const char *experiment, const void *spec, struct picture *out)
{
    memset(out, 0, sizeof *out);
    out->desc = *picture_desc_of(experiment);
    int i = row_of(experiment);
    if (i >= 0 && ROWS[i].targets && spec) ROWS[i].targets(spec, out);
}

const char *picture_row(int i) { return i >= 0 && (size_t)i < NROWS ? ROWS[i].experiment : NULL; }
