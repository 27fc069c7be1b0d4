/* test_progress.c: the progress bar (output.h, progress.c): silent off a terminal and when quiet, and on
 * a pseudo-terminal one line redrawn in place, rate-limited, ending blanked. */
#define _XOPEN_SOURCE 700 /* posix_openpt, grantpt, unlockpt, ptsname: a terminal for the bar test */

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "output.h"
#include "output_fixture.h"

/* ---- progress ------------------------------------------------------------------------------------ */

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

/* Run a progress bar with stderr redirected to fd: draws at 0, skips 0.01, draws 0.42 and 1.0. */
static void run_bar(int fd, int quiet)
{
    fflush(stderr);
    int saved = dup(2);
    assert_true(saved >= 0);
    assert_true(dup2(fd, 2) >= 0);
    struct progress *p = progress_begin("darling_cole", 1.0, quiet);
    progress_update(p, 0.0);
    progress_update(p, 0.01); /* within 0.1 s of the last draw: skipped */
    sleep_s(0.12);
    progress_update(p, 0.42);
    progress_update(p, 1.0);
    progress_end(p);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
}

static void test_progress_silent_off_terminal(void **state)
{
    struct fixture *f = *state;
    char path[256];
    snprintf(path, sizeof path, "%s/stderr.txt", f->root);
    int fd = open(path, O_CREAT | O_TRUNC | O_WRONLY, 0666);
    assert_true(fd >= 0);
    run_bar(fd, 0);
    close(fd);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal((int)st.st_size, 0);
    progress_update(NULL, 0.5);
    progress_end(NULL);
}

/* Read everything available on the pty master within ~0.3 s. */
static size_t drain(int master, char *buf, size_t n)
{
    size_t got = 0;
    struct pollfd pf = {master, POLLIN, 0};
    while (got + 1 < n && poll(&pf, 1, 300) > 0) {
        ssize_t r = read(master, buf + got, n - 1 - got);
        if (r <= 0) break;
        got += (size_t)r;
    }
    buf[got] = '\0';
    return got;
}

static void test_progress_on_terminal(void **state)
{
    (void)state;
    int master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) {
        if (master >= 0) close(master);
        skip(); /* no pseudo-terminals here */
    }
    const char *name = ptsname(master);
    assert_non_null(name);
    int slave = open(name, O_RDWR | O_NOCTTY);
    assert_true(slave >= 0);
    char buf[4096];

    run_bar(slave, 1); /* quiet: nothing even on a terminal */
    assert_int_equal(drain(master, buf, sizeof buf), 0);

    run_bar(slave, 0);
    drain(master, buf, sizeof buf);
    assert_non_null(strstr(buf, "\rdarling_cole [........"));
    assert_non_null(strstr(buf, "\rdarling_cole [########............] 42% t=0.42/1.00 s ETA "));
    assert_non_null(strstr(buf, "\rdarling_cole [####################] 100% t=1.00/1.00 s ETA 0 s"));
    assert_null(strstr(buf, "t=0.01/")); /* rate-limited */
    assert_null(strchr(buf, '\n'));      /* one line, redrawn in place */
    size_t len = strlen(buf);
    assert_true(len > 0 && buf[len - 1] == '\r'); /* ends by blanking the line */
    close(slave);
    close(master);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_progress_silent_off_terminal, setup, teardown),
        cmocka_unit_test_setup_teardown(test_progress_on_terminal, setup, teardown),
    };
    return cmocka_run_group_tests_name("progress", tests, NULL, NULL);
}
