//! Scenes: obstacle shapes, painted cells and an optional start/goal, in the JSON format of
//! `docs/conventions.md`.
//!
//! ```json
//! {"version": 1,
//!  "obstacles": [{"circle": {"center": [1.5, 0.2], "radius": 0.3}},
//!                {"rect": {"min": [0.5, -1.5], "max": [0.9, -1.0]}}],
//!  "cells": [[3, 17], [4, 17]],
//!  "start": [-30, 40], "goal": [60, 90]}
//! ```
//! Parsing is strict: unknown keys, a wrong version, non-finite numbers, non-positive sizes,
//! `min` not below `max` and cells outside the grid are errors that name the offending item.

use glam::DVec2;
use serde_json::{Map, Value};

use crate::kinematics::{self, Joints};
use crate::mask::{self, Mask};

/// The scene format version this crate reads and writes.
pub const VERSION: u64 = 1;

/// The most obstacle shapes a scene may hold: far more than a drawn scene needs (the wild
/// family has at most 40), few enough that a scene file or a share link cannot ask for hours
/// of collision checks.
pub const MAX_OBSTACLES: usize = 256;

pub use crate::geometry::Shape;

/// A shape in the scene format.
fn shape_json(shape: Shape) -> Value {
    match shape {
        Shape::Circle { center, radius } => {
            serde_json::json!({"circle": {"center": [center.x, center.y], "radius": radius}})
        }
        Shape::Rect { min, max } => {
            serde_json::json!({"rect": {"min": [min.x, min.y], "max": [max.x, max.y]}})
        }
    }
}

/// A scene: the obstacles and painted cells whose union is the mask, and an optional start and
/// goal configuration (degrees).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// Obstacle shapes.
    pub obstacles: Vec<Shape>,
    /// Cells painted directly, as `(row, col)`.
    pub cells: Vec<(usize, usize)>,
    /// Start configuration in degrees.
    pub start: Option<Joints>,
    /// Goal configuration in degrees.
    pub goal: Option<Joints>,
}

/// Why a scene was rejected; the message names the offending item.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The text is not JSON.
    #[error("invalid JSON: {0}")]
    Json(String),
    /// The JSON does not describe a valid scene.
    #[error("{path}: {message}")]
    Invalid {
        /// Where in the document, e.g. `obstacles[2].rect.min`.
        path: String,
        /// What is wrong there.
        message: String,
    },
}

fn invalid(path: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        path: path.into(),
        message: message.into(),
    }
}

impl Scene {
    /// An empty scene.
    pub fn empty() -> Self {
        Scene::default()
    }

    /// The obstacle mask: the union of the rasterised shapes and the painted cells.
    pub fn mask(&self) -> Mask {
        let mut m = Mask::EMPTY;
        for s in &self.obstacles {
            m.paint_shape(s);
        }
        for &(r, c) in &self.cells {
            m.set(r, c, true);
        }
        m
    }

    /// Parses and validates a scene from JSON text.
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        let v: Value = serde_json::from_str(text).map_err(|e| SceneError::Json(e.to_string()))?;
        Scene::from_value(&v)
    }

    /// Validates a scene from an already parsed JSON value.
    pub fn from_value(v: &Value) -> Result<Scene, SceneError> {
        let obj = v
            .as_object()
            .ok_or_else(|| invalid("scene", "expected a JSON object"))?;
        check_keys(
            obj,
            "scene",
            &["version", "obstacles", "cells", "start", "goal"],
        )?;
        match obj.get("version") {
            None => return Err(invalid("version", format!("missing (expected {VERSION})"))),
            Some(Value::Number(n)) if n.as_u64() == Some(VERSION) => {}
            Some(other) => {
                return Err(invalid(
                    "version",
                    format!("unsupported version {other} (expected {VERSION})"),
                ));
            }
        }
        let mut scene = Scene::default();
        if let Some(obs) = obj.get("obstacles") {
            let arr = obs
                .as_array()
                .ok_or_else(|| invalid("obstacles", "expected an array"))?;
            if arr.len() > MAX_OBSTACLES {
                return Err(invalid(
                    "obstacles",
                    format!(
                        "{} shapes, more than the {MAX_OBSTACLES} a scene may hold",
                        arr.len()
                    ),
                ));
            }
            for (i, o) in arr.iter().enumerate() {
                scene
                    .obstacles
                    .push(parse_shape(o, &format!("obstacles[{i}]"))?);
            }
        }
        if let Some(cells) = obj.get("cells") {
            let arr = cells
                .as_array()
                .ok_or_else(|| invalid("cells", "expected an array of [row, col]"))?;
            if arr.len() > mask::ROWS * mask::COLS {
                return Err(invalid(
                    "cells",
                    format!(
                        "{} cells, more than the mask's {}",
                        arr.len(),
                        mask::ROWS * mask::COLS
                    ),
                ));
            }
            for (i, c) in arr.iter().enumerate() {
                scene.cells.push(parse_cell(c, &format!("cells[{i}]"))?);
            }
        }
        for (key, slot) in [("start", &mut scene.start), ("goal", &mut scene.goal)] {
            if let Some(q) = obj.get(key) {
                let q = parse_vec2(q, key)?;
                if !kinematics::within_limits(q) {
                    return Err(invalid(
                        key,
                        format!(
                            "[{}, {}] is outside the joint limits θ1 ∈ [-90, 90], θ2 ∈ [5, 150]",
                            q.x, q.y
                        ),
                    ));
                }
                *slot = Some(q);
            }
        }
        Ok(scene)
    }

    /// The scene as a JSON value in the conventions' format.
    pub fn to_value(&self) -> Value {
        let mut obj = Map::new();
        obj.insert("version".into(), VERSION.into());
        obj.insert(
            "obstacles".into(),
            self.obstacles.iter().map(|s| shape_json(*s)).collect(),
        );
        obj.insert(
            "cells".into(),
            self.cells
                .iter()
                .map(|&(r, c)| serde_json::json!([r, c]))
                .collect(),
        );
        if let Some(q) = self.start {
            obj.insert("start".into(), serde_json::json!([q.x, q.y]));
        }
        if let Some(q) = self.goal {
            obj.insert("goal".into(), serde_json::json!([q.x, q.y]));
        }
        Value::Object(obj)
    }

    /// The scene as pretty-printed JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.to_value())
            .expect("a scene value should always serialise")
    }
}

fn check_keys(obj: &Map<String, Value>, path: &str, allowed: &[&str]) -> Result<(), SceneError> {
    match obj.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(invalid(
            path,
            format!("unknown key {k:?} (expected {})", allowed.join(", ")),
        )),
        None => Ok(()),
    }
}

fn parse_number(v: &Value, path: &str) -> Result<f64, SceneError> {
    let x = v
        .as_f64()
        .ok_or_else(|| invalid(path, format!("expected a number, found {v}")))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(invalid(path, "must be finite"))
    }
}

fn parse_vec2(v: &Value, path: &str) -> Result<DVec2, SceneError> {
    match v.as_array().map(Vec::as_slice) {
        Some([a, b]) => Ok(DVec2::new(
            parse_number(a, &format!("{path}[0]"))?,
            parse_number(b, &format!("{path}[1]"))?,
        )),
        _ => Err(invalid(path, format!("expected [x, y], found {v}"))),
    }
}

fn parse_shape(v: &Value, path: &str) -> Result<Shape, SceneError> {
    let obj = v
        .as_object()
        .ok_or_else(|| invalid(path, "expected {\"circle\": …} or {\"rect\": …}"))?;
    if obj.len() != 1 {
        return Err(invalid(
            path,
            "expected exactly one of \"circle\" or \"rect\"",
        ));
    }
    let (kind, body) = obj
        .iter()
        .next()
        .expect("an object of length 1 should have an entry");
    let path = format!("{path}.{kind}");
    let body = body
        .as_object()
        .ok_or_else(|| invalid(&path, "expected an object"))?;
    let field = |key: &str| {
        body.get(key)
            .ok_or_else(|| invalid(&path, format!("missing key {key:?}")))
    };
    match kind.as_str() {
        "circle" => {
            check_keys(body, &path, &["center", "radius"])?;
            let center = parse_vec2(field("center")?, &format!("{path}.center"))?;
            let radius = parse_number(field("radius")?, &format!("{path}.radius"))?;
            if radius <= 0.0 {
                return Err(invalid(
                    format!("{path}.radius"),
                    format!("must be positive, found {radius}"),
                ));
            }
            Ok(Shape::Circle { center, radius })
        }
        "rect" => {
            check_keys(body, &path, &["min", "max"])?;
            let min = parse_vec2(field("min")?, &format!("{path}.min"))?;
            let max = parse_vec2(field("max")?, &format!("{path}.max"))?;
            if !(min.x < max.x && min.y < max.y) {
                return Err(invalid(
                    &path,
                    format!(
                        "min [{}, {}] must be below max [{}, {}] on both axes",
                        min.x, min.y, max.x, max.y
                    ),
                ));
            }
            Ok(Shape::Rect { min, max })
        }
        other => Err(invalid(
            path.clone(),
            format!("unknown shape {other:?} (expected \"circle\" or \"rect\")"),
        )),
    }
}

fn parse_cell(v: &Value, path: &str) -> Result<(usize, usize), SceneError> {
    let bad = || {
        invalid(
            path,
            format!(
                "expected [row, col] with row 0–{} and col 0–{}, found {v}",
                mask::ROWS - 1,
                mask::COLS - 1
            ),
        )
    };
    let [r, c] = v
        .as_array()
        .map(Vec::as_slice)
        .and_then(|a| <&[Value; 2]>::try_from(a).ok())
        .ok_or_else(bad)?;
    let (r, c) = (r.as_u64().ok_or_else(bad)?, c.as_u64().ok_or_else(bad)?);
    if r as usize >= mask::ROWS || c as usize >= mask::COLS {
        return Err(bad());
    }
    Ok((r as usize, c as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"{"version": 1,
        "obstacles": [{"circle": {"center": [1.5, 0.2], "radius": 0.3}},
                      {"rect": {"min": [0.5, -1.5], "max": [0.9, -1.0]}}],
        "cells": [[3, 17], [4, 17]], "start": [-30, 40], "goal": [60, 90]}"#;

    #[test]
    fn parses_the_conventions_example() {
        let s = Scene::from_json(EXAMPLE).expect("the example should parse");
        assert_eq!(s.obstacles.len(), 2);
        assert_eq!(s.cells, vec![(3, 17), (4, 17)]);
        assert_eq!(s.start, Some(Joints::new(-30.0, 40.0)));
        let m = s.mask();
        assert!(m.get(3, 17) && m.get(4, 17));
        // Round trip through our own writer.
        assert_eq!(Scene::from_json(&s.to_json()), Ok(s));
    }

    #[test]
    fn minimal_scene_is_empty() {
        let s = Scene::from_json(r#"{"version": 1}"#).expect("should parse");
        assert!(s.mask().is_empty());
    }

    fn err(text: &str) -> String {
        Scene::from_json(text)
            .expect_err("should be rejected")
            .to_string()
    }

    #[test]
    fn errors_name_the_offending_item() {
        assert!(err("{").starts_with("invalid JSON"));
        assert!(err("[]").contains("expected a JSON object"));
        assert!(err(r#"{"obstacles": []}"#).contains("version: missing"));
        assert!(err(r#"{"version": 2}"#).contains("unsupported version 2"));
        assert!(err(r#"{"version": 1, "colour": 3}"#).contains("unknown key \"colour\""));
        let e = err(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [0, 0], "radius": 0.1}}, {"circle": {"center": [0, 0], "radius": -1}}]}"#,
        );
        assert!(e.starts_with("obstacles[1].circle.radius"), "{e}");
        let e =
            err(r#"{"version": 1, "obstacles": [{"circle": {"center": [0, 0], "radius": 0}}]}"#);
        assert!(e.contains("must be positive"), "{e}");
        let e = err(r#"{"version": 1, "obstacles": [{"rect": {"min": [1, 0], "max": [0, 1]}}]}"#);
        assert!(
            e.starts_with("obstacles[0].rect") && e.contains("below"),
            "{e}"
        );
        let e = err(
            r#"{"version": 1, "obstacles": [{"rect": {"min": [0, 0], "max": [1, 1], "z": 1}}]}"#,
        );
        assert!(e.contains("unknown key \"z\""), "{e}");
        let e = err(r#"{"version": 1, "obstacles": [{"hexagon": {}}]}"#);
        assert!(e.contains("unknown shape"), "{e}");
        let e = err(r#"{"version": 1, "cells": [[0, 0], [32, 0]]}"#);
        assert!(e.starts_with("cells[1]"), "{e}");
        let e = err(r#"{"version": 1, "cells": [[0, 24]]}"#);
        assert!(e.starts_with("cells[0]"), "{e}");
        let e = err(r#"{"version": 1, "cells": [[-1, 2]]}"#);
        assert!(e.starts_with("cells[0]"), "{e}");
        let e = err(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1e999, 0], "radius": 1}}]}"#,
        );
        assert!(e.contains("invalid JSON") || e.contains("finite"), "{e}");
        let e = err(r#"{"version": 1, "start": [100, 40]}"#);
        assert!(e.starts_with("start") && e.contains("limits"), "{e}");
        let e = err(r#"{"version": 1, "goal": [0]}"#);
        assert!(e.starts_with("goal"), "{e}");
    }

    #[test]
    fn scenes_larger_than_the_limits_are_errors() {
        let circle = r#"{"circle": {"center": [1, 0], "radius": 0.1}}"#;
        let many = |n: usize| vec![circle; n].join(",");
        let ok = format!(
            r#"{{"version": 1, "obstacles": [{}]}}"#,
            many(MAX_OBSTACLES)
        );
        assert_eq!(
            Scene::from_json(&ok).map(|s| s.obstacles.len()),
            Ok(MAX_OBSTACLES)
        );
        let e = err(&format!(
            r#"{{"version": 1, "obstacles": [{}]}}"#,
            many(MAX_OBSTACLES + 1)
        ));
        assert!(
            e.starts_with("obstacles") && e.contains("more than the 256"),
            "{e}"
        );
        let cells = vec!["[0, 0]"; mask::ROWS * mask::COLS + 1].join(",");
        let e = err(&format!(r#"{{"version": 1, "cells": [{cells}]}}"#));
        assert!(e.starts_with("cells") && e.contains("769 cells"), "{e}");
    }

    /// Arbitrary JSON values, nested a few levels, some shaped almost like a scene: parsing
    /// returns a scene or an error, never panics.
    mod arbitrary_json {
        use super::super::Scene;
        use proptest::prelude::*;
        use serde_json::Value;

        fn json() -> impl Strategy<Value = Value> {
            let leaf = prop_oneof![
                Just(Value::Null),
                any::<bool>().prop_map(Value::Bool),
                any::<i64>().prop_map(Value::from),
                any::<f64>().prop_map(Value::from),
                "[a-z]{0,6}".prop_map(Value::String),
            ];
            leaf.prop_recursive(4, 48, 6, |inner| {
                let keys = prop_oneof![
                    Just("version".to_owned()),
                    Just("obstacles".to_owned()),
                    Just("cells".to_owned()),
                    Just("start".to_owned()),
                    Just("goal".to_owned()),
                    Just("circle".to_owned()),
                    Just("rect".to_owned()),
                    Just("center".to_owned()),
                    Just("radius".to_owned()),
                    Just("min".to_owned()),
                    Just("max".to_owned()),
                    "[a-z]{1,4}",
                ];
                prop_oneof![
                    prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
                    prop::collection::btree_map(keys, inner, 0..6)
                        .prop_map(|m| Value::Object(m.into_iter().collect())),
                ]
            })
        }

        proptest! {
            #[test]
            fn never_panics(v in json()) {
                let _ = Scene::from_value(&v);
                let _ = Scene::from_json(&v.to_string());
            }

            #[test]
            fn never_panics_on_text(text in "\\PC{0,64}") {
                let _ = Scene::from_json(&text);
            }
        }
    }

    #[test]
    fn shapes_outside_the_workspace_are_clipped() {
        let s = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"rect": {"min": [-5, -5], "max": [-0.9, 5]}}]}"#,
        )
        .expect("should parse");
        let m = s.mask();
        assert_eq!(m.count(), 32); // the first column only
        assert!((0..32).all(|r| m.get(r, 0)));
    }
}
