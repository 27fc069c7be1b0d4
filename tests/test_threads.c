/* test_threads.c: two searches, two loads and two experiments at once in two threads, each giving
 * bit for bit what it gives alone. The optimizer, the model loader and the experiment runners keep
 * their state in the call (no mutable statics: test_globals.c), and the library runs them without a
 * global lock; a shared static would show here as a different figure or a crash. The optimizer's two
 * searches are made to overlap for certain: each one's progress callback waits, at its first report,
 * until the other search has reported too. Links -pthread. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../include/handsim.h"
#include "exp_lateral.h"
#include "model.h"
#include "optimize.h"
#include "scene.h"
#include "handsim_run.h"
#include "hand_fixture.h" /* M, loaded once by setup_model */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define MEET_TIMEOUT_S 120.0 /* a search waits at most this long for the other to start */

/* ---- two optimizations at once ---- */

struct meeting {
    atomic_int in;
    atomic_int met;
};
struct search_job {
    struct opt_task t;
    struct opt_result r;
    int rc;
    struct meeting *meet; /* NULL: alone */
    int waited;
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* At the first report: say so, and wait until both searches have reported once (both are then inside
 * opt_solve). The callback does not change the search. */
static void meet_progress(void *ctx, int evaluations, double best)
{
    (void)evaluations, (void)best;
    struct search_job *j = ctx;
    if (!j->meet || j->waited) return;
    j->waited = 1;
    atomic_fetch_add(&j->meet->in, 1);
    const double until = now_s() + MEET_TIMEOUT_S;
    while (atomic_load(&j->meet->in) < 2 && now_s() < until) {
        struct timespec pause = {0, 1000000};
        nanosleep(&pause, NULL);
    }
    if (atomic_load(&j->meet->in) >= 2) atomic_fetch_add(&j->meet->met, 1);
}

static void *search_run(void *arg)
{
    struct search_job *j = arg;
    struct hs_error err = {0};
    j->t.progress = meet_progress;
    j->t.progress_ctx = j;
    j->rc = opt_solve(&j->t, &j->r, &err);
    return NULL;
}

static struct environment lateral_plane(void)
{
    struct scene *sc = calloc(1, sizeof *sc);
    assert_non_null(sc);
    struct hs_error err = {0};
    assert_int_equal(scene_load("scenes/lateral_pinch.cfg", ".", sc, &err), HS_OK);
    struct environment env = sc->object;
    scene_free(sc);
    free(sc);
    assert_int_equal(env.kind, ENV_PLANE);
    return env;
}

/* The lateral pinch's force optimization (6 thumb muscles, 4 starts) and a position optimization of
 * the index (4 muscles toward a tip-pinch posture): alone, then at once; every field of each result
 * is the same to the bit. */
static void test_two_searches_at_once(void **state)
{
    (void)state;
    struct environment plane = lateral_plane();
    static const int thumb[6] = {MUS_FPL, MUS_FPB, MUS_APB, MUS_ADPO, MUS_ADPT, MUS_EPL};
    static const int index_mus[4] = {MUS_FDS, MUS_EI, MUS_EDC, MUS_PI1};
    struct search_job alone[2], together[2];
    memset(alone, 0, sizeof alone);
    lateral_opt_task(&alone[0].t, &M, &plane, 6, thumb, 4, 1);
    alone[1].t = opt_task_default(OPT_POSITION);
    alone[1].t.m = &M;
    alone[1].t.nfree = 4;
    memcpy(alone[1].t.free_muscle, index_mus, sizeof index_mus);
    alone[1].t.base_act[MUS_APL] = 0.3;
    alone[1].t.target[DOF_MCP_FLEX] = alone[1].t.target[DOF_PIP_FLEX] = alone[1].t.target[DOF_DIP_FLEX] = 1;
    alone[1].t.target_rad[DOF_MCP_FLEX] = 40 * HS_DEG;
    alone[1].t.target_rad[DOF_PIP_FLEX] = 45 * HS_DEG;
    alone[1].t.target_rad[DOF_DIP_FLEX] = 15 * HS_DEG;
    memcpy(together, alone, sizeof together);
    for (int k = 0; k < 2; k++) {
        search_run(&alone[k]);
        assert_int_equal(alone[k].rc, HS_OK);
        assert_true(alone[k].r.evaluations >= 20); /* progress is reported every 10 */
    }
    struct meeting meet = {0, 0};
    pthread_t th[2];
    for (int k = 0; k < 2; k++) {
        together[k].meet = &meet;
        assert_int_equal(pthread_create(&th[k], NULL, search_run, &together[k]), 0);
    }
    for (int k = 0; k < 2; k++) assert_int_equal(pthread_join(th[k], NULL), 0);
    assert_int_equal(atomic_load(&meet.met), 2); /* both were inside opt_solve at once */
    for (int k = 0; k < 2; k++) {
        assert_int_equal(together[k].rc, HS_OK);
        /* struct opt_result holds doubles and ints only, each written by opt_solve after a memset */
        if (memcmp(&alone[k].r, &together[k].r, sizeof alone[k].r) != 0)
            fail_msg("search %d: at once %.17g (%d evaluations), alone %.17g (%d)", k, together[k].r.objective,
                     together[k].r.evaluations, alone[k].r.objective, alone[k].r.evaluations);
    }
    assert_true(alone[0].r.force_N > 1); /* the two tasks are different problems */
    assert_true(alone[1].r.objective >= 0 && alone[1].r.objective < 1e3);
}

/* ---- two model loads at once ---- */

struct load_job {
    struct hand_model *m;
    int rounds, rc, same;
    const struct hand_model *ref;
};

static void *load_run(void *arg)
{
    struct load_job *j = arg;
    struct model_spec sp;
    model_spec_default(&sp);
    j->same = 1;
    for (int i = 0; i < j->rounds && !j->rc; i++) {
        memset(j->m, 0, sizeof *j->m);
        struct hs_error err = {0};
        j->rc = model_load(j->m, &sp, &err);
        if (!j->rc && memcmp(j->m, j->ref, sizeof *j->m) != 0) j->same = 0;
    }
    return NULL;
}

/* Two threads loading the default model 20 times each, at once, get the model one load gives alone
 * every time (the structs were zeroed first, so their padding compares too). */
static void test_two_loads_at_once(void **state)
{
    (void)state;
    struct hand_model *ref = calloc(1, sizeof *ref), *m[2] = {calloc(1, sizeof *ref), calloc(1, sizeof *ref)};
    assert_true(ref && m[0] && m[1]);
    struct model_spec sp;
    model_spec_default(&sp);
    struct hs_error err = {0};
    assert_int_equal(model_load(ref, &sp, &err), HS_OK);
    struct load_job j[2] = {{m[0], 20, 0, 0, ref}, {m[1], 20, 0, 0, ref}};
    pthread_t th[2];
    for (int k = 0; k < 2; k++) assert_int_equal(pthread_create(&th[k], NULL, load_run, &j[k]), 0);
    for (int k = 0; k < 2; k++) assert_int_equal(pthread_join(th[k], NULL), 0);
    for (int k = 0; k < 2; k++) {
        assert_int_equal(j[k].rc, HS_OK);
        assert_true(j[k].same);
    }
    free(ref), free(m[0]), free(m[1]);
}

/* ---- two experiments at once, through the public interface ---- */

struct run_job {
    const hs_scene *sc;
    const char *case_name, *out_dir;
    hs_results *res;
    char err[600];
};

static void *run_run(void *arg)
{
    struct run_job *j = arg;
    j->res = hs_run(j->sc, j->case_name, j->out_dir);
    if (!j->res) snprintf(j->err, sizeof j->err, "%s", hs_error_message());
    return NULL;
}

/* Every row of a the same as b's: names, units and values to the bit. */
static void same_results(const hs_results *a, const hs_results *b, const char *what)
{
    assert_int_equal(hs_results_count(a), hs_results_count(b));
    assert_true(hs_results_count(a) > 0);
    for (int i = 0; i < hs_results_count(a); i++) {
        const char *ca, *qa, *ua, *cb, *qb, *ub;
        double va, vb;
        assert_int_equal(hs_results_get(a, i, &ca, &qa, &va, &ua), HS_STATUS_OK);
        assert_int_equal(hs_results_get(b, i, &cb, &qb, &vb, &ub), HS_STATUS_OK);
        assert_string_equal(ca, cb);
        assert_string_equal(qa, qb);
        assert_string_equal(ua, ub);
        if (memcmp(&va, &vb, sizeof va) != 0) fail_msg("%s: %s %s: %.17g at once, %.17g alone", what, ca, qa, vb, va);
    }
}

static char tmp[256];

static int setup(void **state)
{
    if (!make_tmp(tmp, sizeof tmp, "threads")) return -1;
    return setup_model(state);
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

/* lateral_pinch (a force optimization per fusion angle, dynamic settles) and finger's case 1 (a
 * position optimization), alone and then at once, each publishing its own folder; then finger's case
 * 1 twice at once from one scene handle. Each run at once gives the rows it gives alone, and its
 * results.tsv is the same file. */
static void test_two_experiments_at_once(void **state)
{
    (void)state;
    hs_scene *lat = hs_scene_load("scenes/lateral_pinch.cfg"), *fin = hs_scene_load("scenes/finger.cfg");
    if (!lat || !fin) fail_msg("%s", hs_error_message());
    char dir[4][400];
    for (int k = 0; k < 4; k++) snprintf(dir[k], sizeof dir[k], "%s/run%d", tmp, k);
    struct run_job alone[2] = {{lat, NULL, dir[0], NULL, ""}, {fin, "1", dir[1], NULL, ""}};
    for (int k = 0; k < 2; k++) {
        run_run(&alone[k]);
        if (!alone[k].res) fail_msg("alone %d: %s", k, alone[k].err);
    }
    struct run_job pairs[2][2] = {{{lat, NULL, dir[2], NULL, ""}, {fin, "1", dir[3], NULL, ""}},
                                  {{fin, "1", NULL, NULL, ""}, {fin, "1", NULL, NULL, ""}}};
    for (int p = 0; p < 2; p++) {
        pthread_t th[2];
        for (int k = 0; k < 2; k++) assert_int_equal(pthread_create(&th[k], NULL, run_run, &pairs[p][k]), 0);
        for (int k = 0; k < 2; k++) assert_int_equal(pthread_join(th[k], NULL), 0);
        for (int k = 0; k < 2; k++) {
            if (!pairs[p][k].res) fail_msg("pair %d run %d: %s", p, k, pairs[p][k].err);
            same_results(alone[p == 0 ? k : 1].res, pairs[p][k].res, p == 0 ? "two scenes" : "one scene twice");
        }
    }
    for (int k = 0; k < 2; k++) { /* the folders published at once hold what the lone runs published */
        char pa[2048], pb[2048];
        snprintf(pa, sizeof pa, "%s/results.tsv", dir[k]);
        snprintf(pb, sizeof pb, "%s/results.tsv", dir[k + 2]);
        size_t na = 0, nb = 0;
        char *a = read_all(pa, &na), *b = read_all(pb, &nb);
        assert_non_null(a);
        assert_non_null(b);
        assert_true(na == nb && memcmp(a, b, na) == 0);
        free(a), free(b);
    }
    for (int p = 0; p < 2; p++)
        for (int k = 0; k < 2; k++) hs_results_free(pairs[p][k].res);
    for (int k = 0; k < 2; k++) hs_results_free(alone[k].res);
    hs_scene_free(lat);
    hs_scene_free(fin);
}

int main(void)
{
    (void)handsim_run; /* the helpers header's; this test runs no binary */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_searches_at_once),
        cmocka_unit_test(test_two_loads_at_once),
        cmocka_unit_test(test_two_experiments_at_once),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
