#!/usr/bin/env bash
# Frame rates (GL and CPU methods) at the sizes issue #5 names: the bench worlds (worlds/bench)
# with their volumes generated at 256³ uint8, at 512×512 and 1024×768, sample distance 1 and
# 0.5 voxel, first frame and median of an orbit (`volscene render --frames N --orbit 3`).
# Writes OUT/speed.csv and OUT/speed.md; the VTK 9.1 figures the issue quotes for this
# machine (llvmpipe) are set beside raycast's.
#
# usage: scripts/gl_speed.sh [OUT] [FRAMES] [METHODS]   (default docs/bench, 10, raycast)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/bench}
frames=${2:-10}
methods=${3:-raycast}
volscene=build/volscene
[ -x "$volscene" ] || { echo "gl_speed.sh: build first ($volscene is missing)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/bench" "$work/data" "$out"
for kind in blobs marschner-lobb shepp-logan; do
  "$volscene" generate "$kind" "$work/data/$kind.nrrd" --dims 256 >/dev/null
done
cp worlds/bench/*.wrl "$work/bench/"

# VTK 9.1 on llvmpipe, 512×512, step 1 (issue #5): best mapper on blobs and on the dense
# Marschner–Lobb field, and with translucent geometry and volume peeling (hybrid).
vtk_fps() {
  case "$1" in
    blobs) echo 14 ;;
    marschner-lobb) echo 4.8 ;;
    hybrid) echo 3.9 ;;
  esac
}

csv="$out/speed.csv"
echo "world,method,width,height,step,first_ms,median_ms,fps" >"$csv"
for world in blobs marschner-lobb hybrid; do
  for size in 512x512 1024x768; do
    for step in 1 0.5; do
      for method in ${methods//,/ }; do
        line=$("$volscene" render "$work/bench/$world.wrl" -o "$work/frame.png" --size "$size" \
          --method "$method" --step "$step" --frames "$frames" --orbit 3)
        first=$(echo "$line" | awk '{print $4}')
        median=$(echo "$line" | awk '{print $6}')
        fps=$(awk -v m="$median" 'BEGIN { printf "%.2f", 1000 / m }')
        echo "$world,$method,${size%x*},${size#*x},$step,$first,$median,$fps" >>"$csv"
        echo "$world $method $size step $step: first $first ms, median $median ms ($fps fps)" >&2
      done
    done
  done
done

{
  echo "# Frame rates, 256³ uint8 volumes"
  echo
  echo "\`scripts/gl_speed.sh $out $frames $methods\` on $(nproc) cores, $(uname -m), llvmpipe"
  echo "(OSMesa); median of $frames orbit frames 3° apart after the first. The VTK column is the"
  echo "issue's figure for VTK 9.1's best mapper on this machine at 512×512, step 1; the target"
  echo "is 2× it (3× for hybrid) at equal or better PSNR against the reference. VTK measured on"
  echo "this machine at matched settings, with PSNR, is in vtk.md (scripts/vtk_compare.py)."
  echo
  echo "| world | method | size | step | first ms | median ms | fps | VTK fps | ratio |"
  echo "|---|---|---|---|---:|---:|---:|---:|---:|"
  tail -n +2 "$csv" | while IFS=, read -r world method width height step first median fps; do
    vtk="" ratio=""
    if [ "$width" = 512 ] && [ "$step" = 1 ]; then
      vtk=$(vtk_fps "$world")
      ratio=$(awk -v a="$fps" -v b="$vtk" 'BEGIN { printf "%.2f×", a / b }')
    fi
    echo "| $world | $method | ${width}×${height} | $step | $first | $median | $fps | $vtk | $ratio |"
  done
} >"$out/speed.md"
echo "wrote $csv and $out/speed.md"
