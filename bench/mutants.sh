#!/usr/bin/env bash
# Mutation testing, one shard of one target at a time (cargo-mutants, https://mutants.rs):
#
#   bench/mutants.sh TARGET [K/N] [extra cargo-mutants options...]
#
# TARGET is one of the sets below: the files mutated and the tests that guard them (narrowed to
# the test targets that exercise those files, so that a mutant costs one rebuild and a few
# test binaries, not the workspace). K/N (default 1/1) runs the K-th of N contiguous slices of
# the set's mutants (`--shard`), so a long set is split over sessions or machines; the outcomes
# go to results/mutants/TARGET-K-of-N/mutants.out/ (caught.txt, missed.txt, timeout.txt,
# unviable.txt). `--list` as an extra option prints the shard's mutants without running them.
#
#   integrators  dem-integrators/src/lib.rs         energy_order, stability, exact_constants,
#                                                   conservation, grid_contacts (the staged
#                                                   Verlet path; dem-tests, rebuilds the app)
#   contacts     dem-contacts/src/*.rs              contact_laws, hertz_collision, dissipation,
#                                                   conservation, grid_contacts
#   pulse        dem-core/src/pulse.rs              dem-core's own tests
#   conclusions  the app's statistics, findings,    granular-crystal: statistics, fire_pinned,
#                margins, merge, FIRE, step rule    merge_refusals, accuracy_margin, --lib
#
# The test targets are passed to every cargo invocation (`-C --test=NAME`), so the build of a
# mutant is narrowed too (with them after `--` only, the build is the whole workspace's tests and
# examples: 20 minutes a mutant on a loaded machine). Measured here (2 cores shared with seven
# other builds, nice 10): the first build of the copy about 20 min (the copied target's
# fingerprints do not survive the move), then 14-30 s of build and 6-8 s of tests a mutant.
# The baseline is skipped (hence the fixed timeouts): v27.1 builds it for the mutated package
# only, where dem-tests' targets do not exist. Runs in a copy of the tree with its target (safe while you work, but start it when no other
# build of yours writes to target/) unless you pass --in-place (mutates your working tree until
# it ends: do not edit or commit meanwhile).
set -euo pipefail
cd "$(dirname "$0")/.."

target=${1:?usage: bench/mutants.sh integrators|contacts|pulse|conclusions [K/N] [options]}
shard=${2:-1/1}
shift $(( $# >= 2 ? 2 : 1 ))
case "$shard" in
  */*) ;;
  *) echo "bench/mutants.sh: shard '$shard' is not K/N" >&2; exit 2 ;;
esac

files=()
tests=()
scope=(--test-workspace true)
case "$target" in
  integrators)
    files=(dem-integrators/src/lib.rs)
    tests=(--test energy_order --test stability --test exact_constants --test conservation
           --test grid_contacts) ;;
  contacts)
    for f in dem-contacts/src/*.rs; do [ "$f" = dem-contacts/src/lib.rs ] || files+=("$f"); done
    tests=(--test contact_laws --test hertz_collision --test dissipation --test conservation
           --test grid_contacts) ;;
  pulse)
    files=(dem-core/src/pulse.rs)
    scope=(-p dem-core) ;;
  conclusions)
    files=(granular-crystal/src/analysis/bootstrap.rs granular-crystal/src/analysis/ensemble.rs
           granular-crystal/src/analysis/sweep.rs granular-crystal/src/analysis/regime_margin.rs
           granular-crystal/src/analysis/pulse.rs granular-crystal/src/study/ensemble_merge.rs
           granular-crystal/src/run/fire.rs granular-crystal/src/model/accuracy_rule.rs)
    scope=(-p granular-crystal)
    tests=(--lib --test statistics --test fire_pinned --test merge_refusals
           --test accuracy_margin) ;;
  *) echo "bench/mutants.sh: unknown target '$target' (integrators, contacts, pulse, conclusions)" >&2
     exit 2 ;;
esac

command -v cargo-mutants >/dev/null || cargo install cargo-mutants --locked
out="results/mutants/$target-${shard/\//-of-}"
mkdir -p "$out"
fargs=()
for f in "${files[@]}"; do fargs+=(-f "$f"); done
cargs=()
for t in ${tests[@]+"${tests[@]}"}; do
  case "$t" in
    --test) ;;
    --lib) cargs+=(-C --lib) ;;
    *) cargs+=(-C "--test=$t") ;;
  esac
done
export PROPTEST_RNG_SEED=2012
set -x
nice -n 10 cargo mutants "${fargs[@]}" "${scope[@]}" --shard "$shard" -o "$out" \
  --copy-target true --baseline skip --timeout 600 --build-timeout 2400 \
  ${cargs[@]+"${cargs[@]}"} "$@"
