/* check.h -- minimal assertions for the ctest programs: each CHECK prints a
 * line, failures are counted, and main returns non-zero if any failed. */
#ifndef GS_CHECK_H
#define GS_CHECK_H
#include <math.h>
#include <stdio.h>

static int check_failures, check_count;

#define CHECK(cond, ...)                                                     \
    do {                                                                     \
        int check_ok_ = (cond) ? 1 : 0; /* evaluated once */                 \
        check_count++;                                                       \
        if (!check_ok_) check_failures++;                                    \
        printf("%s: ", check_ok_ ? "ok  " : "FAIL");                         \
        printf(__VA_ARGS__);                                                 \
        printf("\n");                                                        \
    } while (0)

#define CHECK_DONE()                                                         \
    (printf("%d checks, %d failed\n", check_count, check_failures),          \
     check_failures ? 1 : 0)

#endif
