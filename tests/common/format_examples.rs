//! The XML examples of docs/format.md as whole documents: the complete model as it stands, and
//! each fragment spliced in place of the element of the same kind and name in that model.

use model_tool::diagnostic::Diagnostics;
use model_tool::format::xml::{self, Element};

fn xml_blocks(markdown: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in markdown.lines() {
        match (&mut current, line.trim_start()) {
            (None, "```xml") => current = Some(String::new()),
            (Some(b), "```") => {
                blocks.push(std::mem::take(b));
                current = None;
            }
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            _ => {}
        }
    }
    assert!(current.is_none(), "unclosed code block");
    blocks
}

fn find<'a>(el: &'a Element, kind: &str, name: Option<&str>) -> Option<&'a Element> {
    if el.name == kind && name.is_none_or(|n| el.attribute("name").is_some_and(|a| a.value == n)) {
        return Some(el);
    }
    el.children.iter().find_map(|c| find(c, kind, name))
}

/// (what it is, the document), the complete model first.
pub fn documents() -> Vec<(String, String)> {
    let md =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/format.md")).unwrap();
    let blocks = xml_blocks(&md);
    assert!(blocks.len() >= 8, "only {} examples", blocks.len());
    let base = &blocks[0];
    assert!(
        base.contains("<Model"),
        "the first example is the complete model"
    );
    let mut out = vec![("docs/format.md (complete model)".to_string(), base.clone())];
    let mut d = Diagnostics::default();
    let base_root = xml::parse(base, &mut d).unwrap();
    for (i, fragment) in blocks.iter().enumerate().skip(1) {
        let froot = xml::parse(fragment, &mut d)
            .unwrap_or_else(|| panic!("example {i} is not XML: {:?}", d.items));
        let name = froot.attribute("name").map(|a| a.value.as_str());
        let target = find(&base_root, &froot.name, name).unwrap_or_else(|| {
            panic!(
                "example {i}: no <{} name={name:?}> in the complete model to replace",
                froot.name
            )
        });
        let spliced = format!(
            "{}{}{}",
            &base[..target.span.start],
            fragment.trim(),
            &base[target.end..]
        );
        out.push((
            format!("docs/format.md example {i} (<{}>)", froot.name),
            spliced,
        ));
    }
    out
}
