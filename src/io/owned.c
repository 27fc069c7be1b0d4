/* owned.c: the records of what handsim wrote into a folder, and the check that a folder holds
 * nothing else (owned.h). */
#include "owned.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- checksums ---------------------------------------------------------------------------------- */

/* FNV-1a 64 (Fowler, Noll, Vo): h = (h xor byte) * 0x100000001b3, from 0xcbf29ce484222325. */
int own_file_sum(const char *path, uint64_t *sum, long long *size)
{
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return -1;
    uint64_t h = 0xcbf29ce484222325ULL;
    long long n = 0;
    unsigned char buf[65536];
    ssize_t got;
    while ((got = read(fd, buf, sizeof buf)) > 0) {
        for (ssize_t i = 0; i < got; i++) h = (h ^ buf[i]) * 0x100000001b3ULL;
        n += got;
    }
    int e = errno;
    close(fd);
    if (got < 0) {
        errno = e;
        return -1;
    }
    *sum = h;
    *size = n;
    return 0;
}

/* ---- reading a stamp ------------------------------------------------------------------------------ */

enum kind { K_FILE, K_DIR, K_LINK, K_ANY, K_RUN, K_SWEEP };
static const char *const kind_name[] = {"file", "dir", "link", "any", "run", "sweep"};

struct rec {
    const char *path; /* into the stamp's text */
    enum kind kind;
    long long size;
    uint64_t sum;
    size_t order; /* line order: the last record of a path wins */
};

struct recs {
    struct rec *r;
    size_t n;
};

static int rec_cmp(const void *a, const void *b)
{
    const struct rec *x = a, *y = b;
    int c = strcmp(x->path, y->path);
    return c ? c : (x->order < y->order ? -1 : x->order > y->order);
}

/* Parse the record lines of text (modified: tabs and line ends become NULs). -1: out of memory. */
static int parse(char *text, struct recs *rs)
{
    size_t cap = 0;
    rs->r = NULL;
    rs->n = 0;
    for (char *line = text; line && *line;) {
        char *eol = strchr(line, '\n');
        if (eol) *eol = '\0';
        char *f[4];
        int nf = 0;
        for (char *c = line; nf < 4;) {
            f[nf++] = c;
            char *tab = nf < 4 ? strchr(c, '\t') : NULL;
            if (!tab) break;
            *tab = '\0';
            c = tab + 1;
        }
        int k = -1;
        for (int i = 0; nf == 4 && i < 6; i++)
            if (strcmp(f[0], kind_name[i]) == 0) k = i;
        if (k >= 0 && f[3][0]) {
            if (rs->n == cap) {
                cap = cap ? 2 * cap : 64;
                struct rec *p = realloc(rs->r, cap * sizeof *p);
                if (!p) return -1;
                rs->r = p;
            }
            struct rec *r = &rs->r[rs->n];
            r->path = f[3];
            r->kind = (enum kind)k;
            r->size = k == K_FILE ? strtoll(f[1], NULL, 10) : -1;
            r->sum = k == K_FILE ? strtoull(f[2], NULL, 16) : 0;
            r->order = rs->n++;
        }
        line = eol ? eol + 1 : NULL;
    }
    if (rs->n) qsort(rs->r, rs->n, sizeof *rs->r, rec_cmp);
    return 0;
}

/* The last record of path, or NULL. */
static const struct rec *find(const struct recs *rs, const char *path)
{
    size_t lo = 0, hi = rs->n;
    while (lo < hi) { /* the first record whose path is above path */
        size_t mid = (lo + hi) / 2;
        if (strcmp(rs->r[mid].path, path) <= 0) lo = mid + 1;
        else hi = mid;
    }
    return lo > 0 && strcmp(rs->r[lo - 1].path, path) == 0 ? &rs->r[lo - 1] : NULL;
}

/* Is name a publication's temporary folder beside a recorded run (publish.c: DIR.staging-*, DIR.old-*)? */
static int beside_run(const struct recs *rs, const char *rel)
{
    const char *m = strstr(rel, ".staging-");
    if (!m) m = strstr(rel, ".old-");
    while (m) {
        char base[4096];
        size_t n = (size_t)(m - rel);
        if (n < sizeof base) {
            memcpy(base, rel, n);
            base[n] = '\0';
            const struct rec *r = find(rs, base);
            if (r && r->kind == K_RUN) return 1;
        }
        const char *next = strstr(m + 1, ".staging-");
        m = next ? next : strstr(m + 1, ".old-");
    }
    return 0;
}

/* ---- the check ------------------------------------------------------------------------------------- */

struct walk {
    const char *top;   /* the folder checked */
    const char *stamp; /* its stamp's name (skipped at the top) */
    const struct recs *rs;
    char *foreign, *why;
    size_t n, wn;
    unsigned flags;
};

static int say(struct walk *w, const char *rel, const char *why)
{
    snprintf(w->foreign, w->n, "%s", rel);
    snprintf(w->why, w->wn, "%s", why);
    return 1;
}

static int no_dots(const struct dirent *e) { return strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0; }

static int check_entry(struct walk *w, const char *rel);

static int is_regular(const char *top, const char *rel)
{
    char path[8200];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", top, rel);
    return lstat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* Every entry of the folder rel ("" the top), in name order. */
static int check_folder(struct walk *w, const char *rel)
{
    char path[4096];
    snprintf(path, sizeof path, "%s%s%s", w->top, rel[0] ? "/" : "", rel);
    struct dirent **list = NULL;
    int n = scandir(path, &list, no_dots, alphasort);
    if (n < 0) return -1;
    int rc = 0;
    for (int i = 0; i < n; i++) {
        char sub[4096];
        if (!rc && snprintf(sub, sizeof sub, "%s%s%s", rel, rel[0] ? "/" : "", list[i]->d_name) < (int)sizeof sub &&
            !(rel[0] == '\0' && strcmp(list[i]->d_name, w->stamp) == 0 && is_regular(w->top, sub)))
            rc = check_entry(
                w, sub); /* (the stamp itself: only when it is a plain file, not a folder or link of that name) */
        free(list[i]);
    }
    free(list);
    return rc;
}

static int check_entry(struct walk *w, const char *rel)
{
    char path[4096];
    if (snprintf(path, sizeof path, "%s/%s", w->top, rel) >= (int)sizeof path)
        return say(w, rel, "its path is too long to check");
    struct stat st;
    if (lstat(path, &st) != 0) return errno == ENOENT ? 0 : -1; /* gone meanwhile: nothing to lose */
    const struct rec *r = find(w->rs, rel);
    if (!r) return beside_run(w->rs, rel) ? 0 : say(w, rel, "handsim did not write it");
    if (r->kind == K_ANY) return 0;
    if (S_ISDIR(st.st_mode)) {
        if (r->kind == K_RUN || r->kind == K_SWEEP) {
            if (w->flags & OWN_SHALLOW) return 0;
            char f[4096], y[512];
            int c = own_check(path, r->kind == K_RUN ? OWN_RUN_STAMP : OWN_SWEEP_STAMP, f, sizeof f, y, sizeof y);
            if (c == 1) {
                char sub[8200];
                if (snprintf(sub, sizeof sub, "%s/%s", rel, f) >= (int)sizeof sub) sub[sizeof sub - 1] = '\0';
                return say(w, sub, y);
            }
            return c;
        }
        return r->kind == K_DIR ? check_folder(w, rel) : say(w, rel, "a folder where handsim wrote something else");
    }
    if (S_ISLNK(st.st_mode)) return r->kind == K_LINK ? 0 : say(w, rel, "a link where handsim wrote something else");
    if (!S_ISREG(st.st_mode) || r->kind != K_FILE) return say(w, rel, "not what handsim wrote there");
    uint64_t sum;
    long long size;
    if (own_file_sum(path, &sum, &size) != 0) return -1;
    return size == r->size && sum == r->sum ? 0 : say(w, rel, "changed since handsim wrote it");
}

int own_check(const char *dir, const char *stamp, char *foreign, size_t n, char *why, size_t wn)
{
    return own_check_flags(dir, stamp, 0, foreign, n, why, wn);
}

int own_check_flags(const char *dir, const char *stamp, unsigned flags, char *foreign, size_t n, char *why, size_t wn)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, stamp);
    struct recs rs = {NULL, 0};
    char *text = NULL;
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    struct stat st;
    if (fd >= 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size < (1LL << 30) &&
        (text = malloc((size_t)st.st_size + 1)) != NULL) {
        size_t got = 0;
        ssize_t r;
        while (got < (size_t)st.st_size && (r = read(fd, text + got, (size_t)st.st_size - got)) > 0) got += (size_t)r;
        text[got] = '\0';
    }
    if (fd >= 0) close(fd);
    if (text && parse(text, &rs) != 0) {
        free(rs.r);
        free(text);
        errno = ENOMEM;
        return -1;
    }
    struct walk w = {dir, stamp, &rs, foreign, why, n, wn, flags};
    int rc = check_folder(&w, "");
    if (rc == 1 && !text) snprintf(why, wn, "the folder has no %s stamp: handsim did not make it", stamp);
    else if (rc == 1 && rs.n == 0)
        snprintf(why, wn, "its %s stamp lists no files (a handsim older than the file list wrote it)", stamp);
    free(rs.r);
    free(text);
    return rc;
}

/* ---- writing records ------------------------------------------------------------------------------ */

static int put(FILE *f, const char *kind, long long size, uint64_t sum, const char *rel)
{
    if (strcmp(kind, "file") == 0)
        return fprintf(f, "file\t%lld\t%016llx\t%s\n", size, (unsigned long long)sum, rel) < 0 ? -1 : 0;
    return fprintf(f, "%s\t-\t-\t%s\n", kind, rel) < 0 ? -1 : 0;
}

static int record_folder(FILE *f, const char *root, const char *rel, const char *const *skip)
{
    char path[4096];
    snprintf(path, sizeof path, "%s%s%s", root, rel[0] ? "/" : "", rel);
    struct dirent **list = NULL;
    int n = scandir(path, &list, no_dots, alphasort);
    if (n < 0) return -1;
    int rc = 0;
    for (int i = 0; i < n; i++) {
        char sub[4096], full[8200];
        int skipped = 0;
        snprintf(sub, sizeof sub, "%s%s%s", rel, rel[0] ? "/" : "", list[i]->d_name);
        for (int k = 0; skip && skip[k]; k++) skipped |= strcmp(skip[k], sub) == 0;
        snprintf(full, sizeof full, "%s/%s", root, sub);
        struct stat st;
        if (!rc && !skipped && lstat(full, &st) == 0) {
            if (S_ISDIR(st.st_mode)) rc = put(f, "dir", 0, 0, sub) || record_folder(f, root, sub, skip);
            else if (S_ISLNK(st.st_mode)) rc = put(f, "link", 0, 0, sub);
            else {
                uint64_t sum;
                long long size;
                rc = own_file_sum(full, &sum, &size) || put(f, "file", size, sum, sub);
            }
        }
        free(list[i]);
    }
    free(list);
    return rc ? -1 : 0;
}

int own_record_tree(FILE *f, const char *root, const char *const *skip) { return record_folder(f, root, "", skip); }

/* ---- a growing stamp -------------------------------------------------------------------------------- */

int own_ledger_open(struct own_ledger *l, const char *root, const char *stamp, const char *heading)
{
    l->fd = -1;
    snprintf(l->root, sizeof l->root, "%s", root);
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", root, stamp);
    int fd = open(path, O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) return -1;
    struct stat st;
    if (flock(fd, LOCK_EX) == 0 && fstat(fd, &st) == 0 && st.st_size == 0 && heading)
        (void)!write(fd, heading, strlen(heading));
    flock(fd, LOCK_UN);
    l->fd = fd;
    return 0;
}

void own_ledger_close(struct own_ledger *l)
{
    if (l->fd >= 0) close(l->fd);
    l->fd = -1;
}

int own_note(const struct own_ledger *l, const char *kind, const char *path)
{
    if (!l || l->fd < 0) return 0;
    size_t n = strlen(l->root);
    if (strncmp(path, l->root, n) != 0 || path[n] != '/' || !path[n + 1]) return 0;
    const char *rel = path + n + 1;
    char line[4400];
    int len;
    if (strcmp(kind, "file") == 0) {
        uint64_t sum;
        long long size;
        if (own_file_sum(path, &sum, &size) != 0) return -1;
        len = snprintf(line, sizeof line, "file\t%lld\t%016llx\t%s\n", size, (unsigned long long)sum, rel);
    } else len = snprintf(line, sizeof line, "%s\t-\t-\t%s\n", kind, rel);
    if (len < 0 || len >= (int)sizeof line) {
        errno = ENAMETOOLONG;
        return -1;
    }
    /* one write per record, under the lock: Slurm tasks of one sweep append side by side */
    flock(l->fd, LOCK_EX);
    ssize_t w = write(l->fd, line, (size_t)len);
    flock(l->fd, LOCK_UN);
    return w == len ? 0 : -1;
}

int own_note_tree(const struct own_ledger *l, const char *path)
{
    if (!l || l->fd < 0) return 0;
    struct stat st;
    if (lstat(path, &st) != 0) return -1;
    if (S_ISLNK(st.st_mode)) return own_note(l, "link", path);
    if (!S_ISDIR(st.st_mode)) return own_note(l, "file", path);
    if (own_note(l, "dir", path)) return -1;
    struct dirent **list = NULL;
    int n = scandir(path, &list, no_dots, alphasort);
    if (n < 0) return -1;
    int rc = 0;
    for (int i = 0; i < n; i++) {
        char sub[4200];
        if (!rc && snprintf(sub, sizeof sub, "%s/%s", path, list[i]->d_name) < (int)sizeof sub)
            rc = own_note_tree(l, sub);
        free(list[i]);
    }
    free(list);
    return rc;
}

int own_write(const struct own_ledger *l, const char *path, const char *text, size_t len)
{
    char tmp[4200];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        errno = ENAMETOOLONG;
        return -1;
    }
    if (own_note(l, "any", tmp) != 0) return -1;
    FILE *f = fopen(tmp, "wb");
    if (!f) return -1;
    int ok = fwrite(text, 1, len, f) == len;
    ok &= fclose(f) == 0;
    if (!ok || own_rename(l, tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        errno = e;
        return -1;
    }
    return 0;
}

int own_rename(const struct own_ledger *l, const char *from, const char *to)
{
    /* "any" before the rename: a sibling Slurm task that checks the folder between the rename and the
     * file record below sees an entry already recorded, never one that handsim did not write */
    if (own_note(l, "any", to) != 0) return -1;
    if (rename(from, to) != 0) return -1;
    return own_note(l, "file", to);
}
