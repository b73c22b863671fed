#!/usr/bin/env bash
# Reruns the thesis experiments (configs/, from the build tree's copy BUILD_DIR/configs/) in
# covariance mode and prints the 3-sigma position errors that docs/thesis-comparison.md quotes.
# Usage: bash cmake/thesis-comparison.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
pntfuse="$build/bin/pntfuse"
configs="$build/configs"  # the build tree's copy, beside the generated Ottawa data
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

# 3-sigma of ins.pos_n, ins.pos_e, ins.pos_d at time T (or the last row, and the max after T0).
three_sigma_at() {  # file T
  awk -F, -v T="$2" 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next}
    $1+0>=T-1e-6 && !done {printf "%8.2f %8.2f %8.2f", 3*$c["ins.pos_n"], 3*$c["ins.pos_e"], 3*$c["ins.pos_d"]; done=1}' "$1"
}
max_horizontal_after() {  # file T0
  awk -F, -v T="$2" 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next}
    $1+0>=T {h=3*sqrt($c["ins.pos_n"]^2+$c["ins.pos_e"]^2); if(h>m)m=h} END{printf "%8.2f", m}' "$1"
}
run() {  # name config [--set ...]
  local name="$1" config="$2"; shift 2
  "$pntfuse" run "$config" -o "$out/$name" --set output.plots=false --set error_budget=false "$@" -q
}

echo "case                                   t [s]   3σ N [m]  3σ E [m]  3σ D [m]   max 3σ horiz after outage [m]"
for imu in hg9900 hg1700; do
  run f8-$imu "$configs"/figure8_imu_only_$imu.yaml
  printf "%-38s %5s  %s\n" "figure-eight IMU only ($imu)" 390 "$(three_sigma_at "$out/f8-$imu/covariance.csv" 390)"
done
run f8-lidar "$configs"/figure8_doppler_lidar.yaml
printf "%-38s %5s  %s\n" "figure-eight + baro + LiDAR 3 cm/s" 390 "$(three_sigma_at "$out/f8-lidar/covariance.csv" 390)"
run f8-lidar-listing "$configs"/figure8_doppler_lidar.yaml --set 'measurements[0].sigma=0.003'
printf "%-38s %5s  %s\n" "figure-eight + baro + LiDAR 3 mm/s" 390 "$(three_sigma_at "$out/f8-lidar-listing/covariance.csv" 390)"
for c in ottawa_gps_outage ottawa_magnav ottawa_magnav_lidar; do
  run "$c" "$configs/$c.yaml"
  printf "%-38s %5s  %s   %s\n" "$c" 10800 "$(three_sigma_at "$out/$c/covariance.csv" 10800)" \
    "$(max_horizontal_after "$out/$c/covariance.csv" 3500)"
done
run oml-listing "$configs"/ottawa_magnav_lidar.yaml --set 'measurements[3].sigma=0.003'
printf "%-38s %5s  %s   %s\n" "ottawa_magnav_lidar, LiDAR 3 mm/s" 10800 "$(three_sigma_at "$out/oml-listing/covariance.csv" 10800)" \
  "$(max_horizontal_after "$out/oml-listing/covariance.csv" 3500)"
