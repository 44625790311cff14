/* cli.c -- messages and strict number parsing for the command line. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

volatile sig_atomic_t cli_stop_signal;

static void on_stop(int sig) { cli_stop_signal = sig; }

static int poll_stop(void *ctx)
{
    (void)ctx;
    return cli_stop_signal != 0;
}

void cli_on_signals(void (*handler)(int), gs_cancel_fn poll)
{
    gs_set_cancel(poll, NULL);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

void cli_catch_signals(void) { cli_on_signals(on_stop, poll_stop); }

void cli_msg(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("granseg: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int cli_is_help(const char *arg)
{
    return strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0;
}

/* The marker of a missing value: an empty text at an address of its own. */
static const char missing_value[1] = "";

int cli_missing(const char *v)
{
    return v == missing_value;
}

const char *cli_opt_value(int argc, char **argv, int *i, const char *flag)
{
    size_t n = strlen(flag);
    if (strncmp(argv[*i], flag, n) != 0) return NULL;
    if (argv[*i][n] == '=') return argv[*i] + n + 1;
    if (argv[*i][n] != 0) return NULL;
    if (*i + 1 >= argc || strncmp(argv[*i + 1], "--", 2) == 0) {
        cli_msg("%s needs a value", flag);
        return missing_value;
    }
    return argv[++*i];
}

int cli_real(const char *flag, const char *text, double *out)
{
    if (cli_missing(text)) return -1; /* already reported */
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end != text && *end == 0 && errno == ERANGE) { /* a number, too small or large */
        cli_msg("%s: '%s' is beyond double precision (%s)", flag, text,
                fabs(v) < 1 ? "it underflows to 0" : "it overflows");
        return -1;
    }
    if (end == text || *end != 0 || errno == ERANGE || !isfinite(v)) {
        cli_msg("%s: '%s' is not a finite number", flag, text);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_fraction(const char *flag, const char *text, double *out)
{
    const char *sl = strchr(text, '/');
    if (!sl) return cli_real(flag, text, out);
    char num[64];
    size_t n = (size_t)(sl - text);
    if (n == 0 || n >= sizeof num) return cli_real(flag, text, out);
    memcpy(num, text, n);
    num[n] = 0;
    double a, b;
    if (cli_real(flag, num, &a) || cli_real(flag, sl + 1, &b)) return -1;
    if (b == 0) {
        cli_msg("%s: '%s' divides by zero", flag, text);
        return -1;
    }
    *out = a / b;
    return 0;
}

int cli_int(const char *flag, const char *text, int *out)
{
    if (cli_missing(text)) return -1;
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end != 0 || errno == ERANGE || v < -2147483647L ||
        v > 2147483647L) {
        cli_msg("%s: '%s' is not an integer", flag, text);
        return -1;
    }
    *out = (int)v;
    return 0;
}

int cli_list(const char *flag, const char *text, double *out, int max, int *n)
{
    if (cli_missing(text)) return -1;
    char buf[4096];
    if (strlen(text) >= sizeof buf) {
        cli_msg("%s: list too long", flag);
        return -1;
    }
    strcpy(buf, text);
    *n = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save)) {
        if (*n >= max) {
            cli_msg("%s: at most %d values", flag, max);
            return -1;
        }
        if (cli_real(flag, tok, &out[*n]) != 0) return -1;
        (*n)++;
    }
    if (*n == 0) {
        cli_msg("%s: '%s' holds no value", flag, text);
        return -1;
    }
    return 0;
}

double cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct { const char *name; double factor; } unit;

static const unit length_units[] = {{"m", 1}, {"cm", 1e-2}, {"mm", 1e-3}, {"um", 1e-6}, {NULL, 0}};
static const unit rate_units[] = {{"rad/s", 1}, {"1/s", 1}, {"rpm", TWO_PI / 60},
                                  {"rev/s", TWO_PI}, {NULL, 0}};
static const unit diff_units[] = {{"m2/s", 1}, {"m^2/s", 1}, {"cm2/s", 1e-4}, {"cm^2/s", 1e-4},
                                  {"mm2/s", 1e-6}, {"mm^2/s", 1e-6}, {NULL, 0}};

int cli_quantity(const char *flag, const char *text, int kind, double *out)
{
    const unit *u = kind == Q_LENGTH ? length_units : kind == Q_RATE ? rate_units : diff_units;
    if (cli_missing(text)) return -1;
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || errno == ERANGE || !isfinite(v)) {
        cli_msg("%s: '%s' is not a finite number", flag, text);
        return -1;
    }
    while (*end == ' ') end++;
    if (*end == 0) { *out = v; return 0; } /* plain SI */
    for (; u->name; u++)
        if (strcmp(end, u->name) == 0) { *out = v * u->factor; return 0; }
    const unit *l = kind == Q_LENGTH ? length_units : kind == Q_RATE ? rate_units : diff_units;
    char acc[128] = "";
    for (; l->name; l++) {
        strcat(acc, l->name);
        if (l[1].name) strcat(acc, ", ");
    }
    cli_msg("%s: unknown unit '%s' in '%s' (accepted: %s, or a plain SI number)", flag, end,
            text, acc);
    return -1;
}

int cli_refine(const char *v, int *k)
{
    if (cli_int("--refine", v, k) != 0) return -1;
    if (*k < 1 || *k > GS_REFINE_MAX) {
        cli_msg("--refine = %d is out of range: accepted 1 .. %d (every count the case "
                "chooses, times K)", *k, GS_REFINE_MAX);
        return -1;
    }
    return 0;
}

void cli_auto_resolution(gs_params *p, unsigned given, int modulated, int steady, int refine,
                         char *why, size_t len)
{
    gs_params a = *p;
    char w[512];
    gs_status st = steady ? gs_params_auto_steady(&a, w, sizeof w) : gs_params_auto(&a, w, sizeof w);
    if (st == GS_OK && refine > 1) st = gs_params_refine(&a, refine, &a);
    if (st != GS_OK) return; /* checked by the caller */
    if (modulated) a.focus_cells = 0;
    if (!(given & RES_CELLS)) p->cells = a.cells;
    if (!(given & RES_COLUMNS)) p->columns = a.columns;
    if (!(given & RES_STEPS)) p->steps_per_rotation = a.steps_per_rotation;
    if (!(given & RES_SUBSTEPS)) p->max_substeps = a.max_substeps;
    if (!(given & RES_FOCUS)) {
        p->focus_cells = a.focus_cells;
        p->focus_x = a.focus_x;
        p->focus_width = a.focus_width;
    } else if (p->focus_cells > 0) { /* the count given, the place chosen */
        double k = p->lambda * p->pe;
        p->focus_x = a.focus_x;
        p->focus_width = a.focus_cells > 0 ? a.focus_width : k > 2 ? 2 / k : 1;
    }
    if (why && len) {
        char rf[64] = "";
        if (refine > 1)
            snprintf(rf, sizeof rf, "; every count times %d (--refine %d)", refine, refine);
        snprintf(why, len, "%s%s%s%s", w, rf, modulated ? "; modulated: no focus" : "",
                 given ? "; flags given on the command line override these" : "");
    }
}

/* ---- the progress line ---- */

void cli_progress_init(cli_progress *pg, int mode, const char *what, const char *units,
                       double total, double done0)
{
    pg->tty = isatty(STDERR_FILENO);
    pg->on = mode == PROGRESS_ON || (mode == PROGRESS_AUTO && pg->tty);
    pg->what = what;
    pg->unit = units;
    pg->total = total;
    pg->done0 = pg->done = done0;
    pg->t0 = pg->last = cli_now();
}

/* A count as an integer when it is one, else to 4 digits. */
static void count_text(char *buf, size_t len, double v)
{
    if (v == floor(v) && fabs(v) < 1e15) snprintf(buf, len, "%.0f", v);
    else snprintf(buf, len, "%.4g", v);
}

void cli_progress_tick(cli_progress *pg, double done, int force)
{
    pg->done = done;
    if (!pg->on) return;
    double now = cli_now();
    if (!force && now - pg->last < (pg->tty ? 0.5 : 5)) return;
    pg->last = now;
    double rate = (pg->done - pg->done0) / fmax(now - pg->t0, 1e-9);
    double left = rate > 0 ? (pg->total - pg->done) / rate : NAN;
    char eta[32], d[32], t[32];
    if (!isfinite(left)) snprintf(eta, sizeof eta, "?");
    else if (left < 120) snprintf(eta, sizeof eta, "%.0f s", left);
    else if (left < 7200) snprintf(eta, sizeof eta, "%.1f min", left / 60);
    else snprintf(eta, sizeof eta, "%.1f h", left / 3600);
    count_text(d, sizeof d, pg->done);
    count_text(t, sizeof t, pg->total);
    fprintf(stderr, "%sgranseg: %s %s/%s %s done, %.3g %s/s, ~%s left%s", pg->tty ? "\r" : "",
            pg->what, d, t, pg->unit, rate, pg->unit, eta, pg->tty ? "   " : "\n");
    fflush(stderr);
}

void cli_progress_end(cli_progress *pg)
{
    cli_progress_tick(pg, pg->done, 1);
    if (pg->on && pg->tty) fputc('\n', stderr);
}

int cli_progress_flag(const char *arg, int *mode)
{
    if (strcmp(arg, "--progress") == 0) *mode = PROGRESS_ON;
    else if (strcmp(arg, "--no-progress") == 0) *mode = PROGRESS_OFF;
    else return 0;
    return 1;
}

/* "0.2988 +- 0.0053": Id to the last digit its error bar leaves. */
void cli_fmt_id(char *buf, size_t len, double id, double err)
{
    if (!(err == err) || err <= 0) {
        snprintf(buf, len, "%.6f", id);
        return;
    }
    int dec = (int)ceil(-log10(err)) + 1;
    if (dec < 1) dec = 1;
    if (dec > 9) dec = 9;
    snprintf(buf, len, "%.*f \u00b1 %.2g", dec, id, err);
}


double cli_build_seconds(const gs_params *p)
{
    double nb = p->cells + p->focus_cells, steps = p->steps_per_rotation;
    return 1.4e-7 * steps * steps * (nb > 40 ? nb / 40 : 1) * p->bed_cells_per_step;
}
