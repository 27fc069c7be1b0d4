/* error.h: the one error record every loader and run fills. Only main() prints it and exits.
 * Format when printed: "file:line: key: message" (line 0 and empty key are omitted). */
#ifndef HANDSIM_ERROR_H
#define HANDSIM_ERROR_H

/* HS_ECANCELLED: a run stopped because its caller asked (run_opts.cancel; the library's hs_cancel). */
enum hs_status { HS_OK = 0, HS_EINPUT = 2, HS_ENUMERIC = 3, HS_EINTERNAL = 4, HS_ECANCELLED = 5 };

struct hs_error {
    enum hs_status status;
    char file[512];
    int line;      /* 1-based; 0 when not applicable */
    char key[128]; /* column or key name; "" when not applicable */
    char msg[512];
};

/* Fill err (if not NULL) and return status. printf-style message. */
int hs_fail(struct hs_error *err, enum hs_status status, const char *file, int line, const char *key, const char *fmt,
            ...) __attribute__((format(printf, 6, 7)));

/* "file:line: key: message" into buf. */
void hs_error_format(const struct hs_error *err, char *buf, unsigned long size);

#endif
