#!/usr/bin/env bash
# Regenerate the "Non-circular drums" pictures of docs/gallery.md
# (docs/gallery/drum-*.png): the time-periodic patterns of the square, the
# regular hexagon, the equilateral triangle and the ellipses of axis ratio
# 1.5 and 2 at fills 0.5, 0.3 and 0.7, each at Lambda Pe = 5 (Lambda = 1,
# Pe = 5) and 20 (Lambda = 2, Pe = 10).
#
#   scripts/gallery_drums.sh [GRANSEG [OUTDIR [GRID [ROTATIONS]]]]
#     GRANSEG defaults to build/granseg, OUTDIR to docs/gallery, GRID (drum
#     cells across the circumradius) to 100, ROTATIONS to 12
#     (tests/test_gallery_drums.sh runs it at grid 16 for 2 rotations
#     elsewhere and checks the pictures and the lines printed)
#
# Every case is eps = 0.2 (a layer 0.2 R0 deep at the axis), mixed at the
# start, at the default method and layer grid (the layer-fitted grid, 32 x
# 16; docs/method.md s.14).  Each case runs twice, to ROTATIONS (the
# picture, at the drum's angle 0, and run.json's lobes) and to ROTATIONS +
# 1/8 (the lobes at another phase: the pattern turns with the drum and its
# lobe shares swing over the period).  Printed per case: Id one rotation
# before the end and at the end (their difference: how near periodic), Id at
# the phase 1/8 later, and run.json's lobes at both phases (the dominant
# mode, 0 when none stands out; the peak mode and its share of the power;
# the RMS).  The runs go to a temporary directory; only the maps are copied,
# each through a temporary name and a rename.
set -euo pipefail
G=$(realpath -m "${1:-$(dirname "$0")/../build/granseg}")
OUT=$(realpath -m "${2:-$(dirname "$0")/../docs/gallery}")
GRID=${3:-100}
ROT=${4:-12}
[ -x "$G" ] && [ -d "$OUT" ] || { echo "gallery_drums.sh: $G is not an executable granseg (build first) or $OUT no directory" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
put() { cp "$1" "$OUT/.$2.tmp" && mv "$OUT/.$2.tmp" "$OUT/$2"; }
LATER=$(python3 -c "import sys; print(float(sys.argv[1]) + 0.125)" "$ROT")

case_() { # name shape lambda pe fill
    local a="--shape $2 --lambda $3 --pe $4 --fill $5 --eps 0.2 --grid $GRID --quiet"
    "$G" run $a --rotations "$ROT" --snapshots "$ROT" --out "$T/$1"
    "$G" run $a --rotations "$LATER" --snapshots "$LATER" --no-figures --out "$T/$1-later"
    put "$T/$1/map-r$ROT.png" "drum-$1.png"
    python3 - "$T/$1" "$T/$1-later" "$1" "$ROT" <<'PY'
import csv, json, sys
a, b, name, rot = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
rows = {round(float(r["rotation"]), 6): float(r["Id"]) for r in csv.DictReader(open(a + "/id.csv"))}
ja, jb = json.load(open(a + "/run.json")), json.load(open(b + "/run.json"))
def lob(j):
    l = j["lobes"]
    return "mode %d (peak %d, share %.2f, RMS %.3f)" % (l["dominant_mode"], l["peak_mode"],
                                                         l["mode_strength"], l["rms"])
print("%-21s Id(%g) = %.4f, Id(%g) = %.4f, Id(+1/8) = %.4f; lobes %s; +1/8: %s" % (
    name, rot - 1, rows[round(rot - 1, 6)], rot, ja["result"]["Id"], jb["result"]["Id"],
    lob(ja), lob(jb)))
PY
}
for f in 0.5 0.3 0.7; do
    for s in square:square hexagon:polygon:6 triangle:polygon:3 ellipse1.5:ellipse:1.5 \
        ellipse2:ellipse:2; do
        n=${s%%:*} sh=${s#*:}
        [ "$f" = 0.5 ] || n=$n-f$f
        case_ "$n-lpe5" "$sh" 1 5 "$f"
        case_ "$n-lpe20" "$sh" 2 10 "$f"
    done
done
