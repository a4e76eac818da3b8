//! Config errors people can act on: what failed, where (file:line:col), what was expected.

use std::fmt;
use std::ops::Range;

/// A scenario (or sweep) file that cannot be used, located as precisely as possible.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct ConfigError {
    /// The file the text came from, as the user named it.
    pub file: String,
    /// 1-based line and column, where the fault has a place in the text.
    pub pos: Option<(usize, usize)>,
    /// What is wrong, naming the key.
    pub what: String,
    /// What was expected instead.
    pub expected: Option<String>,
    /// A hint such as a did-you-mean.
    pub hint: Option<String>,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.what)?;
        match self.pos {
            Some((l, c)) => write!(f, " at {}:{l}:{c}", self.file)?,
            None => write!(f, " in {}", self.file)?,
        }
        if let Some(e) = &self.expected {
            write!(f, " (expected {e})")?;
        }
        if let Some(h) = &self.hint {
            write!(f, "; {h}")?;
        }
        Ok(())
    }
}

/// 1-based line and column of a byte offset in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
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
    Key(&'static str),
    /// An index into an array.
    Index(usize),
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
        assert_eq!(at(&[Seg::Key("grid"), Seg::Key("rows")]), (2, 8));
        assert_eq!(
            at(&[Seg::Key("grid"), Seg::Key("obstacles"), Seg::Index(1)]),
            (3, 22)
        );
        assert_eq!(
            at(&[Seg::Key("actors"), Seg::Index(1), Seg::Key("speed_mps")]),
            (9, 13)
        );
    }
}
