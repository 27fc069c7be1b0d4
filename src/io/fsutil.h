/* fsutil.h: the file and folder operations every writer needs, in one place (the run's publication,
 * the sweeps, handsim render and plan, the reports): mkdir -p and rm -r, neither of which follows a
 * symbolic link it meets inside a tree (a link is removed, never its target); a whole file read; text
 * written into an HTML page. */
#ifndef HANDSIM_FSUTIL_H
#define HANDSIM_FSUTIL_H

#include <stddef.h>
#include <stdio.h>

/* mkdir -p of path's parents (parents_only) or of path and its parents. 0, or -1 with errno set and
 * the prefix that failed in failed[n] (may be NULL); an existing prefix that is not a folder is
 * ENOTDIR. */
int fs_mkdir_p(const char *path, int parents_only, char *failed, size_t n);

/* rm -r path: absent is fine. 0, or -1 with errno set and the first path that could not be removed
 * in failed[n] (may be NULL); it goes on with the rest. */
int fs_remove_tree(const char *path, char *failed, size_t n);

/* mkdtemp (path ends in XXXXXX, replaced by a name that did not exist), but the folder's mode is 0777
 * less the umask, as for every other folder the user makes (mkdtemp's 0700 shuts colleagues out of a
 * published folder). 0, or -1 with errno. */
int fs_mkdtemp(char *path);

/* The process's umask, read without changing it (Linux's /proc/self/status; else umask(2) set and put
 * back, which is not thread-safe). For chmod of a file that should be as open as the umask allows. */
unsigned fs_umask(void);

/* The whole file at path, NUL-terminated, its length in *len (len may be NULL); NULL when it cannot be
 * opened or a read fails (never a truncated text). Caller frees. */
char *fs_read_whole_file(const char *path, size_t *len);

/* The same, refusing a file of more than max_bytes (NULL, errno EFBIG): a scene and its includes are
 * held whole in memory, so a path that names a huge file by mistake fails instead of filling it. */
char *fs_read_file_upto(const char *path, size_t max_bytes, size_t *len);

/* s into f as HTML text: < > & and " escaped (the sweep's view.html, the reports' HTML pages). */
void fs_put_html_escaped(FILE *f, const char *s);

#endif
