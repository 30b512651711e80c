//! Issue 21: one scene model for every subcommand, ratios and provenance in every summary, the
//! user's point on the map, help that names only its own options.
use clap::CommandFactory;
use granular_crystal::cli::Cli;

/// Every `--flag` a subcommand's long help names is one of that subcommand's own options (or a
/// global one): `run --help` and `paper --help` once described `--dt` and `--t-end`, which only
/// `crystal` has.
#[test]
fn help_names_only_own_options() {
    fn walk(cmd: &mut clap::Command, path: &str, global: &[String], bad: &mut Vec<String>) {
        let own: Vec<String> = cmd
            .get_arguments()
            .filter_map(|a| a.get_long().map(|l| format!("--{l}")))
            .chain(global.iter().cloned())
            .chain(["--help".to_string(), "--version".to_string()])
            .collect();
        let help = cmd.render_long_help().to_string();
        let bytes = help.as_bytes();
        let mut i = 0;
        while let Some(k) = help[i..].find("--") {
            let start = i + k;
            let mut end = start + 2;
            while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'-') {
                end += 1;
            }
            let flag = help[start..end].trim_end_matches('-');
            if flag.len() > 2 && !own.iter().any(|o| o == flag) {
                bad.push(format!("{path}: {flag}"));
            }
            i = end;
        }
        let names: Vec<String> = cmd
            .get_subcommands()
            .map(|s| s.get_name().to_string())
            .collect();
        for n in names {
            let sub = cmd.find_subcommand_mut(&n).expect("listed");
            walk(sub, &format!("{path} {n}"), global, bad);
        }
    }
    let mut cmd = Cli::command();
    cmd.build();
    let global = vec!["--quiet".to_string()];
    let mut bad = Vec::new();
    walk(&mut cmd, "granular-crystal", &global, &mut bad);
    bad.sort();
    bad.dedup();
    assert!(
        bad.is_empty(),
        "help names options its command lacks: {bad:#?}"
    );
}
