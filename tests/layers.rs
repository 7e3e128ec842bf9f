//! The layer rule of `src/lib.rs`: a module may use only its own layer and the layers below it
//! (`error`, `format` and `io` are shared by all). Read from every `crate::...` path in `src/` (use lines and inline
//! paths), so the rule stays true as the code grows.

use std::path::{Path, PathBuf};

/// Layers from the bottom up; the binary (`src/main.rs`, `src/cli/`) sits on top of all.
const LAYERS: [&str; 10] = [
    "error", "format", "io", "math", "model", "analysis", "sweep", "paper", "output", "report",
];

fn rank(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| *l == module)
}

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

/// The top-level modules named by `crate::<module>` in `text` (outside comments).
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let tail = &rest[i + 7..];
            let name: String = tail
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.push((n + 1, name));
            rest = tail;
        }
    }
    out
}

#[test]
fn modules_import_only_from_their_layer_and_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut violations = Vec::new();
    let mut checked = 0;
    for file in &files {
        let rel = file.strip_prefix(&src).expect("under src");
        let top = rel
            .components()
            .next()
            .and_then(|c| c.as_os_str().to_str())
            .map(|s| s.trim_end_matches(".rs").to_string())
            .unwrap_or_default();
        let Some(own) = rank(&top) else {
            // lib.rs (re-exports), main.rs and cli/ (the binary, above every layer).
            assert!(
                ["lib", "main", "cli"].contains(&top.as_str()),
                "{} is in no layer: add it to LAYERS or move it",
                rel.display()
            );
            continue;
        };
        let text = std::fs::read_to_string(file).expect("read file");
        for (line, module) in crate_paths(&text) {
            checked += 1;
            match rank(&module) {
                Some(r) if r <= own || ["error", "format", "io"].contains(&module.as_str()) => {}
                Some(_) => violations.push(format!(
                    "{}:{line}: layer `{top}` uses `crate::{module}` from above",
                    rel.display()
                )),
                // Root re-exports (crate::Order, crate::Params ...) belong to the layer that
                // defines them; accept only the documented ones.
                None => assert!(
                    [
                        "Error",
                        "Result",
                        "Order",
                        "SparsePoly",
                        "CharPoly",
                        "Controller",
                        "Params",
                        "Signal",
                        "PAPER"
                    ]
                    .contains(&module.as_str()),
                    "{}:{line}: unknown crate path crate::{module}",
                    rel.display()
                ),
            }
        }
    }
    assert!(
        checked > 100,
        "found only {checked} crate paths: is the scan broken?"
    );
    assert!(
        violations.is_empty(),
        "layer violations:\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_scan_sees_inline_paths_and_ignores_comments() {
    let text =
        "use crate::math::order::Order;\nlet x = crate::report::build(&o); // crate::output\n";
    let names: Vec<String> = crate_paths(text).into_iter().map(|p| p.1).collect();
    assert_eq!(names, ["math", "report"]);
}
