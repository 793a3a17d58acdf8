#!/usr/bin/env bash
# Checks that no file of src/ or apps/ includes a header of a layer above its own (README, "Source
# layout"): a file of src/<layer>/ may include "<l>/..." only for the layers <l> that its include
# root build/layers/<layer>/ links to (CMakeLists.txt's oops_layer: the layer and those it
# depends on), never by a relative path ("../"); apps/ may include any layer. Outside
# src/domains/, a domain's own headers are not included: run/ and apps/ reach the plug-ins
# through domains/registry.hpp. The build fails on a backward include in a file it compiles; this
# check covers headers too, whether compiled in their own layer or not.
# Usage: scripts/check-layers.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
roots=$build/layers
if [ ! -d "$roots" ]; then
  echo "check-layers: no $roots (configure first: cmake -S . -B $build)" >&2
  exit 2
fi
layers=$(cd "$roots" && ls | tr "\n" " ")
bad=0
check() {  # file, layer it belongs to, the layers it may include
  local f=$1 layer=$2 allowed=" $3 "
  while IFS= read -r line; do
    local n=${line%%:*} inc=${line#*:}
    inc=${inc#*\"}
    inc=${inc%%\"*}
    local top=${inc%%/*}
    if [[ $inc == *../* ]]; then
      echo "$f:$n: #include \"$inc\": a relative path past the layer's folder" >&2
      bad=1
    elif [[ $inc == */* && " $layers " == *" $top "* && $allowed != *" $top "* ]]; then
      echo "$f:$n: #include \"$inc\": layer $layer may not include layer $top" >&2
      bad=1
    elif [[ $layer != domains && $top == domains && $inc != domains/registry.hpp ]]; then
      echo "$f:$n: #include \"$inc\": outside src/domains/, only domains/registry.hpp" >&2
      bad=1
    fi
  done < <(grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$f" || true)
}
for layer in $layers; do
  [ -d "src/$layer" ] || continue
  allowed=$(cd "$roots/$layer" && ls | tr '\n' ' ')
  while IFS= read -r f; do check "$f" "$layer" "$allowed"; done \
    < <(find "src/$layer" -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.def' \) | sort)
done
# every folder of src/ is a layer (a new one needs its oops_layer in CMakeLists.txt)
for d in src/*/; do
  d=${d%/}
  [[ " $layers " == *" ${d#src/} "* ]] || { echo "$d: not a layer of CMakeLists.txt" >&2; bad=1; }
done
while IFS= read -r f; do check "$f" apps "$layers"; done < <(find apps -type f -name '*.[ch]pp' | sort)
if [ $bad -ne 0 ]; then
  echo "check-layers: backward includes (see README, Source layout)" >&2
  exit 1
fi
echo "check-layers: every include is of the file's own layer or one below it"
