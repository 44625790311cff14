/*
 * convergence.c -- the convergence study of docs/method.md: Id at 12
 * rotations for Lambda = 1, Pe = 5, eps = 0.1 under joint refinement of
 * bands, columns and steps (factor 2), and under refinement of each alone,
 * with Richardson extrapolation.  Prints Markdown tables.
 *   usage: gs_convergence [rotations] [levels]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gs_internal.h"

static double run(int cells, int cols, int steps, int maxsub, double rot,
                  double *wall)
{
    gs_params p;
    gs_params_default(&p);
    p.cells = cells;
    p.columns = cols;
    p.steps_per_rotation = steps;
    p.max_substeps = maxsub;
    double t0 = gs_wall_seconds();
    gs_sim *s;
    if (gs_sim_new(&p, &s) != GS_OK) return NAN;
    double sum = 0;
    int n = 0;
    for (int q = 1; q <= (int)(4 * rot); q++) {
        gs_sim_run_to(s, 0.25 * q * 2 * M_PI);
        if (0.25 * q > rot - 4 + 1e-9) {
            gs_diag d;
            gs_sim_diag(s, &d);
            sum += d.id;
            n++;
        }
    }
    gs_sim_free(s);
    *wall = gs_wall_seconds() - t0;
    return sum / n;
}

static void table(const char *title, int n, const int (*cfg)[4], double rot)
{
    double id[8] = {0}, w[8] = {0};
    printf("\n### %s (mean Id over rotations %g to %g)\n\n", title, rot - 4, rot);
    for (int i = 0; i < n; i++) {
        id[i] = run(cfg[i][0], cfg[i][1], cfg[i][2], cfg[i][3], rot, &w[i]);
        fflush(stdout);
    }
    double lim = id[n - 1], p = NAN;
    if (n >= 3) {
        double a = id[n - 2] - id[n - 3], b = id[n - 1] - id[n - 2];
        if (a * b > 0 && fabs(b) < fabs(a)) {
            p = log(a / b) / log(2.0);
            lim = id[n - 1] + b / (pow(2.0, p) - 1);
        }
    }
    printf("| cells | columns | steps/rot | max substeps | Id | Id - limit | rel. | wall s |\n");
    printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int i = 0; i < n; i++)
        printf("| %d | %d | %d | %d | %.6f | %+.2e | %+.3f%% | %.2f |\n", cfg[i][0],
               cfg[i][1], cfg[i][2], cfg[i][3], id[i], id[i] - lim,
               100 * (id[i] - lim) / lim, w[i]);
    if (p == p)
        printf("\nRichardson limit %.6f (observed order %.2f, from the last three rows)\n", lim, p);
    else
        printf("\nNot monotone in the last three rows: limit taken as the finest, %.6f; "
               "the last two differ by %.3f%%\n", lim, 100 * fabs(id[n - 1] - id[n - 2]) / lim);
}

int main(int argc, char **argv)
{
    double rot = argc > 1 ? atof(argv[1]) : 20;
    int levels = argc > 2 ? atoi(argv[2]) : 4;
    const int joint[][4] = {{20, 32, 100, 256}, {40, 64, 200, 256},
                            {80, 128, 400, 256}, {160, 256, 800, 256}};
    table("Joint refinement: bands, columns and steps", levels, joint, rot);
    const int tonly[][4] = {{40, 64, 100, 256}, {40, 64, 200, 256},
                            {40, 64, 400, 256}, {40, 64, 800, 256}};
    table("Steps only", 4, tonly, rot);
    const int conly[][4] = {{40, 32, 200, 256}, {40, 64, 200, 256},
                            {40, 128, 200, 256}, {40, 256, 200, 256}};
    table("Columns only", 4, conly, rot);
    const int bonly[][4] = {{20, 64, 200, 256}, {40, 64, 200, 256},
                            {80, 64, 200, 256}, {160, 64, 200, 256}};
    table("Bands only", levels, bonly, rot);
    const int sonly[][4] = {{40, 64, 200, 1}, {40, 64, 200, 2},
                            {40, 64, 200, 4}, {40, 64, 200, 256}};
    table("Column sub-step cap (theta > 1/2 where the cap binds)", 4, sonly, rot);
    return 0;
}
