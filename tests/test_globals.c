/* test_globals.c: no mutable static storage in the library but the process-wide registries named here.
 * Every writable object of libhandsim.a (the core, render/ and the application files but main.c) is
 * found from its symbol table (objdump -t: objects in .data, .bss and their named variants; read-only
 * data, including .data.rel.ro, and thread-local storage, .tdata/.tbss, are not writable shared state)
 * and must be on the list below, each with the reason it is global; an entry that no longer exists
 * fails too, so the list stays the true one. A static scratch buffer, a cache or a search's state
 * therefore cannot come back unnoticed: they are what made two searches in one process interfere
 * (tests/test_threads.c). The library is the one beside $HANDSIM (./build/libhandsim.a by default). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* object file, symbol (a function-scope static without its ".N" suffix) */
static const char *const allowed[][2] = {
    /* process-wide by nature (docs/api.md, "What is global"), each with its own guard */
    {"dynamics.o", "ode_users"},      /* ODE's dInitODE2/dCloseODE: the first world opens ODE, */
    {"dynamics.o", "ode_users_lock"}, /* the last closes it (counted under a mutex) */
    {"dynamics.o", "ode_users_once"},
    {"dynamics.o", "ode_handlers_once"}, /* ODE's error handlers are process-wide: installed once */
    {"handles.o", "table"},              /* the registry of live handles: any pointer a host passes */
    {"handles.o", "cap"},                /* is looked up there (its own mutex) */
    {"handles.o", "used"},
    {"handles.o", "live"},
    {"handles.o", "lock"},
    {"handles.o", "once"},
    {"api.o", "api_data"}, /* the data folder: found once (call_once), then only read */
    {"api.o", "api_once"},
    {"api.o", "cancel_free_list"}, /* cancel tokens are never freed (a signal handler may touch */
    {"api.o", "cancel_lock"},      /* one), so the freed ones wait on a list (its own mutex) */
    {"api.o", "cancel_once"},
    {"out_cleanup.o", "g_active"},      /* the runs a signal handler cleans up: it gets only the */
    {"out_cleanup.o", "g_active_lock"}, /* signal's number, so they must be reachable from a static */
    {"out_cleanup.o", "g_active_once"},
    {"sweep_run.o", "g_signal"}, /* the sweep's stopping signal and pool flag, set by its */
    {"sweep_run.o", "g_pool"},   /* handler (sig_atomic_t) */
    /* Large scratch of the one-per-process commands (handsim sweep, plan): reached from
     * main.c only, never from include/handsim.h, and run once per process. Still to be moved onto
     * the heap as their files are split (each function there holding one is over 120 lines or owned
     * by another change in progress). */
    {"sweep_run.o", "c"},         /* struct ctx of sweep_run_command */
    {"sweep_run.o", "sw"},        /* the sweep (363 kB) of sweep_main_in */
    {"sweep_registry.o", "only"}, /* a registry sweep's row names */
    {"sweep_registry.o", "fix"},
    {"cmd_plan.o", "r"}, /* handsim plan: one run (the plan, its units: 1 MB), its check sweep */
    {"cmd_plan.o", "check"},
    {"plan_check.o", "sc"},
    {"plan_check.o", "sw"},
    {"plan_check.o", "ends"},
    {"plan_read.o", "sc"},
    {"plan_read.o", "buf"}, /* rotating buffers of a formatter and their index */
    {"plan_read.o", "next"},
    {"plan_report.o", "s"},
};
#define NALLOWED ((int)(sizeof allowed / sizeof *allowed))

/* A writable section: .data, .bss or a named variant of them, but not .data.rel.ro (read-only after
 * relocation) nor thread-local storage. */
static int writable(const char *sec)
{
    if (strncmp(sec, ".data.rel.ro", 12) == 0) return 0;
    return strcmp(sec, ".data") == 0 || strcmp(sec, ".bss") == 0 || strncmp(sec, ".data.", 6) == 0 ||
           strncmp(sec, ".bss.", 5) == 0;
}

/* Symbols a sanitizer build adds to every object (build-asan/). */
static int instrumentation(const char *name)
{
    return name[0] == '.' || strncmp(name, "__asan", 6) == 0 || strncmp(name, "__odr_asan", 10) == 0 ||
           strncmp(name, "__ubsan", 7) == 0 || strncmp(name, "__sancov", 8) == 0;
}

struct found {
    char obj[128], name[128];
};

/* The binary under test, as the other tests find it (tests/handsim_run.h). */
static const char *handsim_bin(void)
{
    const char *h = getenv("HANDSIM");
    return h && h[0] ? h : "./build/handsim";
}

/* Parse `objdump -t` text: the writable objects, each as (object file, name without ".N"). */
static int writable_objects(FILE *f, struct found *out, int cap)
{
    char line[1024], obj[128] = "";
    int n = 0;
    while (fgets(line, sizeof line, f)) {
        char o[128];
        if (sscanf(line, "%127s file format", o) == 1 && strstr(line, "file format")) {
            size_t len = strlen(o);
            if (len && o[len - 1] == ':') o[len - 1] = '\0';
            snprintf(obj, sizeof obj, "%s", o);
            continue;
        }
        /* "ADDR FLAGS(7 columns) SECTION\tSIZE NAME": the flags hold 'O' for an object */
        char *tab = strchr(line, '\t');
        if (!tab || strlen(line) < 26 || line[16] != ' ' || line[23] != 'O') continue;
        char sec[128], size[64], name[128];
        *tab = ' ';
        if (sscanf(line + 25, "%127s %63s %127s", sec, size, name) != 3) continue;
        if (!writable(sec) || instrumentation(name)) continue;
        char *dot = strchr(name, '.');
        if (dot) *dot = '\0';
        if (n < cap) {
            snprintf(out[n].obj, sizeof out[n].obj, "%s", obj);
            snprintf(out[n].name, sizeof out[n].name, "%s", name);
        }
        n++;
    }
    return n;
}

/* The parser on a sample of objdump's own lines: a static in .bss and one in .data are found, by
 * object and name; read-only data, relocated read-only data and thread-local storage are not. */
static void test_parser_finds_writable_objects(void **state)
{
    (void)state;
    static const char sample[] = "In archive lib.a:\n\n"
                                 "a.o:     file format elf64-x86-64\n\n"
                                 "SYMBOL TABLE:\n"
                                 "0000000000000000 l    df *ABS*\t0000000000000000 a.c\n"
                                 "0000000000000010 l     O .bss\t0000000000000008 memo.2\n"
                                 "0000000000000000 l     O .rodata\t0000000000000010 table\n"
                                 "0000000000000000 l     O .data.rel.ro.local\t0000000000000018 names\n"
                                 "0000000000000000 l     O .tbss\t0000000000000100 note\n"
                                 "0000000000000000 l     F .text\t0000000000000030 helper\n\n"
                                 "b.o:     file format elf64-x86-64\n\n"
                                 "0000000000000000 g     O .data\t0000000000000008 counter\n";
    FILE *f = fmemopen((void *)(uintptr_t)sample, sizeof sample - 1, "r");
    assert_non_null(f);
    struct found got[8];
    int n = writable_objects(f, got, 8);
    fclose(f);
    assert_int_equal(n, 2);
    assert_string_equal(got[0].obj, "a.o");
    assert_string_equal(got[0].name, "memo");
    assert_string_equal(got[1].obj, "b.o");
    assert_string_equal(got[1].name, "counter");
}

/* The library's writable objects are exactly the list's. */
static void test_no_mutable_statics(void **state)
{
    (void)state;
    char lib[600], cmd[700];
    const char *bin = handsim_bin(), *slash = strrchr(bin, '/');
    snprintf(lib, sizeof lib, "%.*slibhandsim.a", slash ? (int)(slash - bin + 1) : 0, bin);
    snprintf(cmd, sizeof cmd, "objdump -t '%s' 2>&1", lib);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    enum { CAP = 4096 };
    struct found *got = calloc(CAP, sizeof *got);
    assert_non_null(got);
    int n = writable_objects(p, got, CAP);
    assert_int_equal(pclose(p), 0);
    assert_true(n <= CAP);
    int used[NALLOWED] = {0}, bad = 0;
    for (int i = 0; i < n; i++) {
        int ok = 0;
        for (int k = 0; k < NALLOWED && !ok; k++)
            if (strcmp(got[i].obj, allowed[k][0]) == 0 && strcmp(got[i].name, allowed[k][1]) == 0) ok = 1, used[k] = 1;
        if (!ok) {
            print_error("%s: %s is mutable static storage (make it the caller's, the call's or the model's)\n",
                        got[i].obj, got[i].name);
            bad++;
        }
    }
    for (int k = 0; k < NALLOWED; k++)
        if (!used[k]) {
            print_error("%s: %s is on the list but no longer in the library: take it off\n", allowed[k][0],
                        allowed[k][1]);
            bad++;
        }
    free(got);
    assert_int_equal(bad, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parser_finds_writable_objects),
        cmocka_unit_test(test_no_mutable_statics),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
