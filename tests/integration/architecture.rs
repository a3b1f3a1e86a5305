//! The shape of the source tree: the top-level modules import one another one way only (no
//! cycle), and no source file outside tests grows past what a reader takes in at once.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `src/`, with its path relative to `src/`.
fn sources() -> Vec<(String, String)> {
    let root = src();
    let mut out: Vec<(String, String)> = walkdir::WalkDir::new(&root)
        .into_iter()
        .map(|e| e.expect("src/ is readable"))
        .filter(|e| e.file_type().is_file() && e.path().extension().is_some_and(|x| x == "rs"))
        .map(|e| {
            let rel = e.path().strip_prefix(&root).expect("under src").to_string_lossy().replace('\\', "/");
            (rel, std::fs::read_to_string(e.path()).expect("source is UTF-8"))
        })
        .collect();
    out.sort();
    out
}

/// The top-level module a file belongs to (`scene/bvh/wide.rs` → `scene`).
fn top(rel: &str) -> String {
    rel.split('/').next().unwrap_or(rel).trim_end_matches(".rs").to_string()
}

/// The top-level modules a text names through `crate::` (`crate::scene::World`,
/// `crate::{fmt, geom::Ray}`), outside its unit tests.
fn imports(text: &str) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or(text);
    let mut out = BTreeSet::new();
    let ident = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // The first segment of each path in the group, at its top level.
            let mut depth = 0;
            let mut start = true;
            for (k, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && !c.is_whitespace() => {
                        out.insert(ident(&group[k..]));
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            out.insert(ident(rest));
        }
    }
    out.retain(|m| !m.is_empty() && m.chars().next().is_some_and(|c| c.is_lowercase()));
    out
}

#[test]
fn top_level_modules_import_one_way_only() {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let modules: BTreeSet<String> = sources().iter().map(|(rel, _)| top(rel)).collect();
    for (rel, text) in sources() {
        let from = top(&rel);
        if from == "main" || from == "lib" {
            continue;
        }
        let to = graph.entry(from.clone()).or_default();
        to.extend(imports(&text).into_iter().filter(|m| *m != from && modules.contains(m)));
    }
    assert!(graph["commands"].contains("scene"), "the parser sees imports: {graph:?}");
    // Depth-first search for a back edge; the cycle is printed as a path.
    fn visit(
        u: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(u.to_string(), 1);
        path.push(u.to_string());
        for v in graph.get(u).into_iter().flatten() {
            match state.get(v.as_str()) {
                Some(1) => {
                    let from = path.iter().position(|p| p == v).expect("on the path");
                    return Some(path[from..].iter().cloned().chain([v.clone()]).collect());
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(v, graph, state, path) {
                        return Some(c);
                    }
                }
            }
        }
        path.pop();
        state.insert(u.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for u in graph.keys() {
        if !state.contains_key(u.as_str())
            && let Some(cycle) = visit(u, &graph, &mut state, &mut Vec::new())
        {
            panic!("import cycle between top-level modules: {}\n{graph:#?}", cycle.join(" → "));
        }
    }
}

#[test]
fn the_import_parser_reads_groups_and_skips_tests() {
    let text =
        "use crate::{fmt, geom::{Ray, Triangle}};\nuse crate::scene::World;\n#[cfg(test)]\nuse crate::app;";
    let got: Vec<String> = imports(text).into_iter().collect();
    assert_eq!(got, ["fmt", "geom", "scene"]);
}

/// No source file is longer than this (test files excepted).
const MAX_LINES: usize = 650;

#[test]
fn no_source_file_is_too_long() {
    let long: Vec<String> = sources()
        .into_iter()
        .filter(|(rel, _)| !rel.ends_with("/tests.rs"))
        .filter_map(|(rel, text)| {
            let n = text.lines().count();
            (n > MAX_LINES).then(|| format!("{rel}: {n} lines"))
        })
        .collect();
    assert!(long.is_empty(), "split these by job (tests/README.md, README Architecture): {long:?}");
}
