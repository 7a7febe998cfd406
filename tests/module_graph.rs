//! The module graph has no cycle (issue 31): for each package's `src/`, an edge from file A to
//! file B when A names a path into B (`use crate::…`, `super::…`, `self::…`, or such a path in
//! code), at two levels: files, and the top-level modules they belong to. A file naming its own
//! ancestor (a child using its parent's items) is no edge: that is how Rust nests modules. Test
//! modules (`tests.rs`, `*_tests.rs`, `#[cfg(test)] mod … { … }` at a file's end) are left out.
//! Comments are skipped, so intra-doc links are no edge.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

/// Every `.rs` file under `root`, by module path (`a/mod.rs` and `a.rs` are module `a`).
fn modules(root: &Path) -> BTreeMap<Module, PathBuf> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(root).unwrap().with_extension("");
                let mut m: Module = rel.iter().map(|s| s.to_string_lossy().into()).collect();
                if matches!(m.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                    m.pop();
                }
                out.insert(m, path);
            }
        }
    }
    out
}

/// The code of a file without comments and without a trailing `#[cfg(test)] mod`.
fn code_of(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = match text.find("#[cfg(test)]\nmod ") {
        Some(i) => &text[..i],
        None => &text,
    };
    without_comments(text)
}

/// `text` with everything from `//` to the end of each line removed.
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `a::{b::{c, d}, e}` → `a::b::c`, `a::b::d`, `a::e`.
fn flatten(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let (Some(open), Some(close)) = (tree.find('{'), tree.rfind('}')) else {
        return vec![tree.to_string()];
    };
    let (prefix, body) = (&tree[..open], &tree[open + 1..close.max(open + 1)]);
    let (mut parts, mut depth, mut current) = (Vec::new(), 0, String::new());
    for ch in body.chars() {
        match ch {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        if ch == ',' && depth == 0 {
            parts.push(std::mem::take(&mut current));
        } else {
            current.push(ch);
        }
    }
    parts.push(current);
    parts
        .iter()
        .filter(|p| !p.trim().is_empty())
        .flat_map(|p| flatten(p).into_iter().map(|x| format!("{prefix}{x}")))
        .collect()
}

/// The paths a file names: its `use` trees flattened and every `crate::`/`super::`/`self::`
/// path in its code.
fn named_paths(code: &str) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    // `use` items start a line (after `pub`, `pub(crate)`, …); one may span lines up to its `;`.
    let mut lines = code.lines();
    while let Some(line) = lines.next() {
        let item = line.trim_start();
        let item = match item.strip_prefix("pub") {
            Some(rest) if rest.starts_with(' ') || rest.starts_with('(') => {
                rest.split_once(' ').map_or("", |(_, r)| r).trim_start()
            }
            _ => item,
        };
        let Some(tree) = item.strip_prefix("use ") else {
            continue;
        };
        let mut tree = tree.to_string();
        while !tree.contains(';') {
            match lines.next() {
                Some(more) => tree += more,
                None => break,
            }
        }
        let tree = tree.split(';').next().unwrap_or_default();
        paths.extend(flatten(tree));
    }
    let bytes = code.as_bytes();
    for head in ["crate::", "super::", "self::"] {
        for (i, _) in code.match_indices(head) {
            if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_') {
                continue;
            }
            let end = code[i..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map_or(code.len(), |e| i + e);
            paths.push(code[i..end].to_string());
        }
    }
    paths
        .iter()
        .map(|p| {
            p.split("::")
                .map(|s| s.split(" as ").next().unwrap().trim().to_string())
                .filter(|s| !s.is_empty())
                .collect()
        })
        .collect()
}

/// Edges between files (`depth` 0) or between the top-level modules of `depth` segments.
fn graph(root: &Path, depth: usize) -> BTreeMap<Module, BTreeSet<Module>> {
    let mods = modules(root);
    let cut = |m: &Module| -> Module {
        if depth == 0 {
            m.clone()
        } else {
            m.iter().take(depth).cloned().collect()
        }
    };
    let resolve = |path: &[String]| -> Option<Module> {
        (0..=path.len())
            .rev()
            .map(|n| path[..n].to_vec())
            .find(|m| mods.contains_key(m))
    };
    let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (m, file) in &mods {
        let name = m.last().map(String::as_str).unwrap_or("");
        if name == "tests" || name.ends_with("_tests") {
            continue;
        }
        let from = cut(m);
        let entry = edges.entry(from.clone()).or_default();
        for p in named_paths(&code_of(file)) {
            let absolute: Vec<String> = match p.first().map(String::as_str) {
                Some("crate") => p[1..].to_vec(),
                Some("self") => m.iter().cloned().chain(p[1..].iter().cloned()).collect(),
                Some("super") => {
                    let ups = p.iter().take_while(|s| *s == "super").count();
                    let base = &m[..m.len().saturating_sub(ups)];
                    base.iter()
                        .cloned()
                        .chain(p[ups..].iter().cloned())
                        .collect()
                }
                _ => continue,
            };
            let Some(to) = resolve(&absolute) else {
                continue;
            };
            if m.starts_with(&to) {
                continue; // a module naming its own ancestor
            }
            let to = cut(&to);
            if to != from {
                entry.insert(to);
            }
        }
    }
    edges
}

/// The strongly connected components of more than one module (Tarjan), each with its edges.
fn cycles(edges: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<String> {
    struct State<'a> {
        edges: &'a BTreeMap<Module, BTreeSet<Module>>,
        index: BTreeMap<&'a Module, usize>,
        low: BTreeMap<&'a Module, usize>,
        stack: Vec<&'a Module>,
        found: Vec<Vec<&'a Module>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a Module) {
        let i = s.index.len();
        s.index.insert(v, i);
        s.low.insert(v, i);
        s.stack.push(v);
        for w in s.edges.get(v).into_iter().flatten() {
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.stack.contains(&w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let at = s.stack.iter().position(|x| *x == v).unwrap();
            let component = s.stack.split_off(at);
            if component.len() > 1 {
                s.found.push(component);
            }
        }
    }
    let mut s = State {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        found: Vec::new(),
    };
    for v in edges.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    let name = |m: &Module| {
        if m.is_empty() {
            "lib".into()
        } else {
            m.join("/")
        }
    };
    s.found
        .iter()
        .map(|c| {
            let mut text = String::new();
            for a in c {
                for b in &edges[*a] {
                    if c.contains(&b) {
                        text += &format!("{} -> {}; ", name(a), name(b));
                    }
                }
            }
            text
        })
        .collect()
}

#[test]
fn no_package_has_a_module_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut found = Vec::new();
    for package in ["src", "cli/src", "sim/src"] {
        for depth in [0, 1] {
            for c in cycles(&graph(&root.join(package), depth)) {
                let level = if depth == 0 { "files" } else { "modules" };
                found.push(format!("{package} ({level}): {c}"));
            }
        }
    }
    assert!(found.is_empty(), "module cycles:\n{}", found.join("\n"));
}

#[test]
fn the_graph_sees_use_trees_and_paths_in_code() {
    let code = "use crate::a::{b::{C, D}, e as f};\nfn g() { super::h::i(); } // crate::x";
    let paths = named_paths(&without_comments(code));
    let text: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        text,
        [
            "crate::a::b::C",
            "crate::a::b::D",
            "crate::a::e",
            "crate::a",
            "super::h::i"
        ]
    );
    let two = BTreeMap::from([
        (
            vec!["a".to_string()],
            BTreeSet::from([vec!["b".to_string()]]),
        ),
        (
            vec!["b".to_string()],
            BTreeSet::from([vec!["a".to_string()]]),
        ),
    ]);
    assert_eq!(cycles(&two).len(), 1);
}
