#!/usr/bin/env bash
# `buf lint` (STANDARD rules, proto/buf.yaml) over the wire schema. buf comes from the npm
# package @bufbuild/buf, installed into the build tree when not already there.
set -euo pipefail
source_dir=$1 build_dir=$2
buf=""
for candidate in "$build_dir/npm/node_modules/.bin/buf" /tmp/buf/node_modules/.bin/buf; do
  if [[ -x "$candidate" ]]; then buf=$candidate; break; fi
done
if [[ -z "$buf" ]]; then
  if ! command -v npm >/dev/null 2>&1; then
    echo "SKIP: npm not available, cannot install @bufbuild/buf"
    exit 0
  fi
  mkdir -p "$build_dir/npm"
  npm install --prefix "$build_dir/npm" --no-audit --no-fund --silent @bufbuild/buf@1 >/dev/null
  buf="$build_dir/npm/node_modules/.bin/buf"
fi
cd "$source_dir/proto"
"$buf" lint
echo "buf lint: clean"
