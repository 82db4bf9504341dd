//! The project's Markdown pages that tests read: README.md and every page under docs/.

use std::path::{Path, PathBuf};

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// README.md and every `docs/*.md`, as (path relative to the root, text), README first, then the
/// pages in name order.
pub fn pages() -> Vec<(String, String)> {
    let root = root();
    let mut names: Vec<String> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("docs/ is readable").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    names.sort();
    names.insert(0, "README.md".to_string());
    names
        .into_iter()
        .map(|n| {
            let text = std::fs::read_to_string(root.join(&n)).unwrap_or_else(|e| panic!("{n}: {e}"));
            (n, text)
        })
        .collect()
}

/// The numbers `page` (relative to the root) marks `<!--TAG:KEY-->`, each as (key, the number
/// printed right after the marker).
pub fn marked_numbers(page: &str, tag: &str) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(root().join(page)).unwrap_or_else(|e| panic!("{page}: {e}"));
    let open = format!("<!--{tag}:");
    let mut out = Vec::new();
    for (i, _) in text.match_indices(&open) {
        let rest = &text[i + open.len()..];
        let (key, after) = rest.split_once("-->").expect("closed marker");
        let number: String = after.chars().take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | '-')).collect();
        out.push((key.trim().to_string(), number.trim_end_matches(['.', 'e']).to_string()));
    }
    out
}

/// Every `(key, measured)` of `values` is marked `<!--TAG:KEY-->` in `page` at least once, and
/// each marked number equals the measured value within the precision it is printed with (`0.57`
/// means ±0.005, `2.8e-8` ±5e-10). The failures name the page, the marker and the measurement.
pub fn check_marked_numbers(page: &str, tag: &str, values: &[(String, f64)]) {
    let markers = marked_numbers(page, tag);
    let mut failures = Vec::new();
    for (key, actual) in values {
        let marked: Vec<&String> = markers.iter().filter(|(k, _)| k == key).map(|(_, n)| n).collect();
        if marked.is_empty() {
            failures.push(format!("{page} quotes no <!--{tag}:{key}--> (measured {actual:e})"));
        }
        for token in marked {
            let (mantissa, exp) = token.split_once('e').map_or((token.as_str(), 0), |(m, e)| (m, e.parse().unwrap()));
            let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
            let tol = 0.5 * 10f64.powi(exp - decimals) * (1.0 + 1e-9);
            match token.parse::<f64>() {
                Ok(printed) if (printed - actual).abs() <= tol => {}
                _ => failures.push(format!("<!--{tag}:{key}-->{token}: measured {actual:e} (allowed ±{tol:e})")),
            }
        }
    }
    assert!(failures.is_empty(), "{page} disagrees with its test:\n{}", failures.join("\n"));
}
