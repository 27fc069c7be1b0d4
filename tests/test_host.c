/* test_host.c: the library never ends its host (include/handsim.h, "Handles"). A state saved from
 * another layout (an object more or less, another hand, a fused DoF) or with a broken quaternion is
 * refused with HS_STATUS_INPUT before ODE sees it, and the simulation steps on as before; a freed or
 * foreign handle is refused and a second free does nothing; a check of ODE's own unwinds to the
 * caller instead of aborting; the library holds no reference to sigaction or signal, and the
 * program's own handler stays in place during a run; a run is cancelled through its token from
 * another thread, leaving neither its temporary folder nor a staging folder nor out_dir. Each of
 * these ended the test process (abort, segfault) or failed on the interface of 757eac2. Links
 * -pthread. */
#define _XOPEN_SOURCE 700
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../include/handsim.h"
#include "dynamics.h"
#include "handsim_run.h"
#include "model.h"
#include <math.h>
#include <pthread.h>
#include <sys/stat.h>
#include <sys/time.h>

#define DT 1e-3

static char tmp[256];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "host") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static int contains(const char *text, const char *word) { return text && strstr(text, word) != NULL; }

/* A scene file in tmp; returns its loaded handle. */
static hs_scene *scene_of(const char *name, const char *text)
{
    char path[400];
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    write_text_or_fail(path, text);
    hs_scene *sc = hs_scene_load(path);
    if (!sc) fail_msg("%s", hs_error_message());
    return sc;
}

static const char free_cylinder[] = "experiment = \"simulate\";\n@include \"hand/default.cfg\"\nduration_s = 0.1;\n"
                                    "object = { kind = \"free_cylinder\"; diameter_cm = 4.0; length_cm = 12.0; mass_kg "
                                    "= 0.3; x_cm = 14.0; y_cm = 3.0; z_cm = 0.0; };\n";

/* ---- states ---------------------------------------------------------------------------------------- */

/* Saved without an object, restored into a simulation with a free one (757eac2: ODE's assertion on a
 * zero quaternion, abort()), and the other way round; a hand of another size; a fused DoF. */
static void test_restore_refuses_another_layout(void **state)
{
    (void)state;
    hs_scene *sc = scene_of("free.cfg", free_cylinder);
    hs_model *m = hs_model_load(NULL);
    assert_non_null(m);
    hs_sim *bare = hs_sim_create(m, NULL, -1, NULL, NULL), *obj = hs_sim_create(m, sc, -1, NULL, NULL);
    assert_non_null(bare);
    assert_non_null(obj);
    assert_int_equal(hs_sim_step(obj, DT, 5), HS_STATUS_OK);
    double q_before[HS_DOF_COUNT], q_after[HS_DOF_COUNT], c_before[3], c_after[3];
    hs_sim_angles_rad(obj, q_before);
    hs_sim_object_centre_m(obj, c_before);
    hs_state *st = hs_state_create();
    hs_sim_save(bare, st);
    assert_int_equal(hs_sim_restore(obj, st), HS_STATUS_INPUT);
    assert_true(contains(hs_error_message(), "without a free object"));
    hs_sim_angles_rad(obj, q_after);
    hs_sim_object_centre_m(obj, c_after);
    assert_memory_equal(q_after, q_before, sizeof q_before); /* nothing of the state was taken */
    assert_memory_equal(c_after, c_before, sizeof c_before);
    assert_true(fabs(hs_sim_time_s(obj) - 5 * DT) < 1e-12);
    assert_int_equal(hs_sim_step(obj, DT, 5), HS_STATUS_OK); /* and it steps on */
    hs_sim_save(obj, st);
    assert_int_equal(hs_sim_restore(bare, st), HS_STATUS_INPUT);
    assert_true(contains(hs_error_message(), "with a free object"));
    assert_int_equal(hs_sim_step(bare, DT, 5), HS_STATUS_OK);
    /* another hand: a smaller one */
    hs_scene *small = scene_of(
        "small.cfg", "experiment = \"simulate\";\nhand = { hand_length_cm = 16.0; hand_breadth_cm = 8.0; };\n");
    hs_model *ms = hs_model_from_scene(small, -1);
    assert_non_null(ms);
    hs_sim *other = hs_sim_create(ms, NULL, -1, NULL, NULL);
    assert_non_null(other);
    hs_sim_save(bare, st);
    assert_int_equal(hs_sim_restore(other, st), HS_STATUS_INPUT);
    assert_true(contains(hs_error_message(), "another hand"));
    /* a fused DoF: the same segments, another DoF layout */
    hs_scene *fused = scene_of("fused.cfg", "experiment = \"simulate\";\n@include \"hand/default.cfg\"\n"
                                            "cases = ( { name = \"f\"; surgeries = ( { kind = \"fusion\"; dof = "
                                            "\"IP_flex\"; angle_deg = 20.0; } ); } );\n");
    hs_model *mf = hs_model_from_scene(fused, 0);
    assert_non_null(mf);
    hs_sim *f = hs_sim_create(mf, NULL, -1, NULL, NULL);
    assert_non_null(f);
    assert_int_equal(hs_sim_restore(f, st), HS_STATUS_INPUT);
    assert_string_equal(hs_error_key(), "IP_flex");
    hs_state_free(st);
    hs_sim_free(bare), hs_sim_free(obj), hs_sim_free(other), hs_sim_free(f);
    hs_model_free(m), hs_model_free(ms), hs_model_free(mf);
    hs_scene_free(sc), hs_scene_free(small), hs_scene_free(fused);
}

/* A state never saved, and a state handle that is not one. */
static void test_restore_refuses_unsaved_and_foreign(void **state)
{
    (void)state;
    hs_model *m = hs_model_load(NULL);
    hs_sim *s = hs_sim_create(m, NULL, -1, NULL, NULL);
    hs_state *st = hs_state_create();
    assert_int_equal(hs_sim_restore(s, st), HS_STATUS_INPUT);
    /* a model passed where a state is expected: refused, not read as one */
    assert_int_equal(hs_sim_restore(s, (const hs_state *)(const void *)m), HS_STATUS_INTERNAL);
    assert_true(contains(hs_error_message(), "not a live handle"));
    hs_state_free(st);
    assert_int_equal(hs_sim_restore(s, st), HS_STATUS_INTERNAL); /* freed */
    assert_int_equal(hs_sim_step(s, DT, 3), HS_STATUS_OK);
    hs_sim_free(s);
    hs_model_free(m);
}

/* ---- handles --------------------------------------------------------------------------------------- */

/* A step after free (757eac2: a read of freed memory, a segfault under ASan), a second free (757eac2:
 * glibc's double-free abort), every getter of a freed handle. */
static void test_freed_handles_refused(void **state)
{
    (void)state;
    hs_model *m = hs_model_load(NULL);
    hs_sim *s = hs_sim_create(m, NULL, -1, NULL, NULL);
    assert_non_null(s);
    hs_sim_free(s);
    assert_int_equal(hs_sim_step(s, DT, 1), HS_STATUS_INTERNAL);
    assert_string_equal(hs_error_key(), "s");
    assert_true(contains(hs_error_message(), "hs_sim_step"));
    double q[HS_DOF_COUNT];
    hs_sim_angles_rad(s, q);
    for (int d = 0; d < HS_DOF_COUNT; d++) assert_true(isnan(q[d]));
    assert_true(isnan(hs_sim_time_s(s)));
    assert_true(isnan(hs_sim_grip_N(s)));
    assert_int_equal(hs_sim_set_excitation(s, 0, 0.5), HS_STATUS_INTERNAL);
    assert_int_equal(hs_sim_reset(s, NULL, NULL), HS_STATUS_INTERNAL);
    hs_sim_free(s); /* harmless */
    hs_sim_free(NULL);
    /* a model freed twice, used after free */
    hs_model_free(m);
    hs_model_free(m);
    assert_null(hs_sim_create(m, NULL, -1, NULL, NULL));
    assert_int_equal(hs_error_status(), HS_STATUS_INTERNAL);
    assert_int_equal(hs_model_set_activation_max(m, 0, 0.5), HS_STATUS_INTERNAL);
    /* scenes and results */
    hs_scene *sc = hs_scene_load("scenes/palmar_dynamic.cfg");
    assert_non_null(sc);
    assert_true(hs_scene_case_count(sc) > 0);
    hs_scene_free(sc);
    assert_int_equal(hs_scene_case_count(sc), 0);
    assert_null(hs_scene_experiment(sc));
    assert_int_equal(hs_scene_check(sc), HS_STATUS_INTERNAL);
    assert_null(hs_run(sc, NULL, NULL));
    hs_scene_free(sc);
    /* a handle of one kind passed as another */
    hs_model *m2 = hs_model_load(NULL);
    assert_int_equal(hs_sim_step((hs_sim *)(void *)m2, DT, 1), HS_STATUS_INTERNAL);
    hs_sim_free((hs_sim *)(void *)m2);                                       /* not a simulation: not freed as one */
    assert_int_equal(hs_model_set_activation_max(m2, 0, 0.5), HS_STATUS_OK); /* still a live model */
    hs_model_free(m2);
    hs_state *st = hs_state_create();
    hs_state_free(st);
    hs_state_free(st);
}

/* ---- ODE's own checks -------------------------------------------------------------------------------- */
static struct hand_model ode_model;
static struct dyn *ode_world;

static int zero_quaternions(void *ctx)
{
    (void)ctx;
    double st[DYN_BODY_STATE_COUNT];
    memset(st, 0, sizeof st); /* every orientation (0, 0, 0, 0): ODE's dNormalize4 check fails */
    dyn_set_bodies(ode_world, st);
    return HS_OK;
}

/* A value that fails a check inside ODE (here a zero quaternion handed to the dynamics directly,
 * past the interface's own checks) returns HS_EINTERNAL naming ODE's check; 757eac2 aborted. */
static void test_ode_check_unwinds(void **state)
{
    (void)state;
    struct model_spec spec;
    model_spec_default(&spec);
    struct hs_error err = {0};
    assert_int_equal(model_load(&ode_model, &spec, &err), HS_OK);
    ode_world = dyn_create(&ode_model, NULL, &err);
    assert_non_null(ode_world);
    for (int k = 0; k < 2; k++) { /* twice: the guard is re-armed */
        memset(&err, 0, sizeof err);
        assert_int_equal(dyn_guarded(zero_quaternions, NULL, &err), HS_EINTERNAL);
        assert_string_equal(err.key, "ODE");
        assert_true(contains(err.msg, "Normalize"));
    }
    /* the world is not stepped again; a fresh one works */
    struct dyn *d = dyn_create(&ode_model, NULL, &err);
    assert_non_null(d);
    dyn_destroy(d);
}

/* ---- signals ----------------------------------------------------------------------------------------- */

/* Neither libhandsim.so nor libhandsim.a (the command line's main.o aside) refers to sigaction,
 * signal or their variants: the library cannot install a handler. */
static void test_no_signal_handler_in_library(void **state)
{
    (void)state;
    char cmd[1200], out[400];
    const char *bin = handsim_bin(), *slash = strrchr(bin, '/');
    int dirlen = slash ? (int)(slash - bin + 1) : 0;
    snprintf(out, sizeof out, "%s/undefined.txt", tmp);
    snprintf(
        cmd, sizeof cmd,
        "{ nm -D --undefined-only '%.*slibhandsim.so'; nm --undefined-only '%.*slibhandsim.a'; } > '%s' 2>/dev/null",
        dirlen, bin, dirlen, bin, out);
    assert_int_equal(system(cmd), 0);
    char *text = read_all(out, NULL);
    assert_non_null(text);
    assert_true(contains(text, "mkdtemp")); /* the listing is real */
    static const char *const banned[] = {"sigaction",   "signal",        "sigset", "bsd_signal",
                                         "sysv_signal", "__sysv_signal", "abort",  "exit"};
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        char name[200] = "";
        if (sscanf(line, " U %199s", name) != 1) continue;
        char *at = strchr(name, '@');
        if (at) *at = '\0';
        for (size_t k = 0; k < sizeof banned / sizeof banned[0]; k++)
            if (strcmp(name, banned[k]) == 0) fail_msg("the library refers to %s", name);
    }
    free(text);
}

struct runner {
    const hs_scene *sc;
    const char *out_dir;
    hs_cancel *cancel;
    hs_results *res;
    int status;
    char msg[600];
    volatile int done;
};

static void *run_thread(void *arg)
{
    struct runner *r = arg;
    r->res = hs_run_cancellable(r->sc, NULL, r->out_dir, r->cancel);
    r->status = r->res ? 0 : hs_error_status();
    snprintf(r->msg, sizeof r->msg, "%s", hs_error_message());
    r->done = 1;
    return NULL;
}

/* How many entries of dir begin with prefix. */
static int entries_starting(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));) n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    if (d) closedir(d);
    return n;
}

static volatile sig_atomic_t got_sigusr;
static void on_usr(int sig) { got_sigusr = sig; }

static void nap_ms(long ms)
{
    struct timespec t = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

static const char long_run[] = "experiment = \"simulate\";\n@include \"hand/default.cfg\"\nduration_s = 3000.0;\n"
                               "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.1]; } );\n";

/* While a run is under way in one thread, the program's handlers of SIGINT and SIGTERM stay its own
 * (757eac2 replaced them by one that ended the process); the run is then cancelled from the other
 * thread: NULL with HS_STATUS_CANCELLED, the temporary folder gone, out_dir never made and no staging
 * folder beside it. */
static void test_cancel_run_from_another_thread(void **state)
{
    (void)state;
    hs_scene *sc = scene_of("long.cfg", long_run);
    char tdir[400], out[400];
    snprintf(tdir, sizeof tdir, "%s/tmpdir", tmp);
    assert_int_equal(mkdir(tdir, 0700), 0);
    setenv("TMPDIR", tdir, 1);
    struct sigaction mine, seen, old_int, old_term;
    memset(&mine, 0, sizeof mine);
    mine.sa_handler = on_usr;
    sigemptyset(&mine.sa_mask);
    sigaction(SIGINT, &mine, &old_int);
    sigaction(SIGTERM, &mine, &old_term);
    for (int with_dir = 0; with_dir < 2; with_dir++) {
        snprintf(out, sizeof out, "%s/out", tmp);
        struct runner r = {.sc = sc, .out_dir = with_dir ? out : NULL, .cancel = hs_cancel_create()};
        assert_non_null(r.cancel);
        pthread_t t;
        assert_int_equal(pthread_create(&t, NULL, run_thread, &r), 0);
        for (int i = 0; i < 50 && !r.done; i++) {
            nap_ms(10);
            sigaction(SIGINT, NULL, &seen);
            assert_true(seen.sa_handler == on_usr);
            sigaction(SIGTERM, NULL, &seen);
            assert_true(seen.sa_handler == on_usr);
        }
        assert_false(r.done); /* still running: the run is long */
        raise(SIGINT);        /* the program's handler runs, and the run goes on */
        assert_int_equal(got_sigusr, SIGINT);
        assert_int_equal(hs_cancel_request(r.cancel), HS_STATUS_OK);
        pthread_join(t, NULL);
        assert_null(r.res);
        assert_int_equal(r.status, HS_STATUS_CANCELLED);
        assert_true(contains(r.msg, "cancelled"));
        assert_int_equal(entries_starting(tdir, "") - 2, 0); /* only . and .. */
        assert_int_equal(access(out, F_OK), -1);             /* no output folder */
        assert_int_equal(entries_starting(tmp, "out"), 0);   /* no out.staging-XXXXXX beside it */
        hs_cancel_free(r.cancel);
        assert_int_equal(hs_cancel_request(r.cancel), HS_STATUS_INTERNAL); /* freed: refused, harmless */
        got_sigusr = 0;
    }
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    unsetenv("TMPDIR");
    hs_scene_free(sc);
}

/* A token requested before the run: the run stops at its first poll; reset, the same token lets a
 * short run finish. */
static void test_cancel_before_and_reset(void **state)
{
    (void)state;
    hs_scene *sc = hs_scene_load("scenes/flex_demo.cfg");
    assert_non_null(sc);
    hs_cancel *c = hs_cancel_create();
    assert_int_equal(hs_cancel_request(c), HS_STATUS_OK);
    assert_int_equal(hs_cancel_requested(c), 1);
    assert_null(hs_run_cancellable(sc, NULL, NULL, c));
    assert_int_equal(hs_error_status(), HS_STATUS_CANCELLED);
    assert_int_equal(hs_cancel_reset(c), HS_STATUS_OK);
    hs_results *r = hs_run_cancellable(sc, NULL, NULL, c);
    if (!r) fail_msg("%s", hs_error_message());
    assert_true(hs_results_count(r) > 0);
    hs_results_free(r);
    hs_results_free(r); /* harmless */
    assert_int_equal(hs_results_count(r), 0);
    hs_cancel_free(c);
    hs_cancel_free(c);
    assert_null(hs_run_cancellable(sc, NULL, NULL, c)); /* a freed token is refused */
    assert_int_equal(hs_error_status(), HS_STATUS_INTERNAL);
    hs_scene_free(sc);
}

/* A program's own signal handler requests the cancel (hs_cancel_request is async-signal-safe): a
 * SIGALRM 0.3 s into a long run on the main thread stops it. */
static hs_cancel *alarm_token;
static void on_alarm(int sig)
{
    (void)sig;
    hs_cancel_request(alarm_token);
}

static void test_cancel_from_signal_handler(void **state)
{
    (void)state;
    char path[400];
    snprintf(path, sizeof path, "%s/long_alarm.cfg", tmp);
    write_text_or_fail(path, long_run);
    hs_scene *sc = hs_scene_load(path);
    assert_non_null(sc);
    alarm_token = hs_cancel_create();
    struct sigaction sa, old;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_alarm;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGALRM, &sa, &old);
    struct itimerval it = {{0, 0}, {0, 300000}};
    setitimer(ITIMER_REAL, &it, NULL);
    assert_null(hs_run_cancellable(sc, NULL, NULL, alarm_token));
    assert_int_equal(hs_error_status(), HS_STATUS_CANCELLED);
    sigaction(SIGALRM, &old, NULL);
    hs_cancel_free(alarm_token);
    hs_scene_free(sc);
}

/* Four threads free one simulation at once, twenty times: the registry lets exactly one of them free
 * it (ASan would report the second free of 757eac2's plain free). */
static void *free_sim(void *arg)
{
    hs_sim_free(arg);
    return NULL;
}

static void test_concurrent_frees(void **state)
{
    (void)state;
    hs_model *m = hs_model_load(NULL);
    for (int k = 0; k < 20; k++) {
        hs_sim *s = hs_sim_create(m, NULL, -1, NULL, NULL);
        assert_non_null(s);
        pthread_t t[4];
        for (int i = 0; i < 4; i++) assert_int_equal(pthread_create(&t[i], NULL, free_sim, s), 0);
        for (int i = 0; i < 4; i++) pthread_join(t[i], NULL);
        assert_int_equal(hs_sim_step(s, DT, 1), HS_STATUS_INTERNAL);
    }
    hs_model_free(m);
}

/* The command line keeps its behaviour: its own handler (main.c) removes the staging folder of a run
 * stopped by SIGTERM and exits 143. */
static void test_command_line_still_cleans_up(void **state)
{
    (void)state;
    (void)handsim_run; /* handsim_run.h's watchdog runner: the signal is sent by hand here */
    char scene[400], out[400];
    snprintf(scene, sizeof scene, "%s/long.cfg", tmp);
    write_text_or_fail(scene, long_run);
    snprintf(out, sizeof out, "%s/cli", tmp);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        dup2(devnull, 1), dup2(devnull, 2);
        char *argv[] = {(char *)(uintptr_t)handsim_bin(),
                        (char *)(uintptr_t) "run",
                        scene,
                        (char *)(uintptr_t) "-o",
                        out,
                        (char *)(uintptr_t) "--quiet",
                        NULL};
        execv(argv[0], argv);
        _exit(127);
    }
    /* the run is under way once its staging folder exists (however loaded the machine) */
    for (int i = 0; i < 6000 && entries_starting(tmp, "cli.staging") == 0; i++) nap_ms(5);
    assert_int_equal(entries_starting(tmp, "cli.staging"), 1);
    nap_ms(200);
    kill(pid, SIGTERM);
    int st;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), 143);
    assert_int_equal(access(out, F_OK), -1);
    assert_int_equal(entries_starting(tmp, "cli.staging"), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_restore_refuses_another_layout),
        cmocka_unit_test(test_restore_refuses_unsaved_and_foreign),
        cmocka_unit_test(test_freed_handles_refused),
        cmocka_unit_test(test_ode_check_unwinds),
        cmocka_unit_test(test_no_signal_handler_in_library),
        cmocka_unit_test(test_cancel_run_from_another_thread),
        cmocka_unit_test(test_cancel_before_and_reset),
        cmocka_unit_test(test_cancel_from_signal_handler),
        cmocka_unit_test(test_concurrent_frees),
        cmocka_unit_test(test_command_line_still_cleans_up),
    };
    return cmocka_run_group_tests_name("host", tests, setup, teardown);
}
