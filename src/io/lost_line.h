/* lost_line.h: the line that says a case was lost (study/lost.c writes it, the sweep reads it).
 *
 * A case the model cannot compute (a numerical failure inside that one case: a static solve that does not
 * converge, a pad pushed beyond the depth its law was fitted to, a state that runs away, no feasible
 * activation pattern) is an outcome of that case, not of the run: the case reports no figures, the run
 * goes on with its other cases and says why on stderr, in one line:
 *
 *     handsim: case NAME lost: MESSAGE
 *
 * A sweep keeps a variant's stderr (runs/NNNN/log.txt) and gives each figure a draw did not report the
 * reason its case was lost (bands.tsv's failed_why). */
#ifndef HANDSIM_LOST_LINE_H
#define HANDSIM_LOST_LINE_H

#define LOST_HEAD "handsim: case "
#define LOST_MID " lost: "

#endif
