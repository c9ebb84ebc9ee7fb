//! [`ScriptError`]: what went wrong in a student's script, where, in Portuguese.

use serde::{Deserialize, Serialize};

/// A place in the script, 1-based as an editor shows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Location {
    pub line: u32,
    pub column: u32,
}

/// A failure of a script: it did not compile, raised, ran out of a budget, or returned something
/// the env contract does not allow.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, thiserror::Error, utoipa::ToSchema)]
#[error("{}", self.text())]
pub struct ScriptError {
    /// Stable code: `syntax`, `missing`, `exception`, `ticks`, `memory`, `recursion`, `time`,
    /// `result`, `sequence`, `state`.
    pub code: String,
    /// What happened and what to do, in Portuguese, without the location.
    pub message: String,
    /// Where in the script, when known.
    pub location: Option<Location>,
    /// The line of the script at `location`, then a caret under its column.
    pub snippet: Option<String>,
    /// The interpreter's own words (English), for the curious.
    pub detail: Option<String>,
}

impl ScriptError {
    pub fn new(code: &str, message: impl Into<String>) -> ScriptError {
        ScriptError {
            code: code.to_string(),
            message: message.into(),
            location: None,
            snippet: None,
            detail: None,
        }
    }

    /// Points the error at `location` in `source`, quoting the line.
    pub fn at(mut self, source: &str, location: Option<Location>) -> ScriptError {
        if let Some(loc) = location {
            self.snippet = source.lines().nth(loc.line.saturating_sub(1) as usize).map(|line| {
                let caret: String = line
                    .chars()
                    .take(loc.column.saturating_sub(1) as usize)
                    .map(|c| if c == '\t' { '\t' } else { ' ' })
                    .collect();
                format!("{line}\n{caret}^")
            });
            self.location = Some(loc);
        }
        self
    }

    /// Points the error at `fallback` when it has no location of its own.
    pub fn located_or(self, source: &str, fallback: Option<Location>) -> ScriptError {
        if self.location.is_some() {
            self
        } else {
            self.at(source, fallback)
        }
    }

    pub fn with_detail(mut self, detail: impl Into<String>) -> ScriptError {
        self.detail = Some(detail.into());
        self
    }

    /// The location a message quoting [`ScriptError::text`] names, if any (the env checker
    /// embeds env errors in its findings).
    pub fn location_in(message: &str) -> Option<Location> {
        let rest = &message[message.find("linha ")? + "linha ".len()..];
        let (line, rest) = rest.split_once(", coluna ")?;
        let column: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
        Some(Location {
            line: line.parse().ok()?,
            column: column.parse().ok()?,
        })
    }

    /// The whole message: location, what happened, the quoted line.
    /// Where and what, on one line: `linha 3, coluna 5: …`.
    pub fn without_snippet(&self) -> String {
        match self.location {
            Some(l) => format!("linha {}, coluna {}: {}", l.line, l.column, self.message),
            None => self.message.clone(),
        }
    }

    pub fn text(&self) -> String {
        let mut out = self.without_snippet();
        if let Some(s) = &self.snippet {
            out.push('\n');
            out.push_str(s);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_names_the_line_and_quotes_it_with_a_caret() {
        let e = ScriptError::new("exception", "divisão por zero")
            .at("a = 1\n    b = a / 0\n", Some(Location { line: 2, column: 9 }));
        assert_eq!(
            e.text(),
            "linha 2, coluna 9: divisão por zero\n    b = a / 0\n        ^"
        );
    }
}
