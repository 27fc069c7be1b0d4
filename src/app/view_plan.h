/* view_plan.h: handsim plan --viewer (src/app/view_plan.c; docs/viewer.md, "Plans"): DIR/view.html, a
 * variant selector over the plan's runs, one per intervention x task (a grasp: x object), each the unit's
 * median draw (the draw PLAN.md's pictures use) run again by `handsim run --viewer` into
 * DIR/views/TASK/INTERVENTION/ (a grasp: .../objectK/), its own 3D player shown in a frame below the list.
 * PLAN.md (and so PLAN.html) gets a section that links the page and says which runs it holds. */
#ifndef HANDSIM_VIEW_PLAN_H
#define HANDSIM_VIEW_PLAN_H

#include "plan_internal.h"

/* Before anything runs: the viewer's template is built and a binary that draws is at hand (this one, or
 * handsim beside handsim-core), its path into exe[n]. HS_OK, or HS_EINPUT saying what is missing. */
int plan_view_check(char *exe, size_t n, struct hs_error *err);

/* Every unit's median draw run with --viewer into o's views/, DIR/view.html listing those that wrote a
 * view, and PLAN.md's section on them appended to md. A run that fails is listed in that section with its
 * message and leaves the plan as it is (its figures come from the units). HS_OK or the error of a file
 * that cannot be written. */
int plan_view_write(struct out *o, const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                    const struct plan_summary *s, const char *uroot, struct sbuf *md, struct hs_error *err);

#endif
