/* handles.c: the registry of live handles (handles.h), an open-addressing hash set of pointers
 * under one mutex. Deleted slots become tombstones (kind 0, key kept non-NULL) so that probes pass
 * over them; the table is rebuilt at twice the live count when live + tombstones pass 3/4. */
#include "handles.h"
#include <stdint.h>
#include <stdlib.h>
#include <threads.h>

struct slot {
    const void *p;
    int kind;
}; /* p NULL: empty; kind 0 with p set: deleted */

static struct slot *table;
static size_t cap, used, live; /* slots, slots ever filled since the last rebuild, live handles */
static mtx_t lock;
static once_flag once = ONCE_FLAG_INIT;
static void init(void) { mtx_init(&lock, mtx_plain); }

static size_t hash(const void *p)
{
    uint64_t x = (uint64_t)(uintptr_t)p; /* splitmix64's finaliser: malloc's addresses differ in few bits */
    x ^= x >> 30, x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27, x *= 0x94d049bb133111ebULL;
    return (size_t)(x ^ (x >> 31));
}

/* The slot holding p, or the first free one of its probe sequence (cap is a power of two). */
static struct slot *find(const void *p)
{
    struct slot *tomb = NULL;
    for (size_t i = hash(p) & (cap - 1);; i = (i + 1) & (cap - 1)) {
        struct slot *s = &table[i];
        if (s->p == p) return s;
        if (!s->p) return tomb ? tomb : s;
        if (!s->kind && !tomb) tomb = s;
    }
}

static int grow(void)
{
    size_t ncap = 64;
    while (ncap < 4 * (live + 1)) ncap *= 2;
    struct slot *old = table, *fresh = calloc(ncap, sizeof *fresh);
    if (!fresh) return -1;
    size_t ocap = cap;
    table = fresh, cap = ncap, used = live;
    for (size_t i = 0; i < ocap; i++)
        if (old[i].p && old[i].kind) *find(old[i].p) = old[i];
    free(old);
    return 0;
}

int handle_add(const void *p, enum handle_kind kind)
{
    if (!p) return -1;
    call_once(&once, init);
    mtx_lock(&lock);
    int r = 0;
    if (4 * (used + 1) > 3 * cap) r = grow();
    if (!r) {
        struct slot *s = find(p);
        if (!s->p) used++;
        if (!(s->p == p && s->kind)) live++;
        s->p = p, s->kind = (int)kind;
    }
    mtx_unlock(&lock);
    return r;
}

int handle_live(const void *p, enum handle_kind kind)
{
    if (!p) return 0;
    call_once(&once, init);
    mtx_lock(&lock);
    int r = cap && find(p)->p == p && find(p)->kind == (int)kind;
    mtx_unlock(&lock);
    return r;
}

int handle_remove(const void *p, enum handle_kind kind)
{
    if (!p) return 0;
    call_once(&once, init);
    mtx_lock(&lock);
    int r = 0;
    if (cap) {
        struct slot *s = find(p);
        if (s->p == p && s->kind == (int)kind) s->kind = 0, live--, r = 1;
    }
    mtx_unlock(&lock);
    return r;
}
