#!/usr/bin/env bash
# Side-by-side timing of the 100 x 100 `in.perf` scene (19,801 particles, 59,004 contacts,
# steel-steel, velocity Verlet, dt = 1e-6 s, 5000 steps) against LAMMPS on the same machine.
#
#   bench/vs-lammps.sh [ROUNDS]        (default 3 rounds)
#
# Installs Debian's `lammps` (and openmpi for 2 ranks) with apt-get if `lmp` is missing, builds
# the release CLI, then runs, alternating within each round so that the machine's load drifts
# affect both alike:
#   ours,   1 thread : RAYON_NUM_THREADS=1 granular-crystal extended --system steel-steel --size 100 --steps 5000 --dt 1e-6 --no-output
#   LAMMPS, serial   : OMP_NUM_THREADS=1 lmp -in in.perf -var nsteps 5000
#   ours,   2 threads: RAYON_NUM_THREADS=2 granular-crystal extended ... (same arguments)
#   LAMMPS, 2 ranks  : OMP_NUM_THREADS=1 mpirun --allow-run-as-root -np 2 lmp -in in.perf -var nsteps 5000
# On a machine shared with other work, `mpirun`'s ranks busy-poll and lose most when a core is
# taken away: compare the 2-rank figure only on an otherwise idle machine.
# Every time is the whole process (wall clock, start to exit). Prints each median and the
# ratio LAMMPS / ours, the 2-thread run against LAMMPS serial too, then the fastest of the rounds
# and the CPU time the hypervisor took from the machine meanwhile (a VM's "steal": the runs it
# hits are slower by about as much, so compare on an idle host or look at the fastest). The final kinetic energies of both codes are printed too (the two
# agree to about 1e-6 relative at step 5000 only: see ../shared/peers/lammps/README.md and
# `cargo run --release -p dem-tests --example lammps_peer -- perf --given-k` for the
# comparison at step 1000).
set -euo pipefail
ROUNDS="${1:-3}"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
PEER="$ROOT/../shared/peers/lammps"
[ -d "$PEER" ] || { echo "the LAMMPS peer scene is expected at ../shared/peers/lammps (beside the repository)" >&2; exit 2; }

if ! command -v lmp >/dev/null; then
    echo "installing Debian's lammps (apt-get)..." >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps openmpi-bin >/dev/null
fi

# OURS=path uses a binary built already; BEFORE=path also times another build of ours (say the
# previous commit's) in the same rounds, for a before/after on the same machine in the same run.
if [ -z "${OURS:-}" ]; then
    cargo build --release -q -p granular-crystal --manifest-path "$ROOT/Cargo.toml"
    OURS="${CARGO_TARGET_DIR:-$ROOT/target}/release/granular-crystal"
fi
BEFORE="${BEFORE:-}"

WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
cp -r "$PEER"/. "$WORK"/
(cd "$WORK" && python3 gen_data.py all >/dev/null && mkdir -p work)

# CPU time taken from this VM by the hypervisor so far, in clock ticks (the `steal` column of
# /proc/stat; 0 where there is none).
steal() { awk '/^cpu / { print $9 + 0 }' /proc/stat 2>/dev/null || echo 0; }
STEAL0=$(steal)

# Wall time of one command, seconds (its output goes to $WORK/last.log).
timed() {
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >"$WORK/last.log" 2>&1
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", b - a }'
}
ours() { RAYON_NUM_THREADS="$1" timed "${2:-$OURS}" extended --system steel-steel --size 100 --steps 5000 --dt 1e-6 --no-output --out "$WORK/ours"; }
lmp1() { (cd "$WORK" && OMP_NUM_THREADS=1 timed lmp -in in.perf -var nsteps 5000); }
lmp2() { (cd "$WORK" && OMP_NUM_THREADS=1 timed mpirun --allow-run-as-root -np 2 lmp -in in.perf -var nsteps 5000); }

declare -a O1 L1 O2 L2 B1 B2
for r in $(seq 1 "$ROUNDS"); do
    O1+=("$(ours 1)"); L1+=("$(lmp1)")
    O2+=("$(ours 2)"); L2+=("$(lmp2)")
    echo "round $r: ours(1) ${O1[-1]} s, lammps serial ${L1[-1]} s, ours(2) ${O2[-1]} s, lammps 2 ranks ${L2[-1]} s" >&2
    if [ -n "$BEFORE" ]; then
        B1+=("$(ours 1 "$BEFORE")"); B2+=("$(ours 2 "$BEFORE")")
        echo "         before: 1 thread ${B1[-1]} s, 2 threads ${B2[-1]} s" >&2
    fi
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
fastest() { printf '%s\n' "$@" | sort -g | head -1; }
m_o1=$(median "${O1[@]}"); m_l1=$(median "${L1[@]}")
m_o2=$(median "${O2[@]}"); m_l2=$(median "${L2[@]}")
printf 'median of %d rounds, whole process:\n' "$ROUNDS"
printf '  1 thread : ours %.3f s, LAMMPS serial  %.3f s, ratio %.2fx\n' "$m_o1" "$m_l1" "$(awk -v a="$m_l1" -v b="$m_o1" 'BEGIN { print a / b }')"
printf '  2 threads: ours %.3f s, LAMMPS 2 ranks %.3f s, ratio %.2fx; against LAMMPS serial %.2fx\n' "$m_o2" "$m_l2" "$(awk -v a="$m_l2" -v b="$m_o2" 'BEGIN { print a / b }')" "$(awk -v a="$m_l1" -v b="$m_o2" 'BEGIN { print a / b }')"
printf 'fastest of %d rounds (on a shared machine, what the code costs):\n' "$ROUNDS"
f_o1=$(fastest "${O1[@]}"); f_l1=$(fastest "${L1[@]}"); f_o2=$(fastest "${O2[@]}"); f_l2=$(fastest "${L2[@]}")
printf '  1 thread : ours %.3f s, LAMMPS serial  %.3f s, ratio %.2fx\n' "$f_o1" "$f_l1" "$(awk -v a="$f_l1" -v b="$f_o1" 'BEGIN { print a / b }')"
printf '  2 threads: ours %.3f s, LAMMPS 2 ranks %.3f s, ratio %.2fx; against LAMMPS serial %.2fx\n' "$f_o2" "$f_l2" "$(awk -v a="$f_l2" -v b="$f_o2" 'BEGIN { print a / b }')" "$(awk -v a="$f_l1" -v b="$f_o2" 'BEGIN { print a / b }')"
if [ -n "$BEFORE" ]; then
    m_b1=$(median "${B1[@]}"); m_b2=$(median "${B2[@]}")
    printf 'before (%s), median of the same rounds:\n' "$BEFORE"
    printf '  1 thread %.3f s, 2 threads %.3f s (2 threads: %.2fx the 1-thread time); after: %.3f s, %.3f s (%.2fx)\n' \
        "$m_b1" "$m_b2" "$(awk -v a="$m_b1" -v b="$m_b2" 'BEGIN { print a / b }')" \
        "$m_o1" "$m_o2" "$(awk -v a="$m_o1" -v b="$m_o2" 'BEGIN { print a / b }')"
fi
printf '  2 threads against 1 (ours, medians): %.2fx; fastest rounds %.2fx\n' "$(awk -v a="$m_o1" -v b="$m_o2" 'BEGIN { print a / b }')" "$(awk -v a="$f_o1" -v b="$f_o2" 'BEGIN { print a / b }')"
printf '  CPU time stolen by the hypervisor during the runs: %s s (over both vCPUs)\n' "$(awk -v a="$STEAL0" -v b="$(steal)" -v hz="$(getconf CLK_TCK)" 'BEGIN { printf "%.1f", (b - a) / hz }')"
printf '  LAMMPS final KE (last run): %s\n' "$(awk '$1 == 5000 {print $3}' "$WORK/last.log" | tail -1)"
printf '  ours final KE: %s\n' "$(grep -o '"kinetic_energy_j": *[0-9.eE+-]*' "$WORK/ours/summary.json" 2>/dev/null || echo '?')"
