/* figures.c -- granseg figures OUTDIR: the paper's figures (placeholder). */
#include "cli.h"
#include "plotcmd.h"

int cmd_figures(int argc, char **argv)
{
    (void)argc; (void)argv;
    cli_msg("figures: not yet");
    return EXIT_RUNTIME;
}
