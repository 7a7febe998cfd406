//! The size rules of docs/architecture.md (issue 31), checked rather than remembered: no Rust
//! file in the workspace (sources and tests) over 600 lines, and no function over 80 lines
//! unless the comment block right above it (doc comment, comments, attributes) has a line
//! giving the reason, starting `Long:`. A function's length runs from its `fn` line to the
//! closing brace at the `fn` line's indentation, as `cargo fmt` lays code out. A `#[test]`
//! function is exempt from the function rule (not the file rule): it reads as one scenario,
//! set-up, action and checks, and its helpers (which are not exempt) carry what repeats.

use std::path::{Path, PathBuf};

const MAX_FILE_LINES: usize = 600;
const MAX_FN_LINES: usize = 80;

/// Every `.rs` file under the workspace's source and test folders.
fn rust_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    let mut stack: Vec<PathBuf> = [
        "src",
        "tests",
        "cli/src",
        "cli/tests",
        "sim/src",
        "sim/tests",
    ]
    .iter()
    .map(|d| root.join(d))
    .collect();
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// The function name when `line` starts a function with a body (not a trait's declaration).
fn fn_name(line: &str) -> Option<&str> {
    let mut rest = line.trim_start();
    for prefix in [
        "pub(crate) ",
        "pub(super) ",
        "pub ",
        "const ",
        "async ",
        "unsafe ",
    ] {
        rest = rest.strip_prefix(prefix).unwrap_or(rest);
    }
    let rest = rest.strip_prefix("fn ")?;
    if line.trim_end().ends_with(';') {
        return None;
    }
    let end = rest
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    Some(&rest[..end])
}

/// Whether the comment and attribute lines right above line `at` give a `Long:` reason or
/// mark a test.
fn has_reason(lines: &[&str], at: usize) -> bool {
    lines[..at]
        .iter()
        .rev()
        .map(|l| l.trim_start())
        .take_while(|l| l.starts_with("//") || l.starts_with("#["))
        .any(|l| l.trim_start_matches('/').trim_start().starts_with("Long:") || l == "#[test]")
}

/// (lines, name, first line) of every function over the limit without a reason in `text`.
fn long_functions(text: &str) -> Vec<(usize, String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(name) = fn_name(line) else { continue };
        let indent = &line[..line.len() - line.trim_start().len()];
        let close = format!("{indent}}}");
        let Some(end) = lines[i + 1..].iter().position(|l| *l == close) else {
            continue;
        };
        let len = end + 2;
        if len > MAX_FN_LINES && !has_reason(&lines, i) {
            out.push((len, name.to_string(), i + 1));
        }
    }
    out
}

#[test]
fn the_checker_sees_a_long_function_and_its_reason() {
    let body = "    let x = 1;\n".repeat(MAX_FN_LINES);
    let bare = format!("/// Does it.\npub(crate) fn big() {{\n{body}}}\n");
    assert_eq!(
        long_functions(&bare),
        vec![(MAX_FN_LINES + 2, "big".into(), 2)]
    );
    let reasoned =
        format!("/// Does it.\n///\n/// Long: one table, row by row.\n#[inline]\n{bare}");
    assert!(long_functions(&reasoned).is_empty());
    let nested = format!("impl A {{\n    fn small() {{\n    }}\n{bare}}}\n");
    assert_eq!(long_functions(&nested).len(), 1);
    assert!(long_functions("trait T {\n    fn f(&self);\n}\n").is_empty());
    assert!(long_functions(&format!("#[test]\n{bare}")).is_empty());
}

#[test]
fn no_file_over_600_lines_and_no_long_function_without_its_reason() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut broken = Vec::new();
    for path in rust_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        let rel = path.strip_prefix(root).unwrap().display().to_string();
        let n = text.lines().count();
        if n > MAX_FILE_LINES {
            broken.push(format!("{rel}: {n} lines (at most {MAX_FILE_LINES})"));
        }
        for (len, name, line) in long_functions(&text) {
            broken.push(format!(
                "{rel}:{line}: fn {name} is {len} lines (at most {MAX_FN_LINES} without a \
                 `Long:` reason in its doc comment)"
            ));
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}
