//! The layer order of docs/ARCHITECTURE.md holds in the code: no module of
//! `src/` names (`crate::<module>`) a module of a later layer outside its
//! unit tests. A new import against the order fails here, naming the file.

use std::path::Path;

/// The layers, from the base; a module may use its own layer and those
/// before it. (`error` aggregates every layer's error; `testing` holds the
/// fixtures of tests and benches, which nothing in `src/` imports.)
const LAYERS: &[&[&str]] = &[
    &["scalar", "fmt", "linalg", "testutil"],
    &["vehicle", "finite"],
    &["aero"],
    &["loader"],
    &["model"],
    &["analysis"],
    &["evaluate"],
    &["optimize"],
    &["trim"],
    &["report"],
    &["study", "error"],
    &["api"],
    &["serve", "python"],
    &["cli", "testing"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// The code of a source file before its `#[cfg(test)]` module, without
/// comment lines.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Modules named as `crate::m` or inside `crate::{..}`.
fn used_modules(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let inner = group.split('}').next().unwrap_or("");
            for item in inner.split(',') {
                out.push(ident(item.trim()));
            }
        } else {
            out.push(ident(rest));
        }
    }
    out
}

fn walk(dir: &Path, files: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).expect("src readable").flatten() {
        let p = e.path();
        if p.is_dir() {
            walk(&p, files);
        } else if p.extension().is_some_and(|x| x == "rs") {
            files.push(p);
        }
    }
}

#[test]
fn no_module_imports_a_later_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    let mut wrong = Vec::new();
    let mut seen = 0;
    for f in &files {
        let rel = f.strip_prefix(&src).expect("under src");
        let top = rel
            .components()
            .next()
            .and_then(|c| c.as_os_str().to_str())
            .unwrap_or("")
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        // `tests.rs` / `tests_*.rs` files are unit-test modules
        let name = f.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        if name == "tests" || name.starts_with("tests_") {
            continue;
        }
        let own = layer_of(&top).unwrap_or_else(|| panic!("{top}: not in LAYERS"));
        let text = std::fs::read_to_string(f).expect("readable");
        for m in used_modules(&code(&text)) {
            if let Some(l) = layer_of(&m) {
                seen += 1;
                if l > own && top != "error" {
                    wrong.push(format!("src/{}: {top} uses crate::{m}", rel.display()));
                }
            }
        }
    }
    assert!(seen > 200, "only {seen} imports found: the scan is broken");
    wrong.sort();
    wrong.dedup();
    assert!(
        wrong.is_empty(),
        "imports against the layer order of docs/ARCHITECTURE.md:\n{}",
        wrong.join("\n")
    );
}

/// The checker sees an import against the order (a test of the test).
#[test]
fn the_layer_scan_finds_crate_paths() {
    let c = code("use crate::{model::ModelKind, vehicle};\n// crate::cli\nfn f() { crate::api::x() }\n#[cfg(test)]\nuse crate::serve;");
    assert_eq!(used_modules(&c), ["model", "vehicle", "api"]);
    assert!(layer_of("api") > layer_of("model"));
}
