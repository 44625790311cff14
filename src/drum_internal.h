/*
 * drum_internal.h -- the drum solver's state, shared by its two methods:
 * the drum-frame Cartesian grid (drum.c) and the layer-fitted grid
 * (drumlayer.c).  Not installed.
 */
#ifndef GS_DRUM_INTERNAL_H
#define GS_DRUM_INTERNAL_H

#include "gs_internal.h"

#define MAXV GS_DRUM_MAXV /* vertices a drum's polygon can have (gs_shape_check: N <= 4096) */

struct gs_drum {
    gs_params p;
    gs_drum_opts o;
    /* the polygon in the drum frame, counter-clockwise: vertices, outward
     * unit normals and support distances of the edges */
    int nv;
    double vx[MAXV], vy[MAXV], nx[MAXV], ny[MAXV], hd[MAXV];
    double rc, rin, lmax, area_drum;
    double gam;
    /* mirror: a centrally symmetric drum half full, whose chord passes
     * through the axis (h = 0) and whose material above the chord is the
     * point image of that below; otherwise (odd N, any other fill) the
     * chord z = h(t) cuts the area fill |D| off and the drum above it is
     * empty.  kk = 1 + gam; lref the reference circle's half-chord (1 when
     * half full): the layer's length scale, seg = Lambda eps lref. */
    int mirror;
    double kk, lref, below;
    /* grid */
    int n;          /* n x n cells of spacing hs over [-rc, rc]^2 */
    double hs, x0;
    long *own;      /* grid cell -> FV cell, -1 outside */
    double *garea;  /* area of each grid cell inside the drum */
    /* vertical faces (between (i, j) and (i+1, j)): clipped ends and which
     * end lies on the wall; horizontal likewise */
    double *vfa, *vfb, *hfa, *hfb;
    unsigned char *vfw, *hfw; /* bit 1: a on the wall, bit 2: b on the wall */
    long nfv;       /* FV cells */
    double *area, *xc, *yc, *c, *dm, *c1;
    long *touch, *readl, ntouch, nread; /* cells a step changes / reads */
    unsigned char *mark;
    long *rowlo, *rowhi; /* per row the advection's band of cells (this block) */
    long *slo, *shi;     /* per row the segregation step's band */
    /* the band's open faces in rhs's order (made with the touched lists):
     * the cells either side, the psi vertices whose difference is the
     * flux from fa to fb (the zero slot (n + 1)^2 for an end on the wall),
     * and the far upwind cell for either sign of the flux (-1: upwind) */
    struct dface { long a, b, far_a, far_b; size_t vp, vm; } *faces;
    long nface, face_cap;
    long ablock;         /* the step that block starts at (-1: none yet) */
    double *psi;    /* (n + 1)^2 vertices: psi_rel at the stage being taken */
    double *psi2;   /* the other stage's; after a step, psi at its end */
    long psi2_step; /* the step whose start psi2 holds (-1: none) */
    /* segregation columns: 2 halves x ncol x nlev groups */
    double *garea_s, *gmass, *gnew, *gold, *work, *hcol, *ccol, *cold;
    int *gidx;
    long *cgroup;   /* FV cell -> group or -1 (this segregation step) */
    double t, dt, mass0;
    long nsteps, M;
    struct gs_dlayer *ly; /* the layer-fitted method (drumlayer.c), or NULL */
};

/* The chord at time t: its direction (ex, ey) and normal (nx, ny) in the
 * drum frame, its height h above the axis (lab z), its ends at lab x = -xl
 * and xr, and its half-length L = (xl + xr)/2.  Mirror drums: h = 0,
 * xl = xr = L. */
typedef struct {
    double ex, ey, nx, ny, L, h, xl, xr;
} gframe;

void gs__drum_frame(const gs_drum *d, double t, gframe *f);
/* A layer column at lab x, time of f: P = (x + xl)(xr - x), the lens depth
 * del (0 beyond the ends) and the wall's depth b below the chord where it
 * may be under del (INFINITY where the inscribed circle shows not) */
typedef struct {
    double P, del, b;
} gcol;
void gs__drum_col(const gs_drum *d, const gframe *f, double x, gcol *c);
/* its depth: the lens, or the wall's where that is less (a corner) */
double gs__drum_col_depth(const gcol *c);
/* psi_rel at lab z in it, below the chord, with the corner correction */
double gs__drum_col_psi(const gs_drum *d, const gframe *f, const gcol *c, double z);
/* The edge of d's wall nearest drum-frame point (X, Y) */
int gs__drum_edge(const gs_drum *d, double X, double Y);
/* The area of grid square sq inside the drum and below the chord of f */
double gs__drum_square_below(const gs_drum *d, const gframe *f, long sq);

/* the superbee face value from the upwind cell, the one beyond it and the
 * downwind one (upwind unless second): both methods' advection */
double gs__drum_limited(double cu, double cuu, double cd, int second);
/* a layer column's segregation and diffusion, mass kept (both methods) */
gs_status gs__drum_column(int n, const double *h, double seg, double dif, double t, int cap,
                          double *c, const double *c0, double *work);

/* drumlayer.c */
gs_status gs__dl_new(gs_drum *d);
void gs__dl_free(gs_drum *d);
gs_status gs__dl_step(gs_drum *d);
void gs__dl_diag(const gs_drum *d, gs_diag *out);
void gs__dl_sync(gs_drum *d);
void gs__dl_absorb(gs_drum *d);
gs_status gs__dl_import(gs_drum *d);
double gs__dl_mass(const gs_drum *d);
double gs__dl_max_rate(gs_drum *d);
size_t gs__dl_state_size(const gs_drum *d);
const double *gs__dl_state(gs_drum *d);
gs_status gs__dl_set_state(gs_drum *d, const double *v);

#endif
