#!/usr/bin/env bash
# make.sh ROTORDEM_BINARY OUTDIR [REPO]   writes the golden set: every example simulated, two sweeps, modes.
# (REPO defaults to this checkout.)
set -euo pipefail
bin=$(readlink -f "$1"); out=$2; repo=${3:-$(cd "$(dirname "$(readlink -f "$0")")/../.." && pwd)}
mkdir -p "$out"; out=$(readlink -f "$out"); cd "$repo/api/examples"
run() { echo "+ $*" >&2; "$@" > /dev/null 2>>"$out/stderr.log" || { rc=$?; [ $rc -eq 3 ] || { echo "FAILED rc=$rc: $*" >&2; exit 1; }; }; }
run "$bin" simulate adiletta_rig.json --rpm 4600 --revolutions 60 --out "$out/adiletta_rig.h5"
run "$bin" simulate adiletta_rig_flexible.json --rpm 4600 --revolutions 30 --out "$out/adiletta_rig_flexible.h5"
run "$bin" simulate jeffcott_rub.json --revolutions 40 --out "$out/jeffcott_rub.h5"
run "$bin" simulate torsion_two_disk.json --revolutions 40 --out "$out/torsion_two_disk.h5"
run "$bin" simulate turbine_generator.json --rpm 3000 --revolutions 3 --out "$out/turbine_generator.h5"
run "$bin" simulate long_shaft.json --revolutions 3 --out "$out/long_shaft.h5"
run "$bin" sweep jeffcott_rub_sweep.json --out "$out/jeffcott_rub_sweep.h5"
run "$bin" sweep adiletta_sweep.json --out "$out/adiletta_sweep.h5"
"$bin" modes turbine_generator.json --json > "$out/modes_turbine_generator.json" 2>>"$out/stderr.log" || "$bin" modes turbine_generator.json > "$out/modes_turbine_generator.json"
"$bin" modes long_shaft.json --json > "$out/modes_long_shaft.json" 2>>"$out/stderr.log" || "$bin" modes long_shaft.json > "$out/modes_long_shaft.json"
echo "golden set written to $out" >&2
