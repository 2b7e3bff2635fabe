#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Runs every libFuzzer target in tests/fuzz for SECONDS each (default 60),
# built with clang, ASan and UBSan, starting from the seed corpora in
# tests/fuzz/corpus.  New inputs go to build-fuzz/corpus/<target> (never into
# the repository); a crash leaves its input in build-fuzz/artifacts and makes
# the script fail.
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#   scripts/fuzz.sh --build-only [TARGET...]     only build the targets
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_only=0
if [ "${1:-}" = --build-only ]; then
    build_only=1
    shift
    seconds=0
else
    seconds=${1:-60}
    shift || true
fi
dir=build-fuzz
clangxx=$(command -v clang++-19 || true)
[ -n "$clangxx" ] || { echo "fuzz: clang++-19 is missing (apt-get install clang-19 libclang-rt-19-dev)" >&2; exit 1; }

if [ ! -f "$dir/build.ninja" ]; then
    # clang's warnings differ from g++'s; the g++ build is the one that
    # enforces -Werror, this one looks for crashes.
    # Both compilers: libaccelcal (C) is fuzzed too.
    # OSS-Fuzz's flags: -O1 and line tables only (-gline-tables-only), what
    # a crash's stack trace needs; -O2 with full debug information took a
    # quarter more CPU to build (docs/benchmarks.md "## ci").
    # ACCELCAL_FUZZ_OPTIMIZATION=0: CI's seconds of fuzzing are a check of
    # the harnesses and the clang build more than a search, and -O0 halves
    # the build (the fit's Eigen code, which the store's and the captures'
    # parsers link, is most of it); the long runs keep -O1.
    # A unity build, eight sources a unit, as the other builds.
    CC=${clangxx/clang++/clang} CXX=$clangxx meson setup "$dir" -Dfuzzing=true -Db_sanitize=address,undefined \
        -Db_lundef=false -Dwerror=false -Dkernel-rig=disabled \
        -Doptimization="${ACCELCAL_FUZZ_OPTIMIZATION:-1}" -Ddebug=false \
        -Dc_args=-gline-tables-only -Dcpp_args=-gline-tables-only \
        -Dunity=on -Dunity_size=8 >/dev/null
elif [ -n "${ACCELCAL_FUZZ_OPTIMIZATION:-}" ]; then
    # Asked for another level than the build has (a long run after CI's -O0).
    meson configure "$dir" -Doptimization="$ACCELCAL_FUZZ_OPTIMIZATION" >/dev/null
fi

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    mapfile -t targets < <(ls tests/fuzz/corpus)
fi
ninja -C "$dir" -j"${ACCELCAL_JOBS:-$(nproc)}" $(printf 'tests/fuzz/fuzz_%s ' "${targets[@]}") >/dev/null
[ $build_only = 0 ] || exit 0

export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export ASAN_OPTIONS=detect_leaks=1
mkdir -p "$dir/artifacts"
# Targets run side by side, one per core (ACCELCAL_FUZZ_JOBS): each gets its
# SECONDS of wall time either way.
fuzz_jobs=${ACCELCAL_FUZZ_JOBS:-$(nproc)}
fuzz_one() {
    local t=$1
    mkdir -p "$dir/corpus/$t"
    if "$dir/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
        -artifact_prefix="$dir/artifacts/$t-" -print_final_stats=1 \
        "$dir/corpus/$t" "tests/fuzz/corpus/$t" >"$dir/fuzz-$t.log" 2>&1; then
        echo ok >"$dir/fuzz-$t.result"
    else
        echo "CRASH (see $dir/fuzz-$t.log)" >"$dir/fuzz-$t.result"
    fi
}
running=0
for t in "${targets[@]}"; do
    rm -f "$dir/fuzz-$t.result"
    fuzz_one "$t" &
    running=$((running + 1))
    if [ $running -ge "$fuzz_jobs" ]; then
        wait -n || true
        running=$((running - 1))
    fi
done
wait

rc=0
printf '%-20s %12s %8s %8s %s\n' target executions cov ft result
for t in "${targets[@]}"; do
    log="$dir/fuzz-$t.log"
    result=$(cat "$dir/fuzz-$t.result" 2>/dev/null || echo "did not run")
    [ "$result" = ok ] || rc=1
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
    ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
    printf '%-20s %12s %8s %8s %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$result"
done
# A clean clone's CI keeps only what is printed: show each crash's report
# and the input that caused it, escaped.
for t in "${targets[@]}"; do
    [ "$(cat "$dir/fuzz-$t.result" 2>/dev/null)" = ok ] && continue
    echo "--- $t: $dir/fuzz-$t.log (last 40 lines)"
    tail -n 40 "$dir/fuzz-$t.log" 2>/dev/null || true
    for input in "$dir/artifacts/$t-"*; do
        [ -f "$input" ] || continue
        echo "--- $t: input $input ($(stat -c %s "$input") bytes, first 2 KiB, C-escaped)"
        head -c 2048 "$input" | od -An -c | head -n 64
    done
done
exit $rc
