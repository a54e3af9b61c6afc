#!/usr/bin/env bash
# Every C++ file is clang-formatted with the root .clang-format.
set -euo pipefail
cd "$(dirname "$0")/../.."
bad=0
while IFS= read -r f; do
  if ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1; then
    echo "not clang-formatted: $f"
    bad=1
  fi
done < <(git ls-files '*.cpp' '*.hpp' '*.cpp.in' 2>/dev/null || find apps src include tests -name '*.[ch]pp')
if [ $bad -eq 0 ]; then echo "format: ok"; fi
exit $bad
