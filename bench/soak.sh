#!/usr/bin/env bash
# The live runtime's memory over a long run: `ergbd run --replay` of a recording looped for an hour (or SECONDS), at
# its own pace, its resident memory sampled every 10 s. Prints the samples, then the RSS after the first minute, the
# most after it, and their ratio (the floor: within 10%).
# Usage: bench/soak.sh [SECONDS] [ERGBD] [WORK_DIR]
set -euo pipefail
seconds=${1:-3600}
ergbd=${2:-build/apps/ergbd}
work=${3:-$(mktemp -d)}
mkdir -p "$work"
[[ -f "$work/sim/recording.raw" ]] || "$ergbd" simulate --duration 1 --out "$work/sim" > /dev/null
# The recording is 1 s: loop it once a second for the run's length (and a few more, so the clock ends it).
"$ergbd" run --replay "$work/sim/recording.raw" --loop $((seconds + 5)) --out "$work/out" --quiet \
  > "$work/run.log" 2>&1 &
pid=$!
start=$(date +%s)
echo "seconds,rss_kib" > "$work/rss.csv"
while kill -0 $pid 2> /dev/null && (( $(date +%s) - start < seconds )); do
  rss=$(awk '/VmRSS/ {print $2}' /proc/$pid/status 2> /dev/null || true)
  [[ -n "$rss" ]] && echo "$(( $(date +%s) - start )),$rss" >> "$work/rss.csv"
  sleep 10
done
kill -INT $pid 2> /dev/null || true
wait $pid || true
cat "$work/rss.csv"
awk -F, 'NR > 1 && $1 >= 60 { if (!first) first = $2; if ($2 > most) most = $2 }
  END { if (first) printf "after the first minute: %d KiB; most after it: %d KiB (%.1f%% more)\n", first, most, 100 * (most - first) / first }' \
  "$work/rss.csv"
tail -25 "$work/run.log"
