/* progress.c: the progress bar on stderr (output.h, progress_*).
 *
 *   "\r<label> [#####...............] 25% t=0.25/1.00 s ETA 3 s"
 *
 * Drawn only when stderr is a terminal and quiet is 0; otherwise every call is a no-op, so logs
 * and pipes never receive carriage returns. Redrawn at most every 0.1 s of wall-clock time
 * (CLOCK_MONOTONIC, immune to clock changes), plus once on reaching the total. The ETA assumes the
 * remaining simulated time costs what the elapsed part cost on average. */
#include "output.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define BAR_WIDTH 20
#define REDRAW_PERIOD_S 0.1

struct progress {
    int on; /* 1: stderr is a terminal and not quiet */
    char label[64];
    double total;       /* simulated time to reach, s */
    double start_s;     /* monotonic clock at progress_begin, s */
    double last_draw_s; /* monotonic clock at the last redraw, s; < 0 before the first */
    int last_len;       /* characters of the last line drawn (to blank it out) */
    int finished;       /* the 100% line has been drawn */
    char unit[24];      /* what total counts: "" = simulated seconds (shown as t=..s) */
    char note[64];      /* appended to the line, e.g. the best objective so far */
};

void progress_unit(struct progress *p, const char *unit)
{
    if (p) snprintf(p->unit, sizeof p->unit, "%s", unit ? unit : "");
}

void progress_note(struct progress *p, const char *note)
{
    if (p) snprintf(p->note, sizeof p->note, "%s", note ? note : "");
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

struct progress *progress_begin(const char *label, double total, int quiet)
{
    struct progress *p = calloc(1, sizeof *p);
    if (!p) return NULL; /* no bar: every call accepts NULL */
    p->on = !quiet && isatty(STDERR_FILENO) && isfinite(total) && total > 0.0;
    snprintf(p->label, sizeof p->label, "%s", label ? label : "");
    p->total = total;
    p->start_s = now_s();
    p->last_draw_s = -1.0;
    return p;
}

void progress_update(struct progress *p, double done)
{
    if (!p || !p->on || !isfinite(done)) return;
    double now = now_s();
    if (done > p->total) done = p->total;
    if (done < 0.0) done = 0.0;
    int final = done >= p->total;
    if (final ? p->finished : (p->last_draw_s >= 0.0 && now - p->last_draw_s < REDRAW_PERIOD_S)) return;
    double frac = done / p->total;
    int filled = (int)(frac * BAR_WIDTH);
    char bar[BAR_WIDTH + 1];
    for (int i = 0; i < BAR_WIDTH; i++) bar[i] = i < filled ? '#' : '.';
    bar[BAR_WIDTH] = '\0';
    char eta[32];
    double elapsed = now - p->start_s;
    if (done > 0.0) snprintf(eta, sizeof eta, "%.0f s", elapsed * (p->total - done) / done);
    else snprintf(eta, sizeof eta, "?");
    char line[200];
    int len = p->unit[0]
                  /* a count with no known end (an optimizer's evaluations): no bar, no ETA */
                  ? snprintf(line, sizeof line, "%s: %.0f %s%s%s", p->label, done, p->unit, p->note[0] ? "  " : "",
                             p->note)
                  : snprintf(line, sizeof line, "%s [%s] %d%% t=%.2f/%.2f s ETA %s%s%s", p->label, bar,
                             (int)(100.0 * frac), done, p->total, eta, p->note[0] ? "  " : "", p->note);
    if (len < 0) return;
    if (len >= (int)sizeof line) len = (int)sizeof line - 1;
    /* Pad with blanks over what a longer previous line left. */
    fprintf(stderr, "\r%s%*s", line, p->last_len > len ? p->last_len - len : 0, "");
    fflush(stderr);
    p->last_len = len;
    p->last_draw_s = now;
    p->finished = final;
}

void progress_end(struct progress *p)
{
    if (!p) return;
    if (p->on && p->last_len > 0) {
        fprintf(stderr, "\r%*s\r", p->last_len, "");
        fflush(stderr);
    }
    free(p);
}
