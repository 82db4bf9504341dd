//! The sandbox's modules form layers: each uses only modules of lower layers, so no module
//! imports one that imports it back. A use is any `crate::module` path in the code (comments and
//! doc links are not uses). A new module must be given its layer here.

use std::collections::BTreeMap;
use std::path::Path;

/// Lowest first. The order of the data flow: configuration → checks, perturbations, feasibility,
/// what a frame shows, folders → outputs and video → one run → what run/watch/sweep share →
/// watch and sweep → the command line.
const LAYERS: &[&[&str]] = &[
    &["console", "interrupt"],
    &["config"],
    &["preflight", "perturb", "feasibility", "overlay", "outdir", "budget"],
    &["output", "video"],
    &["scenario"],
    &["session"],
    &["watch", "sweep"],
    &["cli"],
];

/// The code of a Rust file without its comments (line comments, doc comments, block comments).
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("//") {
            rest = after.find('\n').map_or("", |i| &after[i..]);
        } else if let Some(after) = rest.strip_prefix("/*") {
            rest = after.find("*/").map_or("", |i| &after[i + 2..]);
        } else if rest.starts_with('"') {
            // Strings are kept whole (a `//` in a string is not a comment).
            let body = &rest[1..];
            let mut end = 0;
            let mut escaped = false;
            for (i, c) in body.char_indices() {
                if escaped {
                    escaped = false;
                } else if c == '\\' {
                    escaped = true;
                } else if c == '"' {
                    end = i + 1;
                    break;
                }
            }
            out.push_str(&rest[..end + 1]);
            rest = &rest[end + 1..];
        } else {
            let c = rest.chars().next().unwrap();
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// The top-level modules that `code` names through `crate::` (also inside `use crate::{a, b}`).
fn uses(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = code;
    while let Some(at) = rest.find("crate::") {
        let after = &rest[at + 7..];
        if let Some(group) = after.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let name: String = item.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                found.push(name);
            }
        } else {
            found.push(after.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect());
        }
        rest = after;
    }
    found.retain(|n| !n.is_empty());
    found
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_module_uses_only_lower_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let layer: BTreeMap<&str, usize> =
        LAYERS.iter().enumerate().flat_map(|(i, mods)| mods.iter().map(move |m| (*m, i))).collect();
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut problems = Vec::new();
    let mut edges = 0;
    for file in files {
        let rel = file.strip_prefix(&src).unwrap();
        let top = rel.components().next().unwrap().as_os_str().to_string_lossy().trim_end_matches(".rs").to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        let Some(&own) = layer.get(top.as_str()) else {
            problems.push(format!("module `{top}` ({}) has no layer in LAYERS", rel.display()));
            continue;
        };
        let text = std::fs::read_to_string(&file).unwrap();
        for used in uses(&code(&text)) {
            if used == top {
                continue;
            }
            edges += 1;
            match layer.get(used.as_str()) {
                Some(&l) if l < own => {}
                Some(_) => problems
                    .push(format!("{}: `{top}` uses `crate::{used}`, which is not in a lower layer", rel.display())),
                None => problems.push(format!("{}: `crate::{used}` is not a module in LAYERS", rel.display())),
            }
        }
    }
    assert!(edges > 40, "only {edges} uses found: the scan is broken");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_scan_sees_uses_and_skips_comments() {
    let text = "use crate::{config::X, output};\n// crate::cli in a comment\n/// [`crate::sweep`]\n\
                let s = \"// not a comment\"; crate::video::write(); /* crate::watch */";
    assert_eq!(uses(&code(text)), ["config", "output", "video"]);
}
