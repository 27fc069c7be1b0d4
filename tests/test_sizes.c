/* test_sizes.c: short files and short functions (the project's style: a file under 700 lines, a function
 * under 120). Every .c and .h file under src/, render/, include/, tests/ and bench/ is read: a file of more
 * than MAX_FILE_LINES lines, or a function body of more than MAX_FUNC_LINES, fails the test, unless the
 * allow-list below names it with its reason. A function body is found the crude way, as the tree's style
 * writes every function: from a '{' at column 0 to the next '}' at column 0 (both lines counted), named by
 * the identifier before the first '(' of the last line before it that starts at column 0. An entry of the
 * allow-list that is no longer an exception fails too (take it off), so the list cannot grow stale. The
 * same scan, run on a probe folder, finds a file of 701 lines and a function of 121 and lets 700 and 120
 * pass, so the check can fail. Run from the repository root (make runs it there). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <ctype.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define MAX_FILE_LINES 700
#define MAX_FUNC_LINES 120

/* The exceptions: path, function (NULL: the file's length), why; none today. The list ends with a NULL path,
 * so that it may be empty. */
static const char *const allowed[][3] = {
    {NULL, NULL, NULL},
};
#define NALLOWED ((int)(sizeof allowed / sizeof *allowed) - 1)

struct finding {
    char path[512];
    char func[128]; /* "" for the file's length */
    int lines;
    int line; /* where the function's body starts; 0 for a file */
};

struct scan {
    struct finding *f;
    int n, cap;
};

static void add(struct scan *s, const char *path, const char *func, int lines, int line)
{
    if (s->n == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 16;
        s->f = realloc(s->f, (size_t)s->cap * sizeof *s->f);
        assert_non_null(s->f);
    }
    struct finding *f = &s->f[s->n++];
    snprintf(f->path, sizeof f->path, "%s", path);
    snprintf(f->func, sizeof f->func, "%s", func);
    f->lines = lines;
    f->line = line;
}

/* The identifier before the first '(' of a signature line ("static int load_any(const char *path," ->
 * "load_any"); "?" when there is none. */
static void name_of(const char *sig, char *out, size_t n)
{
    const char *p = strchr(sig, '(');
    if (!p) {
        snprintf(out, n, "?");
        return;
    }
    const char *e = p;
    while (e > sig && isspace((unsigned char)e[-1])) e--;
    const char *b = e;
    while (b > sig && (isalnum((unsigned char)b[-1]) || b[-1] == '_')) b--;
    if (b == e) snprintf(out, n, "?");
    else snprintf(out, n, "%.*s", (int)(e - b), b);
}

/* One file: its length, and each function body's, against the limits. */
static void scan_file(struct scan *s, const char *path)
{
    FILE *fp = fopen(path, "r");
    if (!fp) fail_msg("cannot read %s", path);
    char *line = NULL, sig[4096] = "";
    size_t cap = 0;
    int n = 0, start = 0;
    while (getline(&line, &cap, fp) > 0) { /* a line, whatever its length; a last one without '\n' too */
        n++;
        if (line[0] == '{') start = n;
        else if (line[0] == '}' && start) {
            if (n - start + 1 > MAX_FUNC_LINES) {
                char fn[128];
                name_of(sig, fn, sizeof fn);
                add(s, path, fn, n - start + 1, start);
            }
            start = 0;
        } else if (!start && line[0] && !isspace((unsigned char)line[0]) && line[0] != '/' && line[0] != '*' &&
                   line[0] != '#')
            snprintf(sig, sizeof sig, "%s", line);
    }
    free(line);
    fclose(fp);
    if (n > MAX_FILE_LINES) add(s, path, "", n, 0);
}

static int is_source(const char *name)
{
    size_t l = strlen(name);
    return l > 2 && name[l - 2] == '.' && (name[l - 1] == 'c' || name[l - 1] == 'h');
}

/* Every .c and .h below dir (recursively, in no particular order). */
static void scan_dir(struct scan *s, const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) fail_msg("cannot list %s", dir);
    const struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        struct stat st;
        if (lstat(path, &st) != 0) continue;
        if (S_ISDIR(st.st_mode)) scan_dir(s, path);
        else if (S_ISREG(st.st_mode) && is_source(e->d_name)) scan_file(s, path);
    }
    closedir(d);
}

static int is_allowed(const struct finding *f, int used[])
{
    for (int k = 0; k < NALLOWED; k++) {
        int file_entry = allowed[k][1] == NULL;
        if (strcmp(f->path, allowed[k][0]) != 0) continue;
        if ((file_entry && !f->func[0]) || (!file_entry && strcmp(f->func, allowed[k][1]) == 0)) {
            used[k] = 1;
            return 1;
        }
    }
    return 0;
}

static void test_files_and_functions_are_short(void **state)
{
    (void)state;
    static const char *const roots[] = {"src", "render", "include", "tests", "bench"};
    struct scan s = {0};
    for (size_t i = 0; i < sizeof roots / sizeof *roots; i++) scan_dir(&s, roots[i]);
    int used[NALLOWED + 1] = {0}, bad = 0;
    for (int i = 0; i < s.n; i++) {
        const struct finding *f = &s.f[i];
        if (is_allowed(f, used)) continue;
        bad++;
        if (f->func[0])
            print_error("%s:%d: %s: %d lines, more than %d: cut it into functions\n", f->path, f->line, f->func,
                        f->lines, MAX_FUNC_LINES);
        else print_error("%s: %d lines, more than %d: split it by concept\n", f->path, f->lines, MAX_FILE_LINES);
    }
    for (int k = 0; k < NALLOWED; k++)
        if (!used[k]) {
            bad++;
            print_error("%s%s%s is on the allow-list (%s) but within the limits now: take it off\n", allowed[k][0],
                        allowed[k][1] ? ": " : "", allowed[k][1] ? allowed[k][1] : "", allowed[k][2]);
        }
    free(s.f);
    assert_int_equal(bad, 0);
}

/* A file of n lines whose function body (from '{' to '}', both counted) is body lines, after a signature
 * written over two lines, as the tree writes long ones. */
static void write_probe(const char *path, int n, int body)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    int k = 0;
    fprintf(fp, "/* probe */\nstatic int probe_function(int a,\n                          int b)\n");
    k += 3;
    fprintf(fp, "{\n");
    k++;
    for (int i = 0; i < body - 2; i++, k++) fprintf(fp, "    a += b;\n");
    fprintf(fp, "}\n");
    k++;
    for (; k < n; k++) fprintf(fp, "\n");
    fclose(fp);
}

static void test_the_scan_finds_what_passes_the_limits(void **state)
{
    (void)state;
    char dir[64];
    snprintf(dir, sizeof dir, "/tmp/handsim_test_sizes_XXXXXX");
    assert_non_null(mkdtemp(dir));
    char at[128], over[128];
    snprintf(at, sizeof at, "%s/at.c", dir);
    snprintf(over, sizeof over, "%s/over.c", dir);
    write_probe(at, MAX_FILE_LINES, MAX_FUNC_LINES);
    write_probe(over, MAX_FILE_LINES + 1, MAX_FUNC_LINES + 1);
    struct scan s = {0};
    scan_dir(&s, dir);
    assert_int_equal(s.n, 2); /* over.c's function and its length; nothing of at.c */
    int func = s.f[0].func[0] ? 0 : 1, file = 1 - func;
    assert_string_equal(s.f[func].path, over);
    assert_string_equal(s.f[func].func, "probe_function");
    assert_int_equal(s.f[func].lines, MAX_FUNC_LINES + 1);
    assert_int_equal(s.f[func].line, 4);
    assert_string_equal(s.f[file].path, over);
    assert_int_equal(s.f[file].lines, MAX_FILE_LINES + 1);
    free(s.f);
    unlink(at);
    unlink(over);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_files_and_functions_are_short),
        cmocka_unit_test(test_the_scan_finds_what_passes_the_limits),
    };
    return cmocka_run_group_tests_name("sizes", tests, NULL, NULL);
}
