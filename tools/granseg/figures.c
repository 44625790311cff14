/*
 * figures.c -- `granseg figures OUTDIR [--quick]`: solve the cases of the
 * paper's figures 3, 4, 7, 8, 9, 10 and 11 (Schlick et al., J. Fluid Mech.
 * 2015) and the supplementary-movie case, draw them, and write
 * OUTDIR/index.html putting each picture beside the claim it checks, with
 * the numbers measured here.
 *
 * Every case starts mixed (c = 0.5) and runs on the library's default
 * resolution; cases run in parallel (OpenMP, one simulation per thread,
 * grids shared per eps through gs_plan).  Figure 11 is the paper's grid of
 * 42 steady states (Lambda Pe = 0.1 ... 100 x Pe = 1 ... 50), solved
 * directly at the automatic resolution with error bars, one series per Pe.
 * --quick divides every run length by 8 and solves figure 11 on 20 bands
 * without error bars (a smoke test, not the paper's figures).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "plotcmd.h"

#define MAXSNAP 6
#define ID_EVERY 0.05 /* rotations between Id samples */

typedef struct {
    double lambda, pe, eps, rotations;
    int nsnap;
    double snaps[MAXSNAP];
    /* results */
    gs_sim *s;
    plot_cells pc; /* the cells of s, for the maps */
    double *snapc; /* nsnap x ncells */
    int nid;
    double *id_t, *id; /* t (dimensionless) and Id */
    double id_end, id_prev; /* Id at the end and one rotation earlier */
    int failed;
} fcase;

/* The figures' cases; [0..2] fig 3, [3..5] fig 7, [6..14] fig 9 (row Pe,
 * column Lambda Pe; the Pe = 10 row is fig 3).  Figure 11 is the paper's
 * grid of steady states, solved directly (fig11_solve). */
enum { F3 = 0, F7 = 3, F9 = 6, NCASE = 15 };
static const double lp9[3] = {1, 5, 20}, pe9[3] = {2, 10, 50};
enum { NLP11 = 7, NPE11 = 6 };
static const double lp11[NLP11] = {0.1, 0.3, 1, 3, 10, 30, 100};
static const double pe11[NPE11] = {1, 2, 5, 10, 20, 50};

static void set_case(fcase *c, double lambda, double pe, double eps, double rot)
{
    memset(c, 0, sizeof *c);
    c->lambda = lambda;
    c->pe = pe;
    c->eps = eps;
    c->rotations = rot;
    c->nsnap = 1;
    c->snaps[0] = rot;
}

static void make_cases(fcase *c, double scale)
{
    const double l3[3] = {2, 0.5, 0.1}, e7[3] = {0.05, 0.1, 0.2};
    for (int k = 0; k < 3; k++) {
        set_case(&c[F3 + k], l3[k], 10, 0.1, 8 * scale);
        double s3[5] = {0.25, 0.5, 1, 4, 8};
        c[F3 + k].nsnap = 5;
        for (int j = 0; j < 5; j++) c[F3 + k].snaps[j] = s3[j] * scale;
        /* equal eps t at the end: 16, 8 and 4 rotations */
        set_case(&c[F7 + k], 1, 5, e7[k], 0.8 / e7[k] * scale);
    }
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) { /* steady takes ~ Pe: 8, (fig 3), 40 rotations */
            fcase *f = &c[F9 + 3 * r + q];
            if (r == 1) { *f = c[F3 + 2 - q]; continue; }
            set_case(f, lp9[q] / pe9[r], pe9[r], 0.1, (r == 0 ? 8 : 40) * scale);
        }
}

/* Run one case on a shared plan, keeping snapshots and Id(t). */
static int run_case(fcase *c, const gs_plan *pl)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = c->lambda;
    p.pe = c->pe;
    p.eps = c->eps;
    p.threads = 1;
    if (gs_sim_new_with_plan(&p, pl, &c->s) != GS_OK || cells_of_sim(c->s, &c->pc) != 0) return -1;
    size_t n = gs_sim_ncells(c->s);
    int nid = (int)lround(c->rotations / ID_EVERY) + 1;
    c->snapc = malloc((size_t)c->nsnap * n * sizeof(double));
    c->id_t = malloc((size_t)nid * sizeof(double));
    c->id = malloc((size_t)nid * sizeof(double));
    if (!c->snapc || !c->id_t || !c->id) return -1;
    int js = 0;
    for (int k = 0; k < nid; k++) {
        double rot = k * ID_EVERY;
        if (gs_sim_run_to(c->s, rot * TWO_PI) != GS_OK) return -1;
        gs_diag d;
        gs_sim_diag(c->s, &d);
        c->id_t[k] = d.t;
        c->id[k] = d.id;
        while (js < c->nsnap && fabs(c->snaps[js] - rot) < 0.5 * ID_EVERY)
            memcpy(c->snapc + (size_t)js++ * n, gs_sim_conc(c->s), n * sizeof(double));
    }
    c->nid = nid;
    c->id_end = c->id[nid - 1];
    int back = (int)lround(1 / ID_EVERY);
    c->id_prev = c->id[nid - 1 - (back < nid ? back : nid - 1)];
    return js == c->nsnap ? 0 : -1;
}

static int is_copy(int k)
{
    return k >= F9 + 3 && k < F9 + 6; /* the Pe = 10 row of fig 9 is fig 3 */
}

/* The grids of eps = 0.05, 0.1, 0.2, shared by the cases; they must outlive
 * the simulations (freed in free_all). */
static gs_plan *pl[3];

static int run_all(fcase *c)
{
    double eps[3] = {0.05, 0.1, 0.2};
    for (int e = 0; e < 3; e++) {
        gs_params p;
        gs_params_default(&p);
        p.eps = eps[e];
        if (gs_plan_new(&p, &pl[e]) != GS_OK) {
            cli_msg("cannot build the grid for eps = %g", eps[e]);
            return -1;
        }
    }
    int bad = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(| : bad)
    for (int k = NCASE - 1; k >= 0; k--) { /* long runs (fig 9, Pe = 50) first */
        if (is_copy(k)) continue;
        int e = c[k].eps < 0.07 ? 0 : c[k].eps < 0.15 ? 1 : 2;
        c[k].failed = run_case(&c[k], pl[e]) != 0;
        bad |= c[k].failed;
    }
    for (int k = F9 + 3; k < F9 + 6; k++) c[k] = c[F3 + 2 - (k - F9 - 3)];
    if (bad) cli_msg("a figure case failed to run");
    return bad ? -1 : 0;
}

static void free_all(fcase *c)
{
    for (int k = 0; k < NCASE; k++) {
        if (is_copy(k)) continue;
        cells_free(&c[k].pc);
        gs_sim_free(c[k].s);
        free(c[k].snapc);
        free(c[k].id_t);
        free(c[k].id);
    }
    for (int e = 0; e < 3; e++) {
        gs_plan_free(pl[e]);
        pl[e] = NULL;
    }
}

/* ---- drawing -------------------------------------------------------------- */

static const double curve_rgb[3][3] = {{0.0, 0.35, 0.75}, {0.8, 0.15, 0.1}, {0.2, 0.6, 0.2}};

/* How the figures are drawn: PNG width in pixels (0: print size at
 * PLOT_DPI) and smooth shading of the maps (--width, --smooth). */
static double fig_png;
static int fig_smooth;

/* A map of snapshot j of case c (no colour bar), titled with label. */
static void panel_map(plot_map *m, const fcase *c, int j, const char *label, int axes)
{
    plot_map_init(m);
    map_on_cells(m, &c->pc, c->snapc + (size_t)j * gs_sim_ncells(c->s), fig_smooth);
    m->lambda = c->lambda;
    m->pe = c->pe;
    m->eps = c->eps;
    m->rotation = c->snaps[j];
    m->colorbar = 0;
    m->axes = axes;
    m->label = label;
}

/* Height of a panel of width w (with or without axes). */
static double panel_h(double w, int axes)
{
    plot_map m;
    plot_map_init(&m);
    m.colorbar = 0;
    m.axes = axes;
    return plot_map_height(&m, w);
}

static void panel(cairo_t *cr, const fcase *c, int j, const char *label, double x,
                  double y, double w, double h, int axes)
{
    plot_map m;
    panel_map(&m, c, j, label, axes);
    plot_map_draw(cr, &m, x, y, w, h);
}

static void path_in(char *buf, size_t len, const char *dir, const char *name)
{
    snprintf(buf, len, "%s/%s", dir, name);
}

/* The format the figures are being drawn in (--format draws them once per
 * format): "png", "pdf" or "svg". */
static const char *fig_ext = "png";

static void fig_path(char *buf, size_t len, const char *dir, const char *stem)
{
    snprintf(buf, len, "%s/%s.%s", dir, stem, fig_ext);
}

/* The figure's title, centred in the top TITLE_H points of the page. */
#define TITLE_H 14.0
static void page_title(cairo_t *cr, double w, const char *s)
{
    cairo_set_source_rgb(cr, 0, 0, 0);
    plot_text(cr, w / 2, 2, plot_sty.title, 0.5, 0, 0, s);
}

/* Room the figures' colour bar takes below the panels. */
#define CBAR_H (plot_sty.bar + 2.7 * plot_sty.label + 4)

static int fig3(const char *dir, const fcase *c)
{
    char path[4200];
    fig_path(path, sizeof path, dir, "fig3");
    double w = PLOT_COL2, pw = w / 3, ph = panel_h(pw, 0), h = TITLE_H + 5 * ph + CBAR_H;
    plot_page pg;
    if (page_open_pt(&pg, path, w, h, fig_png) != 0) return -1;
    page_title(pg.cr, w, "Figure 3: Pe = 10, \u03b5 = 0.1, from mixed; columns \u039b = 2, 0.5, 0.1");
    for (int q = 0; q < 3; q++)
        for (int j = 0; j < 5; j++) {
            char lab[96];
            snprintf(lab, sizeof lab, "\u039b = %g, t = %g rot.", c[F3 + q].lambda, c[F3 + q].snaps[j]);
            panel(pg.cr, &c[F3 + q], j, lab, q * pw, TITLE_H + j * ph, pw, ph, 0);
        }
    plot_colorbar_h(pg.cr, CMAP_SEQ, w / 2, TITLE_H + 5 * ph + 2, w / 3);
    return page_close(&pg);
}

static int fig4(const char *dir, const fcase *c)
{
    char path[4200];
    fig_path(path, sizeof path, dir, "fig4");
    plot_map m;
    panel_map(&m, &c[F3], 0, NULL, 1);
    m.colorbar = 1;
    m.streamlines = 1;
    m.x0 = -1.02; m.x1 = 1.02; m.z0 = -0.25; m.z1 = 0.01;
    return plot_map_file(path, &m, PLOT_COL2, fig_png);
}

static int fig7(const char *dir, const fcase *c)
{
    char path[4200];
    fig_path(path, sizeof path, dir, "fig7");
    double w = PLOT_COL2, pw = w / 3, ph = panel_h(pw, 1), h = TITLE_H + ph + CBAR_H;
    plot_page pg;
    if (page_open_pt(&pg, path, w, h, fig_png) != 0) return -1;
    page_title(pg.cr, w, "Figure 7: steady state, \u039b = 1, Pe = 5");
    for (int q = 0; q < 3; q++) {
        char lab[96];
        snprintf(lab, sizeof lab, "\u03b5 = %g, t = %g rot.", c[F7 + q].eps, c[F7 + q].rotations);
        panel(pg.cr, &c[F7 + q], 0, lab, q * pw, TITLE_H, pw, ph, 1);
    }
    plot_colorbar_h(pg.cr, CMAP_SEQ, w / 2, TITLE_H + ph + 2, w / 3);
    return page_close(&pg);
}

/* Profiles c(z) at x = 0 of the final states of n cases into a chart box. */
static void profiles(cairo_t *cr, const fcase *const *cs, int n, const char *const *labels,
                     const char *title, double x, double y, double w, double h)
{
    enum { NZ = 2000 };
    static double z[3][NZ], cv[3][NZ];
    plot_series se[3];
    plot_mark mk[3];
    for (int k = 0; k < n; k++) {
        field_ref fr = {cs[k]->s, cs[k]->snapc + (size_t)(cs[k]->nsnap - 1) * gs_sim_ncells(cs[k]->s)};
        int m = field_profile(&fr, NZ, z[k], cv[k]);
        se[k] = (plot_series){cv[k], z[k], m, {curve_rgb[k][0], curve_rgb[k][1], curve_rgb[k][2]}, 0, 0, labels[k]};
        mk[k] = (plot_mark){-cs[k]->eps, 0, {curve_rgb[k][0], curve_rgb[k][1], curve_rgb[k][2]}};
    }
    plot_chart ch;
    plot_chart_init(&ch);
    ch.title = title;
    ch.xlabel = "c (small particles)";
    ch.ylabel = "z/R\u2080";
    ch.xmin = 0; ch.xmax = 1; ch.ymin = -1; ch.ymax = 0;
    ch.s = se; ch.ns = n; ch.legend = 3;
    ch.marks = mk; ch.nmarks = n;
    plot_chart_draw(cr, &ch, x, y, w, h);
}

static int fig8(const char *dir, const fcase *c)
{
    char path[4200];
    fig_path(path, sizeof path, dir, "fig8");
    plot_page pg;
    double W = PLOT_COL2, H = 0.42 * W, wa = 0.42 * W, wb = W - wa;
    if (page_open_pt(&pg, path, W, H, fig_png) != 0) return -1;
    const fcase *cs[3] = {&c[F7], &c[F7 + 1], &c[F7 + 2]};
    const char *lab[3] = {"\u03b5 = 0.05", "\u03b5 = 0.1", "\u03b5 = 0.2"};
    profiles(pg.cr, cs, 3, lab, "(a) x = 0, steady (dashed: z = -\u03b5)", 0, 0, wa, H);
    double *et[3];
    plot_series se[3], si[3];
    for (int k = 0; k < 3; k++) {
        const fcase *f = cs[k];
        et[k] = malloc((size_t)f->nid * sizeof(double));
        if (!et[k]) { for (int j = 0; j < k; j++) free(et[j]); page_close(&pg); return -1; }
        for (int i = 0; i < f->nid; i++) et[k][i] = f->eps * f->id_t[i];
        se[k] = (plot_series){et[k], f->id, f->nid, {curve_rgb[k][0], curve_rgb[k][1], curve_rgb[k][2]}, 0, 0, lab[k]};
        si[k] = (plot_series){f->id_t, f->id, f->nid, {curve_rgb[k][0], curve_rgb[k][1], curve_rgb[k][2]}, 0, 0, NULL};
    }
    plot_chart ch;
    plot_chart_init(&ch);
    ch.title = "(b) Id against \u03b5t; inset: against t";
    ch.xlabel = "\u03b5t";
    ch.ylabel = "Id";
    ch.ymin = 0; ch.ymax = 0.4;
    ch.s = se; ch.ns = 3; ch.legend = 1;
    plot_chart_draw(pg.cr, &ch, wa, 0, wb, H);
    double ix = wa + 0.44 * wb, iy = 0.30 * H, iw = 0.52 * wb, ih = 0.5 * H; /* the inset */
    cairo_rectangle(pg.cr, ix, iy, iw, ih);
    cairo_set_source_rgb(pg.cr, 1, 1, 1);
    cairo_fill(pg.cr);
    plot_chart in;
    plot_chart_init(&in);
    in.xlabel = "t";
    in.ylabel = "Id";
    in.ymin = 0; in.ymax = 0.4;
    in.s = si; in.ns = 3;
    plot_chart_draw(pg.cr, &in, ix, iy, iw, ih);
    for (int k = 0; k < 3; k++) free(et[k]);
    return page_close(&pg);
}

static int fig9(const char *dir, const fcase *c)
{
    char path[4200];
    fig_path(path, sizeof path, dir, "fig9");
    double w = PLOT_COL2, pw = w / 3, ph = panel_h(pw, 0), hp = 0.9 * pw;
    double h = TITLE_H + 3 * ph + CBAR_H + hp;
    plot_page pg;
    if (page_open_pt(&pg, path, w, h, fig_png) != 0) return -1;
    page_title(pg.cr, w, "Figure 9: steady state, \u03b5 = 0.1; columns \u039bPe = 1, 5, 20; rows Pe = 2, 10, 50");
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) {
            const fcase *f = &c[F9 + 3 * r + q];
            char lab[96];
            snprintf(lab, sizeof lab, "\u039b = %g, Pe = %g (%g rot.)", f->lambda, f->pe, f->rotations);
            panel(pg.cr, f, f->nsnap - 1, lab, q * pw, TITLE_H + r * ph, pw, ph, 0);
        }
    plot_colorbar_h(pg.cr, CMAP_SEQ, w / 2, TITLE_H + 3 * ph + 2, w / 3);
    const char *lab[3] = {"Pe = 2", "Pe = 10", "Pe = 50"};
    for (int q = 0; q < 3; q++) {
        const fcase *cs[3] = {&c[F9 + q], &c[F9 + 3 + q], &c[F9 + 6 + q]};
        char t[64];
        snprintf(t, sizeof t, "\u039bPe = %g, x = 0", lp9[q]);
        profiles(pg.cr, cs, 3, lab, t, q * pw, h - hp, pw, hp);
    }
    return page_close(&pg);
}

static int fig10(const char *dir, const fcase *c)
{
    char path[4200];
    fig_path(path, sizeof path, dir, "fig10");
    plot_series se[9];
    double *x[9];
    char lab[9][48];
    int rc = 0;
    for (int k = 0; k < 9; k++) {
        const fcase *f = &c[F9 + k];
        x[k] = malloc((size_t)f->nid * sizeof(double));
        if (!x[k]) rc = -1;
        for (int i = 0; x[k] && i < f->nid; i++) x[k][i] = f->id_t[i] / f->pe;
        snprintf(lab[k], sizeof lab[k], "\u039bPe = %g, Pe = %g", lp9[k % 3], pe9[k / 3]);
        se[k] = (plot_series){x[k], f->id, x[k] ? f->nid : 0,
                              {curve_rgb[k % 3][0], curve_rgb[k % 3][1], curve_rgb[k % 3][2]},
                              k / 3, 0, lab[k]};
    }
    plot_page pg;
    double W = PLOT_COL2, H = 0.45 * W;
    if (rc == 0 && page_open_pt(&pg, path, W, H, fig_png) == 0) {
        plot_chart ch;
        plot_chart_init(&ch);
        ch.title = "Figure 10: Id against t/Pe, \u03b5 = 0.1 (solid Pe = 2, dashed 10, dotted 50)";
        ch.xlabel = "t/Pe";
        ch.ylabel = "Id";
        ch.xmin = 0; ch.xmax = 5; ch.ymin = 0; ch.ymax = 1;
        ch.s = se; ch.ns = 9; ch.legend = 5;
        plot_chart_draw(pg.cr, &ch, 0, 0, W, H);
        rc = page_close(&pg);
    } else rc = -1;
    for (int k = 0; k < 9; k++) free(x[k]);
    return rc;
}

/* Figure 11: the steady states of the paper's grid (Lambda Pe x Pe, eps =
 * 0.1) solved directly (gs_sim_steady, the automatic resolution as granseg
 * steady and sweep --steady use), with their error bars. */
typedef struct {
    double id[NLP11][NPE11], err[NLP11][NPE11];
    int failed;
} f11_grid;

static void fig11_solve(f11_grid *g, int quick)
{
    int bad = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(| : bad)
    for (int k = NLP11 * NPE11 - 1; k >= 0; k--) { /* large Lambda Pe (continuation) first */
        int i = k / NPE11, j = k % NPE11;
        gs_params p;
        gs_params_default(&p);
        p.pe = pe11[j];
        p.lambda = lp11[i] / pe11[j];
        p.threads = 1;
        gs_sim *s = NULL;
        gs_idest ie;
        gs_diag d;
        if (quick) { /* a smoke test: 20 bands, no error bars */
            p.cells = 20;
            p.columns = 32;
            p.steps_per_rotation = 100;
            p.max_substeps = 2;
        }
        int ok = (quick || gs_params_auto_steady(&p, NULL, 0) == GS_OK) && gs_sim_new(&p, &s) == GS_OK &&
                 gs_sim_steady(s, 200, NULL) == GS_OK;
        if (ok && !quick) ok = gs_sim_steady_error(s, 200, &ie) == GS_OK;
        else ie.err = NAN;
        if (ok) gs_sim_diag(s, &d);
        g->id[i][j] = ok ? d.id : NAN;
        g->err[i][j] = ok ? ie.err : NAN;
        bad |= !ok;
        gs_sim_free(s);
    }
    g->failed = bad;
}

/* summary.csv of the steady Id of every eps = 0.1 case (fig 9's time-stepped
 * ones and fig 11's steady states), and figure 11. */
static int fig11(const char *dir, const fcase *c, const f11_grid *g)
{
    char path[4200];
    path_in(path, sizeof path, dir, "summary.csv");
    FILE *fp = fopen(path, "w");
    if (!fp) { cli_msg("cannot write %s", path); return -1; }
    fputs("lambda,pe,eps,LambdaPe,method,rotations,Id_steady,Id_err,Id_one_rotation_earlier\n", fp);
    for (int k = F9; k < NCASE; k++) {
        const fcase *f = &c[k];
        fprintf(fp, "%g,%g,%g,%g,time stepping,%g,%.8g,,%.8g\n", f->lambda, f->pe, f->eps,
                f->lambda * f->pe, f->rotations, f->id_end, f->id_prev);
    }
    double lp[NLP11 * NPE11], id[NLP11 * NPE11], pe[NLP11 * NPE11];
    int n = 0;
    for (int i = 0; i < NLP11; i++)
        for (int j = 0; j < NPE11; j++) {
            fprintf(fp, "%.15g,%g,0.1,%g,steady,,%.8g,%.3e,\n", lp11[i] / pe11[j], pe11[j],
                    lp11[i], g->id[i][j], g->err[i][j]);
            lp[n] = lp11[i];
            pe[n] = pe11[j];
            id[n++] = g->id[i][j];
        }
    if (fclose(fp) != 0) { cli_msg("cannot write %s", path); return -1; }
    fig_path(path, sizeof path, dir, "fig11");
    return sweep_plot(lp, id, pe, n, path,
                      "Figure 11: steady Id (solved directly), \u03b5 = 0.1", fig_png);
}

/* ---- index.html ----------------------------------------------------------- */

/* Largest |Id_a - Id_b| over eps t of the fig 7 runs (linear interpolation). */
/* ---- figure 12: modulated flow ----------------------------------------- */

static void html_fig(FILE *fp, const char *img, const char *claim);

typedef struct {
    int fe;
    gs_sim *s;
    plot_cells pc;
    gs_lobes lb;
    double id;
    int failed;
} mcase;

/* Lambda = 2, Pe = 10, mean 1/3; eps = 0.1 for the first half of each of fE
 * modulation periods per rotation, 0.05 for the second (eq. 6.1). */
static int run_mod(mcase *m, double rot)
{
    gs_params p;
    gs_params_default(&p);
    p.mean = 1.0 / 3;
    p.threads = 1;
    p.steps_per_rotation = 2 * m->fe * (int)ceil(200.0 / (2 * m->fe));
    double T = TWO_PI / m->fe;
    gs_phase ph[2] = {{0, 0.1, 2, 10, 1}, {T / 2, 0.05, 2, 10, 1}};
    if (gs_sim_new_modulated(&p, ph, 2, T, &m->s) != GS_OK || cells_of_sim(m->s, &m->pc) != 0)
        return -1;
    if (gs_sim_run_to(m->s, rot * TWO_PI) != GS_OK) return -1;
    gs_sim_lobes(m->s, &m->lb);
    gs_diag d;
    gs_sim_diag(m->s, &d);
    m->id = d.id;
    return 0;
}

static int fig12(const char *dir, mcase *m, double rot)
{
    char path[4200];
    fig_path(path, sizeof path, dir, "fig12");
    double w = PLOT_COL2, pw = w / 4, ph = panel_h(pw, 0), h = 2 * TITLE_H + 2 * ph + CBAR_H;
    plot_page pg;
    if (page_open_pt(&pg, path, w, h, fig_png) != 0) return -1;
    page_title(pg.cr, w, "Figure 12: \u03b5 switched 0.1 / 0.05 fE times per rotation; \u039b = 2, Pe = 10, mean 1/3");
    char sub[160];
    snprintf(sub, sizeof sub, "after %g rotation%s from mixed; panels: the dominant lobe mode and its share "
             "of the fluctuation power", rot, rot == 1 ? "" : "s");
    plot_text(pg.cr, w / 2, TITLE_H, plot_sty.label, 0.5, 0, 0, sub);
    for (int k = 0; k < 8; k++) {
        char lab[128];
        /* the dominant mode and its own share, or that none stands out */
        if (m[k].lb.dominant_mode > 0)
            snprintf(lab, sizeof lab, "fE = %d: mode %d (%.0f%%)", m[k].fe, m[k].lb.dominant_mode,
                     100 * m[k].lb.strength);
        else
            snprintf(lab, sizeof lab, "fE = %d: no dominant mode", m[k].fe);
        plot_map mp;
        plot_map_init(&mp);
        map_on_cells(&mp, &m[k].pc, gs_sim_conc(m[k].s), fig_smooth);
        mp.lambda = 2;
        mp.pe = 10;
        mp.eps = 0.1;
        mp.rotation = rot;
        mp.colorbar = 0;
        mp.axes = 0;
        mp.label = lab;
        plot_map_draw(pg.cr, &mp, (k % 4) * pw, 2 * TITLE_H + (k / 4) * ph, pw, ph);
    }
    plot_colorbar_h(pg.cr, CMAP_SEQ, w / 2, 2 * TITLE_H + 2 * ph + 2, w / 3);
    return page_close(&pg);
}

static void html_12(FILE *fp, const mcase *m, double rot)
{
    html_fig(fp, "fig12.png", "<h2>Figure 12</h2><p><b>Paper:</b> switching &epsilon; between 0.1 and 0.05 (eq. 6.1) "
             "with forcing frequency f<sub>E</sub>: even f<sub>E</sub> gives f<sub>E</sub>/2 lobes, odd f<sub>E</sub> a radial "
             "core without distinct lobes (slight incursions of large particles).</p><p><b>Measured</b> by the lobe analysis "
             "(azimuthal Fourier modes of c on bed arcs; 0 = no mode stands out):</p><ul>");
    for (int k = 0; k < 8; k++)
        fprintf(fp, "<li>f<sub>E</sub> = %d: dominant mode %d (strongest %d, %.0f%% of the power, RMS %.3f), I<sub>d</sub> %.3f</li>",
                m[k].fe, m[k].lb.dominant_mode, m[k].lb.peak_mode, 100 * m[k].lb.strength, m[k].lb.rms, m[k].id);
    fprintf(fp, "</ul><p>After %g rotations from mixed.</p></div></div>\n", rot);
}

static double collapse_gap(const fcase *a, const fcase *b, double t_from)
{
    double gap = 0;
    for (int i = 0; i < a->nid; i++) {
        double et = a->eps * a->id_t[i];
        if (et < t_from) continue;
        for (int j = 1; j < b->nid; j++) {
            double e0 = b->eps * b->id_t[j - 1], e1 = b->eps * b->id_t[j];
            if (et < e0 || et > e1) continue;
            double v = b->id[j - 1] + (b->id[j] - b->id[j - 1]) * (et - e0) / (e1 - e0);
            gap = fmax(gap, fabs(a->id[i] - v));
            break;
        }
    }
    return gap;
}

/* Id of case c at rotation r. */
static double id_at(const fcase *c, double r)
{
    int k = (int)lround(r / ID_EVERY);
    return c->id[k < c->nid ? k : c->nid - 1];
}

static void html_fig(FILE *fp, const char *img, const char *claim)
{
    fprintf(fp, "<div class=fig><img src=\"%s\"><div class=claim>%s", img, claim);
}

static void html_3(FILE *fp, const fcase *c)
{
    html_fig(fp, "fig3.png", "<h2>Figure 3</h2><p><b>Paper:</b> small particles gather in the centre of the bed, large near the wall; "
             "segregation is strongest for the largest &Lambda; and steady after about 1 rotation; the middle &Lambda; takes about 4 "
             "rotations; the smallest shows only a weak core after about 4 rotations.  (The paper does not give its three &Lambda;; "
             "chosen here: 2, 0.5, 0.1.)</p><p><b>Measured</b> I<sub>d</sub> at 1 / 4 / 8 rotations:</p><ul>");
    for (int q = 0; q < 3; q++) {
        const fcase *f = &c[F3 + q];
        fprintf(fp, "<li>&Lambda; = %g: %.3f / %.3f / %.3f</li>", f->lambda, id_at(f, 1), id_at(f, 4), id_at(f, 8));
    }
    fputs("</ul></div></div>\n", fp);
}

static void html_8(FILE *fp, const fcase *c)
{
    html_fig(fp, "fig8.png", "<h2>Figure 8</h2><p><b>Paper:</b> (a) the three x = 0 profiles agree in the bed z/R<sub>0</sub> &lt; -&epsilon; "
             "and differ near the surface; (b) I<sub>d</sub> tends to about 0.3 for all three, and the curves collapse against &epsilon;t.</p>"
             "<p><b>Measured</b> final I<sub>d</sub>: ");
    for (int k = 0; k < 3; k++) fprintf(fp, "&epsilon; = %g: %.3f%s", c[F7 + k].eps, c[F7 + k].id_end, k < 2 ? ", " : ". ");
    fprintf(fp, "Largest gap between the curves against &epsilon;t (&epsilon;t &ge; 0.5): %.3f (0.05 vs 0.1), %.3f (0.2 vs 0.1).</p></div></div>\n",
            collapse_gap(&c[F7], &c[F7 + 1], 0.5), collapse_gap(&c[F7 + 2], &c[F7 + 1], 0.5));
}

static void html_9_11(FILE *fp, const fcase *c, const f11_grid *g)
{
    html_fig(fp, "fig9.png", "<h2>Figure 9</h2><p><b>Paper:</b> for equal &Lambda;Pe (a column) the steady patterns and the x = 0 "
             "profiles are nearly the same whatever Pe.  (Values of the paper's grid are not legible in our copy; chosen here: "
             "&Lambda;Pe = 1, 5, 20 and Pe = 2, 10, 50.)</p><p><b>Measured</b> steady I<sub>d</sub> (Pe = 2 / 10 / 50):</p><ul>");
    for (int q = 0; q < 3; q++)
        fprintf(fp, "<li>&Lambda;Pe = %g: %.3f / %.3f / %.3f</li>", lp9[q], c[F9 + q].id_end, c[F9 + 3 + q].id_end, c[F9 + 6 + q].id_end);
    fputs("</ul></div></div>\n", fp);
    html_fig(fp, "fig10.png", "<h2>Figure 10</h2><p><b>Paper:</b> I<sub>d</sub>(t) for equal &Lambda;Pe collapse when time is "
             "rescaled by Pe; the largest &Lambda;Pe segregates most.</p></div></div>\n");
    double slope_lo = INFINITY, slope_hi = -INFINITY, spread_max = 0, lp_spread = 0;
    for (int j = 0; j < NPE11; j++) {
        double sl = log(g->id[1][j] / g->id[0][j]) / log(lp11[1] / lp11[0]);
        slope_lo = fmin(slope_lo, sl);
        slope_hi = fmax(slope_hi, sl);
    }
    for (int i = 0; i < NLP11; i++) {
        double lo = INFINITY, hi = -INFINITY;
        for (int j = 0; j < NPE11; j++) {
            lo = fmin(lo, g->id[i][j]);
            hi = fmax(hi, g->id[i][j]);
        }
        if ((hi - lo) / hi > spread_max) {
            spread_max = (hi - lo) / hi;
            lp_spread = lp11[i];
        }
    }
    fprintf(fp, "<div class=fig><img src=\"fig11.png\"><div class=claim><h2>Figure 11</h2><p><b>Paper:</b> steady I<sub>d</sub> "
            "depends only on &Lambda;Pe, grows as (&Lambda;Pe)<sup>2</sup> for &Lambda;Pe &lt; O(1) and tends to 1 for large "
            "&Lambda;Pe.</p><p><b>Measured</b>: the 42 steady states of the paper's grid (&Lambda;Pe = 0.1 &hellip; 100, Pe = 1, 2, 5, "
            "10, 20, 50) solved directly (<code>granseg steady</code>, automatic resolution; data and error bars in "
            "<a href=\"summary.csv\">summary.csv</a>): slope of log I<sub>d</sub> between &Lambda;Pe = 0.1 and 0.3: %.2f to %.2f "
            "over Pe; I<sub>d</sub> at &Lambda;Pe = 100: %.3f (Pe = 1) to %.3f (Pe = 50); the largest spread over Pe at one "
            "&Lambda;Pe: %.0f%% at &Lambda;Pe = %g.</p></div></div>\n",
            slope_lo, slope_hi, g->id[NLP11 - 1][0], g->id[NLP11 - 1][NPE11 - 1], 100 * spread_max, lp_spread);
}

static int write_index(const char *dir, const fcase *c, const f11_grid *g, const mcase *m,
                       double mrot, double seconds, int quick)
{
    char path[4200];
    path_in(path, sizeof path, dir, "index.html");
    FILE *fp = fopen(path, "w");
    if (!fp) { cli_msg("cannot write %s", path); return -1; }
    fprintf(fp, "<!doctype html><meta charset=utf-8><title>granseg: the paper's figures</title>\n"
            "<style>body{font-family:sans-serif;max-width:1400px;margin:auto}.fig{display:flex;gap:1em;"
            "align-items:flex-start;border-top:1px solid #ccc;padding:1em 0}.fig img{max-width:62%%}.claim{flex:1}</style>\n"
            "<h1>granseg %s: figures of Schlick et al. (J. Fluid Mech. 2015)</h1>\n"
            "<p>Every case starts mixed (c = 0.5) at the default resolution. %s"
            "Made by <code>granseg figures</code> in %.1f s wall clock.  Colour: sequential Oklab map, dark = large particles "
            "(c = 0), yellow = small (c = 1); dashed curve: bottom of the flowing layer z = -&epsilon;&radic;(1-x&sup2;).</p>\n",
            gs_version(), quick ? "<b>--quick: run lengths divided by 8; these are not the paper's states.</b> " : "", seconds);
    html_3(fp, c);
    html_fig(fp, "fig4.png", "<h2>Figure 4</h2><p><b>Paper:</b> close-up of the flowing layer after 1/4 rotation (first column of "
             "figure 3): particles enter the layer mixed on the left and segregate as they flow left to right. Solid curves: "
             "streamlines of the mean flow (level sets of the stream function, equal flux between neighbours).</p></div></div>\n");
    html_fig(fp, "fig7.png", "<h2>Figure 7</h2><p><b>Paper:</b> for the same &Lambda; and Pe the steady patterns for &epsilon; = 0.05, "
             "0.1, 0.2 are qualitatively alike. Runs end at the same &epsilon;t &asymp; 5.</p></div></div>\n");
    html_8(fp, c);
    html_9_11(fp, c, g);
    html_12(fp, m, mrot);
    fprintf(fp, "<div class=fig><img src=\"movie.gif\"><div class=claim><h2>Supplementary movie</h2><p>&epsilon; = 0.1, "
            "&Lambda; = 1.5, Pe = 30, 1.5 rotations from mixed, 40 frames per rotation.</p></div></div>\n");
    return fclose(fp) == 0 ? 0 : -1;
}

/* --format png,pdf,svg: each at most once; -1 after a message. */
static int parse_formats(const char *v, const char **out, int *n)
{
    static const char *known[3] = {"png", "pdf", "svg"};
    int seen[3] = {0}, k = 0;
    for (const char *p = v;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        int f = -1;
        for (int j = 0; j < 3; j++)
            if (len == 3 && strncmp(p, known[j], 3) == 0) f = j;
        if (f < 0 || seen[f]) {
            cli_msg("--format: '%.*s' is %s: accepted png, pdf, svg, each once (e.g. png,pdf)",
                    (int)len, p, f < 0 ? "not a format" : "given twice");
            return -1;
        }
        seen[f] = 1;
        out[k++] = known[f];
        if (!e) break;
        p = e + 1;
    }
    *n = k;
    return 0;
}

void figures_usage(FILE *fp)
{
    fputs("usage: granseg figures OUTDIR [--quick] [--format LIST] [--width PX] [--smooth]\n"
          "                      [--quiet] [--progress|--no-progress]\n"
          "\n"
          "Runs the cases of the paper's figures and draws them in OUTDIR, with an\n"
          "index.html that sets each beside the paper's claim (docs/gallery.md).  Each\n"
          "is laid out at a journal's column width (85 mm; 180 mm for multi-panel ones)\n"
          "with 7-9 pt text; maps are drawn from the exact cell polygons.\n"
          "  --quick             the test mode: every run 8 times shorter and figure 11\n"
          "                      on a coarse grid, about 10 s: a check of the pipeline,\n"
          "                      not the paper's figures\n"
          "  --format LIST       figure formats, comma-separated: png, pdf, svg (vector);\n"
          "                      the PNGs are always drawn (index.html shows them) [png]\n"
          "  --width PX          PNG width in pixels, 200 to 8000, for screens [300 dpi]\n"
          "  --smooth            shade the maps smoothly between the cells\n"
          "  --quiet             print nothing on success\n"
          CLI_PROGRESS_HELP, fp);
}

int cmd_figures(int argc, char **argv)
{
    const char *dir = NULL;
    int quick = 0, quiet = 0, progress = PROGRESS_AUTO, nfmt = 1;
    const char *fmts[3] = {"png"};
    for (int i = 2; i < argc; i++) {
        const char *v;
        if (strcmp(argv[i], "--quick") == 0) quick = 1;
        else if ((v = cli_opt_value(argc, argv, &i, "--format"))) {
            if (cli_missing(v) || parse_formats(v, fmts, &nfmt) != 0) return EXIT_USAGE;
        }
        else if ((v = cli_opt_value(argc, argv, &i, "--width"))) {
            if (cli_real("--width", v, &fig_png) != 0) return EXIT_USAGE;
            if (!(fig_png >= 200 && fig_png <= 8000)) {
                cli_msg("--width = %g is out of range: accepted 200 to 8000 pixels", fig_png);
                return EXIT_USAGE;
            }
        }
        else if (strcmp(argv[i], "--smooth") == 0) fig_smooth = 1;
        else if (strcmp(argv[i], "--quiet") == 0) quiet = 1;
        else if (cli_progress_flag(argv[i], &progress)) continue;
        else if (strncmp(argv[i], "--", 2) != 0 && !dir) dir = argv[i];
        else { cli_msg("unknown option '%s' for figures (see granseg figures --help)", argv[i]); return EXIT_USAGE; }
    }
    if (!dir) { cli_msg("figures needs an output directory (granseg figures OUTDIR)"); return EXIT_USAGE; }
    if (ensure_dir(dir) != 0) return EXIT_USAGE;
    double t0 = cli_now();
    cli_progress pg; /* by stage: the cases, figure 12's runs, the figures, the movie */
    cli_progress_init(&pg, progress, "figures", "stages", 4, 0);
    static fcase c[NCASE];
    make_cases(c, quick ? 0.125 : 1);
    int rc = run_all(c);
    static f11_grid g11;
    fig11_solve(&g11, quick);
    if (g11.failed) {
        cli_msg("a figure 11 steady state failed");
        rc = -1;
    }
    cli_progress_tick(&pg, 1, 1);
    static mcase m[8];
    double mrot = quick ? 1 : 6;
    int mbad = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(| : mbad)
    for (int k = 0; k < 8; k++) {
        m[k].fe = k + 1;
        m[k].failed = run_mod(&m[k], mrot) != 0;
        mbad |= m[k].failed;
    }
    if (mbad) {
        cli_msg("a figure 12 case failed to run");
        rc = -1;
    }
    double ts = cli_now() - t0;
    cli_progress_tick(&pg, 2, 1);
    char path[4200];
    path_in(path, sizeof path, dir, "movie.gif");
    gs_params mp;
    gs_params_default(&mp);
    mp.lambda = 1.5; mp.pe = 30; mp.eps = 0.1;
    /* the PNGs always (index.html shows them), then the other formats */
    for (int f = -1; f < nfmt && rc == 0; f++) {
        if (f >= 0 && strcmp(fmts[f], "png") == 0) continue;
        fig_ext = f < 0 ? "png" : fmts[f];
        rc = fig3(dir, c) | fig4(dir, c) | fig7(dir, c) | fig8(dir, c) | fig9(dir, c) |
             fig10(dir, c) | fig11(dir, c, &g11) | fig12(dir, m, mrot);
    }
    fig_ext = "png";
    cli_progress_tick(&pg, 3, 1);
    if (rc == 0) rc = movie_write(&mp, quick ? 0.25 : 1.5, 40, CMAP_SEQ, path);
    pg.done = 4;
    if (rc == 0) cli_progress_end(&pg);
    double all = cli_now() - t0;
    if (rc == 0) rc = write_index(dir, c, &g11, m, mrot, all, quick);
    free_all(c);
    for (int k = 0; k < 8; k++) {
        cells_free(&m[k].pc);
        gs_sim_free(m[k].s);
    }
    if (rc != 0) return EXIT_RUNTIME;
    if (!quiet)
        printf("granseg: %d cases time-stepped and %d steady states solved in %.1f s, figures "
               "drawn; %.1f s in all; see %s/index.html\n",
               NCASE - 3 + 8, NLP11 * NPE11, ts, all, dir);
    return 0;
}
