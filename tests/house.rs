//! The house kept: in `src/`, no function over [`MAX_FN`] lines, no file over [`MAX_FILE`] lines
//! without its tests, and no import circle between the files of one folder (a file naming a
//! sibling through `super::` or its full `crate::` path is an edge; `mod.rs` is the folder
//! itself, not a sibling). Braces are matched on the text with strings and comments stripped:
//! a guide that keeps rooms readable, like `rust_sizes.py`, not a parser.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Longest function (lines, signature to closing brace).
const MAX_FN: usize = 130;
/// Longest file without its `#[cfg(test)]` module.
const MAX_FILE: usize = 850;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read src") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// A line without its string and char literals and its `//` comment.
fn strip(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' => {
                while let Some(d) = chars.next() {
                    if d == '\\' {
                        chars.next();
                    } else if d == '"' {
                        break;
                    }
                }
                out.push_str("\"\"");
            }
            '\'' => {
                // A char literal ('x', '\n', '{'), not a lifetime ('a).
                let rest: String = chars.clone().take(3).collect();
                let lit = rest.starts_with('\\') || rest.chars().nth(1) == Some('\'');
                if lit {
                    for d in chars.by_ref() {
                        if d == '\'' {
                            break;
                        }
                    }
                    out.push_str("''");
                } else {
                    out.push(c);
                }
            }
            '/' if chars.peek() == Some(&'/') => break,
            _ => out.push(c),
        }
    }
    out
}

/// The lines before the test module.
fn code_lines(text: &str) -> Vec<&str> {
    let lines: Vec<&str> = text.lines().collect();
    let end = lines
        .iter()
        .position(|l| l.trim_start().starts_with("#[cfg(test)]"))
        .unwrap_or(lines.len());
    lines[..end].to_vec()
}

/// `(name, first line, length)` of every function with a body.
fn functions(lines: &[&str]) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let s = strip(line);
        let t = s.trim_start();
        let t = t
            .strip_prefix("pub(crate) ")
            .or_else(|| t.strip_prefix("pub(super) "))
            .or_else(|| t.strip_prefix("pub "))
            .unwrap_or(t);
        let t = t.strip_prefix("const ").unwrap_or(t);
        let Some(rest) = t.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let (mut depth, mut started) = (0i64, false);
        for (j, l) in lines.iter().enumerate().skip(i) {
            let s = strip(l);
            if !started && s.contains(';') && !s.contains('{') {
                break;
            }
            depth += s.matches('{').count() as i64 - s.matches('}').count() as i64;
            started |= s.contains('{');
            if started && depth <= 0 {
                out.push((name.clone(), i + 1, j - i + 1));
                break;
            }
        }
    }
    out
}

#[test]
fn no_function_or_file_outgrows_a_reading() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut too_big = Vec::new();
    let mut counted = 0;
    for file in &files {
        let text = std::fs::read_to_string(file).expect("read");
        let lines = code_lines(&text);
        let rel = file.strip_prefix(&src).unwrap().display().to_string();
        if lines.len() > MAX_FILE {
            too_big.push(format!(
                "file {rel}: {} lines without its tests",
                lines.len()
            ));
        }
        for (name, line, n) in functions(&lines) {
            counted += 1;
            if n > MAX_FN {
                too_big.push(format!("function {name} ({rel}:{line}): {n} lines"));
            }
        }
    }
    assert!(
        counted > 500,
        "only {counted} functions found: the scan is broken"
    );
    assert!(too_big.is_empty(), "{too_big:#?}");
}

#[test]
fn the_scan_measures_functions() {
    let text = "fn a() {\n    let s = \"}}\";\n    if x { y('{') }\n}\nfn b();\npub fn c<'a>(x: &'a str) {\n}\n";
    let f = functions(&code_lines(text));
    assert_eq!(
        f,
        vec![("a".to_string(), 1, 4), ("c".to_string(), 6, 2)],
        "{f:?}"
    );
}

/// The sibling modules `text` (a file in the folder whose modules are `siblings`, with
/// `crate::` path `folder`) names.
fn sibling_uses(text: &str, folder: &str, siblings: &BTreeSet<String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let code: String = code_lines(text).iter().map(|l| strip(l) + "\n").collect();
    let mut prefixes = vec!["super::".to_string()];
    if !folder.is_empty() {
        prefixes.push(format!("crate::{folder}::"));
    }
    for prefix in &prefixes {
        let mut rest = code.as_str();
        while let Some(i) = rest.find(prefix.as_str()) {
            let tail = &rest[i + prefix.len()..];
            let names: Vec<String> = if let Some(group) = tail.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                group[..end]
                    .split(',')
                    .map(|s| s.trim().split("::").next().unwrap_or("").to_string())
                    .collect()
            } else {
                vec![tail
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect()]
            };
            for n in names {
                if siblings.contains(&n) {
                    out.insert(n);
                }
            }
            rest = tail;
        }
    }
    out
}

#[test]
fn no_import_circle_between_the_files_of_a_folder() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut folders: BTreeMap<PathBuf, Vec<PathBuf>> = BTreeMap::new();
    for f in files {
        folders
            .entry(f.parent().unwrap().to_path_buf())
            .or_default()
            .push(f);
    }
    let mut circles = Vec::new();
    let mut edges_seen = 0;
    for (dir, files) in &folders {
        let module = |f: &PathBuf| f.file_stem().unwrap().to_str().unwrap().to_string();
        let siblings: BTreeSet<String> = files
            .iter()
            .map(module)
            .filter(|m| m != "mod" && m != "lib" && m != "main")
            .collect();
        let folder = dir
            .strip_prefix(&src)
            .unwrap()
            .components()
            .map(|c| c.as_os_str().to_str().unwrap().to_string())
            .collect::<Vec<_>>()
            .join("::");
        let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for f in files {
            let m = module(f);
            if !siblings.contains(&m) {
                continue;
            }
            let text = std::fs::read_to_string(f).unwrap();
            let mut uses = sibling_uses(&text, &folder, &siblings);
            uses.remove(&m);
            edges_seen += uses.len();
            graph.insert(m, uses);
        }
        for (a, uses) in &graph {
            for b in uses {
                if a < b && graph.get(b).is_some_and(|u| u.contains(a)) {
                    circles.push(format!("{}: {a} <-> {b}", dir.display()));
                }
            }
        }
        // Longer circles: a path back to the start.
        for start in graph.keys() {
            let mut stack: Vec<&String> = graph[start].iter().collect();
            let mut seen = BTreeSet::new();
            while let Some(n) = stack.pop() {
                if n == start {
                    circles.push(format!("{}: a circle through {start}", dir.display()));
                    break;
                }
                if seen.insert(n) {
                    stack.extend(graph.get(n).into_iter().flatten());
                }
            }
        }
    }
    assert!(
        edges_seen > 20,
        "only {edges_seen} sibling uses found: the scan is broken"
    );
    circles.sort();
    circles.dedup();
    assert!(circles.is_empty(), "{circles:#?}");
}
