//! A small XML tree with byte spans, read with quick-xml.
//!
//! The typed reader works on this tree rather than on serde events because validation must
//! report every problem with its position, and serde stops at the first. The spans are also what
//! the format-preserving patch edits.
//!
//! Safety rules: a DOCTYPE (and with it any entity declaration) is an error, only the five
//! predefined entities and character references are resolved, and nesting is limited.

use crate::diagnostic::{Diagnostics, Span};
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};

/// Deepest element nesting accepted; a model file needs five or six levels.
pub const MAX_DEPTH: usize = 64;

#[derive(Clone, Debug)]
pub struct Attribute {
    pub name: String,
    pub name_span: Span,
    /// The value with entity and character references resolved.
    pub value: String,
    /// The raw value between the quotes.
    pub value_span: Span,
}

#[derive(Clone, Debug)]
pub struct Element {
    pub name: String,
    /// The start tag, `<` to `>`.
    pub span: Span,
    /// Byte just after the element's end tag (or its empty tag).
    pub end: usize,
    pub attributes: Vec<Attribute>,
    pub children: Vec<Element>,
    /// Character data directly inside this element, references resolved, concatenated.
    pub text: String,
    /// Raw text region from the first to the last byte of non-blank character data; `None` when
    /// the element has no such data.
    pub text_span: Option<Span>,
    /// True when the text is one run of plain characters (no reference, comment or CDATA inside),
    /// so that replacing `text_span` replaces exactly the value.
    pub text_is_plain: bool,
    /// Where the first non-blank text starts, for "unexpected text" messages.
    pub first_text: Option<Span>,
    /// A reference in the text could not be resolved (already reported).
    pub bad_reference: bool,
}

impl Element {
    fn new(name: String, span: Span) -> Self {
        Element {
            name,
            span,
            end: span.end,
            attributes: Vec::new(),
            children: Vec::new(),
            text: String::new(),
            text_span: None,
            text_is_plain: true,
            first_text: None,
            bad_reference: false,
        }
    }

    pub fn attribute(&self, name: &str) -> Option<&Attribute> {
        self.attributes.iter().find(|a| a.name == name)
    }

    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The span of the text value, or of the start tag when there is none.
    pub fn value_span(&self) -> Span {
        self.text_span.unwrap_or(self.span)
    }
}

/// Byte offset of `part` inside `whole`, when `part` borrows from it.
fn offset_in(whole: &str, part: &str) -> Option<usize> {
    let w = whole.as_ptr() as usize;
    let p = part.as_ptr() as usize;
    (p >= w && p + part.len() <= w + whole.len()).then(|| p - w)
}

/// Parses `text` into its root element. Problems that do not stop parsing (a DOCTYPE, an unknown
/// entity) are reported and reading goes on; malformed XML ends it, and then `None` is returned.
pub fn parse(text: &str, diags: &mut Diagnostics) -> Option<Element> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    reader.config_mut().check_comments = true;
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let mut outside_text: Option<usize> = None;
    loop {
        let before = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(e) => {
                let at = (reader.error_position() as usize).min(text.len());
                diags.error(Span::at(at), format!("malformed XML: {e}"));
                return None;
            }
        };
        let after = reader.buffer_position() as usize;
        match event {
            Event::Start(e) | Event::Empty(e) if root.is_some() => {
                let at = offset_in(text, &e).map_or(before, |o| o.saturating_sub(1));
                diags.error(
                    Span::new(at, after),
                    "malformed XML: a second root element; a file holds one <Model>",
                );
                return None;
            }
            Event::Start(e) => {
                if stack.len() >= MAX_DEPTH {
                    diags.error(
                        Span::new(before, after),
                        format!("XML nested deeper than {MAX_DEPTH} levels"),
                    );
                    return None;
                }
                stack.push(start_element(text, &e, before, after, diags));
            }
            Event::Empty(e) => {
                let el = start_element(text, &e, before, after, diags);
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::End(_) => {
                let mut el = stack.pop().expect("quick-xml checks end names");
                el.end = after;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::Text(t) => {
                let at = offset_in(text, &t).unwrap_or(before);
                if stack.is_empty() {
                    if !t.trim().is_empty() && outside_text.is_none() {
                        outside_text = Some(at + (t.len() - t.trim_start().len()));
                    }
                } else {
                    add_text(&mut stack, &t, at, diags, true);
                }
            }
            Event::CData(c) => {
                let raw: &str = &c;
                let at = offset_in(text, raw).unwrap_or(before);
                add_text(&mut stack, raw, at, diags, false);
            }
            Event::GeneralRef(r) => {
                let span = Span::new(before, after);
                let resolved = if r.is_char_ref() {
                    match r.resolve_char_ref() {
                        Ok(Some(c)) => Some(c.to_string()),
                        _ => {
                            diags.error(span, format!("invalid character reference `&{};`", &*r));
                            None
                        }
                    }
                } else {
                    match predefined_entity(&r) {
                        Some(s) => Some(s.to_string()),
                        None => {
                            diags.error(
                                span,
                                format!(
                                    "unknown entity `&{};`: only &lt; &gt; &amp; &apos; &quot; and \
                                     character references are allowed (no DTD entities)",
                                    &*r
                                ),
                            );
                            None
                        }
                    }
                };
                match resolved {
                    Some(s) => add_text(&mut stack, &s, before, diags, false),
                    None => {
                        if let Some(top) = stack.last_mut() {
                            top.bad_reference = true;
                        }
                    }
                }
            }
            Event::DocType(_) => diags.error(
                Span::new(before, after),
                "DOCTYPE declarations are not allowed: a model file takes no DTD, entity \
                 declarations or external references",
            ),
            // Comments between values are kept by the patch because it edits spans only.
            Event::Comment(_) | Event::PI(_) | Event::Decl(_) => {}
            Event::Eof => break,
        }
    }
    match (&root, outside_text) {
        (None, at) => diags.error(
            Span::at(at.unwrap_or(0)),
            "not an XML model file: no root element found (expected <Model>)",
        ),
        (Some(_), Some(at)) => diags.error(
            Span::at(at),
            "text outside the root element; a file holds only the <Model> element",
        ),
        (Some(_), None) => {}
    }
    root
}

fn predefined_entity(name: &str) -> Option<&'static str> {
    Some(match name {
        "lt" => "<",
        "gt" => ">",
        "amp" => "&",
        "apos" => "'",
        "quot" => "\"",
        _ => return None,
    })
}

fn add_text(stack: &mut [Element], raw: &str, at: usize, diags: &mut Diagnostics, plain: bool) {
    let Some(top) = stack.last_mut() else {
        // A reference outside any element: quick-xml has already failed on the root by then.
        if !raw.trim().is_empty() {
            diags.error(Span::at(at), "text outside the root element");
        }
        return;
    };
    let trimmed_start = raw.len() - raw.trim_start().len();
    let trimmed = raw.trim();
    if !trimmed.is_empty() {
        let span = Span::new(at + trimmed_start, at + trimmed_start + trimmed.len());
        if top.first_text.is_none() {
            top.first_text = Some(span);
        }
        top.text_span = Some(match top.text_span {
            Some(s) => {
                top.text_is_plain = false;
                Span::new(s.start, span.end)
            }
            None => {
                top.text_is_plain = top.text_is_plain && plain;
                span
            }
        });
    }
    top.text.push_str(raw);
}

fn start_element(
    text: &str,
    e: &BytesStart<'_>,
    before: usize,
    after: usize,
    diags: &mut Diagnostics,
) -> Element {
    let start = offset_in(text, e).map_or(before, |o| o.saturating_sub(1));
    let name = e.name().as_ref().to_string();
    let mut el = Element::new(name, Span::new(start, after));
    for attr in e.attributes() {
        match attr {
            Ok(a) => {
                let key = a.key.as_ref().to_string();
                let key_at = offset_in(text, a.key.as_ref()).unwrap_or(start);
                let raw_at = offset_in(text, &a.value).unwrap_or(key_at);
                let value_span = Span::new(raw_at, raw_at + a.value.len());
                let value = match a.normalized_value(quick_xml::XmlVersion::Implicit1_0) {
                    Ok(v) => v.into_owned(),
                    Err(err) => {
                        diags.error(
                            value_span,
                            format!(
                                "attribute `{key}`: {err} (only &lt; &gt; &amp; &apos; &quot; and \
                                 character references are allowed)"
                            ),
                        );
                        a.value.to_string()
                    }
                };
                el.attributes.push(Attribute {
                    name: key.clone(),
                    name_span: Span::new(key_at, key_at + key.len()),
                    value,
                    value_span,
                });
            }
            Err(err) => diags.error(el.span, format!("malformed attribute: {err}")),
        }
    }
    el
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_ok(text: &str) -> Element {
        let mut d = Diagnostics::default();
        let el = parse(text, &mut d).expect("parses");
        assert!(d.items.is_empty(), "{:?}", d.items);
        el
    }

    #[test]
    fn spans_point_at_tags_attribute_values_and_text() {
        let text = "<?xml version=\"1.0\"?>\n<M a=\"x&amp;y\">\n  <v> 1.5 </v><e b='2'/></M>";
        let root = parse_ok(text);
        assert_eq!(&text[root.span.start..root.span.start + 2], "<M");
        let a = root.attribute("a").unwrap();
        assert_eq!(a.value, "x&y");
        assert_eq!(&text[a.value_span.start..a.value_span.end], "x&amp;y");
        let v = &root.children[0];
        assert_eq!(v.text.trim(), "1.5");
        let s = v.text_span.unwrap();
        assert_eq!(&text[s.start..s.end], "1.5");
        assert!(v.text_is_plain);
        let b = root.children[1].attribute("b").unwrap();
        assert_eq!(&text[b.value_span.start..b.value_span.end], "2");
    }

    #[test]
    fn doctype_and_unknown_entities_are_errors() {
        let mut d = Diagnostics::default();
        let text = "<!DOCTYPE M [<!ENTITY x \"boom\">]><M>&x;</M>";
        parse(text, &mut d);
        assert_eq!(d.items.len(), 2, "{:?}", d.items);
        assert!(d.items[0].message.contains("DOCTYPE"));
        assert!(d.items[1].message.contains("unknown entity `&x;`"));
    }

    #[test]
    fn malformed_xml_reports_position() {
        let mut d = Diagnostics::default();
        assert!(parse("<M>\n <a></b>\n</M>", &mut d).is_none());
        assert_eq!(d.items.len(), 1);
        assert!(d.items[0].message.starts_with("malformed XML"));
    }
}
