#!/bin/bash
# test_gallery_drums.sh -- scripts/gallery_drums.sh (docs/gallery.md,
# "Non-circular drums"): run at a tiny resolution (grid 16, 2 rotations)
# into a scratch directory, then check the thirty pictures (PNG, 640 px
# wide, the drum's colours in them) and one well-formed line per case with
# its lobes.
# About 10 s of CPU.  GALLERY_DRUMS_FULL=1 runs the page's resolution instead
# (grid 100, 12 rotations, about 4.5 minutes wall) and checks that every line printed
# is the one docs/gallery.md quotes.
G=${1:?usage: test_gallery_drums.sh path/to/granseg}
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"
if [ "${GALLERY_DRUMS_FULL:-0}" = 1 ]; then res="100 12"; else res="16 2"; fi

# shellcheck disable=SC2086
if bash "$here/../scripts/gallery_drums.sh" "$G" "$tmp" $res >"$tmp/out.txt" 2>"$tmp/err.txt"; then
  ok "gallery_drums.sh ran (grid, rotations: $res)"
else bad "gallery_drums.sh failed: $(head -3 "$tmp/err.txt")"; fi
cat "$tmp/out.txt"

for s in square hexagon triangle ellipse1.5 ellipse2; do
  for l in lpe5 lpe20 f0.3-lpe5 f0.3-lpe20 f0.7-lpe5 f0.7-lpe20; do
    n=drum-$s-$l.png
    if c=$(python3 - "$tmp/$n" <<'PY'
import struct, sys, zlib
b = open(sys.argv[1], "rb").read()
assert b[:8] == b"\x89PNG\r\n\x1a\n"
w, h = struct.unpack(">II", b[16:24])
assert (w, h) == (640, 400), (w, h)
# the pixels, unfiltered (PNG filters 0-4): a drawn field has many colours
p, data = 8, b""
while p < len(b):
    n, t = struct.unpack(">I4s", b[p:p + 8])
    if t == b"IDAT":
        data += b[p + 8:p + 8 + n]
    p += 12 + n
raw = zlib.decompress(data)
assert b[24] == 8 and b[25] in (2, 6), "bit depth %d, colour type %d" % (b[24], b[25])
bpp = 3 if b[25] == 2 else 4
stride = w * bpp
prev, colours = bytearray(stride), set()
for j in range(h):
    f, row = raw[j * (stride + 1)], bytearray(raw[j * (stride + 1) + 1:(j + 1) * (stride + 1)])
    for i in range(stride):
        a = row[i - bpp] if i >= bpp else 0
        up = prev[i]
        c = prev[i - bpp] if i >= bpp else 0
        if f == 1: row[i] = (row[i] + a) & 255
        elif f == 2: row[i] = (row[i] + up) & 255
        elif f == 3: row[i] = (row[i] + (a + up) // 2) & 255
        elif f == 4:
            q = a + up - c
            pa, pb, pc = abs(q - a), abs(q - up), abs(q - c)
            row[i] = (row[i] + (a if pa <= pb and pa <= pc else up if pb <= pc else c)) & 255
    prev = row
    if 215 <= j < 330:  # rows where every drum holds material at angle 0
        colours.update(bytes(row[k:k + 3]) for k in range(280 * bpp, 360 * bpp, bpp))
assert len(colours) >= 8, "only %d colours below the chord" % len(colours)
print(len(colours))
PY
    ); then ok "$n: PNG 640 x 400, $c colours below the chord"; else bad "$n: not the map expected"; fi
  done
done

lines=$(grep -cE '^(square|hexagon|triangle|ellipse1\.5|ellipse2)(-f0\.[37])?-lpe(5|20) +Id\([0-9.]+\) = [0-9.]+, Id\([0-9.]+\) = [0-9.]+, Id\(\+1/8\) = [0-9.]+; lobes mode [0-9]+ \(peak [0-9]+, share [0-9.]+, RMS [0-9.]+\); \+1/8: mode [0-9]+ \(peak [0-9]+, share [0-9.]+, RMS [0-9.]+\)$' "$tmp/out.txt")
[ "$lines" = 30 ] && ok "thirty case lines with Id and lobes at two phases" || bad "$lines case lines, not 30"
if [ "${GALLERY_DRUMS_FULL:-0}" = 1 ]; then
  while IFS= read -r ln; do
    grep -qF -- "$ln" "$here/../docs/gallery.md" && ok "quoted in docs/gallery.md: ${ln%%;*}" ||
      bad "not in docs/gallery.md: $ln"
  done <"$tmp/out.txt"
fi
finish
