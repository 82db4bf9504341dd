//! The crates form layers too: rns-control depends on no physics engine and no GPU, rns-plant on
//! no renderer, plotter or command line, rns-render on no physics engine and not on the sandbox,
//! rns-py (the Python bindings) on no physics engine, no GPU and not on the sandbox.
//! Checked on what `cargo tree` resolves (normal dependencies, the lock file as it is), so a
//! dependency that comes in through another crate counts too.

use std::process::Command;

/// Every package in the normal-dependency tree of `package` (names only).
fn dependency_names(package: &str) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let out = Command::new(cargo)
        .current_dir(crate::docs_pages::root())
        .args(["tree", "--offline", "--locked", "-p", package, "-e", "normal", "--prefix", "none", "--format", "{p}"])
        .output()
        .expect("cargo runs");
    assert!(out.status.success(), "cargo tree -p {package}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect()
}

#[test]
fn each_crate_depends_only_on_what_its_layer_allows() {
    let forbidden: &[(&str, &[&str])] = &[
        ("rns-control", &["rapier3d-f64", "wgpu", "plotters", "clap", "rns-plant", "rns-render", "sandbox"]),
        ("rns-plant", &["wgpu", "plotters", "clap", "image", "rns-render", "sandbox"]),
        ("rns-render", &["rapier3d-f64", "parry3d-f64", "plotters", "clap", "rns-plant", "sandbox"]),
        // The Python bindings are rns-control's: no physics engine, no GPU, no sandbox.
        ("rns-py", &["rapier3d-f64", "wgpu", "plotters", "clap", "rns-plant", "rns-render", "sandbox"]),
    ];
    let mut problems = Vec::new();
    for (package, banned) in forbidden {
        let names = dependency_names(package);
        assert!(names.iter().any(|n| n == package), "cargo tree -p {package} lists the package itself: {names:?}");
        assert!(names.iter().any(|n| n == "nalgebra"), "cargo tree -p {package} lists its dependencies: {names:?}");
        for b in *banned {
            if names.iter().any(|n| n == b) {
                problems.push(format!("{package} depends on {b}"));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
