/*
 * run_opts.c -- the options of `granseg run`: the help text, the flags, the
 * modulated flow (an eps schedule, or the rotation speed modulated in
 * physical units with delta0 ~ omega^beta) and every range check.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dem.h"
#include "io_csv.h"
#include "params.h"
#include "run.h"

/* The help text, in two parts (ISO C caps one string literal at 4095). */
static const char *usage_text =
    "usage: granseg run [options] --out DIR\n"
    "       granseg run --calibration DIR/calibration.json [options] --out DIR\n"
    "       granseg run --resume DIR\n"
    "\n"
    "Size segregation of a 1:1 (or any) bidisperse mixture in a half-full\n"
    "rotating drum (Schlick et al., J. Fluid Mech. 2015).  Starts mixed\n"
    "(c = mean everywhere) and writes id.csv, fields.h5, fields.xmf (XDMF for\n"
    "ParaView) and run.json to DIR, and the figures: a concentration map per\n"
    "snapshot (map-r<R>.png and maps.pdf), id.png and profile.png\n"
    "(docs/formats.md).  `granseg plot DIR` redraws them from the files.\n"
    "\n"
    ;
static const char *usage_text2 =
    "model (dimensionless):\n"
    "  --lambda L          segregation / advection, L >= 0          [1]\n"
    "  --pe P              Peclet number, advection / diffusion, 1e-6..1e6 [5]\n"
    "  --eps E             flowing-layer depth delta0/R0, (0, 0.5]  [0.1]\n"
    "  --mean C            mean small-particle concentration (0, 1) [0.5]\n"
    "                      (a fraction is fine: --mean 1/3)\n"
    "  --fill F            fill fraction of the drum [0.05, 0.95]    [0.5]\n"
    "                      (eps is then delta0/L, L the surface half-chord)\n"
    "  --law LAW           segregation law, flux -Lambda eps c(1-c) g(c)  [size]\n"
    "                      (docs/model.md s.12): size (g = 1, the paper's);\n"
    "                      density (g = 1, c the sinking species; physical:\n"
    "                      --rho-s/--rho-l, --density-constant); size-density:A,B\n"
    "                      (g = A + B (1 - c): large grains rise at gamma_dot ds\n"
    "                      (1 - c_l)(A + B c_l)); poly:G0,G1[,G2[,G3]] or\n"
    "                      G0,G1,.. (g = G0 + G1 c + ...); a g that changes sign\n"
    "                      in (0, 1) reverses segregation there\n"
    "  --sizes D1,..,DN --fractions F1,..,FN   N species (2..16): diameters\n"
    "                      (ratios, or lengths with the physical inputs, then\n"
    "                      instead of --ds/--dl) and volume fractions summing\n"
    "                      to 1; writes id.csv, cells.csv, fields.h5, run.json\n"
    "                      and maps of the mean diameter and each species\n"
    "                      (s.13); --snapshots, --checkpoint-every, --resume\n"
    "modulated flow (paper s.6):\n"
    "  --eps-low E --forcing-frequency F   eps switches to E for the second\n"
    "                      half of each of F periods per rotation\n"
    "  --schedule FILE     phases from a CSV: rotation,eps[,lambda,pe]\n"
    "  --schedule-period R repeat the schedule every R rotations  [0: hold last]\n"
    "modulated rotation speed (with the physical parameters; --omega is omega0):\n"
    "  --omega-amplitude A --omega-period T   omega0 (1 + A sin(2 pi t/T)), T in s,\n"
    "                      cut into --omega-phases K constant phases per period [16]\n"
    "  --omega-table FILE  piecewise-constant omega from a CSV time_s,omega\n"
    "                      (repeats every --omega-period T seconds if given)\n"
    "  --delta0-exponent B delta0 = delta0(omega0) (omega/omega0)^B     [0.258]\n"
    "physical (instead of --lambda/--pe/--eps; see granseg params --help):\n"
    "  --ds L --dl L       small and large grain diameters (e.g. 1mm, 3mm)\n"
    "  --radius L          drum radius R0 (e.g. 140mm)\n"
    "  --omega W           rotation rate (rad/s, rpm, rev/s)\n"
    "  --delta0 L          maximum flowing-layer depth (measured; an input)\n"
    "  --diffusivity D     D (mm2/s, m2/s), or --diffusion-constant C  [0.042]\n"
    "  --rho-s R --rho-l R species densities, kg/m^3, or --densities RS,RL\n"
    "                      (--law density needs them\n"
    "                      and --density-constant C_D; --dl defaults to --ds)\n"
    "  --calibration FILE  ds, dl, radius, omega, delta0, D (and S, mean) from a\n"
    "                      granseg dem calibrate JSON; flags given override it\n"
    "run:\n"
    "  --rotations R       length of the run in rotations           [8]\n"
    "  --output-every R    id.csv interval in rotations             [0.05]\n"
    "  --snapshots LIST    rotations at which fields are saved\n"
    "                      (comma separated)          [0.25,0.5,1,4,8]\n"
    "  --out DIR           output directory (created if missing)\n"
    "  --raster N          also save each snapshot on a 2N x N raster  [200]\n"
    "  --quiet             print nothing on success\n"
    "  --json              print the result as one JSON object (docs/formats.md)\n"
    CLI_PROGRESS_HELP
    "  --checkpoint-every R  save the full state every R rotations    [0: never]\n"
    "  --force             run above the limits on build time (600 s), memory\n"
    "                      (8 GiB) and fields.h5 size (4 GiB), which are estimated\n"
    "                      before anything is built (docs/robustness.md)\n"
    "  --resume DIR        continue an interrupted run from DIR/checkpoint.h5\n"
    "  --no-figures        do not draw the maps and plots\n";

static const char *usage_text3 =
    "resolution (chosen from the case unless given: run.json says how and why,\n"
    "docs/method.md s.11):\n"
    "  --cells N           uniform bands across the flowing layer\n"
    "                      [40; more above Pe = 10 or eps = 0.1]\n"
    "  --focus-cells N     extra bands about the steady front's streamline\n"
    "                      [0 for Lambda Pe <= 20, about 1-13 above]\n"
    "  --columns N         flowing-layer columns along x\n"
    "                      [64; more above Pe = 5 (granseg steady: not where\n"
    "                      Lambda Pe > 20, nor the bands above 40 there)]\n"
    "  --steps-per-rotation M  time steps per rotation              [200]\n"
    "  --max-substeps K    column sub-steps per half step, cap      [2]\n"
    "  --refine K          every count chosen from the case times K, 1..16, for\n"
    "                      a convergence check (2: about 8 times the cost) [1]\n"
    "  --no-error-estimate skip the companion runs at 1/2 and 1/4 resolution\n"
    "                      that give Id its error bar (Id_err; ~20% of the cost)\n"
    "  --bed-cells-per-step K  bed cells moved per step             [1]\n"
    "  --quad-nodes K      Gauss nodes per piece of the remap       [6]\n"
    "  --advection K       along-stream order of advection, 1 or 2  [1]\n"
    "  --threads K         threads for building the matrix (0 = all) [0]\n"
    "\n"
    "non-circular drums (docs/model.md s.14, docs/method.md s.14):\n"
    "  --shape S           circle (this solver, the default), square, polygon:N\n"
    "                      (N >= 3), rectangle:A, ellipse:B, file:PATH (a CSV of\n"
    "                      vertices x, z of a convex polygon); lengths by the\n"
    "                      circumradius.  Other shapes take --lambda --pe --eps\n"
    "                      or the physical parameters (--radius is R0, the\n"
    "                      circumradius; or --apothem A of a square or polygon:N,\n"
    "                      R0 = A/cos(pi/N)),\n"
    "                      --mean --fill --rotations --output-every --snapshots\n"
    "                      --checkpoint-every --out --quiet --json --no-figures\n"
    "                      --progress --no-progress\n"
    "                      and --grid N (drum-frame cells across the circumradius\n"
    "                      [100]), --columns N --levels N (the flowing layer's\n"
    "                      grid [32 x 16]), --drum-method layer|cartesian (the\n"
    "                      layer on its own lab-fitted grid [layer], or all on\n"
    "                      the drum-frame grid, the first method);\n"
    "                      they write id.csv, fields.h5, run.json, a map, and\n"
    "                      resume with --resume DIR\n"
    "\n"
    "Exit status: 0 success, 1 runtime failure, 2 bad usage or input,\n"
    "3 interrupted by SIGINT/SIGTERM (state saved; resume with --resume DIR).\n";

void run_usage(FILE *fp)
{
    fputs(usage_text, fp);
    fputs(usage_text2, fp);
    fputs(usage_text3, fp);
}

/* Add one phase to o->phases; NULL when out of memory. */
static gs_phase *phase_push(run_opts *o)
{
    gs_phase *np = realloc(o->phases, (size_t)(o->nph + 1) * sizeof *np);
    if (!np) {
        cli_msg("out of memory");
        return NULL;
    }
    o->phases = np;
    return &o->phases[o->nph++];
}

/* (run.h) */
void cli_lib_msg(const char *prefix, char *msg)
{
    char *sp = strchr(msg, ' ');
    if (sp && strncmp(sp, " = ", 3) == 0) {
        for (char *c = msg; c < sp; c++) if (*c == '_') *c = '-';
        cli_msg("%s--%s", prefix, msg);
    } else {
        cli_msg("%s%s", prefix, msg);
    }
}

/* Phases from a CSV with columns rotation,eps[,lambda,pe] (any order). */
static int read_schedule(run_opts *o)
{
    csv_file f;
    if (csv_open(&f, o->schedule) != 0) return -1;
    const char *hint = " (--schedule needs the columns rotation,eps and optionally lambda,pe)";
    int cr = csv_need_col(&f, "rotation", hint), ce = cr < 0 ? -1 : csv_need_col(&f, "eps", hint);
    int cl = csv_col(&f, "lambda"), cp = csv_col(&f, "pe"), rc = cr < 0 || ce < 0 ? -1 : 0;
    while (rc == 0 && (rc = csv_next(&f)) == 1) {
        gs_phase *q = phase_push(o);
        double rot = 0;
        rc = q ? 0 : -1;
        if (q) {
            q->lambda = o->p.lambda;
            q->pe = o->p.pe;
            q->rate = 1;
            if (csv_need_real(&f, cr, &rot) || csv_need_real(&f, ce, &q->eps) ||
                csv_real(&f, cl, &q->lambda) < 0 || csv_real(&f, cp, &q->pe) < 0)
                rc = -1;
            q->t = rot * TWO_PI;
        }
    }
    csv_close(&f);
    return rc;
}

/* Phases from a CSV time_s,omega (gs_schedule_table), repeating every
 * --omega-period seconds when given. */
static int read_omega_table(run_opts *o)
{
    csv_file f;
    if (csv_open(&f, o->om_table) != 0) return -1;
    const char *hint = " (--omega-table needs the columns time_s,omega)";
    int ct = csv_need_col(&f, "time_s", hint), cw = ct < 0 ? -1 : csv_need_col(&f, "omega", hint);
    int rc = ct < 0 || cw < 0 ? -1 : 0, n = 0;
    double *ts = NULL, *om = NULL;
    while (rc == 0 && (rc = csv_next(&f)) == 1) {
        double *nt = realloc(ts, (size_t)(n + 1) * sizeof *ts);
        if (nt) ts = nt;
        double *nw = nt ? realloc(om, (size_t)(n + 1) * sizeof *om) : NULL;
        if (nw) om = nw;
        if (!nt || !nw) {
            cli_msg("out of memory");
            rc = -1;
        } else if (csv_need_real(&f, ct, &ts[n]) || csv_need_real(&f, cw, &om[n])) {
            rc = -1;
        } else {
            n++;
            rc = 0;
        }
    }
    csv_close(&f);
    if (rc == 0) {
        o->phases = malloc((size_t)(n > 0 ? n : 1) * sizeof *o->phases);
        char msg[512];
        if (!o->phases) {
            cli_msg("out of memory");
            rc = -1;
        } else if (gs_schedule_table(&o->ph, o->beta, ts, om, n, o->om_period,
                                     o->p.steps_per_rotation, o->phases, &o->sched_period,
                                     msg, sizeof msg) != GS_OK) {
            char pre[300];
            snprintf(pre, sizeof pre, "--omega-table %s: ", o->om_table);
            cli_lib_msg(pre, msg);
            rc = -1;
        } else {
            o->nph = n;
        }
    }
    free(ts);
    free(om);
    return rc;
}

/* Phases for a modulated rotation speed: a sinusoid cut into K phases per
 * period (gs_schedule_sine), or a table of (time_s, omega). */
static int setup_omega(run_opts *o)
{
    if (!o->physical) {
        cli_msg("--omega-amplitude/--omega-table need the physical parameters (--ds, --omega, ...)");
        return -1;
    }
    if (o->om_table) return read_omega_table(o);
    int k = o->om_phases >= 1 && o->om_phases <= 256 ? o->om_phases : 1;
    o->phases = malloc((size_t)k * sizeof *o->phases);
    if (!o->phases) return -1;
    char msg[512];
    if (gs_schedule_sine(&o->ph, o->beta, o->om_amp, o->om_period, o->om_phases,
                         o->p.steps_per_rotation, o->phases, &o->nph, &o->sched_period, msg,
                         sizeof msg) != GS_OK) {
        cli_lib_msg("", msg);
        return -1;
    }
    return 0;
}

/* Build the phases of a modulated run; gs_schedule_check says whether they
 * make a schedule (phase starts on time steps, each phase's parameters). */
static int setup_modulation(run_opts *o)
{
    if ((o->om_amp != 0 || o->om_table) && (o->forcing || o->schedule)) {
        cli_msg("give a modulated speed (--omega-amplitude/--omega-table) or an eps schedule, not both");
        return -1;
    }
    if (o->om_amp != 0 || o->om_table) {
        if (setup_omega(o)) return -1;
    }
    if (o->forcing && o->schedule) {
        cli_msg("give --forcing-frequency or --schedule, not both");
        return -1;
    }
    if (o->nph) {
        /* phases from the modulated speed */
    } else if (o->forcing) {
        if (!(o->eps_low > 0)) {
            cli_msg("--forcing-frequency needs --eps-low (the second layer depth)");
            return -1;
        }
        if (o->forcing < 1 || o->forcing > 1000) {
            cli_msg("--forcing-frequency = %d is out of range: accepted 1 to 1000", o->forcing);
            return -1;
        }
        int m2 = 2 * o->forcing;
        if (!o->steps_given)
            o->p.steps_per_rotation = m2 * (int)ceil((double)o->p.steps_per_rotation / m2);
        else if (o->p.steps_per_rotation % m2) {
            cli_msg("--steps-per-rotation = %d: with --forcing-frequency %d it must be a multiple "
                    "of %d (eps switches every half period)", o->p.steps_per_rotation, o->forcing, m2);
            return -1;
        }
        o->phases = malloc(2 * sizeof *o->phases);
        if (!o->phases) return -1;
        o->nph = 2;
        o->sched_period = TWO_PI / o->forcing;
        gs_phase a = {0, o->p.eps, o->p.lambda, o->p.pe, 1};
        gs_phase b = {0.5 * o->sched_period, o->eps_low, o->p.lambda, o->p.pe, 1};
        o->phases[0] = a;
        o->phases[1] = b;
    } else if (o->schedule) {
        if (read_schedule(o)) return -1;
        o->sched_period *= TWO_PI;
    } else if (o->eps_low > 0) {
        cli_msg("--eps-low needs --forcing-frequency");
        return -1;
    }
    if (!o->nph && !o->schedule) return 0;
    char msg[512];
    gs_phase none = {0, 0, 0, 0, 0};
    if (gs_schedule_check(&o->p, o->nph ? o->phases : &none, o->nph, o->sched_period, msg,
                          sizeof msg) != GS_OK) {
        cli_lib_msg(o->schedule ? "--schedule: " : "", msg);
        return -1;
    }
    o->p.eps = o->phases[0].eps;
    o->p.lambda = o->phases[0].lambda;
    o->p.pe = o->phases[0].pe;
    return 0;
}

static void run_defaults(run_opts *o)
{
    gs_params_default(&o->p);
    o->rotations = 8;
    o->output_every = 0.05;
    o->checkpoint_every = 0;
    o->eps_low = 0;
    o->sched_period = 0;
    o->forcing = 0;
    o->steps_given = 0;
    o->res_given = 0;
    o->error_estimate = 1;
    o->refine = 1;
    o->res_why[0] = 0;
    o->schedule = NULL;
    o->phases = NULL;
    o->nph = 0;
    o->om_amp = 0;
    o->om_period = 0;
    o->beta = 0.258; /* fit to the paper's figure 2 (docs/method.md) */
    o->om_phases = 16;
    o->om_table = NULL;
    double def[] = {0.25, 0.5, 1, 4, 8};
    o->nsnap = 5;
    memcpy(o->snaps, def, sizeof def);
    o->raster = 200;
    o->quiet = 0;
    o->json = 0;
    o->progress = PROGRESS_AUTO;
    o->figures = 1;
    o->out = NULL;
    gs_physical_default(&o->ph);
}

/* --calibration FILE first: the flags given override it. */
static int run_calibration(int argc, char **argv, run_opts *o, unsigned *seen)
{
    double cal_mean = -1;
    for (int i = 2; i < argc; i++) {
        const char *v = cli_opt_value(argc, argv, &i, "--calibration");
        if (!v) continue;
        int has_s = 0;
        if (cli_missing(v) || dem_calibration_load(v, &o->ph, &cal_mean, &has_s) != 0) return -1;
        *seen |= PH_DS | PH_DL | PH_RADIUS | PH_OMEGA | PH_DELTA0 | PH_DIFFUSIVITY |
                 (has_s ? PH_PERCOLATION : 0);
        if (cal_mean > 0) o->p.mean = cal_mean;
    }
    return 0;
}

/* --sizes D1,D2,..: diameters (lengths with units, or plain ratios). */
int species_sizes(const char *v, double *sizes, int *nsp)
{
    if (cli_missing(v)) return -1;
    char buf[1024];
    if (strlen(v) >= sizeof buf) {
        cli_msg("--sizes: list too long");
        return -1;
    }
    strcpy(buf, v);
    *nsp = 0;
    for (char *sv = NULL, *t = strtok_r(buf, ",", &sv); t; t = strtok_r(NULL, ",", &sv)) {
        if (*nsp == GS_MAX_SPECIES) {
            cli_msg("--sizes: at most %d species", GS_MAX_SPECIES);
            return -1;
        }
        double d;
        if (cli_quantity("--sizes", t, Q_LENGTH, &d) != 0) return -1;
        if (!(d > 0)) {
            cli_msg("--sizes: %s is out of range: accepted diameters > 0", t);
            return -1;
        }
        sizes[(*nsp)++] = d;
    }
    if (*nsp < 2) {
        cli_msg("--sizes '%s': give 2 to %d diameters, e.g. 1mm,1.5mm,2mm", v, GS_MAX_SPECIES);
        return -1;
    }
    return 0;
}

/* --fractions F1,F2,..: the species' volume fractions (1/3 is fine). */
int species_fractions(const char *v, double *fracs, int *nfrac)
{
    if (cli_missing(v)) return -1;
    char buf[1024];
    if (strlen(v) >= sizeof buf) {
        cli_msg("--fractions: list too long");
        return -1;
    }
    strcpy(buf, v);
    *nfrac = 0;
    for (char *sv = NULL, *t = strtok_r(buf, ",", &sv); t; t = strtok_r(NULL, ",", &sv)) {
        if (*nfrac == GS_MAX_SPECIES) {
            cli_msg("--fractions: at most %d species", GS_MAX_SPECIES);
            return -1;
        }
        if (cli_fraction("--fractions", t, &fracs[*nfrac]) != 0) return -1;
        (*nfrac)++;
    }
    return 0;
}

int species_check(int nsp, int nfrac, double *fracs)
{
    if (nfrac != nsp) {
        cli_msg("--fractions: %d given for %d --sizes (give one volume fraction per size)",
                nfrac, nsp);
        return -1;
    }
    double sum = 0;
    for (int i = 0; i < nsp; i++) {
        if (!(fracs[i] > 0 && fracs[i] < 1)) {
            cli_msg("--fractions: %g is out of range: accepted 0 < f < 1", fracs[i]);
            return -1;
        }
        sum += fracs[i];
    }
    if (!(fabs(sum - 1) <= 1e-6)) {
        cli_msg("--fractions sum to %.9g: accepted 1 (within 1e-6)", sum);
        return -1;
    }
    for (int i = 0; i < nsp; i++) fracs[i] /= sum;
    return 0;
}

/* N species: the fractions checked and made to sum to 1, the conflicts
 * refused; with physical inputs ds, dl and mean set so that S is the
 * smallest and largest pair's and dbar = sum f_i d_i; -1 after a message. */
static int species_setup(run_opts *o, unsigned *seen, int mean_given)
{
    if (!o->nsp) {
        if (o->nfrac) {
            cli_msg("--fractions needs --sizes");
            return -1;
        }
        return 0;
    }
    if (species_check(o->nsp, o->nfrac, o->fracs) != 0) return -1;
    if (*seen & (PH_DS | PH_DL)) {
        cli_msg("give --sizes or --ds/--dl, not both");
        return -1;
    }
    if (mean_given) {
        cli_msg("--mean is the bidisperse small-grain fraction: with --sizes give --fractions");
        return -1;
    }
    if (!gs_params_size_law(&o->p) || o->ph.law != GS_LAW_SIZE) {
        cli_msg("--sizes takes the size law only (the polydisperse percolation law): no --law");
        return -1;
    }
    if (o->eps_low != 0 || o->forcing || o->schedule || o->om_amp != 0 || o->om_table) {
        cli_msg("--sizes: N species run at constant rotation (no --eps-low, "
                "--forcing-frequency, --schedule, --omega-*)");
        return -1;
    }
    if (*seen) { /* physical: S of the smallest and largest, dbar of the blend */
        double lo = o->sizes[0], hi = o->sizes[0], dbar = 0;
        for (int i = 0; i < o->nsp; i++) {
            lo = fmin(lo, o->sizes[i]);
            hi = fmax(hi, o->sizes[i]);
            dbar += o->fracs[i] * o->sizes[i];
        }
        o->ph.ds = lo;
        o->ph.dl = hi;
        o->p.mean = hi > lo ? (hi - dbar) / (hi - lo) : 0.5;
        *seen |= PH_DS | PH_DL;
    }
    return 0;
}

/* One flag of a group at argv[*i]: 1 consumed, 0 not of the group, -1 bad. */
static int model_flag(int argc, char **argv, int *i, run_opts *o, int *model)
{
    const char *v;
    int rc;
    if ((v = cli_opt_value(argc, argv, i, "--lambda"))) rc = cli_real("--lambda", v, &o->p.lambda), *model = 1;
    else if ((v = cli_opt_value(argc, argv, i, "--pe"))) rc = cli_real("--pe", v, &o->p.pe), *model = 1;
    else if ((v = cli_opt_value(argc, argv, i, "--eps"))) rc = cli_real("--eps", v, &o->p.eps), *model = 1;
    else if ((v = cli_opt_value(argc, argv, i, "--mean"))) rc = cli_fraction("--mean", v, &o->p.mean);
    else if ((v = cli_opt_value(argc, argv, i, "--fill"))) rc = cli_real("--fill", v, &o->p.fill);
    else if ((v = cli_opt_value(argc, argv, i, "--law"))) rc = cli_law(v, &o->ph, o->p.law);
    else if ((v = cli_opt_value(argc, argv, i, "--sizes"))) rc = species_sizes(v, o->sizes, &o->nsp);
    else if ((v = cli_opt_value(argc, argv, i, "--fractions")))
        rc = species_fractions(v, o->fracs, &o->nfrac);
    else return 0;
    return rc ? -1 : 1;
}

static int modulation_flag(int argc, char **argv, int *i, run_opts *o)
{
    const char *v;
    int rc = 0;
    if ((v = cli_opt_value(argc, argv, i, "--eps-low"))) rc = cli_real("--eps-low", v, &o->eps_low);
    else if ((v = cli_opt_value(argc, argv, i, "--forcing-frequency"))) rc = cli_int("--forcing-frequency", v, &o->forcing);
    else if ((v = cli_opt_value(argc, argv, i, "--schedule"))) o->schedule = v;
    else if ((v = cli_opt_value(argc, argv, i, "--schedule-period"))) rc = cli_real("--schedule-period", v, &o->sched_period);
    else if ((v = cli_opt_value(argc, argv, i, "--omega-amplitude"))) rc = cli_real("--omega-amplitude", v, &o->om_amp);
    else if ((v = cli_opt_value(argc, argv, i, "--omega-period"))) rc = cli_real("--omega-period", v, &o->om_period);
    else if ((v = cli_opt_value(argc, argv, i, "--omega-phases"))) rc = cli_int("--omega-phases", v, &o->om_phases);
    else if ((v = cli_opt_value(argc, argv, i, "--omega-table"))) o->om_table = v;
    else if ((v = cli_opt_value(argc, argv, i, "--delta0-exponent"))) rc = cli_real("--delta0-exponent", v, &o->beta);
    else return 0;
    return rc || cli_missing(v) ? -1 : 1;
}

static int output_flag(int argc, char **argv, int *i, run_opts *o, int *snaps_given)
{
    const char *v;
    int rc = 0;
    if ((v = cli_opt_value(argc, argv, i, "--rotations"))) rc = cli_real("--rotations", v, &o->rotations);
    else if ((v = cli_opt_value(argc, argv, i, "--output-every"))) rc = cli_real("--output-every", v, &o->output_every);
    else if ((v = cli_opt_value(argc, argv, i, "--snapshots"))) {
        rc = cli_list("--snapshots", v, o->snaps, MAX_SNAP, &o->nsnap);
        *snaps_given = 1;
    }
    else if ((v = cli_opt_value(argc, argv, i, "--checkpoint-every"))) rc = cli_real("--checkpoint-every", v, &o->checkpoint_every);
    else if ((v = cli_opt_value(argc, argv, i, "--out"))) o->out = v;
    else if ((v = cli_opt_value(argc, argv, i, "--raster"))) rc = cli_int("--raster", v, &o->raster);
    else if (strcmp(argv[*i], "--quiet") == 0) o->quiet = 1;
    else if (strcmp(argv[*i], "--json") == 0) o->json = 1;
    else if (cli_progress_flag(argv[*i], &o->progress)) return 1;
    else if (strcmp(argv[*i], "--no-figures") == 0) o->figures = 0;
    else if (strcmp(argv[*i], "--force") == 0) o->force = 1;
    else return 0;
    return rc || cli_missing(v) ? -1 : 1;
}

static int resolution_flag(int argc, char **argv, int *i, run_opts *o)
{
    const char *v;
    gs_params *p = &o->p;
    int rc;
    unsigned given = 0;
    if ((v = cli_opt_value(argc, argv, i, "--cells"))) {
        rc = cli_int("--cells", v, &p->cells);
        given = RES_CELLS;
    } else if ((v = cli_opt_value(argc, argv, i, "--columns"))) {
        rc = cli_int("--columns", v, &p->columns);
        given = RES_COLUMNS;
    } else if ((v = cli_opt_value(argc, argv, i, "--focus-cells"))) {
        rc = cli_int("--focus-cells", v, &p->focus_cells);
        given = RES_FOCUS;
    } else if ((v = cli_opt_value(argc, argv, i, "--steps-per-rotation"))) {
        rc = cli_int("--steps-per-rotation", v, &p->steps_per_rotation);
        o->steps_given = 1;
        given = RES_STEPS;
    }
    else if ((v = cli_opt_value(argc, argv, i, "--bed-cells-per-step"))) rc = cli_int("--bed-cells-per-step", v, &p->bed_cells_per_step);
    else if ((v = cli_opt_value(argc, argv, i, "--max-substeps"))) {
        rc = cli_int("--max-substeps", v, &p->max_substeps);
        given = RES_SUBSTEPS;
    } else if (strcmp(argv[*i], "--no-error-estimate") == 0) {
        o->error_estimate = 0;
        return 1;
    } else if ((v = cli_opt_value(argc, argv, i, "--refine"))) {
        return cli_refine(v, &o->refine) ? -1 : 1;
    }
    else if ((v = cli_opt_value(argc, argv, i, "--quad-nodes"))) rc = cli_int("--quad-nodes", v, &p->quad_nodes);
    else if ((v = cli_opt_value(argc, argv, i, "--advection"))) rc = cli_int("--advection", v, &p->advection);
    else if ((v = cli_opt_value(argc, argv, i, "--threads"))) rc = cli_int("--threads", v, &p->threads);
    else return 0;
    o->res_given |= given;
    return rc ? -1 : 1;
}

/* The model parameters from the physical ones, when those were given. */
static int run_physical(run_opts *o, unsigned seen, int model)
{
    o->physical = seen != 0;
    if (o->physical && model) {
        cli_msg("give either --lambda/--pe/--eps or the physical parameters "
                "(--ds, --dl, --radius, --omega, --delta0, ...), not both");
        return -1;
    }
    if (!o->physical) return 0;
    o->ph.mean = o->p.mean;
    o->ph.fill = o->p.fill; /* eps = delta0 / L for a partly filled drum */
    if (phys_finish(&o->ph, seen, &o->d) != 0) return -1;
    o->p.lambda = o->d.lambda;
    if (o->ph.law != GS_LAW_POLY) memcpy(o->p.law, o->d.law, sizeof o->p.law);
    o->p.pe = o->d.pe;
    o->p.eps = o->d.eps;
    return 0;
}

/* The ranges of the run's own options; snapshots beyond the run dropped
 * (the defaults) or refused (given). */
/*
 * Resource limits (docs/robustness.md): rough estimates of the grid build
 * time, the memory and the size of fields.h5 before anything is built, and
 * a refusal above the limits unless --force.  Measured on the 2-core
 * machine, one thread, 40 bands: the build takes about 1.4e-7 s x steps^2
 * (1000 steps 0.14 s, 8000 steps 8.6 s) and the grid has about 0.45 bands x
 * steps + bands x columns cells; a cell costs about 200 bytes in memory
 * (grid, matrix, solver), a snapshot 8 bytes per cell plus 16 per raster
 * pixel pair in memory and again in the file.
 */
#define LIMIT_BUILD_S CLI_LIMIT_BUILD_S
#define LIMIT_MEM_B (8.0 * 1024 * 1024 * 1024)
#define LIMIT_FILE_B (4.0 * 1024 * 1024 * 1024)
static int run_limits(const run_opts *o)
{
    const gs_params *p = &o->p;
    double nb = p->cells + p->focus_cells, steps = p->steps_per_rotation;
    double build = cli_build_seconds(p);
    double cells = 0.45 * nb * steps * p->bed_cells_per_step + nb * p->columns;
    int nsnap = o->nsnap + 1; /* and the final state */
    double snap = 8 * cells + 16.0 * o->raster * o->raster;
    double mem = 200 * cells + nsnap * snap, file = nsnap * snap + 64 * cells;
    if (o->force) return 0;
    if (mem > LIMIT_MEM_B / 8 && mem <= LIMIT_MEM_B && !o->quiet)
        cli_msg("note: this run needs about %.1f GiB of memory and writes about %.1f GiB",
                mem / 1073741824, file / 1073741824);
    if (build > LIMIT_BUILD_S) {
        cli_msg("--steps-per-rotation = %d: building the grid would take about %.0f s (about "
                "1.4e-7 s x steps^2), above the limit of %.0f s; --force to run anyway",
                p->steps_per_rotation, build, LIMIT_BUILD_S);
        return -1;
    }
    if (mem > LIMIT_MEM_B) {
        cli_msg("the run would need about %.1f GiB of memory (%.3g cells, %d snapshots with "
                "--raster %d), above the limit of %.0f GiB; fewer --snapshots, a smaller "
                "--raster or resolution, or --force", mem / 1073741824, cells, nsnap, o->raster,
                LIMIT_MEM_B / 1073741824);
        return -1;
    }
    if (file > LIMIT_FILE_B) {
        cli_msg("fields.h5 would hold about %.1f GiB (%d snapshots with --raster %d), above "
                "the limit of %.0f GiB; fewer --snapshots, a smaller --raster, or --force",
                file / 1073741824, nsnap, o->raster, LIMIT_FILE_B / 1073741824);
        return -1;
    }
    return 0;
}

static int run_check(run_opts *o, int snaps_given)
{
    if (!(o->rotations > 0 && o->rotations <= 1e5)) {
        cli_msg("--rotations = %g is out of range: accepted 0 < rotations <= 1e5", o->rotations);
        return -1;
    }
    if (!(o->output_every > 0 && o->output_every <= o->rotations)) {
        cli_msg("--output-every = %g is out of range: accepted 0 < output-every <= rotations (%g)",
                o->output_every, o->rotations);
        return -1;
    }
    if (!(o->checkpoint_every >= 0 && o->checkpoint_every <= o->rotations)) {
        cli_msg("--checkpoint-every = %g is out of range: accepted 0 (none) to rotations (%g)",
                o->checkpoint_every, o->rotations);
        return -1;
    }
    if (o->raster < 0 || o->raster > 4000) {
        cli_msg("--raster = %d is out of range: accepted 0 to 4000 (0 = none)", o->raster);
        return -1;
    }
    int k = 0;
    for (int j = 0; j < o->nsnap; j++) {
        double r = o->snaps[j];
        if (!(r >= 0 && r <= o->rotations)) {
            if (!snaps_given) continue; /* defaults beyond the run are dropped */
            cli_msg("--snapshots: %g is out of range: accepted 0 to rotations (%g)", r, o->rotations);
            return -1;
        }
        o->snaps[k++] = r;
    }
    o->nsnap = k;
    if (!o->out) {
        cli_msg("%s needs --out DIR", o->cmd);
        return -1;
    }
    return run_limits(o);
}

int parse_run(int argc, char **argv, run_opts *o)
{
    run_defaults(o);
    o->cmd = argc > 1 && strcmp(argv[1], "steady") == 0 ? "steady" : "run";
    int snaps_given = 0, model = 0;
    unsigned seen = 0;
    if (run_calibration(argc, argv, o, &seen) != 0) return -1;
    int mean_given = 0;
    for (int i = 2; i < argc; i++)
        mean_given |= strcmp(argv[i], "--mean") == 0 || strncmp(argv[i], "--mean=", 7) == 0;
    for (int i = 2; i < argc; i++) {
        if (cli_opt_value(argc, argv, &i, "--calibration")) continue;
        int rc = phys_flag(argc, argv, &i, &o->ph, &seen);
        if (rc == 0) rc = model_flag(argc, argv, &i, o, &model);
        if (rc == 0) rc = modulation_flag(argc, argv, &i, o);
        if (rc == 0) rc = output_flag(argc, argv, &i, o, &snaps_given);
        if (rc == 0) rc = resolution_flag(argc, argv, &i, o);
        if (rc == 0)
            cli_msg("unknown option '%s' for %s (see granseg %s --help)", argv[i], o->cmd, o->cmd);
        if (rc <= 0) return -1;
    }
    if (species_setup(o, &seen, mean_given) != 0) return -1;
    if (run_physical(o, seen, model) != 0) return -1;
    cli_auto_resolution(&o->p, o->res_given,
                        o->forcing || o->schedule || o->om_amp != 0 || o->om_table,
                        strcmp(o->cmd, "steady") == 0, o->refine, o->res_why, sizeof o->res_why);
    if (setup_modulation(o) != 0) return -1;
    char msg[256];
    if (gs_params_check(&o->p, msg, sizeof msg) != GS_OK) {
        cli_lib_msg("", msg); /* names the flag as the user typed it */
        return -1;
    }
    return run_check(o, snaps_given);
}

void run_opts_free(run_opts *o)
{
    free(o->phases);
    o->phases = NULL;
    o->nph = 0;
}
