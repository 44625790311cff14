#!/bin/bash
# test_gallery_laws.sh -- scripts/gallery_laws.sh (docs/gallery.md, "Other
# segregation laws and N species"): run into a scratch directory, then check
# the eight pictures (PNG, the widths the script asks for) and that the
# numbers it prints are the ones docs/gallery.md quotes.  About 25 s of CPU.
G=${1:?usage: test_gallery_laws.sh path/to/granseg}
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"

if bash "$here/../scripts/gallery_laws.sh" "$G" "$tmp" >"$tmp/out.txt" 2>"$tmp/err.txt"; then
  ok "gallery_laws.sh ran"
else bad "gallery_laws.sh failed: $(head -3 "$tmp/err.txt")"; fi
cat "$tmp/out.txt"

for f in density:480 sd-0.3:480 sd-0.5:480 sd-0.7:480 tri-dbar:640 tri-c1:640 tri-c2:640 tri-c3:640; do
  n=${f%%:*} w=${f##*:}
  got=$(python3 -c "import struct,sys; b=open(sys.argv[1],'rb').read(24); \
assert b[:8]==b'\x89PNG\r\n\x1a\n'; print(struct.unpack('>I', b[16:20])[0])" "$tmp/law-$n.png" 2>/dev/null)
  [ "$got" = "$w" ] && ok "law-$n.png: PNG $w px wide" || bad "law-$n.png: width '$got', expected $w"
done

# the documented numbers (docs/gallery.md), to the digits quoted there
want() { grep -qF -- "$2" "$tmp/out.txt" && ok "$1: $2" || bad "$1: '$2' not in the output"; }
want density "density    Id = 0.5618 +- 0.0099, c in [0.0195, 0.9998]"
want "size-density below c*" "sd-0.3     Id = 0.1302 +- 0.0013, c in [0.0005, 0.4785]"
want "size-density at c*" "sd-0.5     Id = 0.0000 +- 0.0000, c in [0.5000, 0.5000]"
want "size-density above c*" "sd-0.7     Id = 0.1302 +- 0.0013, c in [0.5215, 0.9995]"
if python3 - "$tmp/out.txt" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
m = re.search(r"rotation 100: Id = ([0-9.]+), per species ([0-9.e-]+) ([0-9.e-]+) ([0-9.e-]+), mass ([0-9.e+-]+)", t)
v = [float(x) for x in m.groups()]
assert abs(v[0] - 0.29542) < 5e-6 and abs(v[1] - 0.4426) < 5e-5 and abs(v[2] - 0.0878) < 5e-5
assert abs(v[3] - 0.3559) < 5e-5 and abs(v[4]) < 1e-13, v
PY
then ok "tridisperse: Id 0.29542 (0.4426, 0.0878, 0.3559), mass < 1e-13"
else bad "tridisperse numbers differ from docs/gallery.md"; fi
finish
