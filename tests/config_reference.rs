//! The reference of every configuration key in docs/configuration.md ("Every key") is generated
//! from the shipped, commented `assets/sandbox.toml` and must equal what the generator makes of
//! it now, so the page lists every key with its shipped value and the file's own explanation.
//! After changing the shipped file: `UPDATE_DOCS=1 cargo test -p sandbox --test workspace
//! config_reference` rewrites the section.

const BEGIN: &str = "<!-- every-key: generated from assets/sandbox.toml by tests/config_reference.rs -->\n";
const END: &str = "<!-- every-key: end -->";

/// A table cell: `|` escaped, and `<`, `>` outside code spans (a `<limit effort>` in prose is not
/// an HTML tag; inside backticks an entity would show as written).
fn cell(text: &str) -> String {
    let escaped = text.replace('|', "\\|");
    escaped
        .split('`')
        .enumerate()
        .map(|(i, part)| if i % 2 == 0 { part.replace('<', "&lt;").replace('>', "&gt;") } else { part.to_string() })
        .collect::<Vec<_>>()
        .join("`")
}

/// The Markdown of every table and key of a commented TOML file: a key's explanation is the block
/// of comment lines right above it (a table's, the block right above its header); a comment
/// block followed by a blank line explains nothing (the file's preamble).
fn reference(shipped: &str) -> String {
    let mut out = String::from("| key | shipped value | what |\n|---|---|---|\n");
    let mut comment: Vec<&str> = Vec::new();
    let mut table = String::new();
    for line in shipped.lines() {
        let t = line.trim();
        if let Some(c) = t.strip_prefix('#') {
            comment.push(c.trim());
            continue;
        }
        if t.is_empty() {
            comment.clear();
            continue;
        }
        let what = cell(&comment.join(" "));
        comment.clear();
        if let Some(header) = t.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            table = header.trim().to_string();
            out.push_str(&format!("| **`[{table}]`** | | {what} |\n"));
        } else if let Some((key, value)) = t.split_once('=') {
            let path = if table.is_empty() { key.trim().to_string() } else { format!("{table}.{}", key.trim()) };
            out.push_str(&format!("| `{path}` | `{}` | {what} |\n", cell(value.trim())));
        } else {
            panic!("assets/sandbox.toml: a line the reference does not understand: {line}");
        }
    }
    out
}

#[test]
fn the_configuration_page_lists_every_key_of_the_shipped_file() {
    let root = crate::docs_pages::root();
    let shipped = std::fs::read_to_string(root.join("assets/sandbox.toml")).unwrap();
    let page_path = root.join("docs/configuration.md");
    let page = std::fs::read_to_string(&page_path).unwrap();
    let start = page.find(BEGIN).expect("docs/configuration.md has the generated section's begin marker") + BEGIN.len();
    let end = start + page[start..].find(END).expect("docs/configuration.md has the section's end marker");
    let generated = reference(&shipped);
    if std::env::var_os("UPDATE_DOCS").is_some() {
        let updated = format!("{}{generated}{}", &page[..start], &page[end..]);
        std::fs::write(&page_path, updated).unwrap();
        return;
    }
    assert!(
        page[start..end] == generated,
        "docs/configuration.md's key reference is not what assets/sandbox.toml says now; rewrite it with \
         UPDATE_DOCS=1 cargo test -p sandbox --test workspace config_reference"
    );
    // Every key of the config is in the reference (the shipped file writes every key: a test of
    // sandbox::config checks that).
    let value: toml::Table = shipped.parse().unwrap();
    let mut missing = Vec::new();
    fn walk(prefix: &str, t: &toml::Table, generated: &str, missing: &mut Vec<String>) {
        for (k, v) in t {
            let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                toml::Value::Table(sub) => {
                    // A table is a section header, or an inline table (`{}`) written as a key.
                    if !generated.contains(&format!("**`[{path}]`**")) && !generated.contains(&format!("| `{path}` |"))
                    {
                        missing.push(path.clone());
                    }
                    walk(&path, sub, generated, missing);
                }
                _ if !generated.contains(&format!("| `{path}` |")) => missing.push(path),
                _ => {}
            }
        }
    }
    walk("", &value, &generated, &mut missing);
    assert!(missing.is_empty(), "not in the reference: {missing:?}");
}

#[test]
fn the_generator_reads_comments_tables_and_keys() {
    let text = "# preamble\n\n# The wall.\n[wall]\n# Spring, N/m | stiff.\nstiffness = 1000.0\ndamping = 5.0\n";
    assert_eq!(
        reference(text),
        "| key | shipped value | what |\n|---|---|---|\n| **`[wall]`** | | The wall. |\n\
         | `wall.stiffness` | `1000.0` | Spring, N/m \\| stiff. |\n| `wall.damping` | `5.0` |  |\n"
    );
    assert_eq!(cell("a <b> `<c>`"), "a &lt;b&gt; `<c>`");
}
