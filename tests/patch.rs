//! The format-preserving patch: only the named values change; every other byte stays.

use model_tool::diagnostic::Diagnostics;
use model_tool::format::patch::{
    MuscleParameter, ParameterChange, PatchError, patch_muscle_parameters,
};
use model_tool::format::read_document;

fn fixture() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/girdle.xml"
    ))
    .unwrap()
}

fn change(muscle: &str, parameter: MuscleParameter, value: f64) -> ParameterChange {
    ParameterChange {
        muscle: muscle.into(),
        parameter,
        value,
    }
}

#[test]
fn only_the_patched_numbers_change() {
    let before = fixture();
    let after = patch_muscle_parameters(
        &before,
        &[
            change(
                "trapc",
                MuscleParameter::OptimalFiberLength,
                0.2012345678901234,
            ),
            change("trapc", MuscleParameter::TendonSlackLength, 1.5e-6),
            change("serant", MuscleParameter::MaxIsometricForce, 412.5),
            change("ltd", MuscleParameter::Volume, 1.8e-4), // equal to the file's value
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
    let after = patch_muscle_parameters(
        &fixture(),
        &[change("pmjc", MuscleParameter::TendonSlackLength, 1.0e-9)],
    )
    .unwrap();
    assert!(after.contains("<tendon_slack_length>1e-9</tendon_slack_length>"));
}

#[test]
fn patch_errors_name_what_is_wrong() {
    let text = fixture();
    assert_eq!(
        patch_muscle_parameters(&text, &[change("nope", MuscleParameter::Volume, 1.0)]),
        Err(PatchError::NoSuchMuscle("nope".into()))
    );
    assert_eq!(
        patch_muscle_parameters(&text, &[change("serant", MuscleParameter::Volume, 1.0)]),
        Err(PatchError::NoSuchParameter {
            muscle: "serant".into(),
            element: "volume"
        })
    );
    assert!(matches!(
        patch_muscle_parameters(&text, &[change("trapc", MuscleParameter::Volume, f64::NAN)]),
        Err(PatchError::NotFinite { .. })
    ));
    assert!(matches!(
        patch_muscle_parameters(
            &text,
            &[
                change("trapc", MuscleParameter::Volume, 1.0),
                change("trapc", MuscleParameter::Volume, 2.0)
            ]
        ),
        Err(PatchError::Twice { .. })
    ));
    let split = text.replace(
        "<volume>1.1623e-4</volume>",
        "<volume>1.16<!-- x -->23e-4</volume>",
    );
    assert!(matches!(
        patch_muscle_parameters(&split, &[change("trapc", MuscleParameter::Volume, 1.0)]),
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
