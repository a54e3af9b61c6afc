#!/usr/bin/env bash
# Bad input end to end through BUILD_DIR/apps/mmexplore (issue 13): exit code 2 (config,
# usage) or 3 (unreadable or corrupt file), exactly one line on stderr naming the key or the
# file, no run folder or temporary file left behind, and signals handled like SIGTERM.
#   tests/scripts/check_robustness.sh [BUILD_DIR]       (default: build)
set -uo pipefail
build=${1:-build}
case "$build" in /*) ;; *) build="$(pwd)/$build" ;; esac
exe="$build/apps/mmexplore"
work=$(mktemp -d "${TMPDIR:-/tmp}/mmx-robustness.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
status=0
fail() {
  echo "FAILED: $*"
  status=1
}

# expect CODE FRAGMENT ARGS...: exit CODE, one stderr line containing FRAGMENT.
expect() {
  local code=$1 fragment=$2
  shift 2
  "$exe" "$@" >out.txt 2>err.txt
  local rc=$?
  local lines
  lines=$(wc -l <err.txt)
  if [ "$rc" != "$code" ] || [ "$lines" != 1 ] || ! grep -qF -- "$fragment" err.txt; then
    fail "mmexplore $* -> exit $rc (want $code), $lines stderr lines (want 1) without '$fragment':"
    head -5 err.txt
  fi
}

# Every real-valued key of the reference (scalars and lists, not list items): NaN refused.
# shellcheck disable=SC2016  # the backquotes are the markdown's, not a command
keys=$("$exe" validate --reference |
  sed -n 's/^| `\([^`[]*\)` | `\(-\{0,1\}[0-9.e+-]*\|\[[-0-9., e+]*[0-9][-0-9., e+]*\]\)` |.*/\1 \2/p')
n=0
while read -r key default; do
  [ -n "$key" ] || continue
  case "$default" in
    \[*) value="[.nan, 0, 0]" ;;
    *.* | *e*) value=.nan ;;
    *) continue ;;  # integral default: the type is not in the reference (the GoogleTest suite covers every key by type)
  esac
  expect 2 "'$key" validate --set "$key=$value"
  n=$((n + 1))
done <<<"$keys"
[ "$n" -gt 50 ] || fail "only $n real-valued keys found in the reference"
echo "robustness: $n real-valued keys refuse NaN"

# Class 2, 4, 6, 10: integers, step counts, the start pose, the seed; no run folder left.
expect 2 "sensors.tof.width" validate --set sensors.tof.width=4294967296
expect 2 "run.duration" run --duration 1e18 --out r_duration --quiet
expect 2 "--seed" run --seed 99999999999999999999 --out r_seed --quiet
expect 2 "run.trajectory_rate_hz" run --set run.trajectory_rate_hz=1e-300 --out r_rate --quiet
expect 2 "run.start_position" run --set "run.start_position=[100, 100, 100]" --out r_start --quiet
expect 2 "feasibility.z_min" run --set "run.start_position=[1, 2.5, 0.1]" --out r_low --quiet
expect 2 "lattice.sample_spacing" run --set lattice.sample_spacing=1e-7 --out r_samples --quiet
expect 2 "map.threads" run --set map.threads=2147483647 --out r_threads --quiet
for d in r_duration r_seed r_rate r_start r_low r_samples r_threads; do
  [ -e "$d" ] && fail "a failed start left the folder $d"
done

# Class 7: a directory where a file is expected.
mkdir -p adir
expect 3 "adir: is a directory" validate --config adir
printf 'include: adir\n' >inc.yaml
expect 3 "inc.yaml:1:10: key 'include'" validate --config inc.yaml
expect 3 "scene.heat_sources_file" validate --set scene.heat_sources_file=adir

# Class 8: YAML misread.
printf 'map:\n  resolution: 0.1\n  resolution: 0.2\n' >dup.yaml
expect 2 "dup.yaml:3:3: key 'map.resolution': given twice" validate --config dup.yaml
printf 'map:\n  resolution: 0.1\n---\nmap: {}\n' >two.yaml
expect 2 "two.yaml:3:1: a second YAML document" validate --config two.yaml
expect 2 "--set sensors.tof.min_range=6" validate --set sensors.tof.min_range=6

# Class 9: a truncated ASCII PLY is a corrupt file.
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n' >cut.ply
expect 3 "truncated PLY" run --set scene.mesh=cut.ply --out r_mesh --quiet
[ -e r_mesh ] && fail "a failed start left the folder r_mesh"

# Class 10: --force drops stale temporaries; SIGHUP and SIGPIPE stop like SIGTERM.
mkdir -p forced && touch forced/entropy.csv.tmp.1 forced/summary.json
"$exe" run --duration 0.4 --out forced --force --quiet 2>/dev/null || fail "forced run failed"
ls forced/*.tmp.* >/dev/null 2>&1 && fail "--force left stale *.tmp.* files"
for sig in HUP PIPE TERM; do
  "$exe" run --duration 600 --out "sig_$sig" --quiet 2>/dev/null &
  pid=$!
  for _ in $(seq 50); do [ -e "sig_$sig/entropy.csv.tmp.$pid" ] && break; sleep 0.1; done
  sleep 0.5
  kill -s "$sig" "$pid"
  wait "$pid"
  rc=$?
  [ "$rc" = 130 ] || fail "SIG$sig: exit $rc, want 130"
  ls "sig_$sig"/*.tmp.* >/dev/null 2>&1 && fail "SIG$sig left *.tmp.* files"
  grep -q '"complete": false' "sig_$sig/summary.json" 2>/dev/null || fail "SIG$sig: summary not incomplete"
done

[ $status -eq 0 ] && echo "robustness: ok"
exit $status
