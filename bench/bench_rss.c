/* bench_rss.c: run a command, and print its wall time and the peak resident memory of the largest
 * process it started (getrusage(RUSAGE_CHILDREN).ru_maxrss: the maximum over every waited-for
 * descendant, so a script that runs handsim reports handsim's peak). Used by scripts/bench for the
 * wall time of `make reproduce` and the peak memory of the largest run; no /usr/bin/time needed.
 * cpu_s: the user and system CPU time of the same descendants.
 * Usage: bench_rss COMMAND [ARGS...]: prints "wall_s S", "cpu_s S", "max_rss_kb KB" and "status N" lines on fd 3
 * when it is open (so they never mix with the command's output), else on stdout. */
#include <fcntl.h>
#include <stdio.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_rss COMMAND [ARGS...]\n");
        return 2;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    pid_t pid = fork();
    if (pid < 0) {
        perror("bench_rss: fork");
        return 1;
    }
    if (pid == 0) {
        execvp(argv[1], argv + 1);
        perror("bench_rss: exec");
        _exit(127);
    }
    int st = 0;
    if (waitpid(pid, &st, 0) < 0) {
        perror("bench_rss: waitpid");
        return 1;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    FILE *out = fcntl(3, F_GETFD) != -1 ? fdopen(3, "w") : stdout;
    if (!out) out = stdout;
    fprintf(out, "wall_s %.4f\ncpu_s %.4f\nmax_rss_kb %ld\nstatus %d\n",
            (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec),
            (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec),
            ru.ru_maxrss, WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st));
    fclose(out);
    return 0;
}
