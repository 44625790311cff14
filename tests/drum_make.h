/* drum_make.h -- a drum for the drum tests (test_drum.c, test_drumlayer.c):
 * the shape (kind, sides, ratio), the drum cells across the circumradius,
 * the method and its layer grid (columns, levels; <= 0: the defaults),
 * Lambda and the mean, the rest at the defaults.  NULL after a message. */
#ifndef GS_DRUM_MAKE_H
#define GS_DRUM_MAKE_H
#include <stdio.h>

#include "granseg.h"

static gs_drum *drum_make(int kind, int sides, double ratio, int cells, int method, int cols,
                          int levels, double lambda, double mean)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = lambda;
    p.mean = mean;
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    o.shape.kind = kind;
    o.shape.sides = sides;
    o.shape.ratio = ratio;
    o.cells = cells;
    o.method = method;
    if (cols > 0) o.columns = cols;
    if (levels > 0) o.levels = levels;
    gs_drum *d = NULL;
    char msg[256];
    if (gs_drum_new(&p, &o, &d, msg, sizeof msg) != GS_OK) printf("gs_drum_new: %s\n", msg);
    return d;
}
#endif
