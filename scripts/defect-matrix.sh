#!/usr/bin/env bash
# The bad-input and fault matrix: hostile plan requests and scenario files, a tampered
# journal, two batches on one output directory, SIGTERM and SIGKILL then --resume, output
# paths that cannot be written, a full disk. Prints one line per case and the counts of
# panics (exit 101), aborts (exit 134 or a signal), hangs (no exit within the case's time
# limit) and silent acceptances (any other status than the one expected); exits 1 when
# any count is not 0.
#
# Usage: scripts/defect-matrix.sh            (builds target/release/phantasis if needed)
#        PHANTASIS_BIN=path/to/phantasis scripts/defect-matrix.sh
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
BIN="${PHANTASIS_BIN:-$ROOT/target/release/phantasis}"
[[ -x "$BIN" ]] || cargo build --release --locked -p phantasis >/dev/null 2>&1
WORK=$(mktemp -d)
trap 'umount "$WORK/full" 2>/dev/null; rm -rf "$WORK"' EXIT
cd "$WORK"

panics=0 aborts=0 hangs=0 silent=0 cases=0
LIMIT=60

# check NAME EXPECTED STATUS: classifies one outcome.
check() {
    local name=$1 expected=$2 status=$3 verdict=ok
    cases=$((cases + 1))
    if [[ $status == 124 ]]; then
        hangs=$((hangs + 1)) verdict=HANG
    elif [[ $status == 101 ]]; then
        panics=$((panics + 1)) verdict=PANIC
    elif [[ $status == 134 || $status -gt 128 && $status != 130 ]]; then
        aborts=$((aborts + 1)) verdict=ABORT
    elif [[ $status != "$expected" ]]; then
        silent=$((silent + 1)) verdict=ACCEPTED
    fi
    printf '%-8s exit %3s (expected %3s)  %s\n' "$verdict" "$status" "$expected" "$name"
}

# case NAME EXPECTED ARGS...: runs the binary with a time limit.
case_() {
    local name=$1 expected=$2
    shift 2
    timeout "$LIMIT" "$BIN" "$@" >out.txt 2>err.txt </dev/null
    check "$name" "$expected" $?
}

# lines FILE: its line count (0 when it does not exist yet).
lines() {
    if [[ -f $1 ]]; then wc -l <"$1"; else echo 0; fi
}

# plan_ NAME EXPECTED JSON: a plan request on stdin.
plan_() {
    printf '%s' "$3" | timeout "$LIMIT" "$BIN" plan --input - >out.txt 2>err.txt
    check "plan: $1" "$2" $?
}

SUSPECT='[suspect]
id = 1
p_real = 0.5
ghost_duration_s = 0.5
s_m = 40.0
d_m = 0.0
length_m = 4.5
width_m = 1.8
speed = { kind = "stopped" }
lateral = { kind = "keep" }'

# scenario FILE NAME BODY: a scenario file with the suspect appended.
scenario() {
    printf 'name = "%s"\n%s\n%s\n' "$2" "$3" "$SUSPECT" >"$1"
}

echo "== plan requests"
plan_ "pin at u64::MAX" 2 '{"params":{"pin":18446744073709551615},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[]}'
plan_ "n at u64::MAX" 2 '{"params":{"n":18446744073709551615},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1,2]}'
plan_ "ts = 1e-300" 2 '{"params":{"ts":1e-300},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1,2]}'
plan_ "ts = 1e300" 2 '{"params":{"ts":1e300},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1,2]}'
far=$(python3 -c 'import json; n=60; print(json.dumps({"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1.39,2.78],"objects":[{"id":1,"existence":0.5,"mean":[-1e6]*n,"std":[0.5]*n,"speed":[0.0]*n}]}))')
plan_ "an object 1e6 m behind the ego" 2 "$far"
plan_ "the request as a positional array" 2 '[{}, {"tp":0.9,"fp":0.1}, "C", [0,1.39,2.78], []]'
plan_ "detector as a positional array" 2 '{"detector":[0.9,0.1],"policy":"C","pinned":[0,1.39,2.78]}'
plan_ "a valid request" 0 '{"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1.39,2.78]}'

echo "== scenario files (validate, run, mc)"
scenario long.toml long '[episode]
duration_s = 1000000.0
[road]
path = { kind = "straight", length_m = 1e8 }'
scenario long5.toml long5 '[episode]
duration_s = 100000.0
[road]
path = { kind = "straight", length_m = 1e6 }'
scenario arc.toml arc '[road]
path = { kind = "arc", curvature_1pm = 0.02, length_m = 400.0 }'
scenario cusp.toml cusp '[road]
path = { kind = "polyline", points = [[0,0],[60,0],[-200,0.001]] }'
printf 'name = "overlap"\n%s\n' "${SUSPECT/s_m = 40.0/s_m = 4.0}" >overlap.toml
scenario pos_episode.toml pos_episode 'episode = [2.0, 0.01]'
scenario pos_path.toml pos_path '[road]
path = ["straight", 400.0]'
printf 'name = "pos_speed"\n%s\n' "${SUSPECT/speed = { kind = \"stopped\" }/speed = [\"constant\", 5.0]}" >pos_speed.toml
python3 - <<'EOF'
body = ''.join(f'\n[[objects]]\nid = {i + 10}\ns_m = {100 + i}\nd_m = 8.0\nlength_m = 1.0\n'
               f'width_m = 1.0\nspeed = {{ kind = "stopped" }}\nlateral = {{ kind = "keep" }}\n'
               for i in range(10000))
suspect = open('long.toml').read().split('[suspect]')[1]
open('many.toml', 'w').write('name = "many"\n' + body + '\n[suspect]' + suspect)
EOF
for f in long long5 arc cusp overlap pos_episode pos_path pos_speed many; do
    case_ "validate $f.toml" 2 validate "$f.toml"
done
for f in long arc cusp overlap many; do
    case_ "run $f.toml" 2 run "$f.toml" --plan C
    case_ "mc $f.toml" 2 mc "$f.toml" --runs 2 --out "mc-$f"
done
scenario small.toml small '[episode]
duration_s = 4.0
[road]
path = { kind = "straight", length_m = 200.0 }'
case_ "mc --runs 1000000000000" 2 mc small.toml --runs 1000000000000 --out mc-big
[[ -e mc-big ]] && { echo "ACCEPTED mc-big written"; silent=$((silent + 1)); }

echo "== output paths"
case_ "run --mcap a.mcap --plot no/such/dir/x.svg" 2 run small.toml --plan C --mcap a.mcap --plot no/such/dir/x.svg
[[ -e a.mcap ]] && { echo "ACCEPTED a.mcap written before the check"; silent=$((silent + 1)); }

echo "== journal tampering"
PA="$ROOT/scenarios/phantom_ahead.toml"
"$BIN" mc "$PA" --runs 400 --log-worst 0 --threads 2 --progress none --out base >/dev/null 2>&1 &
pid=$!
while [[ $(lines base/runs.partial.csv) -le 4 ]]; do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.05
done
kill -9 "$pid"
wait "$pid" 2>/dev/null
cp base/runs.partial.csv journal.orig
tamper() { # NAME PYTHON-EXPR-ON-LINES
    rm -rf t && mkdir t && cp journal.orig t/runs.partial.csv
    python3 - "$2" <<'EOF'
import sys
path = 't/runs.partial.csv'
lines = open(path).read().split('\n')
cols = lines[1].split(',')
def set_field(line, name, fn):
    f = lines[line].split(',')
    f[cols.index(name)] = fn(f[cols.index(name)])
    lines[line] = ','.join(f)
def digit(v):
    return v[:-1] + ('1' if v[-1] != '1' else '2')
exec(sys.argv[1])
open(path, 'w').write('\n'.join(lines))
EOF
    case_ "resume after $1" 2 mc "$PA" --runs 400 --log-worst 0 --threads 2 --progress none --out t --resume
}
tamper "a changed digit of min_gap" "set_field(2, 'min_gap', lambda v: digit(v) if v != 'inf' else '99.5')"
tamper "a changed digit of time_lost" "set_field(2, 'time_lost', digit)"
tamper "a changed plan_z_count" "set_field(3, 'plan_z_count', lambda v: str(int(v) + 1))"
tamper "a NaN" "set_field(2, 'max_decel', lambda v: 'NaN')"
tamper "collision false -> true" "set_field(2, 'collision', lambda v: 'true' if v == 'false' else 'false')"
tamper "an altered copy inserted before its row" "lines.insert(2, lines[2].replace(',false,', ',true,', 1))"

echo "== one writer per --out"
"$BIN" mc "$PA" --runs 200 --log-worst 0 --threads 1 --progress none --out shared --seed 1 >/dev/null 2>&1 &
pid=$!
while [[ $(lines shared/runs.partial.csv) -le 2 ]]; do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.05
done
case_ "a second mc on a held --out" 2 mc "$PA" --runs 200 --log-worst 0 --threads 1 --progress none --out shared --seed 2
kill -9 "$pid"
wait "$pid" 2>/dev/null

echo "== SIGTERM with --log-worst 100"
CUT="$ROOT/scenarios/cut_in.toml"
"$BIN" mc "$CUT" --runs 150 --log-worst 100 --threads 2 --progress none --out term-whole >/dev/null 2>&1
"$BIN" mc "$CUT" --runs 150 --log-worst 100 --threads 2 --progress lines --out term >/dev/null 2>term.err &
pid=$!
while [[ $(lines term/runs.partial.csv) -le 2 ]]; do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.05
done
start=$(date +%s.%N)
kill -TERM "$pid"
wait "$pid"
status=$?
took=$(python3 -c "print(f'{$(date +%s.%N) - $start:.2f}')")
check "mc stopped by SIGTERM (exit after ${took} s)" 130 "$status"
empty=$(grep -c '^$' term.err)
[[ $empty == 0 ]] || { echo "ACCEPTED an empty line on stderr after SIGTERM"; silent=$((silent + 1)); }
case_ "resume after SIGTERM" 0 mc "$CUT" --runs 150 --log-worst 100 --threads 2 --progress none --out term --resume
diff -r -x timing.csv term-whole term >/dev/null && echo "ok       resumed after SIGTERM: byte-identical" ||
    { echo "ACCEPTED resumed after SIGTERM differs"; silent=$((silent + 1)); }

echo "== SIGKILL at 1 and 3 s, then --resume"
for t in 1 3; do
    rm -rf kill
    "$BIN" mc "$CUT" --runs 150 --log-worst 100 --threads 2 --progress none --out kill >/dev/null 2>&1 &
    pid=$!
    sleep "$t"
    kill -9 "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    case_ "resume after SIGKILL at $t s" 0 mc "$CUT" --runs 150 --log-worst 100 --threads 2 --progress none --out kill --resume
    if diff -r -x timing.csv term-whole kill >diff.txt; then
        echo "ok       resumed after SIGKILL at $t s: byte-identical"
    else
        echo "ACCEPTED resumed after SIGKILL at $t s differs: $(head -c 300 diff.txt)"
        silent=$((silent + 1))
    fi
done

echo "== a full disk"
mkdir -p full
if mount -t tmpfs -o size=300k tmpfs full 2>/dev/null; then
    timeout "$LIMIT" "$BIN" mc "$PA" --runs 400 --log-worst 0 --threads 2 --progress none --out full/out >/dev/null 2>full.err
    check "mc on a full disk" 74 $?
    causes=$(grep -o 'No space left on device (os error 28)' full.err | wc -l)
    [[ $causes == 1 ]] || { echo "ACCEPTED the cause printed $causes times"; silent=$((silent + 1)); }
    left=$(find full -name '*.tmp' | wc -l)
    [[ $left == 0 ]] || { echo "ACCEPTED $left temporary files left"; silent=$((silent + 1)); }
    umount full
else
    echo "skipped  (cannot mount a small tmpfs here)"
fi

echo
echo "$cases cases: $panics panics, $aborts aborts, $hangs hangs, $silent silent acceptances"
[[ $panics == 0 && $aborts == 0 && $hangs == 0 && $silent == 0 ]]
