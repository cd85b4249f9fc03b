#!/usr/bin/env bash
# Regenerates the figures and tables of tests/validation/README.md.
#   tests/validation/run_validation.sh [BUILD_DIR]     (default build/release)
# Writes the sweep files to BUILD_DIR/validation/ (not committed) and the figures to
# tests/validation/figures/. Takes a few minutes on a 2-core machine.
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build/release}"
rd="$build/server/rotordem"
ref="$build/tests/validation/reference_floquet"
out="$build/validation"
mkdir -p "$out" tests/validation/figures
py=/usr/bin/python3

echo "== the bundled sweep (3000-8000 rpm, 10 rpm, automatic numerics)"
/usr/bin/time -f "%e s wall" "$rd" sweep api/examples/adiletta_sweep.json --quiet --out "$out/bundled.h5"
echo "== the seven figure speeds with orbits"
"$rd" sweep tests/validation/scenes/adiletta_plot_speeds.json --quiet --out "$out/plot_speeds.h5"
echo "== variants (20 rpm steps)"
for v in adiletta_tight adiletta_reading_b adiletta_fixed_arc adiletta_flexible; do
  /usr/bin/time -f "$v: %e s wall" "$rd" sweep "tests/validation/scenes/$v.json" --rpm 3000:8000:20 --quiet --out "$out/$v.h5"
done
echo "== DEM Floquet: period doubling of the synchronous orbit (rigid rotor, RK4 400 steps/rev)"
"$build/tests/validation/validation_dem_tests" --gtest_filter='*PeriodDoubling*' | grep "period doubling" || true
if [ -x "$ref" ]; then
  echo "== independent reference (tests/validation/reference)"
  "$ref" --reading A --no-regimes | $py -c "import json,sys; d=json.load(sys.stdin); print(json.dumps({k: d[k] for k in d if 'rpm' in k or 'period_doubling' in k}, indent=1))" || true
fi

$py clients/plot_sweep.py "$out/bundled.h5" --out-dir tests/validation/figures
$py clients/plot_sweep.py "$out/plot_speeds.h5" --out-dir tests/validation/figures/speeds \
  --speeds 3000,4600,5000,5400,6000,6083,8000
mv tests/validation/figures/speeds/sections.png tests/validation/figures/sections.png
for v in adiletta_reading_b adiletta_fixed_arc; do
  $py clients/plot_sweep.py "$out/$v.h5" --out-dir "tests/validation/figures/$v"
  mv "tests/validation/figures/$v/bifurcation.png" "tests/validation/figures/bifurcation_${v#adiletta_}.png"
  rm -rf "tests/validation/figures/$v"
done
$py tests/validation/regime_table.py "bundled (reading A, Capone, automatic numerics)=$out/bundled.h5" \
  "tight (reading A, RK4 400 steps/rev)=$out/adiletta_tight.h5" \
  "reading B (D 40 mm)=$out/adiletta_reading_b.h5" \
  "fixed-arc Ocvirk film (reading A)=$out/adiletta_fixed_arc.h5" \
  "flexible K_E links (reading A)=$out/adiletta_flexible.h5" > "$out/regimes.md"
echo "== regime tables in $out/regimes.md"
