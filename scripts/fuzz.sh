#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) in build-fuzz/ and runs each for a while,
# seeded with the shared corpus: the classic world files for the parser, the X3D XML files
# for the XML reader, the volume files for the volume readers. A crash, a leak, a timeout or
# an out-of-memory input fails the run and leaves the input in build-fuzz/findings/.
#   scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
corpus=../shared/corpus
dir=build-fuzz
CC=clang CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DVOLSCENE_FUZZERS=ON -DVOLSCENE_SANITIZE=ON -DVOLSCENE_TESTS=OFF -DVOLSCENE_BENCHMARKS=OFF \
  >/dev/null
cmake --build "$dir" -j "$(nproc)" --target fuzz_parse_world fuzz_parse_xml fuzz_volume_headers

# Seeds: the corpus files a target reads, each copied into a fresh working folder so the
# fuzzer's additions never touch the shared corpus.
seed() {
  local target=$1
  shift
  rm -rf "$dir/seeds/$target"
  mkdir -p "$dir/seeds/$target" "$dir/findings"
  [ -d "$corpus" ] || return 0
  local n=0 file
  # Numbered copies: the corpus holds several files of the same name.
  while IFS= read -r -d '' file; do
    n=$((n + 1))
    cp "$file" "$dir/seeds/$target/$n-$(basename "$file")"
  done < <(find "$corpus" -type f \( "$@" \) -size -256k -print0)
}
seed parse_world -name '*.wrl' -o -name '*.x3dv' -o -name '*.wrz'
seed parse_xml -name '*.x3d'
seed volume_headers -name '*.nrrd' -o -name '*.nhdr' -o -name '*.mh[ad]' -o -name '*.hdr' \
  -o -name '*.nii' -o -name '*.nii.gz' -o -name '*.vti' -o -name '*.vtk'

export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for target in parse_world parse_xml volume_headers; do
  echo "fuzz_$target: $seconds s"
  status=0
  "$dir/fuzz/fuzz_$target" "$dir/seeds/$target" -max_total_time="$seconds" -max_len=65536 \
    -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$dir/findings/$target-" \
    -print_final_stats=1 >"$dir/findings/$target.log" 2>&1 || status=$?
  # The progress lines stay in the log; the summary and any report are shown.
  grep -E "^(stat::number_of_executed_units|stat::new_units_added|==[0-9]+==|SUMMARY|artifact_prefix|Test unit written)" \
    "$dir/findings/$target.log" || true
  if [ "$status" -ne 0 ]; then
    tail -n 60 "$dir/findings/$target.log" >&2
    echo "fuzz_$target failed (status $status): see $dir/findings" >&2
    exit 1
  fi
done
