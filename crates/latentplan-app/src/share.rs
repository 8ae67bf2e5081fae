//! The share link: scene, start, goal and planner packed into a URL fragment.
//!
//! ```text
//! #v=1&o=c1.5,0.2,0.3;r0.5,-1.5,0.9,-1&k=3.17;4.17&s=-30,40&g=60,90&p=astar&c=joint
//! ```
//! * `o`: obstacles, `;`-separated: `c<x>,<y>,<r>` a circle, `r<x0>,<y0>,<x1>,<y1>` a rectangle;
//! * `k`: painted cells `<row>.<col>`, `;`-separated;
//! * `s`, `g`: start and goal `θ1,θ2` in degrees;
//! * `p`, `c`: planner and criterion ids (see [`crate::plan`]);
//! * `r=1`: open the replay of the planner's search once the map is ready (a lesson link).
//!
//! Numbers are written in Rust's shortest round-trip form, so a link loads back bit for bit.
//! Decoding validates through [`Scene::from_value`], so a bad link gives the same messages as
//! a bad scene file.

use latentplan_core::Scene;
use latentplan_core::scene::Shape;
use serde_json::{Value, json};

use crate::plan::{Criterion, PlannerKind};

/// The format version written into every link.
pub const VERSION: u32 = 1;

/// What a share link carries.
#[derive(Debug, Clone, PartialEq)]
pub struct Shared {
    /// Obstacles, painted cells, start and goal.
    pub scene: Scene,
    /// The planner.
    pub planner: PlannerKind,
    /// The planner's cost criterion.
    pub criterion: Criterion,
    /// Open the replay of the planner's search.
    pub replay: bool,
}

/// Why a fragment could not be read; shown to the user as is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShareError {
    /// A `key=value` pair is malformed or unknown.
    #[error("share link: {0}")]
    Syntax(String),
    /// The pieces parse but do not make a valid scene.
    #[error("share link: {0}")]
    Scene(#[from] latentplan_core::SceneError),
}

fn syntax(msg: impl Into<String>) -> ShareError {
    ShareError::Syntax(msg.into())
}

/// Writes the fragment (without the leading `#`).
pub fn encode(shared: &Shared) -> String {
    let mut parts = vec![format!("v={VERSION}")];
    let obstacles: Vec<String> = shared
        .scene
        .obstacles
        .iter()
        .map(|s| match *s {
            Shape::Circle { center, radius } => format!("c{},{},{}", center.x, center.y, radius),
            Shape::Rect { min, max } => format!("r{},{},{},{}", min.x, min.y, max.x, max.y),
        })
        .collect();
    if !obstacles.is_empty() {
        parts.push(format!("o={}", obstacles.join(";")));
    }
    if !shared.scene.cells.is_empty() {
        let cells: Vec<String> = shared
            .scene
            .cells
            .iter()
            .map(|(r, c)| format!("{r}.{c}"))
            .collect();
        parts.push(format!("k={}", cells.join(";")));
    }
    if let Some(q) = shared.scene.start {
        parts.push(format!("s={},{}", q.x, q.y));
    }
    if let Some(q) = shared.scene.goal {
        parts.push(format!("g={},{}", q.x, q.y));
    }
    parts.push(format!("p={}", shared.planner));
    parts.push(format!("c={}", shared.criterion));
    if shared.replay {
        parts.push("r=1".to_owned());
    }
    parts.join("&")
}

/// Reads a fragment written by [`encode`] (a leading `#` and percent-escapes are accepted).
///
/// Returns `Ok(None)` for an empty fragment: nothing was shared.
pub fn decode(fragment: &str) -> Result<Option<Shared>, ShareError> {
    let text = percent_decode(fragment.trim().trim_start_matches('#'))?;
    if text.trim().is_empty() {
        return Ok(None);
    }
    let mut version = None;
    let mut scene = serde_json::Map::new();
    let mut planner = PlannerKind::default();
    let mut criterion = Criterion::default();
    let mut replay = false;
    for pair in text.split('&').filter(|p| !p.is_empty()) {
        let (key, value) = pair
            .split_once('=')
            .ok_or_else(|| syntax(format!("{pair:?} is not key=value")))?;
        match key {
            "v" => version = Some(value),
            "o" => {
                let shapes = value
                    .split(';')
                    .filter(|s| !s.is_empty())
                    .enumerate()
                    .map(|(i, s)| shape_value(s, i))
                    .collect::<Result<Vec<_>, _>>()?;
                scene.insert("obstacles".into(), Value::Array(shapes));
            }
            "k" => {
                let cells = value
                    .split(';')
                    .filter(|s| !s.is_empty())
                    .enumerate()
                    .map(|(i, s)| {
                        let (r, c) = s
                            .split_once('.')
                            .ok_or_else(|| syntax(format!("cells[{i}]: {s:?} is not row.col")))?;
                        let int = |t: &str| {
                            t.parse::<u64>()
                                .map_err(|_| syntax(format!("cells[{i}]: {s:?} is not row.col")))
                        };
                        Ok(json!([int(r)?, int(c)?]))
                    })
                    .collect::<Result<Vec<_>, ShareError>>()?;
                scene.insert("cells".into(), Value::Array(cells));
            }
            "s" | "g" => {
                let name = if key == "s" { "start" } else { "goal" };
                let v = numbers(value, 2, name)?;
                scene.insert(name.into(), Value::Array(v));
            }
            "p" => planner = value.parse::<PlannerKind>().map_err(syntax)?,
            "c" => {
                criterion = value
                    .parse::<Criterion>()
                    .map_err(|_| syntax(format!("unknown criterion {value:?}")))?
            }
            "r" => {
                replay = match value {
                    "1" => true,
                    "0" => false,
                    _ => return Err(syntax(format!("r={value:?}: expected r=1 or r=0"))),
                }
            }
            // A lesson link's keys (crate::lesson), read there.
            k if crate::lesson::KEYS.contains(&k) => {}
            other => return Err(syntax(format!("unknown key {other:?}"))),
        }
    }
    match version {
        Some(v) if v == VERSION.to_string() => {}
        Some(v) => {
            return Err(syntax(format!(
                "unsupported version {v:?} (expected {VERSION})"
            )));
        }
        None => return Err(syntax("missing v=1")),
    }
    scene.insert("version".into(), json!(latentplan_core::scene::VERSION));
    let scene = Scene::from_value(&Value::Object(scene))?;
    Ok(Some(Shared {
        scene,
        planner,
        criterion,
        replay,
    }))
}

fn shape_value(s: &str, i: usize) -> Result<Value, ShareError> {
    let path = format!("obstacles[{i}]");
    let mut chars = s.chars();
    let kind = chars.next();
    let rest = chars.as_str();
    match kind {
        Some('c') => {
            let v = numbers(rest, 3, &path)?;
            Ok(json!({"circle": {"center": [v[0], v[1]], "radius": v[2]}}))
        }
        Some('r') => {
            let v = numbers(rest, 4, &path)?;
            Ok(json!({"rect": {"min": [v[0], v[1]], "max": [v[2], v[3]]}}))
        }
        _ => Err(syntax(format!(
            "{path}: {s:?} is neither c<x>,<y>,<r> nor r<x0>,<y0>,<x1>,<y1>"
        ))),
    }
}

/// `n` comma-separated finite numbers as JSON values.
fn numbers(s: &str, n: usize, path: &str) -> Result<Vec<Value>, ShareError> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != n {
        return Err(syntax(format!(
            "{path}: expected {n} numbers, found {:?}",
            s
        )));
    }
    parts
        .iter()
        .map(|p| {
            let x: f64 = p
                .trim()
                .parse()
                .map_err(|_| syntax(format!("{path}: {p:?} is not a number")))?;
            serde_json::Number::from_f64(x)
                .map(Value::Number)
                .ok_or_else(|| syntax(format!("{path}: {p:?} is not a finite number")))
        })
        .collect()
}

/// Undoes `%XX` escapes (a browser or a chat client may add them).
///
/// # Errors
/// A `%` not followed by two hex digits, or escapes that are not UTF-8.
pub fn percent_decode(s: &str) -> Result<String, ShareError> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .ok_or_else(|| syntax("truncated %-escape"))?;
            let b =
                u8::from_str_radix(hex, 16).map_err(|_| syntax(format!("bad %-escape %{hex}")))?;
            out.push(b);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| syntax("not UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn sample() -> Shared {
        Shared {
            scene: Scene {
                obstacles: vec![
                    Shape::Circle {
                        center: DVec2::new(1.5, 0.2),
                        radius: 0.3,
                    },
                    Shape::Rect {
                        min: DVec2::new(0.1 + 0.2, -1.5),
                        max: DVec2::new(0.9, -1.0 / 3.0),
                    },
                ],
                cells: vec![(3, 17), (4, 17), (31, 23)],
                start: Some(DVec2::new(-30.0, 40.123_456_789_012_34)),
                goal: Some(DVec2::new(60.0, 90.0)),
            },
            planner: PlannerKind::Straight,
            criterion: Criterion::Tip,
            replay: true,
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let s = sample();
        let text = encode(&s);
        let back = decode(&format!("#{text}"))
            .expect("should decode")
            .expect("not empty");
        assert_eq!(back, s, "{text}");
        // Bit-exact, not just approximately equal.
        let (Shape::Rect { min, .. }, Shape::Rect { min: m2, .. }) =
            (s.scene.obstacles[1], back.scene.obstacles[1])
        else {
            panic!("shape kinds changed")
        };
        assert_eq!(min.x.to_bits(), m2.x.to_bits());
    }

    #[test]
    fn round_trip_of_defaults_and_empty_scene() {
        let s = Shared {
            scene: Scene::default(),
            planner: PlannerKind::default(),
            criterion: Criterion::default(),
            replay: false,
        };
        assert!(!encode(&s).contains("r="), "no key for the default");
        assert_eq!(decode(&encode(&s)).expect("decodes"), Some(s));
        assert_eq!(decode("").expect("empty is fine"), None);
        assert_eq!(decode("#").expect("empty is fine"), None);
    }

    #[test]
    fn percent_escapes_are_accepted() {
        let s = sample();
        let escaped = encode(&s).replace(',', "%2C").replace(';', "%3B");
        assert_eq!(decode(&escaped).expect("decodes"), Some(s));
    }

    #[test]
    fn malformed_fragments_are_errors_not_panics() {
        for bad in [
            "garbage",
            "v=2",
            "o=c1,2,3",
            "v=1&o=c1,2",
            "v=1&o=x1,2,3",
            "v=1&o=cNaN,0,0.2",
            "v=1&r=yes",
            "v=1&o=c1,inf,0.2",
            "v=1&o=c1,1,-0.2",
            "v=1&o=r1,1,0,0",
            "v=1&k=40.1",
            "v=1&k=1-1",
            "v=1&s=0",
            "v=1&s=0,200",
            "v=1&p=teleport",
            "v=1&c=luck",
            "v=1&zz=1",
            "v=1&o=c%ZZ",
            "v=1&o=c%2",
            "v=1&o=c1,2,3&&&=",
            "%FF%FE",
            "v=1&o=r",
            "v=1&o=c,,",
        ] {
            let r = decode(bad);
            assert!(r.is_err(), "{bad:?} should be rejected, got {r:?}");
            assert!(!r.expect_err("checked").to_string().is_empty());
        }
    }

    mod arbitrary_fragments {
        use super::super::{decode, encode};
        use proptest::prelude::*;

        /// Fragments built from the link's own alphabet (keys, separators, shape letters,
        /// numbers, escapes), so that most get past the first split and reach the number and
        /// scene checks.
        fn fragment() -> impl Strategy<Value = String> {
            let piece = prop_oneof![
                Just("v=1".to_owned()),
                Just("&".to_owned()),
                Just("=".to_owned()),
                Just(";".to_owned()),
                Just(",".to_owned()),
                Just(".".to_owned()),
                Just("%".to_owned()),
                Just("o=c".to_owned()),
                Just("o=r".to_owned()),
                Just("k=".to_owned()),
                Just("s=".to_owned()),
                Just("g=".to_owned()),
                Just("p=".to_owned()),
                Just("c=".to_owned()),
                any::<f32>().prop_map(|x| x.to_string()),
                (0u32..40).prop_map(|n| n.to_string()),
                "[a-z%0-9]{1,3}",
            ];
            prop::collection::vec(piece, 0..24).prop_map(|p| p.concat())
        }

        proptest! {
            #[test]
            fn decoding_never_panics_and_errors_say_why(text in fragment()) {
                match decode(&text) {
                    Ok(Some(shared)) => {
                        // What decodes, re-encodes to a link that decodes to the same.
                        prop_assert_eq!(decode(&encode(&shared)).ok().flatten(), Some(shared));
                    }
                    Ok(None) => {}
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
            }

            #[test]
            fn arbitrary_text_never_panics(text in "\\PC{0,80}") {
                let _ = decode(&text);
            }
        }
    }

    #[test]
    fn scene_errors_name_the_item() {
        let e = decode("v=1&o=c1,1,0.2;r1,1,0,0").expect_err("min above max");
        assert!(e.to_string().contains("obstacles[1]"), "{e}");
    }
}
