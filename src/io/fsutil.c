/* fsutil.c: mkdir -p and rm -r, a whole file read, HTML text (see fsutil.h). */
#include "fsutil.h"
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

static int failed_at(const char *path, char *failed, size_t n)
{
    int e = errno;
    if (failed && n) snprintf(failed, n, "%s", path);
    errno = e;
    return -1;
}

/* one folder: made, or already a folder */
static int make_one(const char *p, char *failed, size_t n)
{
    if (mkdir(p, 0777) != 0 && errno != EEXIST) return failed_at(p, failed, n);
    struct stat st;
    if (stat(p, &st) != 0) return failed_at(p, failed, n);
    if (!S_ISDIR(st.st_mode)) {
        errno = ENOTDIR;
        return failed_at(p, failed, n);
    }
    return 0;
}

int fs_mkdir_p(const char *path, int parents_only, char *failed, size_t n)
{
    char p[PATH_MAX];
    if (snprintf(p, sizeof p, "%s", path) >= (int)sizeof p) {
        errno = ENAMETOOLONG;
        return failed_at(path, failed, n);
    }
    for (char *c = p + 1; *c; c++) {
        if (*c != '/' || c[-1] == '/') continue;
        *c = '\0';
        int r = make_one(p, failed, n);
        *c = '/';
        if (r) return r;
    }
    return parents_only ? 0 : make_one(p, failed, n);
}

int fs_remove_tree(const char *path, char *failed, size_t n)
{
    struct stat st;
    if (lstat(path, &st) != 0) return errno == ENOENT ? 0 : failed_at(path, failed, n);
    if (!S_ISDIR(st.st_mode)) return unlink(path) == 0 || errno == ENOENT ? 0 : failed_at(path, failed, n);
    DIR *d = opendir(path);
    if (!d) return failed_at(path, failed, n);
    int rc = 0, first_errno = 0;
    for (const struct dirent *e; (e = readdir(d)) != NULL;) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        char sub[PATH_MAX];
        if (snprintf(sub, sizeof sub, "%s/%s", path, e->d_name) >= (int)sizeof sub) {
            if (!rc) {
                errno = first_errno = ENAMETOOLONG;
                failed_at(sub, failed, n);
            }
            rc = -1;
            continue;
        }
        if (fs_remove_tree(sub, rc ? NULL : failed, rc ? 0 : n) != 0) {
            if (!rc) first_errno = errno;
            rc = -1;
        }
    }
    closedir(d);
    if (rmdir(path) != 0 && !rc) {
        first_errno = errno;
        failed_at(path, failed, n);
        rc = -1;
    }
    if (rc) errno = first_errno;
    return rc;
}

unsigned fs_umask(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    unsigned m = 0;
    int found = 0;
    while (f && !found && fgets(line, sizeof line, f))
        if (strncmp(line, "Umask:", 6) == 0) found = sscanf(line + 6, "%o", &m) == 1;
    if (f) fclose(f);
    if (!found) {
        mode_t old = umask(022);
        umask(old);
        m = (unsigned)old;
    }
    return m & 0777;
}

/* mkdtemp's job (path ends in XXXXXX, replaced by a name that did not exist), but with mode 0777:
 * the kernel takes the umask away, as for every other folder the user makes. 0, or -1 with errno. */
int fs_mkdtemp(char *path)
{
    static const char set[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    size_t len = strlen(path);
    if (len < 6 || strcmp(path + len - 6, "XXXXXX") != 0) {
        errno = EINVAL;
        return -1;
    }
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t x = (uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 20) ^ ((uint64_t)getpid() << 40);
    int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
        uint64_t r;
        if (read(fd, &r, sizeof r) == (ssize_t)sizeof r) x ^= r;
        close(fd);
    }
    for (int tries = 0; tries < 1000; tries++) {
        x = x * 6364136223846793005ULL + 1442695040888963407ULL; /* Knuth's MMIX LCG: a new name per try */
        uint64_t y = x >> 16;
        for (int i = 0; i < 6; i++, y /= 62) path[len - 6 + (size_t)i] = set[y % 62];
        if (mkdir(path, 0777) == 0) return 0;
        if (errno != EEXIST) return -1;
    }
    errno = EEXIST;
    return -1;
}

/* The whole file, NUL-terminated (NULL when unreadable, and when a read fails). */
char *fs_read_whole_file(const char *path, size_t *len) { return fs_read_file_upto(path, SIZE_MAX, len); }

char *fs_read_file_upto(const char *path, size_t max_bytes, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (n > max_bytes) {
            free(buf);
            buf = NULL;
            errno = EFBIG;
            break;
        }
        if (n + 2048 > cap) {
            char *nb = realloc(buf, cap *= 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) break;
    }
    if (ferror(f)) {
        free(buf);
        buf = NULL;
    } /* a read error is no file, never a truncated one */
    fclose(f);
    if (!buf) return NULL;
    buf[n] = '\0';
    if (len) *len = n;
    return buf;
}

/* < > & " as character references, every other byte as it is */
void fs_put_html_escaped(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '<') fputs("&lt;", f);
        else if (*s == '>') fputs("&gt;", f);
        else if (*s == '&') fputs("&amp;", f);
        else if (*s == '"') fputs("&quot;", f);
        else fputc(*s, f);
    }
}
