//! *Predict first* (after Distill's articles): before the C-space is shown, the learner
//! sketches on the joint-space view where they think the arm collides; revealed, the sketch is
//! scored against the exact C-space ([`Prediction::score`]).

use latentplan_core::cspace::{CSpace, JointGrid};
use latentplan_core::kinematics::Joints;

/// Brush radius of the sketch in degrees.
pub const BRUSH_DEG: f64 = 5.0;

/// A learner's sketch of the C-space obstacles, on the 1° evaluation grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Whether each grid point is marked as colliding.
    pub marked: Vec<bool>,
    /// Whether the C-space is shown.
    pub revealed: bool,
    /// Bumped on every change (for the view's texture).
    pub rev: u64,
}

/// How a sketch compares with the exact C-space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Score {
    /// Grid points marked.
    pub marked: usize,
    /// Of those, the ones that collide.
    pub hits: usize,
    /// Grid points that collide.
    pub obstacle: usize,
}

impl Score {
    /// A sentence for the learner.
    pub fn sentence(&self) -> String {
        if self.marked == 0 {
            return "Nothing sketched yet: drag on the joint-space view, then reveal.".to_owned();
        }
        let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
        format!(
            "You marked {} poses: {:.0} % of them collide, and they cover {:.0} % of the poses \
             that do.",
            self.marked,
            pct(self.hits, self.marked),
            pct(self.hits, self.obstacle)
        )
    }
}

impl Default for Prediction {
    fn default() -> Self {
        Prediction {
            marked: vec![false; JointGrid::EVALUATION.len()],
            revealed: false,
            rev: 0,
        }
    }
}

impl Prediction {
    /// Marks every grid point within [`BRUSH_DEG`] of `q`; returns whether any was new.
    pub fn mark(&mut self, q: Joints) -> bool {
        let g = JointGrid::EVALUATION;
        let r = BRUSH_DEG.ceil() as isize;
        let c = g.nearest_index(q);
        let (ci, cj) = ((c / g.n2) as isize, (c % g.n2) as isize);
        let mut changed = false;
        for i in ci - r..=ci + r {
            for j in cj - r..=cj + r {
                if i < 0 || j < 0 || i >= g.n1 as isize || j >= g.n2 as isize {
                    continue;
                }
                let k = i as usize * g.n2 + j as usize;
                if (g.point(k) - q).length() <= BRUSH_DEG && !self.marked[k] {
                    self.marked[k] = true;
                    changed = true;
                }
            }
        }
        if changed {
            self.rev += 1;
        }
        changed
    }

    /// Forgets the sketch.
    pub fn clear(&mut self) {
        self.marked.fill(false);
        self.rev += 1;
    }

    /// The sketch against the exact C-space `cs` (on the evaluation grid).
    pub fn score(&self, cs: &CSpace) -> Score {
        let mut s = Score {
            marked: 0,
            hits: 0,
            obstacle: 0,
        };
        for (m, c) in self.marked.iter().zip(&cs.collides) {
            s.marked += usize::from(*m);
            s.hits += usize::from(*m && *c);
            s.obstacle += usize::from(*c);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use latentplan_core::Scene;

    #[test]
    fn a_sketch_on_the_obstacle_scores_its_hits() {
        let scene = Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.3}}]}"#,
        )
        .expect("valid");
        let cs = CSpace::compute(&scene.mask(), JointGrid::EVALUATION);
        let mut p = Prediction::default();
        assert_eq!(p.score(&cs).marked, 0);
        assert!(p.score(&cs).sentence().starts_with("Nothing sketched"));
        // (0°, 20°) sweeps the second link across the disk: it collides.
        assert!(p.mark(Joints::new(0.0, 20.0)));
        assert!(
            !p.mark(Joints::new(0.0, 20.0)),
            "marking twice changes nothing"
        );
        let s = p.score(&cs);
        assert!(s.marked > 60 && s.hits > s.marked / 2, "{s:?}");
        assert!(s.obstacle > s.hits);
        assert!(s.sentence().contains("% of them collide"));
        p.clear();
        assert_eq!(p.score(&cs).marked, 0);
    }
}
