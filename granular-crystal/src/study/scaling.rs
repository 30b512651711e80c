//! The scaling study: time per step of the extended crystal against its size, from ~10² to ~10⁶
//! particles, for one or more rayon thread counts, and the memory it holds per particle.
//!
//! **Scene.** The steel–steel extended crystal of [`crate::run::extended`] (`N × N` spheres and
//! `(N − 1)²` intruders, `N² + (N − 1)²` particles), assembled by [`assemble_extended`] and stepped
//! by [`extended_simulation`] (velocity Verlet with the extended run's checks, dt = [`DT`]), so
//! that whatever force path the assembly chooses is what is timed.
//!
//! **All particles moving.** The real excitation would leave most of a large lattice at rest for
//! the few steps timed there, and the time per particle-step would then measure skipped open
//! contacts. Instead every particle gets a random velocity, each component uniform in
//! `±`[`RANDOM_SPEED`] (ChaCha8, seed [`SEED`], the same at every thread count), so that about half
//! of the contacts are closed at every size (the measured fraction is reported). Timed blocks of
//! at most [`RESTART_EVERY`] steps restart from that state (outside the timing), so that the free
//! edges cannot open the lattice over a long run at small sizes.
//!
//! **Timing.** Each size and thread count: one untimed warm-up block, then [`BLOCKS`] timed blocks
//! (inside a rayon pool of that many threads); the median block gives ns per step.
//!
//! **Memory.** Heap bytes held by one running simulation (state, force model, integrator with
//! its cached forces), divided by the particles: the live-byte count of [`CountingAllocator`]
//! (the `granular-crystal` binary installs it as its global allocator) before and after building
//! it. Exact, and free of the page size and of the allocator's reuse of freed memory that make
//! resident-set differences meaningless at small sizes; what it leaves out is the allocator's own
//! overhead and the code. Without the counting allocator (the library used elsewhere) the memory
//! column stays empty.
use crate::analysis::scaling::ScalingRow;
use crate::model::error::{AppError, AppResult};
use crate::model::extended::{ExtendedScene, check_size};
use crate::run::extended::{ExtendedSystem, assemble_extended};
use crate::run::time_loop::extended_checks;
use dem_core::{Simulation, Vec2};
use dem_integrators::VelocityVerlet;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// Sizes `N` of the default study: 113, 925, 9,661, 99,905 and 1,001,113 particles.
pub const DEFAULT_SIZES: [usize; 5] = [8, 22, 70, 224, 708];
/// Thread counts of the default study on a machine that cannot say how many it has.
pub const DEFAULT_THREADS: [usize; 2] = [1, 2];

/// Thread counts of the default study: every one the machine has, `1 ..=
/// available_parallelism` (at least 1 and 2, at most [`MAX_THREADS`]).
pub fn default_threads() -> Vec<usize> {
    (1..=machine_cores().clamp(DEFAULT_THREADS.len(), MAX_THREADS)).collect()
}

/// The machine's thread count (`available_parallelism`; 2 where it cannot be read).
pub fn machine_cores() -> usize {
    std::thread::available_parallelism().map_or(DEFAULT_THREADS.len(), |n| n.get())
}
/// Most threads accepted.
pub const MAX_THREADS: usize = 256;
/// Time step, s (the LAMMPS `in.perf` step).
pub const DT: f64 = 1e-6;
/// Largest random velocity component, m/s (a tenth of the extended excitation's 0.5 m/s).
pub const RANDOM_SPEED: f64 = 0.05;
/// Seed of the random velocities.
pub const SEED: u64 = 2012;
/// Timed particle-steps per size and thread count (without `--steps`): the step count is this
/// divided by the particles, within [`MIN_STEPS`]`..=`[`MAX_STEPS`].
pub const PARTICLE_STEPS: f64 = 3e7;
/// Fewest timed steps per size and thread count (without `--steps`).
pub const MIN_STEPS: u64 = 10;
/// Most timed steps per size and thread count (without `--steps`).
pub const MAX_STEPS: u64 = 50_000;
/// Timed blocks per size and thread count (the median one is kept).
pub const BLOCKS: u64 = 5;
/// A block restarts from the prepared state after at most this many steps: 100 µs, under the
/// duration of a steel–steel collision at [`RANDOM_SPEED`], so contacts stay engaged.
pub const RESTART_EVERY: u64 = 100;

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingOptions {
    /// Lattice sizes `N` (spheres per side, even).
    pub sizes: Vec<usize>,
    /// rayon thread counts.
    pub threads: Vec<usize>,
    /// Timed steps per size and thread count (`None`: [`PARTICLE_STEPS`] / particles).
    pub steps: Option<u64>,
}

impl Default for ScalingOptions {
    fn default() -> Self {
        ScalingOptions {
            sizes: DEFAULT_SIZES.to_vec(),
            threads: default_threads(),
            steps: None,
        }
    }
}

impl ScalingOptions {
    /// Checks every value, naming the flag of the first bad one.
    pub fn validate(&self) -> AppResult<()> {
        if self.sizes.is_empty() {
            return Err(AppError::invalid(
                "--sizes",
                "(empty)",
                "even integers >= 4",
            ));
        }
        for &n in &self.sizes {
            check_size("--sizes", n)?;
        }
        if self.threads.is_empty() {
            return Err(AppError::invalid("--threads", "(empty)", "integers >= 1"));
        }
        for &t in &self.threads {
            if !(1..=MAX_THREADS).contains(&t) {
                return Err(AppError::invalid(
                    "--threads",
                    t,
                    format!("integers in 1..={MAX_THREADS}"),
                ));
            }
        }
        if self.steps == Some(0) {
            return Err(AppError::invalid("--steps", 0, "an integer >= 1"));
        }
        Ok(())
    }

    /// Timed steps at a size of `particles`.
    pub fn steps_for(&self, particles: usize) -> u64 {
        self.steps.unwrap_or_else(|| {
            ((PARTICLE_STEPS / particles as f64).round() as u64).clamp(MIN_STEPS, MAX_STEPS)
        })
    }
}

/// The simulation every timing of the extended crystal uses (this study and the criterion bench
/// `extended_step`): velocity Verlet on the assembled model, the extended run's checks.
pub fn extended_simulation(sys: &ExtendedSystem, dt: f64) -> AppResult<Simulation<VelocityVerlet>> {
    Simulation::new(
        sys.state.clone(),
        sys.model.clone(),
        VelocityVerlet::new(),
        dt,
    )
    .and_then(|s| s.with_checks(extended_checks()))
    .map_err(AppError::Model)
}

/// The steel–steel extended crystal of size `n` with every particle moving (see the module docs).
pub fn moving_system(n: usize) -> AppResult<ExtendedSystem> {
    let mut sys = assemble_extended(&ExtendedScene::for_system("steel-steel", n)?)?;
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let (_, _, vel, _) = sys.state.kinematics_mut();
    for v in vel.iter_mut() {
        *v = Vec2::new(
            rng.random_range(-RANDOM_SPEED..=RANDOM_SPEED),
            rng.random_range(-RANDOM_SPEED..=RANDOM_SPEED),
        );
    }
    Ok(sys)
}

/// Fraction of the contacts whose centre distance is below the sum of the radii.
pub fn closed_fraction(sys: &ExtendedSystem, pos: &[Vec2]) -> f64 {
    let b = &sys.active.bodies;
    let pairs = &sys.active.pairs;
    let closed = pairs
        .iter()
        .filter(|&&[i, j]| (pos[j] - pos[i]).norm() < b[i].radius + b[j].radius)
        .count();
    closed as f64 / pairs.len().max(1) as f64
}

/// The system allocator, counting the bytes it holds (see the module docs). Install it with
/// `#[global_allocator] static A: CountingAllocator = CountingAllocator;`.
#[derive(Debug, Default, Clone, Copy)]
pub struct CountingAllocator;

static LIVE_BYTES: AtomicUsize = AtomicUsize::new(0);
static COUNTING: AtomicBool = AtomicBool::new(false);

// SAFETY: every call is forwarded unchanged to `System`; only the counters are added.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded with the caller's guarantees.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            COUNTING.store(true, Ordering::Relaxed);
            LIVE_BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded with the caller's guarantees.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            COUNTING.store(true, Ordering::Relaxed);
            LIVE_BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.dealloc(ptr, layout) };
        LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded with the caller's guarantees.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE_BYTES.fetch_add(new_size, Ordering::Relaxed);
            LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
}

/// Heap bytes currently held, when [`CountingAllocator`] is the global allocator.
pub fn live_heap_bytes() -> Option<usize> {
    COUNTING
        .load(Ordering::Relaxed)
        .then(|| LIVE_BYTES.load(Ordering::Relaxed))
}

/// Heap bytes per particle held by a running size-`n` system (module docs).
fn memory_per_particle(n: usize) -> AppResult<Option<f64>> {
    let Some(before) = live_heap_bytes() else {
        return Ok(None);
    };
    let mut sim = extended_simulation(&moving_system(n)?, DT)?;
    sim.current_forces();
    let after = live_heap_bytes().unwrap_or(before);
    let particles = sim.state().len();
    drop(sim);
    Ok(Some(after.saturating_sub(before) as f64 / particles as f64))
}

/// Median wall time per step over [`BLOCKS`] timed blocks of `steps` steps in all, ns; and the
/// closed fraction at the end of the last block. Runs on the calling thread's rayon pool.
fn time_steps(sys: &ExtendedSystem, steps: u64) -> AppResult<(f64, f64)> {
    let mut prepared = extended_simulation(sys, DT)?;
    prepared.current_forces();
    // The guard's set-up (its listed pairs, the first sweep) happens once in a run: not in
    // every timed block.
    prepared.start_overlap_guard().map_err(AppError::Run)?;
    let per_block = steps.div_ceil(BLOCKS).max(1);
    let mut block_ns = Vec::new();
    let mut last = prepared.clone();
    // One untimed block first: caches, pages, the pool's threads.
    for block in 0..=BLOCKS {
        let mut elapsed = 0.0;
        let mut done = 0;
        while done < per_block {
            crate::model::interrupt::check()?;
            let chunk = (per_block - done).min(RESTART_EVERY);
            let mut sim = prepared.clone();
            let t = Instant::now();
            for _ in 0..chunk {
                sim.step().map_err(AppError::Run)?;
            }
            elapsed += t.elapsed().as_secs_f64();
            done += chunk;
            last = sim;
        }
        if block > 0 {
            block_ns.push(elapsed * 1e9 / per_block as f64);
        }
    }
    block_ns.sort_by(f64::total_cmp);
    Ok((
        block_ns[block_ns.len() / 2],
        closed_fraction(sys, last.state().pos()),
    ))
}

/// Runs the study: every size (in the order given), every thread count.
pub fn run_scaling(
    opts: &ScalingOptions,
    progress: &mut dyn FnMut(&ScalingRow),
) -> AppResult<Vec<ScalingRow>> {
    opts.validate()?;
    // Memory first, before any thread pool exists: a dropped pool's threads exit (and free
    // their memory) asynchronously, and the live-byte count is global.
    let memory: Vec<Option<f64>> = (opts.sizes.iter())
        .map(|&n| memory_per_particle(n))
        .collect::<AppResult<_>>()?;
    let mut rows = Vec::new();
    for (&n, &bytes) in opts.sizes.iter().zip(&memory) {
        let sys = moving_system(n)?;
        let steps = opts.steps_for(sys.state.len());
        for &threads in &opts.threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| AppError::invalid("--threads", threads, e.to_string()))?;
            let (ns_per_step, closed) = pool.install(|| time_steps(&sys, steps))?;
            let row = ScalingRow {
                size: n,
                particles: sys.state.len(),
                contacts: sys.contacts,
                threads,
                steps: steps.div_ceil(BLOCKS).max(1) * BLOCKS,
                ns_per_step,
                closed_fraction: closed,
                bytes_per_particle: bytes,
            };
            progress(&row);
            rows.push(row);
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The random velocities close about half of the contacts within a few steps, at every size
    /// (what makes the time per particle-step comparable across sizes).
    #[test]
    fn moving_lattice_has_live_contacts() {
        for n in [4, 10] {
            let sys = moving_system(n).unwrap();
            let mut sim = extended_simulation(&sys, DT).unwrap();
            sim.run(20, &mut ()).unwrap();
            let f = closed_fraction(&sys, sim.state().pos());
            assert!((0.25..0.75).contains(&f), "n = {n}: closed fraction {f}");
        }
    }

    #[test]
    fn default_steps_stay_in_range() {
        let o = ScalingOptions::default();
        assert_eq!(o.steps_for(113), MAX_STEPS);
        assert_eq!(o.steps_for(1_001_113), 30);
        assert_eq!(o.steps_for(100_000_000), MIN_STEPS);
    }
}
