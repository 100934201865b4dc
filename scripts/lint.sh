#!/usr/bin/env bash
# Style checks that CI runs first: every C++ file formatted with the repository's
# .clang-format, and every JavaScript file clean under ESLint (eslint.config.js: its
# recommended rules and one formatting style).  Fix with
#   clang-format -i $(git ls-files '*.cpp' '*.h')
#   npx eslint --fix .
set -euo pipefail
cd "$(dirname "$0")/.."
status=0
mapfile -t cpp < <(git ls-files '*.cpp' '*.h')
if ! clang-format --dry-run -Werror "${cpp[@]}"; then
  echo "lint: the files above are not clang-formatted (clang-format -i FILE)" >&2
  status=1
fi
# The committed files only, so that a stray script in a working copy does not fail
# the check; eslint.config.js says which of them it skips (web/lib/, wasm/post.js).
mapfile -t js < <(git ls-files '*.js' '*.mjs')
if [ ! -x node_modules/.bin/eslint ]; then
  echo "lint: node_modules/.bin/eslint missing: run npm ci (scripts/setup.sh does)" >&2
  status=1
elif ! node_modules/.bin/eslint --max-warnings 0 --no-warn-ignored "${js[@]}"; then
  echo "lint: ESLint found the problems above (npx eslint --fix . fixes the formatting ones)" >&2
  status=1
fi
[ $status -eq 0 ] && echo "lint: ${#cpp[@]} C++ files formatted, ${#js[@]} JavaScript files clean under ESLint"
exit $status
