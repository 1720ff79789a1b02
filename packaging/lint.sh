#!/usr/bin/env bash
# The habits CI checks before it builds anything heavy:
#
#   packaging/lint.sh format     every tracked C++ file is as clang-format (.clang-format) lays it
#                                out; `packaging/lint.sh format --fix` rewrites them
#   packaging/lint.sh tidy DIR   clang-tidy (.clang-tidy) on the product's sources, shared/src
#                                and rtcore/, with the compile commands of the build DIR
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
    run-clang-tidy -p "$build" -quiet -j "$(nproc)" "^$PWD/(shared/src|rtcore)/" > "$build/clang-tidy.log" 2>&1 || {
      sed 's/\x1b\[[0-9;]*m//g' "$build/clang-tidy.log" | grep -E '(warning|error): ' | sort -u >&2
      say "clang-tidy found the above (full log: $build/clang-tidy.log)"
      exit 1
    }
    say "clang-tidy: no findings in shared/src and rtcore/"
    ;;
  *) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
