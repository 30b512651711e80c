#!/usr/bin/env bash
# Per-pair damping against LAMMPS (docs/dissipation.md, "Per contact kind and material pair").
#
# The steel-PTFE 20 x 20 crystal of ../shared/peers/lammps (in.crystal), with
# `pair_style granular ... damping tsuji ... limit_damping` given one restitution parameter for
# type pair 1-1 (sphere-sphere and the striker's contacts) and another for 1-2 (sphere-cylinder),
# against `granular-crystal crystal` with the same two laws as a per-pair table
# (`--damping tsuji --restitution E_SS --damping-pair sphere-cylinder=E_SC`). LAMMPS's tsuji
# parameter is not the restitution its collisions measure: it sets alpha from Tsuji's polynomial
# fit, so our restitutions are the ones our clamped scaled collision gives at LAMMPS's alpha
# (lammps_pairs.py solves it, and checks itself against docs/dissipation.md's two-sphere
# numbers). Both codes run velocity Verlet at the same fixed step and write every step; the
# same script takes each sensor's leading-pulse peak (the paper's rule: the first local maximum
# of |a| reaching half the record's largest, refined by a parabola) from both traces.
#
# Usage: bench/lammps_pairs.sh [E_SS] [E_SC] [DT]   (defaults 0.9 0.7 1e-7)
# Needs `lmp` (Debian's lammps: apt-get install -y lammps) and python3.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
E_SS="${1:-0.9}"
E_SC="${2:-0.7}"
DT="${3:-1e-7}"
TEND=1.2e-3
PEER="${LAMMPS_PEER:-$ROOT/../shared/peers/lammps}"
W="$(mktemp -d)"
cp -r "$PEER" "$W/peer"
cd "$W/peer"
python3 gen_data.py crystal steel-ptfe >/dev/null
mkdir -p work
# Damping per type pair: Tsuji with LAMMPS's parameter E, clamped (limit_damping).
sed -i \
  -e "s/^\(pair_coeff 1 1 hertz [0-9.e+-]*\) 0.0 damping viscoelastic \(.*\)$/\1 $E_SS damping tsuji \2 limit_damping/" \
  -e "s/^\(pair_coeff 1 2 hertz [0-9.e+-]*\) 0.0 damping viscoelastic \(.*\)$/\1 $E_SC damping tsuji \2 limit_damping/" \
  data/coeffs_steel-ptfe.in
grep -q "1 1 hertz .* $E_SS damping tsuji" data/coeffs_steel-ptfe.in
grep -q "1 2 hertz .* $E_SC damping tsuji" data/coeffs_steel-ptfe.in
OMP_NUM_THREADS=1 lmp -in in.crystal -var sys steel-ptfe -var dt "$DT" \
  -var tend "$TEND" -var se 1 -var sensfile work/sens.txt -var thermo_n 100000 >work/lmp.log
read -r OURS_SS OURS_SC < <(python3 "$ROOT/bench/lammps_pairs.py" ours "$E_SS" "$E_SC")
echo "LAMMPS tsuji parameters $E_SS (1-1), $E_SC (1-2): our restitutions $OURS_SS, $OURS_SC"
BIN="${GC_BIN:-$ROOT/target/release/granular-crystal}"
"$BIN" crystal --system steel-ptfe --dt "$DT" --damping tsuji --restitution "$OURS_SS" \
  --damping-pair "sphere-cylinder=$OURS_SC" --no-figures --quiet --out "$W/ours"
python3 "$ROOT/bench/lammps_pairs.py" compare work/sens.txt "$W/ours/sensors.csv" "$TEND"
echo "(work folder: $W)"
