/*
 * sweep_cases.c -- the options of `granseg sweep` and its case list:
 *   --cases FILE.csv                 one case per row (model or SI physical)
 *   --lambda R --pe R [--eps R]      the product of the three sets
 *   --lambda-pe R --pe R [--eps R]   Lambda = LambdaPe / Pe for every Pe
 * and the drum's shape of every case (--shape, or a case-file column
 * shape: circle, square, polygon:N, rectangle:A, ellipse:B), or N species
 * for every case (--sizes, --fractions).
 * where a set R is a list "0.5,1,2", a linear range "lin:A:B:N" or a
 * logarithmic range "log:A:B:N".  Every value is checked; bad input gets a
 * one-line message naming it (with the file line) and exit 2 upstream.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "drum.h"
#include "io_csv.h"
#include "params.h"
#include "run.h"
#include "sweep.h"

#define MAX_SET 4096
/* a sweep of more cases is refused unless --force (a product of three
 * 4096-value sets would otherwise fill the memory before it is rejected) */
#define MAX_CASES 1000000

static int add_case(sw_opts *o, const sw_case *c)
{
    static size_t cap;
    if (o->ncases == 0) cap = 0;
    if (o->ncases >= MAX_CASES && !o->force) {
        cli_msg("the sweep has more than %d cases: above the limit; split it, or --force",
                MAX_CASES);
        return -1;
    }
    if (o->ncases == cap) {
        size_t nc = cap ? 2 * cap : 64;
        sw_case *v = realloc(o->cases, nc * sizeof *v);
        if (!v) {
            cli_msg("out of memory for %zu cases", nc);
            return -1;
        }
        o->cases = v;
        cap = nc;
    }
    o->cases[o->ncases++] = *c;
    return 0;
}

/* A set of values: list, lin:A:B:N or log:A:B:N. */
static int parse_set(const char *flag, const char *text, double *v, int *n)
{
    int lin = strncmp(text, "lin:", 4) == 0, lg = strncmp(text, "log:", 4) == 0;
    if (!lin && !lg) return cli_list(flag, text, v, MAX_SET, n);
    double a, b;
    int cnt;
    char sa[64], sb[64], sn[64];
    /* one message: the range as a whole (not also the part that failed) */
    char *e1, *e2, *e3;
    int parts = sscanf(text + 4, "%63[^:]:%63[^:]:%63s", sa, sb, sn) == 3;
    if (parts) {
        a = strtod(sa, &e1);
        b = strtod(sb, &e2);
        long nl = strtol(sn, &e3, 10);
        parts = *e1 == 0 && *e2 == 0 && *e3 == 0 && e1 != sa && e2 != sb && e3 != sn &&
                isfinite(a) && isfinite(b) && nl > -1000000 && nl < 1000000;
        cnt = (int)nl;
    }
    if (!parts) {
        cli_msg("%s: '%s' is not a range: lin:A:B:N or log:A:B:N, A and B numbers, N a whole "
                "number", flag, text);
        return -1;
    }
    if (cnt < 1 || cnt > MAX_SET || (cnt == 1 && a != b)) {
        cli_msg("%s: N = %d in '%s' is out of range: accepted 2 to %d (1 when A = B)", flag,
                cnt, text, MAX_SET);
        return -1;
    }
    if (lg && !(a > 0 && b > 0)) {
        cli_msg("%s: '%s': a logarithmic range needs A > 0 and B > 0", flag, text);
        return -1;
    }
    for (int i = 0; i < cnt; i++) {
        double f = cnt == 1 ? 0 : (double)i / (cnt - 1);
        v[i] = lin ? a + f * (b - a) : exp(log(a) + f * (log(b) - log(a)));
    }
    if (cnt > 1) v[cnt - 1] = b;
    *n = cnt;
    return 0;
}

/* Check one case's parameters; where = "" or "FILE:LINE: ". */
static int check_case(const gs_params *p, const char *where)
{
    char msg[256];
    if (gs_params_check(p, msg, sizeof msg) == GS_OK) return 0;
    cli_msg("%s%s", where, msg);
    return -1;
}

/* text kept once in o->texts (the cases point into them); NULL out of memory */
static const char *keep_text(sw_opts *o, const char *text)
{
    for (int i = 0; i < o->ntexts; i++)
        if (strcmp(o->texts[i], text) == 0) return o->texts[i];
    char **t = realloc(o->texts, (size_t)(o->ntexts + 1) * sizeof *t);
    if (!t) return NULL;
    o->texts = t;
    if (!(t[o->ntexts] = strdup(text))) return NULL;
    return t[o->ntexts++];
}

/* The case's shape from text (circle or a drum's); where = "" or
 * "FILE:LINE: ", label the flag or column.  Drum cases take the size law
 * and not --steady (gs_drum_new). */
static int set_shape(sw_opts *o, sw_case *c, const char *text, const char *where,
                     const char *label)
{
    char msg[320];
    memset(&c->shape, 0, sizeof c->shape);
    c->shape_text = "circle";
    if (!text || strcmp(text, "circle") == 0) return 0;
    if (strchr(text, ',')) {
        cli_msg("%s%s '%.40s' is not known: accepted circle, square, rectangle:A, polygon:N, "
                "ellipse:B, file:PATH (no commas)", where, label, text);
        return -1;
    }
    if (drum_shape_text(label, text, &c->shape, msg, sizeof msg) != 0) {
        cli_msg("%s%s", where, msg);
        return -1;
    }
    if (!(c->shape_text = keep_text(o, text))) {
        cli_msg("out of memory for the shape %.40s", text);
        return -1;
    }
    if (o->nsp) {
        cli_msg("%s%s %s: --sizes runs circular drums only (no shape but circle)", where, label,
                text);
        return -1;
    }
    if (o->steady || !gs_params_size_law(&c->p)) {
        cli_msg("%s%s %s: drum cases take the size law and time stepping only (no --steady, "
                "no --law)", where, label, text);
        return -1;
    }
    o->shaped = 1;
    return 0;
}

/* ---- the CSV of cases ---- */

enum { C_LAMBDA, C_PE, C_EPS, C_MEAN, C_LPE, C_DS, C_DL, C_RADIUS, C_OMEGA, C_DELTA0,
       C_DIFF, C_DCONST, C_SHAPE, NCOL };
static const char *col_names[NCOL] = {"lambda", "pe", "eps", "mean", "lambdape", "ds",
                                      "dl", "radius", "omega", "delta0", "diffusivity",
                                      "diffusion_constant", "shape"};

typedef struct {
    csv_file f;
    int pos[NCOL]; /* field index of each known column, -1 if absent */
    int physical;
} csv_head;

static int parse_header(csv_head *h)
{
    const char *file = h->f.path;
    int lineno = h->f.head_line;
    for (int c = 0; c < NCOL; c++) h->pos[c] = csv_col(&h->f, col_names[c]);
    if (h->pos[C_LPE] < 0) h->pos[C_LPE] = csv_col(&h->f, "lambda_pe");
    int model = h->pos[C_LAMBDA] >= 0 || h->pos[C_LPE] >= 0 || h->pos[C_PE] >= 0;
    int phys = 0;
    for (int c = C_DS; c <= C_DCONST; c++) phys |= h->pos[c] >= 0;
    if (model && phys) {
        cli_msg("%s:%d: bad header: give the model columns (lambda,pe,eps) or the physical "
                "ones (ds,dl,radius,omega,delta0[,diffusivity]), not both", file, lineno);
        return -1;
    }
    h->physical = phys;
    const int need_m[] = {C_PE}, need_p[] = {C_DS, C_DL, C_RADIUS, C_OMEGA, C_DELTA0};
    const int *need = phys ? need_p : need_m;
    int nneed = phys ? 5 : 1;
    for (int k = 0; k < nneed; k++)
        if (h->pos[need[k]] < 0) {
            cli_msg("%s:%d: bad header: no column '%s' (expected lambda,pe[,eps,mean] or "
                    "ds,dl,radius,omega,delta0[,diffusivity,mean])", file, lineno,
                    col_names[need[k]]);
            return -1;
        }
    if (!phys && (h->pos[C_LAMBDA] >= 0) == (h->pos[C_LPE] >= 0)) {
        cli_msg("%s:%d: bad header: give exactly one of the columns 'lambda' and 'LambdaPe'",
                file, lineno);
        return -1;
    }
    if (h->pos[C_DIFF] >= 0 && h->pos[C_DCONST] >= 0) {
        cli_msg("%s:%d: bad header: give diffusivity or diffusion_constant, not both", file,
                lineno);
        return -1;
    }
    return 0;
}

/* Value of known column c in the row: 1 found, 0 absent or empty, -1 bad. */
static int cell(const csv_head *h, int c, double *v)
{
    return csv_real(&h->f, h->pos[c], v);
}

static int need_cell(const csv_head *h, int c, double *v)
{
    return csv_need_real(&h->f, h->pos[c], v);
}

static int phys_row(const csv_head *h, sw_case *c, int *warned)
{
    gs_physical *ph = &c->ph;
    gs_physical_default(ph);
    ph->mean = c->p.mean;
    if (need_cell(h, C_DS, &ph->ds) || need_cell(h, C_DL, &ph->dl) ||
        need_cell(h, C_RADIUS, &ph->radius) || need_cell(h, C_OMEGA, &ph->omega) ||
        need_cell(h, C_DELTA0, &ph->delta0) || cell(h, C_DIFF, &ph->diffusivity) < 0 ||
        cell(h, C_DCONST, &ph->diffusion_constant) < 0)
        return -1;
    gs_derived d;
    char msg[256];
    if (gs_physical_derive(ph, &d, msg, sizeof msg) != GS_OK) {
        cli_msg("%s:%d: %s", h->f.path, h->f.line, msg);
        return -1;
    }
    for (unsigned b = 1; b <= GS_WARN_SIZE_RATIO && !*warned; b <<= 1)
        if (d.warnings & b) {
            cli_msg("warning: %s:%d (and maybe more rows): %s", h->f.path, h->f.line,
                    gs_warning_text(b));
            *warned = 1;
        }
    c->physical = 1;
    c->p.lambda = d.lambda;
    c->p.pe = d.pe;
    c->p.eps = d.eps;
    return 0;
}

static int parse_row(sw_opts *o, const csv_head *h, int *warned)
{
    sw_case c;
    memset(&c, 0, sizeof c);
    c.p = o->base;
    if (cell(h, C_MEAN, &c.p.mean) < 0) return -1;
    if (h->physical && (o->law == GS_LAW_DENSITY || o->law == GS_LAW_SIZE_DENSITY)) {
        cli_msg("%s: --law density and size-density need Lambda from their own inputs: give "
                "the cases as lambda,pe,eps (granseg params --law ... prints them)", h->f.path);
        return -1;
    }
    if (h->physical && o->nsp) {
        cli_msg("%s: --sizes needs the cases as lambda,pe,eps (Lambda of N species is built "
                "on S of the smallest and largest size, docs/model.md s.13)", h->f.path);
        return -1;
    }
    if (h->physical) {
        if (phys_row(h, &c, warned)) return -1;
    } else {
        double lpe = 0;
        if (need_cell(h, C_PE, &c.p.pe)) return -1;
        if (h->pos[C_LAMBDA] >= 0 && need_cell(h, C_LAMBDA, &c.p.lambda)) return -1;
        if (h->pos[C_LPE] >= 0) {
            if (need_cell(h, C_LPE, &lpe)) return -1;
            if (!(c.p.pe > 0)) { /* lambda = LambdaPe / pe needs pe > 0 */
                cli_msg("%s:%d: pe = %g is out of range: accepted 1e-6 <= pe <= 1e6", h->f.path,
                        h->f.line, c.p.pe);
                return -1;
            }
            c.p.lambda = lpe / c.p.pe;
        }
        if (cell(h, C_EPS, &c.p.eps) < 0) return -1;
    }
    char where[4200];
    snprintf(where, sizeof where, "%s:%d: ", h->f.path, h->f.line);
    if (check_case(&c.p, where)) return -1;
    const char *sh = o->shape;
    char text[64];
    if (h->pos[C_SHAPE] >= 0) { /* trimmed; an empty field: --shape, or the circle */
        const char *t = csv_text(&h->f, h->pos[C_SHAPE]);
        while (*t == ' ' || *t == '\t') t++;
        size_t n = strlen(t);
        while (n > 0 && (t[n - 1] == ' ' || t[n - 1] == '\t')) n--;
        if (n >= sizeof text) n = sizeof text - 1; /* too long for any shape: refused */
        memcpy(text, t, n);
        text[n] = 0;
        if (n > 0) sh = text;
    }
    if (set_shape(o, &c, sh, where, h->pos[C_SHAPE] >= 0 ? "shape" : "--shape")) return -1;
    return add_case(o, &c);
}

static int read_cases(sw_opts *o, const char *file)
{
    csv_head h;
    if (csv_open(&h.f, file) != 0) return -1;
    int rc = parse_header(&h), warned = 0;
    while (rc == 0 && (rc = csv_next(&h.f)) == 1) rc = parse_row(o, &h, &warned);
    csv_close(&h.f);
    if (rc == 0 && o->ncases == 0) {
        cli_msg("--cases: %s holds no cases", file);
        rc = -1;
    }
    return rc;
}

/* ---- sets on the command line ---- */

typedef struct {
    double lam[MAX_SET], pe[MAX_SET], eps[MAX_SET];
    int nlam, npe, neps, lpe; /* lpe: lam holds Lambda Pe */
} sets;

static int expand_sets(sw_opts *o, const sets *s)
{
    double n = (double)s->neps * s->nlam * s->npe;
    if (n > MAX_CASES && !o->force) {
        cli_msg("the sweep would have %.0f cases (%d x %d x %d): above the limit of %d; "
                "split it, or --force", n, s->nlam, s->npe, s->neps, MAX_CASES);
        return -1;
    }
    for (int e = 0; e < s->neps; e++)
        for (int a = 0; a < s->nlam; a++)
            for (int b = 0; b < s->npe; b++) {
                sw_case c;
                memset(&c, 0, sizeof c);
                c.p = o->base;
                c.p.eps = s->eps[e];
                c.p.pe = s->pe[b];
                c.p.lambda = s->lpe ? s->lam[a] / s->pe[b] : s->lam[a];
                if (check_case(&c.p, "") || set_shape(o, &c, o->shape, "", "--shape") ||
                    add_case(o, &c))
                    return -1;
            }
    return 0;
}

/* ---- options ---- */

static const char *sweep_help =
    "usage: granseg sweep --cases FILE.csv --out DIR [options]\n"
    "       granseg sweep --lambda SET --pe SET [--eps SET] --out DIR [options]\n"
    "       granseg sweep --lambda-pe SET --pe SET [--eps SET] --out DIR [options]\n"
    "\n"
    "Runs every case from a mixed state until Id is steady and writes\n"
    "DIR/summary.csv (one row per case) and the journal DIR/cases.done; the\n"
    "same command started again resumes.  Under mpirun, rank 0 hands out cases\n"
    "to the other ranks.  SET: a list 0.5,1,2 | lin:A:B:N | log:A:B:N.\n"
    "FILE.csv: header lambda,pe[,eps,mean] (or LambdaPe instead of lambda), or\n"
    "ds,dl,radius,omega,delta0[,diffusivity|diffusion_constant,mean] in SI;\n"
    "either with a column shape (circle, square, polygon:N, ...; empty: --shape).\n"
    "\n"
    "  --mean C              mean small-particle concentration      [0.5]\n"
    "  --shape SHAPE         drum of every case: circle, square, polygon:N,\n"
    "                        rectangle:A, ellipse:B, file:PATH (granseg run --shape) [circle]\n"
    "  --grid N              drum cases: cells across the circumradius [100]\n"
    "  --sizes D1,..,DN --fractions F1,..,FN   N species in every case (granseg\n"
    "                        run --sizes; lambda,pe,eps cases, circular drums)\n"
    "  --law LAW             segregation law of every case, as granseg run's:\n"
    "                        size, density, size-density:A,B, poly:G0,G1,..\n"
    "                        (density and size-density with lambda,pe,eps cases)\n"
    "  --tol T               steady: relative change of Id per rotation [2e-4]\n"
    "  --window W            ... below T for W rotations in a row    [2]\n"
    "  --min-rotations R     run at least R rotations                [4]\n"
    "  --max-rotations R     stop a case after R rotations           [60]\n"
    "  --threads K           cases in parallel (0 = all cores)       [0]\n"
    "  --case-output         also write DIR/cases/NNNNNN/id.csv\n"
    "  --output-every R      id.csv interval of --case-output, and the\n"
    "                        drum cases' Id sampling for t_steady    [0.05]\n"
    "  --progress            progress line on stderr (default: on a terminal)\n"
    "  --no-progress         never a progress line\n"
    "  --quiet               no final line on stdout\n"
    "  --json                the final line as a JSON object (docs/formats.md)\n"
    "  --no-share-plans      build the grid and matrix for every case\n"
    "  --fresh               discard DIR/cases.done and start over\n"
    "  --retry-failed        run the failed cases of the journal again\n"
    "  --cells N --focus-cells N --columns N --steps-per-rotation M\n"
    "  --bed-cells-per-step K --quad-nodes K --max-substeps K\n"
    "                        resolution, as for granseg run: what is not given\n"
    "                        is chosen per case from Lambda Pe, eps, fill, mean\n"
    "  --refine K            each case's chosen counts times K, 1..16   [1]\n"
    "  --no-error-estimate   no Id_err column (skips the companion runs)\n"
    "  --force               run above the limits: 1e6 cases, 600 s to build a\n"
    "                        case's grid (estimated; docs/robustness.md)\n"
    "  --steady              Id_steady solved directly (granseg steady: the fixed\n"
    "                        point of the time stepping, tens of times faster and\n"
    "                        exact where the time stepping has not settled);\n"
    "                        t_steady is then empty, rotations is 0 (or what the\n"
    "                        fallback time-stepped, capped by --max-rotations),\n"
    "                        Id_err from steady states at 1/2 and 1/4 resolution\n"
    "\n"
    "Exit status: 0 all cases done, 1 a case failed (or an I/O error),\n"
    "2 bad usage or input, 3 interrupted by SIGINT/SIGTERM (run the same\n"
    "command again to resume).\n";

void sweep_usage(FILE *fp)
{
    fputs(sweep_help, fp);
}

/* The sets given on the command line (parse_flag's *given). */
enum { G_LAMBDA = 1u << 0, G_PE = 1u << 1, G_EPS = 1u << 2, G_LPE = 1u << 3, G_PLAIN_LAMBDA = 1u << 4 };

static int parse_flag(int argc, char **argv, int *i, sw_opts *o, sets *s,
                      const char **file, unsigned *given)
{
    const char *v;
    gs_params *p = &o->base;
    if ((v = cli_opt_value(argc, argv, i, "--cases"))) *file = v;
    else if ((v = cli_opt_value(argc, argv, i, "--lambda-pe"))) {
        *given |= G_LAMBDA | G_LPE;
        return parse_set("--lambda-pe", v, s->lam, &s->nlam);
    } else if ((v = cli_opt_value(argc, argv, i, "--lambda"))) {
        *given |= G_LAMBDA | G_PLAIN_LAMBDA;
        return parse_set("--lambda", v, s->lam, &s->nlam);
    } else if ((v = cli_opt_value(argc, argv, i, "--pe"))) {
        *given |= G_PE;
        return parse_set("--pe", v, s->pe, &s->npe);
    } else if ((v = cli_opt_value(argc, argv, i, "--eps"))) {
        *given |= G_EPS;
        return parse_set("--eps", v, s->eps, &s->neps);
    }
    else if ((v = cli_opt_value(argc, argv, i, "--out"))) o->out = v;
    else if ((v = cli_opt_value(argc, argv, i, "--shape"))) o->shape = v;
    else if ((v = cli_opt_value(argc, argv, i, "--grid"))) return cli_int("--grid", v, &o->drum_grid);
    else if ((v = cli_opt_value(argc, argv, i, "--mean"))) {
        o->mean_given = 1;
        return cli_real("--mean", v, &p->mean);
    }
    else if ((v = cli_opt_value(argc, argv, i, "--sizes"))) return species_sizes(v, o->sizes, &o->nsp);
    else if ((v = cli_opt_value(argc, argv, i, "--fractions")))
        return species_fractions(v, o->fracs, &o->nfrac);
    else if ((v = cli_opt_value(argc, argv, i, "--law"))) {
        gs_physical lp;
        gs_physical_default(&lp);
        if (cli_law(v, &lp, p->law) != 0) return -1;
        o->law = lp.law;
        return 0;
    }
    else if ((v = cli_opt_value(argc, argv, i, "--tol"))) return cli_real("--tol", v, &o->tol);
    else if ((v = cli_opt_value(argc, argv, i, "--window"))) return cli_int("--window", v, &o->window);
    else if ((v = cli_opt_value(argc, argv, i, "--min-rotations"))) return cli_int("--min-rotations", v, &o->min_rot);
    else if ((v = cli_opt_value(argc, argv, i, "--max-rotations"))) return cli_int("--max-rotations", v, &o->max_rot);
    else if ((v = cli_opt_value(argc, argv, i, "--threads"))) return cli_int("--threads", v, &o->threads);
    else if ((v = cli_opt_value(argc, argv, i, "--output-every"))) return cli_real("--output-every", v, &o->output_every);
    else if ((v = cli_opt_value(argc, argv, i, "--cells"))) {
        o->res_given |= RES_CELLS;
        return cli_int("--cells", v, &p->cells);
    } else if ((v = cli_opt_value(argc, argv, i, "--columns"))) {
        o->res_given |= RES_COLUMNS;
        return cli_int("--columns", v, &p->columns);
    } else if ((v = cli_opt_value(argc, argv, i, "--focus-cells"))) {
        o->res_given |= RES_FOCUS;
        return cli_int("--focus-cells", v, &p->focus_cells);
    } else if ((v = cli_opt_value(argc, argv, i, "--steps-per-rotation"))) {
        o->res_given |= RES_STEPS;
        return cli_int("--steps-per-rotation", v, &p->steps_per_rotation);
    }
    else if ((v = cli_opt_value(argc, argv, i, "--bed-cells-per-step"))) return cli_int("--bed-cells-per-step", v, &p->bed_cells_per_step);
    else if ((v = cli_opt_value(argc, argv, i, "--quad-nodes"))) return cli_int("--quad-nodes", v, &p->quad_nodes);
    else if ((v = cli_opt_value(argc, argv, i, "--max-substeps"))) {
        o->res_given |= RES_SUBSTEPS;
        return cli_int("--max-substeps", v, &p->max_substeps);
    }
    else if (strcmp(argv[*i], "--no-error-estimate") == 0) o->error_estimate = 0;
    else if ((v = cli_opt_value(argc, argv, i, "--refine"))) return cli_refine(v, &o->refine);
    else if (strcmp(argv[*i], "--case-output") == 0) o->case_output = 1;
    else if (strcmp(argv[*i], "--steady") == 0) o->steady = 1;
    else if (strcmp(argv[*i], "--progress") == 0) o->progress = 1;
    else if (strcmp(argv[*i], "--no-progress") == 0) o->progress = -1;
    else if (strcmp(argv[*i], "--quiet") == 0) o->quiet = 1;
    else if (strcmp(argv[*i], "--json") == 0) o->json = 1;
    else if (strcmp(argv[*i], "--no-share-plans") == 0) o->share_plans = 0;
    else if (strcmp(argv[*i], "--fresh") == 0) o->fresh = 1;
    else if (strcmp(argv[*i], "--force") == 0) o->force = 1;
    else if (strcmp(argv[*i], "--retry-failed") == 0) o->retry_failed = 1;
    else {
        cli_msg("unknown option '%s' for sweep (see granseg sweep --help)", argv[*i]);
        return -1;
    }
    return cli_missing(v) ? -1 : 0;
}

static int check_opts(const sw_opts *o)
{
    char msg[256];
    gs_params p = o->base;
    if (gs_params_check(&p, msg, sizeof msg) != GS_OK) {
        for (char *c = msg; *c && *c != ' '; c++) if (*c == '_') *c = '-';
        cli_msg("--%s", msg);
        return -1;
    }
    if (!(o->tol > 0 && o->tol < 1))
        cli_msg("--tol = %g is out of range: accepted 0 < tol < 1", o->tol);
    else if (o->window < 1 || o->window > 1000)
        cli_msg("--window = %d is out of range: accepted 1 to 1000", o->window);
    else if (o->max_rot < 1 || o->max_rot > 100000)
        cli_msg("--max-rotations = %d is out of range: accepted 1 to 100000", o->max_rot);
    else if (o->min_rot < 1 || o->min_rot > o->max_rot)
        cli_msg("--min-rotations = %d is out of range: accepted 1 to max-rotations (%d)",
                o->min_rot, o->max_rot);
    else if (o->threads < 0 || o->threads > 1024)
        cli_msg("--threads = %d is out of range: accepted 0 to 1024 (0 = all cores)", o->threads);
    else if (!(o->output_every > 0 && o->output_every <= o->max_rot))
        cli_msg("--output-every = %g is out of range: accepted 0 < output-every <= "
                "max-rotations", o->output_every);
    else if (o->drum_grid < 8 || o->drum_grid > 1000)
        cli_msg("--grid = %d is out of range: accepted 8 to 1000 cells across the circumradius",
                o->drum_grid);
    else if (!o->out) cli_msg("sweep needs --out DIR");
    else return 0;
    return -1;
}

/* FNV-1a over the canonical text of every case and of the settings that
 * change results: a journal belongs to exactly this list. */
static uint64_t fnv(uint64_t h, const char *s)
{
    for (; *s; s++) h = (h ^ (unsigned char)*s) * 1099511628211ULL;
    return h;
}

static uint64_t list_hash(const sw_opts *o)
{
    char buf[512];
    const gs_params *b = &o->base;
    snprintf(buf, sizeof buf, "granseg sweep 2;%.17g;%d;%d;%d;%d;%d;%d;%d;%d;%d;%d;%u;%d\n",
             o->tol, o->window, o->min_rot, o->max_rot, b->cells, b->columns,
             b->steps_per_rotation, b->bed_cells_per_step, b->quad_nodes, b->max_substeps,
             b->focus_cells, o->res_given, o->error_estimate);
    uint64_t h = fnv(1469598103934665603ULL, buf);
    if (o->steady) h = fnv(h, "steady\n");
    if (o->refine > 1) { /* another list (a sweep without --refine: the hash unchanged) */
        snprintf(buf, sizeof buf, "refine %d\n", o->refine);
        h = fnv(h, buf);
    }
    if (!gs_params_size_law(b)) { /* another law: another list (the size law's hash unchanged) */
        snprintf(buf, sizeof buf, "law %.17g,%.17g,%.17g,%.17g\n", b->law[0], b->law[1],
                 b->law[2], b->law[3]);
        h = fnv(h, buf);
    }
    if (o->nsp) { /* N species: another list (a bidisperse sweep's hash unchanged) */
        h = fnv(h, "species");
        for (int i = 0; i < o->nsp; i++) {
            snprintf(buf, sizeof buf, ";%.17g:%.17g", o->sizes[i], o->fracs[i]);
            h = fnv(h, buf);
        }
    }
    if (o->shaped) { /* drum cases: another list (a circular sweep's hash unchanged) */
        snprintf(buf, sizeof buf, "drum grid %d\n", o->drum_grid);
        h = fnv(h, buf);
        /* their Id is sampled every --output-every for t_steady: another
         * interval, another result (the default's hash unchanged) */
        if (o->output_every != 0.05) {
            snprintf(buf, sizeof buf, "drum output_every %.17g\n", o->output_every);
            h = fnv(h, buf);
        }
    }
    for (size_t k = 0; k < o->ncases; k++) {
        const gs_params *p = &o->cases[k].p;
        snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g\n", p->lambda, p->pe, p->eps,
                 p->mean);
        h = fnv(h, buf);
        if (o->shaped) h = fnv(h, o->cases[k].shape_text);
    }
    return h;
}

static void defaults(sw_opts *o)
{
    memset(o, 0, sizeof *o);
    gs_params_default(&o->base);
    o->base.threads = 1; /* matrix builds run inside the case loop */
    o->tol = 2e-4;
    o->window = 2;
    o->min_rot = 4;
    o->max_rot = 60;
    o->output_every = 0.05;
    o->share_plans = 1;
    o->error_estimate = 1;
    o->refine = 1;
    o->drum_grid = 100;
}

int sw_parse(int argc, char **argv, sw_opts *o)
{
    defaults(o);
    static sets s; /* large; one sweep per process */
    memset(&s, 0, sizeof s);
    const char *file = NULL;
    unsigned given = 0;
    for (int i = 2; i < argc; i++) {
        if (parse_flag(argc, argv, &i, o, &s, &file, &given)) return -1;
    }
    if (check_opts(o)) return -1;
    if (o->nfrac && !o->nsp) {
        cli_msg("--fractions needs --sizes");
        return -1;
    }
    if (o->nsp) { /* N species: the size law, time stepping, no bidisperse mean */
        if (species_check(o->nsp, o->nfrac, o->fracs) != 0) return -1;
        if (o->steady || !gs_params_size_law(&o->base) || o->mean_given) {
            cli_msg("--sizes: N-species cases take the size law and time stepping, with "
                    "--fractions instead of --mean (no --steady, --law, --mean)");
            return -1;
        }
        if (gs_kappa_sizes(o->nsp, o->sizes, o->kappa) != GS_OK) {
            cli_msg("--sizes: the pairwise strengths could not be formed");
            return -1;
        }
    }
    if (file && given) {
        cli_msg("give --cases FILE or --lambda/--lambda-pe, --pe, --eps, not both");
        return -1;
    }
    if ((given & G_LPE) && (given & G_PLAIN_LAMBDA)) {
        cli_msg("give --lambda or --lambda-pe, not both");
        return -1;
    }
    if (!file && (!(given & G_LAMBDA) || !(given & G_PE))) {
        cli_msg("sweep needs --cases FILE.csv, or --lambda (or --lambda-pe) and --pe");
        return -1;
    }
    if (file) {
        if (read_cases(o, file)) return -1;
    } else {
        if (!(given & G_EPS)) s.eps[0] = o->base.eps, s.neps = 1;
        s.lpe = (given & G_LPE) != 0;
        if (expand_sets(o, &s)) return -1;
    }
    for (size_t k = 0; k < o->ncases; k++) { /* resolution from each case */
        if (o->cases[k].shape.kind != GS_SHAPE_CIRCLE) continue; /* the drum's: --grid */
        cli_auto_resolution(&o->cases[k].p, o->res_given, 0, o->steady, o->refine, NULL, 0);
        double b = cli_build_seconds(&o->cases[k].p);
        if (b > CLI_LIMIT_BUILD_S && !o->force) {
            cli_msg("case %zu: --steps-per-rotation = %d: building its grid would take about "
                    "%.0f s (about 1.4e-7 s x steps^2), above the limit of %.0f s; --force to "
                    "run anyway", k, o->cases[k].p.steps_per_rotation, b, CLI_LIMIT_BUILD_S);
            return -1;
        }
    }
    o->hash = list_hash(o);
    return 0;
}

void sw_free(sw_opts *o)
{
    free(o->cases);
    o->cases = NULL;
    o->ncases = 0;
    for (int i = 0; i < o->ntexts; i++) free(o->texts[i]);
    free(o->texts);
    o->texts = NULL;
    o->ntexts = 0;
}
