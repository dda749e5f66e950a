//! The core's import graph, read from its sources: every file imports only
//! from the layers below its own or from its own top-level module
//! (docs/architecture.md), and no files import each other in a circle.
//!
//! A file's imports are its `crate::…` and `super::…` paths outside
//! comments and outside its `#[cfg(test)]` module (test code may use any
//! layer). A path is resolved to the deepest source file it names.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, bottom first: a top-level module of the core and its floor.
/// docs/architecture.md says what lives in each.
const LAYERS: &[(&str, u32)] = &[
    ("validate", 0),
    ("numerics", 0),
    ("physics", 1),
    ("measure", 1),
    ("model", 2),
    ("preset", 3),
    ("linear", 4),
    ("simulate", 4),
    ("prediction", 5),
    ("classify", 5),
    ("tracking", 5),
    ("orbit", 5),
    ("decide", 6),
    ("sweep", 7),
    ("boundary", 8),
    ("fit", 8),
    ("request", 9),
    ("report", 10),
    ("test_models", 11),
    ("lib", 12),
];

fn source_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `dir`, as paths relative to the source root.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path.strip_prefix(source_root()).unwrap().to_path_buf());
        }
    }
}

/// The module path of a file: `simulate/mod.rs` → [simulate],
/// `linear/margins.rs` → [linear, margins], `lib.rs` → [].
fn module_of(file: &Path) -> Vec<String> {
    let mut parts: Vec<String> = file
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The code of a file without comments, string literals' contents and its
/// test module.
fn code_of(text: &str) -> String {
    let mut code = String::new();
    for line in text.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("#[cfg(test)]") {
            break;
        }
        if trimmed.starts_with("//") {
            continue;
        }
        let without_comment = match line.find("//") {
            Some(i) if !line[..i].contains('"') => &line[..i],
            _ => line,
        };
        code.push_str(without_comment);
        code.push('\n');
    }
    code
}

/// The child modules a file declares (`mod x;`, `pub mod x;`).
fn children_of(code: &str) -> Vec<String> {
    code.lines()
        .filter_map(|line| {
            let line = line.trim();
            let rest = line
                .strip_prefix("pub mod ")
                .or_else(|| line.strip_prefix("pub(crate) mod "))
                .or_else(|| line.strip_prefix("mod "))?;
            rest.strip_suffix(';').map(|name| name.trim().to_string())
        })
        .collect()
}

/// The module paths a file's code names (`crate::a::b`, `super::c`, and
/// `c::d` for a child `c` it declares), each made absolute.
fn imports_of(code: &str, module: &[String]) -> BTreeSet<Vec<String>> {
    let mut out = BTreeSet::new();
    let bytes = code.as_bytes();
    let children: Vec<String> = children_of(code)
        .into_iter()
        .map(|c| format!("{c}::"))
        .collect();
    let keywords = [("crate::".to_string(), 0u8), ("super::".to_string(), 1)]
        .into_iter()
        .chain(children.into_iter().map(|c| (c, 2)));
    for (keyword, kind) in keywords {
        let keyword = keyword.as_str();
        let mut start = 0;
        while let Some(i) = code[start..].find(keyword) {
            let at = start + i;
            start = at + keyword.len();
            if at > 0
                && (bytes[at - 1].is_ascii_alphanumeric()
                    || bytes[at - 1] == b'_'
                    || (kind == 2 && bytes[at - 1] == b':'))
            {
                continue;
            }
            let rest = &code[at + keyword.len()..];
            let path: Vec<String> = rest
                .split("::")
                .map(|seg| {
                    seg.chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect::<String>()
                })
                .take_while(|seg| !seg.is_empty())
                .collect();
            let mut absolute = match kind {
                0 => Vec::new(),
                // super of `a/b.rs` is `a`; super of `a/mod.rs` is the crate.
                1 => module[..module.len().saturating_sub(1)].to_vec(),
                _ => {
                    let mut base = module.to_vec();
                    base.push(keyword.trim_end_matches("::").to_string());
                    base
                }
            };
            absolute.extend(path);
            out.insert(absolute);
        }
    }
    out
}

/// The deepest source file a module path names (a path that runs into an
/// item stops at the file that defines it).
fn resolve(path: &[String], files: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    (1..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|prefix| files.contains(prefix))
}

fn layer_of(module: &[String]) -> u32 {
    let top = module.first().map(String::as_str).unwrap_or("lib");
    LAYERS
        .iter()
        .find(|(name, _)| *name == top)
        .unwrap_or_else(|| panic!("the top-level module `{top}` has no layer: add it to LAYERS and docs/architecture.md"))
        .1
}

struct Graph {
    edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
}

fn graph() -> Graph {
    let mut files = Vec::new();
    sources(&source_root(), &mut files);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(f)).collect();
    let mut edges = BTreeMap::new();
    for file in &files {
        if file.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        let module = module_of(file);
        let text = std::fs::read_to_string(source_root().join(file)).unwrap();
        let targets: BTreeSet<Vec<String>> = imports_of(&code_of(&text), &module)
            .iter()
            .filter_map(|p| resolve(p, &modules))
            .filter(|t| *t != module && !t.is_empty())
            .collect();
        edges.insert(module, targets);
    }
    Graph { edges }
}

#[test]
fn every_file_imports_only_from_the_floors_below_or_its_own_module() {
    let g = graph();
    let mut upward = Vec::new();
    for (from, targets) in &g.edges {
        for to in targets {
            // Below, or within its own top-level module; modules that share
            // a floor are siblings and do not import each other.
            if layer_of(to) > layer_of(from)
                || (layer_of(to) == layer_of(from) && to.first() != from.first())
            {
                upward.push(format!(
                    "{} (layer {}) imports {} (layer {})",
                    from.join("::"),
                    layer_of(from),
                    to.join("::"),
                    layer_of(to)
                ));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports that run up or across a floor:\n{}",
        upward.join("\n")
    );
}

/// The strongly connected components of more than one file (Tarjan).
fn circles(g: &Graph) -> Vec<Vec<Vec<String>>> {
    struct State<'a> {
        g: &'a Graph,
        index: BTreeMap<&'a Vec<String>, usize>,
        low: BTreeMap<&'a Vec<String>, usize>,
        stack: Vec<&'a Vec<String>>,
        on_stack: BTreeSet<&'a Vec<String>>,
        out: Vec<Vec<Vec<String>>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a Vec<String>) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        let g = s.g;
        for w in g.edges.get(v).into_iter().flatten() {
            if !g.edges.contains_key(w) {
                continue;
            }
            if !s.index.contains_key(w) {
                visit(s, w);
                let low = s.low[v].min(s.low[w]);
                s.low.insert(v, low);
            } else if s.on_stack.contains(w) {
                let low = s.low[v].min(s.index[w]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.clone());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.edges.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out
}

#[test]
fn no_files_import_each_other_in_a_circle() {
    let g = graph();
    let report: Vec<String> = circles(&g)
        .iter()
        .map(|component| {
            let inside: BTreeSet<&Vec<String>> = component.iter().collect();
            let edges: Vec<String> = component
                .iter()
                .flat_map(|from| {
                    g.edges[from]
                        .iter()
                        .filter(|to| inside.contains(to))
                        .map(move |to| format!("  {} -> {}", from.join("::"), to.join("::")))
                })
                .collect();
            edges.join("\n")
        })
        .collect();
    assert!(
        report.is_empty(),
        "import circles:\n{}",
        report.join("\n--\n")
    );
}

#[test]
fn the_reader_sees_known_imports() {
    // The check above is only as good as its reader: a few imports that
    // must be seen, and a layer every top-level module has.
    let g = graph();
    let margins = g
        .edges
        .get(&vec!["linear".to_string(), "margins".to_string()]);
    assert!(margins.is_some_and(|t| t.contains(&vec!["linear".into(), "feedback".into()])));
    let simulate = &g.edges[&vec!["simulate".to_string()]];
    assert!(simulate.contains(&vec!["model".into()]));
    for module in g.edges.keys() {
        layer_of(module);
    }
}
