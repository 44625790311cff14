/*
 * synth_grains.h -- what the synthetic DEM data of tests/test_dem.c and
 * tests/dem_synth.c share: a reproducible random stream (xorshift64), normal
 * deviates, and the known concentration field c(x, z) of the synthetic drum
 * of radius R.  Test code only.
 */
#ifndef GS_SYNTH_GRAINS_H
#define GS_SYNTH_GRAINS_H

#include <math.h>

#include "granseg.h"

static unsigned long long synth_rng = 88172645463325252ULL;

static double urand(void)
{
    synth_rng ^= synth_rng << 13;
    synth_rng ^= synth_rng >> 7;
    synth_rng ^= synth_rng << 17;
    return ((double)(synth_rng >> 11) + 0.5) / 9007199254740992.0;
}

static double gauss(void)
{
    return sqrt(-2 * log(urand())) * cos(2 * GS_PI * urand());
}

/* the synthetic concentration of small grains at (x, z), drum radius r */
static double synth_field(double x, double z, double r)
{
    double rho = sqrt(x * x + z * z) / r;
    return 0.5 + 0.4 * cos(GS_PI * rho);
}

#endif
