#!/usr/bin/env bash
# Mutation testing, one shard of one target at a time (cargo-mutants, https://mutants.rs):
#
#   bench/mutants.sh TARGET [K/N] [extra cargo-mutants options...]
#
# TARGET is one of the sets below: the files mutated and the tests that guard them (narrowed to
# the test targets that exercise those files, so that a mutant costs one rebuild and a few
# test binaries, not the workspace). K/N (default 1/1) runs the K-th of N contiguous slices of
# the set's mutants (cargo-mutants' `--shard K-1/N`: it counts from 0), so a long set is split over sessions or machines; the outcomes
# go to results/mutants/TARGET-K-of-N/mutants.out/ (caught.txt, missed.txt, timeout.txt,
# unviable.txt). `--list` as an extra option prints the shard's mutants without running them.
#
#   integrators  dem-integrators/src/lib.rs         its unit tests, exact_constants, driven; dem-tests'
#                                                   energy_order, stability, conservation,
#                                                   grid_contacts (the staged Verlet path),
#                                                   dissipation (the predictor of a damped
#                                                   law), counting (evaluations per step)
#   contacts     dem-contacts/src/*.rs              dem-contacts' own unit tests, and dem-tests'
#                (contacts:hertz,stiffness for some  contact_laws, hertz_collision, dissipation,
#                of its files, named without .rs)    conservation, grid_contacts, linearisation
#                                                   (DisplacementContacts), library_api
#   pulse        dem-core/src/pulse.rs              dem-core's own tests
#   conclusions  the app's statistics, findings,    granular-crystal: statistics, fire_pinned,
#                margins, merge, FIRE, step rule    merge_refusals, accuracy_margin, --lib
#
# The test targets are passed to every cargo invocation (`-C --test=NAME`), so the build of a
# mutant is narrowed too (with them after `--` only, the build is the whole workspace's tests and
# examples: 20 minutes a mutant on a loaded machine).
#
# Where it runs: in a dedicated copy of the tree that persists between runs (MUTANTS_TREE,
# default $TMPDIR/dem-mutants-tree), mutated in place (`--in-place`). Its target/ stays warm, so
# a run starts with the first mutant's incremental build, where cargo-mutants' own copy
# (`--copy-target true`) rebuilt every workspace crate first (the copied sources are newer than
# the copied target: 20 min here). The first run makes the copy (the sources and target/debug,
# about 5 GB) and builds it once (6 min here); later runs copy over only the files that differ
# from this tree, with a fresh mtime, so cargo rebuilds exactly what changed (a file left mutated
# by an interrupted run is among them). One run at a time per copy (a lock refuses a second).
# Your worktree is never mutated: work and commit while it runs.
#
# Measured here (2 cores shared with seven other builds, nice 19): 14-30 s of build and 1-8 s
# of tests a mutant. The baseline is skipped (hence the fixed timeouts): v27.1 builds it for the
# mutated package only, where dem-tests' targets do not exist.
set -euo pipefail
cd "$(dirname "$0")/.."

target=${1:?usage: bench/mutants.sh integrators|contacts|pulse|conclusions [K/N] [options]}
shard=${2:-1/1}
shift $(( $# >= 2 ? 2 : 1 ))
# K counts from 1 here; cargo-mutants' --shard counts from 0 (its 1/8 is the second slice).
if [[ ! "$shard" =~ ^([0-9]+)/([0-9]+)$ ]] || (( BASH_REMATCH[1] < 1 || BASH_REMATCH[1] > BASH_REMATCH[2] )); then
  echo "bench/mutants.sh: shard '$shard' is not K/N with 1 <= K <= N" >&2; exit 2
fi
cargo_shard="$(( BASH_REMATCH[1] - 1 ))/${BASH_REMATCH[2]}"

files=()
tests=()
scope=(--test-workspace true)
case "$target" in
  integrators)
    files=(dem-integrators/src/lib.rs)
    # dissipation: Verlet's velocity predictor (`predict`) runs only under a damped law. The
    # crate's own unit tests (--lib: the AVX2 loops against the plain ones, the names) and
    # dem-tests' targets, without the other packages' unit tests that --workspace would add.
    scope=(--test-workspace false)
    tests=(--lib --test exact_constants --test driven -p dem-tests --test energy_order
           --test stability --test conservation --test grid_contacts --test dissipation --test counting) ;;
  contacts | contacts:*)
    if [ "$target" = contacts ]; then
      for f in dem-contacts/src/*.rs; do [ "$f" = dem-contacts/src/lib.rs ] || files+=("$f"); done
    else
      IFS=, read -r -a names <<<"${target#contacts:}"
      for n in "${names[@]}"; do
        f=dem-contacts/src/$n.rs
        [ -f "$f" ] || { echo "bench/mutants.sh: no file $f (target '$target')" >&2; exit 2; }
        files+=("$f")
      done
    fi
    # The mutated package's unit tests (--lib) and dem-tests' targets, without the other
    # packages' unit tests that --workspace would add (granular-crystal's rebuild and run).
    scope=(--test-workspace false)
    tests=(--lib -p dem-tests --test contact_laws --test hertz_collision --test dissipation
           --test conservation --test grid_contacts --test linearisation --test library_api) ;;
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
root=$PWD
fargs=()
for f in "${files[@]}"; do fargs+=(-f "$f"); done
export PROPTEST_RNG_SEED=2012
if [[ " $* " == *" --list "* ]]; then
  exec cargo mutants "${fargs[@]}" "${scope[@]}" --shard "$cargo_shard" "$@"
fi
name=${target/:/-}
# MUTANTS_TAG names a partial rerun (e.g. with -F REGEX) apart from the shard's full run.
out="$root/results/mutants/${name//,/-}-${shard/\//-of-}${MUTANTS_TAG:+-$MUTANTS_TAG}"
mkdir -p "$out"
tree=${MUTANTS_TREE:-${TMPDIR:-/tmp}/dem-mutants-tree}
if [ ! -f "$tree/Cargo.toml" ]; then
  echo "bench/mutants.sh: making the mutation copy $tree (sources and target/debug)" >&2
  mkdir -p "$tree"
  # Start it when no build of yours writes to target/ (tar refuses a file changed under it).
  if ! tar --exclude=./target/release --exclude=./target/tmp --exclude=./results \
      --exclude=./.git -cf - . | tar -xpf - -C "$tree"; then
    echo "bench/mutants.sh: the copy failed (a build writing to target/?); removed, try again" >&2
    rm -rf "$tree"; exit 1
  fi
fi
exec 9>"$tree/.mutants.lock"
if ! flock -n 9; then
  echo "bench/mutants.sh: another run is using $tree (one at a time; set MUTANTS_TREE for another copy)" >&2
  exit 2
fi
# Files that differ from this tree (tracked or new, not ignored), copied with a fresh mtime.
while IFS= read -r -d '' f; do
  [ -f "$f" ] || continue
  if ! cmp -s "$f" "$tree/$f"; then
    mkdir -p "$tree/$(dirname "$f")"
    cp "$f" "$tree/$f"
  fi
done < <(git ls-files -z --cached --others --exclude-standard)
cargs=()
prev=
for t in ${tests[@]+"${tests[@]}"}; do
  case "$prev:$t" in
    *:--test | *:-p) ;;
    *:--lib) cargs+=(-C --lib) ;;
    -p:*) cargs+=(-C -p -C "$t") ;;
    *) cargs+=(-C "--test=$t") ;;
  esac
  prev=$t
done
cd "$tree"
set -x
nice -n 19 cargo mutants "${fargs[@]}" "${scope[@]}" --shard "$cargo_shard" -o "$out" \
  --in-place --baseline skip --timeout 600 --build-timeout 2400 \
  ${cargs[@]+"${cargs[@]}"} "$@"
