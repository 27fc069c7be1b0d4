/* output_fixture.h: what the tests of a run's output folder share (test_output.c, test_publish.c,
 * test_progress.c): each test's private mkdtemp folder under /tmp (setup, teardown: f->dir, its
 * output folder, has parents that do not exist yet), and small readers of the files and folders a run
 * leaves. Header-only; include after cmocka.h. */
#ifndef HANDSIM_TEST_OUTPUT_FIXTURE_H
#define HANDSIM_TEST_OUTPUT_FIXTURE_H

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct fixture {
    char root[64]; /* the test's private folder */
    char dir[128]; /* root/sub/out: the output folder (parents do not exist yet) */
};

__attribute__((unused)) static void rm_rf(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0) return;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        if (d) {
            const struct dirent *e;
            while ((e = readdir(d)) != NULL) {
                if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
                char child[1024];
                snprintf(child, sizeof child, "%s/%s", path, e->d_name);
                rm_rf(child);
            }
            closedir(d);
        }
        rmdir(path);
    } else unlink(path);
}

__attribute__((unused)) static int setup(void **state)
{
    struct fixture *f = calloc(1, sizeof *f);
    if (!f) return -1;
    snprintf(f->root, sizeof f->root, "/tmp/handsim_test_output_XXXXXX");
    if (!mkdtemp(f->root)) {
        free(f);
        return -1;
    }
    snprintf(f->dir, sizeof f->dir, "%s/sub/out", f->root);
    *state = f;
    return 0;
}

__attribute__((unused)) static int teardown(void **state)
{
    struct fixture *f = *state;
    rm_rf(f->root);
    free(f);
    return 0;
}

__attribute__((unused)) static int exists(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0;
}

__attribute__((unused)) static int exists_in(const char *dir, const char *name)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return exists(p);
}

/* Whole file as a string (caller frees); fails the test if it cannot be read. */
__attribute__((unused)) static char *slurp(const char *dir, const char *name)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *fp = fopen(p, "rb");
    if (!fp) fail_msg("cannot open %s: %s", p, strerror(errno));
    char *buf = malloc(1 << 20);
    assert_non_null(buf);
    size_t n = fread(buf, 1, (1 << 20) - 1, fp);
    buf[n] = '\0';
    fclose(fp);
    return buf;
}

/* Count entries of dir whose name starts with prefix (staging and old folders). */
__attribute__((unused)) static int count_prefixed(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    int n = 0;
    const struct dirent *e;
    while ((e = readdir(d)) != NULL)
        if (strncmp(e->d_name, prefix, strlen(prefix)) == 0) n++;
    closedir(d);
    return n;
}

/* The parent folder of f->dir holds nothing but (possibly) dir itself: no staging, no old. */
__attribute__((unused)) static void assert_no_leftovers(const struct fixture *f)
{
    char parent[128];
    snprintf(parent, sizeof parent, "%s/sub", f->root);
    assert_int_equal(count_prefixed(parent, "out."), 0);
}

/* The one staging folder of output folder dir ("<dir>.staging-XXXXXX") into out; fails the test
 * unless there is exactly one. */
__attribute__((unused)) static void find_staging(const char *dir, char *out, size_t n)
{
    char parent[512];
    snprintf(parent, sizeof parent, "%s", dir);
    char *sl = strrchr(parent, '/');
    assert_non_null(sl);
    *sl = '\0';
    char prefix[256];
    snprintf(prefix, sizeof prefix, "%s.staging-", sl + 1);
    assert_int_equal(count_prefixed(parent, prefix), 1);
    DIR *d = opendir(parent);
    assert_non_null(d);
    const struct dirent *e;
    while ((e = readdir(d)) != NULL)
        if (strncmp(e->d_name, prefix, strlen(prefix)) == 0) snprintf(out, n, "%.300s/%.200s", parent, e->d_name);
    closedir(d);
}

__attribute__((unused)) static void write_file(const char *dir, const char *name, const char *text)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *fp = fopen(p, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
}

/* Split s at '\n' into lines (s is modified); returns the count (a trailing empty line is not counted). */
__attribute__((unused)) static int split_lines(char *s, char **lines, int max)
{
    int n = 0;
    char *save = NULL;
    for (char *l = strtok_r(s, "\n", &save); l && n < max; l = strtok_r(NULL, "\n", &save)) lines[n++] = l;
    return n;
}

/* Split a line at sep into fields (the line is modified; empty fields kept). */
__attribute__((unused)) static int split_fields(char *line, char sep, char **fields, int max)
{
    int n = 0;
    fields[n++] = line;
    for (char *c = line; *c && n < max; c++)
        if (*c == sep) {
            *c = '\0';
            fields[n++] = c + 1;
        }
    return n;
}

#endif
