/* paths.c: the data folder (see paths.h). */
#include "paths.h"
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* 1 when dir holds the hand tables (the mark of a data folder). */
static int holds_data(const char *dir)
{
    char probe[PATH_MAX + 64];
    snprintf(probe, sizeof probe, "%s/scenes/hand/segments.tsv", dir);
    return access(probe, R_OK) == 0;
}

int hs_self_exe(char *out, size_t n)
{
    ssize_t len = n > 1 ? readlink("/proc/self/exe", out, n - 1) : -1;
    if (len <= 0 || (size_t)len >= n - 1) {
        if (n) out[0] = '\0';
        return -1;
    }
    out[len] = '\0';
    return 0;
}

void hs_data_dir(char *out, size_t n)
{
    const char *env = getenv("HANDSIM_DATA");
    if (env && env[0]) {
        snprintf(out, n, "%s", env);
        return;
    }
    char exe[PATH_MAX];
    if (hs_self_exe(exe, sizeof exe) == 0) {
        /* the folder of the binary's folder: .../build/handsim -> the repository root, and
         * PREFIX/bin/handsim -> PREFIX, whose share/handsim `make install` fills (so an installed
         * tree can be moved as a whole) */
        for (int up = 0; up < 2; up++) {
            char *slash = strrchr(exe, '/');
            if (!slash) break;
            *slash = '\0';
        }
        if (holds_data(exe)) {
            snprintf(out, n, "%s", exe);
            return;
        }
        char share[PATH_MAX + 16];
        snprintf(share, sizeof share, "%s/share/handsim", exe);
        if (holds_data(share)) {
            snprintf(out, n, "%s", share);
            return;
        }
    }
    snprintf(out, n, ".");
}

int hs_find_data_file(const char *name, char *out, size_t n)
{
    if (!name || (size_t)snprintf(out, n, "%s", name) >= n) return -1;
    if (name[0] == '\0' || name[0] == '/' || access(name, F_OK) == 0) return 0;
    char data[PATH_MAX], cand[2 * PATH_MAX + 2];
    hs_data_dir(data, sizeof data);
    snprintf(cand, sizeof cand, "%s/%s", data, name);
    if (access(cand, F_OK) != 0) return 0;
    if ((size_t)snprintf(out, n, "%s", cand) >= n) {
        snprintf(out, n, "%s", name);
        return -1;
    }
    return 0;
}
