#!/usr/bin/env bash
# Builds every example project (and any extra manifests given after the two binaries) with two
# twofold binaries and compares every output file byte for byte, so a change meant to keep
# behaviour can show it does. report.json is compared without its timing fields, and the
# output folder's freshness stamp (file times) is left out. Prints SAME, or each file that
# differs; exits 1 on a difference.
#
#   scripts/same-outputs.sh OLD_BINARY NEW_BINARY [EXTRA/twofold.toml ...]
set -u
old=$1; new=$2; shift 2
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
manifests=("$here"/projects/*/twofold.toml "$@")
without_times() {
  python3 - "$1" <<'PY'
import json, re, sys
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if not k == "ms"}
    if isinstance(o, list):
        return [strip(x) for x in o]
    return o
print(json.dumps(strip(json.load(open(sys.argv[1]))), sort_keys=True))
PY
}
differ=0
for manifest in "${manifests[@]}"; do
  name=$(basename "$(dirname "$manifest")")
  for side in old new; do
    bin=$old; [ $side = new ] && bin=$new
    "$bin" build "$manifest" --out "$work/$name-$side" --no-cache --quiet > "$work/$name-$side.log" 2>&1
    echo "exit $?" >> "$work/$name-$side.log"
  done
  cmp -s "$work/$name-old.log" "$work/$name-new.log" || { echo "$name: messages differ"; differ=1; }
  list() { (cd "$1" 2>/dev/null && find . -type f ! -name .twofold-stamp | sort); }
  [ "$(list "$work/$name-old")" == "$(list "$work/$name-new")" ] || { echo "$name: file lists differ"; differ=1; }
  for f in $(list "$work/$name-old"); do
    a=$work/$name-old/$f; b=$work/$name-new/$f
    if [ "$(basename "$f")" = report.json ]; then
      cmp -s <(without_times "$a") <(without_times "$b") || { echo "$name: $f differs"; differ=1; }
    else
      cmp -s "$a" "$b" || { echo "$name: $f differs"; differ=1; }
    fi
  done
done
[ $differ = 0 ] && echo SAME
exit $differ
