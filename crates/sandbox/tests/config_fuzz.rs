//! Fuzzing the config loader: random text, mutations of the shipped config and random `--set`
//! arguments never panic; whatever is accepted is valid and survives a round trip through
//! `config_used.toml` unchanged; whatever is rejected renders a message whose position is inside
//! the input.

use proptest::prelude::*;
use sandbox::config::{load_config_str, parse_set_arg, ConfigError, SandboxConfig};

const SHIPPED: &str = include_str!("../../../assets/sandbox.toml");

/// Replacements for a number: huge, tiny, negative, non-finite, wrong type.
const NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e309",
    "nan",
    "-inf",
    "+inf",
    "-0.0",
    "99999999999999999999",
    "-1",
    "0",
    "1e-320",
    "\"x\"",
    "[]",
    "true",
    "0x10",
    "1_000",
];

#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapChars(usize),
    ReplaceNumber(usize, usize),
    InsertChar(usize, char),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        any::<usize>().prop_map(Mutation::SwapChars),
        (any::<usize>(), 0..NUMBERS.len()).prop_map(|(i, r)| Mutation::ReplaceNumber(i, r)),
        (any::<usize>(), prop::sample::select(vec!['[', ']', '=', '"', '\n', '#', ',', '.', 'x', '{', '-']))
            .prop_map(|(i, c)| Mutation::InsertChar(i, c)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match *m {
        Mutation::DeleteLine(i) => {
            let i = i % lines.len().max(1);
            lines.iter().enumerate().filter(|(k, _)| *k != i).map(|(_, l)| *l).collect::<Vec<_>>().join("\n")
        }
        Mutation::DuplicateLine(i) => {
            let mut out: Vec<&str> = lines.clone();
            if !lines.is_empty() {
                let i = i % lines.len();
                out.insert(i, lines[i]);
            }
            out.join("\n")
        }
        Mutation::SwapChars(i) => {
            let mut chars: Vec<char> = text.chars().collect();
            if chars.len() >= 2 {
                let i = i % (chars.len() - 1);
                chars.swap(i, i + 1);
            }
            chars.into_iter().collect()
        }
        Mutation::ReplaceNumber(i, r) => {
            // Number tokens: maximal runs of digits, `.`, `e`, `-` starting with a digit.
            let bytes = text.as_bytes();
            let mut spans = Vec::new();
            let mut k = 0;
            while k < bytes.len() {
                if bytes[k].is_ascii_digit()
                    && (k == 0 || !bytes[k - 1].is_ascii_alphanumeric() && bytes[k - 1] != b'_')
                {
                    let start = if k > 0 && bytes[k - 1] == b'-' { k - 1 } else { k };
                    let mut end = k;
                    while end < bytes.len() && (bytes[end].is_ascii_digit() || matches!(bytes[end], b'.' | b'e' | b'-'))
                    {
                        end += 1;
                    }
                    spans.push(start..end);
                    k = end;
                } else {
                    k += 1;
                }
            }
            if spans.is_empty() {
                return text.to_string();
            }
            let s = spans[i % spans.len()].clone();
            format!("{}{}{}", &text[..s.start], NUMBERS[r], &text[s.end..])
        }
        Mutation::InsertChar(i, c) => {
            let mut chars: Vec<char> = text.chars().collect();
            let i = i % (chars.len() + 1);
            chars.insert(i, c);
            chars.into_iter().collect()
        }
    }
}

/// The property every input must have.
fn check(text: &str, sets: &[String]) -> Result<(), TestCaseError> {
    let mut parsed = Vec::new();
    for s in sets {
        match parse_set_arg(s) {
            Ok(a) => parsed.push(a),
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains(s.as_str()), "a bad --set names itself: {msg}");
                return Ok(());
            }
        }
    }
    match load_config_str(text, "fuzz.toml", &parsed) {
        Ok(config) => {
            prop_assert!(config.validate().is_ok(), "accepted configs are valid");
            let used = config.to_toml_string();
            let back = load_config_str(&used, "config_used.toml", &[]);
            prop_assert!(back.is_ok(), "config_used.toml loads: {:?}\n{used}", back.err().map(|e| e.to_string()));
            prop_assert_eq!(back.unwrap(), config, "round trip is exact");
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(!msg.is_empty());
            if let Some(loc) = e.location() {
                if !loc.is_set_arg {
                    prop_assert!(
                        loc.line >= 1 && loc.line <= text.split('\n').count(),
                        "line {} in range: {msg}",
                        loc.line
                    );
                    prop_assert!(loc.col >= 1);
                }
            }
            if let ConfigError::Invalid { key, .. } = &e {
                prop_assert!(msg.contains(key.as_str()), "names the key: {msg}");
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_shipped_config(mutations in prop::collection::vec(mutation(), 1..4)) {
        let mut text = SHIPPED.to_string();
        for m in &mutations {
            text = apply(&text, m);
        }
        check(&text, &[])?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_text(text in "(\\PC|\n){0,200}", toml_ish in "(\\[[a-z._]{0,12}\\]\n|[a-z_]{1,8} = [-0-9.e\"\\[\\], a-z]{0,12}\n){0,8}") {
        check(&text, &[])?;
        check(&toml_ish, &[])?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_set_arguments(
        key in prop::sample::select(vec![
            "simulation.dt", "controller.k_pv", "controller.right_hand.force_axes", "render.msaa", "wall.model",
            "robot.initial_posture.LARM1", "task.com.y", "output.dir", "controler.k_d", "simulation", "a.b.c.d",
        ]),
        value in prop_oneof![
            prop::sample::select(NUMBERS.to_vec()).prop_map(str::to_string),
            "[-0-9., ]{0,16}".prop_map(|s| format!("[{s}]")),
            "\\PC{0,12}",
            Just("[{ start = 0.0, end = 1.0, to = 0.01 }]".to_string()),
        ],
        raw in "\\PC{0,24}",
    ) {
        check(SHIPPED, &[format!("{key}={value}")])?;
        check("", &[raw])?;
    }
}

#[test]
fn shipped_config_passes_the_property() {
    check(SHIPPED, &[]).unwrap();
    assert_eq!(load_config_str(SHIPPED, "shipped", &[]).unwrap(), SandboxConfig::default());
}
