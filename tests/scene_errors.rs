//! The scene errors of both worlds are typed values that name their place
//! (file, line, column, field): callers can match on what is wrong.

use wavrad::scene_error::{
    Invalid, QuadField, QuadProblem, SceneError, SegmentProblem, SegmentRef,
};

const FLAT: &str = r#"{"segments": [
  {"name": "a", "from": [0, 0], "to": [1, 0], "emission": 0, "reflectance": 1.5}
]}"#;

#[test]
fn flatland_errors_are_typed_and_located() {
    let e = wavrad::flatland::Scene::from_json_str(FLAT, "f.json").unwrap_err();
    let SceneError::Invalid { at, problem } = &e else {
        panic!("{e:?}")
    };
    assert_eq!((at.line, at.column, at.field), (2, 62, Some("reflectance")));
    assert!(matches!(
        &**problem,
        Invalid::Segment {
            segment: SegmentRef { index: 0, .. },
            problem: SegmentProblem::Reflectance(_)
        }
    ));
    assert_eq!(
        e.to_string(),
        "f.json:2:62: segment 0 (\"a\"): reflectance must lie in [0, 1], got 1.5"
    );
    let e =
        wavrad::flatland::Scene::from_json_str(&FLAT.replace("1.5", "NaN"), "f.json").unwrap_err();
    assert!(
        matches!(e, SceneError::NotANumber { token: "NaN", .. }),
        "{e:?}"
    );
    let e = wavrad::flatland::Scene::from_json_str(r#"{"segments": []}"#, "f.json").unwrap_err();
    assert_eq!(e.field(), Some("segments"));
    assert_eq!(e.line(), Some(1));
}

#[test]
fn quad_errors_name_the_field() {
    let square = [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]];
    let e = wavrad::quad::Quad::new("q", square, -1.0, 0.5).unwrap_err();
    assert_eq!(e.field, QuadField::Emission);
    assert!(matches!(e.problem, QuadProblem::Range(_)));
    let mut bent = square;
    bent[2][2] = 0.5;
    let e = wavrad::quad::Quad::new("q", bent, 0.0, 0.5).unwrap_err();
    assert_eq!(e.field, QuadField::Corners);
    assert!(matches!(e.problem, QuadProblem::NonPlanar { .. }), "{e}");
    let text = r#"{"quads": [{"name": "q", "corners": [[0,0,0],[1,0,0],[1,1,0]],
  "emission": 0, "reflectance": 0.5}]}"#;
    let e = wavrad::quad::Scene::parse(text, "q.json").unwrap_err();
    assert_eq!(e.field(), Some("corners"));
    assert_eq!(
        e.to_string(),
        "q.json:1:26: quad `q`: field `corners`: expected 4 corners, got 3"
    );
}
