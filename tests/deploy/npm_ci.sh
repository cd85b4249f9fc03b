#!/usr/bin/env bash
# Installs the validators' npm packages (tests/deploy/package-lock.json, exact versions) into
# DIR/node_modules with `npm ci`, once per lock file: later runs find the stamp and need no
# network. Usage: npm_ci.sh SOURCE_DIR/tests/deploy DIR [NPM]
set -euo pipefail
src="$1"
dir="$2"
npm="${3:-npm}"
mkdir -p "$dir"
hash=$(sha256sum "$src/package-lock.json" | cut -d' ' -f1)
stamp="$dir/node_modules/.rotordem-lock"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$hash" ]; then
  echo "deploy validators: node_modules up to date ($dir)"
  exit 0
fi
cp "$src/package.json" "$src/package-lock.json" "$dir/"
if ! (cd "$dir" && "$npm" ci --no-audit --no-fund --ignore-scripts --loglevel=error); then
  echo "deploy validators: npm ci failed in $dir; the npm registry must be reachable once" \
       "(afterwards the installed packages are reused offline)" >&2
  exit 1
fi
echo "$hash" >"$stamp"
echo "deploy validators: installed $(ls "$dir/node_modules" | wc -l) packages into $dir"
