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
#define M_PI GS_PI /* the one definition of pi, in granseg.h */
#endif

/* ---- flow.c ---- */
/*
 * Any fill fraction (docs/method.md s.9): the drum centre is at (0, d), the
 * surface chord is -L < x < L (L^2 + d^2 = 1); the layer has uniform shear
 * gam, u = gam (z + delta), and depth delta(x) = (q(x) - d)/k from the volume
 * balance gam delta^2 = L^2 - x^2 - 2 d delta - delta^2, with
 * q = sqrt(d^2 + k (L^2 - x^2)), k = 1 + gam = (L^2 - 2 d d0)/d0^2, d0 = eps L.
 * Streamline X (its |x| on the layer bottom, X in [0, L]) has psi =
 * -gam delta(X)^2/2; in the layer x = -X cos(phi), s = sk int_0^phi g;
 * in the bed the circle of radius r^2 = 1 - gam delta(X)^2 about the centre.
 * Circles r < rmin (fill > 1/2, d < -d0) never reach the layer (rings).
 * fill == 0.5 exactly (half) takes the closed forms of the half-full model.
 */
typedef struct {
    double eps;
    double omega_l; /* gam / sqrt(k): (1 - eps^2)/eps when half full */
    double tl;      /* pi / omega_l: the crossing time when half full */
    double fill, d, L, area; /* centre height, chord half-length, pi fill */
    double d0, k, gam, sk;   /* delta(0) = eps L, 1 + gam, shear, 1/omega_l */
    double rmin;    /* radius of the never-surfacing core (0: none) */
    double xstar;   /* argmin of T_bed when rmin > 0, else 0 */
    double psiL, W; /* fill > 1/2: psi on streamline L, label width of the
                       end streamlines X in (L, L + W] (0, 0 otherwise) */
    int half;
} gs_flow;

void gs_flow_init(gs_flow *f, double eps);
void gs_flow_init_fill(gs_flow *f, double eps, double fill);
double gs_flow_pdepth(const gs_flow *f, double x); /* k delta(x) */
double gs_flow_depth(const gs_flow *f, double x);  /* delta(x) */
double gs_flow_tl(const gs_flow *f, double X);     /* layer crossing time */
double gs_flow_layer_dt(const gs_flow *f, double X, double pa, double pb);
double gs_flow_phase(const gs_flow *f, double X, double s);
double gs_flow_radius(const gs_flow *f, double X);
double gs_flow_X_of_r(const gs_flow *f, double r); /* -1 inside rmin */
double gs_flow_dpsi(const gs_flow *f, double X);   /* area per unit s, X */
void gs_flow_layer_point(const gs_flow *f, double X, double phi, double *x, double *z);
void gs_flow_bed_point(const gs_flow *f, double X, double sb, double *x, double *z);
void gs_flow_ring_coords(const gs_flow *f, double x, double z, double *r, double *s);
double gs_flow_tbed(const gs_flow *f, double X);   /* time spent in the bed */
double gs_flow_period(const gs_flow *f, double X); /* tl + tbed */
double gs_flow_X_of_tbed(const gs_flow *f, double tau); /* inverse of tbed */
double gs_flow_X_of_tbed_in(const gs_flow *f, double tau, double a, double b);
/* (X, s) -> (x, z) and back; s in [0, T(X)). */
void gs_flow_point(const gs_flow *f, double X, double s, double *x, double *z);
void gs_flow_coords(const gs_flow *f, double x, double z, double *X, double *s);
int gs_flow_in_layer(const gs_flow *f, double x, double z);
int gs_flow_label(const gs_flow *f, double x, double z, double *X, double *sb);
void gs_flow_velocity_f(const gs_flow *f, double x, double z, double *u, double *w);
void gs_flow_advance_f(const gs_flow *f, double x, double z, double t, double *xo,
                       double *zo);
/* RK4 integration of the velocity field with the step split where the path
 * crosses the layer bottom (for verification of the exact map). */
void gs_flow_rk4(double eps, double x, double z, double t, int nsteps,
                 double *xo, double *zo);
void gs_flow_rk4_f(const gs_flow *f, double x, double z, double t, int nsteps,
                   double *xo, double *zo);

/* ---- grid.c ---- */
typedef struct {
    gs_flow flow;
    int nb;      /* bands (nreg regular X <= L, then end bands X > L) */
    int nreg;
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
    /* order 2 (gs_params.advection): a limited linear profile in s inside
     * every source cell, c_j + sigma_j (s - sbar_j), moved exactly; mom (nnz,
     * the pattern of val) holds each overlap's s-moment about sbar_j over
     * A_i, so c_new = P c + mom sigma.  Per cell: the band's neighbours
     * along s (nprev -1: no slope), the distances to their centroids and the
     * cell's own s range about sbar at the nodes (for the limiter).  NULL
     * when order is 1. */
    int order;
    double *mom, *dsp, *dsn, *hlo, *hhi;
    long *nprev, *nnext;
    /* rings r < rmin that never reach the layer (fill > 1/2): nring bands of
     * radius re[0..nring], nrc cells each of angle 2 pi/nrc, cells from
     * ring_start on; the map moves cell j of a ring to j + shift */
    int nring, nrc, shift;
    double *re;
    long ring_start;
} gs_grid;

gs_status gs_grid_build(gs_grid *g, const gs_params *p, double dt);
/* Band edges e[0..n0+n1] on [0, 1]: density n0 plus n1 times a Lorentzian
 * of centre u0 and half width w normalised on [0, 1] (gs_params focus). */
void gs_band_edges(int n0, int n1, double u0, double w, double *e);
/* accuracy.c: the focus for front steepness k = Lambda Pe (per unit X) about
 * u0 on top of `cells` uniform bands: extra bands (0: none) and *w. */
int gs_focus_rule(double k, int cells, double u0, double *w);
void gs_grid_free(gs_grid *g);
long gs_grid_locate(const gs_grid *g, double x, double z);
void gs_grid_apply(const gs_grid *g, const double *c, double *out);
/* The limited slope sigma_j in s of cell j of field c (0 with order 1), and
 * its derivatives by c[nprev], c[j], c[nnext] (d may be NULL). */
double gs_grid_slope(const gs_grid *g, const double *c, long j, double *d);
int gs_grid_ring(const gs_grid *g, int b, double X, double *bounds, long *cells);
/* The boundary of cell `cell` (counter-clockwise, curved edges cut into nseg
 * chords between kinks) into x, z of GS_CELL_POLYGON_MAX(nseg) entries;
 * returns the vertex count. */
int gs_grid_cell_polygon(const gs_grid *g, long cell, int nseg, double *x, double *z);
/* The same into caller arrays with gs_sim_cell_polygon's contract (sim.c). */
gs_status gs_grid_polygon_out(const gs_grid *g, size_t cell, int nseg, double *x, double *z,
                              size_t nmax, size_t *nv);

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
    /* the column plan for advancing by t_plan (half the grid's map step):
     * face coefficients (n - 1), sub-steps, their length and theta */
    double *gp, *gm, t_plan, tau, theta;
    int nsub;
} gs_column;

/* Columns advanced together, one in each lane of a vector (segdiff.c):
 * column l's finite volume k is vector row k + off[l]; the rows a column
 * does not have are identities coupled to nothing. */
#define GS_GW 4
typedef struct {
    int rows, mid, nsub;     /* vector rows, the common middle row, sub-steps */
    int col[GS_GW];          /* the columns (-1: an empty lane) */
    int off[GS_GW];
    double *gp, *gm, *h;     /* rows x GS_GW each, lane fastest (one block) */
    double tau[GS_GW], a[GS_GW], a0[GS_GW]; /* tau, tau theta, tau (1 - theta) */
} gs_colgroup;

typedef struct {
    double lambda, pe, eps;
    int max_substeps;
    int ncol;
    gs_column *cols;
    int ngroup;              /* the size law's columns in groups (n >= 2) */
    gs_colgroup *groups;
    int nmax;        /* largest column */
    double law[4];   /* g(c) of the segregation law */
    int size_law;    /* 1: g = 1, the face coefficients of the plan are the flux */
} gs_segdiff;

gs_status gs_segdiff_build(gs_segdiff *sd, const gs_grid *g,
                           const gs_params *p);
void gs_segdiff_free(gs_segdiff *sd);
/* Advance all columns of field c (grid cells) by time t; work:
 * GS_SEGDIFF_WORK(nmax) doubles. */
#define GS_SEGDIFF_WORK(nmax) \
    (14 * (size_t)(nmax) + 14 + 7 * GS_GW * ((size_t)(nmax) + 1) + GS_GW)
gs_status gs_segdiff_apply(const gs_segdiff *sd, double *c, double t,
                           double *work);
/* Tests: 2 makes gs_segdiff_apply use its two-lane kernel (the one for
 * processors without AVX2) where it would use four lanes; 0 (default):
 * the processor's choice.  Not for use while columns are being advanced. */
extern int gs_segdiff_lanes;
/* One column of FV heights h[0..n) (z units), advance by t. Work: 8n doubles. */
gs_status gs_segdiff_column(int n, const double *h, double seg, double dif,
                            double t, int max_substeps, double *c,
                            double *work);

/* The column Newton's stop (segdiff.c, multi.c): after iteration it with
 * largest update dmax (prev: the iteration before's), converged, or in the
 * quadratic regime (the update shrinks by 10x or more) where the error
 * left, K dmax^2 with K ~ dmax / prev^2, is below 1e-13. */
static inline int gs_newton_done(int it, double dmax, double prev)
{
    return dmax < 1e-11 ||
           (it > 0 && dmax < 0.1 * prev && dmax * dmax * dmax < 1e-13 * prev * prev);
}

/* The pieces of gs_segdiff_column, shared with the steady solver (steady.c).
 * A column's flux: the size law from the face coefficients gp, gm (law
 * NULL), or the law g(c) = law[0] + law[1] c + law[2] c^2 + law[3] c^3 with
 * its coefficients taken at the face's mean concentration (h, seg, dif). */
typedef struct {
    const double *gp, *gm; /* size law: n - 1 face coefficients */
    const double *h;       /* the n cell heights */
    double seg, dif;       /* Lambda delta0, delta0^2 / Pe */
    const double *law;     /* NULL: the size law */
} gs_colflux;
/* The face coefficients gp, gm (n - 1 faces) of the size law with drift
 * speed seg (for another law, seg times max |g| on [0, 1]: they then only
 * bound the drain rate), sub-step length and theta for advancing by t
 * (returns the number of sub-steps); R = F_{k-1} - F_k and its tridiagonal
 * Jacobian (jl, jd, ju may be NULL); one theta-scheme sub-step solved by
 * Newton (work: 6n doubles). */
int gs_column_plan(int n, const double *h, double seg, double dif, double t,
                   int max_substeps, double *gp, double *gm, double *tau,
                   double *theta);
void gs_column_residual(int n, const double *c, const gs_colflux *f, double *R, double *jl,
                        double *jd, double *ju);
gs_status gs_column_substep(int n, const gs_colflux *f, double tau, double theta, double *c,
                            double *work);
/* max |g| on [0, 1] bounded by the sum of |law[k]| */
double gs_law_bound(const double *law);

/* ---- steady.c: Newton on the fixed point of the step map; c gives the
 * mass of every closed set of cells and, on GS_OK, holds the fixed point;
 * Newton starts from guess (NULL: from c) and, where it does not converge
 * from there, again from c; at most about max_factors LU factorisations
 * (info: iterations, factorisations, stages, unknowns, nnz,
 * newton_residual, seconds of the solve) ---- */
#define GS_STEADY_KD 10 /* above this Lambda Pe, continuation in Lambda */
gs_status gs_steady_solve(const gs_grid *g, const gs_segdiff *sd, double *c,
                          const double *guess, int max_factors, gs_steady_info *info);
/* The slowest eigenvalue mu of the step map linearised at the steady state
 * c (ARPACK, nev eigenvalues of (I - J_T)^{-1}); *tol: ARPACK's relative
 * tolerance; GS_EINVAL when c is not steady. */
gs_status gs_steady_slowest(const gs_grid *g, const gs_segdiff *sd, const double *c, int nev,
                            double *mu_re, double *mu_im, double *tol);

/* ---- lobes.c: the lobe analysis's last part, shared by the circle's and
 * the drum's (gs_sim_lobes, gs_drum_lobes): from the azimuthal power of
 * modes 1..kmax and the sum of squared deviations over nrms samples, the
 * dominant mode (42% of the power and rms > 0.15, docs/method.md s.8), its
 * share, the peak and the shares in out. ---- */
void gs_lobes_finish(const double *power, int kmax, double rms2, int nrms, gs_lobes *out);

/* ---- util ---- */
/* A compensated sum (Neumaier's variant of Kahan's): the diagnostics' sums
 * over every cell, whose plain round-off grows with the cell count (about
 * 1e-13 of the mass at 31 000 drum cells, 1e-12 at 124 000) and would hide
 * what the schemes conserve (docs/method.md s.14). */
typedef struct {
    double s, c;
} gs_ksum;
static inline void gs_ksum_add(gs_ksum *k, double x)
{
    double t = k->s + x;
    k->c += fabs(k->s) >= fabs(x) ? (k->s - t) + x : (x - t) + k->s;
    k->s = t;
}
static inline double gs_ksum_value(const gs_ksum *k) { return k->s + k->c; }
gs_status gs_range_msg(char *msg, size_t len, const char *name, double v, const char *range);
double gs_wall_seconds(void);
/* 1 when the caller's cancellation callback asks to stop (gs_set_cancel). */
int gs_cancelled(void);

#endif
