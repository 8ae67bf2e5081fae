//! The planner arena ([`latentplan_core::arena`]) in the page: N seeded connected queries on
//! the current scene, every planner of the menu on the shipped map (and on the adapted one or
//! the chart where it is shown), planned off the UI thread (its own [`Background`]: a second
//! Web Worker in the browser) so the page keeps its frame rate; a table, box plots of the
//! joint length relative to grid A*, the table to copy and the outcomes as CSV.

use std::sync::Arc;

use egui::{RichText, Ui};
use egui_plot::{BoxElem, BoxPlot, BoxSpread, Legend, Plot};
use latentplan_core::arena::{Arena, DEFAULT_QUERIES, PAGE_MAX_QUERIES, Summary};

use super::section::{Header, Open, Section};
use crate::background::{Background, Finished, Job, Outcome, SceneMap, Waker};
use crate::doc::{Doc, Level};
use crate::link::lesson::{Lesson, Panel};
use crate::platform::{self, now_ms};

/// An arena being run or done.
struct Run {
    /// Its background job's ticket.
    ticket: u64,
    /// The maps' names.
    maps: Vec<String>,
    /// Its seed.
    seed: u64,
    /// The arena as far as its outcomes have arrived (once its queries have).
    arena: Option<Arena>,
    /// The scene's C-space and map revisions when it started.
    started_on: (u64, u64),
    /// Time the background spent on it so far (ms).
    ms: f64,
    /// When it started, and when it finished (ms, [`now_ms`]).
    wall: (f64, Option<f64>),
}

impl Run {
    fn done(&self) -> bool {
        self.wall.1.is_some()
    }
}

/// The arena panel.
pub struct ArenaView {
    /// Queries to draw.
    pub n: usize,
    run: Option<Run>,
    /// A link asked for a run once the map is ready.
    pub requested: bool,
    /// Where the arenas run (started with the first).
    background: Background,
}

impl Default for ArenaView {
    fn default() -> Self {
        ArenaView {
            n: DEFAULT_QUERIES,
            run: None,
            requested: false,
            background: Background::new(),
        }
    }
}

impl ArenaView {
    /// Calls `waker` whenever the arena's background sends something (set before the first
    /// run).
    pub fn set_waker(&mut self, waker: Waker) {
        self.background.set_waker(waker);
    }

    /// Whether an arena is running.
    pub fn running(&self) -> bool {
        self.run.as_ref().is_some_and(|r| !r.done())
    }

    /// A finished arena's queries, wall time from start to end and the background's time on
    /// it (ms).
    pub fn finished(&self) -> Option<(usize, f64, f64)> {
        let r = self.run.as_ref()?;
        Some((r.arena.as_ref()?.queries.len(), r.wall.1? - r.wall.0, r.ms))
    }

    /// The summary of the current or last arena (once its queries are drawn).
    pub fn summary(&self) -> Option<Summary> {
        self.run.as_ref()?.arena.as_ref().map(Arena::summary)
    }

    /// Starts an arena on the scene and maps of `doc` (shipped, and the adapted map or the
    /// exact chart where shown): its queries are drawn and planned in the background.
    pub fn start(&mut self, doc: &mut Doc) {
        let pipe = &doc.pipe;
        // The map shown, by its own name, beside the shipped generator's where it is another.
        let shown = if pipe.chart_shown() {
            Some("chart")
        } else if pipe.adapted_shown() {
            Some("adapted")
        } else {
            None
        };
        let mut maps: Vec<(String, SceneMap)> = Vec::new();
        match shown {
            Some(name) => {
                if let Some(shipped) = pipe.shipped_scene() {
                    maps.push((
                        "shipped".into(),
                        SceneMap::Generator(Arc::new(shipped.clone())),
                    ));
                }
                maps.push((name.into(), pipe.scene_map().clone()));
            }
            None => maps.push(("shipped".into(), pipe.scene_map().clone())),
        }
        // A run still going is dropped with its job.
        self.background.cancel();
        let names = maps.iter().map(|(n, _)| n.clone()).collect();
        let ticket = self.background.submit(Job::Arena {
            mask: doc.scene().mask(),
            maps,
            queries: self.n,
            seed: doc.seed(),
        });
        crate::console::emit(
            "LP_ARENA_START",
            serde_json::json!({"queries": self.n, "off_thread": self.background.off_thread()}),
        );
        self.run = Some(Run {
            ticket,
            maps: names,
            seed: doc.seed(),
            arena: None,
            started_on: (pipe.cspace_rev, pipe.map_rev),
            ms: 0.0,
            wall: (now_ms(), None),
        });
    }

    /// Stops the arena running; its table goes with it.
    fn stop(&mut self) {
        self.background.cancel();
        self.run = None;
    }

    /// Takes what the background sent and starts a requested run once the map is settled;
    /// returns whether the next frame has work (a run started, or one whose results come on
    /// the UI thread).
    pub fn advance(&mut self, doc: &mut Doc) -> bool {
        if self.requested && !doc.pipe.pending() && !doc.interacting() {
            self.requested = false;
            self.start(doc);
            return true;
        }
        let mut changed = false;
        for f in self.background.take() {
            changed |= self.receive(f, doc);
        }
        changed || (self.running() && !self.background.busy_off_thread())
    }

    /// Takes one message of the run's job.
    fn receive(&mut self, f: Finished, doc: &mut Doc) -> bool {
        let Some(run) = self.run.as_mut().filter(|r| r.ticket == f.ticket) else {
            return false;
        };
        run.ms = f.ms;
        if f.last {
            run.wall.1 = Some(now_ms());
        }
        let part = match f.outcome {
            Outcome::Arena(Ok(part)) => part,
            Outcome::Arena(Err(why)) => {
                doc.notify(Level::Warning, format!("arena: {why}"));
                self.run = None;
                return true;
            }
            _ => return false,
        };
        let arena = match run.arena.take() {
            Some(a) => Ok(a),
            None => Arena::with_queries(part.queries, run.seed, run.maps.clone()),
        };
        match arena.and_then(|mut a| a.extend(&part.outcomes).map(|()| a)) {
            Ok(a) => run.arena = Some(a),
            Err(e) => {
                log::error!("the arena's outcomes were not read: {e}");
                doc.notify(Level::Error, format!("arena: {e}"));
                self.stop();
            }
        }
        true
    }

    /// The panel.
    fn panel_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        ui.weak(
            "Every planner of the menu on seeded random start/goal pairs joined by free space, \
             on this scene: on the shipped map, and on the chart or the adapted map where it is \
             shown. Valid raw: the planner's own path, no repair. The boxes: joint length over \
             grid A*'s (quartiles, whiskers within 1.5 box heights). It runs in the background: \
             the page stays live.",
        );
        let ready = !doc.pipe.pending();
        ui.horizontal(|ui| {
            let label = ui.label("Queries");
            ui.add(egui::DragValue::new(&mut self.n).range(1..=PAGE_MAX_QUERIES))
                .labelled_by(label.id);
            if self.running() {
                if ui.button("Stop").clicked() {
                    self.stop();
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
        let Some(a) = &run.arena else {
            ui.add(egui::ProgressBar::new(0.0).text("drawing the queries…"));
            return;
        };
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
