#!/usr/bin/env bash
# Checks that every file in src/ includes only its own layer, the layers below it and the
# public headers (include/kinefit/), that the public headers include no internal header, and
# that the CLI (app/) and the Python module (python/src/) use only the public headers.
# Prints one line per violation and exits 1 if there is any. The test suite runs it.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each layer and the internal layers it may include (besides itself).
declare -A allowed=(
  [util]=""
  [model]="util"
  [io]="util model"
  [solve]="util model"
  [physics]="util model solve"
  [api]="util model io solve physics"
  [options]="util model io solve"
  [render]="util model io solve physics api"
  [report]="util model io solve physics api render"
  [eval]="util model io solve physics api options render report"
)

status=0
for dir in src/*/; do
  layer=$(basename "$dir")
  if [ -z "${allowed[$layer]+set}" ]; then
    echo "src/$layer: a folder that is not a known layer (add it to tools/check_layers.sh)"
    status=1
    continue
  fi
  while IFS=: read -r file _ include; do
    target=$(sed -E 's/.*#include "([^"]+)".*/\1/' <<<"$include")
    case "$target" in
      kinefit/*) continue ;;
      */*) ;;
      *) continue ;;  # a sibling file of the same folder
    esac
    used=${target%%/*}
    [ "$used" = "$layer" ] && continue
    ok=0
    for l in ${allowed[$layer]}; do [ "$l" = "$used" ] && ok=1; done
    if [ $ok = 0 ]; then
      echo "$file includes $target: layer $layer may include only ${allowed[$layer]:-nothing} (and itself)"
      status=1
    fi
  done < <(grep -Hn '#include "' "$dir"*.[ch]pp || true)
done

while IFS=: read -r file _ include; do
  target=$(sed -E 's/.*#include "([^"]+)".*/\1/' <<<"$include")
  case "$target" in
    kinefit/*) ;;
    *) echo "$file includes $target: public headers include only other public headers"; status=1 ;;
  esac
done < <(grep -Hn '#include "' include/kinefit/*.hpp || true)
while IFS=: read -r file _ include; do
  target=$(sed -E 's/.*#include "([^"]+)".*/\1/' <<<"$include")
  case "$target" in
    kinefit/*) ;;
    */*) echo "$file includes $target: the CLI and the Python module use only the public headers"; status=1 ;;
    *) [ -e "$(dirname "$file")/$target" ] || { echo "$file includes $target, which is not beside it"; status=1; } ;;
  esac
done < <(grep -Hn '#include "' app/*.[ch]pp python/src/*.cpp || true)
exit $status
