//! Text that reaches a terminal or a file from outside: paths, values and file content
//! echoed in messages. Control characters are escaped, so one message stays one line and no
//! escape sequence reaches the terminal raw; excerpts are short.

/// `s` with every control character escaped (`\n`, `\t`, `\r`, `\e`, `\u{7f}`, …); other
/// characters, non-ASCII included, are kept.
pub fn oneline(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len() + 8);
    for ch in s.chars() {
        match ch {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{1b}' => out.push_str("\\e"),
            c if c.is_control() => out.push_str(&format!("\\u{{{:x}}}", u32::from(c))),
            c => out.push(c),
        }
    }
    out
}

/// At most `max` characters of `s`, escaped as by [`oneline`], with `…` when cut.
pub fn excerpt(s: &str, max: usize) -> String {
    let n = s.chars().count();
    if n <= max {
        oneline(s)
    } else {
        let mut cut: String = s.chars().take(max.saturating_sub(1)).collect();
        cut = oneline(&cut);
        cut.push('…');
        cut
    }
}

/// `s` made safe for XML text and attribute values: the five special characters as
/// entities and control characters (which XML 1.0 forbids) as visible escapes.
pub fn xml(s: &str) -> String {
    oneline(s)
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// `n` and the noun in the singular or the plural: `1 cell`, `2 cells`.
pub fn count(n: u64, singular: &str, plural: &str) -> String {
    if n == 1 {
        format!("1 {singular}")
    } else {
        format!("{n} {plural}")
    }
}

/// Why an operating-system call failed, in a few lowercase words ("no such file",
/// "permission denied", "no space left on device"), without the error number.
pub fn io_reason(e: &std::io::Error) -> String {
    use std::io::ErrorKind::*;
    // An error made with its own words (a folder that does not exist, a link not followed).
    if e.raw_os_error().is_none() && e.get_ref().is_some() {
        return oneline(&e.to_string());
    }
    match e.kind() {
        NotFound => "no such file".to_string(),
        PermissionDenied => "permission denied".to_string(),
        InvalidData => "not UTF-8 text".to_string(),
        _ => {
            let s = e.to_string();
            let s = s.split(" (os error").next().unwrap_or(&s);
            oneline(&s.to_lowercase())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_nothing_else() {
        assert_eq!(oneline("a\nb\u{1b}[31mc\té"), "a\\nb\\e[31mc\\té");
        assert_eq!(oneline("\u{7f}\u{0}"), "\\u{7f}\\u{0}");
        assert_eq!(oneline("plain [1, 2] ü"), "plain [1, 2] ü");
    }

    #[test]
    fn excerpts_are_short_and_marked() {
        assert_eq!(excerpt("root:x:0:0:root:/root:/bin/bash", 10), "root:x:0:…");
        assert_eq!(excerpt("short", 10), "short");
        assert_eq!(excerpt("a\nb", 10), "a\\nb");
    }

    #[test]
    fn xml_text_is_valid() {
        assert_eq!(xml("a<b&\"c\"\u{1b}"), "a&lt;b&amp;&quot;c&quot;\\e");
    }

    #[test]
    fn plurals() {
        assert_eq!(count(1, "cell", "cells"), "1 cell");
        assert_eq!(count(0, "cell", "cells"), "0 cells");
        assert_eq!(count(3, "sensor", "sensors"), "3 sensors");
    }
}
