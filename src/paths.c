/* paths.c: the data folder (see paths.h). */
#include "paths.h"
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void hs_data_dir(char *out, size_t n)
{
    const char *env = getenv("HANDSIM_DATA");
    if (env && env[0]) { snprintf(out, n, "%s", env); return; }
    char exe[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len > 0) {
        exe[len] = '\0';
        for (int up = 0; up < 2; up++) {      /* .../build/handsim -> the repository root */
            char *slash = strrchr(exe, '/');
            if (!slash) break;
            *slash = '\0';
        }
        char probe[PATH_MAX + 32];
        snprintf(probe, sizeof probe, "%s/scenes/hand/segments.tsv", exe);
        if (access(probe, R_OK) == 0) { snprintf(out, n, "%s", exe); return; }
    }
    snprintf(out, n, ".");
}
