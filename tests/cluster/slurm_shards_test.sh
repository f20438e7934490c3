#!/usr/bin/env bash
# Cluster test on a real single-node Slurm cluster (label `cluster`, docs/cluster.md):
#   1. install munge + Slurm from Debian's packages when missing;
#   2. start munged, slurmctld and slurmd directly (no systemd), each PID recorded, all state,
#      sockets and ports private to this test, stopped by PID in the EXIT trap;
#   3. `sbatch --array` of the real `citylod run CONFIG --shard auto` with a dependent
#      (afterok) `citylod merge`; the manifest must equal a local run's apart from timing;
#   4. lose one shard's outputs and another shard's record plus one building, resubmit only what
#      `citylod status` prints, merge again: the same manifest, and no finished building computed
#      again (journals and file mtimes).
# Results are judged by JobState (scontrol; there is no accounting database) and by the files,
# never by sbatch's exit code; every wait is bounded.
#
# Usage: slurm_shards_test.sh CITYLOD_EXE
# Exit 77 (CTest skip) only when Slurm cannot be had: not root, or no package and no apt.
set -euo pipefail

citylod=$(readlink -f "$1")
readonly SKIP=77
readonly SHARDS=4
readonly WAIT_S=${CLUSTER_TEST_WAIT_S:-120}
t_start=$(date +%s.%N)

log() { echo "[cluster-test $(date +%H:%M:%S)] $*"; }
fail() {
    log "FAIL: $*"
    exit 1
}
skip() {
    log "SKIP: $*"
    exit "$SKIP"
}
elapsed() { awk -v a="$t_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

# --- 1. packages -------------------------------------------------------------------------------
have_slurm() {
    [ -x /usr/sbin/munged ] && [ -x /usr/sbin/slurmctld ] && [ -x /usr/sbin/slurmd ] &&
        command -v sbatch >/dev/null && id munge >/dev/null 2>&1
}
[ "$(id -u)" -eq 0 ] || skip "needs root to run slurmd (and to install munge + Slurm)"
command -v setpriv >/dev/null || skip "setpriv (util-linux) is missing"
if ! have_slurm; then
    command -v apt-get >/dev/null || skip "munge/Slurm not installed and no apt-get"
    log "installing munge + Slurm (Debian packages, no recommends)"
    export DEBIAN_FRONTEND=noninteractive
    install_packages() {
        apt-get -o DPkg::Lock::Timeout=900 install -y -qq --no-install-recommends \
            munge slurmctld slurmd slurm-client >/dev/null
    }
    install_packages || { apt-get -o DPkg::Lock::Timeout=900 update -qq && install_packages; } ||
        skip "apt-get cannot install munge slurmctld slurmd slurm-client"
    have_slurm || fail "packages installed but munged/slurmctld/slurmd/sbatch still missing"
fi

# --- 2. a private cluster ----------------------------------------------------------------------
work=$(mktemp -d /tmp/citylod-cluster.XXXXXX)
chmod 0755 "$work"  # munged (user munge) must reach its socket folder below
state=$work/state
mkdir -p "$state/slurmctld" "$state/slurmd" "$work/logs"
export SLURM_CONF=$state/slurm.conf

stop_pid() {  # name: wait for a clean exit, then TERM, then KILL; only the PID we recorded
    local file=$state/$1.pid pid
    [ -f "$file" ] || return 0
    pid=$(cat "$file")
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null || true
    rm -f "$file"
}
cleanup() {
    local rc=$?
    set +e
    if [ -f "$state/slurmctld.pid" ]; then
        timeout 10 scontrol shutdown >/dev/null 2>&1
    fi
    stop_pid slurmd
    stop_pid slurmctld
    kill -TERM "$(cat "$state/munged.pid" 2>/dev/null)" 2>/dev/null
    stop_pid munged
    if [ "$rc" -ne 0 ] && [ "$rc" -ne "$SKIP" ]; then
        for f in "$state"/*.log "$work"/logs/*.log; do
            [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }
        done
        log "kept $work for inspection"
    else
        rm -rf "$work"
    fi
    log "done in $(elapsed) s (rc $rc)"
    exit "$rc"
}
trap cleanup EXIT

port_free() { ! ss -Htln "sport = :$1" 2>/dev/null | grep -q .; }
port=0
for _ in $(seq 50); do
    candidate=$((20000 + RANDOM % 30000))
    if port_free "$candidate" && port_free $((candidate + 1)); then
        port=$candidate
        break
    fi
done
[ "$port" -ne 0 ] || fail "no free pair of TCP ports for slurmctld/slurmd"

# munge: own key, socket, pid and seed, so a munged already on the machine is left alone.
install -d -o munge -g munge -m 0700 "$state/munge"
install -d -o munge -g munge -m 0755 "$state/munge-run"
dd if=/dev/urandom of="$state/munge/munge.key" bs=1024 count=1 status=none
chown munge:munge "$state/munge/munge.key"
chmod 0400 "$state/munge/munge.key"
socket=$state/munge-run/munge.socket
# setpriv execs munged (no wrapper process), so $! is munged's own PID.
setpriv --reuid=munge --regid=munge --init-groups /usr/sbin/munged --foreground \
    --socket="$socket" --key-file="$state/munge/munge.key" --pid-file="$state/munge-run/munged.pid" \
    --seed-file="$state/munge/munged.seed" --log-file="$state/munge/munged.log" \
    >"$state/munged.log" 2>&1 &
echo $! >"$state/munged.pid"
for _ in $(seq 50); do munge -n --socket="$socket" </dev/null >/dev/null 2>&1 && break; sleep 0.1; done
munge -n --socket="$socket" </dev/null | unmunge --socket="$socket" >/dev/null ||
    fail "munged did not come up"

mem=$(($(awk '/MemTotal/ { print $2 }' /proc/meminfo) / 1024 - 512))
topology=$(/usr/sbin/slurmd -C | head -n1 |
    grep -oE '(SocketsPerBoard|CoresPerSocket|ThreadsPerCore)=[0-9]+' | tr '\n' ' ')
cat >"$SLURM_CONF" <<EOF
ClusterName=citylodtest
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
MpiDefault=none
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
DependencyParameters=kill_invalid_depend
SchedulerParameters=sched_min_interval=0,batch_sched_delay=0
MinJobAge=600
StateSaveLocation=$state/slurmctld
SlurmdSpoolDir=$state/slurmd
SlurmctldPidFile=$state/slurmctld.pidfile
SlurmdPidFile=$state/slurmd.pidfile
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) ${topology}RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
/usr/sbin/slurmctld -D -c >"$state/slurmctld.out" 2>&1 &
echo $! >"$state/slurmctld.pid"
/usr/sbin/slurmd -D -N localhost >"$state/slurmd.out" 2>&1 &
echo $! >"$state/slurmd.pid"
for _ in $(seq 100); do
    sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
    sleep 0.2
done
sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)' || fail "Slurm node not idle"
log "cluster up in $(elapsed) s: munged $(cat "$state/munged.pid"), slurmctld" \
    "$(cat "$state/slurmctld.pid"), slurmd $(cat "$state/slurmd.pid"), port $port"

# --- 3. a small city, a local run, the plan, the array and the merge ---------------------------
city=$work/city
"$citylod" -q gen --city "$city" --tiles 2x2 --buildings 8 --edge 1.0 --seed 5 ||
    fail "citylod gen --city"
out=$work/out
config=$work/city.json
# The cluster stages read a config file, the local run the same settings as flags: both forms
# must mean the same run (and so the same run id).
cat >"$config" <<EOF
{
  "input": {"path": "city"},
  "split": {"strategy": "footprints", "footprints": "city/footprints.gpkg"},
  "lods": "0.3,auto",
  "simplify": {"filter": {"iterations": 3}},
  "output": {"folder": "out"}
}
EOF
"$citylod" -q run --input "$city" --footprints "$city/footprints.gpkg" --lods 0.3,auto \
    --set /simplify/filter/iterations=3 --out "$work/local" --threads 2 --progress none ||
    fail "local run"
log "local run done at $(elapsed) s"

n=$("$citylod" -q plan "$config" --shards "$SHARDS") || fail "citylod plan"
[ "$n" = "$SHARDS" ] || fail "plan printed '$n', expected $SHARDS"
[ -f "$out/plan.json" ] || fail "no $out/plan.json"

# Refusals, one line each, before any cluster job: a wrong N and a plan of other parameters.
if err=$("$citylod" -q run "$config" --shard 0/$((SHARDS + 1)) 2>&1); then fail "wrong N accepted"; fi
[ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] && grep -q "has $SHARDS shards" <<<"$err" ||
    fail "wrong N: unexpected error: $err"
if err=$("$citylod" -q run "$config" --lods 0.5,auto --shard 0/$SHARDS 2>&1); then
    fail "foreign plan accepted"
fi
grep -q "plan hash" <<<"$err" || fail "plan hash mismatch: unexpected error: $err"
[ ! -e "$out/shards" ] || fail "a refused shard wrote $out/shards"

wait_for_jobs() {  # job ids...: until squeue lists none of them, at most WAIT_S seconds
    local ids
    ids=$(IFS=,; echo "$*")
    local deadline=$((SECONDS + WAIT_S))
    while [ -n "$(squeue -h -j "$ids" -o %i 2>/dev/null)" ]; do
        [ "$SECONDS" -lt "$deadline" ] || { squeue; fail "jobs $ids still queued after $WAIT_S s"; }
        sleep 0.2
    done
}
job_states() { scontrol show job -o "$1" | grep -oE 'JobState=[A-Z_]+' | sort | uniq -c | xargs; }
expect_completed() {  # job id, expected number of tasks
    local states
    states=$(job_states "$1")
    [ "$states" = "$2 JobState=COMPLETED" ] || fail "job $1: expected $2 COMPLETED, got: $states"
}

submit() {  # array spec, then prints "array_id merge_id"
    local array=$1 jid mid
    jid=$(sbatch --parsable --array="$array" --requeue -c 1 -J citylod-shard --chdir "$work" \
        -o "$work/logs/shard-%A_%a.log" --wrap "'$citylod' run '$config' --shard auto --progress log") ||
        fail "sbatch of the shards"
    mid=$(sbatch --parsable --dependency=afterok:"$jid" -c 2 -J citylod-merge --chdir "$work" \
        -o "$work/logs/merge-%j.log" --wrap "'$citylod' merge '$config'") || fail "sbatch of the merge"
    echo "$jid $mid"
}

ids=$(submit "0-$((SHARDS - 1))") || exit 1
read -r jid mid <<<"$ids"
wait_for_jobs "$jid" "$mid"
expect_completed "$jid" "$SHARDS"
expect_completed "$mid" 1
log "array $jid ($SHARDS shards) + merge $mid completed at $(elapsed) s"

strip_timing() {
    python3 - "$1" <<'EOF'
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k != "timing"}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
with open(sys.argv[1]) as f:
    print(json.dumps(strip(json.load(f)), indent=2))
EOF
}
same_manifest() {
    [ -f "$out/manifest.json" ] || fail "no merged manifest"
    cmp -s <(strip_timing "$work/local/manifest.json") <(strip_timing "$out/manifest.json") || {
        diff <(strip_timing "$work/local/manifest.json") <(strip_timing "$out/manifest.json") | head -n 20
        fail "$1: merged manifest differs from the local run's"
    }
    # Building and tile files too.
    (cd "$work/local" && find buildings tiles -type f -print0 | sort -z | xargs -0 sha256sum) >"$work/local.sums"
    (cd "$out" && find buildings tiles -type f -print0 | sort -z | xargs -0 sha256sum) >"$work/out.sums"
    cmp -s "$work/local.sums" "$work/out.sums" || fail "$1: building or tile files differ from the local run's"
}
same_manifest "first submission"
buildings=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["buildings"]))' "$out/manifest.json")
[ "$buildings" -ge "$SHARDS" ] || fail "only $buildings buildings: too few to fill $SHARDS shards"
status_out=$("$citylod" -q status "$config") || fail "status after a full run: exit $?, '$status_out'"
[ -z "$status_out" ] || fail "status printed '$status_out' for a complete run"

# --- 4. lose work, recover with status -> resubmit those indices -> merge ----------------------
# Shard A loses everything (record and buildings), shard B its record and one building; both
# hold at least two buildings, so B keeps finished work that must not be redone.
read -r lost_all lost_one lost_building expected < <(python3 - "$out/plan.json" <<'EOF'
import json, sys
plan = json.load(open(sys.argv[1]))
by_shard = {}
for b in plan["buildings"]:
    by_shard.setdefault(b["shard"], []).append(b["id"])
multi = sorted(s for s, ids in by_shard.items() if len(ids) >= 2)
if len(multi) < 2:
    sys.exit("fewer than two shards with two buildings: " + json.dumps(by_shard))
a, b = multi[0], multi[-1]
print(a, b, by_shard[b][0], f"{a}-{b}" if b == a + 1 else f"{a},{b}")
EOF
)
[ -n "${expected:-}" ] || fail "the plan does not suit the recovery scenario"
plan_ids() {
    python3 -c 'import json,sys; print("\n".join(b["id"] for b in json.load(open(sys.argv[1]))["buildings"] if b["shard"] == int(sys.argv[2])))' "$out/plan.json" "$1"
}
snapshot() { (cd "$out" && find buildings -type f -printf '%P %T@\n' | sort); }
snapshot >"$work/before.mtimes"
for i in $(seq 0 $((SHARDS - 1))); do wc -l <"$out/journal-$i-of-$SHARDS.jsonl" >"$work/journal-$i.lines"; done

rm -f "$out/shards/$lost_all-of-$SHARDS.json" "$out/shards/$lost_one-of-$SHARDS.json" "$out/manifest.json"
lost_ids=$(plan_ids "$lost_all")
for id in $lost_ids; do rm -rf "${out:?}/buildings/$id"; done
rm -rf "${out:?}/buildings/$lost_building"
rc=0
missing=$("$citylod" -q status "$config") || rc=$?
[ "$rc" -eq 3 ] || fail "status with lost shards: exit $rc, expected 3"
[ "$missing" = "$expected" ] || fail "status printed '$missing', expected '$expected'"
log "lost shard $lost_all and shard $lost_one's record + building $lost_building; status: $missing"

ids=$(submit "$missing") || exit 1
read -r jid mid <<<"$ids"
wait_for_jobs "$jid" "$mid"
expect_completed "$jid" 2
expect_completed "$mid" 1
same_manifest "after the resubmission"
"$citylod" -q status "$config" >/dev/null || fail "status after the recovery is not complete"

# Nothing finished was computed again: the other shards' journals did not grow, shard B's grew
# by its one lost building, shard A's by its lost buildings; every kept file kept its mtime.
for i in $(seq 0 $((SHARDS - 1))); do
    now=$(wc -l <"$out/journal-$i-of-$SHARDS.jsonl")
    was=$(cat "$work/journal-$i.lines")
    case $i in
        "$lost_all") want=$((was + $(printf '%s\n' "$lost_ids" | wc -l))) ;;
        "$lost_one") want=$((was + 1)) ;;
        *) want=$was ;;
    esac
    [ "$now" -eq "$want" ] || fail "journal of shard $i: $now lines, expected $want"
done
gone_pattern=$(printf '%s\n' $lost_ids "$lost_building" | sed 's/[.[\*^$]/\\&/g; s/^/^/; s/$/\//' | paste -sd'|')
kept_before=$(grep -vE "$gone_pattern" "$work/before.mtimes")
kept_now=$(snapshot | grep -vE "$gone_pattern")
[ "$kept_before" = "$kept_now" ] || fail "finished buildings were rewritten by the resubmission"
[ -n "$kept_before" ] || fail "no kept building file to compare"

log "PASS: $SHARDS-shard Slurm array + afterok merge == local run; recovery of '$missing'" \
    "recomputed only the lost buildings ($(elapsed) s)"
