/* test_install.c: a scene copied out of the project still runs (its @include "hand/default.cfg" is found in
 * the data folder), an absolute @include works, a missing one names every place it looked; and
 * `make install` into a temporary prefix gives a binary that finds its data with no repository near it,
 * a man page that renders, a library with its header and pkg-config file that a program builds against
 * and runs with (examples/palmar.c), and `make uninstall` removes what it put there. */
#define _XOPEN_SOURCE 700 /* realpath */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "handsim_run.h"
#include <limits.h>
#include <sys/stat.h>

static char tmp[256];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "install") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static void copy_file(const char *from, const char *to)
{
    size_t n = 0;
    char *text = read_all(from, &n);
    assert_non_null(text);
    write_text_or_fail(to, text);
    free(text);
}

/* Run argv from folder cwd with HANDSIM_DATA unset, stderr into log; the exit status. */
static int run_in(const char *cwd, const char *bin, const char *const *args, const char *log)
{
    char cmd[4096];
    size_t n = (size_t)snprintf(cmd, sizeof cmd, "cd '%s' && env -u HANDSIM_DATA '%s'", cwd, bin);
    for (int i = 0; args[i]; i++) n += (size_t)snprintf(cmd + n, sizeof cmd - n, " '%s'", args[i]);
    snprintf(cmd + n, sizeof cmd - n, " > /dev/null 2> '%s'", log);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

static char *abs_bin(char *buf, size_t n)
{
    char *p = realpath(handsim_bin(), NULL);
    assert_non_null(p);
    snprintf(buf, n, "%s", p);
    free(p);
    return buf;
}

static void test_copied_scene_finds_the_hand(void **state)
{
    (void)state;
    char bin[PATH_MAX], w[512], scene[600], log[600], out[600];
    abs_bin(bin, sizeof bin);
    snprintf(log, sizeof log, "%s/list.log", tmp);
    const char *list[] = {"list", NULL};
    assert_int_equal(handsim_run(list, log, 30), 0);
    snprintf(w, sizeof w, "%s/elsewhere", tmp);
    assert_int_equal(mkdir(w, 0700), 0);
    snprintf(scene, sizeof scene, "%s/copy.cfg", w);
    copy_file("scenes/isometric.cfg", scene); /* @include "hand/default.cfg", which is not beside it */
    snprintf(log, sizeof log, "%s/copy.log", tmp);
    snprintf(out, sizeof out, "%s/copy_out", tmp);
    const char *run[] = {"run", "copy.cfg", "-o", out, "-q", NULL};
    assert_int_equal(run_in(w, bin, run, log), 0);

    /* an absolute @include */
    char root[PATH_MAX], text[PATH_MAX + 200];
    assert_non_null(realpath(".", root));
    snprintf(text, sizeof text, "experiment = \"isometric\";\n@include \"%s/scenes/hand/default.cfg\"\n", root);
    snprintf(scene, sizeof scene, "%s/abs.cfg", w);
    write_text_or_fail(scene, text);
    const char *check[] = {"check", "abs.cfg", NULL};
    assert_int_equal(run_in(w, bin, check, log), 0);

    /* a missing one: file:line, and every place looked */
    snprintf(scene, sizeof scene, "%s/missing.cfg", w);
    write_text_or_fail(scene, "experiment = \"isometric\";\n\n@include \"hand/nowhere.cfg\"\n");
    const char *bad[] = {"check", "missing.cfg", NULL};
    assert_int_equal(run_in(w, bin, bad, log), 2);
    char *msg = read_all(log, NULL);
    assert_non_null(msg);
    char want[PATH_MAX + 64];
    snprintf(want, sizeof want, "%s/scenes/hand/nowhere.cfg", root); /* the data folder's candidate */
    if (!strstr(msg, "missing.cfg:3: @include: cannot open 'hand/nowhere.cfg' (looked for ./hand/nowhere.cfg, ") ||
        !strstr(msg, want))
        fail_msg("unexpected message: %s", msg);
    free(msg);
}

static void test_make_install(void **state)
{
    (void)state;
    char bin[PATH_MAX], prefix[512], cmd[8192], log[600];
    abs_bin(bin, sizeof bin);
    snprintf(prefix, sizeof prefix, "%s/prefix", tmp);
    snprintf(log, sizeof log, "%s/install.log", tmp);
    snprintf(cmd, sizeof cmd, "make -s --no-print-directory install-files PREFIX='%s' INSTALL_BIN='%s' > '%s' 2>&1",
             prefix, bin, log);
    assert_int_equal(system(cmd), 0);
    static const char *const files[] = {"bin/handsim",
                                        "bin/handsim-core",
                                        "share/handsim/scenes/hand/segments.tsv",
                                        "share/handsim/muscles/muscles.tsv",
                                        "share/handsim/scenes/lateral_pinch.cfg",
                                        "share/man/man1/handsim.1",
                                        "share/doc/handsim/docs/model.md",
                                        "include/handsim.h",
                                        "lib/libhandsim.so",
                                        "lib/libhandsim.so.0",
                                        "lib/pkgconfig/handsim.pc"};
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        char p[700];
        snprintf(p, sizeof p, "%s/%s", prefix, files[i]);
        if (access(p, R_OK) != 0) fail_msg("make install did not write %s", p);
    }
    /* the installed binary, from an unrelated folder, on a copied scene: finds share/handsim */
    char w[600], scene[700], ibin[700], out[700];
    snprintf(w, sizeof w, "%s/work", tmp);
    assert_int_equal(mkdir(w, 0700), 0);
    snprintf(scene, sizeof scene, "%s/mine.cfg", w);
    copy_file("scenes/flex_demo.cfg", scene);
    snprintf(ibin, sizeof ibin, "%s/bin/handsim", prefix);
    snprintf(out, sizeof out, "%s/mine_out", tmp);
    const char *run[] = {"run", "mine.cfg", "-o", out, "-q", NULL};
    if (run_in(w, ibin, run, log) != 0) {
        char *msg = read_all(log, NULL);
        fail_msg("installed binary failed: %s", msg ? msg : "");
    }
    snprintf(cmd, sizeof cmd, "%s/results.tsv", out);
    assert_int_equal(access(cmd, R_OK), 0);
    /* from /, by the name `list` prints: scenes/lateral_pinch.cfg is not there, so the data folder's is run,
     * all 12 cases of it (2 patterns x 5 fusion angles, the alternative, the optimized) */
    snprintf(out, sizeof out, "%s/lp_out", tmp);
    const char *lp[] = {"run", "scenes/lateral_pinch.cfg", "-o", out, "-q", NULL};
    if (run_in("/", ibin, lp, log) != 0) {
        char *msg = read_all(log, NULL);
        fail_msg("installed binary, from /, on scenes/lateral_pinch.cfg: %s", msg ? msg : "");
    }
    snprintf(cmd, sizeof cmd, "test $(cut -f2 '%s/results.tsv' | sed 1d | sort -u | wc -l) -eq 12", out);
    assert_int_equal(system(cmd), 0);
    /* every scene name `list` prints checks from / (the names that work) */
    snprintf(cmd, sizeof cmd,
             "cd / && env -u HANDSIM_DATA '%s' list > '%s/list.txt' && n=0 && "
             "for s in $(sed -n 's/^  \\(scenes\\/[^ ]*\\.cfg\\)$/\\1/p' '%s/list.txt'); do "
             "env -u HANDSIM_DATA '%s' check \"$s\" > /dev/null 2>> '%s' || exit 1; n=$((n+1)); done; "
             "test $n -ge 10",
             ibin, tmp, tmp, ibin, log);
    if (system(cmd) != 0) {
        char *msg = read_all(log, NULL);
        fail_msg("a name handsim list prints does not check from /: %s", msg ? msg : "");
    }
    /* a file of that name in the current folder comes first */
    snprintf(cmd, sizeof cmd,
             "mkdir -p '%s/scenes' && printf 'experiment = \"nonesuch\";\\n' > '%s/scenes/lateral_pinch.cfg' && "
             "cd '%s' && ! env -u HANDSIM_DATA '%s' check scenes/lateral_pinch.cfg 2> '%s' && grep -q nonesuch '%s'",
             w, w, w, ibin, log, log);
    assert_int_equal(system(cmd), 0);
    /* the man page renders (man -l; groff's nroff where man is missing) */
    snprintf(cmd, sizeof cmd,
             "(command -v man >/dev/null && MANWIDTH=80 man -l '%s/share/man/man1/handsim.1' || "
             "nroff -man '%s/share/man/man1/handsim.1') 2>/dev/null | grep -q 'EXIT STATUS'",
             prefix, prefix);
    assert_int_equal(system(cmd), 0);
    /* a program built against the installed library through its pkg-config file (examples/palmar.c) runs
     * from an unrelated folder: the library finds share/handsim beside its lib/ folder */
    char pal[700];
    snprintf(pal, sizeof pal, "%s/palmar", w);
    snprintf(cmd, sizeof cmd,
             "PKG_CONFIG_PATH='%s/lib/pkgconfig' && export PKG_CONFIG_PATH && "
             "cc -std=c11 -Wall -Wextra -Werror examples/palmar.c $(pkg-config --cflags --libs handsim) "
             "-o '%s' > '%s' 2>&1",
             prefix, pal, log);
    if (system(cmd) != 0) {
        char *msg = read_all(log, NULL);
        fail_msg("examples/palmar.c did not build against the installed handsim.pc: %s", msg ? msg : "");
    }
    char outtxt[700];
    snprintf(outtxt, sizeof outtxt, "%s/palmar.txt", tmp);
    snprintf(cmd, sizeof cmd, "cd '%s' && env -u HANDSIM_DATA LD_LIBRARY_PATH='%s/lib' ./palmar > '%s' 2> '%s'", w,
             prefix, outtxt, log);
    if (system(cmd) != 0) {
        char *msg = read_all(log, NULL);
        fail_msg("the installed palmar example failed: %s", msg ? msg : "");
    }
    char *said = read_all(outtxt, NULL);
    assert_non_null(said);
    const char *g = strstr(said, "grip ");
    double grip_N = g ? strtod(g + 5, NULL) : 0;
    if (!(grip_N > 0.5) || !strstr(said, "N, held")) fail_msg("the palmar example said: %s", said);
    free(said);
    /* and make uninstall leaves nothing of it */
    snprintf(cmd, sizeof cmd,
             "make -s --no-print-directory uninstall PREFIX='%s' > '%s' 2>&1 && test -z \"$(find '%s' "
             "-mindepth 1 2>/dev/null)\"",
             prefix, log, prefix);
    assert_int_equal(system(cmd), 0);
}

/* make install with a space in DESTDIR and PREFIX: every file lands there (none in the checkout), the tree
 * moved elsewhere still builds examples/palmar.c through its handsim.pc (prefix from pcfiledir) and runs it,
 * and make uninstall removes exactly the manifest's files: a user's folder and file beside them survive, and
 * without a manifest nothing is removed. */
static void test_install_with_spaces_and_manifest(void **state)
{
    (void)state;
    char bin[PATH_MAX], dest[512], moved[512], cmd[16384], log[600];
    abs_bin(bin, sizeof bin);
    snprintf(dest, sizeof dest, "%s/dest dir", tmp);
    snprintf(moved, sizeof moved, "%s/moved tree", tmp);
    snprintf(log, sizeof log, "%s/install2.log", tmp);
    /* a user's own things under the prefix, beside where install writes */
    snprintf(cmd, sizeof cmd,
             "mkdir -p '%s/my prefix/share/handsim-notes' '%s/my prefix/share/doc' && "
             "echo mine > '%s/my prefix/share/handsim-notes/n.txt' && echo mine > '%s/my prefix/share/doc/x.txt'",
             dest, dest, dest, dest);
    assert_int_equal(system(cmd), 0);
    snprintf(
        cmd, sizeof cmd,
        "git status --porcelain --ignored > '%s/before.txt' 2>/dev/null; "
        "make -s --no-print-directory install-files DESTDIR='%s' PREFIX='/my prefix' INSTALL_BIN='%s' > '%s' 2>&1 && "
        "git status --porcelain --ignored > '%s/after.txt' 2>/dev/null; cmp -s '%s/before.txt' '%s/after.txt'",
        tmp, dest, bin, log, tmp, tmp, tmp);
    if (system(cmd) != 0) {
        char *msg = read_all(log, NULL);
        fail_msg("make install with spaces failed or wrote into the checkout: %s", msg ? msg : "");
    }
    snprintf(cmd, sizeof cmd,
             "test -x '%s/my prefix/bin/handsim' && test -f '%s/my prefix/share/handsim/install-manifest.txt' && "
             "grep -qx 'share/handsim/scenes/hand/segments.tsv' '%s/my prefix/share/handsim/install-manifest.txt' && "
             "grep -q '^prefix=${pcfiledir}/../..$' '%s/my prefix/lib/pkgconfig/handsim.pc'",
             dest, dest, dest, dest);
    assert_int_equal(system(cmd), 0);
    /* moved as a whole (to a path without spaces: $(pkg-config ...) is split by the shell at spaces) */
    char plain[512];
    snprintf(plain, sizeof plain, "%s/movedtree", tmp);
    snprintf(
        cmd, sizeof cmd,
        "mv '%s/my prefix' '%s' && export PKG_CONFIG_PATH='%s/lib/pkgconfig' && "
        "test \"$(pkg-config --variable=includedir handsim)\" = '%s/lib/pkgconfig/../../include' && "
        "cc -std=c11 -Wall -Wextra -Werror examples/palmar.c $(pkg-config --cflags --libs handsim) -o '%s/palmar2' "
        "> '%s' 2>&1 && cd / && env -u HANDSIM_DATA LD_LIBRARY_PATH='%s/lib' '%s/palmar2' | grep -q 'N, held'",
        dest, plain, plain, plain, tmp, log, plain, tmp);
    if (system(cmd) != 0) {
        char *msg = read_all(log, NULL);
        fail_msg("the moved install tree did not build and run examples/palmar.c: %s", msg ? msg : "");
    }
    (void)moved;
    /* back under the spaced name, uninstalled there */
    snprintf(cmd, sizeof cmd,
             "mv '%s' '%s/my prefix' && make -s --no-print-directory uninstall DESTDIR='%s' PREFIX='/my prefix' "
             "> '%s' 2>&1",
             plain, dest, dest, log);
    assert_int_equal(system(cmd), 0);
    snprintf(
        cmd, sizeof cmd,
        "cd '%s/my prefix' && test \"$(find . -type f | LC_ALL=C sort | tr '\\n' ' ')\" = "
        "'./share/doc/x.txt ./share/handsim-notes/n.txt ' && test ! -e bin && test ! -e lib && test ! -e share/handsim",
        dest);
    if (system(cmd) != 0) {
        snprintf(cmd, sizeof cmd, "find '%s' >&2", dest);
        (void)!system(cmd);
        fail_msg("make uninstall did not remove exactly the installed files");
    }
    /* no manifest: nothing removed */
    snprintf(cmd, sizeof cmd,
             "make -s --no-print-directory uninstall DESTDIR='%s' PREFIX='/my prefix' > '%s' 2>&1 && "
             "grep -q 'nothing removed' '%s' && test -f '%s/my prefix/share/doc/x.txt'",
             dest, log, log, dest);
    assert_int_equal(system(cmd), 0);
}

/* Every command answers --help with its own usage (not the global one), exit 0. */
static void test_command_help(void **state)
{
    (void)state;
    static const char *const cmds[] = {"run", "render", "pose", "check", "list", "sweep", "fit-passive", "export"};
    for (size_t i = 0; i < sizeof cmds / sizeof *cmds; i++) {
        char cmd[1024], want[64], out[600];
        snprintf(out, sizeof out, "%s/help.txt", tmp);
        snprintf(cmd, sizeof cmd, "'%s' %s --help > '%s' 2>&1", handsim_bin(), cmds[i], out);
        assert_int_equal(system(cmd), 0);
        char *text = read_all(out, NULL);
        assert_non_null(text);
        snprintf(want, sizeof want, "usage: handsim %s", cmds[i]);
        if (strncmp(text, want, strlen(want)) != 0) fail_msg("%s --help printed: %.200s", cmds[i], text);
        free(text);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_command_help),
        cmocka_unit_test(test_copied_scene_finds_the_hand),
        cmocka_unit_test(test_make_install),
        cmocka_unit_test(test_install_with_spaces_and_manifest),
    };
    return cmocka_run_group_tests_name("install", tests, setup, teardown);
}
