//! The documentation cannot drift from the code: the variable tables of docs/fmus.md are the
//! models' tables, every relative link of README.md and docs/ names an existing file and heading,
//! every subcommand's help names an existing page, README.md starts with the two commands and
//! stays short, and the figures stay small. (The runnable blocks of the pages are run by
//! tests/python/test_docs.py.)

use std::path::{Path, PathBuf};
use std::process::Command;
use uvlm_fmu::fmi::doc_tables::update_variable_tables;
use uvlm_fmu::models::REGISTRY;

const EXE: &str = env!("CARGO_BIN_EXE_uvlm-fmu");
const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// Pages that other work is writing and README.md already links to; a link to one of them may
/// point at nothing until it lands.
const PLANNED_PAGES: &[&str] = &["docs/hardening.md", "docs/campaigns.md"];

/// README.md and every page under docs/.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![Path::new(REPO).join("README.md")];
    for entry in std::fs::read_dir(Path::new(REPO).join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            pages.push(path);
        }
    }
    pages.sort();
    pages
}

/// The targets of the markdown links and images `](target)` of `text`, as (file, anchor); the
/// file is empty for a link within the page.
fn link_targets(text: &str) -> Vec<(&str, Option<&str>)> {
    text.split("](")
        .skip(1)
        .filter_map(|rest| rest.split(')').next())
        .filter(|target| !target.is_empty() && !target.contains("://"))
        .map(|target| match target.split_once('#') {
            Some((file, anchor)) => (file, Some(anchor)),
            None => (target, None),
        })
        .collect()
}

/// The anchors GitHub gives the headings of a markdown page: lower case, spaces to hyphens,
/// punctuation other than `-` and `_` dropped.
fn anchors(text: &str) -> Vec<String> {
    text.lines()
        .filter(|line| line.starts_with('#'))
        .map(|line| {
            line.trim_start_matches('#')
                .trim()
                .to_lowercase()
                .chars()
                .filter_map(|c| match c {
                    ' ' => Some('-'),
                    c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
                    _ => None,
                })
                .collect()
        })
        .collect()
}

#[test]
fn fmus_page_tables_are_the_models_tables() {
    let path = Path::new(REPO).join("docs/fmus.md");
    let page = std::fs::read_to_string(&path).unwrap();
    let generated = update_variable_tables(&page, "docs/fmus.md", REGISTRY).unwrap();
    if generated != page {
        let line = page
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .map_or(page.lines().count().min(generated.lines().count()), |i| i);
        panic!(
            "docs/fmus.md differs from the models' variable tables from line {} on (page: {:?}, \
             model: {:?}); regenerate it with `cargo run --release -- package --out fmu \
             --write-variable-tables docs/fmus.md`",
            line + 1,
            page.lines().nth(line).unwrap_or("<end>"),
            generated.lines().nth(line).unwrap_or("<end>"),
        );
    }
}

#[test]
fn relative_links_name_existing_files_and_headings() {
    let repo = Path::new(REPO);
    let mut broken = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let folder = page.parent().unwrap();
        for (file, anchor) in link_targets(&text) {
            let resolved = if file.is_empty() {
                page.clone()
            } else {
                folder.join(file)
            };
            if !resolved.exists() {
                let from_repo = resolved.strip_prefix(repo).unwrap_or(&resolved);
                if !PLANNED_PAGES.iter().any(|p| Path::new(p) == from_repo) {
                    broken.push(format!("{}: {file}", page.display()));
                }
                continue;
            }
            if let Some(anchor) = anchor {
                let target = std::fs::read_to_string(&resolved).unwrap_or_default();
                if !anchors(&target).iter().any(|a| a == anchor) {
                    broken.push(format!(
                        "{}: {file}#{anchor} has no such heading",
                        page.display()
                    ));
                }
            }
        }
    }
    assert!(
        broken.is_empty(),
        "links to missing files or headings:\n{}",
        broken.join("\n")
    );
}

#[test]
fn every_subcommand_help_names_an_existing_page() {
    let help = |args: &[&str]| {
        let out = Command::new(EXE).args(args).arg("--help").output().unwrap();
        assert!(out.status.success(), "{args:?} --help failed");
        String::from_utf8(out.stdout).unwrap()
    };
    let top = help(&[]);
    let subcommands = [
        "package", "modes", "simulate", "flutter", "static", "validate", "bench",
    ];
    for sub in subcommands {
        assert!(
            top.contains(sub),
            "`uvlm-fmu --help` does not list {sub}:\n{top}"
        );
        let text = help(&[sub]);
        let first = text.lines().next().unwrap_or_default();
        let page = first
            .split(|c: char| c == '(' || c == ')' || c.is_whitespace())
            .find(|w| w.starts_with("docs/") && w.ends_with(".md"))
            .unwrap_or_else(|| panic!("`uvlm-fmu {sub} --help` names no docs/ page: {first}"));
        assert!(
            Path::new(REPO).join(page).is_file(),
            "`uvlm-fmu {sub} --help` names {page}, which does not exist"
        );
    }
}

#[test]
fn readme_starts_with_the_two_commands_and_stays_short() {
    let readme = std::fs::read_to_string(Path::new(REPO).join("README.md")).unwrap();
    let first_block = readme
        .split("```sh\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .unwrap_or_default();
    assert_eq!(
        first_block,
        "cargo run --release          # the built-in default case\n\
         scripts/test-all             # every test (installs its Python venv in .venv by itself)\n",
        "README.md's first block must be the two commands"
    );
    let lines = readme.lines().count();
    assert!(
        lines <= 200,
        "README.md has {lines} lines; move detail into docs/"
    );
}

#[test]
fn figures_stay_small() {
    const LIMIT_BYTES: u64 = 150 * 1024;
    for entry in std::fs::read_dir(Path::new(REPO).join("docs/figures")).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::metadata(&path).unwrap().len();
        assert!(
            bytes <= LIMIT_BYTES,
            "{} is {bytes} bytes, over {LIMIT_BYTES}; quantize it with \
             `pngquant --quality=70-95 --speed 1 --strip` (docs/architecture.md)",
            path.display()
        );
    }
}
