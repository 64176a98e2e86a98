#!/usr/bin/env bash
# The paper's case 3.1 (Saville 1:3), its four configurations, at dx = ${DX:-0.1} m, one thread each,
# two at a time.  Logs and run files go to validation/results/; analyse with
#   sphframe analyse validation/results/saville_cN_dx0.1.h5 --n1 2 --n2 6
set -u
cd "$(dirname "$0")/.."
DX=${DX:-0.1}
END=${END:-50}
declare -A CFG=(
  [1]=""
  [2]="--set scene.0.segments.2.to_freeboard=1.0 --set probes.1.x=30.0"
  [3]="--set scene.0.segments.1.to_depth=1.5 --set probes.1.x=23.25"
  [4]="--set scene.0.segments.1.to_depth=1.5 --set scene.0.segments.2.to_freeboard=1.0 --set probes.1.x=24.75"
)
run() {
  local c=$1
  local out=validation/results/saville_c${c}_dx${DX}.h5
  /usr/bin/time -v env NUMBA_NUM_THREADS=1 sphframe run examples/saville_1to3.yaml --set dx=$DX \
    --set time.end=$END ${CFG[$c]} -o "$out" --overwrite --progress-every 30 \
    > validation/results/saville_c${c}_dx${DX}.log 2>&1
}
CONFIGS=(${@:-1 3 2 4})
for ((k = 0; k < ${#CONFIGS[@]}; k += 2)); do
  run "${CONFIGS[k]}" &
  [ -n "${CONFIGS[k+1]:-}" ] && run "${CONFIGS[k+1]}" &
  wait
done
