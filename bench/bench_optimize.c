/* bench_optimize.c: wall time of the optimizer on two tasks, each the median of 5 runs after one
 * warm-up run.
 *  - position: finger case 1 of the finger cases: FDS, EI, EDC, PI1 (act_max 1) toward MCP 40,
 *    PIP 45, DIP 15 deg at the normal passive level, the thumb abducted out of the way by APL held
 *    at a base activation of 0.3 (the case table says only "abducted by APL"; 0.3 is our choice),
 *    8 starts. Prints "position_opt_4muscle_s <value>". Aim: < 0.2 s.
 *  - force: the optimized case of scenes/lateral_pinch.cfg: FPL, FPB, APB, AdPo, AdPt, EPL toward
 *    an unreachable 200 N on the thumb's distal pad against the plane z = 3.03 cm, IP within its
 *    range, 6 starts plus the three named patterns. Prints "lateral_opt_s <value>" and
 *    "lateral_opt_evaluations <count>" (static solves, the optimizer's unit of work).
 * Built by `make bench` (the Makefile's bench rule gives the include paths); by hand, from the repository root:
 *   cc -std=c11 -D_POSIX_C_SOURCE=200809L -O2 -ffp-contract=off -Isrc -Isrc/laws -Isrc/model -Isrc/step -Isrc/solve -Isrc/io -Isrc/study bench/bench_optimize.c \
 *      build/libhandsim.a $(pkg-config --libs ode ccd nlopt gsl libconfig libpng osmesa glu) -lm \
 *      -o build/bench_optimize
 * Run: ./build/bench_optimize [data_dir]   (default: the current folder, the repository root) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "experiment.h"
#include "model.h"
#include "optimize.h"

#define RUNS 5

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median wall time of RUNS optimizations after a warm-up; r: the last answer; -1 on failure. */
static double median_time(const struct opt_task *t, struct opt_result *r)
{
    double times[RUNS];
    for (int k = -1; k < RUNS; k++) {
        struct hs_error err = {0};
        double t0 = now_s();
        if (opt_solve(t, r, &err) != HS_OK) {
            char buf[1024];
            hs_error_format(&err, buf, sizeof buf);
            fprintf(stderr, "bench_optimize: %s\n", buf);
            return -1;
        }
        if (k >= 0) times[k] = now_s() - t0;
    }
    qsort(times, RUNS, sizeof *times, cmp_double);
    return times[RUNS / 2];
}

int main(int argc, char **argv)
{
    static struct hand_model m;
    struct model_spec sp;
    model_spec_default(&sp);
    if (argc > 1) snprintf(sp.data_dir, sizeof sp.data_dir, "%s", argv[1]);
    struct hs_error err = {0};
    if (model_load(&m, &sp, &err) != HS_OK) {
        char buf[1024];
        hs_error_format(&err, buf, sizeof buf);
        fprintf(stderr, "bench_optimize: %s\n", buf);
        return 1;
    }
    struct opt_task t = opt_task_default(OPT_POSITION);
    t.m = &m;
    t.nfree = 4;
    t.free_muscle[0] = MUS_FDS, t.free_muscle[1] = MUS_EI, t.free_muscle[2] = MUS_EDC, t.free_muscle[3] = MUS_PI1;
    t.act_max = 1.0;
    t.base_act[MUS_APL] = 0.3;
    t.target[DOF_MCP_FLEX] = t.target[DOF_PIP_FLEX] = t.target[DOF_DIP_FLEX] = 1;
    t.target_rad[DOF_MCP_FLEX] = 40 * HS_DEG;
    t.target_rad[DOF_PIP_FLEX] = 45 * HS_DEG;
    t.target_rad[DOF_DIP_FLEX] = 15 * HS_DEG;
    t.nstarts = 8;
    t.seed = 1;
    struct opt_result r;
    double tpos = median_time(&t, &r);
    if (!(tpos >= 0)) return 1;
    fprintf(stderr,
            "case 1: FDS %.1f EI %.1f EDC %.1f PI1 %.1f %%; MCP %.2f PIP %.2f DIP %.2f deg; objective %.4g deg^2; "
            "%d evaluations; alternatives %d\n",
            100 * r.act[MUS_FDS], 100 * r.act[MUS_EI], 100 * r.act[MUS_EDC], 100 * r.act[MUS_PI1],
            r.q_rad[DOF_MCP_FLEX] / HS_DEG, r.q_rad[DOF_PIP_FLEX] / HS_DEG, r.q_rad[DOF_DIP_FLEX] / HS_DEG, r.objective,
            r.evaluations, r.alternatives);
    printf("position_opt_4muscle_s %.4f\n", tpos);

    static struct scene sc; /* the lateral-pinch surface, from the scene itself */
    char path[sizeof sp.data_dir + 32];
    snprintf(path, sizeof path, "%s/scenes/lateral_pinch.cfg", sp.data_dir);
    if (scene_load(path, sp.data_dir, &sc, &err) != HS_OK) {
        char buf[1024];
        hs_error_format(&err, buf, sizeof buf);
        fprintf(stderr, "bench_optimize: %s\n", buf);
        return 1;
    }
    struct environment env = sc.object;
    scene_free(&sc);
    static const int mus[6] = {MUS_FPL, MUS_FPB, MUS_APB, MUS_ADPO, MUS_ADPT, MUS_EPL};
    lateral_opt_task(&t, &m, &env, 6, mus, 6, 1);
    double tlat = median_time(&t, &r);
    if (!(tlat >= 0)) return 1;
    fprintf(stderr,
            "lateral pinch: static force %.3f N, converged %d, %d distinct optima (spread %.2f N), "
            "%d local searches\n",
            r.force_N, r.converged, r.optima, r.optima_spread, r.starts_run);
    printf("lateral_opt_s %.4f\n", tlat);
    printf("lateral_opt_evaluations %d\n", r.evaluations);
    return 0;
}
