//! `granular-crystal`: see [`granular_crystal::cli`].

/// Counts heap bytes for the memory column of `granular-crystal scaling`.
#[global_allocator]
static ALLOCATOR: granular_crystal::study::scaling::CountingAllocator =
    granular_crystal::study::scaling::CountingAllocator;

fn main() {
    granular_crystal::report::interrupt::install();
    std::process::exit(granular_crystal::cli::main_with(std::env::args_os()));
}
