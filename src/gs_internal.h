/*
 * gs_internal.h -- internal declarations shared by the library's files.
 *
 * Streamline coordinates.  Every streamline of the half-full tumbler flow is
 * closed: a bed arc (rigid rotation on the circle of radius r) and a layer
 * arc.  We label it by X in [0, 1], the |x| where it crosses the bottom of the
 * flowing layer, with r^2 = eps^2 + (1 - eps^2) X^2 and stream function
 * psi = (1 - eps^2)(X^2 - 1) / 2.  The position along it is the time s since
 * it entered the layer: s in [0, tL) in the layer, s in [tL, T(X)) in the bed.
 * (psi, s) are area-preserving coordinates, dA = dpsi ds = (1 - eps^2) X dX ds,
 * and the flow map over a time dt is the shift s -> s + dt (mod T(X)).
 */
#ifndef GS_INTERNAL_H
#define GS_INTERNAL_H

#include "granseg.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- flow.c ---- */
typedef struct {
    double eps;
    double omega_l; /* (1 - eps^2) / eps: angular frequency of layer motion */
    double tl;      /* layer crossing time pi / omega_l */
} gs_flow;

void gs_flow_init(gs_flow *f, double eps);
double gs_flow_tbed(const gs_flow *f, double X);   /* time spent in the bed */
double gs_flow_period(const gs_flow *f, double X); /* tl + tbed */
double gs_flow_X_of_tbed(const gs_flow *f, double tau); /* inverse of tbed */
/* (X, s) -> (x, z) and back; s in [0, T(X)). */
void gs_flow_point(const gs_flow *f, double X, double s, double *x, double *z);
void gs_flow_coords(const gs_flow *f, double x, double z, double *X, double *s);
int gs_flow_in_layer(const gs_flow *f, double x, double z);
/* RK4 integration of the velocity field with the step split where the path
 * crosses the layer bottom (for verification of the exact map). */
void gs_flow_rk4(double eps, double x, double z, double t, int nsteps,
                 double *xo, double *zo);

/* ---- grid.c ---- */
typedef struct {
    gs_flow flow;
    int nb;      /* bands */
    int ncol;    /* layer columns */
    double dt;   /* map step */
    double db;   /* bed cell length in s */
    double *Xe;  /* nb + 1 band edges */
    double *xe;  /* ncol + 1 column edges */
    /* cells, band-major; within a band: layer columns then bed cells */
    long ncells;
    long *band_start; /* nb + 1 */
    int *band;        /* cell -> band */
    int *kind;        /* cell -> column index (>= 0) or -(1 + bed index) */
    double *area, *xc, *zc;
    unsigned char *layer;
    /* per-band lookup: cell index of (band, column) or (band, bed j), -1 none */
    long **col_cell;  /* [nb][ncol] */
    long **bed_cell;  /* [nb][nbed[b]] */
    int *nbed;
    /* CSR matrix (row-stochastic: c_new = P c_old) */
    long *rowptr;
    long *colidx;
    double *val;
    long nnz;
    double area_quad_err; /* (quadrature total - pi/2)/(pi/2) before scaling */
} gs_grid;

gs_status gs_grid_build(gs_grid *g, const gs_params *p, double dt);
void gs_grid_free(gs_grid *g);
long gs_grid_locate(const gs_grid *g, double x, double z);
void gs_grid_apply(const gs_grid *g, const double *c, double *out);
int gs_grid_ring(const gs_grid *g, int b, double X, double *bounds, long *cells);

/* ---- remap.c: conservative transfer of a field between two grids ---- */
typedef struct {
    long nrows, ncols; /* cells of the target and source grids */
    const double *to_area, *from_area; /* the grids' areas (not owned) */
    long *rowptr, *colidx;
    double *val;      /* c_to = R c_from, row-stochastic, mass-exact */
} gs_remap;

gs_status gs_remap_build(gs_remap *r, const gs_grid *from, const gs_grid *to);
void gs_remap_apply(const gs_remap *r, const double *c, double *out);
void gs_remap_free(gs_remap *r);

/* ---- segdiff.c ---- */
typedef struct {
    int n;           /* FV cells in the column (after merging wedges) */
    long *first;     /* n + 1: group g holds members[first[g] .. first[g+1]) */
    long *members;   /* grid cell indices, bottom to top */
    double *h;       /* n group heights (area / column width) */
    double *areas;   /* group areas */
    double *marea;   /* member areas */
} gs_column;

typedef struct {
    double lambda, pe, eps;
    int max_substeps;
    int ncol;
    gs_column *cols;
    int nmax;        /* largest column */
} gs_segdiff;

gs_status gs_segdiff_build(gs_segdiff *sd, const gs_grid *g,
                           const gs_params *p);
void gs_segdiff_free(gs_segdiff *sd);
/* Advance all columns of field c (grid cells) by time t; work: 9 nmax. */
gs_status gs_segdiff_apply(const gs_segdiff *sd, double *c, double t,
                           double *work);
/* One column of FV heights h[0..n) (z units), advance by t. Work: 8n doubles. */
gs_status gs_segdiff_column(int n, const double *h, double seg, double dif,
                            double t, int max_substeps, double *c,
                            double *work);

/* ---- util ---- */
gs_status gs_range_msg(char *msg, size_t len, const char *name, double v, const char *range);
double gs_wall_seconds(void);

#endif
