/*
 * cli.h -- the command-line tool's helpers: messages, number parsing, output.
 * Exit codes: 0 success, 1 runtime failure, 2 bad usage or input,
 * 3 interrupted by a signal (state saved).
 */
#ifndef GS_CLI_H
#define GS_CLI_H

#include <signal.h>
#include <stddef.h>
#include <stdio.h>

#include "granseg.h"

/* pi and 2 pi: the library's GS_PI (granseg.h; ISO C has no M_PI). */
#define CLI_PI GS_PI
#define TWO_PI (2 * CLI_PI)

enum { EXIT_RUNTIME = 1, EXIT_USAGE = 2, EXIT_INTERRUPTED = 3 };

/* SIGINT and SIGTERM from here on set cli_stop_signal (the signal's number)
 * and cancel the library's long phases (gs_set_cancel: the grid build, the
 * steady solve, the drum's steps), which then return GS_ECANCEL.  Used by
 * run (and its --shape and --sizes solvers) and steady. */
extern volatile sig_atomic_t cli_stop_signal;
void cli_catch_signals(void);
/* SIGINT and SIGTERM to handler, and poll as the library's cancellation
 * (what cli_catch_signals and the sweep's own flag both install). */
void cli_on_signals(void (*handler)(int), gs_cancel_fn poll);

/* Print "granseg: <message>" on stderr. */
void cli_msg(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* 1 when arg asks for help: --help or -h. */
int cli_is_help(const char *arg);

/* Monotonic wall-clock seconds. */
double cli_now(void);

/* Parse a finite real / an integer; on failure print a message naming the
 * flag and the text, and return -1. */
int cli_real(const char *flag, const char *text, double *out);
/* cli_real, or a fraction a/b (--mean 1/3). */
int cli_fraction(const char *flag, const char *text, double *out);
int cli_int(const char *flag, const char *text, int *out);
/* Comma-separated finite reals into out[0..max); count in *n. */
int cli_list(const char *flag, const char *text, double *out, int max, int *n);

/* A number with an optional unit suffix (lengths m, cm, mm, um; rates
 * rad/s, 1/s, rpm, rev/s; diffusivities m2/s, cm2/s, mm2/s), in SI. */
enum { Q_LENGTH, Q_RATE, Q_DIFF, Q_PLAIN };
int cli_quantity(const char *flag, const char *text, int kind, double *out);

/* Value of --flag VALUE or --flag=VALUE at argv[*i] (advancing *i), NULL if
 * argv[*i] is another flag.  A missing value is reported and gives the
 * marker text for which cli_missing() is true: the number parsers return -1
 * on it without a second message, and a parser that takes the text itself
 * checks cli_missing() and returns its error. */
const char *cli_opt_value(int argc, char **argv, int *i, const char *flag);
/* 1 when v is the marker of a missing value (0 for NULL). */
int cli_missing(const char *v);

struct cJSON;
/* Parse a JSON file (up to 1 MiB, one object, nothing after it but white
 * space) into *out; on failure a message ("cannot read PATH" + hint, "PATH
 * is not valid JSON (at line N)", text after the document, over 1 MiB, not
 * an object) and -1; hint NULL: quietly, -1 alone. */
int cli_read_json(const char *path, const char *hint, struct cJSON **out);
/* Members of an object read from path: 1 when key is absent, 0 with *v, -1
 * after a message naming the key, its type and the expected one (a wrong
 * type is never taken as absent).  cli_json_int: a whole number that fits
 * an int.  cli_json_type: "a string", "an array", ... ("missing" for NULL). */
int cli_json_number(const struct cJSON *obj, const char *path, const char *key, double *v);
int cli_json_int(const struct cJSON *obj, const char *path, const char *key, int *v);
const char *cli_json_type(const struct cJSON *v);

/* ---- a progress line on stderr (run, sweep, figures, dem calibrate) ---- */
/* mode: PROGRESS_AUTO only when stderr is a terminal (rewritten in place
 * twice a second), PROGRESS_ON also in a pipe (a line every 5 s),
 * PROGRESS_OFF never.  "granseg: WHAT D/T UNIT done, R UNIT/s, ~ETA left". */
enum { PROGRESS_OFF = -1, PROGRESS_AUTO = 0, PROGRESS_ON = 1 };
typedef struct {
    int on, tty;
    double total, done0, done, t0, last;
    const char *what, *unit;
} cli_progress;
void cli_progress_init(cli_progress *pg, int mode, const char *what, const char *units,
                       double total, double done0);
/* Record done; print when due (always when force). */
void cli_progress_tick(cli_progress *pg, double done, int force);
/* The final line (and the newline after a rewritten one). */
void cli_progress_end(cli_progress *pg);
/* --progress / --no-progress at arg: sets *mode, returns 1; 0 otherwise. */
int cli_progress_flag(const char *arg, int *mode);
/* The help lines of the two flags. */
#define CLI_PROGRESS_HELP \
    "  --progress          progress line on stderr (default: on a terminal)\n" \
    "  --no-progress       never a progress line\n"

/* json.c: print a cJSON object on stdout (one line); -1 when out of memory. */
struct cJSON;
int cli_json_print(const struct cJSON *j);
/* A number that reads back as the same double (null when not finite), added
 * to obj as name; an array of n of them.  NULL when out of memory. */
struct cJSON *cli_json_num(double v);
struct cJSON *cli_json_add_number(struct cJSON *obj, const char *name, double v);
struct cJSON *cli_json_doubles(const double *v, int n);
/* "0.2988 +- 0.0053": Id to the last digit its error bar leaves (err NaN or
 * <= 0: six decimals), as run and steady print it. */
void cli_fmt_id(char *buf, size_t len, double id, double err);

/* ---- output.c: files written whole or not at all ---- */
/* A file written under a temporary name and renamed into place on close. */
typedef struct {
    char path[4096], tmp[4160];
    void *fp;
} atomic_file;

int afile_open(atomic_file *af, const char *dir, const char *name);
int afile_commit(atomic_file *af); /* flush, fsync, rename; -1 on error */
void afile_abort(atomic_file *af);

/* Make dir (and parents); check it can be written.  -1 with a message. */
int ensure_dir(const char *dir);
/* One run or steady per output directory at a time (sweep has its journal
 * lock): an exclusive flock on DIR for the rest of the process; -1 after a
 * message when another process holds it. */
int dir_lock(const char *dir);
/* The estimated time to build the grid of *p (one thread; about 1.4e-7 s x
 * steps^2 at 40 bands, measured: docs/robustness.md) and its limit. */
double cli_build_seconds(const gs_params *p);
#define CLI_LIMIT_BUILD_S 600.0

/* ---- io_file.c: id.csv, rotation,t,Id,mass_rel_err,c_min,c_max[,time_s] ---- */
/* Resolution counts given on the command line; the rest come from the case
 * (gs_params_auto, or gs_params_auto_steady where steady is set: granseg
 * steady, sweep --steady) by cli_auto_resolution, for run and sweep alike,
 * times refine (--refine K, gs_params_refine: the counts given stay).
 * A modulated case gets no focus.  why: the account for run.json. */
enum { RES_CELLS = 1u << 0, RES_COLUMNS = 1u << 1, RES_STEPS = 1u << 2,
       RES_SUBSTEPS = 1u << 3, RES_FOCUS = 1u << 4,
       RES_ALL = RES_CELLS | RES_COLUMNS | RES_STEPS | RES_SUBSTEPS | RES_FOCUS };
void cli_auto_resolution(gs_params *p, unsigned given, int modulated, int steady, int refine,
                         char *why, size_t len);
/* --refine K: K in 1 .. GS_REFINE_MAX into *k; -1 after a message. */
int cli_refine(const char *v, int *k);

/* id.csv rows: rotation, t, Id, mass_rel_err, c_min, c_max, then time_s
 * (ID_TIME: physical runs) and Id_err (ID_ERR: with an error estimate). */
enum { ID_COLS = 6, ID_TIME = 1 << 0, ID_ERR = 1 << 1 };
int id_len(unsigned layout);
/* The row of a diagnostic (time_s = t / omega, Id_err = id_err). */
void id_row(const gs_diag *d, double omega, double id_err, unsigned layout, double *r);
void id_csv_header(FILE *fp, unsigned layout);
void id_csv_row(FILE *fp, const double *r, unsigned layout);

#endif
