/*
 * granseg.h -- bidisperse size segregation in a half-full quasi-2D circular
 * tumbler (Schlick, Fan, Isner, Umbanhowar, Ottino & Lueptow, J. Fluid Mech. 765,
 * 2015; docs/model.md).  The one public header of libgranseg.
 *
 * The model (dimensionless: lengths by R0, time by 1/omega, one rotation is
 * t = 2 pi), for the small-particle concentration c in the lower half disk:
 *
 *   dc/dt + u.grad c - Lambda eps d/dz [c (1 - c)] = (eps^2 / Pe) d2c/dz2
 *
 * with segregation and diffusion only in the flowing layer
 * -eps sqrt(1 - x^2) < z < 0 and no-flux conditions at its top and bottom.
 * See docs/method.md for the discretisation.
 *
 * Usage (plan once, step many times): a complete program, compiled as
 * written by tests/test_header_example.sh (keep the markers):
 *
 * example-begin
 *   #include <stdio.h>
 *   #include <granseg.h>
 *
 *   int main(void)
 *   {
 *       gs_params p;
 *       gs_params_default(&p);
 *       p.lambda = 1;
 *       p.pe = 5;
 *       gs_sim *s;
 *       gs_status st = gs_sim_new(&p, &s);
 *       if (st != GS_OK) {
 *           fprintf(stderr, "%s\n", gs_strerror(st));
 *           return 1;
 *       }
 *       st = gs_sim_run_to(s, 8 * GS_TWO_PI); // 8 rotations
 *       gs_diag d;
 *       gs_sim_diag(s, &d);
 *       printf("%s: Id = %.4f after %.0f rotations\n", gs_strerror(st), d.id,
 *              d.t / GS_TWO_PI);
 *       gs_sim_free(s);
 *       return st == GS_OK ? 0 : 1;
 *   }
 * example-end
 *
 * The library never prints and never exits.  Every pointer it returns is
 * owned by the simulation handle and stays valid until gs_sim_free().
 */
#ifndef GRANSEG_H
#define GRANSEG_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GS_VERSION "0.1.0"

/* pi and one rotation in dimensionless time (C11 has no M_PI) */
#define GS_PI 3.14159265358979323846
#define GS_TWO_PI 6.28318530717958647692

/* One error enum for the whole library. */
typedef enum {
    GS_OK = 0,
    GS_EINVAL,   /* a parameter or argument is out of range */
    GS_ENOMEM,   /* allocation failed */
    GS_EIO,      /* a file could not be written or read */
    GS_ENUMERIC, /* NaN/Inf or concentration outside [0, 1] */
    GS_ECONV,    /* the nonlinear column solve did not converge */
    GS_ECANCEL   /* stopped by the cancellation callback (gs_set_cancel) */
} gs_status;

/* A static English description of a status code. */
const char *gs_strerror(gs_status st);

/* The version string of the library (GS_VERSION). */
const char *gs_version(void);

/*
 * Cancelling long work.  fn (NULL, the default: never cancelled) is polled
 * with ctx during every long phase: the grid build (gs_plan_new,
 * gs_sim_new, gs_sim_new_with_plan without a plan, gs_sim_new_modulated,
 * gs_errest_new), the steady solve (gs_sim_steady, gs_sim_steady_error:
 * between sparse LU factorisations), gs_sim_relaxation, gs_sim_run_to,
 * gs_drum_run_to and gs_msim_run_to (before each step), at intervals of
 * well under a second of work.  When it returns non-zero the call stops, frees what it
 * built and returns GS_ECANCEL: no handle is returned by a cancelled
 * constructor; a simulation cancelled in gs_sim_run_to or gs_sim_steady
 * keeps the state of its last complete step (never a partial one).
 * Process-wide.  fn may be called from several threads at once (the bands
 * of a grid are built in OpenMP threads), so it must be thread-safe and
 * cheap: reading a volatile sig_atomic_t set by a signal handler is the
 * intended use.  Set it before starting work, not while a call runs.
 */
typedef int (*gs_cancel_fn)(void *ctx);
void gs_set_cancel(gs_cancel_fn fn, void *ctx);

/*
 * Parameters.  Fill with gs_params_default(), change what you need, and the
 * solver validates everything in gs_sim_new() (or call gs_params_check()).
 */
typedef struct {
    /* physics (dimensionless) */
    double lambda; /* segregation / advection, >= 0                   [1]   */
    double pe;     /* advection / diffusion Peclet number, 1e-6 .. 1e6 [5] */
    double eps;    /* flowing-layer depth delta0 / R0, in (0, 0.5]    [0.1] */
    double mean;   /* mean small-particle concentration, in (0, 1)    [0.5] */
    double fill;   /* fill fraction of the drum, in [0.05, 0.95]      [0.5] */
    /* resolution */
    int cells;              /* streamline bands = cells across delta0 at x = 0 */
    int columns;            /* flowing-layer columns along x (cosine spaced)   */
    int steps_per_rotation; /* time steps per rotation (dt = 2 pi / M)         */
    int bed_cells_per_step; /* bed cells along a streamline per time step      */
    int quad_nodes;         /* Gauss nodes per piece for the exact remap       */
    int max_substeps;       /* cap on column sub-steps per segregation step    */
    int threads;            /* OpenMP threads for building (0 = default)       */
    int advection;          /* along-stream order of advection, 1 or 2:
                               2 moves a limited linear profile in every
                               cell (docs/method.md s.13)                 [1] */
    /* bands concentrated about one streamline (docs/method.md s.11): the
     * band density in X / L is cells + focus_cells * lorentzian(X / L -
     * focus_x, focus_width), the Lorentzian normalised on [0, 1];
     * focus_cells = 0 gives uniform bands (focus_x, focus_width unused) */
    int focus_cells;        /* extra bands in the focus, >= 0             [0] */
    double focus_x;         /* the focus streamline X / L, in (0, 1)           */
    double focus_width;     /* half width of the focus in X / L, (0, 1]        */
    /* the segregation law (docs/model.md s.12): the small particles' flux
     * in the layer is -Lambda delta0 c (1 - c) g(c) - (delta0^2/Pe) dc/dz,
     * g(c) = law[0] + law[1] c + law[2] c^2 + law[3] c^3; the paper's size
     * law (percolation, w_p = S gamma_dot (1 - c)) is g = 1: {1, 0, 0, 0},
     * the default.  A g that changes sign in (0, 1) reverses the direction
     * of segregation there (combined size and density); each |law[k]| <= 1e3 */
    double law[4];
} gs_params;

/* 1 when p's law is the paper's size law g = 1 (the default). */
int gs_params_size_law(const gs_params *p);

/* Fill *p with the defaults (bracketed above and in docs/method.md). */
void gs_params_default(gs_params *p);

/*
 * Check every field of *p.  On failure returns GS_EINVAL and, when msg is not
 * NULL, writes a one-line message naming the field, its value and the
 * accepted range into msg (at most len bytes, NUL-terminated).
 */
gs_status gs_params_check(const gs_params *p, char *msg, size_t len);

/*
 * Resolution chosen from the case (docs/method.md s.11): sets cells,
 * columns, steps_per_rotation, max_substeps and the band focus of *p from
 * Lambda Pe, eps, fill and mean (whatever they held); the other fields are
 * kept.  The uniform band count is 40 up to Pe = 10, doubles per decade of
 * Pe above it and is multiplied by eps / 0.1 above eps = 0.1 (at most 320),
 * and the columns are 64 up to Pe = 5 and 64 sqrt(Pe / 5) above it in
 * multiples of 16 (at most 256); where Lambda Pe > 20 bands are added to
 * these about the streamline of the steady front.
 * When why is not NULL a one-line account of the choice is written there
 * (at most len bytes).  GS_EINVAL (and the message in why) if *p is bad.
 */
gs_status gs_params_auto(gs_params *p, char *why, size_t len);

/*
 * The resolution for the steady state alone (gs_sim_steady): as
 * gs_params_auto, except that where Lambda Pe > 20 the focus is added to
 * 40 uniform bands and 64 columns whatever Pe and eps.  The base counts
 * from Pe and eps resolve the thin layers at the top and bottom of the
 * flowing layer that the transient has and the strongly segregated steady
 * state has not (docs/method.md s.11): for the steady state they would
 * move Id by at most 0.16% at 100 to 1300 times the cost.
 */
gs_status gs_params_auto_steady(gs_params *p, char *why, size_t len);

/*
 * The companion resolution for error estimates: every count (bands, focus
 * bands, columns and, when coarsen_steps is non-zero, steps per rotation
 * while even) halved `level` times (0..4).
 */
gs_status gs_params_coarse(const gs_params *p, int level, int coarsen_steps,
                           gs_params *out);

/*
 * Every resolution count of *p (bands, focus bands, columns, steps per
 * rotation and the cap on column sub-steps) times k, into *out (may be p):
 * the run at k times the resolution, for a convergence check (granseg
 * --refine K; the accuracy maps of docs/method.md s.11 are such runs at
 * k = 2 and 4).  The focus keeps its place and width, so its bands are k
 * times as dense.  GS_EINVAL, *out unchanged, for k outside
 * 1 .. GS_REFINE_MAX or a count that would pass INT_MAX; the result is
 * not checked against gs_params_check's limits (the caller checks it).
 */
#define GS_REFINE_MAX 16
gs_status gs_params_refine(const gs_params *p, int k, gs_params *out);

/*
 * Discretisation error of id1 from the same quantity at the resolutions
 * halved once (id2) and twice (id4): 3 |id2 - id1|, the two-grid grid
 * convergence index for the scheme's order 1 with the safety factor 3 of an
 * assumed order (docs/method.md s.11); 3 max(|id2 - id1|, |id4 - id2| / 2)
 * where the differences change sign.  *order (may be NULL) gets the order
 * observed from the three values, log2((id4 - id2)/(id2 - id1)), NaN when
 * they are not monotone: a diagnostic, not used in the bar.
 */
gs_status gs_id_error(double id1, double id2, double id4, double *err,
                      double *order);

/*
 * gs_id_error with the space and time errors taken apart: ids is the same
 * quantity at half the spatial resolution (bands, focus bands, columns) and
 * the run's own steps.  To first order id2 - id1 = Es + Et (both halved)
 * and ids - id1 = Es (space alone), so Et = (id2 - id1) - (ids - id1).
 * Where Es and Et have opposite signs, gs_id_error's bar 3 |Es + Et| rests
 * on their cancelling; the bar is then at least 3 min(|Es|, |Et|), so that
 * it never claims more cancellation than the smaller of the two allows
 * (docs/method.md s.11).
 */
gs_status gs_id_error_split(double id1, double id2, double id4, double ids, double *err,
                            double *order);

/* Diagnostics of the current state. */
typedef struct {
    double t;            /* dimensionless time (rotations = t / 2 pi)        */
    double id;           /* intensity of segregation, eq. 5.1                */
    double mass_rel_err; /* (mass - initial mass) / initial mass             */
    double c_min, c_max; /* extreme cell concentrations                      */
} gs_diag;

/* Build statistics. */
typedef struct {
    size_t ncells;       /* all cells                                        */
    size_t nlayer;       /* cells in the flowing layer                       */
    size_t nnz;          /* non-zeros of the advection matrix                */
    double build_seconds;/* wall time to build grid and matrix               */
    double area_rel_err; /* quadrature error of the areas, before they are
                            scaled to sum to pi/2 exactly                  */
    double dt;           /* time step                                        */
} gs_stats;

typedef struct gs_sim gs_sim;

/*
 * A plan: the grid and advection matrix for one eps and resolution (cells,
 * columns, steps_per_rotation, bed_cells_per_step, quad_nodes).  It does not
 * depend on Lambda, Pe or mean, is read-only once built, and may be shared by
 * any number of simulations in any number of threads; it must outlive them.
 */
typedef struct gs_plan gs_plan;

gs_status gs_plan_new(const gs_params *p, gs_plan **out);
void gs_plan_free(gs_plan *pl); /* NULL is a no-op */
/* 1 when plan was built for the eps and resolution of *p. */
int gs_plan_matches(const gs_plan *pl, const gs_params *p);

/*
 * Create a simulation: validates *p, builds the streamline grid and the
 * advection matrix, sets c = p->mean everywhere, t = 0.  On failure *out is
 * NULL and nothing is leaked.
 */
gs_status gs_sim_new(const gs_params *p, gs_sim **out);

/* The same on a shared plan (GS_EINVAL if it does not match *p); the plan
 * is not owned by the simulation.  plan == NULL builds a private one. */
gs_status gs_sim_new_with_plan(const gs_params *p, const gs_plan *plan,
                               gs_sim **out);

/*
 * Modulated flow (paper s.6): phase k, with its own eps, Lambda and Pe, holds
 * for ph[k].t <= t < ph[k+1].t (dimensionless times, ph[0].t = 0); with
 * period > 0 the schedule repeats with that period, with period = 0 the last
 * phase holds for ever.  Switch times and the period must fall on time steps
 * (multiples of 2 pi / steps_per_rotation).  p gives mean and resolution; its
 * eps, lambda, pe are replaced by phase 0's.  Each distinct eps gets its own
 * plan, and the field moves between their grids by a conservative remap.
 * The per-cell accessors below refer to the grid of phase 0.
 */
typedef struct {
    double t;                /* start of the phase (dimensionless time) */
    double eps, lambda, pe;
    double rate; /* rotation speed / reference speed (0 or 1: the reference);
                  * eps, lambda, pe are those of this speed, time is scaled by
                  * the reference speed */
} gs_phase;

gs_status gs_sim_new_modulated(const gs_params *p, const gs_phase *ph, int nph,
                               double period, gs_sim **out);

/* Free a simulation; gs_sim_free(NULL) is a no-op. */
void gs_sim_free(gs_sim *s);

/* One Strang step: segregation dt/2, advection dt, segregation dt/2. */
gs_status gs_sim_step(gs_sim *s);

/*
 * Step until the time reaches the step nearest to t (t >= current time;
 * GS_EINVAL for a negative or non-finite t, or one beyond 2^53 steps).
 * Returns GS_ENUMERIC if the field becomes invalid; the last valid field is
 * then kept in the handle.
 */
gs_status gs_sim_run_to(gs_sim *s, double t);

/* Current time, number of steps taken, the parameters in use. */
double gs_sim_time(const gs_sim *s);
long gs_sim_steps(const gs_sim *s);
const gs_params *gs_sim_params(const gs_sim *s);

/* Number of cells, and read-only per-cell arrays of length ncells (in a
 * modulated run: of the grid of phase 0; gs_sim_conc() is then valid until
 * the next call on the handle, and NULL if memory ran out). */
size_t gs_sim_ncells(const gs_sim *s);
const double *gs_sim_conc(const gs_sim *s);  /* small-particle concentration */
const double *gs_sim_area(const gs_sim *s);  /* cell areas (units of R0^2)   */
const double *gs_sim_xc(const gs_sim *s);    /* cell centroid x / R0         */
const double *gs_sim_zc(const gs_sim *s);    /* cell centroid z / R0         */
const unsigned char *gs_sim_layer(const gs_sim *s); /* 1 in flowing layer */
const int *gs_sim_band(const gs_sim *s);     /* streamline band, 0 = inner   */

/*
 * The exact shape of cell `cell` (0 .. ncells - 1) of the grid above: its
 * boundary polygon, counter-clockwise in (x, z) / R0.  Straight edges (the
 * layer's column edges x = const) are one chord; curved edges (streamlines,
 * the layer bottom, bed circles and the curves of constant bed time) are
 * cut into nseg chords (1 .. 64) between their kinks (layer arcs: nseg per
 * pi/32 of phase), so the polygon's area approaches gs_sim_area()[cell] as
 * nseg^-2: at nseg = 8 the areas sum to the filled area to 3e-6, and a
 * cell is off by at most 0.6 / nseg^2 of its own area (the small wedges
 * whose one curved edge is their whole extent; tests/test_polygon.c).
 * Writes at most nmax vertices to x and z; *nv gets the vertex count (at
 * most GS_CELL_POLYGON_MAX(nseg)).  GS_EINVAL (and *nv the count needed)
 * when nmax is too small, or for a bad cell or nseg (*nv = 0).
 */
#define GS_CELL_POLYGON_MAX(nseg) (80 * (size_t)(nseg) + 4)
gs_status gs_sim_cell_polygon(const gs_sim *s, size_t cell, int nseg, double *x,
                              double *z, size_t nmax, size_t *nv);

/* The raw state for checkpoints: the field on the grid it currently lives on
 * (differs from gs_sim_conc() only in modulated runs), n its length. */
const double *gs_sim_state(const gs_sim *s, size_t *n);

/* Restore a saved state: raw field (n values, from gs_sim_state), step
 * count and initial mass; the same run then continues bit for bit. */
gs_status gs_sim_restore(gs_sim *s, const double *c, size_t n, long nsteps,
                         double mass0);
double gs_sim_mass0(const gs_sim *s);

/* Replace the field (length ncells, values in [0, 1]); resets t and mass.
 * A field whose mean differs from the parameters' (by more than 1e-12, and
 * in (0, 1)) makes it their mean: Id is then measured against it, as
 * gs_sim_params shows. */
gs_status gs_sim_set_conc(gs_sim *s, const double *c);

/* Testing aid for fault injection: step number `step` produces a NaN, which
 * the step's own check must catch (GS_ENUMERIC, last valid field kept). */
void gs_sim_inject_fault(gs_sim *s, long step);

/*
 * Lobe analysis (docs/method.md): the azimuthal Fourier spectrum of c on
 * bed arcs, mode k = k stripes over the half turn the bed spans.
 */
typedef struct {
    int dominant_mode;  /* 0: no mode stands out (radial core)              */
    int peak_mode;      /* the strongest mode k >= 1, whether or not it stands out */
    double strength;    /* share of the fluctuation power in peak_mode      */
    double rms;         /* RMS fluctuation of c along the arcs              */
    double power[17];   /* share of the power in mode k (k = 1..16)         */
} gs_lobes;

void gs_sim_lobes(const gs_sim *s, gs_lobes *out);

/*
 * Error bars on Id from companion runs.  gs_errest_new(s) starts the case
 * of s (its parameters, or its schedule when modulated) from the mixed
 * state at the resolutions halved once and twice (gs_params_coarse, steps
 * too; a schedule whose switch times are off the coarse steps keeps the
 * run's steps) and at half the spatial resolution with the run's steps.  gs_errest_run_to(e, t) advances both to time t (any t not
 * before the previous call's; GS_EINVAL otherwise); their Id is
 * interpolated linearly in time where t falls between their steps.  gs_errest_eval(e, id, &est) then gives the error of
 * the run's own Id at that time (gs_id_error_split).  The companions cost
 * about 1/8 + 1/64 + 1/4 of the run's steps.  Free with gs_errest_free (NULL is a no-op).
 */
typedef struct gs_errest gs_errest;
typedef struct {
    double id;           /* the run's Id, as passed in                       */
    double id_half;      /* Id at half the resolution                        */
    double id_quarter;   /* Id at a quarter of the resolution                */
    double err;          /* estimated |Id - Id_converged|                    */
    double order;        /* observed order, NaN when not monotone            */
    double extrapolated; /* Richardson extrapolate 2 id - id_half (order 1)  */
    double id_space_half; /* Id at half the spatial resolution, same steps   */
} gs_idest;
gs_status gs_errest_new(const gs_sim *s, gs_errest **out);
gs_status gs_errest_run_to(gs_errest *e, double t);
gs_status gs_errest_eval(const gs_errest *e, double id, gs_idest *out);
void gs_errest_free(gs_errest *e);

/*
 * The steady state under constant rotation, solved directly: the fixed point
 * c = T(c) of the time-step map T (the state long time stepping converges
 * to, at the same resolution), by Newton on the layer's sub-steps with a
 * sparse direct solver (docs/method.md s.12).  The current field is the
 * initial guess; its mass is kept (per closed set of cells: at fill > 1/2
 * each never-surfacing ring keeps its own).  Above Lambda Pe = 10 the case
 * is first solved at half and a quarter of the resolution and Newton
 * starts from the half's steady state, sampled onto the grid (the mass
 * still the field's), falling back to the current field where that fails;
 * gs_sim_steady_error then reuses those two states.  On success the field is
 * replaced by the steady state; t and the step count are unchanged.
 * When Newton does not converge the case is time-stepped and Newton retried
 * after 5, 10, 20, 40 ... rotations, up to max_rotations (0: no fallback);
 * info->fallback
 * says so, and if no retry converges the time-stepped field is kept and
 * GS_ECONV returned.  Not for modulated runs, nor for advection order 2
 * (GS_EINVAL).
 */
typedef struct {
    int iterations;          /* Newton iterations (of the last attempt)      */
    int factorisations;      /* sparse LU factorisations (of the last one)   */
    int stages;              /* continuation stages in Lambda (0: none)      */
    long unknowns;           /* size of the Newton system                    */
    long nnz;                /* non-zeros of its Jacobian                    */
    double newton_residual;  /* max-norm of the system's residual at the end */
    double residual;         /* max |T(c) - c| over the cells, one time step
                                computed by the time stepping's own code    */
    double seconds;          /* wall time of gs_sim_steady                   */
    int fallback;            /* 1: Newton failed from the initial guess      */
    double fallback_rotations; /* rotations time-stepped before it converged */
} gs_steady_info;
gs_status gs_sim_steady(gs_sim *s, double max_rotations, gs_steady_info *info);

/*
 * The discretisation error of a steady Id (of s, not modulated, after
 * gs_sim_steady): the case's steady states at the resolutions halved once
 * and twice (gs_params_coarse, steps too) and at half the spatial
 * resolution with the run's steps, from the mixed state, and
 * gs_id_error_split of the four (out->id_half, id_quarter, id_space_half,
 * err, order, extrapolated as in gs_errest_eval).  max_rotations as for gs_sim_steady.
 */
gs_status gs_sim_steady_error(const gs_sim *s, double max_rotations, gs_idest *out);

/*
 * How fast the steady state is approached (s must hold one, from
 * gs_sim_steady, of advection order 1 as the steady solver; GS_EINVAL
 * otherwise): the eigenvalue mu of the time-step
 * map linearised there with the largest modulus below 1 among
 * perturbations of zero mass (ARPACK's implicitly restarted Arnoldi, 20
 * eigenvalues of the shift-invert operator (I - J_T)^{-1}, which are those
 * of J_T nearest 1; GS_ECONV when none converges), as a
 * factor per rotation |mu|^M and an e-folding time in rotations.  This is
 * the final approach, which governs how long time stepping takes to settle
 * to a given tolerance; it is not the 95% time t_steady of a sweep.
 */
typedef struct {
    double mu_re, mu_im;       /* the eigenvalue per time step              */
    double per_rotation;       /* |mu|^M                                    */
    double efold_rotations;    /* -1 / (M ln |mu|)                          */
    double ritz_residual;      /* ARPACK's relative tolerance on it (1e-10) */
    /* The same from two copies of the state perturbed by 1e-12: at strong
     * segregation the step map is far from normal and its eigenvalues near
     * the unit circle move by far more than the perturbation (docs/method.md
     * s.12); efold_lo..efold_hi is the range of the three, ill_conditioned
     * 1 when it spans more than 1e-4 of efold_rotations (a well-conditioned
     * figure moves by about 1e-12 of itself; where it moves in its printed
     * digits it says little about how long time stepping takes). */
    double efold_lo, efold_hi;
    int ill_conditioned;
} gs_relax;
gs_status gs_sim_relaxation(const gs_sim *s, gs_relax *out);

/* Diagnostics and build statistics. */
void gs_sim_diag(const gs_sim *s, gs_diag *d);
void gs_sim_stats(const gs_sim *s, gs_stats *st);

/* Index of the cell holding point (x, z), or -1 outside the half disk. */
long gs_sim_locate(const gs_sim *s, double x, double z);

/*
 * Sample the field on an nx-by-nz raster covering [-1, 1] x [zb, 0],
 * zb = gs_sim_raster_bottom(s) (row-major, row 0 at z = 0, column 0 at
 * x = -1; pixel (r, q) is centred at x = -1 + 2 (q + 1/2)/nx,
 * z = zb (r + 1/2)/nz); NaN outside the drum.
 * The pixels' cells are found once and kept in s for later calls of the
 * same size on the same grid (so, like the calls that change s, not for two
 * threads at once on one simulation).
 */
void gs_sim_raster(const gs_sim *s, int nx, int nz, double *out);

/* The lowest z of gs_sim_raster's raster: -1 up to half full, the drum's
 * lowest point d - 1 (below -1) above half full. */
double gs_sim_raster_bottom(const gs_sim *s);

/* ---- Flow kinematics (eq. 2.1, dimensionless) ---------------------------- */

/* Velocity (u, w) at (x, z) for layer depth eps. */
void gs_flow_velocity(double eps, double x, double z, double *u, double *w);

/* Exact position after time t of the point starting at (x, z). */
void gs_flow_advance(double eps, double x, double z, double t, double *xo,
                     double *zo);

/* Exact time to cross the flowing layer, pi eps / (1 - eps^2). */
double gs_flow_layer_time(double eps);

/*
 * Any fill fraction (docs/method.md s.9).  eps = delta0 / L, L the
 * half-length of the surface chord; the drum centre is at (0, d).
 * gs_fill_chord: d, L and the filled area pi fill.  The others are the
 * velocity, exact map, layer depth delta(x) and the crossing time of the
 * streamline that meets the layer bottom at |x| = Xrel L (Xrel in [0, 1)).
 */
void gs_fill_chord(double fill, double *d, double *L, double *area);
void gs_flow_velocity_fill(double eps, double fill, double x, double z,
                           double *u, double *w);
void gs_flow_advance_fill(double eps, double fill, double x, double z,
                          double t, double *xo, double *zo);
double gs_flow_layer_depth(double eps, double fill, double x);
double gs_flow_layer_time_fill(double eps, double fill, double Xrel);

/* ---- One column of the segregation/diffusion step (for tests, tools) ----- */

/*
 * Advance a uniform column -1 < z' < 0 of n cells (z' = z / eps, cell 0 at
 * the bottom) by time t with the same scheme as the solver: conservative
 * finite volumes, theta-scheme (Crank-Nicolson where positivity allows),
 * Newton on the c(1 - c) flux, no-flux ends.  GS_EINVAL outside lambda in
 * [0, 1e6], pe in [1e-6, 1e6] (gs_params' ranges) or a finite t >= 0;
 * GS_ENUMERIC if the field becomes invalid.
 */
gs_status gs_column_advance(int n, double lambda, double pe, double t,
                            int max_substeps, double *c);

/* Steady logistic profile of docs/model.md s.6 at z' for k = Lambda Pe, mean cbar. */
double gs_column_logistic(double zp, double k, double cbar);


/* ---- N species (docs/model.md s.13, src/multi.c) ------------------------- */

/*
 * Concentrations c_1 .. c_N (sum 1 in every cell) of N species that
 * percolate relative to each other with pairwise strengths kappa (N x N,
 * row-major, antisymmetric: kappa[i N + j] = -kappa[j N + i], |.| <= 1e3):
 * species i's flux in the layer is -Lambda eps c_i sum_j kappa_ij c_j -
 * (eps^2/Pe) dc_i/dz (kappa_ij > 0: i sinks through j), shared diffusion,
 * advection by the same matrix for every species.  N = 2 with kappa_12 = 1
 * is gs_sim's size law.  Not for modulated runs or other laws.
 */
#define GS_MAX_SPECIES 16
typedef struct gs_msim gs_msim;

typedef struct {
    double t;
    int nspecies;
    double id;            /* sum_i Var(c_i) / sum_i cbar_i (1 - cbar_i)     */
    double id_species[GS_MAX_SPECIES]; /* Var(c_i) / (cbar_i (1 - cbar_i)) */
    double mass_rel_err[GS_MAX_SPECIES]; /* each species' mass drift      */
    double sum_err;       /* max over cells of |sum_i c_i - 1|              */
    double c_min;         /* smallest c_i anywhere                          */
} gs_mdiag;

/*
 * kappa from diameters d[0..N-1] (any unit): S_ij = 0.26 min(d_i, d_j)
 * ln(d_j/d_i) (the paper's S for every pair) over S of the smallest and
 * largest species, so Lambda is built on S = 0.26 d_min ln(d_max/d_min);
 * all sizes equal: kappa = 0.  GS_EINVAL for N outside 2..16 or d <= 0.
 */
gs_status gs_kappa_sizes(int n, const double *d, double *kappa);

/* p as for gs_sim_new (p->mean unused, the size law); frac: the N mean
 * fractions, each in (0, 1), summing to 1 within 1e-12 (the mixed start). */
gs_status gs_msim_new(const gs_params *p, int n, const double *kappa, const double *frac,
                      gs_msim **out);
void gs_msim_free(gs_msim *m); /* NULL is a no-op */
gs_status gs_msim_step(gs_msim *m);
gs_status gs_msim_run_to(gs_msim *m, double t); /* t as for gs_sim_run_to */
int gs_msim_nspecies(const gs_msim *m);
size_t gs_msim_ncells(const gs_msim *m);
double gs_msim_time(const gs_msim *m);
const double *gs_msim_area(const gs_msim *m); /* per cell, as gs_sim_area */
const double *gs_msim_xc(const gs_msim *m);
const double *gs_msim_zc(const gs_msim *m);
const gs_params *gs_msim_params(const gs_msim *m);
const double *gs_msim_kappa(const gs_msim *m); /* N x N */
long gs_msim_locate(const gs_msim *m, double x, double z);
/* species 0 .. N-1 (NULL otherwise); valid until the next step */
const double *gs_msim_conc(const gs_msim *m, int species);
void gs_msim_diag(const gs_msim *m, gs_mdiag *d);
/* the local mean diameter sum_i c_i d_i per cell into out (ncells) */
gs_status gs_msim_mean_diameter(const gs_msim *m, const double *d, double *out);
/* The streamline grid's cells as gs_sim's: layer flags, bands and polygons
 * (gs_sim_layer, gs_sim_band, gs_sim_cell_polygon). */
const unsigned char *gs_msim_layer(const gs_msim *m);
const int *gs_msim_band(const gs_msim *m);
gs_status gs_msim_cell_polygon(const gs_msim *m, size_t cell, int nseg, double *x, double *z,
                               size_t nmax, size_t *nv);
/* Checkpoints: the state (all N species, species-major, n = N ncells),
 * the step count and each species' initial mass; gs_msim_restore puts a
 * saved state and step count back into a handle built from the same
 * inputs (GS_EINVAL: wrong length, nsteps < 0, a value outside [0, 1] or a
 * cell whose sum is off 1 by more than 1e-9), and the run continues bit
 * for bit. */
const double *gs_msim_state(const gs_msim *m, size_t *n);
long gs_msim_steps(const gs_msim *m);
double gs_msim_mass0(const gs_msim *m, int species);
gs_status gs_msim_restore(gs_msim *m, const double *c, size_t n, long nsteps);

/* One uniform column -1 < z' < 0 of n cells of N species, c species-major
 * (c[i n + k], cell 0 at the bottom), advanced by t with the solver's scheme. */
gs_status gs_column_advance_multi(int n, int nspecies, const double *kappa, double lambda,
                                  double pe, double t, int max_substeps, double *c);


/* ---- Physical control parameters (docs/parameters.md) -------------------- */

/*
 * Inputs in SI units.  delta0 (the maximum flowing-layer depth) is an input:
 * granseg implements no delta0 correlation.  D is taken from `diffusivity`
 * when > 0, else from the closure D = C gamma_dot dbar^2 with C =
 * `diffusion_constant`.  S likewise: `percolation_length` when > 0 (a
 * measured value), else 0.26 ds ln(dl/ds).
 */
typedef struct {
    double ds, dl;             /* small and large diameters [m]            */
    double radius;             /* drum radius R0 [m]                        */
    double omega;              /* rotation rate [rad/s]                     */
    double delta0;             /* maximum flowing-layer depth [m]           */
    double diffusivity;        /* D [m^2/s]; 0: from the closure (< 0 refused) */
    double diffusion_constant; /* C of D = C gamma_dot dbar^2          [0.042] */
    double percolation_length; /* S [m]; 0: from 0.26 ds ln(dl/ds) (< 0 refused) */
    double mean;               /* small-particle volume fraction c     [0.5] */
    double gravity;            /* g [m/s^2]                           [9.81] */
    double fill;               /* fill fraction of the drum           [0.5]  */
    /* the segregation law (docs/model.md s.12): GS_LAW_SIZE (the default),
     * GS_LAW_DENSITY (equal sizes, ds = dl; S_D from percolation_length
     * when > 0, else density_constant ds |ln(rho_s/rho_l)|), GS_LAW_SIZE_DENSITY
     * (law_coef = {A, B}: the large grains rise at gamma_dot ds (1 - c_l)
     * (A + B c_l)), GS_LAW_POLY (Lambda from S as for the size law; g(c) is
     * the caller's, gs_derived.law is then g = 1) */
    int law;
    double rho_s, rho_l;       /* densities of the two species [kg/m^3]; 0: not given */
    double density_constant;   /* C_D of S_D = C_D d ln(rho_h/rho_l); no default (0) */
    double law_coef[2];        /* A, B of GS_LAW_SIZE_DENSITY; no default             */
} gs_physical;

/* Warnings: the inputs are outside the range where the model was tested. */
enum {
    GS_WARN_FR_LOW = 1 << 0,    /* Fr < 1e-4: slumping / avalanching         */
    GS_WARN_FR_HIGH = 1 << 1,   /* Fr > 1e-2: cataracting / centrifuging     */
    GS_WARN_EPS = 1 << 2,       /* eps outside 0.02 .. 0.25 (thin layer)     */
    GS_WARN_SIZE_ORDER = 1 << 3,/* ds >= dl                                  */
    GS_WARN_SIZE_RATIO = 1 << 4,/* dl/ds outside 1.5 .. 3 (S relation)       */
    GS_WARN_DENSITY_IGNORED = 1 << 5, /* densities differ, the size law ignores them */
    GS_WARN_LAST = GS_WARN_DENSITY_IGNORED
};

/*
 * Named segregation laws (docs/model.md s.12), as g(c) of gs_params.law.
 * The small-grain flux is -Lambda eps c (1 - c) g(c); c is the concentration
 * of the first species ("s"): the small one (size), the one of density
 * rho_s (density), the small one (size-density).
 *   GS_LAW_SIZE          g = 1, Lambda from S = 0.26 ds ln(dl/ds) (paper)
 *   GS_LAW_DENSITY       g = +1 (rho_s > rho_l, species s sinks) or -1,
 *                        Lambda from S_D (Xiao et al. 2016)
 *   GS_LAW_SIZE_DENSITY  g = A + B (1 - c), Lambda from ds (Duan et al.
 *                        2021: w_l = gamma_dot ds (1 - c_l)(A + B c_l))
 *   GS_LAW_POLY          the caller's G0..G3
 */
enum { GS_LAW_POLY = 0, GS_LAW_SIZE = 1, GS_LAW_DENSITY = 2, GS_LAW_SIZE_DENSITY = 3 };

/* g(c) of a named law into law[4].  coef: {A, B} for GS_LAW_SIZE_DENSITY
 * (|A + B|, |B| <= 1e3, finite), {G0, G1, G2, G3} for GS_LAW_POLY, unused
 * (may be NULL) for GS_LAW_SIZE and GS_LAW_DENSITY (g = 1: c is the
 * sinking species).  GS_EINVAL for an unknown kind or a bad coefficient. */
gs_status gs_law_named(int kind, const double *coef, double law[4]);

/* The compositions in (0, 1) where g(c) changes sign (no segregation
 * there), ascending, at most max of them written to cstar (to 1e-14);
 * returns their count (0: g keeps its sign, or is 0 everywhere). */
int gs_law_no_segregation(const double law[4], double *cstar, int max);

typedef struct {
    double S;           /* the length in Lambda [m]: 0.26 ds ln(dl/ds) or
                           given (size), S_D (density), ds (size-density) */
    int S_from_closure; /* 1 when S came from 0.26 ds ln(dl/ds)            */
    double gamma_dot;   /* shear rate omega (R0^2/delta0^2 - 1) [1/s]      */
    double dbar;        /* mean diameter c ds + (1 - c) dl [m]             */
    double D;           /* diffusion coefficient [m^2/s]                   */
    int D_from_closure; /* 1 when D came from C gamma_dot dbar^2           */
    double eps, lambda, pe, lambda_pe;
    double froude;      /* omega^2 R0 / g                                  */
    double layer_time;  /* layer crossing time pi eps/(1-eps^2)/omega [s]  */
    double surface_speed; /* u(0, 0) = omega (R0^2/delta0 - delta0) [m/s]  */
    double rotation_period; /* 2 pi / omega [s]                            */
    unsigned warnings;  /* GS_WARN_* bits                                   */
    double law[4];      /* g(c) of the law, for gs_params.law               */
    double c_star;      /* first no-segregation composition, NaN if none    */
} gs_derived;

void gs_physical_default(gs_physical *ph);

/* Derive the model's parameters; GS_EINVAL with a message naming the bad
 * input and its range when an input is not physical. */
gs_status gs_physical_derive(const gs_physical *ph, gs_derived *out, char *msg,
                             size_t len);

/* Fit delta0 = delta_ref (omega/omega_ref)^beta to n measurements (least
 * squares on the logarithms, GSL); beta_err: standard error of beta.
 * GS_EINVAL unless 2 .. 1000 positive pairs with two speeds at least. */
gs_status gs_fit_power_law(const double *omega, const double *delta0, int n, double omega_ref,
                           double *beta, double *delta_ref, double *beta_err);

/*
 * delta0 from a measured surface velocity (PIV, DEM, ...): least squares of
 * eq. 2.3, u(x, 0) = omega (R0^2/delta0 - delta0) sqrt(1 - x^2/R0^2), to n
 * >= 3 points (x[i], u[i]) in SI units, by GSL's nonlinear least squares.
 * delta0_err (standard error) and rms (of the residuals, m/s) may be NULL.
 * GS_EINVAL (too few points, omega or R0 not positive, u flowing uphill) or
 * GS_ECONV, with the reason in msg.
 */
gs_status gs_fit_surface_velocity(const double *x, const double *u, size_t n, double omega,
                                  double radius, double *delta0, double *delta0_err,
                                  double *rms, char *msg, size_t len);

/* Text of one warning bit (static string), NULL for an unknown bit. */
const char *gs_warning_text(unsigned bit);


/* ---- Schedules of a modulated flow (src/schedule.c) ---------------------- */

/* The most phases a schedule may have. */
#define GS_MAX_PHASES 1024

/*
 * Check a schedule for gs_sim_new_modulated (which calls this and returns
 * its status): 1 <= nph <= GS_MAX_PHASES; p->fill = 0.5; every phase's
 * parameters (*p with the phase's eps, lambda, pe) pass gs_params_check;
 * 0 <= rate < 1000; ph[0].t = 0 and the starts increase and fall on time
 * steps (multiples of 2 pi / p->steps_per_rotation); period is 0 or exceeds
 * the last start and falls on a time step.  GS_EINVAL and, when msg is not
 * NULL, a one-line message naming the phase, the bad value and the accepted
 * range (at most len bytes, NUL-terminated).
 */
gs_status gs_schedule_check(const gs_params *p, const gs_phase *ph, int nph,
                            double period, char *msg, size_t len);

/*
 * The phase of the drum turning at omega [rad/s], from the reference case
 * *ref (turning at ref->omega): delta0 = ref->delta0 (omega/ref->omega)^beta,
 * D scaled with the shear rate omega (R0^2/delta0^2 - 1) when
 * ref->diffusivity > 0 (else from the closure), S fixed; out gets that
 * speed's eps, lambda, pe (gs_physical_derive), rate = omega / ref->omega
 * and t = 0.  GS_EINVAL with a message (as gs_params_check) when omega,
 * beta or the derived inputs are out of range.
 */
gs_status gs_phase_at_omega(const gs_physical *ref, double omega, double beta,
                            gs_phase *out, char *msg, size_t len);

/*
 * A sinusoidal speed omega(t) = ref->omega (1 + amplitude sin(2 pi t /
 * period_s)), 0 <= amplitude < 1, period_s in seconds, cut into nphases
 * (2..256) constant phases per period, each at the speed of its middle
 * (gs_phase_at_omega).  Every phase lasts the same whole number of time
 * steps (2 pi / steps_per_rotation, at least one), the one nearest to
 * period_s / nphases, so *period (dimensionless, time scaled by ref->omega)
 * is nphases times that.  ph is the caller's array of at least nphases
 * entries (one when amplitude = 0); *nph gets the count used.  amplitude =
 * 0 gives one phase, the reference itself, and *period = 0 (period_s and
 * nphases are then not used).  Check the result with gs_schedule_check.
 */
gs_status gs_schedule_sine(const gs_physical *ref, double beta, double amplitude,
                           double period_s, int nphases, int steps_per_rotation,
                           gs_phase *ph, int *nph, double *period, char *msg,
                           size_t len);

/*
 * A piecewise-constant speed from a table: omega[k] [rad/s] from time_s[k]
 * [s] (n rows, time_s[0] = 0) to the next row, the starts rounded to the
 * nearest time step; repeating every period_s seconds (rounded likewise)
 * when period_s > 0, the last speed held for ever when period_s = 0.  ph is
 * the caller's array of n entries; *period gets the dimensionless period.
 * Messages name the row (1 = the first).  Check the result with
 * gs_schedule_check (rows rounding to the same step are refused there).
 */
gs_status gs_schedule_table(const gs_physical *ref, double beta, const double *time_s,
                            const double *omega, int n, double period_s,
                            int steps_per_rotation, gs_phase *ph, double *period,
                            char *msg, size_t len);

/* ---- Non-circular drums (src/drum.c; docs/model.md s.14, method.md s.14) -- */

/*
 * A convex, centrally symmetric drum, half full, turning clockwise about its
 * centre.  Lengths are in units of the circumradius R0 (the distance from
 * the axis to the farthest point of the wall): a regular N-gon (N even,
 * N = 4 the square, sides horizontal at t = 0) of circumradius 1, so its
 * apothem is cos(pi/N); a rectangle of half-diagonal 1 and side ratio
 * A = long / short >= 1 (long side horizontal at t = 0); an ellipse of
 * semi-major axis 1 and axis ratio B = major / minor >= 1 (major axis
 * horizontal at t = 0), drawn as the inscribed 1024-gon; GS_SHAPE_CIRCLE
 * here is that 1024-gon with B = 1 (the circular solver is gs_sim_*); or
 * any convex polygon given by its vertices (GS_SHAPE_VERTICES: nv of them,
 * in order either way round, in any unit), centrally symmetric (vertex
 * i + nv/2 the point image of vertex i about their mean), which the drum
 * takes centred on that mean and scaled to circumradius 1, as it is placed
 * at t = 0.  The vertex arrays are the caller's; gs_drum_new copies them.
 */
typedef enum {
    GS_SHAPE_CIRCLE = 0,
    GS_SHAPE_POLYGON,   /* sides = N */
    GS_SHAPE_RECTANGLE, /* ratio = A */
    GS_SHAPE_ELLIPSE,   /* ratio = B */
    GS_SHAPE_VERTICES   /* nv, vx, vz */
} gs_shape_kind;

typedef struct {
    int kind;     /* gs_shape_kind */
    int sides;    /* polygon: 3 .. 4096 */
    double ratio; /* rectangle A or ellipse B: 1 .. 10 */
    int nv;       /* vertices: 3 .. 4096, a convex polygon */
    const double *vx, *vz;
} gs_shape;

/* GS_EINVAL with a one-line message (as gs_params_check) when *s is out of
 * range. */
gs_status gs_shape_check(const gs_shape *s, char *msg, size_t len);

/* Resolution of the drum solver (docs/method.md s.14).  Method 1 (the
 * default) puts the flowing layer on its own grid, fitted to it in the lab
 * frame (columns x levels), and the bed on the drum-frame cells; method 0,
 * the first one, puts everything on the drum-frame cells (columns x levels
 * are then its segregation bins, 64 x 16 in its measurements), and does not
 * converge to the circle (method.md s.14). */
typedef struct {
    gs_shape shape;
    int cells;     /* drum-frame cells across the circumradius (spacing 1/cells) [100] */
    int columns;   /* layer columns along the chord                      [32] */
    int levels;    /* layer levels across its depth                      [16] */
    double cfl;    /* Courant number (method 1: of the fastest-emptying
                      layer cell; 0: at the fastest speed), <= 0.5        [0.4] */
    int seg_every; /* advection steps per segregation step               [16] */
    int method;    /* 1: layer-fitted grid; 0: drum-frame grid only       [1] */
} gs_drum_opts;

void gs_drum_opts_default(gs_drum_opts *o);
gs_status gs_drum_opts_check(const gs_drum_opts *o, char *msg, size_t len);

typedef struct gs_drum gs_drum;

/*
 * Build the drum solver: p gives Lambda, Pe, eps, mean and max_substeps
 * (any fill the circle takes; the law the size law; the circle's
 * resolution fields are not used), o the shape and resolution; a drum that
 * is not centrally symmetric, or a fill other than 0.5, needs method 1.  c = p->mean
 * everywhere, t = 0.  GS_EINVAL with a message naming the value and the
 * accepted range in msg; on failure *out is NULL.
 */
gs_status gs_drum_new(const gs_params *p, const gs_drum_opts *o, gs_drum **out, char *msg,
                      size_t len);
void gs_drum_free(gs_drum *d); /* NULL is a no-op */
/* One step (dt = 2 pi / gs_drum_steps_per_rotation); GS_ENUMERIC if c
 * leaves [0, 1] by more than 1e-9. */
gs_status gs_drum_step(gs_drum *d);
gs_status gs_drum_run_to(gs_drum *d, double t);
/* Diagnostics (Id over the whole material, eq. 5.1, as gs_sim_diag). */
void gs_drum_diag(const gs_drum *d, gs_diag *out);
double gs_drum_time(const gs_drum *d);
long gs_drum_steps(const gs_drum *d);
long gs_drum_steps_per_rotation(const gs_drum *d);
/* Cells of the drum-frame grid, in the frame of the drum at t = 0.  They
 * cover the whole drum: for a centrally symmetric drum half full the half
 * above the chord holds the point reflection of the material below it,
 * c(-X, -Y) = c(X, Y); otherwise the drum above the chord is empty and
 * gs_drum_conc is NaN in a cell holding no material (c of a cell is its
 * material's mean).  The arrays are owned by the handle; gs_drum_conc may
 * be written (initial fields). */
size_t gs_drum_ncells(const gs_drum *d);
double *gs_drum_conc(gs_drum *d);
const double *gs_drum_area(const gs_drum *d);
const double *gs_drum_xc(const gs_drum *d);
const double *gs_drum_yc(const gs_drum *d);
double gs_drum_area_total(const gs_drum *d); /* |D| of the polygon */
double gs_drum_spacing(const gs_drum *d);    /* grid spacing (R0)        */
/* Checkpoints: the initial mass, and the raw state (gs_drum_state: n
 * values; method 0 the cells' field, method 1 the layer cells' masses and
 * the bed's areas and masses) and step count put back into a handle built
 * from the same inputs (GS_EINVAL otherwise); the run then continues bit for
 * bit.  gs_drum_restore also takes a cells' field (gs_drum_ncells values in
 * [0, 1]) as the state to go on from: the way to set an initial field with
 * method 1 (writing gs_drum_conc's array before the next step does the
 * same).  Method 1 reads such a field below the chord only (a mirror
 * drum's material above it being the image of that below; NaN is taken
 * where a cell holds no material). */
double gs_drum_mass0(const gs_drum *d);
const double *gs_drum_state(gs_drum *d, size_t *n);
gs_status gs_drum_restore(gs_drum *d, const double *c, size_t n, long nsteps);
/* The cell holding lab point (x, z) at the current time, -1 outside. */
long gs_drum_locate(const gs_drum *d, double x, double z);
/* The wall's vertices in the lab frame at the current time (at most max;
 * a drum has at most GS_DRUM_MAXV); returns their count. */
#define GS_DRUM_MAXV 4096
int gs_drum_outline(const gs_drum *d, double *x, double *z, int max);
/* Kinematics at time t, lab frame (x along the chord, z up, the origin on
 * the axis): the chord's half-length L(t) = (xl + xr)/2; the chord itself,
 * z = h(t) from x = -xl(t) to xr(t) (h = 0, xl = xr = L for a centrally
 * symmetric drum half full); the layer depth delta(x, t) below it, the
 * stream function psi (u = dpsi/dz, w = -dpsi/dx; psi = r^2/2 in the bed
 * and in the empty drum above the chord) and the velocity. */
double gs_drum_half_chord(const gs_drum *d, double t);
void gs_drum_chord(const gs_drum *d, double t, double *h, double *xl, double *xr);
double gs_drum_layer_depth(const gs_drum *d, double t, double x);
double gs_drum_psi(const gs_drum *d, double t, double x, double z);
void gs_drum_velocity(const gs_drum *d, double t, double x, double z, double *u, double *w);
/*
 * Lobe analysis of the drum's field (docs/method.md s.14): the azimuthal
 * Fourier spectrum of c in the drum's frame on 9 circles about the axis of
 * radius 0.35 .. 0.75 of the inscribed radius (inside the drum for every
 * shape; circles, so that a round core gives no N-fold signal), mode k = k
 * lobes round the whole drum.  The field's central symmetry
 * (the material and its point image, c(-X) = c(X)) leaves only even k.
 * Fields of gs_lobes as gs_sim_lobes, with the same thresholds.
 */
void gs_drum_lobes(const gs_drum *d, gs_lobes *out);

#ifdef __cplusplus
}
#endif
#endif
