//! Every relative link in the README, the docs pages and the other Markdown pages of the
//! repository points to a file that exists and, where it names a `#heading`, to a heading of that
//! file (GitHub's anchors).

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

/// The pages checked besides README.md and docs/*.md.
const OTHER_PAGES: &[&str] = &[
    "ARCHITECTURE.md",
    "CONTRIBUTING.md",
    "CHANGELOG.md",
    "patches/README.md",
    "assets/README.md",
    "deploy/README.md",
];

/// GitHub's anchor of a heading: lower case, every character that is not a letter, a digit, a
/// space, `-` or `_` dropped, spaces turned into `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The text of a page without its fenced code blocks (a link inside one is code, not a link).
fn prose(text: &str) -> String {
    let mut out = String::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// The anchors of a page's headings, with GitHub's `-1`, `-2`, ... for repeated ones.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    for line in prose(text).lines() {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if !(1..=6).contains(&hashes) || !line[hashes..].starts_with(' ') {
            continue;
        }
        let base = slug(&line[hashes..]);
        let mut name = base.clone();
        let mut k = 0;
        while seen.contains(&name) {
            k += 1;
            name = format!("{base}-{k}");
        }
        seen.insert(name);
    }
    seen
}

/// The targets of the Markdown links `[text](target)` and images `![alt](target)` of a page,
/// outside code (fenced blocks and `inline code`).
fn link_targets(text: &str) -> Vec<String> {
    let mut targets = Vec::new();
    for line in prose(text).lines() {
        // Inline code spans are removed first: `[x](y)` inside backticks is an example.
        let mut plain = String::new();
        for (i, part) in line.split('`').enumerate() {
            if i % 2 == 0 {
                plain.push_str(part);
            }
        }
        let mut rest = plain.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            let target = after[..end].split_whitespace().next().unwrap_or("").to_string();
            targets.push(target);
            rest = &after[end..];
        }
    }
    targets
}

/// `path` with `.` and `..` resolved (without touching the file system).
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// The broken links of the page `page` (relative to `root`) with text `text`.
fn broken_links(root: &Path, page: &str, text: &str) -> Vec<String> {
    let dir = Path::new(page).parent().unwrap_or(Path::new(""));
    let mut broken = Vec::new();
    for target in link_targets(text) {
        if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
            continue;
        }
        let (file, anchor) = match target.split_once('#') {
            Some((f, a)) => (f, Some(a)),
            None => (target.as_str(), None),
        };
        if file.is_empty() {
            if let Some(anchor) = anchor.filter(|a| !anchors(text).contains(*a)) {
                broken.push(format!("{page}: ({target}): no heading #{anchor} on this page"));
            }
            continue;
        }
        let rel = normalise(&dir.join(file));
        let path = root.join(&rel);
        if !path.exists() {
            broken.push(format!("{page}: ({target}): {} does not exist", rel.display()));
            continue;
        }
        if let Some(anchor) = anchor {
            let Ok(linked) = std::fs::read_to_string(&path) else {
                broken.push(format!("{page}: ({target}): {} is not a text page with headings", rel.display()));
                continue;
            };
            if !anchors(&linked).contains(anchor) {
                broken.push(format!("{page}: ({target}): {} has no heading #{anchor}", rel.display()));
            }
        }
    }
    broken
}

#[test]
fn every_relative_link_points_to_a_file_and_heading() {
    let root = crate::docs_pages::root();
    let mut pages = crate::docs_pages::pages();
    for p in OTHER_PAGES {
        let text = std::fs::read_to_string(root.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        pages.push((p.to_string(), text));
    }
    let mut broken = Vec::new();
    let mut links = 0;
    for (page, text) in &pages {
        links += link_targets(text).len();
        broken.extend(broken_links(&root, page, text));
    }
    assert!(links > 100, "only {links} links found");
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_readme_links_every_docs_page() {
    let pages = crate::docs_pages::pages();
    let readme = &pages[0].1;
    let linked: BTreeSet<String> =
        link_targets(readme).into_iter().map(|t| t.split('#').next().unwrap_or("").to_string()).collect();
    let missing: Vec<&str> = pages[1..].iter().map(|(p, _)| p.as_str()).filter(|p| !linked.contains(*p)).collect();
    assert!(missing.is_empty(), "README.md does not link {missing:?}");
}

#[test]
fn the_checker_finds_what_is_broken() {
    let root = crate::docs_pages::root();
    let page = "docs/example.md";
    let text = "# A page\n## Second: `x = \"y\"`\n[ok](#second-x--y) [self](#a-page) [up](../README.md)\n\
                [gone](missing.md) [no heading](conventions.md#nowhere) [bad anchor](#second)\n\
                `[code](not-a-link.md)`\n```\n[fenced](not-a-link.md)\n```\n[web](https://example.org/x)\n";
    let broken = broken_links(&root, page, text);
    assert_eq!(broken.len(), 3, "{broken:#?}");
    assert!(broken[0].contains("docs/missing.md does not exist"), "{}", broken[0]);
    assert!(broken[1].contains("has no heading #nowhere"), "{}", broken[1]);
    assert!(broken[2].contains("no heading #second on this page"), "{}", broken[2]);
    assert_eq!(slug("Feet on the floor: `feet.model = \"contact\"`"), "feet-on-the-floor-feetmodel--contact");
    let repeated = anchors("## Tests\n## Tests\n");
    assert!(repeated.contains("tests") && repeated.contains("tests-1"));
}
