/* out_cleanup.c: what a signal handler removes of the runs under way (output.h, out_signal_cleanup):
 * the registry of active runs and of the paths each created in its staging folder (publish.c says
 * why every path is registered before it is created), and the blocking of the handled signals while
 * that registry changes. */
#include "output.h"
#include "output_internal.h"

#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <threads.h>
#include <unistd.h>

/* ---- cleanup registry (the only global state: what a signal handler needs) ---------------------
 *
 * STYLE allows globals only for signal handling. A handler receives nothing but the signal
 * number, so the paths it removes must be reachable from a static object: the list of active runs,
 * each holding its own paths (struct out's clean_*). A run's list is only changed by the thread that
 * runs it, with the stopping signals blocked in that thread (signals_block), so a handler on that
 * thread never sees a half-grown array or a count ahead of its entries; the list of runs is changed
 * under g_active_lock as well, so that runs in several threads (the library's) may begin and end at
 * once. A process whose handler calls out_signal_cleanup (the command line) runs one at a time on
 * one thread; a library host runs several at once and installs no handler that calls it. */
#define NSIG_HANDLED 4
static const int handled_sig[NSIG_HANDLED] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

static struct out *g_active; /* the active runs (o->next_active); NULL: none */
static mtx_t g_active_lock;
static once_flag g_active_once = ONCE_FLAG_INIT;
static void active_lock_init(void) { mtx_init(&g_active_lock, mtx_plain); }

/* Async-signal-safe only: for every active run, unlink its registered paths, rmdir them deepest
 * first (creation order reversed: children were registered after their parents), then its staging
 * folder. */
void out_signal_cleanup(void)
{
    /* what is kept, said truthfully (a plan's too: its folder is one publication): write(2) is
     * async-signal-safe */
    static const char said[] = "\nhandsim: interrupted: nothing is kept of this run (a folder is published "
                               "only when its run is complete; an earlier one stays as it was)\n";
    (void)!write(2, said, sizeof said - 1);
    for (const struct out *o = g_active; o; o = o->next_active) {
        for (size_t i = 0; i < o->nclean; i++) unlink(o->clean[i]);
        for (size_t i = o->nclean; i-- > 0;) rmdir(o->clean[i]);
        if (o->staging) rmdir(o->staging);
    }
}

void out_signals_block(sigset_t *old)
{
    sigset_t s;
    sigemptyset(&s);
    for (int i = 0; i < NSIG_HANDLED; i++) sigaddset(&s, handled_sig[i]);
    pthread_sigmask(SIG_BLOCK, &s, old); /* this thread only: a library must not change another's */
}

void out_signals_restore(const sigset_t *old) { pthread_sigmask(SIG_SETMASK, old, NULL); }

/* Call with signals blocked: o's staging folder exists; o joins the active runs. */
void out_cleanup_start(struct out *o)
{
    call_once(&g_active_once, active_lock_init);
    o->nclean = 0;
    mtx_lock(&g_active_lock);
    o->next_active = g_active;
    g_active = o;
    mtx_unlock(&g_active_lock);
}

/* Call with signals blocked: o's run is over (published or removed); nothing is left to remove. */
void out_cleanup_stop(struct out *o)
{
    call_once(&g_active_once, active_lock_init);
    mtx_lock(&g_active_lock);
    for (struct out **p = &g_active; *p; p = &(*p)->next_active)
        if (*p == o) {
            *p = o->next_active;
            break;
        }
    mtx_unlock(&g_active_lock);
    o->next_active = NULL;
    for (size_t i = 0; i < o->nclean; i++) free(o->clean[i]);
    free(o->clean);
    o->clean = NULL;
    o->nclean = o->cap_clean = 0;
}

/* Register path (inside o's staging folder) for removal by the handler; 0 on success, -1 when out
 * of memory. */
int out_cleanup_add(struct out *o, const char *path)
{
    sigset_t old;
    int rc = 0;
    char *copy = strdup(path);
    if (!copy) return -1;
    out_signals_block(&old);
    if (o->nclean == o->cap_clean) {
        size_t cap = o->cap_clean ? 2 * o->cap_clean : 32;
        char **p = realloc(o->clean, cap * sizeof *p);
        if (!p) rc = -1;
        else {
            o->clean = p;
            o->cap_clean = cap;
        }
    }
    if (rc == 0) o->clean[o->nclean++] = copy;
    else free(copy);
    out_signals_restore(&old);
    return rc;
}
