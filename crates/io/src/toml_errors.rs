//! Errors in the TOML files rockdem reads (material files, test files), with everything
//! needed to fix them: the file, the line and column, the key path, the value as written,
//! what was expected, and the offending line with a caret under the offending text.
//!
//! The readers keep the byte span of every value they read; [`Source`] turns a span into a
//! position and a snippet, and finds which key a toml-parser error is about.

use crate::units::{self, Kind, UnitError};
use std::fmt;
use std::ops::Range;

/// A file that could not be read, with everything needed to fix it. The details are boxed
/// so that the `Result`s carrying it stay small.
#[derive(Clone, Debug, PartialEq)]
pub struct FileError(Box<ErrorDetails>);

/// Where and what a file error is.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorDetails {
    /// The file as the user named it.
    pub file: String,
    /// 1-based line and column of the offending text, when it is in the file.
    pub position: Option<(usize, usize)>,
    /// Key path such as `particles.radius_min`, when the error is about one key.
    pub key: Option<String>,
    /// The value as written in the file (or `… (default)` for a default).
    pub value: Option<String>,
    /// What was expected, or what went wrong.
    pub message: String,
    /// The offending line with a caret under the offending text.
    pub snippet: Option<String>,
}

impl FileError {
    /// The file, position, key, value and expectation, for callers that present them their
    /// own way.
    pub fn details(&self) -> &ErrorDetails {
        &self.0
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = &self.0;
        write!(f, "{}", d.file)?;
        if let Some((line, col)) = d.position {
            write!(f, ":{line}:{col}")?;
        }
        write!(f, ": ")?;
        match (&d.key, &d.value) {
            (Some(k), Some(v)) => write!(f, "{k} = {v}: ")?,
            (Some(k), None) => write!(f, "{k}: ")?,
            _ => {}
        }
        write!(f, "{}", d.message)?;
        if let Some(s) = &d.snippet {
            write!(f, "\n{s}")?;
        }
        Ok(())
    }
}

impl std::error::Error for FileError {}

/// A file's text and name, to turn spans into positions and snippets.
#[derive(Clone, Copy)]
pub struct Source<'a> {
    /// The whole text of the file.
    pub text: &'a str,
    /// The file as the user named it.
    pub file: &'a str,
}

impl Source<'_> {
    /// An error at `span` (if any) about `key`, with the value as written (if any).
    pub fn error(
        &self,
        span: Option<Range<usize>>,
        key: Option<&str>,
        value: Option<String>,
        message: String,
    ) -> FileError {
        let (position, snippet) = match span {
            Some(s) => (Some(self.position(s.start)), Some(self.snippet(s))),
            None => (None, None),
        };
        FileError(Box::new(ErrorDetails {
            file: self.file.to_string(),
            position,
            key: key.map(str::to_string),
            value,
            message,
            snippet,
        }))
    }

    /// An error about the value written at `span` for `key`; the value is quoted from the
    /// file.
    pub fn at(&self, span: Range<usize>, key: &str, message: String) -> FileError {
        let value = self.source(&span);
        self.error(Some(span), Some(key), Some(value), message)
    }

    /// An error about the key (its name, not its value) written at `span`.
    pub fn at_key(&self, span: Range<usize>, key: &str, message: String) -> FileError {
        self.error(Some(span), Some(key), None, message)
    }

    /// A quantity that could not be read, reported at its value.
    pub fn unit_error(&self, span: Range<usize>, key: &str, e: &UnitError) -> FileError {
        self.at(span, key, e.expectation())
    }

    /// 1-based line and column (in characters) of byte `offset`.
    pub fn position(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        (line, before[line_start..].chars().count() + 1)
    }

    /// The line holding `span`, numbered, with carets under the span's part of it.
    pub fn snippet(&self, span: Range<usize>) -> String {
        let start = span.start.min(self.text.len());
        let (line, col) = self.position(start);
        let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.text[start..].find('\n').map_or(self.text.len(), |i| start + i);
        let source = self.text[line_start..line_end].trim_end_matches('\r');
        let end = span.end.clamp(start, line_end);
        let width = self.text[start..end].chars().count().max(1);
        let gutter = line.to_string().len();
        format!(
            "{:gutter$} |\n{line} | {source}\n{:gutter$} | {}{}",
            "",
            "",
            " ".repeat(col - 1),
            "^".repeat(width)
        )
    }

    /// The text of `span` as written.
    pub fn source(&self, span: &Range<usize>) -> String {
        self.text.get(span.clone()).unwrap_or("").to_string()
    }

    /// A toml error, with the key path found from its span.
    pub fn toml_error(&self, e: &toml::de::Error, prefix: &str) -> FileError {
        let span = e.span();
        let (key, value) = match span.as_ref().and_then(|s| self.key_at(s)) {
            Some((key, true)) => (Some(key), span.as_ref().map(|s| self.source(s))),
            Some((key, false)) => (Some(key), None),
            None => (None, None),
        };
        let message = format!("{prefix}{}", e.message().trim_end());
        self.error(span, key.as_deref(), value, message)
    }

    /// The dotted path of the key whose name (`false`) or value (`true`) is at `span`.
    pub fn key_at(&self, span: &Range<usize>) -> Option<(String, bool)> {
        let doc = toml::de::DeTable::parse(self.text).ok()?;
        fn walk(table: &toml::de::DeTable<'_>, prefix: &str, span: &Range<usize>) -> Option<(String, bool)> {
            for (k, v) in table {
                let path = if prefix.is_empty() {
                    k.get_ref().to_string()
                } else {
                    format!("{prefix}.{k}", k = k.get_ref())
                };
                if k.span() == *span {
                    return Some((path, false));
                }
                if v.span() == *span {
                    return Some((path, true));
                }
                if let toml::de::DeValue::Table(t) = v.get_ref()
                    && let Some(found) = walk(t, &path, span)
                {
                    return Some(found);
                }
            }
            None
        }
        walk(doc.get_ref(), "", span)
    }
}

/// A configuration file read whole: its text, its name as the user gave it (for errors) and
/// the folder its relative paths start from.
pub struct ConfigFile {
    /// The whole text.
    pub text: String,
    /// The path as given.
    pub name: String,
    /// The folder holding it (`.` for a bare file name).
    pub base: std::path::PathBuf,
}

/// Reads the configuration file at `path`; `what` names it in the error ("test file").
pub fn read_config(path: &std::path::Path, what: &str) -> Result<ConfigFile, FileError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        Source { text: "", file: &name }.error(None, None, None, format!("cannot read the {what}: {e}"))
    })?;
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    Ok(ConfigFile { text, name, base })
}

/// A quantity of `kind` from a parsed TOML value: a number is SI, a string holds a number
/// and a unit. Anything else is refused with what was expected.
pub fn quantity(
    src: &Source<'_>,
    value: &toml::Spanned<toml::de::DeValue<'_>>,
    key: &str,
    kind: Kind,
) -> Result<f64, FileError> {
    use toml::de::DeValue;
    let span = value.span();
    let result = match value.get_ref() {
        DeValue::String(s) => units::parse(s, kind),
        DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
            Ok(v) => units::si(v as f64, kind),
            Err(_) => return Err(src.at(span, key, format!("expected {}: out of range", kind.expected()))),
        },
        DeValue::Float(f) => match f.as_str().parse::<f64>() {
            Ok(v) => units::si(v, kind),
            Err(_) => return Err(src.at(span, key, format!("expected {}", kind.expected()))),
        },
        other => {
            let unit_hint = if kind == Kind::Dimensionless { "" } else { " or a string with a unit" };
            return Err(src.at(
                span,
                key,
                format!("expected {}{unit_hint}, not {}", kind.expected(), other.type_str()),
            ));
        }
    };
    result.map_err(|e| src.unit_error(span, key, &e))
}
