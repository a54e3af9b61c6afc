#!/usr/bin/env bash
# Rewrites the key table of configs/README.md from the code (`mmexplore validate
# --reference`); the text above the table stays. Run after changing a config struct.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build}
readme=configs/README.md
head=$(sed '/^| key | default | meaning |$/,$d' "$readme")
tmp=$(mktemp "$readme.XXXXXX")
{ printf '%s\n' "$head"; "$BUILD_DIR/apps/mmexplore" validate --reference; } >"$tmp"
mv "$tmp" "$readme"
echo "$readme: $(grep -c '^| `' "$readme") keys"
