/* optimize.h: the optimizer's public interface in one include (docs/model.md, "Finding activations: the
 * optimizer"), one header per concept:
 *   opt_task.h         the hand as a problem: a posture (Eq. 3) or a grip force (Eq. 4) under the
 *                      bounds of Eq. 5 and the joints' constraints; opt_solve, opt_objective_at;
 *   opt_global.h       the global search on any smooth bounded problem: multistart, certificate,
 *                      distinct optima, minimum effort, alternatives; opt_global;
 *   opt_sensitivity.h  the one-muscle sensitivity sweep; opt_sensitivity;
 *   opt_lsq.h          bounded least squares for fitting a law to data; opt_least_squares.
 * The local method (NLopt's SLSQP) is opt_local.c's, the one file that includes <nlopt.h>. Every entry
 * point is reentrant: a search keeps its state in the call, so two may run at once in two threads. */
#ifndef HANDSIM_OPTIMIZE_H
#define HANDSIM_OPTIMIZE_H

#include "opt_global.h"
#include "opt_lsq.h"
#include "opt_sensitivity.h"
#include "opt_task.h"

#endif
