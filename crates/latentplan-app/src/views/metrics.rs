//! Live metrics of the current scene (the paper's IoU, precision, sample precision) and the
//! cost of each pipeline stage.

use egui::Ui;

use super::section::{Header, Open, Section};
use crate::doc::{Doc, End};
use crate::link::lesson::{Lesson, Panel};
use crate::pipeline::{Adaptation, ChartState, MapChoice};

/// The metrics panel.
#[derive(Debug, Default)]
pub struct MetricsView {
    /// The app's own time for the last frame (ms), shown in the last row.
    pub frame_ms: f64,
}

/// The *Adapt to this scene* toggle (at the top of the metrics panel).
#[derive(Debug, Default)]
pub struct AdaptView;

impl AdaptView {
    /// The *Adapt to this scene* toggle and how far adaptation got.
    fn panel_ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        let hint = "Fine-tune a copy of the generator on this scene (in the background once an \
                    edit ends): its border is freed from the joint box's and the copy is \
                    regressed toward the exact chart of the target piece, with generated poses \
                    and the joint segments between neighbouring latents kept out of the \
                    obstacles. Off: the shipped generator as trained, which is what the paper \
                    evaluates.";
        ui.horizontal(|ui| {
            let map = &mut doc.options_mut().map;
            ui.label("Map:");
            ui.radio_value(map, MapChoice::Chart, "exact chart")
                .on_hover_text(
                    "The chart of the free piece holding start and goal (else of the largest \
                     piece): the latent square's \
                     border runs along the piece's own boundary, so every latent maps to a \
                     collision-free pose and every latent path is a free joint path.",
                );
            ui.radio_value(map, MapChoice::Generator, "generator")
                .on_hover_text(
                    "The paper's cGAN G(z, c): its output squash keeps the square's border on \
                     the joint box's border, so its map must cover every C-space obstacle too.",
                );
        });
        match &doc.pipe.chart {
            ChartState::Waiting => {
                ui.weak(if doc.interacting() {
                    "the chart follows once the edit ends; the generator's map is shown meanwhile"
                } else {
                    "the chart is being built; the generator's map is shown meanwhile"
                });
            }
            ChartState::Shown(stats) => {
                ui.weak(format!(
                    "chart of {} grid points, built in {:.0} ms{}",
                    stats.mesh_points,
                    stats.total_millis(),
                    if doc.pipe.background_off_thread() {
                        " in the background"
                    } else {
                        ""
                    }
                ));
            }
            ChartState::Failed(why) => {
                ui.colored_label(ui.visuals().warn_fg_color, format!("no chart: {why}"));
            }
            ChartState::Off => {}
        }
        if doc.options().map != MapChoice::Generator {
            return;
        }
        ui.checkbox(&mut doc.options_mut().adapt, "Adapt to this scene")
            .on_hover_text(hint);
        adaptation_ui(ui, doc.pipe.adaptation);
    }
}

/// How far adaptation got, under the *Adapt to this scene* toggle.
fn adaptation_ui(ui: &mut Ui, adaptation: Adaptation) {
    match adaptation {
        Adaptation::Running { steps, of } => {
            ui.add(
                egui::ProgressBar::new(steps as f32 / of.max(1) as f32)
                    .text(format!("adapting: step {steps} of {of}")),
            );
        }
        Adaptation::Choosing { steps } => {
            ui.add(
                egui::ProgressBar::new(1.0)
                    .text(format!("{steps} steps done: checking both maps exactly")),
            )
            .on_hover_text(
                "Every latent edge of the shipped and of the adapted map against the exact \
                 collision check, a part each frame; the better map is kept.",
            );
        }
        Adaptation::Done {
            steps,
            ms,
            toward_chart,
            choice,
        } => {
            let (s, a) = (choice.shipped, choice.adapted);
            let scores = format!(
                "Free latent edges {:.3} shipped, {:.3} adapted; coverage of the target piece {:.3} shipped, {:.3} adapted.",
                s.edge_precision, a.edge_precision, s.coverage, a.coverage
            );
            let toward = crate::pipeline::toward(toward_chart);
            if choice.keeps_adapted() {
                ui.weak(format!(
                    "adapted {toward} in {steps} steps ({:.1} s)",
                    ms / 1e3
                ))
                .on_hover_text(scores);
            } else {
                ui.weak("kept the shipped map: it already covers the free piece and more of its latent edges are free")
                    .on_hover_text(format!("Adapted {toward} for {steps} steps ({:.1} s). {scores}", ms / 1e3));
            }
        }
        Adaptation::Waiting => {
            ui.weak("adapts once the edit ends");
        }
        Adaptation::Failed(why) => {
            ui.colored_label(ui.visuals().warn_fg_color, format!("cannot adapt: {why}"));
        }
        Adaptation::Off => {}
    }
}

impl MetricsView {
    /// Shows the panel.
    fn panel_ui(&mut self, ui: &mut Ui, doc: &Doc) {
        let frame_ms = self.frame_ms;
        let pipe = &doc.pipe;
        let adapted = match (pipe.adapted_shown(), pipe.adaptation) {
            (true, Adaptation::Done { .. }) => ", adapted to this scene",
            (true, _) => ", adapting to this scene",
            (false, Adaptation::Done { .. }) => ", kept after adapting",
            (false, _) => "",
        };
        if pipe.chart_shown() {
            ui.weak(format!(
                "Mapping: the exact chart of {}",
                pipe.chart_piece(doc.end(End::Start), doc.end(End::Goal))
            ));
        } else {
            ui.weak(format!("Mapping: {}{adapted}", pipe.source_name()));
        }
        egui::Grid::new("metrics-grid").num_columns(2).striped(true).show(ui, |ui| {
            match &pipe.metrics {
                Some(m) => {
                    row(ui, "IoU", format!("{:.3}", m.iou), "Overlap of the generated set with the free joint space on the 1° grid: TP / (TP + FP + FN). Paper: 0.491 (test mean).");
                    row(ui, "Precision", format!("{:.3}", m.precision), "Share of generated grid points that are collision-free: TP / (TP + FP). Paper: 0.986 (test mean).");
                    row(ui, "Sample precision", format!("{:.3}", m.sample_precision), "Share of the 26,426 latent samples whose configuration is collision-free (exact check).");
                    row(ui, "TP / FP / FN", format!("{} / {} / {}", m.tp, m.fp, m.fn_), "Grid points generated and free / generated but colliding / free but never generated.");
                }
                None => {
                    row(ui, "IoU", "…".into(), "Computed once nothing is being dragged.");
                }
            }
            row(ui, "Free space", pieces(&pipe.free_pieces), "Connected pieces of the free joint space (4-connected on the 1° grid). A continuous map of the latent square that covered several pieces would have to cross the obstacles between them; the shipped generator is trained on the largest piece only, so it leaves the others unreached (FN) rather than crossing into obstacles (FP). Start and goal in different pieces cannot be joined by a collision-free path on the 1° grid; start and goal both inside a smaller piece are left to the repair (a joint-space fallback planner).");
            let t = &pipe.timings;
            row(ui, "C-space", format!("{:.1} ms", t.cspace), "Exact collision labels of the 26,426 points of the 1° grid, and their connected pieces.");
            let inference = if t.inference_in_background {
                format!("in the background ({} latents)", t.inference_count)
            } else {
                format!("{:.1} ms ({} latents)", t.inference, t.inference_count)
            };
            row(ui, "Inference", inference, "The map on the latent grid (16,384 latents when refined); an adapting map's grid and the exact chart's are mapped in the background, with the map.");
            row(ui, "Planning", format!("{:.1} ms", t.plan), "Planner run on the latent grid.");
            row(ui, "Adaptation", format!("{:.1} ms ({} steps)", t.adapt, t.adapt_steps), "Refinement of the generator on this scene so far, in the background: time (with the exact chart's build, which it regresses toward) and steps.");
            row(ui, "Validation", format!("{:.1} ms", t.validate), "Continuous exact check of the joint path.");
            row(ui, "Metrics", format!("{:.1} ms", t.metrics), "Inference of 26,426 samples and scoring.");
            row(ui, "Obstacle update", format!("{:.1} ms", t.mask_update), "Everything after an obstacle edit, in the frame it happened: C-space, mapping, inversion, plan, validation.");
            row(ui, "Frame", format!("{frame_ms:.1} ms"), "The app's own time for the last frame (layout, pipeline, painting; not GPU time).");
        });
    }
}

/// "1 piece", or "3 pieces, largest 93 %" (rounded down, so a sliver beside it never reads
/// 100 %); "none" without free space.
fn pieces(sizes: &[usize]) -> String {
    match sizes.len() {
        0 => "none".into(),
        1 => "1 piece".into(),
        n => format!(
            "{n} pieces, largest {:.0} %",
            (100.0 * latentplan_core::cspace::largest_share(sizes)).floor()
        ),
    }
}

fn row(ui: &mut Ui, name: &str, value: String, hint: &str) {
    ui.label(name).on_hover_text(hint);
    ui.monospace(value).on_hover_text(hint);
    ui.end_row();
}

impl Section for AdaptView {
    fn name(&self) -> &'static str {
        "adapt"
    }

    fn panel(&self) -> Panel {
        Panel::Adapt
    }

    fn header(&self, _: &Lesson) -> Header {
        Header {
            leads: false,
            ..Header::new("Metrics", Open::Initially(true))
        }
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        self.panel_ui(ui, doc);
    }
}

impl Section for MetricsView {
    fn name(&self) -> &'static str {
        "metrics"
    }

    fn panel(&self) -> Panel {
        Panel::Metrics
    }

    fn header(&self, _: &Lesson) -> Header {
        Header::new("Metrics", Open::Initially(true))
    }

    fn ui(&mut self, ui: &mut Ui, doc: &mut Doc) {
        self.panel_ui(ui, doc);
    }
}

#[cfg(test)]
mod tests {
    use super::pieces;

    #[test]
    fn pieces_read_as_words() {
        assert_eq!(pieces(&[]), "none");
        assert_eq!(pieces(&[26_426]), "1 piece");
        assert_eq!(pieces(&[930, 50, 20]), "3 pieces, largest 93 %");
        assert_eq!(pieces(&[26_000, 1]), "2 pieces, largest 99 %");
    }
}
