//! Text → value conversions for attribute values and element text, strict and with reasons.
//!
//! Every number must be a plain decimal literal and finite: `nan`, `inf` and out-of-range
//! literals such as `1e400` (which `str::parse` turns into infinity) are rejected, and a vector
//! with a bad token is an error, never a shorter vector.

use super::document::{AngleReference, CurveSet, Effort, Method, TendonModel, WrapSense};

/// A value type that can be read from the text of an attribute or element.
/// Why a text is not a value, and the byte range of the offending token in the text if known.
pub type ValueError = (String, Option<(usize, usize)>);

pub trait Value: Sized + Default {
    /// What the value should look like, for messages ("a number", "3 numbers `x y z`").
    const EXPECTED: &'static str;
    /// Parses `text`; on failure, the reason and the byte range of the offending token in `text`.
    fn parse(text: &str) -> Result<Self, ValueError>;
}

/// One number token: optional sign, digits with an optional point, optional exponent.
pub fn parse_number(token: &str) -> Result<f64, String> {
    let lower = token.to_ascii_lowercase();
    let unsigned = lower.trim_start_matches(['+', '-']);
    if matches!(unsigned, "nan" | "inf" | "infinity") {
        return Err(format!("`{token}` is not a finite number"));
    }
    if !is_decimal_literal(token) {
        return Err(format!("`{token}` is not a number"));
    }
    let v: f64 = token
        .parse()
        .map_err(|_| format!("`{token}` is not a number"))?;
    if !v.is_finite() {
        return Err(format!("`{token}` is out of range for a 64-bit float"));
    }
    Ok(v)
}

fn is_decimal_literal(s: &str) -> bool {
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let int_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut digits = i - int_start;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let frac_start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        digits += i - frac_start;
    }
    if digits == 0 {
        return false;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        let exp_start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if i == exp_start {
            return false;
        }
    }
    i == b.len()
}

/// Whitespace-separated tokens with their byte ranges.
fn tokens(text: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices() {
        if c.is_ascii_whitespace() {
            if let Some(s) = start.take() {
                out.push((s, &text[s..i]));
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push((s, &text[s..]));
    }
    out
}

fn numbers<const N: usize>(text: &str) -> Result<[f64; N], ValueError> {
    let toks = tokens(text);
    if toks.len() != N {
        return Err((format!("found {} number(s)", toks.len()), None));
    }
    let mut out = [0.0; N];
    for (k, (at, tok)) in toks.into_iter().enumerate() {
        out[k] = parse_number(tok).map_err(|m| (m, Some((at, at + tok.len()))))?;
    }
    Ok(out)
}

impl Value for f64 {
    const EXPECTED: &'static str = "a finite number";
    fn parse(text: &str) -> Result<Self, ValueError> {
        let t = text.trim();
        if t.is_empty() {
            return Err(("the value is empty".into(), None));
        }
        let lead = text.len() - text.trim_start().len();
        parse_number(t).map_err(|m| (m, Some((lead, lead + t.len()))))
    }
}

impl Value for [f64; 3] {
    const EXPECTED: &'static str = "3 numbers `x y z`";
    fn parse(text: &str) -> Result<Self, ValueError> {
        numbers::<3>(text)
    }
}

impl Value for [f64; 6] {
    const EXPECTED: &'static str = "6 numbers `xx yy zz xy xz yz`";
    fn parse(text: &str) -> Result<Self, ValueError> {
        numbers::<6>(text)
    }
}

impl Value for u32 {
    const EXPECTED: &'static str = "a whole number";
    fn parse(text: &str) -> Result<Self, ValueError> {
        let t = text.trim();
        t.parse()
            .map_err(|_| (format!("`{t}` is not a whole number"), None))
    }
}

impl Value for bool {
    const EXPECTED: &'static str = "`true` or `false`";
    fn parse(text: &str) -> Result<Self, ValueError> {
        match text.trim() {
            "true" => Ok(true),
            "false" => Ok(false),
            t => Err((format!("found `{t}`"), None)),
        }
    }
}

impl Value for String {
    const EXPECTED: &'static str = "a name";
    fn parse(text: &str) -> Result<Self, ValueError> {
        let t = text.trim();
        if t.is_empty() {
            Err(("the name is empty".into(), None))
        } else {
            Ok(t.to_string())
        }
    }
}

impl Value for Vec<String> {
    const EXPECTED: &'static str = "space-separated names";
    fn parse(text: &str) -> Result<Self, ValueError> {
        let names: Vec<String> = tokens(text)
            .into_iter()
            .map(|(_, t)| t.to_string())
            .collect();
        if names.is_empty() {
            Err(("the list is empty".into(), None))
        } else {
            Ok(names)
        }
    }
}

macro_rules! keyword_value {
    ($ty:ty, $expected:literal, [$($name:literal => $variant:expr),+]) => {
        impl Value for $ty {
            const EXPECTED: &'static str = $expected;
            fn parse(text: &str) -> Result<Self, ValueError> {
                match text.trim() {
                    $($name => Ok($variant),)+
                    t => {
                        let names = [$($name),+];
                        Err((match crate::diagnostic::suggestion(t, names) {
                            Some(s) => format!("found `{t}`; did you mean `{s}`?"),
                            None => format!("found `{t}`"),
                        }, None))
                    }
                }
            }
        }
    };
}

keyword_value!(CurveSet, "`thesis` or `thelen2003`",
    ["thesis" => CurveSet::Thesis, "thelen2003" => CurveSet::Thelen2003]);
keyword_value!(TendonModel, "`compliant` or `rigid`",
    ["compliant" => TendonModel::Compliant, "rigid" => TendonModel::Rigid]);
keyword_value!(WrapSense, "`right` or `left`",
    ["right" => WrapSense::Right, "left" => WrapSense::Left]);
keyword_value!(Effort, "`proximal` or `distal`",
    ["proximal" => Effort::Proximal, "distal" => Effort::Distal]);
keyword_value!(Method, "`thesis` or `static`",
    ["thesis" => Method::Thesis, "static" => Method::Static]);
keyword_value!(AngleReference, "`default` or `absolute`",
    ["default" => AngleReference::Default, "absolute" => AngleReference::Absolute]);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_strict_and_finite() {
        for ok in ["0", "-1", "+1", ".5", "5.", "1e-3", "2.5E+2", "-0"] {
            assert!(parse_number(ok).is_ok(), "{ok}");
        }
        for bad in [
            "nan", "NaN", "inf", "-inf", "Infinity", "1e400", "abc", "1.2kg", "", "e5", "1e",
            "0x10", "1_0",
        ] {
            assert!(parse_number(bad).is_err(), "{bad}");
        }
        assert!(parse_number("1e400").unwrap_err().contains("out of range"));
    }

    #[test]
    fn vectors_need_exactly_their_count_and_point_at_bad_tokens() {
        assert_eq!(<[f64; 3]>::parse("0\n 1\t2").unwrap(), [0.0, 1.0, 2.0]);
        assert!(<[f64; 3]>::parse("0 1 2 3").is_err());
        assert!(<[f64; 3]>::parse("0 1").is_err());
        let (msg, at) = <[f64; 3]>::parse("1 2 abc").unwrap_err();
        assert!(msg.contains("`abc`"));
        assert_eq!(at, Some((4, 7)));
    }

    #[test]
    fn keywords_suggest_the_closest() {
        let (msg, _) = WrapSense::parse("rigth").unwrap_err();
        assert!(msg.contains("did you mean `right`"), "{msg}");
    }
}
