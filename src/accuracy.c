/*
 * accuracy.c -- resolution chosen from the case, and the discretisation
 * error of Id from companion runs (docs/method.md s.11).
 *
 * Resolution.  In a column of the flowing layer the steady profile is the
 * logistic c = 1 / (1 + exp(k (z - z0))), k = Lambda Pe / delta0: in the band
 * coordinate X (height delta0 X above the layer bottom at x = 0) its 10-90%
 * width is 4.4 / (Lambda Pe).  Once Lambda Pe is large the front is narrower
 * than a base band (1 / cells), and the steady field is a core of small
 * grains inside one streamline X* with a front about it.  gs_params_auto
 * then adds focus_cells bands about X* (a Lorentzian of half width
 * w = FOCUS_W / (Lambda Pe)), enough that the bands at X* are
 * 1 / (FOCUS_Q Lambda Pe) wide: FOCUS_Q bands per 1 / (Lambda Pe), about
 * 4 FOCUS_Q across the front.  X* is where the enclosed area of the bands
 * that reach the layer is the fraction `mean` of their total, measured on
 * a small probe grid of uniform bands.
 *
 * Below that (Lambda Pe <= 20, no focus) the variance of the field sits in
 * layers at the top and bottom of the flowing layer that get thinner as
 * diffusion weakens, and the band count follows Pe: 40 up to Pe = 10,
 * doubled for every decade of Pe above it (80 at Pe = 100, 160 at 1000).
 * Measured (steady Id, 64 columns, 200 steps, Lambda Pe = 1): 40 bands are
 * 0.3%, 1.8% and 10% low at Pe = 10, 100 and 1000 against the same columns
 * with more bands, the rule's counts 0.3%, 0.4% and 0.2% (docs/method.md
 * s.11, "Bands from Pe").  The band error also grows with eps, about as
 * eps / bands (40 bands at 256 columns and 800 steps, Lambda = 1, Pe = 5:
 * -0.4%, -0.8%, -1.5%, -1.8% at eps = 0.05, 0.1, 0.2, 0.25), so above
 * eps = 0.1 the count is multiplied by eps / 0.1 (100 bands at 0.25), which
 * keeps it where it is at eps = 0.1; at most BASE_MAX in all ("Bands from
 * eps, columns from Pe").  The column error grows with Pe (64 columns,
 * Lambda Pe = 1, eps = 0.1: steady Id +0.5%, +1.1%, +1.5% at Pe = 10, 100,
 * 1000), so the columns are 64 up to Pe = 5 and sqrt(Pe / 5) times as many
 * above, in multiples of 16, at most COL_MAX (96 at Pe = 10, 256 from
 * Pe = 80).  The focus is added to the same base counts: the thin layers
 * at the top and bottom of the flowing layer are there whatever Lambda Pe
 * is, in the transient above all (Lambda Pe = 100, Pe = 1000, eps = 0.1,
 * Id after 2 rotations: 12% low on 40 + 10 bands and 64 columns, 0.65% on
 * 160 + 3 and 256; docs/method.md s.11, "The focus on the base from Pe").
 * The steady state has no such layers: there the base counts move Id by
 * at most 0.16% (Lambda Pe = 100 ... 1000, Pe = 10 ... 1000) for 3 to
 * 1300 times the cost of the steady solve, and gs_params_auto_steady
 * keeps BASE_BANDS and COL_BASE under the focus.
 *
 * Error.  The run and two companions with every resolution halved once and
 * twice (bands, focus bands, columns, steps) give Id_1, Id_2, Id_4.  The
 * scheme is first order overall (the error made mostly where the bands
 * leave the layer, and theta > 1/2 in stiff columns; docs/method.md s.11
 * and s.13), so the bar is Roache's two-grid grid convergence index with
 * that order and the safety factor for an order that is assumed, not
 * verified: Fs |Id_2 - Id_1| / (2^1 - 1),
 * Fs = 3.  The observed order log2((Id_4 - Id_2)/(Id_2 - Id_1)) from the
 * coarse pair is reported, not used: companions at a quarter of the
 * resolution are often pre-asymptotic (observed orders 0.5 ... 3 at the
 * cases of tests/test_errbar.c, where a bar built on them missed the true
 * error in five of eight cases).  Where the differences change sign the bar
 * is Fs max(|Id_2 - Id_1|, |Id_4 - Id_2| / 2).
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gs_internal.h"

#define FOCUS_LAMBDA_PE 20.0 /* focus from here on: front < 4.4 / 20 wide */
#define FOCUS_W 2.0          /* half width of the focus, units 1/(Lambda Pe) */
#define FOCUS_Q 2.0          /* bands per 1/(Lambda Pe) at the focus */
#define GCI_FS 3.0
#define BASE_BANDS 40   /* uniform bands up to Pe = BASE_PE */
#define BASE_PE 10.0
#define BASE_MAX 320    /* the Pe and eps rule's largest count */
#define BASE_EPS 0.1    /* bands times eps / BASE_EPS above it */
#define COL_BASE 64     /* columns up to Pe = COL_PE */
#define COL_PE 5.0
#define COL_MAX 256     /* the Pe rule's largest column count (Pe = 80 and above) */
#define GS_STR_(x) #x
#define GS_STR(x) GS_STR_(x)

/* The uniform band count where there is no focus: BASE_BANDS, doubled per
 * decade of Pe above BASE_PE, times eps / BASE_EPS above BASE_EPS, even
 * (the companions halve it), at most BASE_MAX. */
static int base_bands(double pe, double eps)
{
    double n = BASE_BANDS;
    if (pe > BASE_PE) n *= pow(2.0, log10(pe / BASE_PE));
    if (eps > BASE_EPS) n *= eps / BASE_EPS;
    if (!(n < BASE_MAX)) return BASE_MAX; /* also before lround of an infinite n */
    return 2 * (int)lround(0.5 * n);
}

/* The column count where there is no focus: COL_BASE up to Pe = COL_PE,
 * sqrt(Pe / COL_PE) times as many above, up to a multiple of 16, at most
 * COL_MAX. */
static int base_columns(double pe)
{
    if (!(pe > COL_PE)) return COL_BASE;
    double n = COL_BASE * sqrt(pe / COL_PE);
    if (!(n < COL_MAX)) return COL_MAX;
    return 16 * (int)ceil(n / 16 - 1e-9); /* n < COL_MAX, a multiple of 16 */
}

/*
 * The probe grid's bands: their surfacing areas and edges.  Of the probe's
 * parameters gs_grid_build reads eps, fill, cells, quad_nodes, advection
 * and the counts fixed below, so the bands are the same for every Lambda,
 * Pe and mean: a sweep's cases, which differ in those, each built the same
 * probe when their file was read (and a fuzz execution three).  The last
 * PROBE_KEEP probes are kept (per thread: a file that cycles through a few
 * eps reuses them) and one is used when those five match; X* is then
 * computed from the same sums in the same order, so the result is identical.
 */
#define PROBE_MAX_BANDS 64
_Static_assert(BASE_BANDS <= PROBE_MAX_BANDS, "the probe's bands (BASE_BANDS) must fit");
#define PROBE_KEEP 8
typedef struct {
    int valid, quad_nodes, advection, cells, nreg;
    double eps, fill, total;             /* total: cell by cell, as before */
    double a[PROBE_MAX_BANDS];           /* each band's area */
    double Xe[PROBE_MAX_BANDS + 1];      /* band edges 0 .. nreg */
} probe_bands;

static _Thread_local probe_bands kept[PROBE_KEEP];
static _Thread_local int kept_next; /* the one replaced next (the oldest) */

static int probe_matches(const probe_bands *b, const gs_params *q)
{
    return b->valid && b->eps == q->eps && b->fill == q->fill && b->cells == q->cells &&
           b->quad_nodes == q->quad_nodes && b->advection == q->advection;
}

static gs_status probe_build(const gs_params *q, probe_bands *b)
{
    gs_grid g;
    gs_status st = gs_grid_build(&g, q, 2 * M_PI / q->steps_per_rotation);
    if (st != GS_OK) return st;
    b->eps = q->eps;
    b->fill = q->fill;
    b->cells = q->cells;
    b->quad_nodes = q->quad_nodes;
    b->advection = q->advection;
    b->nreg = g.nreg;
    b->total = 0;
    for (long i = 0; i < g.band_start[g.nreg]; i++) b->total += g.area[i];
    for (int k = 0; k < g.nreg; k++) {
        double a = 0;
        for (long i = g.band_start[k]; i < g.band_start[k + 1]; i++) a += g.area[i];
        b->a[k] = a;
    }
    for (int k = 0; k <= g.nreg; k++) b->Xe[k] = g.Xe[k];
    b->valid = 1;
    gs_grid_free(&g);
    return GS_OK;
}

/* X* / L: the band edge at which the enclosed surfacing area is `mean` of
 * the total, on a probe grid of uniform bands. */
static gs_status focus_streamline(const gs_params *p, double *xs)
{
    gs_params q = *p;
    q.cells = BASE_BANDS; /* the same X* whatever the base bands */
    q.focus_cells = 0;
    q.columns = 16;
    q.steps_per_rotation = 64;
    q.bed_cells_per_step = 1;
    q.threads = 1;
    probe_bands *b = NULL;
    for (int k = 0; k < PROBE_KEEP && !b; k++)
        if (probe_matches(&kept[k], &q)) b = &kept[k];
    if (!b) {
        b = &kept[kept_next];
        b->valid = 0;
        gs_status st = probe_build(&q, b);
        if (st != GS_OK) return st;
        kept_next = (kept_next + 1) % PROBE_KEEP;
    }
    double acc = 0, X = 0.5;
    for (int k = 0; k < b->nreg; k++) {
        double a = b->a[k];
        if (acc + a >= p->mean * b->total) {
            double f = a > 0 ? (p->mean * b->total - acc) / a : 0.5;
            X = (b->Xe[k] + f * (b->Xe[k + 1] - b->Xe[k])) / b->Xe[b->nreg];
            break;
        }
        acc += a;
    }
    *xs = X;
    return GS_OK;
}

int gs_focus_rule(double k, int cells, double u0, double *w)
{
    if (!(k > FOCUS_LAMBDA_PE)) return 0;
    double hw = FOCUS_W / k, need = FOCUS_Q * k - cells;
    if (hw > 1) hw = 1;
    double a0 = atan(-u0 / hw), a1 = atan((1 - u0) / hw);
    int fc = (int)ceil(need * hw * (a1 - a0));
    *w = hw;
    return fc < 1 ? 1 : fc;
}

/* gs_params_auto (steady = 0) and gs_params_auto_steady (steady = 1) */
static gs_status auto_resolution(gs_params *p, char *why, size_t len, int steady)
{
    if (!p) return GS_EINVAL;
    gs_params q = *p; /* the counts set here need not be valid on entry */
    /* uniform bands and columns from Pe and eps; the focus, if any, is
     * added to them, or for the steady state alone to BASE_BANDS and
     * COL_BASE */
    const double k = q.lambda * q.pe;
    const int weak = k <= FOCUS_LAMBDA_PE, fixed = steady && !weak;
    q.cells = fixed ? BASE_BANDS : base_bands(q.pe, q.eps);
    q.columns = fixed ? COL_BASE : base_columns(q.pe);
    q.steps_per_rotation = 200;
    q.max_substeps = 2;
    q.focus_cells = 0;
    char msg[256];
    if (gs_params_check(&q, msg, sizeof msg) != GS_OK) {
        if (why && len) snprintf(why, len, "%s", msg);
        return GS_EINVAL;
    }
    *p = q;
    char rule[160] = "", crule[96] = "";
    if (why && len && fixed) {
        snprintf(rule, sizeof rule, "the steady state's, whatever Pe and eps");
        snprintf(crule, sizeof crule, "the steady state's");
    } else if (why && len) {
        if (!(p->pe > BASE_PE) && !(p->eps > BASE_EPS))
            snprintf(rule, sizeof rule, "Pe = %g <= %g, eps = %g <= %g", p->pe, BASE_PE, p->eps,
                     BASE_EPS);
        else
            snprintf(rule, sizeof rule,
                     "Pe = %g, eps = %g: %d, doubled per decade of Pe above %g, times "
                     "eps/%g above %g%s",
                     p->pe, p->eps, BASE_BANDS, BASE_PE, BASE_EPS, BASE_EPS,
                     p->cells == BASE_MAX ? ", at most " GS_STR(BASE_MAX) : "");
        if (!(p->pe > COL_PE))
            snprintf(crule, sizeof crule, "Pe <= %g", COL_PE);
        else
            snprintf(crule, sizeof crule, "%d sqrt(Pe/%g) in multiples of 16%s", COL_BASE,
                     COL_PE, p->columns == COL_MAX ? ", at most " GS_STR(COL_MAX) : "");
    }
    if (weak) {
        if (why && len)
            snprintf(why, len,
                     "Lambda Pe = %g <= %g: the front is at least 4 bands wide; "
                     "%d uniform bands (%s), %d columns (%s), 200 steps per rotation, "
                     "2 column sub-steps",
                     k, FOCUS_LAMBDA_PE, p->cells, rule, p->columns, crule);
        return GS_OK;
    }
    double xs;
    gs_status st = focus_streamline(p, &xs);
    if (st != GS_OK) return st;
    double w = 1;
    int fc = gs_focus_rule(k, p->cells, xs, &w);
    p->focus_cells = fc;
    p->focus_x = xs;
    p->focus_width = w;
    if (why && len)
        snprintf(why, len,
                 "Lambda Pe = %g > %g: the front (%.3g of the layer) is thinner than "
                 "4 bands; %d uniform bands (%s) plus %d about the streamline X/L = %.4f "
                 "that encloses the fraction mean = %g of the surfacing area (half width "
                 "%.3g), %.0f bands per 1/(Lambda Pe) there; %d columns (%s), 200 steps "
                 "per rotation, 2 column sub-steps",
                 k, FOCUS_LAMBDA_PE, 4.4 / k, p->cells, rule, fc, xs, p->mean, w, FOCUS_Q,
                 p->columns, crule);
    return GS_OK;
}

gs_status gs_params_auto(gs_params *p, char *why, size_t len)
{
    return auto_resolution(p, why, len, 0);
}

gs_status gs_params_auto_steady(gs_params *p, char *why, size_t len)
{
    return auto_resolution(p, why, len, 1);
}

static int halve(int n, int lo)
{
    int h = n / 2;
    return h < lo ? lo : h;
}

gs_status gs_params_coarse(const gs_params *p, int level, int coarsen_steps,
                           gs_params *out)
{
    if (!p || !out || level < 0 || level > 4) return GS_EINVAL;
    *out = *p;
    for (int l = 0; l < level; l++) {
        out->cells = halve(out->cells, 4);
        out->focus_cells = out->focus_cells > 0 ? halve(out->focus_cells, 1) : 0;
        out->columns = halve(out->columns, 4);
        if (coarsen_steps && out->steps_per_rotation % 2 == 0 &&
            out->steps_per_rotation / 2 >= 8)
            out->steps_per_rotation /= 2;
    }
    return gs_params_check(out, NULL, 0);
}

gs_status gs_params_refine(const gs_params *p, int k, gs_params *out)
{
    if (!p || !out || k < 1 || k > GS_REFINE_MAX) return GS_EINVAL;
    const int n[5] = {p->cells, p->focus_cells, p->columns, p->steps_per_rotation,
                      p->max_substeps};
    for (int i = 0; i < 5; i++)
        if (n[i] < 0 || n[i] > INT_MAX / k) return GS_EINVAL;
    if (out != p) *out = *p;
    out->cells = n[0] * k;
    out->focus_cells = n[1] * k;
    out->columns = n[2] * k;
    out->steps_per_rotation = n[3] * k;
    out->max_substeps = n[4] * k;
    return GS_OK;
}

gs_status gs_id_error_split(double id1, double id2, double id4, double ids, double *err,
                            double *order)
{
    gs_status st = gs_id_error(id1, id2, id4, err, order);
    if (st != GS_OK) return st;
    if (!(ids == ids)) return GS_ENUMERIC;
    /* opposite signs: the joint bar rests on a cancellation of the two; it
     * claims no more of it than the smaller of them allows */
    double es = ids - id1, et = (id2 - id1) - es;
    if ((es > 0 && et < 0) || (es < 0 && et > 0)) {
        double b = GCI_FS * fmin(fabs(es), fabs(et));
        if (b > *err) *err = b;
    }
    return GS_OK;
}

gs_status gs_id_error(double id1, double id2, double id4, double *err,
                      double *order)
{
    if (!err) return GS_EINVAL;
    if (!(id1 == id1 && id2 == id2 && id4 == id4)) return GS_ENUMERIC;
    double d12 = id2 - id1, d24 = id4 - id2, p = NAN;
    if (d12 != 0 && d24 != 0 && (d12 > 0) == (d24 > 0)) {
        p = log2(d24 / d12);
        *err = GCI_FS * fabs(d12);
    } else {
        *err = GCI_FS * fmax(fabs(d12), 0.5 * fabs(d24));
    }
    if (order) *order = p;
    return GS_OK;
}
