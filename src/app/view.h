/* view.h: handsim run --view (src/app/view.c, view_page.c): the run as a self-contained 3D page,
 * OUT/view.html. A frame hook records, at the frame rate of the PNG frames, the draw list those frames
 * are drawn from (render/drawlist.h: capsules, pads' force arrows, muscle lines coloured by activation,
 * the object) and the figures of the frame caption; at the end the page is written from the viewer's
 * built template (viewer/dist/view-template.html in the data folder, `make viewer`) with the run
 * embedded as JSON. The renderer's drawing code is not linked into handsim-core, so there view_create
 * says so (src/app/norender.c), as --frames does. */
#ifndef HANDSIM_VIEW_H
#define HANDSIM_VIEW_H

#include "experiment.h"

#define VIEW_TEMPLATE "viewer/dist/view-template.html" /* in the data folder (paths.h) */
#define VIEW_NO_RENDERER (-2)

struct view;

/* A recorder whose hook replaces *h: it records the run at fps frames per simulated second (each
 * track's camera framed as frames of w x hgt px from `view`, NULL: the experiment's) and passes every
 * call on to the hook *h held before (the PNG frames; none when h->frame is NULL) on that hook's own
 * schedule, so the frames are the same with or without --view. Checks first that the template is
 * there (HS_EINPUT naming it and `make viewer`). NULL with err filled (VIEW_NO_RENDERER in
 * err->status's place as the return of view_available in handsim-core). */
struct view *view_create(struct frame_hook *h, struct out *o, const struct scene *sc, const char *view, double fps,
                         int w, int hgt, struct hs_error *err);

/* Write OUT/view.html into o's staging folder (published with the run). HS_OK or a status. */
int view_finish(struct view *v, const char *version, struct hs_error *err);

void view_destroy(struct view *v); /* accepts NULL; restores nothing (the hook is the caller's) */

/* The template's path in the data folder into out[n]: HS_OK, or HS_EINPUT naming it and make viewer.
 * (view_plan.c, which the core links: handsim plan --viewer checks it before it runs anything.) */
int view_template_path(char *out, size_t n, struct hs_error *err);

/* The page: the template at tpl_path with its data marker replaced by json (escaped for a <script>
 * element), written to path (through path.tmp). HS_OK or a status. */
int view_page_write(const char *tpl_path, const char *json, size_t json_len, const char *path, struct hs_error *err);

#endif
