//! Short error reasons for the file readers: a parser's message cut so that it never echoes a
//! huge input back (a leaf module: it names nothing else of the crate).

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
