#!/usr/bin/env bash
# One bad-input case (tests/bad_inputs/README.md): copies _common/ and the case's files into a
# fresh directory, runs the case's gen.sh there (pathological inputs are made at test time),
# runs `pntfuse <args>` with bounded memory and time, and checks: exit code 2, exactly one
# line starting "error:", that line matching `where:` (an extended regex: the file and a
# line/row) and containing `error:` (a substring), no crash, no sanitizer report, and no
# output file under a final name (covariance.csv, summary.json, ... nor a leftover .tmp- or
# staging directory).
# usage: run_case.sh PNTFUSE_BINARY CASE_DIR
set -u
binary="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"  # the case runs in its own directory
case_dir="$(cd "$2" && pwd)"
name="$(basename "$case_dir")"
common="$(dirname "$case_dir")/_common"
work="$(mktemp -d "${TMPDIR:-/tmp}/pntfuse-bad-${name}-XXXXXX")"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL $name: $*"; echo "--- stderr:"; head -c 4000 "$work/.err" 2>/dev/null; echo; exit 1; }

cp -R "$common/." "$work/"
for f in "$case_dir"/*; do
  case "$(basename "$f")" in expect|gen.sh) ;; *) cp -R "$f" "$work/" ;; esac
done
field() { sed -n "s/^$1: //p" "$case_dir/expect" | head -n 1; }
args="$(field args)"
expected="$(field error)"
where="$(field where)"
[ -n "$args" ] || args="validate s.yaml"
[ -n "$where" ] || where='^error: [^ ]+:[0-9]+'

cd "$work" || exit 1
if [ -f "$case_dir/gen.sh" ]; then
  # gen.sh may start from the built plugins: $PNTFUSE_PLUGIN_DIR, where this binary finds position.so.
  PNTFUSE_PLUGIN_DIR="$(dirname "$("$binary" plugins position -q | sed -n 's/^file: *//p')")" \
    bash "$case_dir/gen.sh" || fail "gen.sh failed"
fi
# Memory is bounded by ulimit -v except under AddressSanitizer (it reserves terabytes of
# shadow address space): PNTFUSE_BAD_INPUT_VMEM_KB=0 turns the limit off (default 4 GiB).
vmem="${PNTFUSE_BAD_INPUT_VMEM_KB:-4194304}"
(
  if [ "$vmem" != 0 ]; then ulimit -v "$vmem"; fi
  eval "exec timeout -k 5 120 '$binary' $args" </dev/null >"$work/.out" 2>"$work/.err"
)
code=$?
[ "$code" -eq 124 ] && fail "timed out (120 s)"
[ "$code" -ge 128 ] && fail "killed by signal $((code - 128))"
grep -aq "ERROR: AddressSanitizer\|runtime error:\|ERROR: LeakSanitizer" "$work/.err" && fail "sanitizer report"
[ "$code" -eq 2 ] || fail "exit code $code, expected 2"
errors="$(grep -ac '^error:' "$work/.err")"
[ "$errors" -eq 1 ] || fail "$errors lines starting 'error:', expected 1"
line="$(grep -a '^error:' "$work/.err")"
[ "${#line}" -le 4200 ] || fail "error line of ${#line} characters"
printf '%s\n' "$line" | grep -aEq -e "$where" || fail "error line does not match where: $where"
case "$line" in *"$expected"*) ;; *) fail "error line does not contain: $expected" ;; esac
left="$(find "$work" \( -name covariance.csv -o -name summary.json -o -name monte_carlo.csv -o -name report.html \
        -o -name nees.csv -o -name filter_sigma.csv -o -name '*.tmp-*' -o -name '*.pntfuse-staging-*' \) -print |
        head -n 3)"
[ -z "$left" ] || fail "output left behind: $left"
printf 'ok %s: %.300s\n' "$name" "$line"
