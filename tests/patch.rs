//! The format-preserving patch: only the named values change; every other byte stays.

use model_tool::diagnostic::Diagnostics;
use model_tool::format::patch::{ParameterChange, PatchError, patch_muscle_parameters};
use model_tool::format::read_document;

fn fixture() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/girdle.xml"
    ))
    .unwrap()
}

const LOM: &str = "optimal_fiber_length";
const LST: &str = "tendon_slack_length";
const FOM: &str = "max_isometric_force";
const VOLUME: &str = "volume";

fn change(muscle: &str, element: &'static str, value: f64) -> ParameterChange {
    ParameterChange {
        muscle: muscle.into(),
        element,
        value,
    }
}

#[test]
fn only_the_patched_numbers_change() {
    let before = fixture();
    let after = patch_muscle_parameters(
        &before,
        &[
            change("trapc", LOM, 0.2012345678901234),
            change("trapc", LST, 1.5e-6),
            change("serant", FOM, 412.5),
            change("ltd", VOLUME, 1.8e-4), // equal to the file's value
        ],
    )
    .unwrap();
    // Line by line: the same lines, and only three differ, each only in its number.
    let (b, a): (Vec<&str>, Vec<&str>) = (before.lines().collect(), after.lines().collect());
    assert_eq!(b.len(), a.len());
    let changed: Vec<(&str, &str)> = b
        .iter()
        .zip(&a)
        .filter(|(x, y)| x != y)
        .map(|(x, y)| (*x, *y))
        .collect();
    assert_eq!(
        changed,
        vec![
            (
                "      <optimal_fiber_length min=\"0.05\" max=\"0.4\">0.1862</optimal_fiber_length>",
                "      <optimal_fiber_length min=\"0.05\" max=\"0.4\">0.2012345678901234</optimal_fiber_length>"
            ),
            (
                "        <tendon_slack_length   min=\"0.0001\" max=\"0.2\" >0.0048</tendon_slack_length>",
                "        <tendon_slack_length   min=\"0.0001\" max=\"0.2\" >1.5e-6</tendon_slack_length>"
            ),
            (
                "      <max_isometric_force>300</max_isometric_force>",
                "      <max_isometric_force>412.5</max_isometric_force>"
            ),
        ]
    );
    assert!(after.ends_with("</Model>\n"));
    // The values read back exactly.
    let mut d = Diagnostics::default();
    let doc = read_document(&after, &mut d).unwrap();
    assert!(!d.has_errors());
    let trapc = &doc.muscles.as_ref().unwrap().muscles[0];
    assert_eq!(
        trapc.optimal_fiber_length.value.value.to_bits(),
        0.2012345678901234f64.to_bits()
    );
    assert_eq!(trapc.tendon_slack_length.value.value, 1.5e-6);
}

#[test]
fn tiny_and_huge_values_use_exponents_that_read_back() {
    // The smallest subnormal, a tiny tendon, and forces far beyond any muscle's.
    let tiny = 1.0e-9;
    let subnormal = 5e-324;
    let huge = 1.7976931348623157e308;
    let big = 4.2e21;
    let after = patch_muscle_parameters(
        &fixture(),
        &[
            change("pmjc", LST, tiny),
            change("pmjc", LOM, subnormal),
            change("serant", FOM, huge),
            change("trapc", VOLUME, big),
        ],
    )
    .unwrap();
    assert!(after.contains("<tendon_slack_length>1e-9</tendon_slack_length>"));
    assert!(after.contains(">5e-324</optimal_fiber_length>"), "{after}");
    assert!(after.contains("<max_isometric_force>1.7976931348623157e308</max_isometric_force>"));
    assert!(after.contains("<volume>4.2e21</volume>"));
    let mut d = Diagnostics::default();
    let doc = read_document(&after, &mut d).unwrap();
    let muscles = &doc.muscles.as_ref().unwrap().muscles;
    let named = |n: &str| muscles.iter().find(|m| m.name.value == n).unwrap();
    let pmjc = named("pmjc");
    assert_eq!(
        pmjc.tendon_slack_length.value.value.to_bits(),
        tiny.to_bits()
    );
    assert_eq!(
        pmjc.optimal_fiber_length.value.value.to_bits(),
        subnormal.to_bits()
    );
    let serant = named("serant");
    let fom = serant.max_isometric_force.as_ref().unwrap().value;
    assert_eq!(fom.to_bits(), huge.to_bits());
    let volume = named("trapc").volume.as_ref().unwrap().value;
    assert_eq!(volume.to_bits(), big.to_bits());
}

#[test]
fn patch_errors_name_what_is_wrong() {
    let text = fixture();
    assert_eq!(
        patch_muscle_parameters(&text, &[change("nope", VOLUME, 1.0)]),
        Err(PatchError::NoSuchMuscle("nope".into()))
    );
    assert_eq!(
        patch_muscle_parameters(&text, &[change("serant", VOLUME, 1.0)]),
        Err(PatchError::NoSuchParameter {
            muscle: "serant".into(),
            element: "volume"
        })
    );
    assert!(matches!(
        patch_muscle_parameters(&text, &[change("trapc", VOLUME, f64::NAN)]),
        Err(PatchError::NotFinite { .. })
    ));
    assert!(matches!(
        patch_muscle_parameters(
            &text,
            &[change("trapc", VOLUME, 1.0), change("trapc", VOLUME, 2.0)]
        ),
        Err(PatchError::Twice { .. })
    ));
    let split = text.replace(
        "<volume>1.1623e-4</volume>",
        "<volume>1.16<!-- x -->23e-4</volume>",
    );
    assert!(matches!(
        patch_muscle_parameters(&split, &[change("trapc", VOLUME, 1.0)]),
        Err(PatchError::NotPlain { .. })
    ));
    assert!(matches!(
        patch_muscle_parameters("<Model", &[]),
        Err(PatchError::Unreadable(_))
    ));
}

#[test]
fn no_changes_give_the_same_bytes() {
    let text = fixture();
    assert_eq!(patch_muscle_parameters(&text, &[]).unwrap(), text);
}
