/* owned.h: which files of a folder handsim wrote (docs/outputs.md, "Which folders handsim replaces").
 *
 * Every folder handsim writes holds a stamp: a text file (.handsim for a run or plan, .handsim-sweep
 * for a sweep, .handsim-plan for a plan's Slurm units) whose record lines list every entry that
 * handsim put there, one per line, tab-separated, the path last:
 *
 *   file  SIZE  FNV1A64  PATH     a regular file, its size in bytes and the FNV-1a 64 checksum of its
 *                                 content (hexadecimal) when it was written
 *   dir   -     -        PATH     a folder
 *   link  -     -        PATH     a symbolic link (its target is never followed)
 *   any   -     -        PATH     a file a handsim process writes whose content is not recorded: a
 *                                 partial write (PATH.tmp before its rename), a child's stderr, a log
 *                                 that Slurm writes where the generated script told it to
 *   run   -     -        PATH     a run folder inside (it has its own .handsim stamp), together with its
 *                                 publication's PATH.staging-* and PATH.old-* folders beside it
 *   sweep -     -        PATH     a sweep folder inside (its own .handsim-sweep stamp)
 *
 * Other lines (the stamp's heading and its own fields) are not records. A PATH recorded twice takes
 * its last record (a sweep's stamp grows as it works). A folder may be replaced or written into by
 * handsim only when every entry in it is recorded, and every recorded file still has its size and
 * checksum: then nothing in it is somebody else's, not even a file of handsim's that a user edited
 * since. A copy of such a folder (stamp included) passes as long as nothing was added or changed; a
 * file added to the copy is named as foreign. Why a checksum and not only the size: an edit that
 * keeps the length (a changed digit in a table, a rewritten note of the same length) must still
 * count as the user's. FNV-1a is enough: the question is "did this change", not "is this forged". */
#ifndef HANDSIM_OWNED_H
#define HANDSIM_OWNED_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define OWN_RUN_STAMP ".handsim"
#define OWN_SWEEP_STAMP ".handsim-sweep"
#define OWN_PLAN_STAMP ".handsim-plan"

/* Is every entry of dir (recursively, links not followed) recorded in dir/stamp, unchanged? 0 yes;
 * 1 no: the first foreign entry in name order (its path relative to dir) in foreign[n] and why in
 * why[wn]; -1 dir or the stamp could not be read (errno set; a missing stamp is 1 naming dir's first
 * entry, or 0 for an empty folder). */
int own_check(const char *dir, const char *stamp, char *foreign, size_t n, char *why, size_t wn);

/* The same; with OWN_SHALLOW a recorded run or sweep folder inside is taken as it is, unchecked (for a
 * caller that only reads it and replaces nothing in it: a sweep's --collect). */
#define OWN_SHALLOW 1u
int own_check_flags(const char *dir, const char *stamp, unsigned flags, char *foreign, size_t n, char *why, size_t wn);

/* FNV-1a 64 of a regular file's content (not following a link) and its size; 0, or -1 with errno. */
int own_file_sum(const char *path, uint64_t *sum, long long *size);

/* Write the records of everything under root (recursively) to f, paths relative to root, skipping
 * the relative paths in skip[] (NULL-terminated; may be NULL). 0, or -1 with errno. */
int own_record_tree(FILE *f, const char *root, const char *const *skip);

/* A stamp that grows while handsim works in its folder (a sweep, a plan's Slurm units). */
struct own_ledger {
    int fd;          /* the stamp, opened for appending; -1: none (nothing is recorded) */
    char root[4096]; /* the folder it describes, as the paths passed below begin */
};
/* Open root/stamp for appending (created with heading when absent). 0, or -1 with errno. */
int own_ledger_open(struct own_ledger *l, const char *root, const char *stamp, const char *heading);
void own_ledger_close(struct own_ledger *l);
/* Record path (absolute or relative, beginning with l->root) as kind ("dir", "link", "any", "run",
 * "sweep"), or as "file" with its current size and checksum. A path outside root is ignored.
 * 0, or -1 with errno. */
int own_note(const struct own_ledger *l, const char *kind, const char *path);
/* Record path and, when it is a folder, everything under it (as own_record_tree would). */
int own_note_tree(const struct own_ledger *l, const char *path);
/* Write text to path through path.tmp and a rename (recorded as any first, then as a file). */
int own_write(const struct own_ledger *l, const char *path, const char *text, size_t len);
/* Rename the file from over to: to is recorded as any before the rename and as a file after it (from
 * stays where it is when the rename fails). Every entry is recorded before it appears, so a process of the
 * same sweep checking the folder meanwhile (Slurm tasks side by side) never finds it unrecorded.
 * 0, or -1 with errno. */
int own_rename(const struct own_ledger *l, const char *from, const char *to);

#endif
