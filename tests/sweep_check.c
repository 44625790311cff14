/*
 * sweep_check.c -- figures 10 and 11 of the paper from a `granseg sweep`
 * over LambdaPe with several (Lambda, Pe) pairs per value (run with
 * --case-output).  It reads DIR/summary.csv and DIR/cases/NNNNNN/id.csv and
 * prints, per LambdaPe: the steady Id of every pair, their spread (largest
 * |Id - mean| / mean) and the collapse of Id(t) against t/Pe (figure 10:
 * largest RMS difference between two pairs' Id(t/Pe) curves over their
 * common span, 400 samples, divided by the mean steady Id).  With limits it
 * checks them (exit 1 on a failure):
 *
 *   sweep_check DIR [--spread F] [--slope S TOL] [--large ID]
 *                   [--collapse F LPEMAX]
 *
 *   --spread F        spread <= F at every LambdaPe
 *   --slope S TOL     log-log slope of mean Id between LambdaPe 0.1 and 1 is
 *                     S +- TOL
 *   --large ID        every Id at the largest LambdaPe exceeds ID
 *   --collapse F L    collapse RMS <= F at every LambdaPe <= L
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

#define MAXC 4096
#define MAXG 64

typedef struct { long index; double lambda, pe, lpe, id; int ok; } row;
typedef struct { double lpe; int n; int member[64]; double mean, spread, rms; } group;

static int col(char *head, const char *name)
{
    int i = 0;
    for (char *s = strtok(head, ",\n"); s; s = strtok(NULL, ",\n"), i++)
        if (strcmp(s, name) == 0) return i;
    return -1;
}

static const char *fld(const char *line, int i)
{
    for (; i > 0 && line; i--) {
        line = strchr(line, ',');
        if (line) line++;
    }
    return line ? line : "";
}

static int read_summary(const char *dir, row *r, int *n)
{
    char path[4200], line[2048], h[2048];
    snprintf(path, sizeof path, "%s/summary.csv", dir);
    FILE *fp = fopen(path, "r");
    if (!fp || !fgets(line, sizeof line, fp)) {
        printf("FAIL: cannot read %s\n", path);
        if (fp) fclose(fp);
        return -1;
    }
    const char *names[] = {"index", "lambda", "pe", "LambdaPe", "Id_steady", "status"};
    int c[6];
    for (int k = 0; k < 6; k++) {
        strcpy(h, line);
        if ((c[k] = col(h, names[k])) < 0) { fclose(fp); return -1; }
    }
    *n = 0;
    while (*n < MAXC && fgets(line, sizeof line, fp)) {
        row *q = &r[(*n)++];
        q->index = atol(fld(line, c[0]));
        q->lambda = atof(fld(line, c[1]));
        q->pe = atof(fld(line, c[2]));
        q->lpe = atof(fld(line, c[3]));
        q->id = atof(fld(line, c[4]));
        q->ok = strncmp(fld(line, c[5]), "ok", 2) == 0;
    }
    fclose(fp);
    return 0;
}

/* Id(t) of one case: arrays of t and Id, n points. */
static int read_trace(const char *dir, long k, double **t, double **id, int *n)
{
    char path[4200], line[512];
    snprintf(path, sizeof path, "%s/cases/%06ld/id.csv", dir, k);
    FILE *fp = fopen(path, "r");
    if (!fp) return -1;
    int cap = 1024;
    *t = malloc(cap * sizeof(double));
    *id = malloc(cap * sizeof(double));
    *n = 0;
    if (!fgets(line, sizeof line, fp)) *n = 0;
    while (fgets(line, sizeof line, fp)) {
        if (*n == cap) {
            cap *= 2;
            *t = realloc(*t, cap * sizeof(double));
            *id = realloc(*id, cap * sizeof(double));
        }
        double rot, tt, v;
        if (sscanf(line, "%lf,%lf,%lf", &rot, &tt, &v) != 3) continue;
        (*t)[*n] = tt;
        (*id)[(*n)++] = v;
    }
    fclose(fp);
    return *n > 1 ? 0 : -1;
}

static double interp(const double *t, const double *y, int n, double x)
{
    if (x <= t[0]) return y[0];
    int lo = 0, hi = n - 1;
    if (x >= t[hi]) return y[hi];
    while (hi - lo > 1) {
        int m = (lo + hi) / 2;
        if (t[m] <= x) lo = m; else hi = m;
    }
    return y[lo] + (y[hi] - y[lo]) * (x - t[lo]) / (t[hi] - t[lo]);
}

/* RMS difference of Id(t/Pe) of cases a and b over their common span. */
static double pair_rms(const char *dir, const row *a, const row *b)
{
    double *ta, *ia, *tb, *ib;
    int na, nb;
    if (read_trace(dir, a->index, &ta, &ia, &na)) return NAN;
    if (read_trace(dir, b->index, &tb, &ib, &nb)) { free(ta); free(ia); return NAN; }
    double span = fmin(ta[na - 1] / a->pe, tb[nb - 1] / b->pe), s = 0;
    for (int i = 0; i < 400; i++) {
        double tau = span * (i + 0.5) / 400;
        double d = interp(ta, ia, na, tau * a->pe) - interp(tb, ib, nb, tau * b->pe);
        s += d * d / 400;
    }
    free(ta); free(ia); free(tb); free(ib);
    return sqrt(s);
}

static int group_rows(const row *r, int n, group *g)
{
    int ng = 0;
    for (int i = 0; i < n; i++) {
        int k = 0;
        while (k < ng && fabs(g[k].lpe - r[i].lpe) > 1e-9 * r[i].lpe) k++;
        if (k == ng) {
            if (ng == MAXG) continue;
            memset(&g[ng], 0, sizeof g[ng]);
            g[ng++].lpe = r[i].lpe;
        }
        if (g[k].n < 64) g[k].member[g[k].n++] = i;
    }
    return ng;
}

static void stats(const char *dir, const row *r, group *g)
{
    g->mean = 0;
    for (int j = 0; j < g->n; j++) g->mean += r[g->member[j]].id / g->n;
    g->spread = 0;
    g->rms = 0;
    for (int j = 0; j < g->n; j++) {
        g->spread = fmax(g->spread, fabs(r[g->member[j]].id - g->mean) / g->mean);
        for (int k = j + 1; k < g->n; k++)
            g->rms = fmax(g->rms, pair_rms(dir, &r[g->member[j]], &r[g->member[k]]) / g->mean);
    }
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: sweep_check DIR [--spread F] [--slope S TOL] [--large ID] "
                        "[--collapse F LPEMAX]\n");
        return 2;
    }
    const char *dir = argv[1];
    double spread = -1, slope = -1, slope_tol = 0, large = -1, coll = -1, coll_lpe = 0;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--spread") && i + 1 < argc) spread = atof(argv[++i]);
        else if (!strcmp(argv[i], "--slope") && i + 2 < argc) slope = atof(argv[++i]), slope_tol = atof(argv[++i]);
        else if (!strcmp(argv[i], "--large") && i + 1 < argc) large = atof(argv[++i]);
        else if (!strcmp(argv[i], "--collapse") && i + 2 < argc) coll = atof(argv[++i]), coll_lpe = atof(argv[++i]);
        else { fprintf(stderr, "sweep_check: bad argument '%s'\n", argv[i]); return 2; }
    }
    static row r[MAXC];
    static group g[MAXG];
    int n;
    if (read_summary(dir, r, &n)) return 1;
    int ng = group_rows(r, n, g), allok = 1;
    for (int i = 0; i < n; i++) allok &= r[i].ok;
    CHECK(allok && n > 0, "%d cases, all with status ok", n);
    printf("| LambdaPe | pairs (Pe: Id_steady) | mean Id | spread | collapse RMS / Id |\n"
           "|---|---|---|---|---|\n");
    double lo = NAN, hi = NAN;
    for (int k = 0; k < ng; k++) {
        stats(dir, r, &g[k]);
        printf("| %g |", g[k].lpe);
        for (int j = 0; j < g[k].n; j++)
            printf(" %g: %.5g%s", r[g[k].member[j]].pe, r[g[k].member[j]].id, j + 1 < g[k].n ? "," : "");
        printf(" | %.5g | %.2f%% | %.3f |\n", g[k].mean, 100 * g[k].spread, g[k].rms);
        if (fabs(g[k].lpe - 0.1) < 1e-9) lo = g[k].mean;
        if (fabs(g[k].lpe - 1) < 1e-9) hi = g[k].mean;
    }
    for (int k = 0; k < ng && spread >= 0; k++)
        CHECK(g[k].spread <= spread, "LambdaPe = %g: steady Id of %d pairs within %.2f%% of "
              "their mean (limit %g%%)", g[k].lpe, g[k].n, 100 * g[k].spread, 100 * spread);
    if (slope >= 0) {
        double s = log(hi / lo) / log(10.0);
        CHECK(fabs(s - slope) <= slope_tol, "log-log slope of Id between LambdaPe 0.1 and 1: "
              "%.3f (expected %g +- %g)", s, slope, slope_tol);
    }
    if (large >= 0) {
        int kmax = 0;
        for (int k = 1; k < ng; k++) if (g[k].lpe > g[kmax].lpe) kmax = k;
        double mn = 1;
        for (int j = 0; j < g[kmax].n; j++) mn = fmin(mn, r[g[kmax].member[j]].id);
        CHECK(mn > large, "LambdaPe = %g: smallest steady Id %.4f > %g (Id -> 1)", g[kmax].lpe,
              mn, large);
    }
    for (int k = 0; k < ng && coll >= 0; k++)
        if (g[k].lpe <= coll_lpe)
            CHECK(g[k].rms <= coll, "LambdaPe = %g: Id(t/Pe) curves collapse, RMS difference "
                  "%.3f of steady Id (limit %g)", g[k].lpe, g[k].rms, coll);
    return CHECK_DONE();
}
