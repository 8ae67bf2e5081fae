//! The lesson's half of the fragment ([`super`]): the keys a teacher adds to a share link
//! (after TensorFlow Playground's "use it in the classroom" links) to hide controls, fix the seed
//! and open the guided tour.
//!
//! ```text
//! #v=1&o=c1.5,0.2,0.3&s=-60,60&g=60,60&p=astar&c=joint&hide=tools,metrics&tour=predict&seed=7
//! ```
//! * `hide`: `,`-separated [`Panel`] ids (`tools`, `planning`, `replay`, `metrics`, `adapt`,
//!   `gallery`, `share`, `teach`, `mesh`, `arena`, or `panel` for the whole side panel);
//! * `tour`: the [`TourStep`] to open the tour at, by name (`workspace`, `predict`, `cspace`,
//!   `latent`, `mapping`, `plan`, `failure`, `adapt`, `chart`) or number (1–9);
//! * `seed`: the seed of RRT-Connect, of the arena's queries and of random scenes (a whole
//!   number);
//! * `arena`: run the planner arena with this many queries (1 to [`PAGE_MAX_QUERIES`]) once the
//!   map is ready;
//! * `show`: view options to turn on, `,`-separated: `mesh`, `obstacles` (colour by obstacle).
//!
//! A lesson key that cannot be read is a warning, never a blank page: the rest of the link
//! still loads, and the key falls back to its default ([`LessonWarning`]).

use std::collections::BTreeSet;
use std::fmt::{self, Write as _};

use latentplan_core::arena::{DEFAULT_QUERIES, PAGE_MAX_QUERIES};

use super::{Fragment, Piece};

/// A control or panel a lesson link can hide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Panel {
    /// The scene-editing tools of the toolbar (tool, delete, random, clear, undo/redo).
    Tools,
    /// The planning section (planner, criterion, start and goal, playback).
    Planning,
    /// The replay controls.
    Replay,
    /// The metrics section.
    Metrics,
    /// The *Adapt to this scene* toggle.
    Adapt,
    /// The failure gallery.
    Gallery,
    /// Share and export.
    Share,
    /// The *How it works* text.
    Teach,
    /// The joint view's *mesh* toggle.
    Mesh,
    /// The planner arena.
    Arena,
    /// The whole side panel.
    Panel,
}

impl Panel {
    /// Every panel, in the order a lesson link lists them.
    pub const ALL: [Panel; 11] = [
        Panel::Tools,
        Panel::Planning,
        Panel::Replay,
        Panel::Metrics,
        Panel::Adapt,
        Panel::Gallery,
        Panel::Share,
        Panel::Teach,
        Panel::Mesh,
        Panel::Arena,
        Panel::Panel,
    ];

    /// The id used in links.
    pub fn id(self) -> &'static str {
        match self {
            Panel::Tools => "tools",
            Panel::Planning => "planning",
            Panel::Replay => "replay",
            Panel::Metrics => "metrics",
            Panel::Adapt => "adapt",
            Panel::Gallery => "gallery",
            Panel::Share => "share",
            Panel::Teach => "teach",
            Panel::Mesh => "mesh",
            Panel::Arena => "arena",
            Panel::Panel => "panel",
        }
    }

    /// What it is, for the lesson-link builder.
    pub fn label(self) -> &'static str {
        match self {
            Panel::Tools => "Editing tools",
            Panel::Planning => "Planning",
            Panel::Replay => "Replay",
            Panel::Metrics => "Metrics",
            Panel::Adapt => "Adapt toggle",
            Panel::Gallery => "Gallery",
            Panel::Share => "Share & export",
            Panel::Teach => "How it works",
            Panel::Mesh => "Mesh toggle",
            Panel::Arena => "Arena",
            Panel::Panel => "The whole side panel",
        }
    }

    fn parse(id: &str) -> Option<Panel> {
        Panel::ALL.into_iter().find(|p| p.id() == id)
    }
}

/// A step of the guided tour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TourStep {
    /// The arm and its world.
    Workspace,
    /// Predict first: sketch where the arm collides, then reveal.
    Predict,
    /// The C-space obstacles.
    CSpace,
    /// The latent square.
    Latent,
    /// The mapping and its bent grid.
    Mapping,
    /// A plan, replayed.
    Plan,
    /// A scene where the shipped map fails.
    Failure,
    /// The adaptation that fixes it.
    Adapt,
    /// Why the generator's map must cover every obstacle, and the chart that does not.
    Chart,
}

impl TourStep {
    /// The steps in order.
    pub const ALL: [TourStep; 9] = [
        TourStep::Workspace,
        TourStep::Predict,
        TourStep::CSpace,
        TourStep::Latent,
        TourStep::Mapping,
        TourStep::Plan,
        TourStep::Failure,
        TourStep::Adapt,
        TourStep::Chart,
    ];

    /// The id used in links.
    pub fn id(self) -> &'static str {
        match self {
            TourStep::Workspace => "workspace",
            TourStep::Predict => "predict",
            TourStep::CSpace => "cspace",
            TourStep::Latent => "latent",
            TourStep::Mapping => "mapping",
            TourStep::Plan => "plan",
            TourStep::Failure => "failure",
            TourStep::Adapt => "adapt",
            TourStep::Chart => "chart",
        }
    }

    /// Its position, from 0.
    pub fn index(self) -> usize {
        TourStep::ALL.iter().position(|s| *s == self).unwrap_or(0)
    }

    /// The step at `index`, if there is one.
    pub fn at(index: usize) -> Option<TourStep> {
        TourStep::ALL.get(index).copied()
    }

    fn parse(s: &str) -> Result<TourStep, LessonWarning> {
        if let Some(step) = TourStep::ALL.into_iter().find(|t| t.id() == s) {
            return Ok(step);
        }
        match s.parse::<usize>() {
            Ok(n) if (1..=TourStep::ALL.len()).contains(&n) => Ok(TourStep::ALL[n - 1]),
            Ok(n) => Err(LessonWarning::TourOutOfRange(n)),
            Err(_) => Err(LessonWarning::UnknownTour(s.to_owned())),
        }
    }
}

/// A view option a lesson link can turn on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Show {
    /// The joint view's mesh (the manifold view).
    Mesh,
    /// Colour the C-space obstacles by obstacle.
    Obstacles,
}

impl Show {
    /// Every option, in link order.
    pub const ALL: [Show; 2] = [Show::Mesh, Show::Obstacles];

    /// The id used in links.
    pub fn id(self) -> &'static str {
        match self {
            Show::Mesh => "mesh",
            Show::Obstacles => "obstacles",
        }
    }

    /// What it is, for the lesson-link builder.
    pub fn label(self) -> &'static str {
        match self {
            Show::Mesh => "Mesh",
            Show::Obstacles => "By obstacle",
        }
    }
}

/// What a lesson link asks for.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Lesson {
    /// Controls and panels to hide.
    pub hide: BTreeSet<Panel>,
    /// Open the tour at this step.
    pub tour: Option<TourStep>,
    /// The seed of RRT-Connect and of random scenes.
    pub seed: Option<u64>,
    /// Run the arena with this many queries.
    pub arena: Option<usize>,
    /// View options to turn on.
    pub show: BTreeSet<Show>,
}

impl Lesson {
    /// Whether `panel` is hidden (the whole side panel hides every section in it).
    pub fn hides(&self, panel: Panel) -> bool {
        self.hide.contains(&panel)
            || (panel != Panel::Tools && panel != Panel::Mesh && self.hide.contains(&Panel::Panel))
    }

    /// What the page understood, as it logs it (`LP_LESSON`): `hide` and `show` (their ids),
    /// `tour` (the step's id), `seed` and `arena` (`null` where the link sets none) and the
    /// number of `warnings`.
    pub fn describe(&self, warnings: usize) -> serde_json::Value {
        serde_json::json!({
            "hide": self.hide.iter().map(|p| p.id()).collect::<Vec<_>>(),
            "tour": self.tour.map(TourStep::id),
            "seed": self.seed,
            "arena": self.arena,
            "show": self.show.iter().map(|s| s.id()).collect::<Vec<_>>(),
            "warnings": warnings,
        })
    }

    /// Whether the link asks for anything.
    pub fn is_empty(&self) -> bool {
        self.hide.is_empty()
            && self.tour.is_none()
            && self.seed.is_none()
            && self.arena.is_none()
            && self.show.is_empty()
    }
}

/// The keys of a lesson link: the link ([`super::decode`]) hands these to the lesson, every
/// other key to the share link.
pub const KEYS: [&str; 5] = ["hide", "tour", "seed", "arena", "show"];

/// A lesson key that could not be read. Each falls back to its default
/// ([`super::decode`]); the message says which.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LessonWarning {
    /// `hide=` names no panel: ignored.
    UnknownPanel(String),
    /// `tour=` names no step: the tour opens at its start.
    UnknownTour(String),
    /// `tour=` numbers no step: the tour opens at its start.
    TourOutOfRange(usize),
    /// `seed=` is not a whole number: the default seed.
    BadSeed(String),
    /// `show=` names no view option: ignored.
    UnknownShow(String),
    /// `arena=` is not a number of queries the page runs: [`DEFAULT_QUERIES`].
    BadArena(String),
}

impl fmt::Display for LessonWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let steps = TourStep::ALL.len();
        match self {
            LessonWarning::UnknownPanel(id) => write!(
                f,
                "lesson link: there is no panel {id:?} to hide (the panels: {})",
                Panel::ALL.map(Panel::id).join(", ")
            ),
            LessonWarning::UnknownTour(s) => write!(
                f,
                "lesson link: unknown tour step {s:?} (the steps: {}); the tour starts at its \
                 first step",
                TourStep::ALL.map(TourStep::id).join(", ")
            ),
            LessonWarning::TourOutOfRange(n) => write!(
                f,
                "lesson link: tour step {n} is out of range 1–{steps}; the tour starts at its \
                 first step"
            ),
            LessonWarning::BadSeed(value) => write!(
                f,
                "lesson link: seed={value:?} is not a whole number from 0 to {}; the default \
                 seed is used",
                u64::MAX
            ),
            LessonWarning::UnknownShow(id) => write!(
                f,
                "lesson link: there is no view option {id:?} to show (the options: {})",
                Show::ALL.map(Show::id).join(", ")
            ),
            LessonWarning::BadArena(value) => write!(
                f,
                "lesson link: arena={value:?} is not a number of queries from 1 to \
                 {PAGE_MAX_QUERIES}; the arena runs its default {DEFAULT_QUERIES}"
            ),
        }
    }
}

/// Reads the lesson's pieces of a fragment ([`super::decode`]); every key that cannot be read
/// is a warning, and falls back to its default. A piece whose escapes cannot be undone is read
/// as written.
pub(super) fn read(fragment: &Fragment) -> (Lesson, Vec<LessonWarning>) {
    let mut lesson = Lesson::default();
    let mut warnings = Vec::new();
    let (mut bad_tour, mut bad_arena) = (false, false);
    for piece in &fragment.pieces {
        let (key, value) = match piece {
            Piece::Pair(key, value) => (key.as_str(), value.as_str()),
            Piece::Undecodable(raw, _) => match raw.split_once('=') {
                Some(pair) => pair,
                None => continue,
            },
            Piece::Bare(_) => continue,
        };
        match key {
            "hide" => {
                for id in value.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    match Panel::parse(id) {
                        Some(p) => {
                            lesson.hide.insert(p);
                        }
                        None => warnings.push(LessonWarning::UnknownPanel(id.to_owned())),
                    }
                }
            }
            "tour" => match TourStep::parse(value.trim()) {
                Ok(step) => lesson.tour = Some(step),
                Err(w) => {
                    bad_tour = true;
                    warnings.push(w);
                }
            },
            "seed" => match value.trim().parse::<u64>() {
                Ok(seed) => lesson.seed = Some(seed),
                Err(_) => warnings.push(LessonWarning::BadSeed(value.to_owned())),
            },
            "show" => {
                for id in value.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    match Show::ALL.into_iter().find(|s| s.id() == id) {
                        Some(s) => {
                            lesson.show.insert(s);
                        }
                        None => warnings.push(LessonWarning::UnknownShow(id.to_owned())),
                    }
                }
            }
            "arena" => match value.trim().parse::<usize>() {
                Ok(n) if (1..=PAGE_MAX_QUERIES).contains(&n) => lesson.arena = Some(n),
                _ => {
                    bad_arena = true;
                    warnings.push(LessonWarning::BadArena(value.to_owned()));
                }
            },
            _ => {}
        }
    }
    // A key that cannot be read still asks for its feature, at the default (unless the same key
    // was given again and read).
    if bad_arena && lesson.arena.is_none() {
        lesson.arena = Some(DEFAULT_QUERIES);
    }
    if bad_tour && lesson.tour.is_none() {
        lesson.tour = Some(TourStep::Workspace);
    }
    (lesson, warnings)
}

/// The lesson's keys, `&`-joined (empty for an empty lesson; [`super::encode`] writes the whole
/// fragment).
pub(super) fn keys(lesson: &Lesson) -> String {
    let mut out = String::new();
    let sep = |out: &mut String| {
        if !out.is_empty() {
            out.push('&');
        }
    };
    if !lesson.hide.is_empty() {
        sep(&mut out);
        let ids: Vec<&str> = lesson.hide.iter().map(|p| p.id()).collect();
        let _ = write!(out, "hide={}", ids.join(","));
    }
    if let Some(step) = lesson.tour {
        sep(&mut out);
        let _ = write!(out, "tour={}", step.id());
    }
    if let Some(seed) = lesson.seed {
        sep(&mut out);
        let _ = write!(out, "seed={seed}");
    }
    if let Some(n) = lesson.arena {
        sep(&mut out);
        let _ = write!(out, "arena={n}");
    }
    if !lesson.show.is_empty() {
        sep(&mut out);
        let ids: Vec<&str> = lesson.show.iter().map(|s| s.id()).collect();
        let _ = write!(out, "show={}", ids.join(","));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lesson's half of a link.
    fn decode(fragment: &str) -> (Lesson, Vec<LessonWarning>) {
        let link = crate::link::decode(fragment);
        (link.lesson, link.warnings)
    }

    #[test]
    fn a_lesson_round_trips_and_leaves_the_share_keys_alone() {
        let lesson = Lesson {
            hide: [Panel::Tools, Panel::Metrics].into_iter().collect(),
            tour: Some(TourStep::Predict),
            seed: Some(7),
            arena: Some(40),
            show: [Show::Obstacles, Show::Mesh].into_iter().collect(),
        };
        let keys = super::keys(&lesson);
        assert_eq!(
            keys,
            "hide=tools,metrics&tour=predict&seed=7&arena=40&show=mesh,obstacles"
        );
        let fragment = format!("#v=1&p=astar&c=joint&{keys}");
        assert_eq!(decode(&fragment), (lesson, Vec::new()));
        assert!(
            crate::link::decode(&fragment).shared.is_ok(),
            "the share link ignores lesson keys"
        );
        assert_eq!(super::keys(&Lesson::default()), "");
        for (n, step) in TourStep::ALL.iter().enumerate() {
            assert_eq!(TourStep::parse(&(n + 1).to_string()), Ok(*step));
            assert_eq!(TourStep::at(step.index()), Some(*step));
        }
    }

    #[test]
    fn describe_says_what_the_page_understood_as_json() {
        let (l, w) = decode("v=1&hide=tools,metrics&tour=predict&seed=3&show=mesh");
        assert_eq!(
            l.describe(w.len()),
            serde_json::json!({
                "hide": ["tools", "metrics"], "tour": "predict", "seed": 3, "arena": null,
                "show": ["mesh"], "warnings": 0,
            })
        );
        let (l, w) = decode("v=1&tour=99&hide=toolbar");
        let d = l.describe(w.len());
        assert_eq!(
            (&d["tour"], &d["warnings"]),
            (&serde_json::json!("workspace"), &serde_json::json!(2))
        );
    }

    #[test]
    fn bad_lesson_keys_are_messages_and_defaults() {
        let (l, w) = decode("v=1&hide=metrics,toolbar&tour=10&seed=-1&arena=0");
        assert_eq!(l.hide, [Panel::Metrics].into_iter().collect());
        assert_eq!(
            l.tour,
            Some(TourStep::Workspace),
            "the tour opens at its start"
        );
        assert_eq!(l.seed, None);
        assert_eq!(l.arena, Some(100), "the arena runs its default");
        assert_eq!(w.len(), 4, "{w:?}");
        assert!(
            w[0].to_string().contains("no panel \"toolbar\"")
                && w[0].to_string().contains("tools, planning")
        );
        assert_eq!(w[1], LessonWarning::TourOutOfRange(10));
        assert_eq!(w[3], LessonWarning::BadArena("0".to_owned()));
        assert!(
            w[1].to_string()
                .contains("tour step 10 is out of range 1–9")
        );
        assert!(w[2].to_string().contains("seed=\"-1\""));
        assert!(
            w[3].to_string()
                .contains("arena=\"0\" is not a number of queries from 1 to 1000")
        );
        let (l, w) = decode("show=mesh,grid");
        assert_eq!(l.show, [Show::Mesh].into_iter().collect());
        assert!(
            w[0].to_string().contains("no view option \"grid\""),
            "{w:?}"
        );
        let (_, w) = decode("tour=nowhere");
        assert!(
            w[0].to_string().contains("unknown tour step \"nowhere\""),
            "{w:?}"
        );
    }

    #[test]
    fn the_whole_panel_hides_its_sections_but_not_the_toolbar() {
        let l = Lesson {
            hide: [Panel::Panel].into_iter().collect(),
            ..Lesson::default()
        };
        assert!(l.hides(Panel::Metrics) && l.hides(Panel::Replay));
        assert!(!l.hides(Panel::Tools) && !l.hides(Panel::Mesh));
    }
}
