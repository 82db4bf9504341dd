//! What the binary prints, and how: lines to stdout and stderr that never panic, error messages
//! of bounded size, numbers written concisely.
//!
//! `println!` and `eprintln!` panic when the stream is closed (`sandbox | head -1`, a terminal
//! that went away, `2>&-`): the process would exit with status 101 before or in the middle of a
//! run. Everything the sandbox prints goes through [`out`] and [`err`] instead, which drop the
//! text when the stream is gone: the run goes on, its files are written, the exit status is the
//! run's. (Rust ignores `SIGPIPE`, so a closed pipe is an `EPIPE` write error, never a signal.)

use std::fmt::Display;
use std::io::Write;

/// Longest word (run of characters without a space) of an error message, in characters; a
/// longer one (a huge value echoed back) is cut in the middle.
pub const MAX_WORD_CHARS: usize = 160;
/// Longest line of an error message, in characters; longer lines are cut in the middle.
pub const MAX_LINE_CHARS: usize = 2000;
/// Longest error message, in characters.
pub const MAX_MESSAGE_CHARS: usize = 6000;

/// Prints one line to stdout; a closed or failing stdout is ignored.
pub fn out(text: impl Display) {
    let mut o = std::io::stdout().lock();
    let _ = writeln!(o, "{text}");
    let _ = o.flush();
}

/// Prints text to stdout without adding a newline; a closed or failing stdout is ignored.
pub fn out_raw(text: impl Display) {
    let mut o = std::io::stdout().lock();
    let _ = write!(o, "{text}");
    let _ = o.flush();
}

/// Prints one line to stderr; a closed or failing stderr is ignored.
pub fn err(text: impl Display) {
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// Prints text to stderr without adding a newline; a closed or failing stderr is ignored.
pub fn err_raw(text: impl Display) {
    let _ = write!(std::io::stderr().lock(), "{text}");
}

/// `text` cut to at most `max` characters: the head and the tail are kept around
/// `… (N characters left out) …`, so a 10 MB value in an error stays a short line.
pub fn clip(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        return text.to_string();
    }
    let keep = max.saturating_sub(40).max(8);
    let head: String = text.chars().take(keep / 2).collect();
    let tail: String = text.chars().skip(n - keep / 2).collect();
    format!("{head} … ({} characters left out) … {tail}", n - 2 * (keep / 2))
}

/// An error as the user sees it: numbers concise ([`concise_numbers`], except in the quoted
/// lines of the user's input, indented by four spaces, whose caret must stay aligned), size
/// bounded ([`bounded_message`]).
pub fn error_text(message: &str) -> String {
    let lines: Vec<String> =
        message.lines().map(|l| if l.starts_with("    ") { l.to_string() } else { concise_numbers(l) }).collect();
    bounded_message(&lines.join("\n"))
}

/// An error message bounded in size: every line clipped to [`MAX_LINE_CHARS`], the whole to
/// [`MAX_MESSAGE_CHARS`]. What the user wrote is echoed, but never all of a huge input.
pub fn bounded_message(message: &str) -> String {
    let mut out = String::new();
    for (i, line) in message.lines().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let words: Vec<String> = line.split(' ').map(|w| clip(w, MAX_WORD_CHARS)).collect();
        out.push_str(&clip(&words.join(" "), MAX_LINE_CHARS));
        if out.len() > MAX_MESSAGE_CHARS {
            let cut = out.char_indices().nth(MAX_MESSAGE_CHARS).map_or(out.len(), |(i, _)| i);
            out.truncate(cut);
            out.push_str(" … (message cut)");
            break;
        }
    }
    out
}

/// `x` as a short decimal: the shortest text that reads back as `x`, in exponent form when the
/// plain form would be long (`1e300`, `2.5e-9`, `0.001`, `1000`, `12.5`).
pub fn num(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let plain = format!("{x}");
    let sci = format!("{x:e}");
    if plain.len() > sci.len() + 2 && plain.len() > 8 {
        sci
    } else {
        plain
    }
}

/// `text` with every long run of decimal digits (a number written out in full, as Rust's `{}`
/// does for `1e300`) rewritten by [`num`]. Numbers of up to 12 characters are left as written.
pub fn concise_numbers(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < bytes.len() {
        let starts_number = bytes[i].is_ascii_digit() && (i == 0 || !is_word_byte(bytes[i - 1]));
        if !starts_number {
            let c = text[i..].chars().next().expect("i is a char boundary");
            out.push(c);
            i += c.len_utf8();
            continue;
        }
        let mut j = i;
        while j < bytes.len() && (bytes[j].is_ascii_digit() || bytes[j] == b'.') {
            j += 1;
        }
        let token = &text[i..j];
        let trimmed = token.trim_end_matches('.');
        let end = i + trimmed.len();
        match trimmed.parse::<f64>() {
            Ok(x) if trimmed.len() > 12 && (end == bytes.len() || !is_word_byte(bytes[end])) => out.push_str(&num(x)),
            _ => out.push_str(trimmed),
        }
        i = end;
    }
    out
}

fn is_word_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_concise() {
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(-1e300), "-1e300");
        assert_eq!(num(2.5e-9), "2.5e-9");
        assert_eq!(num(0.001), "0.001");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(1000.0), "1000");
        assert_eq!(num(123456789.0), "123456789");
        assert_eq!(num(f64::NAN), "NaN");
        let long = format!("dt = {} is out of range", 1e300);
        assert_eq!(concise_numbers(&long), "dt = 1e300 is out of range");
        let tiny = format!("x = {}", 1e-200);
        assert_eq!(concise_numbers(&tiny), "x = 1e-200");
        assert_eq!(concise_numbers("frame_00012.png at t = 0.003 s, RLEG1"), "frame_00012.png at t = 0.003 s, RLEG1");
        assert_eq!(concise_numbers("0.1234567890123456"), "0.1234567890123456", "a round-trip float stays");
        assert_eq!(concise_numbers("id abc123456789012345 ok"), "id abc123456789012345 ok", "not inside words");
    }

    #[test]
    fn long_text_is_clipped_in_the_middle() {
        let s = "a".repeat(10_000) + "END";
        let c = clip(&s, 100);
        assert!(c.chars().count() < 140, "{c}");
        assert!(c.ends_with("END") && c.contains("characters left out"), "{c}");
        assert_eq!(clip("short", 100), "short");
        let m = bounded_message(&format!("first\n{}\nlast", "x".repeat(1_000_000)));
        assert!(m.len() < 400 && m.starts_with("first\n") && m.ends_with("\nlast"), "{m}");
        let spaced = bounded_message(&"ab ".repeat(1_000_000));
        assert!(spaced.len() < MAX_LINE_CHARS + 100, "{}", spaced.len());
        let list = (0..100).map(|i| format!("metric_number_{i}")).collect::<Vec<_>>().join(", ");
        assert_eq!(bounded_message(&list), list, "a long list of short words is kept whole");
        let many = "line\n".repeat(100_000);
        assert!(bounded_message(&many).len() < MAX_MESSAGE_CHARS + 100);
    }
}
