/*
 * drum.c -- the issue 16 target for the non-circular drum solver: the
 * square, Lambda = 1, Pe = 5, eps = 0.1, 8 rotations, at the default grid
 * (or the grids given), one thread: CPU seconds and Id per grid, and the
 * differences between successive grids (docs/method.md s.14).  The
 * issue's second convergence case is --lambda 2 --pe 10.
 *   gs_drum [--lambda L] [--pe P] [grid ...]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "granseg.h"

int main(int argc, char **argv)
{
    int grids[16], ng = 0;
    gs_params p0;
    gs_params_default(&p0);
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
        } else if (ng < 16) {
            grids[ng++] = atoi(argv[i]);
        }
    }
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    if (ng == 0) grids[ng++] = o.cells;
    double prev = 0;
    printf("square, Lambda %g, Pe %g, eps %g, 8 rotations\n", p0.lambda, p0.pe, p0.eps);
    printf("%6s %8s %10s %10s %12s %10s\n", "grid", "cells", "steps/rot", "Id", "change", "cpu_s");
    for (int k = 0; k < ng; k++) {
        gs_params p = p0;
        o.cells = grids[k];
        gs_drum *d;
        char msg[256];
        if (gs_drum_new(&p, &o, &d, msg, sizeof msg) != GS_OK) {
            fprintf(stderr, "%s\n", msg);
            return 2;
        }
        clock_t c0 = clock();
        gs_status st = gs_drum_run_to(d, 8 * GS_TWO_PI);
        double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
        gs_diag g;
        gs_drum_diag(d, &g);
        printf("%6d %8zu %10ld %10.5f %12.5f %10.2f%s\n", grids[k], gs_drum_ncells(d),
               gs_drum_steps_per_rotation(d), g.id, k ? g.id - prev : 0.0, cpu,
               st == GS_OK ? "" : "  (failed)");
        prev = g.id;
        gs_drum_free(d);
    }
    return 0;
}
