/*
 * drum.c -- the issue 16 targets for the non-circular drum solver: the
 * square, Lambda = 1, Pe = 5, eps = 0.1, 8 rotations, one thread, at the
 * default resolution and at the resolutions given: CPU seconds, Id, the
 * change from the row before, and the peak memory of the process so far
 * (docs/method.md s.14).  The second convergence case is
 * --lambda 2 --pe 10.
 *   gs_drum [--lambda L] [--pe P] [--shape square|polygon:N|ellipse:B]
 *           [--fill F] [--method 0|1] [--rotations R] [GRID[:COLUMNS:LEVELS] ...]
 * (`make drum-bench` runs the default and three finer resolutions, and the
 * default of every shape at fills 0.3, 0.5, 0.7 for a rotation, for the
 * issue's memory bound of 1 GB.)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "granseg.h"

int main(int argc, char **argv)
{
    int grids[16], cols[16], levs[16], ng = 0, method = -1, sides = 4;
    double ratio = 0, rot = 8; /* ratio > 0: the ellipse of that axis ratio */
    gs_params p0;
    gs_params_default(&p0);
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    for (int i = 1; i < argc; i++) {
        if (i + 1 < argc && (!strcmp(argv[i], "--lambda") || !strcmp(argv[i], "--pe"))) {
            double v = atof(argv[i + 1]);
            if (!(v > 0)) {
                fprintf(stderr, "gs_drum: %s %s: expected a number > 0\n", argv[i], argv[i + 1]);
                return 2;
            }
            if (!strcmp(argv[i], "--lambda"))
                p0.lambda = v;
            else
                p0.pe = v;
            i++;
        } else if (i + 1 < argc && !strcmp(argv[i], "--method")) {
            method = atoi(argv[++i]);
        } else if (i + 1 < argc && !strcmp(argv[i], "--shape")) {
            const char *v = argv[++i];
            if (!strncmp(v, "polygon:", 8)) sides = atoi(v + 8);
            else if (!strncmp(v, "ellipse:", 8)) ratio = atof(v + 8);
            else if (strcmp(v, "square") != 0) {
                fprintf(stderr, "gs_drum: --shape %s: expected square, polygon:N or ellipse:B\n", v);
                return 2;
            }
        } else if (i + 1 < argc && !strcmp(argv[i], "--fill")) {
            p0.fill = atof(argv[++i]);
        } else if (i + 1 < argc && !strcmp(argv[i], "--rotations")) {
            rot = atof(argv[++i]);
            if (!(rot > 0 && rot <= 100)) {
                fprintf(stderr, "gs_drum: --rotations %s: expected 0 < R <= 100\n", argv[i]);
                return 2;
            }
        } else if (ng < 16) {
            cols[ng] = o.columns;
            levs[ng] = o.levels;
            if (sscanf(argv[i], "%d:%d:%d", &grids[ng], &cols[ng], &levs[ng]) < 1) {
                fprintf(stderr, "gs_drum: %s: expected GRID or GRID:COLUMNS:LEVELS\n", argv[i]);
                return 2;
            }
            ng++;
        }
    }
    if (method >= 0) o.method = method;
    if (o.method == 0) o.columns = 64; /* its segregation bins, as measured */
    if (ng == 0) {
        grids[0] = o.cells;
        cols[0] = o.columns;
        levs[0] = o.levels;
        ng = 1;
    }
    o.shape.sides = sides;
    if (ratio > 0) {
        o.shape.kind = GS_SHAPE_ELLIPSE;
        o.shape.ratio = ratio;
    }
    double prev = 0;
    if (ratio > 0) printf("ellipse:%g", ratio);
    else printf("polygon:%d%s", sides, sides == 4 ? " (the square)" : "");
    printf(", fill %g, method %d, Lambda %g, Pe %g, eps %g, %g rotations, one thread\n", p0.fill,
           o.method, p0.lambda, p0.pe, p0.eps, rot);
    printf("%6s %5s %5s %8s %10s %10s %10s %8s %10s\n", "grid", "cols", "levs", "cells",
           "steps/rot", "Id", "change", "cpu_s", "peak_MB");
    for (int k = 0; k < ng; k++) {
        gs_params p = p0;
        o.cells = grids[k];
        o.columns = cols[k];
        o.levels = levs[k];
        gs_drum *d;
        char msg[256];
        if (gs_drum_new(&p, &o, &d, msg, sizeof msg) != GS_OK) {
            fprintf(stderr, "%s\n", msg);
            return 2;
        }
        clock_t c0 = clock();
        gs_status st = gs_drum_run_to(d, rot * GS_TWO_PI);
        double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
        gs_diag g;
        gs_drum_diag(d, &g);
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        printf("%6d %5d %5d %8zu %10ld %10.6f %10.6f %8.2f %10.1f%s\n", grids[k], cols[k], levs[k],
               gs_drum_ncells(d), gs_drum_steps_per_rotation(d), g.id, k ? g.id - prev : 0.0, cpu,
               (double)ru.ru_maxrss / 1024, st == GS_OK ? "" : "  (failed)");
        fflush(stdout);
        prev = g.id;
        gs_drum_free(d);
    }
    return 0;
}
