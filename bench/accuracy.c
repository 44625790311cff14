/*
 * accuracy.c -- the accuracy map of docs/method.md s.11: for Lambda Pe =
 * 0.1 ... 1000 and eps = 0.05, 0.1, 0.25 (half full, mean 1/2, Pe = 10 and
 * Lambda = Lambda Pe / 10, or the Pe given) at the automatic resolution, Id after R rotations
 * with its error bar, against runs with every count doubled and quadrupled;
 * the error is taken against Id_x4 (as tests/test_errbar.c does) and against
 * the order-1 Richardson value 2 Id_x4 - Id_x2.  Prints a Markdown table.
 *   usage: gs_accuracy [rotations] [fill] [pe]     (default 2, 0.5, 10)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gs_internal.h"

static double run(const gs_params *p, double t, gs_idest *ie, double *wall)
{
    double t0 = gs_wall_seconds();
    gs_sim *s;
    gs_errest *e = NULL;
    if (gs_sim_new(p, &s) != GS_OK) return NAN;
    if (ie && gs_errest_new(s, &e) != GS_OK) return NAN;
    gs_sim_run_to(s, t);
    gs_diag d;
    gs_sim_diag(s, &d);
    if (ie) {
        gs_errest_run_to(e, gs_sim_time(s));
        gs_errest_eval(e, d.id, ie);
    }
    gs_errest_free(e);
    gs_sim_free(s);
    *wall = gs_wall_seconds() - t0;
    return d.id;
}

int main(int argc, char **argv)
{
    double rot = argc > 1 ? atof(argv[1]) : 2;
    double fill = argc > 2 ? atof(argv[2]) : 0.5;
    double pe = argc > 3 ? atof(argv[3]) : 10;
    if (!(rot > 0) || !(fill > 0 && fill < 1) || !(pe > 0)) {
        fprintf(stderr, "gs_accuracy: expected rotations > 0, 0 < fill < 1, pe > 0\n");
        return 2;
    }
    const double lp[] = {0.1, 1, 10, 100, 1000}, eps[] = {0.05, 0.1, 0.25};
    printf("Id after %g rotations, fill %g, mean 0.5, Pe = %g; e4 = |Id - Id_x4|, "
           "eR = |Id - (2 Id_x4 - Id_x2)|\n\n", rot, fill, pe);
    printf("| Lambda Pe | eps | bands | Id (auto) | bar | Id x2 | Id x4 | e4 / Id | "
           "e4 / (1 - Id) | bar / e4 | eR / Id | bar / eR | wall s (with bar) |\n");
    printf("|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 5; i++) {
            gs_params p;
            gs_params_default(&p);
            p.pe = pe;
            p.lambda = lp[i] / pe;
            p.eps = eps[j];
            p.fill = fill;
            if (gs_params_auto(&p, NULL, 0) != GS_OK) continue;
            gs_idest ie;
            double w1 = 0, w2, w4, t = rot * 2 * M_PI;
            double id1 = run(&p, t, &ie, &w1);
            gs_params p2, p4;
            if (gs_params_refine(&p, 2, &p2) != GS_OK || gs_params_refine(&p, 4, &p4) != GS_OK)
                continue;
            double id2 = run(&p2, t, NULL, &w2), id4 = run(&p4, t, NULL, &w4);
            double e4 = fabs(id1 - id4), eR = fabs(id1 - (2 * id4 - id2));
            printf("| %g | %g | %d+%d | %.6g | %.1e | %.6g | %.6g | %.2f%% | %.1f%% | %.1f | "
                   "%.2f%% | %.1f | %.2f |\n",
                   lp[i], eps[j], p.cells, p.focus_cells, id1, ie.err, id2, id4, 100 * e4 / id4,
                   100 * e4 / (1 - id4), ie.err / e4, 100 * eR / id4, ie.err / eR, w1);
            fflush(stdout);
        }
    return 0;
}
