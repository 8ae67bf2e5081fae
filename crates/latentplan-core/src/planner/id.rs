//! The planners of the catalogue by identity: [`PlannerId`] and the latent A*'s [`Criterion`].
//!
//! Names (`astar`, `astar-tip`, `grid-astar`, …) appear only here, in [`PlannerId::name`] and
//! its [`FromStr`]; everything else matches on the enums. Both serialize as their names.
//!
//! # Example
//! ```
//! use latentplan_core::planner::{Criterion, PlannerId};
//! let id: PlannerId = "astar-tip".parse().expect("in the catalogue");
//! assert_eq!(id, PlannerId::LatentAStar(Criterion::Tip));
//! assert_eq!(id.to_string(), "astar-tip");
//! assert!(id.is_latent());
//! assert!("dijkstra".parse::<PlannerId>().is_err());
//! ```

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::{Cost, GridAStar, LatentAStar, Planner, RrtConnect, Straight, cost};

/// The edge cost of the latent A*. Serializes as its name; the capitalised variant names
/// (what the app's saved state held before) are read too.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// Joint-space distance (the paper's: the shortest motion of the joints).
    #[default]
    #[serde(alias = "Joint")]
    Joint,
    /// Distance travelled by the tip in the workspace.
    #[serde(alias = "Tip")]
    Tip,
    /// Joint distance plus a penalty on joint acceleration ([`cost::SMOOTH_WEIGHT`]).
    #[serde(alias = "Smooth")]
    Smooth,
    /// Joint distance weighted against low clearance ([`cost::CLEARANCE_WEIGHT`]).
    #[serde(alias = "Clearance")]
    Clearance,
}

impl Criterion {
    /// Every criterion, in menu order.
    pub const ALL: [Criterion; 4] = [
        Criterion::Joint,
        Criterion::Tip,
        Criterion::Smooth,
        Criterion::Clearance,
    ];

    /// The name (`joint`, `tip`, `smooth`, `clearance`): [`Cost::name`] of its cost.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Joint => "joint",
            Criterion::Tip => "tip",
            Criterion::Smooth => "smooth",
            Criterion::Clearance => "clearance",
        }
    }

    /// Its edge cost with the default weights.
    pub fn cost(self) -> Cost {
        match self {
            Criterion::Joint => Cost::joint(),
            Criterion::Tip => Cost::tip(),
            Criterion::Smooth => Cost::smooth(cost::SMOOTH_WEIGHT),
            Criterion::Clearance => Cost::clearance(cost::CLEARANCE_WEIGHT),
        }
    }
}

impl fmt::Display for Criterion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for Criterion {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        by_name("criterion", &Criterion::ALL, Criterion::name, s)
    }
}

/// A planner of the catalogue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum PlannerId {
    /// A straight segment in the latent square between the inverted start and goal.
    Straight,
    /// A* on the 128 × 128 latent grid with a criterion (the paper's with [`Criterion::Joint`]).
    LatentAStar(Criterion),
    /// Baseline: A* on the 1° joint grid of the true C-space, edges checked.
    GridAStar,
    /// Baseline: RRT-Connect in joint space (seeded), edges checked, shortcut.
    RrtConnect,
}

impl PlannerId {
    /// The catalogue, in the order `latentplan plan --list` prints it.
    pub const ALL: [PlannerId; 7] = [
        PlannerId::Straight,
        PlannerId::LatentAStar(Criterion::Joint),
        PlannerId::LatentAStar(Criterion::Tip),
        PlannerId::LatentAStar(Criterion::Smooth),
        PlannerId::LatentAStar(Criterion::Clearance),
        PlannerId::GridAStar,
        PlannerId::RrtConnect,
    ];

    /// The name used on the command line, in results and in share links.
    pub fn name(self) -> &'static str {
        match self {
            PlannerId::Straight => "straight",
            PlannerId::LatentAStar(Criterion::Joint) => "astar",
            PlannerId::LatentAStar(Criterion::Tip) => "astar-tip",
            PlannerId::LatentAStar(Criterion::Smooth) => "astar-smooth",
            PlannerId::LatentAStar(Criterion::Clearance) => "astar-clearance",
            PlannerId::GridAStar => "grid-astar",
            PlannerId::RrtConnect => "rrt-connect",
        }
    }

    /// What the planner does, in one line.
    pub fn describe(self) -> &'static str {
        match self {
            PlannerId::Straight => {
                "straight line in the latent square between the inverted start and goal"
            }
            PlannerId::LatentAStar(Criterion::Joint) => {
                "A* on the 128×128 latent grid, joint-space distance (the paper's)"
            }
            PlannerId::LatentAStar(Criterion::Tip) => {
                "A* on the latent grid, shortest tip (xy) path"
            }
            PlannerId::LatentAStar(Criterion::Smooth) => {
                "A* on the latent grid, joint distance plus a joint-acceleration penalty"
            }
            PlannerId::LatentAStar(Criterion::Clearance) => {
                "A* on the latent grid, joint distance weighted against low clearance"
            }
            PlannerId::GridAStar => {
                "baseline: A* on the 1° joint grid of the true C-space, edges checked"
            }
            PlannerId::RrtConnect => {
                "baseline: RRT-Connect in joint space (seeded), edges checked, shortcut"
            }
        }
    }

    /// Whether the planner searches the latent square (and so uses the generator).
    pub fn is_latent(self) -> bool {
        matches!(self, PlannerId::Straight | PlannerId::LatentAStar(_))
    }

    /// The latent A*'s criterion, if this is the latent A*.
    pub fn criterion(self) -> Option<Criterion> {
        match self {
            PlannerId::LatentAStar(c) => Some(c),
            _ => None,
        }
    }

    /// The planner with default settings; `seed` seeds RRT-Connect (the others ignore it).
    pub fn build(self, seed: u64) -> Box<dyn Planner> {
        match self {
            PlannerId::Straight => Box::new(Straight::default()),
            PlannerId::LatentAStar(c) => Box::new(LatentAStar::new(c.cost())),
            PlannerId::GridAStar => Box::new(GridAStar::default()),
            PlannerId::RrtConnect => Box::new(RrtConnect {
                seed,
                ..RrtConnect::default()
            }),
        }
    }
}

impl fmt::Display for PlannerId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for PlannerId {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        by_name("planner", &PlannerId::ALL, PlannerId::name, s)
    }
}

impl From<PlannerId> for String {
    fn from(id: PlannerId) -> String {
        id.name().to_owned()
    }
}

impl TryFrom<String> for PlannerId {
    type Error = UnknownName;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

/// The item of `all` whose `name` is `s` (the `FromStr` of both enums here).
fn by_name<T: Copy>(
    what: &'static str,
    all: &[T],
    name: fn(T) -> &'static str,
    s: &str,
) -> Result<T, UnknownName> {
    all.iter()
        .copied()
        .find(|t| name(*t) == s)
        .ok_or_else(|| UnknownName {
            what,
            found: s.to_owned(),
            names: all.iter().map(|t| name(*t)).collect(),
        })
}

/// A planner or criterion name that is not in the catalogue.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{found}`; one of: {}", .names.join(", "))]
pub struct UnknownName {
    what: &'static str,
    found: String,
    names: Vec<&'static str>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_match_the_planners() {
        for id in PlannerId::ALL {
            assert_eq!(id.name().parse::<PlannerId>(), Ok(id));
            assert_eq!(id.build(0).name(), id.name(), "{id:?}");
            let json = serde_json::to_string(&id).expect("serializes");
            assert_eq!(json, format!("\"{}\"", id.name()));
            assert_eq!(serde_json::from_str::<PlannerId>(&json).ok(), Some(id));
        }
        for c in Criterion::ALL {
            assert_eq!(c.name().parse::<Criterion>(), Ok(c));
            assert_eq!(c.cost().name(), c.name());
        }
        assert!(serde_json::from_str::<PlannerId>("\"astar-fast\"").is_err());
    }

    #[test]
    fn an_unknown_name_lists_the_known_ones() {
        let e = "rrt"
            .parse::<PlannerId>()
            .expect_err("not in the catalogue");
        assert_eq!(
            e.to_string(),
            "unknown planner `rrt`; one of: straight, astar, astar-tip, astar-smooth, \
             astar-clearance, grid-astar, rrt-connect"
        );
    }
}
