#!/bin/bash
# test_drum_movie.sh -- `granseg movie --shape` (tools/granseg/drum_cmd.c
# drum_movie, its frames drawn by the run's map): a GIF89a with a frame every
# 1/N rotation, each the drum at its angle (the square's corner on top at 1/8
# rotation, a side at 0), the mixed start one colour and the pattern after a
# rotation many; bad shapes and options refused in one line, exit 2, nothing
# written.  The GIF is decoded here (stdlib Python: blocks and LZW).
G=${1:?usage: test_drum_movie.sh path/to/granseg}
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"

if "$G" movie --shape square --eps 0.2 --grid 24 --rotations 1 --frames-per-rotation 8 \
     --quiet --out "$tmp/sq.gif" && [ "$(head -c 6 "$tmp/sq.gif")" = "GIF89a" ]; then
  ok "movie --shape square writes a GIF89a ($(wc -c <"$tmp/sq.gif") bytes)"
else bad "movie --shape square"; fi

# a chord off the axis: the triangle at fill 0.3 (the drum above it empty)
if "$G" movie --shape polygon:3 --fill 0.3 --eps 0.2 --grid 16 --rotations 0.25 \
     --frames-per-rotation 4 --quiet --out "$tmp/tri.gif" && [ "$(head -c 6 "$tmp/tri.gif")" = "GIF89a" ]; then
  ok "movie --shape polygon:3 --fill 0.3 writes a GIF89a ($(wc -c <"$tmp/tri.gif") bytes)"
else bad "movie --shape polygon:3 --fill 0.3"; fi

cat >"$tmp/gif.py" <<'PY'
import sys

def frames(path):
    b = open(path, "rb").read()
    w, h, flags = b[6] | b[7] << 8, b[8] | b[9] << 8, b[10]
    p = 13
    pal = []
    if flags & 0x80:
        n = 2 << (flags & 7)
        pal = [tuple(b[p + 3 * i:p + 3 * i + 3]) for i in range(n)]
        p += 3 * n
    out = []
    while b[p] != 0x3B:
        if b[p] == 0x21:  # extension: label, sub-blocks
            p += 2
            while b[p]:
                p += b[p] + 1
            p += 1
        elif b[p] == 0x2C:
            fw, fh, fl = b[p + 5] | b[p + 6] << 8, b[p + 7] | b[p + 8] << 8, b[p + 9]
            assert (fw, fh) == (w, h) and not fl & 0x80, "full frames, global palette"
            p += 10
            mcs = b[p]
            p += 1
            data = bytearray()
            while b[p]:
                data += b[p + 1:p + 1 + b[p]]
                p += b[p] + 1
            p += 1
            idx = lzw(data, mcs, w * h)
            out.append([pal[i] for i in idx])
        else:
            raise ValueError("bad block %#x at %d" % (b[p], p))
    return w, h, out

def lzw(data, mcs, npx):
    clear, end = 1 << mcs, (1 << mcs) + 1
    size, bits, acc, nb, prev, out = mcs + 1, 0, 0, 0, None, []
    table = [[i] for i in range(clear)] + [[], []]
    for byte in data:
        acc |= byte << nb
        nb += 8
        while nb >= size:
            code, acc, nb = acc & ((1 << size) - 1), acc >> size, nb - size
            if code == clear:
                table, size, prev = [[i] for i in range(clear)] + [[], []], mcs + 1, None
                continue
            if code == end:
                return out[:npx]
            if prev is None:
                e = table[code]
            elif code < len(table):
                e = table[code]
                table.append(prev + e[:1])
            else:
                e = prev + prev[:1]
                table.append(e)
            out += e
            prev = e
            if len(table) == 1 << size and size < 12:
                size += 1
    return out[:npx]

w, h, fr = frames(sys.argv[1])
assert (w, h) == (640, 400), (w, h)
assert len(fr) == 9, "frames: %d, not 9 (0 .. 1 rotation by 1/8)" % len(fr)
dark = lambda px: sum(px) < 3 * 90
white = lambda px: min(px) > 240
# the map's layout (drum_cmd.c render_map): circumradius 170 px about
# (320, 210); at 1/8 rotation the square's corner is at the top, (320, 40)
top = lambda f: [f[(41 + dj) * w + 320 + di] for dj in (-1, 0, 1) for di in (-1, 0, 1)]
assert all(white(p) for p in top(fr[0])), "rotation 0: no wall at the top middle"
assert any(dark(p) for p in top(fr[1])), "rotation 1/8: the corner is not on top"
side = sum(any(dark(fr[0][j * w + i]) for j in range(88, 92)) for i in range(220, 420))
assert side == 200, "rotation 0: the top side (z = 0.707, row 89) has %d of 200 px" % side
# the material below the chord (rows 215 .. 325, inside the square at rotations
# 0 and 1): mixed at 0
mat = lambda f: [f[j * w + i] for j in range(215, 326, 3) for i in range(205, 436, 3)]
c0 = set(mat(fr[0]))
cl = set(mat(fr[-1]))
assert len(c0) == 1, "the mixed start has %d colours" % len(c0)
assert len(cl) >= 10, "after a rotation only %d colours" % len(cl)
assert all(fr[k] != fr[k + 1] for k in range(len(fr) - 1)), "two frames alike"
print("9 frames 640x400; the start 1 colour, after a rotation %d; the corner on top at 1/8"
      % len(cl))
PY
if out=$(python3 "$tmp/gif.py" "$tmp/sq.gif" 2>&1); then ok "frames: $out"
else bad "frames: $out"; fi

"$G" movie --shape ellipse:2 --eps 0.2 --grid 16 --rotations 0.25 --frames-per-rotation 4 \
  --quiet --out "$tmp/el.gif" && [ -s "$tmp/el.gif" ] && ok "movie --shape ellipse:2" ||
  bad "movie --shape ellipse:2"
# --cmap: the drum's frames in the map asked for (seq: no white at the mean)
if "$G" movie --shape square --grid 12 --rotations 0.05 --frames-per-rotation 20 --quiet \
     --out "$tmp/d.gif" && "$G" movie --shape square --grid 12 --rotations 0.05 \
     --frames-per-rotation 20 --cmap seq --quiet --out "$tmp/s.gif" && ! cmp -s "$tmp/d.gif" "$tmp/s.gif"; then
  ok "movie --shape --cmap seq draws other colours than the default (div)"
else bad "movie --shape --cmap seq"; fi
"$G" movie --shape circle --rotations 0.05 --frames-per-rotation 40 --quiet --out "$tmp/c.gif" &&
  [ -s "$tmp/c.gif" ] && ok "movie --shape circle is the circle's movie" || bad "movie --shape circle"

check_refused() {
  want=$1
  shift
  "$G" movie "$@" --out "$tmp/bad.gif" 2>"$tmp/err" >/dev/null
  rc=$?
  n=$(wc -l <"$tmp/err")
  if [ $rc -eq 2 ] && [ "$n" -eq 1 ] && grep -q -- "$want" "$tmp/err" && [ ! -e "$tmp/bad.gif" ]; then
    ok "movie $* refused: $(cat "$tmp/err")"
  else bad "movie $* : rc $rc, $n lines: $(cat "$tmp/err")"; fi
}
check_refused "accepted circle, square" --shape hexagon
check_refused "an integer 3 to 4096" --shape polygon:2
check_refused "grid = 4 is out of range: accepted 8 to 1000" --shape square --grid 4
check_refused "grid = 0 is out of range: accepted 8 to 1000" --shape square --grid 0
check_refused "--grid needs a non-circular --shape" --grid 30
check_refused "lambda = -1 is out of range" --shape square --lambda -1
check_refused "fill = 0.99 is out of range" --shape square --fill 0.99
finish
