//! The paper map (`docs/src/paper-map.md`) names, for every equation of the two papers that the
//! code implements, the Rust item that implements it. These tests keep it honest:
//!
//! * every row names a paper (`DRAGON` or `RVM`) and an equation (`(45)`), algorithm or theorem
//!   that occurs in that paper's text (`../shared/papers/*.md`, laid beside the clone);
//! * every item exists: the crate named by its first path segment defines its last segment (a
//!   `fn`, `struct`, `enum`, `trait`, `const`, `static`, `type`, `mod` or an enum variant; for
//!   `Type::item` a `fn`/`const` in a file that also has `impl … Type`, or a variant of
//!   `enum Type`).
//!
//! Module paths between the crate and the item are deliberately not checked, so modules can move
//! inside a crate; an item that moves to another crate must change its first segment in the map.
//! Only std: the crates' sources are walked and read as text.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

/// The map, relative to the repository root.
const MAP: &str = "docs/src/paper-map.md";

/// Crate name (first path segment) → its source directory, relative to the repository root.
const CRATES: [(&str, &str); 6] = [
    ("aerolink_core", "crates/core/src"),
    ("aerolink_analysis", "crates/analysis/src"),
    ("aerolink_sim", "crates/sim/src"),
    ("aerolink_scenarios", "crates/scenarios/src"),
    ("aerolink_ipc", "crates/ipc/src"),
    ("aerolink", "src"),
];

/// Keywords that introduce a named definition.
const DEFINITIONS: [&str; 7] = ["fn", "struct", "enum", "trait", "const", "static", "type"];

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One row of a table of the map.
#[derive(Debug)]
struct Row {
    /// Line number in the map (1-based), for messages.
    line: usize,
    /// First cell, e.g. `DRAGON (45)` or `RVM Theorem 1`.
    label: String,
    /// The backquoted Rust paths of the last cell.
    items: Vec<String>,
}

/// The rows of every table in `markdown` (header and separator rows skipped).
fn parse_rows(markdown: &str) -> Vec<Row> {
    let mut rows = Vec::new();
    let mut in_table = false;
    for (i, line) in markdown.lines().enumerate() {
        let line = line.trim();
        if !line.starts_with('|') {
            in_table = false;
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if !in_table {
            in_table = true; // header row
            continue;
        }
        if cells
            .iter()
            .all(|c| c.chars().all(|ch| ch == '-' || ch == ':'))
        {
            continue; // separator row
        }
        let last = cells.last().copied().unwrap_or("");
        let items = last
            .split('`')
            .skip(1)
            .step_by(2)
            .map(|s| s.trim().to_string())
            .collect();
        rows.push(Row {
            line: i + 1,
            label: cells[0].to_string(),
            items,
        });
    }
    rows
}

/// The text of each paper, by the name a row uses.
struct Papers {
    dragon: String,
    rvm: String,
}

impl Papers {
    /// Reads `../shared/papers/dragon*.md` and `rvm*.md` beside the repository.
    fn load(root: &Path) -> Result<Self, String> {
        let dir = root.join("../shared/papers");
        let entries = fs::read_dir(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let (mut dragon, mut rvm) = (None, None);
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_lowercase();
            if !name.ends_with(".md") {
                continue;
            }
            let text = || fs::read_to_string(entry.path()).map_err(|e| format!("{name}: {e}"));
            if name.starts_with("dragon") {
                dragon = Some(text()?);
            } else if name.starts_with("rvm") {
                rvm = Some(text()?);
            }
        }
        match (dragon, rvm) {
            (Some(dragon), Some(rvm)) => Ok(Self { dragon, rvm }),
            _ => Err(format!("{}: no dragon*.md or rvm*.md", dir.display())),
        }
    }

    /// Checks that `label` names a paper and an equation (`(45)`), `Algorithm N` or `Theorem N`
    /// that occurs in that paper.
    fn check_label(&self, label: &str) -> Result<(), String> {
        let (paper, rest) = label
            .split_once(' ')
            .ok_or_else(|| format!("`{label}`: expected `DRAGON (n)` or `RVM (n)`"))?;
        let text = match paper {
            "DRAGON" => &self.dragon,
            "RVM" => &self.rvm,
            _ => return Err(format!("`{label}`: the paper must be DRAGON or RVM")),
        };
        let rest = rest.trim();
        let number = |s: &str| -> Result<u32, String> {
            s.parse::<u32>()
                .map_err(|_| format!("`{label}`: `{s}` is not an equation number"))
        };
        let found = if let Some(inner) = rest.strip_prefix('(').and_then(|r| r.strip_suffix(')')) {
            let n = number(inner)?;
            text.contains(&format!("({n})")) || text.contains(&format!("\\tag{{{n}}}"))
        } else if let Some(n) = rest.strip_prefix("Algorithm ") {
            text.contains(&format!("Algorithm {}", number(n)?))
        } else if let Some(n) = rest.strip_prefix("Theorem ") {
            text.contains(&format!("Theorem {}", number(n)?))
        } else {
            return Err(format!(
                "`{label}`: expected `{paper} (n)`, `{paper} Algorithm n` or `{paper} Theorem n`"
            ));
        };
        if found {
            Ok(())
        } else {
            Err(format!("`{label}`: not found in the {paper} paper"))
        }
    }
}

/// The Rust sources of the workspace's crates, read once.
struct Sources {
    root: PathBuf,
    /// Source directory → (path, text) of every `.rs` file under it.
    files: HashMap<&'static str, Vec<(PathBuf, String)>>,
}

impl Sources {
    fn new(root: &Path) -> Self {
        Self {
            root: root.to_path_buf(),
            files: HashMap::new(),
        }
    }

    fn crate_files(&mut self, dir: &'static str) -> &[(PathBuf, String)] {
        let root = self.root.join(dir);
        self.files.entry(dir).or_insert_with(|| {
            let mut out = Vec::new();
            collect_rs(&root, &mut out);
            out
        })
    }

    /// Checks that `item` (`crate::…::Name` or `crate::…::Type::name`) is defined in its crate.
    fn check_item(&mut self, item: &str) -> Result<(), String> {
        let segments: Vec<&str> = item.split("::").collect();
        let Some(&(_, dir)) = CRATES.iter().find(|(name, _)| *name == segments[0]) else {
            return Err(format!("`{item}`: unknown crate `{}`", segments[0]));
        };
        if segments.len() < 2 || segments.iter().any(|s| !is_identifier(s)) {
            return Err(format!("`{item}`: not a Rust path `crate::…::item`"));
        }
        let name = segments[segments.len() - 1];
        let owner = (segments.len() >= 3)
            .then(|| segments[segments.len() - 2])
            .filter(|s| s.starts_with(|c: char| c.is_ascii_uppercase()));
        let files = self.crate_files(dir);
        if files.is_empty() {
            return Err(format!("`{item}`: no sources in `{dir}`"));
        }
        // Only files that mention the name can define it.
        let mut files = files.iter().filter(|(_, text)| text.contains(name));
        let found = match owner {
            Some(ty) => files.any(|(_, text)| {
                let code = code_lines(text);
                (has_impl_of(&code, ty)
                    && (defines(&code, "fn", name) || defines(&code, "const", name)))
                    || enum_has_variant(&code, Some(ty), name)
            }),
            None => files.any(|(path, text)| {
                let code = code_lines(text);
                DEFINITIONS.iter().any(|kw| defines(&code, kw, name))
                    || defines(&code, "mod", name)
                    || is_module_file(path, name)
                    || enum_has_variant(&code, None, name)
            }),
        };
        if found {
            Ok(())
        } else {
            Err(format!("`{item}`: no definition of `{name}` in `{dir}`"))
        }
    }
}

fn collect_rs(dir: &Path, out: &mut Vec<(PathBuf, String)>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            collect_rs(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            if let Ok(text) = fs::read_to_string(&path) {
                out.push((path, text));
            }
        }
    }
}

fn is_identifier(s: &str) -> bool {
    !s.is_empty()
        && !s.starts_with(|c: char| c.is_ascii_digit())
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn is_identifier_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Whether `text` does not end inside an identifier (so a word can start after it).
fn word_starts_after(text: &str) -> bool {
    text.chars()
        .next_back()
        .is_none_or(|c| !is_identifier_char(c))
}

/// Whether `text` does not start with an identifier character (so a word ended before it).
fn word_ends_before(text: &str) -> bool {
    text.chars().next().is_none_or(|c| !is_identifier_char(c))
}

/// The lines of `text` without comment lines (`//`, `///`, `//!`), so that doc text that mentions
/// `fn name` does not count as a definition.
fn code_lines(text: &str) -> Vec<&str> {
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect()
}

/// Whether `word` occurs in `line` as a whole word, followed (after spaces) by `next`.
fn word_then(line: &str, word: &str, next: &str) -> bool {
    let mut start = 0;
    while let Some(pos) = line[start..].find(word) {
        let at = start + pos;
        let end = at + word.len();
        if word_starts_after(&line[..at])
            && word_ends_before(&line[end..])
            && line[end..].trim_start().starts_with(next)
        {
            return true;
        }
        start = end;
    }
    false
}

/// Whether some line defines `name` with keyword `kw` (`fn name`, `struct name`, …).
fn defines(code: &[&str], kw: &str, name: &str) -> bool {
    code.iter().any(|line| {
        let mut rest = *line;
        while let Some(pos) = rest.find(kw) {
            let after = &rest[pos + kw.len()..];
            if word_starts_after(&rest[..pos]) && after.starts_with(char::is_whitespace) {
                let after = after.trim_start();
                if after.starts_with(name) && word_ends_before(&after[name.len()..]) {
                    return true;
                }
            }
            rest = &rest[pos + kw.len()..];
        }
        false
    })
}

/// Whether some line is an `impl` block header for type `ty` (`impl<…> Trait for Ty<…>` or
/// `impl<…> Ty<…>`).
fn has_impl_of(code: &[&str], ty: &str) -> bool {
    code.iter().any(|line| {
        let l = line.trim_start();
        (l.starts_with("impl ") || l.starts_with("impl<"))
            && (word_then(l, ty, "<") || word_then(l, ty, "{") || l.trim_end().ends_with(ty))
    })
}

/// Whether `module_file` is `name.rs` or `name/mod.rs`.
fn is_module_file(path: &Path, name: &str) -> bool {
    let stem = path.file_stem().and_then(|s| s.to_str());
    let parent = path
        .parent()
        .and_then(|p| p.file_name())
        .and_then(|s| s.to_str());
    stem == Some(name) || (stem == Some("mod") && parent == Some(name))
}

/// Whether an enum (named `ty`, or any enum for `None`) has a variant `name`.
fn enum_has_variant(code: &[&str], ty: Option<&str>, name: &str) -> bool {
    let mut i = 0;
    while i < code.len() {
        let line = code[i];
        let is_enum = match ty {
            Some(ty) => defines(&code[i..=i], "enum", ty),
            None => word_then(line, "enum", ""),
        };
        if !is_enum {
            i += 1;
            continue;
        }
        // Walk the enum's body by brace depth; variants are the lines at depth 1.
        let mut depth = 0i32;
        let mut opened = false;
        while i < code.len() {
            let l = code[i];
            if opened && depth == 1 {
                let t = l.trim_start();
                if !t.starts_with('#') && t.starts_with(name) && word_ends_before(&t[name.len()..])
                {
                    return true;
                }
            }
            for c in l.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            i += 1;
            if opened && depth <= 0 {
                break;
            }
        }
    }
    false
}

/// All problems of the map at `root`, one message per problem, and the number of rows.
fn map_problems(root: &Path, markdown: &str) -> (Vec<String>, usize) {
    let rows = parse_rows(markdown);
    let mut problems = Vec::new();
    let papers = match Papers::load(root) {
        Ok(p) => Some(p),
        Err(e) => {
            problems.push(format!("papers: {e}"));
            None
        }
    };
    let mut sources = Sources::new(root);
    for row in &rows {
        if let Some(papers) = &papers {
            if let Err(e) = papers.check_label(&row.label) {
                problems.push(format!("{MAP}:{}: {e}", row.line));
            }
        }
        if row.items.is_empty() {
            problems.push(format!("{MAP}:{}: `{}` names no item", row.line, row.label));
        }
        for item in &row.items {
            if let Err(e) = sources.check_item(item) {
                problems.push(format!("{MAP}:{}: {e}", row.line));
            }
        }
    }
    (problems, rows.len())
}

#[test]
fn every_row_of_the_paper_map_names_an_equation_of_its_paper_and_existing_items() {
    let root = repo_root();
    let markdown = fs::read_to_string(root.join(MAP)).expect("docs/src/paper-map.md");
    let (problems, rows) = map_problems(&root, &markdown);
    assert!(
        rows >= 100,
        "only {rows} rows in {MAP}: the table was not found or lost rows"
    );
    assert!(problems.is_empty(), "paper map:\n{}", problems.join("\n"));
}

#[test]
fn the_check_finds_items_that_exist_in_any_module_of_their_crate() {
    let mut sources = Sources::new(&repo_root());
    for item in [
        "aerolink_core::control::FlightController::step", // re-export path, not the module
        "aerolink_core::somewhere_else::FlightController::step", // module paths are not checked
        "aerolink_core::control::allocation::AllocationMethod::Conventional", // enum variant
        "aerolink_core::multilink::DRAGON_QUAD",          // const
        "aerolink_core::beam",                            // module
    ] {
        assert_eq!(sources.check_item(item), Ok(()), "{item}");
    }
}

#[test]
fn a_made_up_item_a_wrong_crate_or_a_wrong_equation_fails_the_check() {
    let root = repo_root();
    let mut sources = Sources::new(&root);
    for item in [
        "aerolink_core::control::NoSuchController",
        "aerolink_core::control::FlightController::no_such_method",
        "aerolink_core::control::allocation::AllocationMethod::NoSuchVariant",
        "aerolink_analysis::control::FlightController::step", // defined in core, not analysis
        "aerolink_nowhere::Thing",
        "aerolink_core",
        "aerolink_core::not a path",
    ] {
        assert!(sources.check_item(item).is_err(), "{item} passed the check");
    }
    let made_up = "| equation | what | implemented by |\n|---|---|---|\n\
                   | DRAGON (45) | made up | `aerolink_core::control::allocation::NoSuchSolver` |\n\
                   | DRAGON (9999) | no such equation | `aerolink_core::control::FlightController::step` |\n\
                   | (45) | no paper | `aerolink_core::control::FlightController::step` |\n\
                   | RVM (10) | no item | — |\n";
    let (problems, rows) = map_problems(&root, made_up);
    assert_eq!(rows, 4);
    assert_eq!(problems.len(), 4, "{problems:#?}");
    assert!(problems[0].contains("NoSuchSolver"), "{problems:#?}");
    assert!(problems[1].contains("DRAGON (9999)"), "{problems:#?}");
    assert!(problems[2].contains("(45)"), "{problems:#?}");
    assert!(problems[3].contains("names no item"), "{problems:#?}");
}
