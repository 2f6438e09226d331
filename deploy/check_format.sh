#!/usr/bin/env bash
# The C++ files changed since BASE (default: the previous commit) must match .clang-format.
#   deploy/check_format.sh [BASE]      e.g. deploy/check_format.sh main   before you merge a branch
# Prints each file that differs with the command that fixes it; exits 1 if any does. A clone
# without BASE (a shallow one) has nothing to compare and passes, saying so.
set -euo pipefail
cd "$(dirname "$0")/.."
base="${1:-HEAD~1}"
if ! command -v clang-format > /dev/null; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq clang-format
fi
if ! git rev-parse -q --verify "$base^{commit}" > /dev/null; then
  echo "check_format: $base is not in this clone; nothing to compare"
  exit 0
fi
bad=0 checked=0
while IFS= read -r file; do
  [ -f "$file" ] || continue
  checked=$((checked + 1))
  if ! clang-format --dry-run --Werror "$file" > /dev/null 2>&1; then
    echo "check_format: $file differs from .clang-format (fix: clang-format -i $file)"
    bad=1
  fi
done < <(git diff --name-only --diff-filter=AM "$base" HEAD -- '*.cpp' '*.hpp' '*.h' '*.cc')
echo "check_format: $checked C++ file(s) changed since $base checked"
exit $bad
