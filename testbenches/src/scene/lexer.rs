//! Tokens of POV-Ray's scene language: numbers, identifiers (keywords included), directives
//! (`#declare`), strings with their escapes, and punctuation. Comments (`//`, nested `/* */`)
//! are skipped here. Each file is split once; directives act on the tokens later
//! ([`super::input`]).

use std::rc::Rc;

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
    Ident(Rc<str>),
    /// `#name` (the name without `#`).
    Directive(Rc<str>),
    /// A string literal's value, escapes resolved.
    Str(Rc<str>),
    LBrace,
    RBrace,
    LAngle,
    RAngle,
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
    Semicolon,
    Plus,
    Minus,
    Star,
    Slash,
    Equals,
    NotEquals,
    LessEq,
    GreaterEq,
    Bang,
    Question,
    Colon,
    Dot,
    And,
    Or,
    Eof,
}

impl Tok {
    /// How an error message names this token.
    pub fn describe(&self) -> String {
        let s = match self {
            Tok::Number(v) => return format!("number `{v}`"),
            Tok::Ident(s) => return format!("`{s}`"),
            Tok::Directive(s) => return format!("`#{s}`"),
            Tok::Str(_) => return "a string".to_string(),
            Tok::Eof => return "end of file".to_string(),
            Tok::LBrace => "{",
            Tok::RBrace => "}",
            Tok::LAngle => "<",
            Tok::RAngle => ">",
            Tok::LParen => "(",
            Tok::RParen => ")",
            Tok::LBracket => "[",
            Tok::RBracket => "]",
            Tok::Comma => ",",
            Tok::Semicolon => ";",
            Tok::Plus => "+",
            Tok::Minus => "-",
            Tok::Star => "*",
            Tok::Slash => "/",
            Tok::Equals => "=",
            Tok::NotEquals => "!=",
            Tok::LessEq => "<=",
            Tok::GreaterEq => ">=",
            Tok::Bang => "!",
            Tok::Question => "?",
            Tok::Colon => ":",
            Tok::Dot => ".",
            Tok::And => "&",
            Tok::Or => "|",
        };
        format!("`{s}`")
    }
}

/// A lexing failure: kind, message, where, and the label under the caret.
pub(crate) type LexError = (ErrorKind, String, Span, String);

/// Splits `src` (file number `file`) into tokens, ending with [`Tok::Eof`].
pub(crate) fn tokenize(file: u32, src: &str) -> Result<Vec<Token>, LexError> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0usize;
    let sp = |offset: usize, len: usize| Span::new(file, offset, len);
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
                        sp(start, 2),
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
        let two = bytes.get(i + 1).copied();
        let (kind, len) = match (c, two) {
            (b'<', Some(b'=')) => (Tok::LessEq, 2),
            (b'>', Some(b'=')) => (Tok::GreaterEq, 2),
            (b'!', Some(b'=')) => (Tok::NotEquals, 2),
            (b'{', _) => (Tok::LBrace, 1),
            (b'}', _) => (Tok::RBrace, 1),
            (b'<', _) => (Tok::LAngle, 1),
            (b'>', _) => (Tok::RAngle, 1),
            (b'(', _) => (Tok::LParen, 1),
            (b')', _) => (Tok::RParen, 1),
            (b'[', _) => (Tok::LBracket, 1),
            (b']', _) => (Tok::RBracket, 1),
            (b',', _) => (Tok::Comma, 1),
            (b';', _) => (Tok::Semicolon, 1),
            (b'+', _) => (Tok::Plus, 1),
            (b'-', _) => (Tok::Minus, 1),
            (b'*', _) => (Tok::Star, 1),
            (b'/', _) => (Tok::Slash, 1),
            (b'=', _) => (Tok::Equals, 1),
            (b'!', _) => (Tok::Bang, 1),
            (b'?', _) => (Tok::Question, 1),
            (b':', _) => (Tok::Colon, 1),
            (b'&', _) => (Tok::And, 1),
            (b'|', _) => (Tok::Or, 1),
            (b'.', d) if !d.is_some_and(|d| d.is_ascii_digit()) => (Tok::Dot, 1),
            (b'"', _) => {
                let (value, len) = lex_string(&src[i..]).map_err(|(msg, at)| {
                    (
                        ErrorKind::Syntax,
                        msg.to_string(),
                        sp(start + at, 1),
                        "in this string".to_string(),
                    )
                })?;
                (Tok::Str(value.into()), len)
            }
            (b'#', _) => {
                let mut j = i + 1;
                while j < bytes.len() && (bytes[j] == b' ' || bytes[j] == b'\t') {
                    j += 1;
                }
                let name_start = j;
                while j < bytes.len() && is_ident_char(bytes[j]) {
                    j += 1;
                }
                if name_start == j {
                    return Err((
                        ErrorKind::Syntax,
                        "`#` must be followed by a directive name such as `#declare`".to_string(),
                        sp(start, 1),
                        "directive name missing".to_string(),
                    ));
                }
                (Tok::Directive(src[name_start..j].into()), j - i)
            }
            (b'0'..=b'9' | b'.', _) => {
                let (value, len) = lex_number(&src[i..]).ok_or_else(|| {
                    (
                        ErrorKind::Syntax,
                        "malformed number".to_string(),
                        sp(start, 1),
                        "not a number".to_string(),
                    )
                })?;
                if !value.is_finite() {
                    return Err((
                        ErrorKind::NonFinite,
                        "number is too large to represent (not finite)".to_string(),
                        sp(start, len),
                        "overflows f64".to_string(),
                    ));
                }
                (Tok::Number(value), len)
            }
            (c, _) if c.is_ascii_alphabetic() || c == b'_' => {
                let mut j = i;
                while j < bytes.len() && is_ident_char(bytes[j]) {
                    j += 1;
                }
                (Tok::Ident(src[i..j].into()), j - i)
            }
            _ => {
                let ch = src[i..].chars().next().unwrap_or('?');
                return Err((
                    ErrorKind::Syntax,
                    format!("unexpected character {ch:?}"),
                    sp(start, ch.len_utf8()),
                    "not part of POV-Ray's scene language".to_string(),
                ));
            }
        };
        i += len;
        out.push(Token {
            kind,
            span: sp(start, len),
        });
    }
    out.push(Token {
        kind: Tok::Eof,
        span: sp(src.len(), 0),
    });
    Ok(out)
}

fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// A string literal at the start of `s` (which begins with `"`): its value and length, or the
/// reason and the byte offset of the problem. POV-Ray's escapes: `\"`, `\\`, `\n`, `\t`, `\r`,
/// `\a`, `\b`, `\f`, `\v`, `\'`; a string ends on its line.
fn lex_string(s: &str) -> Result<(String, usize), (&'static str, usize)> {
    let mut value = String::new();
    let mut chars = s.char_indices().skip(1);
    while let Some((at, ch)) = chars.next() {
        match ch {
            '"' => return Ok((value, at + 1)),
            '\n' => return Err(("unterminated string", 0)),
            '\\' => match chars.next() {
                Some((_, e)) => value.push(match e {
                    'n' => '\n',
                    't' => '\t',
                    'r' => '\r',
                    'a' => '\u{7}',
                    'b' => '\u{8}',
                    'f' => '\u{c}',
                    'v' => '\u{b}',
                    other => other,
                }),
                None => return Err(("unterminated string", 0)),
            },
            other => value.push(other),
        }
    }
    Err(("unterminated string", 0))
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
        let toks = tokenize(0, "/* a /* b */ c */ 1.5e2 .5 // x\n 3.").unwrap();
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
    fn operators_member_access_and_strings() {
        let toks = tokenize(0, r#"V.x != 1 <= >= "a\"b\\" ? :"#).unwrap();
        let kinds: Vec<Tok> = toks.into_iter().map(|t| t.kind).collect();
        assert_eq!(
            kinds,
            vec![
                Tok::Ident("V".into()),
                Tok::Dot,
                Tok::Ident("x".into()),
                Tok::NotEquals,
                Tok::Number(1.0),
                Tok::LessEq,
                Tok::GreaterEq,
                Tok::Str("a\"b\\".into()),
                Tok::Question,
                Tok::Colon,
                Tok::Eof
            ]
        );
    }

    #[test]
    fn unterminated_comment_and_string_are_errors() {
        let err = tokenize(0, "sphere /* open").unwrap_err();
        assert_eq!(err.0, ErrorKind::Syntax);
        assert_eq!(err.2.offset, 7);
        let err = tokenize(0, "#include \"colors.inc\n").unwrap_err();
        assert_eq!(err.1, "unterminated string");
    }

    #[test]
    fn huge_literal_is_non_finite() {
        let err = tokenize(0, "1e999").unwrap_err();
        assert_eq!(err.0, ErrorKind::NonFinite);
    }
}
