//! Tokens of the POV-Ray SDL subset: numbers, identifiers and keywords, directives (`#declare`),
//! strings (only to name them in errors) and punctuation. Comments (`//`, nested `/* */`) are
//! skipped here.

use super::error::{ErrorKind, Span};

/// One token and where it sits in the source.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    pub kind: Tok,
    pub span: Span,
}

/// Token kinds.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    Number(f64),
    Ident(String),
    /// `#name` (the name without `#`).
    Directive(String),
    Str,
    LBrace,
    RBrace,
    LAngle,
    RAngle,
    LParen,
    RParen,
    Comma,
    Semicolon,
    Plus,
    Minus,
    Star,
    Slash,
    Equals,
    Eof,
}

impl Tok {
    /// How an error message names this token.
    pub fn describe(&self) -> String {
        match self {
            Tok::Number(v) => format!("number `{v}`"),
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Directive(s) => format!("`#{s}`"),
            Tok::Str => "a string".to_string(),
            Tok::LBrace => "`{`".to_string(),
            Tok::RBrace => "`}`".to_string(),
            Tok::LAngle => "`<`".to_string(),
            Tok::RAngle => "`>`".to_string(),
            Tok::LParen => "`(`".to_string(),
            Tok::RParen => "`)`".to_string(),
            Tok::Comma => "`,`".to_string(),
            Tok::Semicolon => "`;`".to_string(),
            Tok::Plus => "`+`".to_string(),
            Tok::Minus => "`-`".to_string(),
            Tok::Star => "`*`".to_string(),
            Tok::Slash => "`/`".to_string(),
            Tok::Equals => "`=`".to_string(),
            Tok::Eof => "end of file".to_string(),
        }
    }
}

/// A lexing failure: kind, message, where, and the label under the caret.
pub(crate) type LexError = (ErrorKind, String, Span, String);

/// Splits `src` into tokens, ending with [`Tok::Eof`].
pub(crate) fn tokenize(src: &str) -> Result<Vec<Token>, LexError> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0usize;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if c == b'/' && bytes.get(i + 1) == Some(&b'*') {
            // POV-Ray block comments nest.
            let start = i;
            let mut depth = 0usize;
            loop {
                if i >= bytes.len() {
                    return Err((
                        ErrorKind::Syntax,
                        "unterminated block comment".to_string(),
                        Span::new(start, 2),
                        "comment starts here".to_string(),
                    ));
                }
                if bytes[i] == b'/' && bytes.get(i + 1) == Some(&b'*') {
                    depth += 1;
                    i += 2;
                } else if bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            continue;
        }
        let start = i;
        let single = |kind: Tok| Token {
            kind,
            span: Span::new(start, 1),
        };
        let tok = match c {
            b'{' => single(Tok::LBrace),
            b'}' => single(Tok::RBrace),
            b'<' => single(Tok::LAngle),
            b'>' => single(Tok::RAngle),
            b'(' => single(Tok::LParen),
            b')' => single(Tok::RParen),
            b',' => single(Tok::Comma),
            b';' => single(Tok::Semicolon),
            b'+' => single(Tok::Plus),
            b'-' => single(Tok::Minus),
            b'*' => single(Tok::Star),
            b'/' => single(Tok::Slash),
            b'=' => single(Tok::Equals),
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    i += 1;
                }
                if i >= bytes.len() || bytes[i] != b'"' {
                    return Err((
                        ErrorKind::Syntax,
                        "unterminated string".to_string(),
                        Span::new(start, 1),
                        "string starts here".to_string(),
                    ));
                }
                i += 1;
                out.push(Token {
                    kind: Tok::Str,
                    span: Span::new(start, i - start),
                });
                continue;
            }
            b'#' => {
                i += 1;
                while i < bytes.len() && (bytes[i] == b' ' || bytes[i] == b'\t') {
                    i += 1;
                }
                let name_start = i;
                while i < bytes.len() && is_ident_char(bytes[i]) {
                    i += 1;
                }
                if name_start == i {
                    return Err((
                        ErrorKind::Syntax,
                        "`#` must be followed by a directive name such as `#declare`".to_string(),
                        Span::new(start, 1),
                        "directive name missing".to_string(),
                    ));
                }
                let name = src[name_start..i].to_string();
                out.push(Token {
                    kind: Tok::Directive(name),
                    span: Span::new(start, i - start),
                });
                continue;
            }
            b'0'..=b'9' | b'.' => {
                let (value, len) = lex_number(&src[i..]).ok_or_else(|| {
                    (
                        ErrorKind::Syntax,
                        "malformed number".to_string(),
                        Span::new(start, 1),
                        "not a number".to_string(),
                    )
                })?;
                i += len;
                if !value.is_finite() {
                    return Err((
                        ErrorKind::NonFinite,
                        "number is too large to represent (not finite)".to_string(),
                        Span::new(start, len),
                        "overflows f64".to_string(),
                    ));
                }
                out.push(Token {
                    kind: Tok::Number(value),
                    span: Span::new(start, len),
                });
                continue;
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                while i < bytes.len() && is_ident_char(bytes[i]) {
                    i += 1;
                }
                out.push(Token {
                    kind: Tok::Ident(src[start..i].to_string()),
                    span: Span::new(start, i - start),
                });
                continue;
            }
            _ => {
                let ch = src[i..].chars().next().unwrap_or('?');
                return Err((
                    ErrorKind::Syntax,
                    format!("unexpected character {ch:?}"),
                    Span::new(start, ch.len_utf8()),
                    "not part of the scene language subset".to_string(),
                ));
            }
        };
        i += 1;
        out.push(tok);
    }
    out.push(Token {
        kind: Tok::Eof,
        span: Span::new(src.len(), 0),
    });
    Ok(out)
}

fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Longest POV-Ray float literal at the start of `s` (`1`, `1.5`, `.5`, `2.`, `1e-3`).
fn lex_number(s: &str) -> Option<(f64, usize)> {
    let b = s.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - start
    };
    let int_digits = digits(&mut i);
    let mut frac_digits = 0;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        frac_digits = digits(&mut i);
    }
    if int_digits + frac_digits == 0 {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let exp_start = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > exp_start {
            i = j;
        }
    }
    s[..i].parse::<f64>().ok().map(|v| (v, i))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_nested_comments() {
        let toks = tokenize("/* a /* b */ c */ 1.5e2 .5 // x\n 3.").unwrap();
        let nums: Vec<f64> = toks
            .iter()
            .filter_map(|t| match t.kind {
                Tok::Number(v) => Some(v),
                _ => None,
            })
            .collect();
        assert_eq!(nums, vec![150.0, 0.5, 3.0]);
    }

    #[test]
    fn unterminated_comment_is_an_error() {
        let err = tokenize("sphere /* open").unwrap_err();
        assert_eq!(err.0, ErrorKind::Syntax);
        assert_eq!(err.2.offset, 7);
    }

    #[test]
    fn huge_literal_is_non_finite() {
        let err = tokenize("1e999").unwrap_err();
        assert_eq!(err.0, ErrorKind::NonFinite);
    }
}
