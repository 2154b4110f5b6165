//! Diagnostics for bad descriptions: file, key, line and column, with a source snippet.

use std::fmt;

/// How many characters of a long source line a snippet shows on each side of the marked
/// region.
const SNIPPET_CONTEXT: usize = 60;

/// The longest message a diagnostic keeps, in characters.
pub const MAX_MESSAGE_CHARS: usize = 400;

/// An error in a description file, located as precisely as the input allows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Path of the file as given by the caller.
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column in characters, when known.
    pub column: Option<usize>,
    /// The key or element the error is about, e.g. `mass.q1.q2`.
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
    /// The shown part of the offending source line, the marker's offset into it and the
    /// width of the marked region, in characters.
    snippet: Option<Box<(String, usize, usize)>>,
}

impl Diagnostic {
    /// A diagnostic about the whole file.
    ///
    /// A message longer than [`MAX_MESSAGE_CHARS`] (a parser may quote a whole value) is
    /// cut there and ends in `…`.
    pub fn new(file: &str, message: impl Into<String>) -> Diagnostic {
        let mut message = message.into();
        if let Some((cut, _)) = message.char_indices().nth(MAX_MESSAGE_CHARS) {
            message.truncate(cut);
            message.push('…');
        }
        Diagnostic {
            file: file.to_string(),
            line: None,
            column: None,
            key: None,
            message,
            snippet: None,
        }
    }

    /// Names the key or element.
    pub fn with_key(mut self, key: impl Into<String>) -> Diagnostic {
        self.key = Some(key.into());
        self
    }

    /// Locates the diagnostic at byte range `span` of `source`.
    pub fn at(mut self, source: &str, span: std::ops::Range<usize>) -> Diagnostic {
        // Spans computed inside strings with escapes may not land on character boundaries:
        // move them back to the nearest boundary instead of slicing inside a character.
        let floor = |mut i: usize| {
            i = i.min(source.len());
            while !source.is_char_boundary(i) {
                i -= 1;
            }
            i
        };
        let start = floor(span.start);
        let end = floor(span.end.max(start));
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let width = source[start..end.min(line_end)].chars().count().max(1);
        self.line = Some(line);
        self.column = Some(column);
        // Long lines (a generated expression can be one line of megabytes) are shown as a
        // window of the line around the marked region.
        let text = source[line_start..line_end].trim_end_matches('\r');
        let before: Vec<char> = text[..start - line_start].chars().collect();
        let skip = before.len().saturating_sub(SNIPPET_CONTEXT);
        let mut shown: String = if skip > 0 {
            "…".to_string()
        } else {
            String::new()
        };
        shown.extend(&before[skip..]);
        let pad = shown.chars().count();
        let width = width.min(SNIPPET_CONTEXT);
        let mut rest = text[start - line_start..].chars();
        shown.extend(rest.by_ref().take(width + SNIPPET_CONTEXT));
        if rest.next().is_some() {
            shown.push('…');
        }
        self.snippet = Some(Box::new((shown, pad, width)));
        self
    }

    /// `file:line:col` (or as much of it as is known).
    pub fn location(&self) -> String {
        match (self.line, self.column) {
            (Some(l), Some(c)) => format!("{}:{l}:{c}", self.file),
            (Some(l), None) => format!("{}:{l}", self.file),
            _ => self.file.clone(),
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.location())?;
        if let Some(k) = &self.key {
            write!(f, "`{k}`: ")?;
        }
        write!(f, "{}", self.message)?;
        if let (Some(snippet), Some(line)) = (&self.snippet, self.line) {
            let (text, pad, width) = &**snippet;
            let gutter = " ".repeat(line.to_string().len());
            write!(
                f,
                "\n{gutter} |\n{line} | {text}\n{gutter} | {}{}",
                " ".repeat(*pad),
                "^".repeat(*width),
            )?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}
