#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Times README.md's main job, step by step, as a new user runs it: a fresh clone of HEAD in a
# fresh directory, then each `&&`-separated command of the line after "# main job".
#
# Usage: bench/time_main_job.sh [work dir, default: a new temporary directory, kept]
# Prints, per step, wall time and CPU time (user + system of the step and its children) and the
# load average when it started; the machine's other work shows in the difference.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$(mktemp -d)}
git clone -q "$root" "$work/flinq"
cd "$work/flinq"
line=$(awk '/^# main job$/ { getline; print; exit }' README.md)
[[ -n "$line" ]] || { echo "time_main_job.sh: README.md has no '# main job' line" >&2; exit 1; }
echo "commit $(git rev-parse --short HEAD), $(nproc) cores, in $work/flinq"
total=0
IFS=$'\n' read -r -d '' -a steps < <(printf '%s' "$line" | sed 's/ && /\n/g'; printf '\0') || true
for step in "${steps[@]}"; do
  load=$(cut -d' ' -f1 /proc/loadavg)
  /usr/bin/time -f '%e %U %S' -o "$work/step_time" bash -c "$step" >"$work/step_log" 2>&1 ||
    { tail -n 20 "$work/step_log" >&2; echo "time_main_job.sh: failed: $step" >&2; exit 1; }
  read -r wall user sys <"$work/step_time"
  total=$(awk -v a="$total" -v b="$wall" 'BEGIN { print a + b }')
  printf '%8.1f s wall %8.1f s CPU  (load %s)  %s\n' "$wall" "$(awk -v u="$user" -v s="$sys" \
    'BEGIN { print u + s }')" "$load" "$step"
done
printf '%8.1f s wall in all (%.1f min)\n' "$total" "$(awk -v t="$total" 'BEGIN { print t / 60 }')"
