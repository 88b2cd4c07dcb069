//! The layering of `src/lib.rs`: every module imports only its own layer and those below it.
//! Each `crate::<module>` a source file names (outside comments) is checked against the file's
//! own layer, so a back-import fails here with the file and line that made it.

mod common;

use std::path::{Path, PathBuf};

/// The layers, lowest first; modules on one line share a layer.
const LAYERS: &[&[&str]] = &[
    &["diagnostic", "output", "numeric", "parallel"],
    &["format"],
    &["model"],
    &["load"],
    &["kinematics"],
    &["path"],
    &["inspect"],
    &["muscle"],
    &["dynamics"],
    &["exercise"],
    &["simulation", "static_simulation"],
    &["fit"],
    &["export", "report", "import"],
    &["default_model"],
    &["cli"],
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a file under `src/` belongs to (`src/fit/mod.rs` → `fit`).
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// Every (line, module) a file's code names as `crate::<module>` or, in the binary's files,
/// `model_tool::<module>`.
fn imports(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        for prefix in ["crate::", "model_tool::"] {
            let mut rest = code;
            while let Some(i) = rest.find(prefix) {
                let after = &rest[i + prefix.len()..];
                let name: String = after
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    found.push((n + 1, name));
                }
                rest = after;
            }
        }
    }
    found
}

/// The back-imports of the tree under `src`: (file:line, module, imported module).
fn violations(src: &Path) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut bad = Vec::new();
    for file in files {
        let module = module_of(src, &file);
        if module == "lib" || module == "main" {
            continue;
        }
        let own = layer(&module).unwrap_or_else(|| {
            panic!(
                "{}: module `{module}` has no layer in tests/layers.rs (and src/lib.rs)",
                file.display()
            )
        });
        let text = std::fs::read_to_string(&file).unwrap();
        for (line, used) in imports(&text) {
            // Re-exports at the crate root (`crate::load_model`) belong to `load`.
            let used_layer = layer(&used).or_else(|| {
                used.starts_with("load_model")
                    .then(|| layer("load").unwrap())
            });
            match used_layer {
                Some(l) if l > own => bad.push(format!(
                    "{}:{line}: `{module}` imports `{used}`, a layer above it",
                    file.display()
                )),
                Some(_) => {}
                None => bad.push(format!(
                    "{}:{line}: `{used}` is no module of the layering",
                    file.display()
                )),
            }
        }
    }
    bad
}

#[test]
fn every_module_imports_only_its_layer_and_those_below() {
    let src = common::root("src");
    let bad = violations(&src);
    assert!(bad.is_empty(), "back-imports:\n{}", bad.join("\n"));
}

#[test]
fn a_planted_back_import_is_found() {
    // A copy of the tree with one lower module importing a higher one must fail the check.
    let src = common::root("src");
    let dir = common::test_dir("layers");
    copy_tree(&src, &dir);
    let planted = dir.join("model/mod.rs");
    let text = std::fs::read_to_string(&planted).unwrap();
    std::fs::write(&planted, format!("{text}\nuse crate::fit::Options;\n")).unwrap();
    let bad = violations(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].contains("`model` imports `fit`"), "{bad:?}");
}

#[test]
fn every_module_of_the_library_has_a_layer() {
    let lib = std::fs::read_to_string(common::root("src/lib.rs")).unwrap();
    for line in lib.lines() {
        if let Some(name) = line.strip_prefix("pub mod ") {
            let name = name.trim_end_matches(';');
            assert!(layer(name).is_some(), "src/lib.rs: `{name}` has no layer");
        }
    }
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let target = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_tree(&p, &target);
        } else {
            std::fs::copy(&p, &target).unwrap();
        }
    }
}
