/*
 * soak.c -- a long run at strong segregation (Lambda = 10, Pe = 100,
 * Lambda Pe = 1000, eps = 0.1): mass error, bounds and memory (max RSS)
 * every 100 rotations; all must stay flat.  `make soak` (about 2 minutes).
 *   usage: gs_soak [rotations]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>

#include "gs_internal.h"

static long max_rss_kb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

int main(int argc, char **argv)
{
    int rot = argc > 1 ? atoi(argv[1]) : 1000;
    gs_params p;
    gs_params_default(&p);
    p.lambda = 10;
    p.pe = 100;
    gs_sim *s;
    if (gs_sim_new(&p, &s) != GS_OK) return 1;
    double t0 = gs_wall_seconds(), worst_mass = 0, lo = 1, hi = 0;
    printf("| rotation | Id | mass_rel_err | c_min | 1 - c_max | max RSS (MiB) | wall s |\n");
    printf("|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int r = 1; r <= rot; r++) {
        long target = gs_sim_steps(s) + p.steps_per_rotation;
        while (gs_sim_steps(s) < target) {
            if (gs_sim_step(s) != GS_OK) {
                printf("step failed at rotation %d\n", r);
                return 1;
            }
        }
        gs_diag d;
        gs_sim_diag(s, &d);
        worst_mass = fmax(worst_mass, fabs(d.mass_rel_err));
        lo = fmin(lo, d.c_min);
        hi = fmax(hi, d.c_max);
        if (r % 100 == 0 || r == 1)
            printf("| %d | %.6f | %+.2e | %.2e | %.2e | %.1f | %.1f |\n", r, d.id, d.mass_rel_err,
                   d.c_min, 1 - d.c_max, max_rss_kb() / 1024.0, gs_wall_seconds() - t0);
        fflush(stdout);
    }
    printf("\nworst |mass error| %.2e, c in [%.2e, 1 - %.2e]\n", worst_mass, lo, 1 - hi);
    gs_sim_free(s);
    return 0;
}
