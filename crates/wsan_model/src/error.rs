//! Config errors people can act on: what failed, where (file:line:col), which key, and what
//! was expected — in the user's words, one line each.

use std::fmt;
use std::ops::Range;

use crate::text::{excerpt, oneline};

/// A scenario (or sweep) file that cannot be used, located as precisely as possible.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct ConfigError {
    /// The file the text came from, as the user named it.
    pub file: String,
    /// 1-based line and column, where the fault has a place in the text.
    pub pos: Option<(usize, usize)>,
    /// The dotted key at fault (`fire.wind.strength`, `actors.0.speed_mps`), when one is.
    pub key: Option<String>,
    /// What is wrong, naming the key.
    pub what: String,
    /// What was expected instead.
    pub expected: Option<String>,
    /// A hint such as a did-you-mean.
    pub hint: Option<String>,
}

impl ConfigError {
    /// An error in `file` with nothing located yet.
    pub fn new(file: &str, what: impl Into<String>) -> Self {
        ConfigError {
            file: file.to_string(),
            pos: None,
            key: None,
            what: what.into(),
            expected: None,
            hint: None,
        }
    }

    /// The same error with an expectation.
    pub fn expected(mut self, e: impl Into<String>) -> Self {
        self.expected = Some(e.into());
        self
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&oneline(&self.what))?;
        match self.pos {
            Some((l, c)) => write!(f, " at {}:{l}:{c}", oneline(&self.file))?,
            None => write!(f, " in {}", oneline(&self.file))?,
        }
        if let Some(e) = &self.expected {
            write!(f, " (expected {})", oneline(e))?;
        }
        if let Some(h) = &self.hint {
            write!(f, "; {}", oneline(h))?;
        }
        Ok(())
    }
}

/// 1-based line and column of a byte offset in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.bytes().filter(|b| *b == b'\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.chars().count(), |i| before[i + 1..].chars().count())
        + 1;
    (line, col)
}

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    /// A key of a table.
    Key(String),
    /// An index into an array.
    Index(usize),
}

impl From<&str> for Seg {
    fn from(k: &str) -> Self {
        Seg::Key(k.to_string())
    }
}

impl From<usize> for Seg {
    fn from(i: usize) -> Self {
        Seg::Index(i)
    }
}

/// Builds a key path from its pieces: `path!["actors", 0, "start"]` (an array of [`Seg`]).
#[macro_export]
macro_rules! path {
    ($($seg:expr),* $(,)?) => {
        [$($crate::error::Seg::from($seg)),*]
    };
}

/// Renders a key path the way sweeps address keys: `actors.0.speed_mps`.
pub fn dotted(path: &[Seg]) -> String {
    let mut s = String::new();
    for (i, seg) in path.iter().enumerate() {
        if i > 0 {
            s.push('.');
        }
        match seg {
            Seg::Key(k) => s.push_str(k),
            Seg::Index(n) => s.push_str(&n.to_string()),
        }
    }
    s
}

/// Splits a dotted key into its path (numbers index arrays).
pub fn undotted(key: &str) -> Vec<Seg> {
    key.split('.')
        .map(|p| match p.parse::<usize>() {
            Ok(i) => Seg::Index(i),
            Err(_) => Seg::Key(p.to_string()),
        })
        .collect()
}

/// Finds the byte span of the value at `path` in a TOML text (or of the nearest enclosing
/// key that has one), if the text parses.
pub fn locate(text: &str, path: &[Seg]) -> Option<Range<usize>> {
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    descend_item(doc.as_item(), path)
}

fn descend_table(t: &toml_edit::Table, rest: &[Seg]) -> Option<Range<usize>> {
    match rest.split_first() {
        None => t.span(),
        Some((Seg::Key(k), tail)) => {
            let item = t.get(k)?;
            let key_span = t.key(k).and_then(|k| k.span());
            descend_item(item, tail).or(key_span)
        }
        Some((Seg::Index(_), _)) => None,
    }
}

fn descend_value(v: &toml_edit::Value, rest: &[Seg]) -> Option<Range<usize>> {
    use toml_edit::Value;
    match (rest.split_first(), v) {
        (None, v) => v.span(),
        (Some((Seg::Index(i), tail)), Value::Array(a)) => {
            let inner = a.get(*i)?;
            descend_value(inner, tail).or(inner.span())
        }
        (Some((Seg::Key(k), tail)), Value::InlineTable(t)) => {
            let inner = t.get(k)?;
            let key_span = t.key(k).and_then(|k| k.span());
            descend_value(inner, tail).or(key_span)
        }
        _ => v.span(),
    }
}

fn descend_item(item: &toml_edit::Item, rest: &[Seg]) -> Option<Range<usize>> {
    use toml_edit::Item;
    match item {
        Item::Table(t) => descend_table(t, rest),
        Item::Value(v) => descend_value(v, rest),
        Item::ArrayOfTables(a) => match rest.split_first() {
            Some((Seg::Index(i), tail)) => descend_table(a.get(*i)?, tail),
            _ => a.span(),
        },
        Item::None => None,
    }
}

fn within(span: Option<Range<usize>>, offset: usize) -> bool {
    span.is_some_and(|s| s.start <= offset && offset < s.end.max(s.start + 1))
}

/// The key path of the innermost key or value of a TOML text whose span holds byte
/// `offset` (a table header counts as its table): where a parse error points.
pub fn path_at(text: &str, offset: usize) -> Vec<Seg> {
    let Ok(doc) = toml_edit::ImDocument::parse(text) else {
        return Vec::new();
    };
    let mut path = Vec::new();
    table_at(doc.as_table(), offset, &mut path);
    path
}

fn table_at(t: &toml_edit::Table, offset: usize, path: &mut Vec<Seg>) -> bool {
    use toml_edit::Item;
    for (k, item) in t.iter() {
        path.push(Seg::Key(k.to_string()));
        if within(t.key(k).and_then(|k| k.span()), offset) {
            return true;
        }
        let found = match item {
            Item::Value(v) => value_at(v, offset, path),
            Item::Table(sub) => table_at(sub, offset, path) || within(sub.span(), offset),
            Item::ArrayOfTables(a) => a.iter().enumerate().any(|(i, sub)| {
                path.push(Seg::Index(i));
                if table_at(sub, offset, path) || within(sub.span(), offset) {
                    return true;
                }
                path.pop();
                false
            }),
            Item::None => false,
        };
        if found {
            return true;
        }
        path.pop();
    }
    false
}

fn value_at(v: &toml_edit::Value, offset: usize, path: &mut Vec<Seg>) -> bool {
    use toml_edit::Value;
    if !within(v.span(), offset) {
        return false;
    }
    match v {
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                if value_at(x, offset, path) {
                    return true;
                }
                path.pop();
            }
        }
        Value::InlineTable(t) => {
            for (k, x) in t.iter() {
                path.push(Seg::Key(k.to_string()));
                if within(t.key(k).and_then(|k| k.span()), offset) || value_at(x, offset, path) {
                    return true;
                }
                path.pop();
            }
        }
        _ => {}
    }
    true
}

/// The closest option by edit distance, if it is close enough to be a likely typo.
pub fn did_you_mean(word: &str, options: &[String]) -> Option<String> {
    options
        .iter()
        .map(|o| (strsim::damerau_levenshtein(word, o), o))
        .filter(|(d, o)| *d <= (o.len().max(word.len()) / 3).max(2))
        .min_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(b.1)))
        .map(|(_, o)| o.clone())
}

/// The words a serde message lists in backticks: "expected one of `a`, `b`" → [a, b].
fn backticked(tail: &str) -> Vec<String> {
    tail.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// What a serde type name means to someone writing the file.
fn expected_words(expected: &str, key: &str) -> String {
    let e = expected.trim();
    if let Some(name) = e.strip_prefix("struct ") {
        return match name {
            "RawWind" => "a table like { to_deg = 90.0, strength = 0.5 }".into(),
            "RawIgnition" => "a table like { cell = [3, 17], at_s = 0.0 }".into(),
            "RawChange" => {
                "a table like { cell = [5, 5], at_s = 60.0, becomes = \"blocked\" }".into()
            }
            _ => format!("a table [{key}]"),
        };
    }
    match e {
        "i64" | "u64" | "i32" | "u32" | "usize" | "an integer" => "a whole number".into(),
        "f64" | "f32" | "a float" => "a number".into(),
        "a boolean" | "bool" => "true or false".into(),
        "a string" | "a borrowed string" => "a string in quotes".into(),
        "an array of length 2" => "a cell [row, col]".into(),
        "a sequence" => "a list [ … ]".into(),
        "a map" => "a table".into(),
        other => other.trim_matches('`').to_string(),
    }
}

/// A value serde names as unexpected ("string \"20\"", "integer `5`") in TOML words.
fn found_words(unexpected: &str) -> String {
    let u = unexpected.trim();
    let strip = |s: &str| s.trim_matches('`').to_string();
    if let Some(v) = u.strip_prefix("string ") {
        format!("the string {v}")
    } else if let Some(v) = u.strip_prefix("integer ") {
        format!("the whole number {}", strip(v))
    } else if let Some(v) = u.strip_prefix("floating point ") {
        format!("the number {}", strip(v))
    } else if let Some(v) = u.strip_prefix("boolean ") {
        strip(v)
    } else {
        match u {
            "sequence" => "a list".into(),
            "map" => "a table".into(),
            other => other.to_string(),
        }
    }
}

/// Turns a toml/serde error into a located one-line [`ConfigError`] naming the full dotted
/// key, in the user's words, with a did-you-mean.
pub fn toml_error(text: &str, file: &str, e: &toml::de::Error) -> ConfigError {
    let offset = e.span().map(|s| s.start);
    let pos = offset.map(|o| line_col(text, o));
    let mut path = offset.map(|o| path_at(text, o)).unwrap_or_default();
    let msg = oneline(e.message().trim());
    let mut err = ConfigError {
        pos,
        ..ConfigError::new(file, msg.clone())
    };
    // serde: "unknown field `obstacle`, expected one of `rows`, `cols`" / "expected `rows`"
    // (read from the message as it is, so a key holding a control character compares
    // equal to the one in the path; it is escaped where it is printed).
    if let Some(rest) = e.message().trim().strip_prefix("unknown field `") {
        if let Some((key, tail)) = rest.split_once('`') {
            if path.last() != Some(&Seg::Key(key.to_string())) {
                path.push(Seg::Key(key.to_string()));
            }
            let options = backticked(tail);
            let full = dotted(&path);
            err.what = format!("unknown key '{}'", excerpt(&full, 80));
            if !options.is_empty() {
                err.expected = Some(format!("one of: {}", options.join(", ")));
            }
            if let Some(best) = did_you_mean(key, &options) {
                err.hint = Some(format!("did you mean '{best}'?"));
            }
            err.key = Some(full);
        }
    } else if let Some(rest) = msg.strip_prefix("unknown variant `") {
        if let Some((val, tail)) = rest.split_once('`') {
            let options = backticked(tail);
            let full = dotted(&path);
            err.what = if full.is_empty() {
                format!("unknown value \"{}\"", excerpt(val, 40))
            } else {
                format!("unknown value \"{}\" for '{full}'", excerpt(val, 40))
            };
            err.expected = Some(format!("one of: {}", options.join(", ")));
            if let Some(best) = did_you_mean(val, &options) {
                err.hint = Some(format!("did you mean \"{best}\"?"));
            }
            err.key = (!full.is_empty()).then_some(full);
        }
    } else if let Some(rest) = msg.strip_prefix("invalid type: ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
        let full = dotted(&path);
        err.what = if full.is_empty() {
            format!("invalid value: {}", found_words(found))
        } else {
            format!("invalid value for '{full}': {}", found_words(found))
        };
        if !expected.is_empty() {
            err.expected = Some(expected_words(expected, &full));
        }
        err.key = (!full.is_empty()).then_some(full);
    } else if let Some(rest) = msg.strip_prefix("invalid length ") {
        let full = dotted(&path);
        let (n, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
        err.what = format!("invalid value for '{full}': a list of {n} entries");
        if !expected.is_empty() {
            err.expected = Some(expected_words(expected, &full));
        }
        err.key = (!full.is_empty()).then_some(full);
    } else if let Some(field) = msg
        .strip_prefix("missing field `")
        .and_then(|r| r.split_once('`'))
        .map(|(f, _)| f.to_string())
    {
        let full = dotted(&path);
        err.what = if full.is_empty() {
            format!("missing key '{field}'")
        } else {
            format!("missing key '{field}' in '{full}'")
        };
        err.key = Some(if full.is_empty() {
            field
        } else {
            format!("{full}.{field}")
        });
    } else if let Some((what, exp)) = msg.split_once(", expected ") {
        err.what = what.to_string();
        err.expected = Some(exp.to_string());
    } else if let Some(o) = offset {
        // A syntax error: the parser's words (several lines, in backticks) said as a person
        // would, naming the key being written.
        let (what, expected, key) = syntax_words(text, o, e.message());
        err.what = what;
        err.expected = expected;
        err.key = key;
    }
    err
}

/// The key whose value is written at `offset` of TOML `text` that does not parse, dotted
/// with the table it is in: the last `key =` at or before the offset, and the last table
/// header before that.
fn key_before(text: &str, offset: usize) -> Option<(String, bool)> {
    let upto = &text[..offset.min(text.len())];
    let mut key = None;
    let mut table = String::new();
    let line_start = upto.rfind('\n').map_or(0, |i| i + 1);
    for (start, line) in line_starts(upto) {
        let t = line.trim_start();
        if t.starts_with('[') {
            // The table the key is in (a header after no key found yet is not its table).
            if key.is_some() {
                let name = t.trim_start_matches('[');
                let name = name.split(']').next().unwrap_or(name).trim();
                table = name.replace(['"', '\''], "");
                break;
            }
            continue;
        }
        if key.is_none() {
            if let Some((k, _)) = t.split_once('=') {
                let k = k.trim().replace(['"', '\''], "");
                if !k.is_empty() && !k.starts_with('#') {
                    key = Some((k, start == line_start));
                }
            }
        }
    }
    let (k, same_line) = key?;
    Some((
        if table.is_empty() {
            k
        } else {
            format!("{table}.{k}")
        },
        same_line,
    ))
}

/// Each line of `text` with its offset, last first.
fn line_starts(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut starts: Vec<usize> = vec![0];
    starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
    starts
        .into_iter()
        .rev()
        .map(move |s| (s, text[s..].split('\n').next().unwrap_or("")))
}

/// What a TOML syntax error means, in words: (what, expected, key).
fn syntax_words(
    text: &str,
    offset: usize,
    message: &str,
) -> (String, Option<String>, Option<String>) {
    let first = message.lines().next().unwrap_or("").trim();
    let key = key_before(text, offset);
    let line_start = text[..offset.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let line = text[line_start..].split('\n').next().unwrap_or("");
    let after_eq = line
        .split_once('=')
        .map(|(_, v)| v.split('#').next().unwrap_or("").trim());
    let name = key.as_ref().map(|(k, _)| excerpt(k, 60));
    let on_line = key.as_ref().is_some_and(|(_, same)| *same);
    let of = |n: &Option<String>| n.as_ref().map_or(String::new(), |k| format!(" for '{k}'"));
    let values = "a number, a \"string\", true or false, a [list] or an { inline = table }";
    let (what, expected) = if on_line && after_eq == Some("") {
        // In the words of the line, and the full key when it is in a table.
        let written = line.split_once('=').map_or("", |(k, _)| k.trim());
        let full = name.clone().unwrap_or_default();
        let within = if full == written.replace(['"', '\''], "") {
            String::new()
        } else {
            format!(" (key '{full}')")
        };
        (
            format!(
                "a value is missing after '{} ='{within}",
                excerpt(written, 60)
            ),
            Some(values.to_string()),
        )
    } else if first.starts_with("number too large") {
        (
            format!("the number{} is too large", of(&name)),
            Some("a whole number from -9223372036854775808 to 9223372036854775807".to_string()),
        )
    } else if first.starts_with("invalid basic string")
        || first.starts_with("invalid literal string")
    {
        (
            format!("a string{} is not closed on its line", of(&name)),
            Some("its closing quote before the end of the line".to_string()),
        )
    } else if first.starts_with("invalid table header") {
        (
            "a table header is not closed".to_string(),
            Some("']' after its name".to_string()),
        )
    } else if first.starts_with("invalid array") {
        (
            format!("a list{} is not closed", of(&name)),
            Some("']' after its last entry".to_string()),
        )
    } else if first.starts_with("invalid inline table") {
        (
            format!("an inline table{} is not closed", of(&name)),
            Some("'}' after its last entry, all on one line".to_string()),
        )
    } else if first.starts_with("expected newline") {
        (
            format!("something follows the value{} on its line", of(&name)),
            Some("one value per line, then a new line or a # comment".to_string()),
        )
    } else if first.starts_with("duplicate key") {
        let k = backticked(first);
        let full = match (k.first(), k.get(1)) {
            (Some(k), Some(t)) => format!("{t}.{k}"),
            (Some(k), None) => k.clone(),
            _ => String::new(),
        };
        (format!("key '{}' is given twice", excerpt(&full, 60)), None)
    } else if first.starts_with("invalid integer")
        || first.starts_with("invalid float")
        || first.starts_with("invalid number")
    {
        (
            format!("an invalid number{}", of(&name)),
            Some("a number such as 5, -2.5 or 1e-3".to_string()),
        )
    } else {
        let words = oneline(&message.replace('`', "'").replace('\n', "; "));
        (
            format!("{}{}", words.trim_end_matches("; "), of(&name)),
            None,
        )
    };
    (what, expected, key.map(|(k, _)| k))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        let t = "a = 1\nbb = 2\n";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 6), (2, 1));
        assert_eq!(line_col(t, 11), (2, 6));
    }

    #[test]
    fn locates_nested_values() {
        let t = "[grid]\nrows = 5\nobstacles = [[1, 2], [3, 4]]\n\n[[actors]]\nspeed_mps = 1\n\n[[actors]]\nspeed_mps = -1\n";
        let at = |p: &[Seg]| line_col(t, locate(t, p).expect("found").start);
        assert_eq!(at(&path!["grid", "rows"]), (2, 8));
        assert_eq!(at(&path!["grid", "obstacles", 1]), (3, 22));
        assert_eq!(at(&path!["actors", 1, "speed_mps"]), (9, 13));
    }

    #[test]
    fn the_path_at_an_offset_names_the_innermost_key() {
        let t = "[grid]\nrows = 5\n[fire]\nwind = { to_deg = 1, strenght = 2 }\n[[actors]]\n[[actors]]\nspeed = 3\n";
        let at = |needle: &str| dotted(&path_at(t, t.find(needle).expect("in text")));
        assert_eq!(at("rows"), "grid.rows");
        assert_eq!(at("strenght"), "fire.wind.strenght");
        assert_eq!(at("2 }"), "fire.wind.strenght");
        assert_eq!(at("speed"), "actors.1.speed");
    }

    #[test]
    fn syntax_errors_are_said_in_words_naming_the_key() {
        let said = |t: &str| {
            let e = toml::from_str::<toml::Table>(t).expect_err("bad TOML");
            let c = toml_error(t, "s.toml", &e);
            (c.what.clone(), c.to_string())
        };
        let (what, all) = said("[grid]\nrows = 5\ncols =\n");
        assert_eq!(what, "a value is missing after 'cols =' (key 'grid.cols')");
        assert!(all.contains("s.toml:3:7"), "{all}");
        assert!(!all.contains('`') && !all.contains("\\n"), "{all}");
        assert!(said("[grid]\nrows = 99999999999999999999\n")
            .0
            .contains("'grid.rows' is too large"));
        assert!(said("[grid]\ncols = \"abc\n")
            .0
            .contains("'grid.cols' is not closed"));
        assert!(said("[grid]\nrows = 5 6\n")
            .0
            .contains("follows the value for 'grid.rows'"));
        assert!(said("[grid\nrows = 5\n")
            .0
            .contains("table header is not closed"));
        assert_eq!(
            said("[grid]\nrows = 5\nrows = 6\n").0,
            "key 'grid.rows' is given twice"
        );
        assert!(said("[grid]\nobstacles = [[1,2], [3,4\n")
            .0
            .contains("list for 'grid.obstacles' is not closed"));
        let (_, all) = said("[axes]\n\"fleet.size\" = [18446744073709551615]\n");
        assert!(all.contains("'axes.fleet.size'"), "{all}");
    }

    #[test]
    fn dotted_and_undotted_round_trip() {
        let p = undotted("actors.0.speed_mps");
        assert_eq!(p, path!["actors", 0, "speed_mps"]);
        assert_eq!(dotted(&p), "actors.0.speed_mps");
    }
}
