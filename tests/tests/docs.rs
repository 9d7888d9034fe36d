//! The documentation against the code: the tutorial's commands run verbatim and design
//! the tank, every `fmusyn` command shown in a code block of the README or `docs/`
//! parses, and every relative link points at a file that exists.

use fmusyn_tests::{fmusyn_binary, json, workspace};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The README and every page of `docs/`.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![workspace().join("README.md"), workspace().join("ARCHITECTURE.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(workspace().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

/// The code blocks of a Markdown text with their language tag, lines with a trailing
/// backslash joined to the next.
fn code_blocks(text: &str) -> Vec<(String, Vec<String>)> {
    let mut blocks = Vec::new();
    let mut current: Option<(String, Vec<String>)> = None;
    for line in text.lines() {
        if let Some(tag) = line.trim_start().strip_prefix("```") {
            match current.take() {
                Some(block) => blocks.push(block),
                None => current = Some((tag.trim().to_owned(), Vec::new())),
            }
            continue;
        }
        if let Some((_, lines)) = current.as_mut() {
            match lines.last_mut() {
                Some(last) if last.ends_with('\\') => {
                    last.pop();
                    last.push_str(line.trim_start());
                }
                _ => lines.push(line.to_owned()),
            }
        }
    }
    blocks
}

/// A shell with `fmusyn` (the binary the tests built) first on its `PATH`, in `dir`.
fn shell(dir: &Path, line: &str) -> std::process::Output {
    let bin = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(fmusyn_binary(), bin.path().join("fmusyn")).unwrap();
    let path = format!(
        "{}:{}",
        bin.path().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new("bash")
        .args(["-c", line])
        .current_dir(dir)
        .env("PATH", path)
        .output()
        .unwrap()
}

/// Copies the folder `from` into `to`, recursively.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &target);
        } else if e.file_name() != "Tank.fmu" {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

#[test]
fn the_tutorial_runs_verbatim_and_designs_the_tank() {
    let text = std::fs::read_to_string(workspace().join("docs/tutorial.md")).unwrap();
    let blocks = code_blocks(&text);
    // The problem file shown is the one in examples/, past its header comment.
    let shown = blocks
        .iter()
        .find(|(tag, _)| tag == "toml")
        .expect("the tutorial shows the problem file");
    let file = std::fs::read_to_string(workspace().join("examples/tank/level.toml")).unwrap();
    let body: Vec<&str> = file
        .lines()
        .skip_while(|l| l.starts_with('#') || l.is_empty())
        .collect();
    assert_eq!(shown.1, body, "docs/tutorial.md shows examples/tank/level.toml");
    // A fresh root with what the commands read: the example and the C frame it includes.
    let root = tempfile::tempdir().unwrap();
    copy_tree(&workspace().join("examples"), &root.path().join("examples"));
    copy_tree(&workspace().join("tests/c"), &root.path().join("tests/c"));
    let commands: Vec<&String> = (blocks.iter())
        .filter(|(tag, _)| tag == "sh")
        .flat_map(|(_, lines)| lines)
        .filter(|l| !l.trim().is_empty())
        .collect();
    assert!(commands.len() >= 6, "{commands:?}");
    for line in commands {
        let o = shell(root.path(), line);
        assert!(
            o.status.success(),
            "`{line}` failed: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let r = json(&root.path().join("out/tank/design/result.json"));
    assert_eq!(r["status"], "solved", "{r}");
    assert_eq!(r["max_violation"].as_f64(), Some(0.0));
    for file in [
        "open.csv",
        "open.svg",
        "design/scenario_fill.svg",
        "design/history.csv",
    ] {
        assert!(root.path().join("out/tank").join(file).is_file(), "{file}");
    }
}

#[test]
fn every_fmusyn_command_in_the_docs_parses() {
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for (tag, lines) in code_blocks(&text) {
            if !(tag.is_empty() || tag == "sh" || tag == "bash" || tag == "console") {
                continue;
            }
            for line in lines {
                let command = line.split(" #").next().unwrap().trim();
                let Some(at) = command.find("fmusyn ") else {
                    continue;
                };
                if !command[..at].split_whitespace().all(|w| w.contains('=')) {
                    continue;
                }
                // `[...]` marks optional parts in the synopses: each is checked on its own.
                let mut required = String::new();
                let mut optional = Vec::new();
                let mut depth = 0;
                for c in command.chars() {
                    match c {
                        '[' => {
                            depth += 1;
                            optional.push(String::new());
                        }
                        ']' => depth -= 1,
                        _ if depth > 0 => optional.last_mut().unwrap().push(c),
                        _ => required.push(c),
                    }
                }
                let mut variants = vec![required.clone()];
                for o in &optional {
                    for alternative in o.split('|') {
                        variants.push(format!("{required} {}", alternative.trim()));
                    }
                }
                // Placeholders in capitals (`--threads N`) stand for a number here.
                let placeholder =
                    |w: &str| !w.is_empty() && w.len() <= 8 && w.chars().all(|c| c.is_ascii_uppercase());
                let variants = variants.into_iter().map(|v| {
                    (v.split(' '))
                        .map(|w| if placeholder(w) { "1" } else { w })
                        .collect::<Vec<_>>()
                        .join(" ")
                });
                for v in variants {
                    let o = shell(&workspace(), &format!("{v} --help"));
                    assert!(
                        o.status.success(),
                        "{}: `{v}` does not parse: {}",
                        page.display(),
                        String::from_utf8_lossy(&o.stderr)
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 10, "{checked} commands checked");
}

#[test]
fn every_subcommand_help_names_the_docs_pages_to_read_next() {
    for sub in [
        "",
        "info",
        "simulate",
        "linearize",
        "design",
        "sweep",
        "check",
        "plot",
    ] {
        let o = shell(&workspace(), &format!("fmusyn {sub} --help"));
        let help = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{sub}: {help}");
        let named: Vec<&str> = (help.split_whitespace())
            .filter_map(|w| {
                w.trim_matches(|c: char| !(c.is_alphanumeric() || "/._-".contains(c)))
                    .strip_prefix("docs/")
            })
            .filter(|page| page.ends_with(".md"))
            .collect();
        assert!(
            !named.is_empty() || sub.is_empty(),
            "{sub}: no docs page in {help}"
        );
        for page in named {
            assert!(
                workspace().join("docs").join(page).is_file(),
                "{sub}: docs/{page}"
            );
        }
    }
}

#[test]
fn every_relative_link_points_at_a_file() {
    let link = |text: &str| -> Vec<String> {
        let mut out = Vec::new();
        let mut rest = text;
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            if let Some(end) = rest.find(')') {
                out.push(rest[..end].to_owned());
                rest = &rest[end..];
            }
        }
        out
    };
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for target in link(&text) {
            if target.contains("://") || target.starts_with('#') || target.starts_with("mailto:") {
                continue;
            }
            let file = target.split('#').next().unwrap();
            let path = page.parent().unwrap().join(file);
            assert!(
                path.exists(),
                "{}: the link {target} points at nothing",
                page.display()
            );
            checked += 1;
        }
    }
    assert!(checked >= 15, "{checked} links checked");
}
