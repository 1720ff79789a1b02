#!/usr/bin/env bash
# The habits CI checks before it builds anything heavy:
#
#   packaging/lint.sh format     every tracked C++ file is as clang-format (.clang-format) lays it
#                                out; `packaging/lint.sh format --fix` rewrites them
#   packaging/lint.sh tidy DIR   clang-tidy (.clang-tidy) on the product's sources, shared/*/src
#                                and rtcore/, with the compile commands of the build DIR
#   packaging/lint.sh layers     every file of shared/AREA includes archi/ headers only of AREA
#                                and the libraries it links (shared/AREA/CMakeLists.txt PUBLIC)
#
# Any finding fails the run and names the file, the line and the check.
set -euo pipefail
cd "$(dirname "$0")/.."

say() { printf '[lint] %s\n' "$*"; }

case ${1:-} in
  format)
    mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
    if [[ ${2:-} == --fix ]]; then
      clang-format -i "${files[@]}"
      say "formatted ${#files[@]} files"
    else
      clang-format --dry-run --Werror "${files[@]}"
      say "${#files[@]} files laid out as .clang-format says"
    fi
    ;;
  tidy)
    build=${2:?usage: packaging/lint.sh tidy BUILD_DIR (with compile_commands.json)}
    [[ -f $build/compile_commands.json ]] || { say "ERROR: no $build/compile_commands.json; build first"; exit 1; }
    run-clang-tidy -p "$build" -quiet -j "$(nproc)" "^$PWD/(shared/[a-z]+/src|rtcore)/" > "$build/clang-tidy.log" 2>&1 || {
      sed 's/\x1b\[[0-9;]*m//g' "$build/clang-tidy.log" | grep -E '(warning|error): ' | sort -u >&2
      say "clang-tidy found the above (full log: $build/clang-tidy.log)"
      exit 1
    }
    say "clang-tidy: no findings in shared/*/src and rtcore/"
    ;;
  layers)
    # The graph has one home, the areas' CMakeLists.txt; this reads it from there.
    declare -A uses=()
    for dir in shared/*/; do
      area=$(basename "$dir")
      uses[$area]=$(grep -o 'PUBLIC[^)]*' "$dir/CMakeLists.txt" | sed 's/PRIVATE.*//' |
                    { grep -o 'archi_[a-z]*' || true; } | sed 's/^archi_//' | tr '\n' ' ')
    done
    reachable() {  # reachable AREA: AREA and every area it uses, directly or not
      local todo=("$1") seen=" " a
      while ((${#todo[@]})); do
        a=${todo[0]}; todo=("${todo[@]:1}")
        [[ $seen == *" $a "* ]] && continue
        seen+="$a "
        read -ra next <<<"${uses[$a]:-}"
        todo+=("${next[@]}")
      done
      echo "$seen"
    }
    bad=0
    for area in "${!uses[@]}"; do
      allowed=$(reachable "$area")
      while IFS=: read -r file line text; do
        used=$(sed -E 's|.*#include "archi/([a-z_]+)/.*|\1|' <<<"$text")
        if [[ $allowed != *" $used "* ]]; then
          say "$file:$line: includes archi/$used/, which archi_$area does not link (it uses:$allowed)"
          bad=1
        fi
      done < <(git grep -n '#include "archi/' -- "shared/$area/")
    done
    ((bad == 0)) || exit 1
    say "shared/: every area includes only its own headers and those of the libraries it links"
    ;;
  *) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
