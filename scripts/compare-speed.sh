#!/usr/bin/env bash
# Times cold builds (`--no-cache --quiet`) of one project with several twofold binaries, the
# binaries taking turns so the machine's drift falls on all of them alike. Prints each binary's
# median and range of wall time and its largest peak memory (from /usr/bin/time).
#
#   scripts/compare-speed.sh PROJECT/twofold.toml RUNS BINARY...
set -eu
manifest=$1; runs=$2; shift 2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
for ((r = 0; r < runs; r++)); do
  k=0
  for bin in "$@"; do
    /usr/bin/time -f "%e %M" -o "$work/t" "$bin" build "$manifest" --out "$work/out$k" \
      --no-cache --quiet > /dev/null 2>&1 || { echo "$bin failed" >&2; exit 1; }
    cat "$work/t" >> "$work/times$k"; k=$((k + 1))
  done
done
k=0
for bin in "$@"; do
  sort -n "$work/times$k" | awk -v bin="$bin" '{ t[NR] = $1; if ($2 > m) m = $2 }
    END { printf "%-28s median %.2f s (%.2f-%.2f), peak %.0f MB\n", bin, t[int((NR + 1) / 2)], t[1], t[NR], m / 1024 }'
  k=$((k + 1))
done
