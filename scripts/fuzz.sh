#!/usr/bin/env bash
# Fuzzes, with libFuzzer + AddressSanitizer + UndefinedBehaviorSanitizer, three
# targets in turn: the .ptz decoder, the tool's point-file readers, and the
# encoder's round trip (any cloud and options: a clear refusal, or a file that
# decodes to exactly the quantised points).
#
#   scripts/fuzz.sh                    # 60 s of the decoder, 30 s of each of the others
#   FUZZ_SECONDS=600 scripts/fuzz.sh   # longer run (the others get half of it each)
#   FUZZ_SECONDS=0 scripts/fuzz.sh     # build, refresh seeds, replay regressions only
#
# Environment: FUZZ_SECONDS (default 60), FUZZ_READER_SECONDS and
# FUZZ_ROUNDTRIP_SECONDS (default half of FUZZ_SECONDS each), CXX (default clang++),
# FUZZ_FRESH=1 to start from the seeds again instead of the corpora grown by earlier
# runs, PTZ_MODELS (default $PTZ_SHARED_DIR/models, PTZ_SHARED_DIR defaulting to
# ../shared) for seeds made from the real models.
#
# Everything is built in build-fuzz/ (git-ignored):
#   fuzz_decode      the decoder's target (tests/fuzz/fuzz_decode.cpp + the decoder sources)
#   fuzz_readers     the readers' target (tests/fuzz/fuzz_readers.cpp + native/io)
#   fuzz_roundtrip   the encoder's target (tests/fuzz/fuzz_roundtrip.cpp + the codec)
#   make_corpus      the seed generator (tests/fuzz/make_corpus.cpp + codec + native/io)
#   seeds/           seeds made from the models this run (not committed)
#   corpus/          the working corpus: committed seeds + seeds + what the fuzzer found
#   reader-seeds/, reader-corpus/, roundtrip-seeds/, roundtrip-corpus/
#                    the same for the other two targets (their seeds are all made by make_corpus)
#   artifacts/       crashes, timeouts and out-of-memory inputs of this run
# A crash found here belongs in tests/fuzz/regressions/ once it is understood;
# every file there is replayed at the end.  Exit status is non-zero on any crash.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 2
root=$(pwd)
out=build-fuzz
seconds=${FUZZ_SECONDS:-60}
reader_seconds=${FUZZ_READER_SECONDS:-$((seconds / 2))}
roundtrip_seconds=${FUZZ_ROUNDTRIP_SECONDS:-$((seconds / 2))}
cxx=${CXX:-clang++}
models=${PTZ_MODELS:-${PTZ_SHARED_DIR:-$root/../shared}/models}
mkdir -p "$out"

die() { echo "fuzz.sh: $*" >&2; exit 2; }
command -v "$cxx" >/dev/null || die "$cxx not found (apt-get install clang libclang-rt-dev)"

# The decoder sources are PTZ_DECODE_SOURCES of codec/CMakeLists.txt.
decode_sources=$(sed -n '/set(PTZ_DECODE_SOURCES/,/)/p' codec/CMakeLists.txt | grep -o 'src/[a-z_]*\.cpp' | sed 's|^|codec/|')
[ -n "$decode_sources" ] || die "cannot read PTZ_DECODE_SOURCES from codec/CMakeLists.txt"
# cmake_list FILE VAR: the sources that `set(VAR ...)` of a CMakeLists.txt lists.
cmake_list() { sed -n "/set($2/,/)/p" "$1" | grep -o '[a-z_/]*\.cpp' | sed "s|^|${1%/CMakeLists.txt}/|"; }
all_codec_sources="$decode_sources $(cmake_list codec/CMakeLists.txt PTZ_ENCODE_SOURCES)"
io_sources=$(cmake_list native/CMakeLists.txt PTZ_IO_SOURCES)
[ -n "$io_sources" ] || die "cannot read PTZ_IO_SOURCES from native/CMakeLists.txt"

# True when $1 is missing or older than any of the other arguments (files).
stale() {
  local target=$1; shift
  [ -e "$target" ] || return 0
  for f in "$@"; do [ "$f" -nt "$target" ] && return 0; done
  return 1
}
headers=$(ls codec/include/ptz/*.h codec/src/*.h native/io/*.h)

# 1. The fuzz targets.  -ffp-contract=off as in the library build: the decoder's
#    normal propagation must not depend on FMA contraction.
# shellcheck disable=SC2054
fuzz_flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -fno-omit-frame-pointer -ffp-contract=off -fno-fast-math -pthread -Icodec/include -Icodec/src
            -Inative -I/usr/include/liblzf)
# build TARGET SOURCES...: builds $out/TARGET from tests/fuzz/TARGET.cpp and the sources, when stale.
build() {
  local target=$1; shift
  # shellcheck disable=SC2086
  if stale "$out/$target" "tests/fuzz/$target.cpp" "$@" $headers scripts/fuzz.sh; then
    echo "== building $out/$target"
    "$cxx" "${fuzz_flags[@]}" "tests/fuzz/$target.cpp" "$@" -llzf -o "$out/$target.tmp" \
      || die "building $target failed"
    mv "$out/$target.tmp" "$out/$target"
  fi
}
# shellcheck disable=SC2086
build fuzz_decode $decode_sources
# shellcheck disable=SC2086
build fuzz_readers $io_sources
# shellcheck disable=SC2086
build fuzz_roundtrip $all_codec_sources

# 2. The seed generator (plain optimised build; it links the encoder and the readers).
gen_flags=(-std=c++17 -O2 -ffp-contract=off -fno-fast-math -Icodec/include -Icodec/src -Inative
           -I/usr/include/liblzf)
# shellcheck disable=SC2086
if stale "$out/make_corpus" tests/fuzz/make_corpus.cpp $all_codec_sources $io_sources $headers scripts/fuzz.sh; then
  echo "== building $out/make_corpus"
  # shellcheck disable=SC2086
  "$cxx" "${gen_flags[@]}" tests/fuzz/make_corpus.cpp $all_codec_sources $io_sources -llzf -pthread \
    -o "$out/make_corpus.tmp" || die "building make_corpus failed"
  mv "$out/make_corpus.tmp" "$out/make_corpus"
fi

# 3. Seeds: the committed synthetic corpus, plus fresh seeds from this encoder
#    (synthetic and, when the models are there, small subsets of them); the seeds
#    of the readers and of the round trip.
echo "== seeds"
model_args=()
if [ -d "$models" ]; then model_args=(--models "$models"); else echo "(no models at $models: synthetic seeds only)"; fi
rm -rf "$out/seeds" "$out/reader-seeds" "$out/roundtrip-seeds"
"$out/make_corpus" "$out/seeds" "${model_args[@]}" || die "make_corpus failed"
"$out/make_corpus" --readers "$out/reader-seeds" "${model_args[@]}" || die "make_corpus --readers failed"
"$out/make_corpus" --roundtrip "$out/roundtrip-seeds" || die "make_corpus --roundtrip failed"
[ "${FUZZ_FRESH:-0}" = 1 ] && rm -rf "$out/corpus" "$out/reader-corpus" "$out/roundtrip-corpus"
mkdir -p "$out/corpus" "$out/reader-corpus" "$out/roundtrip-corpus" "$out/artifacts"
# (The regression inputs are replayed separately below, not fuzzed from: one that
# still crashes would stop every run at start-up.)
# Committed seeds get a prefix, so a fresh seed of the same name (from a changed
# encoder) does not replace them; fresh seeds replace last run's.
for f in tests/fuzz/corpus/*.ptz; do [ -e "$f" ] && cp "$f" "$out/corpus/v1-${f##*/}"; done
cp "$out/seeds"/*.ptz "$out/corpus/"
cp "$out/reader-seeds"/* "$out/reader-corpus/"
cp "$out/roundtrip-seeds"/* "$out/roundtrip-corpus/"
echo "corpus: $(ls "$out/corpus" | wc -l) files, $(du -sk "$out/corpus" | cut -f1) KB"

status=0
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

# 4. Fuzz, one target at a time (the machine is shared).
# run_fuzzer TARGET CORPUS SECONDS WHAT LIBFUZZER-FLAGS...
run_fuzzer() {
  local target=$1 corpus=$2 secs=$3 what=$4; shift 4
  [ "$secs" -gt 0 ] || return 0
  echo "== fuzzing $what for ${secs}s"
  local log="$out/$target.log"
  "$out/$target" "$out/$corpus" -max_total_time="$secs" -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$out/artifacts/$target-" "$@" >"$log" 2>&1
  local rc=$?
  grep -E '^(INFO: Seed|#[0-9]+[[:space:]]+(INITED|DONE))' "$log"
  if [ $rc -ne 0 ]; then
    status=1
    echo "!! $target stopped with status $rc; the report:"
    grep -E -A40 '^==[0-9]+==ERROR|runtime error|deadly signal|ALARM|out-of-memory|malloc\(' "$log" | head -80
    ls -l "$out/artifacts/"
    echo "!! inputs are in $out/artifacts/$target-*; replay one with: $out/$target FILE"
  fi
  local execs rate cov counters
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$')
  cov=$(grep -E '^#[0-9]+[[:space:]]' "$log" | tail -1 | grep -o 'cov: [0-9]*' | grep -o '[0-9]*')
  counters=$(grep -o 'Loaded 1 modules *([0-9]*' "$log" | grep -o '[0-9]*$')
  echo "$what: ${execs:-?} executions in ${secs}s (${rate:-?}/s), coverage: ${cov:-?} of ${counters:-?} edges," \
       "corpus now $(ls "$out/$corpus" | wc -l) files (log: $log)"
}
run_fuzzer fuzz_decode corpus "$seconds" "the decoder" -timeout=10 -max_len=65536
# -malloc_limit_mb: a file of at most -max_len bytes must not make a reader
# allocate much, whatever counts its header claims.
run_fuzzer fuzz_readers reader-corpus "$reader_seconds" "the readers" -timeout=10 -max_len=65536 -malloc_limit_mb=256
run_fuzzer fuzz_roundtrip roundtrip-corpus "$roundtrip_seconds" "the encoder's round trip" -timeout=30 -max_len=4096

# 5. Replay the committed regression inputs (each must run without a crash).
regressions=()
for f in tests/fuzz/regressions/*; do
  case "$f" in */README*|*'*') ;; *) regressions+=("$f") ;; esac
done
if [ ${#regressions[@]} -gt 0 ]; then
  echo "== replaying ${#regressions[@]} regression inputs"
  : >"$out/replay.log"
  failed=0
  for f in "${regressions[@]}"; do
    if ! "$out/fuzz_decode" -rss_limit_mb=2048 -timeout=10 "$f" >"$out/replay.one" 2>&1; then
      failed=$((failed + 1))
      echo "!! $f crashes the decoder:"
      grep -E 'ERROR|runtime error|deadly signal|ALARM|#[0-9]+ 0x' "$out/replay.one" | head -20
    fi
    cat "$out/replay.one" >>"$out/replay.log"
  done
  rm -f "$out/replay.one"
  if [ $failed -gt 0 ]; then status=1; echo "!! $failed of ${#regressions[@]} regression inputs crash (log: $out/replay.log)"
  else echo "all ${#regressions[@]} regression inputs pass"; fi
fi

[ $status -eq 0 ] && echo "fuzz.sh: no crashes" || echo "fuzz.sh: FAILED (see above)"
exit $status
