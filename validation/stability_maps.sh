#!/usr/bin/env bash
# The stability maps of docs/stability.md: five stress scenes x three axes x three methods.
#   bash validation/stability_maps.sh [SCENE ...]      (default: all; results in validation/results/stability/SCENE)
# Scenes 4 and 5 (minutes a run) map CFL 0.2 and 0.5 only.
# Each map is a sweep (cached, resumable: run it again to finish an interrupted map) over
#   integrator.cfl (the enveloped axis) x sound_speed_coefficient (c0 / sqrt(g H)) x integrator.type
# for the methods paper (the seed's physics), recommended (the wave settings of docs/records/validation.md)
# and dbc_artificial (dynamic walls with artificial viscosity).  Accepted outcomes: stable, noisy.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-validation/results/stability}
WORKERS=${WORKERS:-2}
METHODS=(--method paper --method recommended --method dbc_artificial)
INTEGRATORS=integrator.type=predictor_corrector,symplectic

map() {  # map SCENE EXPERIMENT CFLS C0S [--set ...]
  local scene=$1 exp=$2 cfls=$3 c0s=$4; shift 4
  python -m sphframe.cli stability "$exp" "$@" --axis integrator.cfl="$cfls" --axis sound_speed_coefficient="$c0s" \
    --axis "$INTEGRATORS" "${METHODS[@]}" --accept stable,noisy --workers "$WORKERS" --quiet \
    --out "$OUT/$scene" | tee "$OUT/$scene.log"
}

mkdir -p "$OUT"
scenes=("$@"); [ ${#scenes[@]} -eq 0 ] && scenes=(still_water_long dam_break_wall rotating_patch saville_coarse recurve_coarse)
for s in "${scenes[@]}"; do
  case $s in
    # 1. still water held 10 s (H/dx = 20)
    still_water_long) map $s validation/stability/still_water_long.yaml 0.2,0.5,1.0 5,10 ;;
    # 2. dam break onto the far wall, 0.8 s (L/dx = 20)
    dam_break_wall) map $s validation/stability/dam_break_wall.yaml 0.2,0.5,1.0 10,20 ;;
    # 3. the rotating square patch: negative pressure, tensile instability (no gravity: c0 is given
    #    directly, so the c0 axis is sound_speed in m/s there)
    rotating_patch) python -m sphframe.cli stability validation/stability/rotating_patch.yaml --axis integrator.cfl=0.2,0.5,1.0 \
        --axis sound_speed=5,10 --axis "$INTEGRATORS" "${METHODS[@]}" --accept stable,noisy \
        --workers "$WORKERS" --quiet --out "$OUT/$s" | tee "$OUT/$s.log" ;;
    # 4. Saville's 1:3 seawall (configuration 1) at dx = 0.25 m (H/dx = 4), 25 s: two overtopping waves
    saville_coarse) map $s examples/saville_1to3.yaml 0.2,0.5 8,16 --set dx=0.25 --set time.end=25 \
        --set time.output_interval=1.0 ;;
    # 5. the recurve wall at dx = 0.35 m (H/dx = 10), 22 s: the first jets off the deflector
    recurve_coarse) map $s examples/recurve_wall.yaml 0.2,0.5 8,16 --set dx=0.35 --set time.end=22 \
        --set time.output_interval=1.0 ;;
    *) echo "unknown scene $s" >&2; exit 2 ;;
  esac
done
