//! Coordinates that move no mass: a revolute or prismatic joint whose links are all
//! massless, as in kinematics-only URDF files (no `<inertial>` anywhere) and grippers with
//! massless fingers. M(q) then has a zero row and column at every q; the model says which
//! coordinates, the warning names them, and the certified λmin{M} is exactly 0.

use eldyn_codegen::bounds::{compute_bounds, BoundsOptions, Value};
use eldyn_codegen::expr::Evaluator;
use eldyn_codegen::reference::crba;
use eldyn_codegen::urdf::parse_urdf;
use eldyn_codegen::{load_str, Model};
use std::path::Path;

const LINK_WITH_MASS: &str = r#"<inertial><origin xyz="0.1 0.02 0"/><mass value="1.5"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>"#;

/// base → shoulder (revolute, mass) → upper → elbow (revolute) → `elbow_child` → …; the
/// other joints are given by `extra`.
fn urdf(elbow_child: &str, extra: &str) -> String {
    format!(
        r#"<robot name="arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <link name="upper">{LINK_WITH_MASS}</link>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="forearm"/>
    <origin xyz="0.3 0 0" rpy="0.2 0.1 0"/><axis xyz="0 1 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <link name="forearm">{elbow_child}</link>
  {extra}
</robot>"#
    )
}

/// A camera on a pan joint and a slide with a massless carriage, both leaves without
/// `<inertial>`.
const MASSLESS_LEAVES: &str = r#"
  <joint name="pan" type="continuous"><parent link="forearm"/><child link="camera"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/></joint>
  <link name="camera"/>
  <joint name="slide" type="prismatic"><parent link="upper"/><child link="carriage"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
  <link name="carriage"/>"#;

fn load(text: &str) -> Model {
    load_str(text, Path::new("arm.urdf"), "robots/arm.urdf").unwrap()
}

fn names(model: &Model) -> Vec<&str> {
    model
        .massless_coordinates()
        .iter()
        .map(|&k| model.coordinates[k].name.as_str())
        .collect()
}

#[test]
fn massless_leaves_are_named_and_their_rows_of_m_are_zero() {
    let text = urdf(LINK_WITH_MASS, MASSLESS_LEAVES);
    let model = load(&text);
    let coords: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(coords, ["shoulder", "elbow", "pan", "slide"]);
    assert_eq!(names(&model), ["pan", "slide"]);
    let warning = model.massless_warning("robots/arm.urdf").unwrap();
    assert!(
        warning.starts_with("robots/arm.urdf: coordinates pan, slide move no mass:"),
        "{warning}"
    );
    // The independent reference (Featherstone's CRBA on the parsed tree) agrees that the
    // rows are zero and the others are not, at a configuration where nothing is aligned.
    let tree = parse_urdf(&text, "arm.urdf").unwrap();
    let q = [0.7, -1.1, 0.4, 0.15];
    let m = crba(&tree, &q).unwrap();
    let interpreted = {
        let vars = model.assignment(&q, &[0.0; 4]);
        Evaluator::new(&model.graph, &model.mass).eval(&model.graph, &vars)
    };
    for i in 0..4 {
        for j in 0..4 {
            assert!((interpreted[i * 4 + j] - m[(i, j)]).abs() < 1e-12);
            if i >= 2 || j >= 2 {
                assert_eq!(m[(i, j)], 0.0, "reference M[{i}][{j}]");
            }
        }
        assert!(i >= 2 || m[(i, i)] > 1e-3, "reference M[{i}][{i}]");
    }
}

#[test]
fn a_massless_link_that_carries_mass_further_out_is_not_massless() {
    // The forearm has no <inertial>, but the pan joint's camera has one: the elbow moves
    // the camera, the pan joint moves it too.
    let camera_with_mass = MASSLESS_LEAVES.replace(
        r#"<link name="camera"/>"#,
        &format!(r#"<link name="camera">{LINK_WITH_MASS}</link>"#),
    );
    let model = load(&urdf("", &camera_with_mass));
    assert_eq!(names(&model), ["slide"]);
    let warning = model.massless_warning("robots/arm.urdf").unwrap();
    assert!(
        warning.starts_with("robots/arm.urdf: coordinate slide moves no mass:"),
        "{warning}"
    );
}

#[test]
fn a_massless_joint_followed_by_a_mimic_that_moves_mass_is_not_massless() {
    // `pan` moves only the massless camera, but `tilt` mimics it and moves a mass.
    let extra = format!(
        r#"{MASSLESS_LEAVES}
  <joint name="tilt" type="revolute"><parent link="upper"/><child link="weight"/>
    <origin xyz="0 -0.1 0"/><axis xyz="0 1 0"/><mimic joint="pan" multiplier="-2"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="weight">{LINK_WITH_MASS}</link>"#
    );
    let model = load(&urdf(LINK_WITH_MASS, &extra));
    assert_eq!(names(&model), ["slide"]);
}

#[test]
fn a_kinematics_only_description_moves_no_mass_at_all() {
    let model = load(&urdf("", MASSLESS_LEAVES).replace(LINK_WITH_MASS, ""));
    assert_eq!(names(&model), ["shoulder", "elbow", "pan", "slide"]);
    let warning = model.massless_warning("robots/arm.urdf").unwrap();
    assert!(
        warning.starts_with("robots/arm.urdf: no coordinate moves mass: M(q) = 0 at every q"),
        "{warning}"
    );
}

#[test]
fn every_coordinate_of_the_bundled_models_moves_mass() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/descriptions");
    for name in ["panda.urdf", "ur5.urdf", "puma560.dh.toml", "pelican.toml"] {
        let model = eldyn_codegen::load(&dir.join(name), name).unwrap();
        assert!(model.massless_coordinates().is_empty(), "{name}");
        assert_eq!(model.massless_warning(name), None, "{name}");
    }
}

#[test]
fn lambda_min_of_a_model_with_a_massless_coordinate_is_exactly_zero() {
    let extra = r#"
  <joint name="pan" type="continuous"><parent link="forearm"/><child link="camera"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/></joint>
  <link name="camera"/>"#;
    let mut model = load(&urdf(LINK_WITH_MASS, extra));
    assert_eq!(names(&model), ["pan"]);
    let dynamics = model.dynamics();
    let b = compute_bounds(&model, &dynamics, &BoundsOptions::default());
    match b.tight.lambda_min {
        Value::Certified { certified, sampled } => {
            assert_eq!(
                certified.to_bits(),
                0.0f64.to_bits(),
                "+0, not -0 or round-off"
            );
            assert_eq!(sampled.to_bits(), 0.0f64.to_bits());
        }
        v => panic!("λmin: {v:?}"),
    }
    let stats = b
        .stats
        .iter()
        .find(|s| s.name == "tight.lambda_min")
        .unwrap();
    assert!(stats.converged && stats.boxes == 0, "{stats:?}");
    // λmax still comes from its search, and bounds M at a sample point from above.
    let Value::Certified {
        certified: lmax, ..
    } = b.tight.lambda_max
    else {
        panic!("λmax: {:?}", b.tight.lambda_max)
    };
    let q = [0.3, 0.9, -0.4];
    let vars = model.assignment(&q, &[0.0; 3]);
    let m = Evaluator::new(&model.graph, &model.mass).eval(&model.graph, &vars);
    assert!(m[0] > 0.0 && m[0] <= lmax, "M00 {} vs λmax {lmax}", m[0]);
}
