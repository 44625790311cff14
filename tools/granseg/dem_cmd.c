/* dem_cmd.c -- `granseg dem init|info|calibrate|compare DIR` (docs/validation.md). */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "dem.h"

static const char *dem_help =
    "usage: granseg dem init DIR [options]      write a LIGGGHTS deck (granseg dem init --help)\n"
    "       granseg dem info DIR|DUMP...        frames, grains and composition of dumps\n"
    "       granseg dem calibrate DIR [options] delta0, D, ... from DIR/dump.drum or --dump\n"
    "       granseg dem compare DIR [options]   the model against the DEM\n"
    "Run the deck with: liggghts -in DIR/in.drum (docs/validation.md).\n";

void dem_usage(FILE *fp)
{
    fputs(dem_help, fp);
}

int cmd_dem(int argc, char **argv)
{
    if (argc < 3 || cli_is_help(argv[2])) {
        dem_usage(argc < 3 ? stderr : stdout);
        return argc < 3 ? EXIT_USAGE : 0;
    }
    if (strcmp(argv[2], "init") == 0) return dem_init(argc, argv);
    if (strcmp(argv[2], "info") == 0) return dem_info(argc, argv);
    if (strcmp(argv[2], "calibrate") == 0) return dem_calibrate(argc, argv);
    if (strcmp(argv[2], "compare") == 0) return dem_compare(argc, argv);
    cli_msg("unknown dem command '%s' (see granseg dem --help)", argv[2]);
    return EXIT_USAGE;
}
