#!/usr/bin/env bash
# The paper's resolution for one Saville configuration: the recommended physics (Wendland C2,
# h = 1.1 sqrt(2) dx, dynamic walls, delta-SPH 0.1, laminar + SPS) at dx = ${DXS:-0.05,0.07} m, with a gauge
# at the toe, as one sweep on one worker of 2 threads (the machine's 2 cores: run nothing beside it).
#   validation/saville_fine.sh 1            # then 3, 2, 4; out validation/results/saville_c1_fine
#   DXS=0.07 validation/saville_fine.sh 2   # one level only
#   METHOD=sphysics DXS=0.2,0.14,0.1 validation/saville_fine.sh 1   # a preset of sphframe/experiment/presets.py
#                                           # (out validation/results/saville_c1_sphysics)
#   PUMP=0.3 DXS=0.1 validation/saville_fine.sh 1   # the overtopped water pumped back into the flume
#                                           # at 0.3 m^3/s/m (out validation/results/saville_c1_pump)
#   PLACEMENT=in_turn PUMP=0.3 DXS=0.1 validation/saville_fine.sh 1   # the outlet's columns in turn, not
#                                           # the lowest (out validation/results/saville_c1_pump_in_turn)
# Options after CONFIG go to `sphframe sweep` (`--cached-only` writes the table of the finished runs).
# The same command again resumes a cut run from its last checkpoint (every 5 min of wall time) and
# skips finished ones.  Then the table and the GCI (docs/records/validation.md, "Saville: convergence"):
#   python validation/saville_convergence.py validation/results/saville_convergence ... validation/results/saville_c1_fine:1
# Cost on 2 threads (2026-12-21): dx = 0.05 m, configuration 1, 22,839 particles, about 37 steps/s.
set -eu
cd "$(dirname "$0")/.."
c=${1:?usage: validation/saville_fine.sh CONFIG (1-4) [sweep options, e.g. --cached-only]}
shift
declare -A CFG=(   # the configuration's overrides, as in validation/saville_convergence.yaml
  [1]=""
  [2]="--set scene.0.segments.2.to_freeboard=1.0 --set probes.1.x=30.0"
  [3]="--set scene.0.segments.1.to_depth=1.5 --set probes.1.x=23.25"
  [4]="--set scene.0.segments.1.to_depth=1.5 --set scene.0.segments.2.to_freeboard=1.0 --set probes.1.x=24.75"
)
declare -A TOE=([1]=24.75 [2]=24.75 [3]=17.25 [4]=17.25)   # m: 2.25 + (3 - ds) 10, the foot of the 1:3 face
declare -A GAUGES=([1]="1.5, 6.0, 12.0, 18.0, 24.75" [2]="1.5, 6.0, 12.0, 18.0, 24.75"
                   [3]="1.5, 6.0, 12.0, 17.25, 18.0" [4]="1.5, 6.0, 12.0, 17.25, 18.0")
declare -A END=([1]=45.0 [2]=45.0 [3]=45.0 [4]=50.0)       # s: 4 first overtops later (see the sweep file)
[ -n "${CFG[$c]+x}" ] || { echo "CONFIG: $c is not a Saville configuration; give 1, 2, 3 or 4" >&2; exit 2; }
m=${METHOD:-recommended}
case $m in recommended) out=validation/results/saville_c${c}_fine ;; *) out=validation/results/saville_c${c}_$m ;; esac
pump=()   # the reservoir's water returned onto the surface between the flat's end and x = 5.5 m,
          # clear of the paddle's reach (its amplitude, 0.624 m from x = 0) and of the gauges at 1.5 and 6 m
if [ -n "${PUMP:-}" ]; then
  pl=${PLACEMENT:-lowest}
  pump=(--set "scene.0.pump={intake: reservoir, outlet: [2.0, 5.5], rate: $PUMP, placement: $pl}")
  out=validation/results/saville_c${c}_pump; [ "$pl" = lowest ] || out=${out}_$pl
  [ "$m" = recommended ] || out=${out}_$m
fi
mkdir -p "$out"
sphframe sweep examples/saville_1to3.yaml --grid "dx=${DXS:-0.05,0.07}" \
  --method "$m" \
  --set "time.end=${END[$c]}" --set output.snapshots=false --set checkpoint.wall_interval=300 \
  --set "probes.0.x=[${GAUGES[$c]}]" ${CFG[$c]} "${pump[@]}" \
  --metric mu:n1=2,n2=6,period=4.73,height=1.0 --metric sigma:n1=2,n2=6,period=4.73,height=1.0 \
  --metric gauge_height:column=eta_x6,n1=2,n2=6 \
  --metric "gauge_height:column=eta_x${TOE[$c]},n1=2,n2=6,name=H_toe" \
  --metric n_lost --metric wall_time \
  --out "$out" --workers 1 --threads-per-worker 2 "$@" 2>&1 | tee -a "$out.log"
