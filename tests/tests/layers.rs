//! The orchestrator's import rules, read from its source: no circle of files importing
//! each other anywhere, the design layers importing one way only (settings, problem,
//! solver, eval, report, drivers), a solver that never sees an FMU, and typed errors
//! across the folders (anyhow only in the binary).
//!
//! A file imports another when it names a path into it (`use crate::a::b::C`,
//! `super::x::y`, or such a path inline); a path to an item re-exported by a `mod.rs`
//! counts as a path to the file that defines the item. Comments and `#[cfg(test)]`
//! modules are left out.

use fmusyn_tests::workspace;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One crate's files: module path (from the crate root) -> source without comments and
/// tests.
struct Crate {
    files: BTreeMap<Vec<String>, (PathBuf, String)>,
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of `file` under the crate's `src`.
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut segs: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    if matches!(segs.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        segs.pop();
    }
    segs
}

/// The code of a file: no line comments, nothing from `#[cfg(test)]` on.
fn code(text: &str) -> String {
    let end = text.find("#[cfg(test)]").unwrap_or(text.len());
    (text[..end].lines())
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Every path of `text` that starts with `crate::` or `super::`, as segments (the
/// branches of a `{...}` use tree each one path).
fn paths(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let starts = |w: &str| bytes[i..].iter().take(w.len()).copied().eq(w.chars());
        let boundary = i == 0 || !is_ident(bytes[i - 1]);
        if boundary && (starts("crate::") || starts("super::")) {
            let (tree, next) = use_tree(&bytes, i);
            out.extend(tree);
            i = next;
        } else {
            i += 1;
        }
    }
    out
}

/// The paths of the use tree (or plain path) at `i`, and where it ends.
fn use_tree(s: &[char], mut i: usize) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    loop {
        let start = i;
        while i < s.len() && is_ident(s[i]) {
            i += 1;
        }
        if i == start {
            break;
        }
        prefix.push(s[start..i].iter().collect::<String>());
        if s.get(i) == Some(&':') && s.get(i + 1) == Some(&':') {
            i += 2;
            if s.get(i) == Some(&'{') {
                // A group: each branch a tree of its own.
                let mut out = Vec::new();
                i += 1;
                loop {
                    while i < s.len() && (s[i].is_whitespace() || s[i] == ',') {
                        i += 1;
                    }
                    if i >= s.len() || s[i] == '}' {
                        return (out, i + 1);
                    }
                    let (branch, next) = use_tree(s, i);
                    let moved = next > i;
                    for b in branch {
                        out.push(prefix.iter().cloned().chain(b).collect());
                    }
                    i = if moved { next } else { i + 1 };
                    // Skip an `as name` or anything up to the next branch.
                    while i < s.len() && s[i] != ',' && s[i] != '}' {
                        i += 1;
                    }
                }
            }
            continue;
        }
        break;
    }
    (vec![prefix], i)
}

impl Crate {
    fn read(src: &Path, files: &[PathBuf]) -> Crate {
        let files = files
            .iter()
            .map(|f| {
                let text = std::fs::read_to_string(f).unwrap();
                (module_path(src, f), (f.clone(), code(&text)))
            })
            .collect();
        Crate { files }
    }

    /// The file under module `module` that defines the public item `name`, if exactly
    /// one does.
    fn defining(&self, module: &[String], name: &str) -> Option<Vec<String>> {
        let kinds = ["struct", "enum", "fn", "trait", "type", "const", "static", "mod"];
        let found: Vec<&Vec<String>> = (self.files.iter())
            .filter(|(m, _)| m.starts_with(module))
            .filter(|(_, (_, text))| {
                text.lines().any(|l| {
                    let l = l.trim_start();
                    let Some(rest) = l.strip_prefix("pub") else {
                        return false;
                    };
                    let rest = match rest.strip_prefix('(') {
                        Some(r) => r.split_once(')').map_or("", |(_, r)| r),
                        None => rest,
                    };
                    let mut words = rest.split_whitespace();
                    let kind = words.next().unwrap_or("");
                    let item = words.next().unwrap_or("");
                    kinds.contains(&kind) && item.split(|c: char| !is_ident(c)).next() == Some(name)
                })
            })
            .map(|(m, _)| m)
            .collect();
        (found.len() == 1).then(|| found[0].clone())
    }

    /// The file a path from module `from` leads to.
    fn target(&self, from: &[String], path: &[String]) -> Option<Vec<String>> {
        let mut full: Vec<String> = Vec::new();
        let mut rest = path;
        match path.first().map(String::as_str) {
            Some("crate") => rest = &path[1..],
            Some("super") => {
                full = from.to_vec();
                while rest.first().map(String::as_str) == Some("super") {
                    full.pop();
                    rest = &rest[1..];
                }
            }
            _ => return None,
        }
        full.extend(rest.iter().cloned());
        let k = (0..=full.len())
            .rev()
            .find(|&k| self.files.contains_key(&full[..k]))?;
        let module = full[..k].to_vec();
        let (file, _) = &self.files[&module];
        let folder_root = file
            .file_name()
            .is_some_and(|n| n == "mod.rs" || n == "lib.rs" || n == "main.rs");
        match full.get(k) {
            Some(name) if folder_root && name != "self" => self.defining(&module, name).or(Some(module)),
            _ => Some(module),
        }
    }

    /// Module -> the modules it imports.
    fn edges(&self) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
        let mut edges = BTreeMap::new();
        for (module, (_, text)) in &self.files {
            let to: BTreeSet<Vec<String>> = paths(text)
                .iter()
                .filter_map(|p| self.target(module, p))
                .filter(|t| t != module)
                .collect();
            edges.insert(module.clone(), to);
        }
        edges
    }
}

/// A circle of imports, if there is one.
fn circle(edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit(
        m: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        marks: &mut BTreeMap<Vec<String>, Mark>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        marks.insert(m.clone(), Mark::Open);
        stack.push(m.clone());
        for n in edges.get(m).into_iter().flatten() {
            match marks.get(n).copied().unwrap_or(Mark::New) {
                Mark::Open => {
                    let at = stack.iter().position(|s| s == n).unwrap();
                    return Some(stack[at..].to_vec());
                }
                Mark::New => {
                    if let Some(c) = visit(n, edges, marks, stack) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        marks.insert(m.clone(), Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    for m in edges.keys() {
        if marks.get(m).copied().unwrap_or(Mark::New) == Mark::New
            && let Some(c) = visit(m, edges, &mut marks, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

fn show(m: &[String]) -> String {
    if m.is_empty() {
        "(root)".into()
    } else {
        m.join("::")
    }
}

/// The library's and the binary's files.
fn crates() -> (Crate, Crate) {
    let src = workspace().join("orchestrator/src");
    let mut all = Vec::new();
    rust_files(&src, &mut all);
    let in_bin = |f: &PathBuf| f.ends_with("main.rs") || f.strip_prefix(&src).unwrap().starts_with("cli");
    let (bin, lib): (Vec<PathBuf>, Vec<PathBuf>) = all.into_iter().partition(in_bin);
    (Crate::read(&src, &lib), Crate::read(&src, &bin))
}

#[test]
fn no_file_imports_itself_round_a_circle() {
    let (lib, bin) = crates();
    assert!(lib.files.len() > 50 && bin.files.len() > 5, "the files are read");
    for (name, c) in [("library", &lib), ("binary", &bin)] {
        let edges = c.edges();
        assert!(edges.values().map(BTreeSet::len).sum::<usize>() > 50 || name == "binary");
        if let Some(circle) = circle(&edges) {
            let names: Vec<String> = circle.iter().map(|m| show(m)).collect();
            panic!(
                "the {name} imports round a circle: {} -> back",
                names.join(" -> ")
            );
        }
    }
}

#[test]
fn design_layers_import_one_way() {
    let (lib, _) = crates();
    // A layer may import the layers before it.
    let rank = |m: &[String]| -> Option<usize> {
        if m.first().map(String::as_str) != Some("design") {
            return None;
        }
        Some(match m.get(1).map(String::as_str) {
            Some("settings") => 0,
            Some("problem") => 1,
            Some("solver") => 2,
            Some("eval") => 3,
            Some("report") => 4,
            Some("drivers") => 5,
            _ => 6,
        })
    };
    let mut checked = 0;
    for (from, to) in lib.edges() {
        for t in to {
            let (a, b) = (rank(&from), rank(&t));
            let same_folder = from.get(1) == t.get(1);
            match (a, b) {
                (None, Some(_)) => panic!("{} (outside design) imports {}", show(&from), show(&t)),
                (Some(a), Some(b)) if !same_folder => {
                    assert!(
                        b < a,
                        "{} imports {}, a layer at or after its own",
                        show(&from),
                        show(&t)
                    );
                    checked += 1;
                }
                _ => {}
            }
        }
    }
    assert!(checked > 20, "only {checked} imports between layers were found");
}

#[test]
fn the_solver_never_sees_an_fmu() {
    let (lib, _) = crates();
    let mut seen = 0;
    for (from, to) in lib.edges() {
        if !from.starts_with(&["design".to_string(), "solver".to_string()]) {
            continue;
        }
        seen += 1;
        for t in &to {
            let allowed = ["settings", "problem", "solver"]
                .iter()
                .any(|l| t.get(1).map(String::as_str) == Some(l));
            assert!(
                t.first().map(String::as_str) == Some("design") && allowed,
                "{} imports {}",
                show(&from),
                show(t)
            );
        }
        let (file, text) = &lib.files[&from];
        for word in ["Evaluator", "Fmu", "Instance", "Trajectory", "simulate"] {
            assert!(
                !text.split(|c: char| !is_ident(c)).any(|w| w == word),
                "{} names {word}",
                file.display()
            );
        }
    }
    assert!(seen >= 6, "the solver's files are found");
}

/// The signatures of a file's `pub fn`s (not `pub(super)` or `pub(crate)`), each up to
/// its body or `;`, on one line.
fn public_signatures(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("pub fn ") {
        let tail = &rest[i..];
        let end = tail.find(['{', ';']).unwrap_or(tail.len());
        out.push(tail[..end].split_whitespace().collect::<Vec<_>>().join(" "));
        rest = &tail[end..];
    }
    out
}

/// Whether a signature returns a `Result` whose error is a bare `String`.
fn returns_string_error(signature: &str) -> bool {
    signature
        .split("-> ")
        .nth(1)
        .is_some_and(|ret| ret.trim().starts_with("Result<") && ret.trim().ends_with(", String>"))
}

#[test]
fn errors_cross_the_folders_typed() {
    let (lib, bin) = crates();
    let mut checked = 0;
    for (module, (file, text)) in &lib.files {
        assert!(
            !text.split(|c: char| !is_ident(c)).any(|w| w == "anyhow"),
            "{} names anyhow, which only the binary uses",
            file.display()
        );
        if !matches!(module.first().map(String::as_str), Some("design" | "norms")) {
            continue;
        }
        for signature in public_signatures(text) {
            checked += 1;
            assert!(
                !returns_string_error(&signature),
                "{}: `{signature}` crosses its folder with a String error",
                file.display()
            );
        }
    }
    assert!(checked > 100, "only {checked} public functions were found");
    let cli: usize = (bin.files.values())
        .filter(|(_, text)| text.contains("anyhow"))
        .count();
    assert!(cli > 0, "the binary's files are read");
    assert!(returns_string_error(
        "pub fn f(x: u8) -> Result<Vec<(u8, u8)>, String>"
    ));
    assert!(!returns_string_error("pub fn f() -> Result<String, EvalError>"));
}

#[test]
fn the_reader_finds_circles_and_grouped_paths() {
    let parsed = paths("use crate::a::{b::C, d::{E, F as G}, self};\nlet x = super::h::i(1);");
    let flat: Vec<String> = parsed.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        flat,
        [
            "crate::a::b::C",
            "crate::a::d::E",
            "crate::a::d::F",
            "crate::a::self",
            "super::h::i"
        ]
    );
    let e = |a: &str, b: &[&str]| {
        (
            vec![a.to_string()],
            b.iter().map(|s| vec![s.to_string()]).collect::<BTreeSet<_>>(),
        )
    };
    let looped: BTreeMap<_, _> = [e("a", &["b"]), e("b", &["c"]), e("c", &["a"])].into();
    assert_eq!(circle(&looped).map(|c| c.len()), Some(3));
    let straight: BTreeMap<_, _> = [e("a", &["b", "c"]), e("b", &["c"]), e("c", &[])].into();
    assert_eq!(circle(&straight), None);
}
