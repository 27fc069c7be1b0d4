/* test_fsutil.c: the file helpers of src/io/fsutil.h that the sweeps, handsim plan and the reports share:
 * a whole file read (fs_read_whole_file: every byte past the first buffer, a cap refused by one byte, an empty file, and NULL for a
 * missing file and for a folder, whose read fails) and text written into an HTML page
 * (fs_put_html_escaped: the four characters HTML gives a meaning, and nothing else, changed). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "fsutil.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[64];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/handsim_test_fsutil_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    return fs_remove_tree(dir, NULL, 0);
}

/* 10000 bytes (past the 4096-byte first buffer, so the buffer grows twice) come back byte for byte,
 * NUL-terminated, with their length. */
static void test_whole_file_read(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/big.txt", dir);
    enum { N = 10000 };
    char *want = malloc(N);
    assert_non_null(want);
    for (int i = 0; i < N; i++) want[i] = (char)('a' + i % 26);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(want, 1, N, f), N);
    assert_int_equal(fclose(f), 0);
    size_t len = 0;
    char *got = fs_read_whole_file(path, &len);
    assert_non_null(got);
    assert_int_equal(len, N);
    assert_memory_equal(got, want, N);
    assert_int_equal(got[N], '\0');
    free(got);
    /* the capped read (a scene and its includes): the file at its cap is read whole, one byte over it
     * is refused with EFBIG, never returned cut at the cap */
    got = fs_read_file_upto(path, N, &len);
    assert_non_null(got);
    assert_int_equal(len, N);
    free(got);
    errno = 0;
    assert_null(fs_read_file_upto(path, N - 1, &len));
    assert_int_equal(errno, EFBIG);
    free(want);
}

static void test_empty_missing_and_folder(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/empty.txt", dir);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fclose(f);
    size_t len = 99;
    char *got = fs_read_whole_file(path, &len);
    assert_non_null(got);
    assert_int_equal(len, 0);
    assert_string_equal(got, "");
    free(got);
    snprintf(path, sizeof path, "%s/absent.txt", dir);
    assert_null(fs_read_whole_file(path, NULL));
    /* a folder opens for reading on Linux, but its read fails (EISDIR): no text, not an empty one */
    assert_null(fs_read_whole_file(dir, NULL));
}

static void test_html_escape(void **state)
{
    (void)state;
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    assert_non_null(f);
    fs_put_html_escaped(f, "MCP <20°> & \"AdP\" 'x'");
    fclose(f);
    assert_string_equal(buf, "MCP &lt;20°&gt; &amp; &quot;AdP&quot; 'x'");
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_whole_file_read),
        cmocka_unit_test(test_empty_missing_and_folder),
        cmocka_unit_test(test_html_escape),
    };
    return cmocka_run_group_tests_name("fsutil", tests, setup, teardown);
}
