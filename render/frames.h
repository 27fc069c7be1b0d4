/* frames.h: the --frames hook (render/frames.c). main() composes it into the run options, so the
 * core's runners call it without including the renderer. */
#ifndef HANDSIM_FRAMES_H
#define HANDSIM_FRAMES_H

#include "experiment.h"

/* A renderer of w x h pixels writing PNG frames into o's staging folder at fps frames per
 * simulated second, seen from view (NULL: the scene's outputs.view, else the view the experiment
 * hands over through the hook's picture callback: picture.h, present.h). Returns 0, or -1 with a message in err (FRAMES_NO_RENDERER: this
 * binary has no renderer, src/app/norender.c: an input error, not a failure). */
#define FRAMES_NO_RENDERER (-2)
int frames_hook_create(struct frame_hook *h, struct out *o, int w, int hgt, const char *view, double fps,
                       const struct scene *sc, char *err, size_t n);
void frames_hook_destroy(struct frame_hook *h); /* accepts a hook never created */

#endif
