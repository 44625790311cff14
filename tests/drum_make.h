/* drum_make.h -- a drum for the drum tests (test_drum.c, test_drumlayer.c,
 * test_drumchord.c): the shape (kind, sides, ratio), the drum cells across
 * the circumradius, the method and its layer grid (cells, columns, levels
 * <= 0: the defaults), Lambda, the mean and the fill, the rest at the
 * defaults.  NULL after a message.  And a polygon clipped to a half plane. */
#ifndef GS_DRUM_MAKE_H
#define GS_DRUM_MAKE_H
#include <stdio.h>
#include <string.h>

#include "granseg.h"

static inline gs_drum *drum_make_fill(int kind, int sides, double ratio, int cells, int method,
                               int cols, int levels, double lambda, double mean, double fill)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = lambda;
    p.mean = mean;
    p.fill = fill;
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    o.shape.kind = kind;
    o.shape.sides = sides;
    o.shape.ratio = ratio;
    if (cells > 0) o.cells = cells;
    o.method = method;
    if (cols > 0) o.columns = cols;
    if (levels > 0) o.levels = levels;
    gs_drum *d = NULL;
    char msg[256];
    if (gs_drum_new(&p, &o, &d, msg, sizeof msg) != GS_OK) printf("gs_drum_new: %s\n", msg);
    return d;
}

/* half full */
static inline gs_drum *drum_make(int kind, int sides, double ratio, int cells, int method, int cols,
                          int levels, double lambda, double mean)
{
    return drum_make_fill(kind, sides, ratio, cells, method, cols, levels, lambda, mean, 0.5);
}

/* Clip the polygon (x, z, n) to a x + b z <= c in place (room for n + 1
 * vertices after it); returns the new count. */
static inline int drum_clip(double *x, double *z, int n, double a, double b, double c)
{
    static double qx[GS_DRUM_MAXV + 8], qz[GS_DRUM_MAXV + 8];
    int m = 0;
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double si = a * x[i] + b * z[i] - c, sj = a * x[j] + b * z[j] - c;
        if (si <= 0) qx[m] = x[i], qz[m++] = z[i];
        if ((si < 0 && sj > 0) || (si > 0 && sj < 0)) {
            double s = si / (si - sj);
            qx[m] = x[i] + s * (x[j] - x[i]);
            qz[m++] = z[i] + s * (z[j] - z[i]);
        }
    }
    memcpy(x, qx, (size_t)m * sizeof *x);
    memcpy(z, qz, (size_t)m * sizeof *z);
    return m;
}
#endif
