//! The share link's half of the fragment ([`super`]): scene, start, goal and planner.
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
//! Numbers are rounded to what the scene can hold: workspace coordinates and sizes to
//! [`WORKSPACE_DECIMALS`] decimals, start and goal to [`ANGLE_DECIMALS`], unless rounding would
//! change what the scene means (a shape's cells, a shape's validity, whether the start or goal
//! collides); that number is then written exactly, in Rust's shortest round-trip form. A link
//! written from a loaded link is the same link, and its numbers load back bit for bit.
//! Decoding validates through [`Scene::from_value`], so a bad link gives the same messages as
//! a bad scene file. Every key but the lesson's ([`super::lesson::KEYS`], which the link hands
//! to the lesson) is read here, and one this half does not know is an error.

use latentplan_core::collision::CollisionChecker;
use latentplan_core::mask::Mask;
use latentplan_core::scene::Shape;
use latentplan_core::{Joints, Scene, kinematics};
use serde_json::{Value, json};

use super::{Fragment, Piece};
use crate::plan::{Criterion, PlannerKind};

/// The format version written into every link.
pub const VERSION: u32 = 1;

/// Decimals a link keeps of a workspace coordinate or size: 1e-4, a 1,250th of a mask cell.
pub const WORKSPACE_DECIMALS: usize = 4;

/// Decimals a link keeps of a joint angle in degrees: 0.01°, which moves the tip by at most
/// 3.5e-4.
pub const ANGLE_DECIMALS: usize = 2;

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

/// The share link's keys, `&`-joined ([`super::encode`] writes the whole fragment).
pub(super) fn keys(shared: &Shared) -> String {
    let mut parts = vec![format!("v={VERSION}")];
    let obstacles: Vec<String> = shared
        .scene
        .obstacles
        .iter()
        .map(|s| {
            let kind = match s {
                Shape::Circle { .. } => 'c',
                Shape::Rect { .. } => 'r',
            };
            format!("{kind}{}", shape_numbers(s).join(","))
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
    let checker = (shared.scene.start.is_some() || shared.scene.goal.is_some())
        .then(|| CollisionChecker::new(&shared.scene.mask()));
    if let (Some(q), Some(checker)) = (shared.scene.start, &checker) {
        parts.push(format!("s={}", angles(q, checker)));
    }
    if let (Some(q), Some(checker)) = (shared.scene.goal, &checker) {
        parts.push(format!("g={}", angles(q, checker)));
    }
    parts.push(format!("p={}", shared.planner));
    parts.push(format!("c={}", shared.criterion));
    if shared.replay {
        parts.push("r=1".to_owned());
    }
    parts.join("&")
}

/// `x` with at most `decimals` decimals and no trailing zeros (`-0` is written `0`).
fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// `x` as [`fixed`] writes it, and the number that text reads back as.
fn rounded(x: f64, decimals: usize) -> (String, f64) {
    let text = fixed(x, decimals);
    let back = text.parse().unwrap_or(f64::NAN);
    (text, back)
}

/// A shape's numbers as the link writes them: rounded to [`WORKSPACE_DECIMALS`] when the rounded
/// shape is still valid and occupies the same cells, else exact.
fn shape_numbers(shape: &Shape) -> Vec<String> {
    let values = match *shape {
        Shape::Circle { center, radius } => vec![center.x, center.y, radius],
        Shape::Rect { min, max } => vec![min.x, min.y, max.x, max.y],
    };
    let (texts, backs): (Vec<String>, Vec<f64>) = values
        .iter()
        .map(|&x| rounded(x, WORKSPACE_DECIMALS))
        .unzip();
    let same = match (*shape, backs.as_slice()) {
        (Shape::Circle { .. }, &[x, y, r]) => {
            let c = Shape::Circle {
                center: glam::DVec2::new(x, y),
                radius: r,
            };
            r > 0.0 && x.is_finite() && y.is_finite() && Mask::of_shape(&c) == Mask::of_shape(shape)
        }
        (Shape::Rect { .. }, &[x0, y0, x1, y1]) => {
            let r = Shape::Rect {
                min: glam::DVec2::new(x0, y0),
                max: glam::DVec2::new(x1, y1),
            };
            x0 < x1 && y0 < y1 && Mask::of_shape(&r) == Mask::of_shape(shape)
        }
        _ => false,
    };
    if same {
        texts
    } else {
        values.iter().map(f64::to_string).collect()
    }
}

/// A start or goal as the link writes it: rounded to [`ANGLE_DECIMALS`] when the rounded
/// configuration collides exactly when `q` does (and keeps its side of the joint limits), else
/// exact.
fn angles(q: Joints, checker: &CollisionChecker) -> String {
    let ((t1, a), (t2, b)) = (rounded(q.x, ANGLE_DECIMALS), rounded(q.y, ANGLE_DECIMALS));
    let r = Joints::new(a, b);
    if r.is_finite()
        && kinematics::within_limits(r) == kinematics::within_limits(q)
        && checker.collides(r) == checker.collides(q)
    {
        format!("{t1},{t2}")
    } else {
        format!("{},{}", q.x, q.y)
    }
}

/// Reads the share link's pieces of a fragment ([`super::decode`]): a piece whose escapes
/// cannot be undone is an error before anything else is read.
///
/// Returns `Ok(None)` for an empty fragment: nothing was shared.
pub(super) fn read(fragment: &Fragment) -> Result<Option<Shared>, ShareError> {
    if let Some(why) = fragment.pieces.iter().find_map(|p| match p {
        Piece::Undecodable(_, why) => Some(why),
        _ => None,
    }) {
        return Err(syntax(why.clone()));
    }
    if fragment.blank {
        return Ok(None);
    }
    let mut version = None;
    let mut scene = serde_json::Map::new();
    let mut planner = PlannerKind::default();
    let mut criterion = Criterion::default();
    let mut replay = false;
    for piece in &fragment.pieces {
        let (key, value) = match piece {
            Piece::Pair(key, value) => (key.as_str(), value.as_str()),
            Piece::Bare(text) if text.is_empty() => continue,
            Piece::Bare(text) | Piece::Undecodable(text, _) => {
                return Err(syntax(format!("{text:?} is not key=value")));
            }
        };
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::lesson::Lesson;
    use glam::DVec2;

    /// The whole link of `shared`, without lesson keys.
    fn encode(shared: &Shared) -> String {
        crate::link::encode(shared, &Lesson::default())
    }

    /// The share half of a link.
    fn decode(fragment: &str) -> Result<Option<Shared>, ShareError> {
        crate::link::decode(fragment).shared
    }

    fn sample() -> Shared {
        Shared {
            scene: Scene {
                obstacles: vec![
                    Shape::Circle {
                        center: DVec2::new(1.5, 0.2),
                        radius: 0.3,
                    },
                    Shape::Rect {
                        min: DVec2::new(0.3, -1.5),
                        max: DVec2::new(0.9, -0.3333),
                    },
                ],
                cells: vec![(3, 17), (4, 17), (31, 23)],
                start: Some(DVec2::new(-30.0, 40.12)),
                goal: Some(DVec2::new(60.0, 90.0)),
            },
            planner: PlannerKind::Straight,
            criterion: Criterion::Tip,
            replay: true,
        }
    }

    #[test]
    fn round_trip_is_exact_at_link_precision() {
        let s = sample();
        let text = encode(&s);
        assert!(text.contains("r0.3,-1.5,0.9,-0.3333") && text.contains("s=-30,40.12"));
        let back = decode(&format!("#{text}"))
            .expect("should decode")
            .expect("not empty");
        assert_eq!(back, s, "{text}");
        // Bit-exact, not just approximately equal.
        let (Shape::Rect { max, .. }, Shape::Rect { max: m2, .. }) =
            (s.scene.obstacles[1], back.scene.obstacles[1])
        else {
            panic!("shape kinds changed")
        };
        assert_eq!(max.y.to_bits(), m2.y.to_bits());
    }

    /// The numbers of a scene's shapes and start/goal, in link order.
    fn numbers_of(scene: &Scene) -> Vec<f64> {
        let mut v = Vec::new();
        for s in &scene.obstacles {
            match *s {
                Shape::Circle { center, radius } => v.extend([center.x, center.y, radius]),
                Shape::Rect { min, max } => v.extend([min.x, min.y, max.x, max.y]),
            }
        }
        for q in scene.start.iter().chain(&scene.goal) {
            v.extend([q.x, q.y]);
        }
        v
    }

    #[test]
    fn long_floats_are_rounded_to_what_the_scene_holds() {
        let mut s = sample();
        s.scene.obstacles = vec![
            Shape::Circle {
                center: DVec2::new(0.896_593_034_267_425_5, -1.234_567_890_123),
                radius: 0.300_000_000_000_000_04,
            },
            Shape::Rect {
                min: DVec2::new(0.1 + 0.2, -1.5),
                max: DVec2::new(0.9, -1.0 / 3.0),
            },
        ];
        s.scene.start = Some(DVec2::new(-30.000_000_000_000_004, 40.123_456_789_012_34));
        s.scene.goal = Some(DVec2::new(60.987_654_321, 90.0));
        let text = encode(&s);
        assert!(
            text.contains("o=c0.8966,-1.2346,0.3;r0.3,-1.5,0.9,-0.3333")
                && text.contains("s=-30,40.12&g=60.99,90"),
            "{text}"
        );
        let back = decode(&text).expect("decodes").expect("not empty");
        assert_eq!(back.scene.mask(), s.scene.mask(), "{text}");
        assert_eq!(back.scene.cells, s.scene.cells);
        let (a, b) = (numbers_of(&s.scene), numbers_of(&back.scene));
        assert_eq!(a.len(), b.len());
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            // Workspace numbers first (7), then the four angles.
            let half_unit = if k < 7 { 0.5e-4 } else { 0.5e-2 };
            assert!((x - y).abs() <= half_unit * (1.0 + 1e-9), "{k}: {x} → {y}");
        }
        // A link written from a loaded link is the same link, and loads back bit for bit.
        assert_eq!(encode(&back), text);
        assert_eq!(decode(&encode(&back)).expect("decodes"), Some(back));
    }

    #[test]
    fn rounding_that_would_change_the_cells_keeps_the_number_exact() {
        // The rect reaches 2e-5 past the grid line x = 0.125 into column 9; rounded to 0.125 it
        // would only touch that column and leave its cells free.
        let edge = 0.125_02;
        let shape = Shape::Rect {
            min: DVec2::new(-0.3, 0.6),
            max: DVec2::new(edge, 0.8),
        };
        let naive = Shape::Rect {
            min: DVec2::new(-0.3, 0.6),
            max: DVec2::new(0.125, 0.8),
        };
        assert_ne!(
            Mask::of_shape(&shape),
            Mask::of_shape(&naive),
            "the case bites"
        );
        // Shapes that rounding would make invalid (zero width, zero radius) also stay exact,
        // even where they occupy no cell at all (outside the workspace).
        let thin = Shape::Rect {
            min: DVec2::new(5.000_01, 5.0),
            max: DVec2::new(5.000_03, 6.0),
        };
        let dot = Shape::Circle {
            center: DVec2::new(-5.0, 5.0),
            radius: 0.000_01,
        };
        let mut s = sample();
        s.scene.obstacles = vec![shape, thin, dot];
        let text = encode(&s);
        assert!(
            text.contains("r-0.3,0.6,0.12502,0.8;r5.00001,5,5.00003,6;c-5,5,0.00001"),
            "{text}"
        );
        let back = decode(&text).expect("decodes").expect("not empty");
        assert_eq!(back.scene.mask(), s.scene.mask());
        assert_eq!(back.scene.obstacles, s.scene.obstacles);
        assert_eq!(encode(&back), text);
    }

    #[test]
    fn rounding_never_moves_a_start_or_goal_into_or_out_of_collision() {
        let obstacle = Shape::Rect {
            min: DVec2::new(1.2, 0.8),
            max: DVec2::new(1.6, 1.2),
        };
        let scene = Scene {
            obstacles: vec![obstacle],
            ..Scene::default()
        };
        let checker = CollisionChecker::new(&scene.mask());
        // θ1 = 10°: find where the swinging link 2 first meets the obstacle.
        let at = |t2: f64| checker.collides(Joints::new(10.0, t2));
        let first = (5..150)
            .map(f64::from)
            .find(|&t| at(t) != at(5.0))
            .expect("the obstacle lies on link 2's circle at θ1 = 10°");
        let (mut lo, mut hi) = (first - 1.0, first);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if at(mid) == at(lo) {
                lo = mid
            } else {
                hi = mid
            }
        }
        let mut flips = 0;
        for k in (-60..=60).filter(|k| *k != 0) {
            let q = Joints::new(10.0, lo + f64::from(k) * 1e-4);
            let naive: f64 = fixed(q.y, ANGLE_DECIMALS).parse().expect("a number");
            if at(naive) != at(q.y) {
                flips += 1;
            }
            let mut s = sample();
            s.scene = Scene {
                start: Some(q),
                goal: Some(q),
                ..scene.clone()
            };
            let back = decode(&encode(&s)).expect("decodes").expect("not empty");
            for r in [back.scene.start, back.scene.goal] {
                let r = r.expect("kept");
                assert_eq!(checker.collides(r), checker.collides(q), "{q} → {r}");
                assert!((r - q).abs().max_element() <= 0.005 + 1e-9, "{q} → {r}");
            }
        }
        assert!(
            flips > 0,
            "plain rounding flips some of these configurations"
        );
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
        use super::{decode, encode};
        use latentplan_core::CollisionChecker;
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
                        // What decodes, re-encodes to a link that decodes to the same cells,
                        // planner and keys; that link is a fixed point and loads bit for bit.
                        let link = encode(&shared);
                        let once = decode(&link).ok().flatten();
                        prop_assert!(once.is_some(), "{} does not decode", link);
                        let once = once.expect("checked");
                        prop_assert_eq!(once.scene.mask(), shared.scene.mask());
                        prop_assert_eq!(&once.scene.cells, &shared.scene.cells);
                        prop_assert_eq!(
                            (once.planner, once.criterion, once.replay),
                            (shared.planner, shared.criterion, shared.replay)
                        );
                        let checker = CollisionChecker::new(&shared.scene.mask());
                        for (q, r) in [
                            (shared.scene.start, once.scene.start),
                            (shared.scene.goal, once.scene.goal),
                        ] {
                            prop_assert_eq!(q.is_some(), r.is_some());
                            if let (Some(q), Some(r)) = (q, r) {
                                prop_assert_eq!(checker.collides(q), checker.collides(r));
                            }
                        }
                        prop_assert_eq!(&encode(&once), &link);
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
