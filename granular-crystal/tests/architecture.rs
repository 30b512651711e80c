//! The architecture test: reads `granular-crystal/src` and fails when the layers of
//! `ARCHITECTURE.md` are broken. Checked, with messages naming the files and the names imported:
//!
//! 1. each layer imports only from the layers below it (model < analysis < run < report < study <
//!    cli), so there is no import cycle among the top-level modules;
//! 2. no import cycle among the modules of one layer;
//! 3. the command line is thin: no file of `cli/` over [`CLI_MAX_LINES`] lines, and none uses the
//!    physics crates (`dem_core`, `dem_contacts`, `dem_integrators`, `dem_lattices`) or draws;
//! 4. only `report/` draws (`dem_viz`), and `model/`, `analysis/` and `run/` print nothing.
//!
//! The checker itself is tested on planted violations (the `planted_*` tests), so that a checker
//! that stopped seeing imports would fail here too.
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layers, bottom first.
const LAYERS: [&str; 6] = ["model", "analysis", "run", "report", "study", "cli"];
/// Longest file of the command line.
const CLI_MAX_LINES: usize = 300;
/// Crates that hold the physics: the command line reaches them only through the library.
const PHYSICS_CRATES: [&str; 4] = [
    "dem_core",
    "dem_contacts",
    "dem_integrators",
    "dem_lattices",
];
/// Root items re-exported from a layer (`lib.rs`'s `pub use`), and that layer.
const ROOT_REEXPORTS: [(&str, &str); 2] = [("AppError", "model"), ("AppResult", "model")];

/// One source file: its path under `src/` and its text.
struct Source {
    path: String,
    text: String,
}

/// One `crate::…` (or `super::…`) reference in a file, resolved to a layer and a module.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Reference {
    layer: String,
    module: Option<String>,
    /// The path as written, for messages.
    written: String,
    line: usize,
}

/// `(layer, module)` of a file: `run/extended.rs` is `("run", Some("extended"))`, `run/mod.rs`
/// is `("run", None)`; `lib.rs` and `main.rs` are the root (`None`).
fn place(path: &str) -> Option<(String, Option<String>)> {
    let mut parts = path.trim_end_matches(".rs").split('/');
    let first = parts.next()?;
    let second = parts.next();
    match second {
        None => None,
        Some("mod") => Some((first.to_string(), None)),
        Some(m) => Some((first.to_string(), Some(m.to_string()))),
    }
}

fn layer_index(layer: &str) -> Option<usize> {
    LAYERS.iter().position(|l| *l == layer)
}

/// The text with comments and the contents of string and character literals blanked out (newlines
/// kept), so that only code is searched.
fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    let blank = |c: u8| if c == b'\n' { b'\n' } else { b' ' };
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                out.push(b' ');
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    out.extend(b"  ");
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    out.extend(b"  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if b[i] == b'r' && (b.get(i + 1) == Some(&b'"') || b.get(i + 1) == Some(&b'#')) {
            // Raw string r"…" or r#"…"#: find the matching close.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&b'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&b'"') {
                out.push(b[i]);
                i += 1;
                continue;
            }
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            out.extend(std::iter::repeat_n(b' ', j + 1 - i));
            i = j + 1;
            while i < b.len() && !b[i..].starts_with(&close) {
                out.push(blank(b[i]));
                i += 1;
            }
            out.extend(std::iter::repeat_n(b' ', close.len().min(b.len() - i)));
            i += close.len();
        } else if b[i] == b'"' {
            out.push(b' ');
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    out.push(b' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(b' ');
            i += 1;
        } else if b[i] == b'\'' {
            // A character literal ('x', '\n', '\u{..}') or a lifetime ('a): only the former is
            // closed by a quote within a few bytes.
            let end = if b.get(i + 1) == Some(&b'\\') {
                b[i + 2..]
                    .iter()
                    .position(|&c| c == b'\'')
                    .map(|p| i + 2 + p)
            } else if b.get(i + 2) == Some(&b'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    out.extend(std::iter::repeat_n(b' ', e + 1 - i));
                    i = e + 1;
                }
                None => {
                    out.push(b'\'');
                    i += 1;
                }
            }
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn ident_at(s: &[u8], i: usize) -> (String, usize) {
    let mut j = i;
    while j < s.len() && (s[j].is_ascii_alphanumeric() || s[j] == b'_') {
        j += 1;
    }
    (String::from_utf8_lossy(&s[i..j]).into_owned(), j)
}

fn skip_ws(s: &[u8], mut i: usize) -> usize {
    while i < s.len() && s[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// Parses the path tree after a `crate::`/`super::` at `i`: returns the (first, second) segments
/// of every path it names (a group `{a::x, b}` names several) and the end of the tree.
fn path_tree(s: &[u8], i: usize) -> (Vec<(String, Option<String>)>, usize) {
    let i = skip_ws(s, i);
    if s.get(i) == Some(&b'{') {
        let mut out = Vec::new();
        let mut j = i + 1;
        loop {
            j = skip_ws(s, j);
            match s.get(j) {
                None => return (out, j),
                Some(b'}') => return (out, j + 1),
                Some(b',') => j += 1,
                _ => {
                    let (mut paths, end) = path_tree(s, j);
                    out.append(&mut paths);
                    if end == j {
                        j += 1;
                    } else {
                        j = end;
                    }
                }
            }
        }
    }
    let (first, j) = ident_at(s, i);
    if first.is_empty() {
        return (vec![], i);
    }
    if s[j..].starts_with(b"::") {
        let k = skip_ws(s, j + 2);
        if s.get(k) == Some(&b'{') {
            let (inner, end) = path_tree(s, k);
            let out = if inner.is_empty() {
                vec![(first, None)]
            } else {
                inner
                    .into_iter()
                    .map(|(a, _)| (first.clone(), Some(a)))
                    .collect()
            };
            return (out, end);
        }
        let (second, mut end) = ident_at(s, k);
        // Walk to the end of the path (further segments or a group).
        while s[end..].starts_with(b"::") {
            let k = skip_ws(s, end + 2);
            if s.get(k) == Some(&b'{') {
                end = path_tree(s, k).1;
                break;
            }
            let (seg, e) = ident_at(s, k);
            if seg.is_empty() {
                break;
            }
            end = e;
        }
        let second = (!second.is_empty()).then_some(second);
        return (vec![(first, second)], end);
    }
    (vec![(first, None)], j)
}

/// Every reference from `src` (a file at `path`) to a module of this crate.
fn references(path: &str, src: &str) -> Vec<Reference> {
    let code = code_only(src);
    let s = code.as_bytes();
    let here = place(path);
    let mut out = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let crate_path = s[i..].starts_with(b"crate::");
        let super_path = s[i..].starts_with(b"super::");
        let boundary = i == 0 || !(s[i - 1].is_ascii_alphanumeric() || s[i - 1] == b'_');
        if !(boundary && (crate_path || super_path)) {
            i += 1;
            continue;
        }
        let start = i + 7;
        let (paths, end) = path_tree(s, start);
        let written = String::from_utf8_lossy(&s[i..end])
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        let line = code[..i].matches('\n').count() + 1;
        for (first, second) in paths {
            let resolved = if crate_path {
                if layer_index(&first).is_some() {
                    Some((first, second))
                } else {
                    ROOT_REEXPORTS
                        .iter()
                        .find(|(name, _)| *name == first)
                        .map(|(_, layer)| (layer.to_string(), None))
                }
            } else {
                // `super::` from `layer/x.rs` is the layer; from `layer/mod.rs` the crate root.
                match &here {
                    Some((layer, Some(_))) => Some((layer.clone(), Some(first))),
                    Some((_, None)) if layer_index(&first).is_some() => Some((first, second)),
                    _ => None,
                }
            };
            if let Some((layer, module)) = resolved {
                out.push(Reference {
                    layer,
                    module,
                    written: written.clone(),
                    line,
                });
            }
        }
        i = end.max(i + 1);
    }
    out
}

/// The first cycle of a directed graph, as the list of its nodes.
fn find_cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in edges.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let from = stack.iter().position(|x| x == m).expect("on the stack");
                    return Some(stack[from..].to_vec());
                }
                0 => {
                    if let Some(c) = visit(m, edges, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in edges.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, edges, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

/// What a file of one node imports from another, for a cycle's message.
fn describe_edges(
    cycle: &[String],
    evidence: &BTreeMap<(String, String), Vec<(String, Reference)>>,
) -> String {
    let mut lines = Vec::new();
    for k in 0..cycle.len() {
        let (a, b) = (&cycle[k], &cycle[(k + 1) % cycle.len()]);
        if let Some(ev) = evidence.get(&(a.clone(), b.clone())) {
            let (file, r) = &ev[0];
            lines.push(format!("  {file}:{} uses `{}`", r.line, r.written));
        }
    }
    lines.join("\n")
}

/// Every violation of the rules in the module docs, one message each.
fn violations(sources: &[Source]) -> Vec<String> {
    let mut out = Vec::new();
    let mut top: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut sub: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut evidence: BTreeMap<(String, String), Vec<(String, Reference)>> = BTreeMap::new();
    for f in sources {
        let file = format!("granular-crystal/src/{}", f.path);
        let Some((layer, module)) = place(&f.path) else {
            continue;
        };
        let Some(li) = layer_index(&layer) else {
            out.push(format!(
                "{file}: folder `{layer}` is not a layer of ARCHITECTURE.md ({LAYERS:?})"
            ));
            continue;
        };
        let mut reported = BTreeSet::new();
        for r in references(&f.path, &f.text) {
            let ri = layer_index(&r.layer).expect("resolved to a layer");
            // One message per path as written, however many modules a group names.
            if ri > li && reported.insert((r.line, r.written.clone(), r.layer.clone())) {
                out.push(format!(
                    "{file}:{} imports `{}` from {} (layer {}), above {layer} (layer {}): a layer \
                     imports only from the layers below it (ARCHITECTURE.md)",
                    r.line,
                    r.written,
                    r.layer,
                    ri + 1,
                    li + 1
                ));
            }
            if ri != li {
                top.entry(layer.clone())
                    .or_default()
                    .insert(r.layer.clone());
                evidence
                    .entry((layer.clone(), r.layer.clone()))
                    .or_default()
                    .push((file.clone(), r.clone()));
            } else if let (Some(a), Some(b)) = (&module, &r.module)
                && a != b
            {
                let (na, nb) = (format!("{layer}::{a}"), format!("{layer}::{b}"));
                sub.entry(na.clone()).or_default().insert(nb.clone());
                evidence
                    .entry((na, nb))
                    .or_default()
                    .push((file.clone(), r.clone()));
            }
        }
        let code = code_only(&f.text);
        // `name` as a whole word followed by one of `next` (`::` of a path, `!` of a macro).
        let word = |name: &str, next: &[char]| {
            code.match_indices(name).any(|(i, _)| {
                let before = code[..i].chars().next_back();
                let after = code[i + name.len()..].chars().next();
                !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
                    && after.is_some_and(|c| next.contains(&c))
            })
        };
        let uses = |name: &str| word(name, &[':', ';']);
        if layer == "cli" {
            let lines = f.text.lines().count();
            if lines > CLI_MAX_LINES {
                out.push(format!(
                    "{file}: {lines} lines; a file of the command line has at most {CLI_MAX_LINES} \
                     (move what is not argument handling into the library)"
                ));
            }
            for c in PHYSICS_CRATES {
                if uses(c) {
                    out.push(format!(
                        "{file} uses `{c}`: the command line calls the library, it holds no physics"
                    ));
                }
            }
        }
        if layer != "report" && uses("dem_viz") {
            out.push(format!("{file} uses `dem_viz`: only report/ draws"));
        }
        if li <= 2 {
            for m in ["println!", "eprintln!", "print!", "eprint!"] {
                if word(m.trim_end_matches('!'), &['!']) {
                    out.push(format!(
                        "{file} calls `{m}`: {layer}/ returns records; printing is report/'s"
                    ));
                }
            }
        }
    }
    if let Some(c) = find_cycle(&top) {
        out.push(format!(
            "import cycle among the top-level modules {}:\n{}",
            c.join(" -> "),
            describe_edges(&c, &evidence)
        ));
    }
    if let Some(c) = find_cycle(&sub) {
        out.push(format!(
            "import cycle among the modules {}:\n{}",
            c.join(" -> "),
            describe_edges(&c, &evidence)
        ));
    }
    out
}

fn read_sources(dir: &Path, base: &Path, out: &mut Vec<Source>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            read_sources(&p, base, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p
                .strip_prefix(base)
                .expect("under src")
                .to_string_lossy()
                .replace('\\', "/");
            out.push(Source {
                path: rel,
                text: std::fs::read_to_string(&p).expect("readable source"),
            });
        }
    }
}

/// The real tree keeps every rule.
#[test]
fn the_layers_hold() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut sources = Vec::new();
    read_sources(&src, &src, &mut sources);
    assert!(
        sources.len() > 20,
        "read {} files from {}",
        sources.len(),
        src.display()
    );
    // Every layer is there: a renamed folder must not silently leave the checks.
    for layer in LAYERS {
        assert!(
            sources
                .iter()
                .any(|s| s.path.starts_with(&format!("{layer}/"))),
            "no folder src/{layer}/"
        );
    }
    let found = violations(&sources);
    assert!(
        found.is_empty(),
        "{} violation(s):\n{}",
        found.len(),
        found.join("\n")
    );
}

fn planted(files: &[(&str, &str)]) -> Vec<String> {
    let sources: Vec<Source> = files
        .iter()
        .map(|(p, t)| Source {
            path: p.to_string(),
            text: t.to_string(),
        })
        .collect();
    violations(&sources)
}

/// An upward import is named with both files' places and the names imported, in any of the forms
/// a path can take (plain, grouped, nested group, fully qualified in an expression, `super::`).
#[test]
fn planted_upward_imports_are_caught() {
    for (text, shown) in [
        (
            "use crate::report::figures::{crystal_figures, CONFIGS};\n",
            "crate::report::figures::{crystal_figures, CONFIGS}",
        ),
        (
            "use crate::{model::scene::Scene, study::paper::run_study};\n",
            "study",
        ),
        (
            "fn f() { crate::cli::main_with([\"x\"]); }\n",
            "crate::cli::main_with",
        ),
        (
            "use crate::study::{ensemble::{Ensemble, Job}, paper};\n",
            "crate::study::{ensemble::{Ensemble, Job}, paper}",
        ),
    ] {
        let v = planted(&[("run/extended.rs", text)]);
        assert_eq!(v.len(), 1, "{text}: {v:?}");
        assert!(
            v[0].contains("granular-crystal/src/run/extended.rs:1") && v[0].contains(shown),
            "{text}: {}",
            v[0]
        );
    }
    // `super::` from a layer's mod.rs is the crate root.
    let v = planted(&[("analysis/mod.rs", "use super::run::crystal::CrystalRun;\n")]);
    assert_eq!(v.len(), 1, "{v:?}");
}

/// Imports downward or sideways, and paths inside comments and strings, are not violations.
#[test]
fn planted_legal_code_passes() {
    let v = planted(&[
        (
            "study/paper.rs",
            "//! See [`crate::cli`].\nuse crate::model::scene::Scene;\nuse crate::AppResult;\n\
             fn f() -> &'static str { \"crate::cli::x\" }\nfn g<'a>(c: char) -> bool { c == '{' }\n\
             use super::ensemble::Ensemble;\n",
        ),
        (
            "study/ensemble.rs",
            "use crate::run::crystal::run_crystal;\n",
        ),
    ]);
    assert!(v.is_empty(), "{v:?}");
}

/// A cycle between two modules of one layer is named with both files and what each imports.
#[test]
fn planted_cycle_is_caught() {
    let v = planted(&[
        (
            "study/accuracy.rs",
            "use crate::study::dt_check::HalvingCheck;\n",
        ),
        (
            "study/dt_check.rs",
            "use crate::study::accuracy::{Observed, observe};\n",
        ),
    ]);
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(
        v[0].contains("study::accuracy -> study::dt_check")
            && v[0].contains("granular-crystal/src/study/accuracy.rs:1 uses `crate::study::dt_check::HalvingCheck`")
            && v[0].contains("granular-crystal/src/study/dt_check.rs:1 uses `crate::study::accuracy::{Observed, observe}`"),
        "{}",
        v[0]
    );
}

/// The command line's size and reach, and who draws and prints.
#[test]
fn planted_thick_command_line_and_stray_output_are_caught() {
    let long = "fn f() {}\n".repeat(CLI_MAX_LINES + 1);
    let v = planted(&[
        ("cli/crystal.rs", long.as_str()),
        ("cli/chain.rs", "use dem_core::Simulation;\n"),
        ("study/scaling.rs", "use dem_viz::profile_plot;\n"),
        ("run/crystal.rs", "fn f() { eprintln!(\"warning\"); }\n"),
    ]);
    assert_eq!(v.len(), 4, "{v:?}");
    assert!(v[0].contains("cli/crystal.rs: 301 lines"), "{}", v[0]);
    assert!(v[1].contains("cli/chain.rs uses `dem_core`"), "{}", v[1]);
    assert!(v[2].contains("study/scaling.rs uses `dem_viz`"), "{}", v[2]);
    assert!(
        v[3].contains("run/crystal.rs calls `eprintln!`"),
        "{}",
        v[3]
    );
}
