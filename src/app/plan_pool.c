/* plan_pool.c: the units' sweeps of a local plan, several at a time (plan_internal.h, plan_pool_run).
 *
 * Why: a unit's sweep has a serial part in this process (writing its variants' folders before its runs, reading
 * their results and writing its tables after) and a tail where its last runs leave a core idle. Run one unit after
 * the other, these leave a core idle for about a fifth of an example plan's time; with procs sweeps side by side
 * (each a child process of this one, each on procs processes of its own), one sweep's serial part overlaps
 * another's runs. The units are independent (each writes only its own folder), so the order they finish in changes
 * nothing: the plan reads their tables afterwards, in the plan's order.
 *
 * Stopping: the plan's stop signals are blocked here and waited for (sigtimedwait) between the children's ends; one
 * that arrives is passed on to every running sweep, which stops its runs and cleans its folder as a sweep does
 * (sweep_signal), and the pool returns 128 + signal once they have all ended. A child dies with this process
 * (PR_SET_PDEATHSIG) if it is killed outright. */
#define _GNU_SOURCE /* sigtimedwait, prctl */
#include "plan_internal.h"
#include "sweep.h"
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define POOL_POLL_NS 20000000L /* how often the children's ends are looked for while waiting for a signal: 20 ms */

static const int pool_stop_signal[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT}; /* main.c's stopping signals */
#define POOL_NSTOP ((int)(sizeof pool_stop_signal / sizeof pool_stop_signal[0]))

/* The child: job's sweep on procs processes, as `handsim sweep SWEEP -o DIR --quiet --jobs N` would; its status. */
static void run_child(const struct plan_job *job, const char *procs, const sigset_t *old, pid_t parent)
{
    sigprocmask(SIG_SETMASK, old, NULL);
    if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent) _exit(128 + SIGTERM);
    const char *cargs[8] = {job->sweep_cfg, "-o", job->sweep_dir, "--quiet", "--jobs", procs, NULL};
    char *args[8]; /* sweep_main's type; it does not write the strings (memcpy: no const cast) */
    memcpy(args, cargs, sizeof args);
    int s = sweep_run_command(6, args,
                              "plan interrupted: nothing is kept (the plan's folder is published only when every "
                              "unit is done, and its staging folder has been removed); run the same command again "
                              "to start over");
    fflush(NULL);
    _exit(s & 0xff);
}

/* Stop every running child with sig and wait for them all. */
static void stop_all(pid_t *pid, int procs, int sig)
{
    for (int s = 0; s < procs; s++)
        if (pid[s] > 0) kill(pid[s], sig);
    for (int s = 0; s < procs; s++)
        while (pid[s] > 0 && waitpid(pid[s], NULL, 0) < 0 && errno == EINTR) {}
}

int plan_pool_run(const struct plan_job *job, int njob, int procs, int quiet, int *stopped)
{
    char nproc[16];
    snprintf(nproc, sizeof nproc, "%d", procs);
    pid_t *pid = calloc((size_t)procs, sizeof *pid);
    if (!pid) return HS_EINTERNAL;
    sigset_t stop, old;
    sigemptyset(&stop);
    for (int i = 0; i < POOL_NSTOP; i++) sigaddset(&stop, pool_stop_signal[i]);
    sigprocmask(SIG_BLOCK, &stop, &old);
    int next = 0, running = 0, rc = HS_OK;
    const pid_t parent = getpid();
    while (!rc && (next < njob || running > 0)) {
        while (next < njob && running < procs) {
            int slot = 0;
            while (pid[slot]) slot++;
            if (!quiet) fprintf(stderr, "handsim plan: %s: %d draws\n", job[next].rel, job[next].draws);
            fflush(NULL);
            pid_t p = fork();
            if (p == 0) run_child(&job[next], nproc, &old, parent);
            if (p < 0) {
                fprintf(stderr, "handsim: cannot start a process: %s\n", strerror(errno));
                stop_all(pid, procs, SIGTERM);
                rc = HS_EINTERNAL;
                break;
            }
            pid[slot] = p, running++, next++;
        }
        if (rc) break;
        siginfo_t si;
        const struct timespec poll = {0, POOL_POLL_NS};
        int sig = sigtimedwait(&stop, &si, &poll);
        if (sig > 0) { /* the sweeps stop their runs and clean up; the plan then keeps nothing */
            stop_all(pid, procs, sig);
            *stopped = rc = 128 + sig;
            break;
        }
        int st;
        pid_t done;
        while ((done = waitpid(-1, &st, WNOHANG)) > 0)
            for (int s = 0; s < procs; s++) {
                if (pid[s] != done) continue;
                pid[s] = 0, running--;
                const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
                /* 1: some run failed (plan_read_unit tells an outcome from a failure); anything else stops all */
                if (code != 0 && code != 1 && !rc) {
                    stop_all(pid, procs, SIGTERM);
                    *stopped = rc = code;
                }
            }
    }
    sigprocmask(SIG_SETMASK, &old, NULL);
    free(pid);
    return rc;
}
