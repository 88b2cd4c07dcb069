//! Every XML example in docs/format.md validates: the complete model as it stands, and each
//! fragment when it replaces the element of the same kind and name in that model.

use model_tool::diagnostic::Diagnostics;
use model_tool::format::xml::{self, Element};
use model_tool::load_model_text;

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

fn assert_valid(name: &str, text: &str) {
    let loaded = load_model_text(name, text.to_string());
    let problems: Vec<String> = loaded.located().iter().map(|l| l.to_string()).collect();
    assert!(
        loaded.model.is_some() && problems.is_empty(),
        "{name}:\n{}\n---\n{text}",
        problems.join("\n")
    );
}

fn find<'a>(el: &'a Element, kind: &str, name: Option<&str>) -> Option<&'a Element> {
    if el.name == kind && name.is_none_or(|n| el.attribute("name").is_some_and(|a| a.value == n)) {
        return Some(el);
    }
    el.children.iter().find_map(|c| find(c, kind, name))
}

#[test]
fn every_example_in_the_format_reference_validates() {
    let md =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/format.md")).unwrap();
    let blocks = xml_blocks(&md);
    assert!(blocks.len() >= 8, "only {} examples", blocks.len());
    let base = &blocks[0];
    assert!(
        base.contains("<Model"),
        "the first example is the complete model"
    );
    assert_valid("docs/format.md (complete model)", base);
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
        assert_valid(
            &format!("docs/format.md example {i} (<{}>)", froot.name),
            &spliced,
        );
    }
}
