#!/usr/bin/env bash
# The paper's case 3.1 (Saville 1:3), its four configurations, at dx = ${DX:-0.1} m, one thread each,
# two at a time (JOBS=1: one after the other).  Logs and run files go to validation/results/;
# analyse with
#   sphframe analyse validation/results/saville_cN_dx0.1.h5 --n1 2 --n2 6
# RECOMMENDED=1 runs the wave-propagation settings of docs/records/validation.md instead of the paper's
# (Wendland C2, h = 1.1 sqrt(2) dx, dynamic walls, delta-SPH 0.1; files end in _wdd).
set -u
cd "$(dirname "$0")/.."
DX=${DX:-0.1}
END=${END:-50}
JOBS=${JOBS:-2}
EXTRA=""
SUFFIX=""
if [ "${RECOMMENDED:-0}" = 1 ]; then
  EXTRA="--set kernel.type=wendland_c2 --set h_factor=1.1 --set boundary.type=dynamic --set density_diffusion=0.1"
  SUFFIX="_wdd"
fi
declare -A CFG=(
  [1]=""
  [2]="--set scene.0.segments.2.to_freeboard=1.0 --set probes.1.x=30.0"
  [3]="--set scene.0.segments.1.to_depth=1.5 --set probes.1.x=23.25"
  [4]="--set scene.0.segments.1.to_depth=1.5 --set scene.0.segments.2.to_freeboard=1.0 --set probes.1.x=24.75"
)
run() {
  local c=$1
  local out=validation/results/saville_c${c}_dx${DX}${SUFFIX}.h5
  /usr/bin/time -v env NUMBA_NUM_THREADS=1 sphframe run examples/saville_1to3.yaml --set dx=$DX \
    --set time.end=$END ${CFG[$c]} $EXTRA -o "$out" --overwrite --progress-every 30 \
    > validation/results/saville_c${c}_dx${DX}${SUFFIX}.log 2>&1
}
CONFIGS=(${@:-1 3 2 4})
for ((k = 0; k < ${#CONFIGS[@]}; k += JOBS)); do
  run "${CONFIGS[k]}" &
  [ "$JOBS" -gt 1 ] && [ -n "${CONFIGS[k+1]:-}" ] && run "${CONFIGS[k+1]}" &
  wait
done
