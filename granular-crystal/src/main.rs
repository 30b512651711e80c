//! `granular-crystal`: see [`granular_crystal::cli`].
fn main() {
    std::process::exit(granular_crystal::cli::main_with(std::env::args_os()));
}
