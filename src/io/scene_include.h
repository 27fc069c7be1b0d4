/* scene_include.h: a scene file with its @includes expanded, and where each line came from.
 *
 * libconfig 1.5 opens an @include only relative to one folder, and prefixes even an absolute path with
 * it. A scene copied out of the project must still find the shared hand (@include "hand/default.cfg"), so
 * handsim expands the includes itself and hands libconfig the whole text. Each @include "NAME" is
 * looked for, in order:
 *   1. NAME itself when it is absolute;
 *   2. the top scene file's folder (what libconfig itself did, so every existing scene reads the same);
 *   3. the folder of the file that holds the @include, when that is another folder;
 *   4. DATA/scenes, DATA being the data folder (HANDSIM_DATA, or the installed or repository one).
 * An @include inside a block comment is no include. The line map turns a line of the expanded text back
 * into its file and line, so every error still names the file and line the user wrote. */
#ifndef HANDSIM_SCENE_INCLUDE_H
#define HANDSIM_SCENE_INCLUDE_H

#include "error.h"
#include <stddef.h>

struct scene_text {
    char *text; /* the expanded text, NUL-terminated */
    size_t len, cap;
    int nseg, segcap;
    struct scene_seg {
        int start; /* first line (1-based) of the expanded text in this segment */
        int line0; /* the line of file[file] it is */
        int file;
    } * seg;
    int nfiles;
    char **files; /* [nfiles] the files read, top scene first (owned) */
};

/* Expand the scene at path (text: its contents when already in memory, NULL to read the file; len its
 * length). data_dir may be NULL or empty (no step 4). Returns HS_OK, or HS_EINPUT naming the file and
 * line of the @include that failed, with every place it looked. */
int scene_expand(const char *path, const char *text, size_t len, const char *data_dir, struct scene_text *out,
                 struct hs_error *err);
void scene_text_free(struct scene_text *t); /* accepts a zeroed or freed one */
/* A file's whole text, NUL-terminated, its length in *len (malloc'd; NULL when it cannot be read). */
char *scene_read_file(const char *path, size_t *len);

/* The file and line that line `line` of the expanded text came from (line <= 0: the top file, 0). */
void scene_text_where(const struct scene_text *t, int line, const char **file, int *file_line);

/* libconfig's "mismatched element type in array" names neither the key nor the fix: [0.0, 40, 40, 0.0]
 * mixes integers and floats. In the expanded text, the array opened last by the end of line `line` (the
 * element that broke it is there), the key before its '[' into key[nkey] and the fix for its first whole
 * number into fix[nfix] ("... write 40.0 for 40 ..."). 0 when found, -1 otherwise. */
int scene_mixed_array_hint(const char *text, int line, char *key, size_t nkey, char *fix, size_t nfix);

#endif
