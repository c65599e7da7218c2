//! The analysis crate's error type: one `thiserror` enum whose variants say what kind of thing went
//! wrong, so that a caller can `match` (bad input → exit code 2, a failed computation → 1).

use crate::model_file::RobotFileError;

/// An error of the std analyses (RVM maths, contact force, planner, robot files).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// An argument, option or value outside its valid range; the message names it.
    #[error("{0}")]
    InvalidInput(String),
    /// A description file (bar file) that cannot be read or is malformed; names the file, the
    /// section and the key.
    #[error("{path}: {reason}")]
    BadFile {
        /// The file (or `<string>`).
        path: String,
        /// What is wrong, naming the section and the key.
        reason: String,
    },
    /// A robot file (TOML or URDF) that was refused.
    #[error(transparent)]
    RobotFile(#[from] RobotFileError),
    /// An error of the core (non-finite input, invalid parameter, singular matrix, …).
    #[error(transparent)]
    Core(#[from] aerolink_core::Error),
    /// An optimisation solver (Clarabel) could not be set up or did not solve the problem.
    #[error("{problem}: {reason}")]
    Solver {
        /// The problem being solved (e.g. `"maximum contact force SOCP"`).
        problem: &'static str,
        /// The solver's status or setup error.
        reason: String,
    },
    /// A computation failed on valid input (no convergence, a singular block, a non-finite
    /// result, an empty search); the message names the computation.
    #[error("{0}")]
    Failed(String),
}

impl AnalysisError {
    /// An error caused by bad input (the message names the input).
    pub fn input(message: impl Into<String>) -> Self {
        Self::InvalidInput(message.into())
    }

    /// A computation that failed (the message names the computation).
    pub fn failure(message: impl Into<String>) -> Self {
        Self::Failed(message.into())
    }

    /// True when the input was at fault (bad file, bad value), false for a failed computation.
    pub fn bad_input(&self) -> bool {
        use aerolink_core::Error as E;
        match self {
            Self::InvalidInput(_) | Self::BadFile { .. } | Self::RobotFile(_) => true,
            Self::Core(e) => matches!(
                e,
                E::NonFinite { .. }
                    | E::InvalidParameter { .. }
                    | E::WrongLength { .. }
                    | E::OutOfLimits { .. }
            ),
            Self::Solver { .. } | Self::Failed(_) => false,
        }
    }
}

/// Longest word kept whole in a reader's message; a longer one (a huge number, string or key
/// echoed by a parser) is cut to this many characters and `…`.
const MAX_WORD: usize = 60;
/// Longest reason kept from a parser's message, in characters.
const MAX_REASON: usize = 400;

/// `message` with every word longer than [`MAX_WORD`] characters cut, and the whole cut to
/// [`MAX_REASON`] characters: a parser's message must not echo a huge input back.
pub(crate) fn shorten(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(MAX_REASON + 8));
    let mut chars = 0;
    for (i, word) in message.split(' ').enumerate() {
        if i > 0 {
            out.push(' ');
            chars += 1;
        }
        let n = word.chars().count();
        if n > MAX_WORD {
            out.extend(word.chars().take(MAX_WORD));
            out.push('…');
            chars += MAX_WORD + 1;
        } else {
            out.push_str(word);
            chars += n;
        }
        if chars > MAX_REASON {
            let cut: String = out.chars().take(MAX_REASON).collect();
            return cut + "…";
        }
    }
    out
}

/// A TOML reader's error in one short line: `line L, column C: what (key a.b)`. The `toml`
/// crate's own display quotes the whole offending line and its message may quote the whole
/// value, so both are left out or cut ([`shorten`]); the key path is kept.
pub(crate) fn toml_reason(e: &toml::de::Error, text: &str) -> String {
    let message = shorten(e.message().trim());
    // The key path is shown by `Display` only without the input: `message\nin `a.b`\n`.
    let mut bare = e.clone();
    bare.set_input(None);
    let shown = bare.to_string();
    let key = shown
        .strip_prefix(e.message())
        .and_then(|rest| rest.trim().strip_prefix("in `"))
        .and_then(|rest| rest.strip_suffix('`'))
        .map(|k| format!(" (key {})", shorten(k)))
        .unwrap_or_default();
    let at = match e.span() {
        Some(span) => {
            let start = span.start.min(text.len());
            let before = text.as_bytes().get(..start).unwrap_or_default();
            let line = 1 + before.iter().filter(|b| **b == b'\n').count();
            let line_start = before
                .iter()
                .rposition(|b| *b == b'\n')
                .map_or(0, |p| p + 1);
            let column = 1 + String::from_utf8_lossy(&before[line_start..])
                .chars()
                .count();
            format!("line {line}, column {column}: ")
        }
        None => String::new(),
    };
    format!("{at}{message}{key}")
}
