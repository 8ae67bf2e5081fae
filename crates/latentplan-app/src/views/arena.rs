//! The planner arena ([`latentplan_core::arena`]) in the page: N seeded connected queries on
//! the current scene, every planner of the menu on the shipped map (and on the adapted one
//! where it is shown), a few jobs a frame so the page stays responsive; a table, box plots of
//! the joint length relative to grid A*, the table to copy and the outcomes as CSV.

use std::sync::Arc;

use egui::{RichText, Ui};
use egui_plot::{BoxElem, BoxPlot, BoxSpread, Legend, Plot};
use latentplan_core::arena::{Arena, DEFAULT_QUERIES, PAGE_MAX_QUERIES, Summary};
use latentplan_core::latent::LatentMap;
use latentplan_core::planner::PlanContext;

use super::section::{Header, Open, Section};
use crate::doc::{Doc, Level};
use crate::link::lesson::{Lesson, Panel};
use crate::platform::{self, now_ms};

/// An arena being run or done, with the contexts it plans on (its own, so that edits of the
/// scene do not change it half-way).
struct Run {
    arena: Arena,
    contexts: Vec<PlanContext<'static>>,
    /// The scene's C-space and map revisions when it started.
    started_on: (u64, u64),
    /// Wall time of the frames' arena work (ms).
    ms: f64,
    /// When it started, and when it finished (ms, [`now_ms`]).
    wall: (f64, Option<f64>),
}

/// The arena panel.
pub struct ArenaView {
    /// Queries to draw.
    pub n: usize,
    run: Option<Run>,
    /// A link asked for a run once the map is ready.
    pub requested: bool,
}

impl Default for ArenaView {
    fn default() -> Self {
        ArenaView {
            n: DEFAULT_QUERIES,
            run: None,
            requested: false,
        }
    }
}

impl ArenaView {
    /// Whether an arena is running.
    pub fn running(&self) -> bool {
        self.run.as_ref().is_some_and(|r| !r.arena.is_done())
    }

    /// A finished arena's queries, wall time from start to end and time spent planning (ms).
    pub fn finished(&self) -> Option<(usize, f64, f64)> {
        let r = self.run.as_ref()?;
        Some((r.arena.queries.len(), r.wall.1? - r.wall.0, r.ms))
    }

    /// The summary of the current or last arena.
    pub fn summary(&self) -> Option<Summary> {
        self.run.as_ref().map(|r| r.arena.summary())
    }

    /// Starts an arena on the scene and maps of `doc` (shipped, and the adapted map or the
    /// exact chart where shown).
    pub fn start(&mut self, doc: &mut Doc) {
        let pipe = &doc.pipe;
        let mask = doc.scene().mask();
        let cspace = pipe.cspace().clone();
        let mut maps: Vec<(String, Arc<dyn LatentMap>)> = Vec::new();
        // The map shown, by its own name, beside the shipped generator's where it is another.
        let shown = if pipe.chart_shown() {
            Some("chart")
        } else if pipe.adapted_shown() {
            Some("adapted")
        } else {
            None
        };
        match shown {
            Some(name) => {
                if let Some(shipped) = pipe.shipped_scene() {
                    maps.push(("shipped".into(), Arc::new(shipped.clone())));
                }
                maps.push((name.into(), pipe.map_shared()));
            }
            None => maps.push(("shipped".into(), pipe.map_shared())),
        }
        let contexts: Vec<PlanContext<'static>> = maps
            .iter()
            .map(|(_, m)| {
                let mut ctx = PlanContext::new(&mask, m.clone()).with_cspace(cspace.clone());
                if Arc::ptr_eq(m, &pipe.map_shared())
                    && let Some(grid) = pipe.grid()
                {
                    ctx.set_map(m.clone(), Some(grid.clone()));
                }
                ctx
            })
            .collect();
        let names = maps.into_iter().map(|(n, _)| n).collect();
        let t = now_ms();
        match Arena::new(&contexts[0], self.n, doc.seed(), names) {
            Ok(arena) => {
                crate::console::emit(
                    "LP_ARENA_START",
                    serde_json::json!({"queries": arena.queries.len(), "prepare": now_ms() - t}),
                );
                self.run = Some(Run {
                    arena,
                    contexts,
                    started_on: (pipe.cspace_rev, pipe.map_rev),
                    ms: 0.0,
                    wall: (now_ms(), None),
                });
            }
            Err(e) => doc.notify(Level::Warning, format!("arena: {e}")),
        }
    }

    /// Runs jobs for about `budget_ms` (one at least) and starts a requested run once the map
    /// is settled; returns whether more frames have work.
    pub fn advance(&mut self, doc: &mut Doc, budget_ms: f64) -> bool {
        if self.requested && !doc.pipe.pending() && !doc.interacting() {
            self.requested = false;
            // The queries are drawn in this frame, the planning starts in the next.
            self.start(doc);
            return self.run.is_some();
        }
        let Some(run) = &mut self.run else {
            return self.requested;
        };
        if run.arena.is_done() {
            return false;
        }
        let t = now_ms();
        let refs: Vec<&PlanContext<'_>> = run.contexts.iter().collect();
        let budget = std::time::Duration::from_secs_f64(budget_ms.max(0.0) / 1e3);
        let done = run.arena.advance(&refs, budget);
        run.ms += now_ms() - t;
        if done {
            run.wall.1 = Some(now_ms());
        }
        !done
    }

    /// The panel.
    fn panel_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        ui.weak(
            "Every planner of the menu on seeded random start/goal pairs joined by free space, \
             on this scene: on the shipped map, and on the adapted one where it is shown. Valid \
             raw: the planner's own path, no repair. The boxes: joint length over grid A*'s \
             (quartiles, whiskers within 1.5 box heights).",
        );
        let ready = !doc.pipe.pending();
        ui.horizontal(|ui| {
            let label = ui.label("Queries");
            ui.add(egui::DragValue::new(&mut self.n).range(1..=PAGE_MAX_QUERIES))
                .labelled_by(label.id);
            if self.running() {
                if ui.button("Stop").clicked() {
                    self.run = None;
                }
            } else if ui
                .add_enabled(ready, egui::Button::new("Run the arena"))
                .on_disabled_hover_text("Wait for the map to settle")
                .on_hover_text(format!("Seed {} (a lesson link's seed=)", doc.seed()))
                .clicked()
            {
                self.start(doc);
            }
        });
        let Some(run) = &self.run else {
            return;
        };
        let a = &run.arena;
        let done = a.queries_done();
        ui.add(
            egui::ProgressBar::new(done as f32 / a.queries.len().max(1) as f32).text(format!(
                "{done} of {} queries, {:.1} s of planning",
                a.queries.len(),
                run.ms / 1e3
            )),
        );
        if run.started_on != (doc.pipe.cspace_rev, doc.pipe.map_rev) {
            ui.weak("(on the scene and map as they were when it started)");
        }
        let summary = a.summary();
        table_ui(ui, &summary);
        box_plot(ui, &summary);
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Copy table")
                .on_hover_text("The table as `latentplan bench success --scene` prints it")
                .clicked()
            {
                ui.ctx().copy_text(summary.table(true));
                doc.notify(Level::Info, "arena table copied to the clipboard");
            }
            if ui
                .button("Export CSV")
                .on_hover_text("One line per query, planner and map")
                .clicked()
            {
                let csv = a.csv();
                match platform::save_file("latentplan-arena.csv", "text/csv", csv.as_bytes()) {
                    Ok(where_) => doc.notify(Level::Info, format!("saved {where_}")),
                    Err(e) => doc.notify(Level::Error, format!("could not save: {e}")),
                }
            }
        });
    }
}

/// The summary as a grid: map, planner, valid raw, median length ×, median ms.
fn table_ui(ui: &mut Ui, s: &Summary) {
    egui::Grid::new("arena-table")
        .striped(true)
        .num_columns(5)
        .show(ui, |ui| {
            for h in ["map", "planner", "valid raw", "length ×", "ms"] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            for r in &s.rows {
                ui.label(&r.map);
                ui.label(&r.planner);
                ui.label(if r.queries == 0 {
                    "–".to_owned()
                } else {
                    format!("{:.0}%", 100.0 * r.valid as f64 / r.queries as f64)
                })
                .on_hover_text(format!("{} of {}", r.valid, r.queries));
                ui.label(cell(r.median_ratio, 3))
                    .on_hover_text("median joint length over grid A*'s, valid paths");
                ui.label(cell(r.median_ms, 1));
                ui.end_row();
            }
        });
    // The same table as text, for readers of the accessibility tree and for the CLI's match.
    ui.add_space(2.0);
    ui.collapsing("As text", |ui| {
        ui.label(RichText::new(s.table(false)).monospace().small());
    });
}

fn cell(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "–".to_owned()
    }
}

/// Box plots of each row's length ratios.
fn box_plot(ui: &mut Ui, s: &Summary) {
    let boxes: Vec<BoxElem> = s
        .rows
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let q = quartiles(&r.ratios)?;
            let name = if r.map == "–" {
                r.planner.clone()
            } else {
                format!("{} ({})", r.planner, r.map)
            };
            Some(
                BoxElem::new(i as f64, BoxSpread::new(q[0], q[1], q[2], q[3], q[4]))
                    .name(name)
                    .box_width(0.6),
            )
        })
        .collect();
    if boxes.is_empty() {
        return;
    }
    Plot::new("arena-plot")
        .height(150.0)
        .legend(Legend::default())
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .y_axis_label("length × grid A*")
        .include_y(1.0)
        .show_x(false)
        .show(ui, |plot| {
            for b in boxes {
                let name = b.name.clone();
                plot.box_plot(BoxPlot::new(name, vec![b]));
            }
        });
}

/// Tukey's box: the whiskers at the farthest values within 1.5 interquartile ranges of the
/// box, the lower quartile, the median, the upper quartile (a few very long paths on short
/// queries would otherwise stretch the plot until the boxes vanish).
fn quartiles(v: &[f64]) -> Option<[f64; 5]> {
    if v.is_empty() {
        return None;
    }
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let at = |p: f64| {
        let x = p * (v.len() - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        v[lo] + (v[hi] - v[lo]) * (x - lo as f64)
    };
    let (q1, q3) = (at(0.25), at(0.75));
    let reach = 1.5 * (q3 - q1);
    let low = v.iter().copied().find(|x| *x >= q1 - reach).unwrap_or(q1);
    let high = v
        .iter()
        .rev()
        .copied()
        .find(|x| *x <= q3 + reach)
        .unwrap_or(q3);
    Some([low, q1, at(0.5), q3, high])
}

impl Section for ArenaView {
    fn name(&self) -> &'static str {
        "arena"
    }

    fn panel(&self) -> Panel {
        Panel::Arena
    }

    fn header(&self, lesson: &Lesson) -> Header {
        Header::new(
            "Arena: compare the planners",
            Open::Initially(lesson.arena.is_some()),
        )
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        self.panel_ui(ui, doc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartiles_of_a_few_numbers() {
        assert_eq!(quartiles(&[]), None);
        assert_eq!(quartiles(&[2.0]), Some([2.0; 5]));
        assert_eq!(
            quartiles(&[4.0, 1.0, 3.0, 2.0, 5.0]),
            Some([1.0, 2.0, 3.0, 4.0, 5.0])
        );
        // An outlier past 1.5 interquartile ranges stays out of the whisker.
        let q = quartiles(&[1.0, 1.0, 1.1, 1.2, 1.2, 20.0]).expect("numbers");
        let want = [1.0, 1.025, 1.15, 1.2, 1.2];
        assert!(
            q.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
            "{q:?}"
        );
    }
}
