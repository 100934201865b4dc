#!/usr/bin/env bash
# Style checks that CI runs first: every C++ file formatted with the repository's
# .clang-format, and every JavaScript file parses.  Fix with
#   clang-format -i $(git ls-files '*.cpp' '*.h')
set -euo pipefail
cd "$(dirname "$0")/.."
status=0
mapfile -t cpp < <(git ls-files '*.cpp' '*.h')
if ! clang-format --dry-run -Werror "${cpp[@]}"; then
  echo "lint: the files above are not clang-formatted (clang-format -i FILE)" >&2
  status=1
fi
mapfile -t js < <(git ls-files '*.js' '*.mjs')
for f in "${js[@]}"; do node --check "$f" || { echo "lint: $f does not parse" >&2; status=1; }; done
[ $status -eq 0 ] && echo "lint: ${#cpp[@]} C++ files formatted, ${#js[@]} JavaScript files parse"
exit $status
