//! read → write → read gives an equal document (property test over generated documents that
//! satisfy the reader's shape rules), writing is idempotent, and what the writer writes follows
//! the XML Schema.

mod common;

use model_tool::diagnostic::Diagnostics;
use model_tool::format::document::*;
use model_tool::format::spanned::{At, Spanned};
use model_tool::format::{read_document, write_document};
use proptest::prelude::*;
use proptest::strategy::ValueTree;

fn s<T>(v: T) -> Spanned<T> {
    Spanned::bare(v)
}

/// Names with markup characters, spaces inside and non-ASCII letters, but not blank at the ends
/// (the reader trims names).
fn name() -> impl Strategy<Value = String> {
    "[a-zA-Z_<>&\"'é中][a-zA-Z0-9_ <>&\"'.é中-]{0,8}[a-zA-Z0-9_<>&\"'é]".prop_map(|x| x)
}

/// A name usable in a space-separated list.
fn token() -> impl Strategy<Value = String> {
    "[a-zA-Z_][a-zA-Z0-9_<>&]{0,6}"
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        -1.0e3..1.0e3f64,
        Just(0.0),
        Just(-0.0),
    ]
}

fn v3() -> impl Strategy<Value = [f64; 3]> {
    [finite(), finite(), finite()]
}

fn opt<T: std::fmt::Debug + Clone>(
    st: impl Strategy<Value = T>,
) -> impl Strategy<Value = Option<Spanned<T>>> {
    proptest::option::of(st.prop_map(s))
}

fn wrap() -> impl Strategy<Value = WrapSense> {
    prop_oneof![Just(WrapSense::Right), Just(WrapSense::Left)]
}

fn marker() -> impl Strategy<Value = Marker> {
    (name(), v3()).prop_map(|(n, l)| Marker {
        name: s(n),
        location: s(l),
        at: At::default(),
    })
}

fn outline() -> impl Strategy<Value = Outline> {
    proptest::collection::vec(token(), 1..5).prop_map(|markers| Outline {
        markers: s(markers),
        at: At::default(),
    })
}

fn body() -> impl Strategy<Value = Body> {
    let ground = (
        name(),
        proptest::collection::vec(marker(), 0..3),
        proptest::collection::vec(outline(), 0..2),
    )
        .prop_map(|(n, markers, outlines)| Body {
            name: s(n),
            ground: Some(s(true)),
            mass: None,
            mass_center: None,
            inertia: None,
            point_masses: vec![],
            markers,
            outlines,
            at: At::default(),
        });
    let moving = (
        name(),
        proptest::option::of(Just(false)),
        finite(),
        v3(),
        [finite(), finite(), finite(), finite(), finite(), finite()],
        proptest::collection::vec((name(), v3(), finite()), 0..2),
        proptest::collection::vec(marker(), 0..3),
        proptest::collection::vec(outline(), 0..2),
    )
        .prop_map(|(n, g, m, c, i, pm, markers, outlines)| Body {
            name: s(n),
            ground: g.map(s),
            mass: Some(s(m)),
            mass_center: Some(s(c)),
            inertia: Some(s(i)),
            point_masses: pm
                .into_iter()
                .map(|(n, l, m)| PointMass {
                    name: s(n),
                    location: s(l),
                    mass: s(m),
                    at: At::default(),
                })
                .collect(),
            markers,
            outlines,
            at: At::default(),
        });
    prop_oneof![ground, moving]
}

fn joint() -> impl Strategy<Value = Joint> {
    (
        name(),
        name(),
        name(),
        v3(),
        opt(v3()),
        proptest::collection::vec((name(), v3()), 0..4),
    )
        .prop_map(|(n, p, c, l, o, rots)| Joint {
            name: s(n),
            parent: s(p),
            child: s(c),
            location_in_parent: s(l),
            orientation_in_parent: o,
            rotations: rots
                .into_iter()
                .map(|(c, a)| Rotation {
                    coordinate: s(c),
                    axis: s(a),
                    at: At::default(),
                })
                .collect(),
            at: At::default(),
        })
}

fn coordinate() -> impl Strategy<Value = Coordinate> {
    (name(), finite(), finite(), finite(), opt(any::<bool>())).prop_map(|(n, d, lo, hi, locked)| {
        Coordinate {
            name: s(n),
            default: s(d),
            min: s(lo),
            max: s(hi),
            locked,
            at: At::default(),
        }
    })
}

fn constraint() -> impl Strategy<Value = Constraint> {
    (
        name(),
        name(),
        v3(),
        v3(),
        opt(v3()),
        proptest::collection::vec(token(), 1..4),
        proptest::collection::vec((name(), name(), v3()), 2..4),
    )
        .prop_map(|(n, b, c, r, o, dep, pts)| {
            Constraint::EllipsoidContact(EllipsoidContact {
                name: s(n),
                body: s(b),
                center: s(c),
                radii: s(r),
                orientation: o,
                dependent: s(dep),
                points: pts
                    .into_iter()
                    .map(|(n, b, l)| ContactPoint {
                        name: s(n),
                        body: s(b),
                        location: s(l),
                        at: At::default(),
                    })
                    .collect(),
                at: At::default(),
            })
        })
}

fn point() -> impl Strategy<Value = PathPoint> {
    (name(), v3()).prop_map(|(b, l)| PathPoint {
        body: s(b),
        location: s(l),
        at: At::default(),
    })
}

fn cylinder() -> impl Strategy<Value = Cylinder> {
    (name(), v3(), opt(v3()), finite(), opt(finite()), wrap()).prop_map(|(b, l, o, r, len, w)| {
        Cylinder {
            body: s(b),
            location: s(l),
            orientation: o,
            radius: s(r),
            length: len,
            wrap: s(w),
            at: At::default(),
        }
    })
}

fn obstacle() -> impl Strategy<Value = PathElement> {
    prop_oneof![
        cylinder().prop_map(PathElement::Cylinder),
        (cylinder(), cylinder()).prop_map(|(u, v)| PathElement::DoubleCylinder(Box::new(
            DoubleCylinder {
                u_cylinder: u,
                v_cylinder: v,
                at: At::default()
            }
        ))),
        (name(), v3(), opt(v3()), finite()).prop_map(|(b, l, o, r)| PathElement::Sphere(Sphere {
            body: s(b),
            location: s(l),
            orientation: o,
            radius: s(r),
            at: At::default()
        })),
        cylinder().prop_map(|c| PathElement::Stub(Stub {
            body: c.body,
            location: c.location,
            orientation: c.orientation,
            radius: c.radius,
            length: c.length,
            wrap: c.wrap,
            at: At::default()
        })),
    ]
}

fn parameter() -> impl Strategy<Value = Parameter> {
    (finite(), opt(finite()), opt(finite())).prop_map(|(v, lo, hi)| Parameter {
        value: s(v),
        min: lo,
        max: hi,
        at: At::default(),
    })
}

fn curves() -> impl Strategy<Value = CurveSet> {
    prop_oneof![Just(CurveSet::Thesis), Just(CurveSet::Thelen2003)]
}

fn tendon() -> impl Strategy<Value = TendonModel> {
    prop_oneof![Just(TendonModel::Compliant), Just(TendonModel::Rigid)]
}

fn muscle() -> impl Strategy<Value = Muscle> {
    (
        (
            name(),
            opt(finite()),
            opt(curves()),
            opt(finite()),
            opt(tendon()),
        ),
        (
            point(),
            proptest::collection::vec(point(), 0..2),
            proptest::option::of(obstacle()),
            proptest::collection::vec(point(), 0..2),
            point(),
        ),
        (
            parameter(),
            parameter(),
            any::<bool>(),
            finite(),
            opt(finite()),
        ),
    )
        .prop_map(
            |(
                (n, ms, c, ts, t),
                (o, via1, obs, via2, ins),
                (lom, lst, use_volume, strength, pen),
            )| {
                let mut path = vec![PathElement::Origin(o)];
                path.extend(via1.into_iter().map(PathElement::ViaPoint));
                path.extend(obs);
                path.extend(via2.into_iter().map(PathElement::ViaPoint));
                path.push(PathElement::Insertion(ins));
                Muscle {
                    name: s(n),
                    max_stress: ms,
                    curves: c,
                    tendon_strain_at_fom: ts,
                    tendon: t,
                    path,
                    optimal_fiber_length: lom,
                    tendon_slack_length: lst,
                    volume: use_volume.then(|| s(strength)),
                    max_isometric_force: (!use_volume).then(|| s(strength)),
                    pennation_angle: pen,
                    at: At::default(),
                }
            },
        )
}

fn measure() -> impl Strategy<Value = AngleMeasure> {
    (
        name(),
        name(),
        v3(),
        v3(),
        opt(prop_oneof![
            Just(AngleReference::Default),
            Just(AngleReference::Absolute)
        ]),
    )
        .prop_map(|(f, t, z, tw, r)| AngleMeasure {
            from: s(f),
            to: s(t),
            zero: s(z),
            toward: s(tw),
            reference: r,
            at: At::default(),
        })
}

fn protocol() -> impl Strategy<Value = Protocol> {
    (
        (
            name(),
            prop_oneof![Just(Effort::Proximal), Just(Effort::Distal)],
            name(),
            v3(),
            name(),
            v3(),
        ),
        (
            name(),
            name(),
            v3(),
            opt(finite()),
            proptest::collection::vec((name(), opt(finite())), 0..3),
        ),
        (
            measure(),
            measure(),
            opt(prop_oneof![Just(Method::Thesis), Just(Method::Static)]),
            proptest::collection::vec(name(), 0..2),
        ),
    )
        .prop_map(
            |((n, e, ab, al, hj, hd), (med, lat, r, ir, fixed), (el, pr, method, stabilised))| {
                Protocol {
                    name: s(n),
                    effort: s(e),
                    method,
                    apparatus: Apparatus {
                        body: s(ab),
                        location: s(al),
                        at: At::default(),
                    },
                    humeral_axis: HumeralAxis {
                        joint: s(hj),
                        direction: s(hd),
                        at: At::default(),
                    },
                    axial_rotation: AxialRotation {
                        medial: s(med),
                        lateral: s(lat),
                        reference: s(r),
                        internal_rotation: ir,
                        at: At::default(),
                    },
                    fixed: fixed
                        .into_iter()
                        .map(|(c, v)| Fixed {
                            coordinate: s(c),
                            value: v,
                            at: At::default(),
                        })
                        .collect(),
                    stabilised: stabilised
                        .into_iter()
                        .map(|j| Stabilised {
                            joint: s(j),
                            at: At::default(),
                        })
                        .collect(),
                    elevation: el,
                    protraction: pr,
                    at: At::default(),
                }
            },
        )
}

fn document() -> impl Strategy<Value = Document> {
    (
        (
            name(),
            opt("[a-zA-Z<>&é][a-zA-Z0-9 ,.<>&é]{0,30}[a-z.]"),
            opt(v3()),
        ),
        proptest::collection::vec(body(), 0..4),
        proptest::collection::vec(joint(), 0..3),
        proptest::collection::vec(coordinate(), 0..4),
        proptest::collection::vec(constraint(), 0..2),
        proptest::option::of((
            opt(finite()),
            opt(curves()),
            opt(finite()),
            opt(tendon()),
            proptest::collection::vec(muscle(), 0..3),
        )),
        proptest::collection::vec(protocol(), 0..2),
    )
        .prop_map(
            |(
                (n, credits, gravity),
                bodies,
                joints,
                coordinates,
                constraints,
                muscles,
                protocols,
            )| Document {
                name: s(n),
                format: s(1),
                credits,
                gravity,
                bodies,
                joints,
                coordinates,
                constraints,
                muscles: muscles.map(|(ms, c, ts, t, muscles)| MuscleSet {
                    max_stress: ms,
                    curves: c,
                    tendon_strain_at_fom: ts,
                    tendon: t,
                    muscles,
                    at: At::default(),
                }),
                protocols,
                at: At::default(),
            },
        )
}

fn read_clean(text: &str) -> Document {
    let mut d = Diagnostics::default();
    let doc = read_document(text, &mut d);
    assert!(!d.has_errors(), "{:?}\n{text}", d.items);
    doc.expect("reads")
}

#[test]
fn write_then_read_gives_the_same_document() {
    // The composed strategy is deep; debug builds need more stack than a test thread has.
    std::thread::Builder::new()
        .stack_size(256 * 1024 * 1024)
        .spawn(|| {
            let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
                cases: 256,
                ..ProptestConfig::default()
            });
            runner
                .run(&document(), |doc| {
                    let text = write_document(&doc);
                    let back = read_clean(&text);
                    prop_assert_eq!(&back, &doc, "{}", text);
                    prop_assert_eq!(write_document(&back), text);
                    Ok(())
                })
                .unwrap();
        })
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn the_fixtures_read_write_read_equal() {
    for path in [
        "models/examples/arm_cylinder.xml",
        "tests/fixtures/girdle.xml",
    ] {
        let text =
            std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
                .unwrap();
        let doc = read_clean(&text);
        let written = write_document(&doc);
        assert_eq!(read_clean(&written), doc, "{path}");
    }
}

#[test]
fn written_documents_follow_the_xml_schema() {
    std::thread::Builder::new()
        .stack_size(256 * 1024 * 1024)
        .spawn(|| {
            let mut runner = proptest::test_runner::TestRunner::deterministic();
            let dir = common::test_dir("roundtrip-xsd");
            let files: Vec<_> = (0..64)
                .map(|k| {
                    let doc = document().new_tree(&mut runner).unwrap().current();
                    let file = dir.join(format!("document_{k}.xml"));
                    std::fs::write(&file, write_document(&doc)).unwrap();
                    file
                })
                .collect();
            let Some(verdicts) = common::xsd::check(&files) else {
                return;
            };
            for (file, (python, libxml2)) in verdicts {
                assert!(
                    python.is_none() && libxml2.is_none(),
                    "{}: xmlschema {python:?}, lxml {libxml2:?}\n{}",
                    file.display(),
                    std::fs::read_to_string(&file).unwrap()
                );
            }
        })
        .unwrap()
        .join()
        .unwrap();
}
