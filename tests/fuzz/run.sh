#!/usr/bin/env bash
# Build the libFuzzer targets with clang (ASan + UBSan) and fuzz each for a
# bounded time from the corpus kept in tests/fuzz/corpus; new inputs found
# go to a scratch directory, crashes fail the run.
#   usage: tests/fuzz/run.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/../.."
secs=${1:-60}
b=build-fuzz
inc="-Iinclude -Isrc -Itools/granseg $(pkg-config --cflags hdf5 libcjson cairo gsl)"
libs="$(pkg-config --libs hdf5 libcjson cairo gsl) -lgif -lpthread -lm"
tools=$(ls tools/granseg/*.c | grep -v '/main.c$')
mkdir -p $b
clang -std=c11 -D_POSIX_C_SOURCE=200809L -g -O1 -fsanitize=fuzzer,address,undefined \
  -fno-sanitize-recover=undefined $inc tests/fuzz/fuzz_args.c $tools src/*.c \
  $libs -o $b/fuzz_args
tools_nomain=$(echo $tools)
clang -std=c11 -D_POSIX_C_SOURCE=200809L -g -O1 -fsanitize=fuzzer,address,undefined \
  -fno-sanitize-recover=undefined $inc tests/fuzz/fuzz_cases.c $tools_nomain src/*.c \
  $libs -o $b/fuzz_cases
clang -std=c11 -D_POSIX_C_SOURCE=200809L -g -O1 -fsanitize=fuzzer,address,undefined \
  -fno-sanitize-recover=undefined $inc tests/fuzz/fuzz_files.c $tools src/*.c \
  $libs -o $b/fuzz_files
half=$(( (secs + 2) / 3 ))
for t in args cases files; do
  scratch=$(mktemp -d)
  $b/fuzz_$t -max_total_time="$half" -max_len=2048 -timeout=10 -print_final_stats=1 -close_fd_mask=2 \
    "$scratch" tests/fuzz/corpus/$t 2>&1 | tail -6
  rm -rf "$scratch"
  echo "fuzz_$t: ${half} s without a crash"
done
