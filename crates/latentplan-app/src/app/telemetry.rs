//! The per-frame pipeline update within a frame budget, and the console lines the browser
//! checks read (`LP_…`, each written by [`console::emit`] as a tag and one JSON object).

use egui::Rect;
use serde_json::{Value, json};

use crate::console;
use crate::pipeline::{Adaptation, ChartState, FULL};
use crate::platform::now_ms;

use super::LatentPlanApp;

/// What an `LP_LAYOUT` line says: the three views' rectangles, the arrangement, the room.
type LayoutKey = ([[f32; 4]; 3], super::layout::Layout, [f32; 2]);

/// What the app measures of its own frames, and what its console lines (`LP_…`, read by the
/// browser checks) have said so far.
#[derive(Default)]
pub(super) struct Telemetry {
    /// Frames shown so far.
    pub(super) frames: u64,
    /// The last frame's time (ms).
    pub(super) frame_ms: f64,
    /// The mask updates of the current drag: their time (ms) and the latents each mapped.
    drag_updates: Vec<(f64, usize)>,
    /// A drag that has ended, logged (`LP_DRAG`) once the full map of its last scene is shown.
    drag_ended: Option<EndedDrag>,
    /// The last obstacle edit's `LP_TIMING` body, logged with its frame's time.
    timing_log: Option<serde_json::Map<String, Value>>,
    /// Whether `LP_READY` was logged.
    ready: bool,
    /// Whether the current adaptation's end was logged.
    adapted_logged: bool,
    /// The app's frame times while adaptation runs (logged when it ends).
    adapt_frames: Vec<f64>,
    /// While adaptation runs, what the UI thread's stages cost on the frames that ran them:
    /// node checks of an adapted map, plans, metrics (logged when it ends, `LP_ADAPT_STAGES`),
    /// and the revisions seen last (map, path, samples).
    adapt_stages: ([Vec<f64>; 3], (u64, u64, u64)),
    /// The app's frame times while the exact chart is built and nothing is dragged (logged
    /// when it is shown).
    chart_frames: Vec<f64>,
    /// The app's frame times while a replay plays (logged when it stops).
    replay_frames: Vec<f64>,
    /// The app's frame times while the arena runs (logged when it ends).
    arena_frames: Vec<f64>,
    /// The app's frame times while the mesh is shown.
    mesh_frames: Vec<f64>,
    /// What the last `LP_LAYOUT` line said (rectangles to 0.01 px, the arrangement, the room),
    /// logged again only when it changes.
    layout_logged: Option<LayoutKey>,
}

/// A drag whose updates changed the mask, after its end.
struct EndedDrag {
    /// The start of the frame that saw the pointer let go (ms).
    at: f64,
    /// Its mask updates: time (ms) and latents mapped.
    updates: Vec<(f64, usize)>,
}

impl Telemetry {
    /// Called at the end of each frame that began at `frame_start` with whether a drag was
    /// in progress before it and whether one is now.
    pub(super) fn track_drag(&mut self, frame_start: f64, was: bool, now: bool) {
        if was && !now && !self.drag_updates.is_empty() {
            self.drag_ended = Some(EndedDrag {
                at: frame_start,
                updates: std::mem::take(&mut self.drag_updates),
            });
        }
    }
}

impl LatentPlanApp {
    /// Runs the pipeline for this frame and logs the timing of obstacle edits.
    pub(super) fn update_pipeline(&mut self, ctx: &egui::Context) {
        // A drag's update within two 60 Hz frames in the browser (the coarse grid first where
        // the full one would not fit), one natively.
        let budget = match (cfg!(target_arch = "wasm32"), self.doc.interacting()) {
            (true, true) => 30.0,
            (true, false) => 40.0,
            (false, _) => 12.0,
        };
        let inputs = self.doc.inputs();
        let before = self.doc.pipe.cspace_rev;
        let worked = self
            .doc
            .pipe
            .update(&inputs, self.doc.interacting(), budget);
        if worked && self.doc.pipe.cspace_rev != before {
            let t = self.doc.pipe.timings;
            if self.doc.interacting() {
                self.telemetry
                    .drag_updates
                    .push((t.mask_update, t.inference_count));
            }
            let body = json!({
                "mask_update": t.mask_update,
                "cspace": t.cspace,
                "condition": t.condition,
                "pieces": t.pieces,
                "inference": t.inference,
                "latents": t.inference_count,
                "nodes": t.node_checks,
                "plan": t.plan,
                "validate": t.validate,
                "dragging": self.doc.interacting(),
            });
            if let Value::Object(body) = body {
                self.telemetry.timing_log = Some(body);
            }
        }
        if self.doc.pipe.pending() {
            if worked || !self.doc.pipe.waiting_on_background() {
                ctx.request_repaint();
            } else {
                // Nothing to do here until the background sends something, and then its
                // waker asks for a frame (this is only the fallback: in headless Chromium a
                // frame holds the page's thread for 100–300 ms, which the worker's messages
                // would wait behind).
                ctx.request_repaint_after(std::time::Duration::from_secs(1));
            }
        }
    }

    /// An adaptation's end (`LP_ADAPTED`), its frames (`LP_ADAPT_FRAMES`) and what the UI
    /// thread's stages cost meanwhile (`LP_ADAPT_STAGES`).
    fn log_adaptation(&mut self) {
        let done = match self.doc.pipe.adaptation {
            Adaptation::Done {
                steps, ms, choice, ..
            } => Some((steps, ms, choice.keeps_adapted())),
            _ => None,
        };
        if let (Some((steps, ms, kept)), false) = (done, self.telemetry.adapted_logged) {
            console::emit(
                "LP_ADAPTED",
                json!({
                    "at": now_ms(),
                    "steps": steps,
                    "refine": ms,
                    "choose": self.doc.pipe.timings.choose,
                    "kept_adapted": kept,
                    "frame": self.telemetry.frame_ms,
                }),
            );
        }
        self.telemetry.adapted_logged = done.is_some();
        let pipe = &self.doc.pipe;
        let revs = (pipe.map_rev, pipe.path_rev, pipe.samples_rev);
        let (stages, seen) = &mut self.telemetry.adapt_stages;
        if matches!(
            pipe.adaptation,
            Adaptation::Running { .. } | Adaptation::Choosing { .. }
        ) {
            self.telemetry.adapt_frames.push(self.telemetry.frame_ms);
            let t = pipe.timings;
            for (i, (now, before, ms)) in [
                (revs.0, seen.0, t.node_checks),
                (revs.1, seen.1, t.plan),
                (revs.2, seen.2, t.metrics),
            ]
            .into_iter()
            .enumerate()
            {
                if now != before {
                    stages[i].push(ms);
                }
            }
        } else {
            log_times(
                "LP_ADAPT_FRAMES",
                "frames",
                &mut self.telemetry.adapt_frames,
            );
            if stages.iter().any(|v| !v.is_empty()) {
                let [nodes, plan, metrics] = std::mem::take(stages);
                console::emit(
                    "LP_ADAPT_STAGES",
                    json!({
                        "nodes": times_body("n", nodes),
                        "plan": times_body("n", plan),
                        "metrics": times_body("n", metrics),
                    }),
                );
            }
        }
        *seen = revs;
    }

    /// Console lines a browser test reads: first frame, readiness, obstacle-edit timings and
    /// where the views are (CSS pixels), so a script can drag things.
    pub(super) fn log_frame(&mut self) {
        if self.telemetry.frames == 1 {
            console::emit(
                "LP_FIRST_FRAME",
                json!({"at": now_ms(), "frame": self.telemetry.frame_ms}),
            );
        }
        if !self.telemetry.ready && self.doc.pipe.shipped_ready() {
            self.telemetry.ready = true;
            console::emit(
                "LP_READY",
                json!({
                    "at": now_ms(),
                    "frame": self.telemetry.frame_ms,
                    "obstacles": self.doc.scene().obstacles.len(),
                    "cells": self.doc.scene().cells.len(),
                }),
            );
            if crate::platform::query()
                .split('&')
                .any(|kv| kv == "bench=ratio")
            {
                log_yardstick(&self.doc.pipe);
            }
        }
        self.log_adaptation();
        // The frames while the chart is built off the UI thread, once the edit has ended.
        if self.doc.pipe.chart == ChartState::Waiting && !self.doc.interacting() {
            self.telemetry.chart_frames.push(self.telemetry.frame_ms);
        } else if self.doc.pipe.chart != ChartState::Waiting {
            log_times(
                "LP_CHART_FRAMES",
                "frames",
                &mut self.telemetry.chart_frames,
            );
        }
        // A replay's frames, from the one that records it to the end of its play.
        if self.doc.replay.as_ref().is_some_and(|r| r.playing) {
            self.telemetry.replay_frames.push(self.telemetry.frame_ms);
        } else {
            log_times(
                "LP_REPLAY_FRAMES",
                "frames",
                &mut self.telemetry.replay_frames,
            );
        }
        // The arena's frames, and its time once it is done.
        if self.sections.arena.running() {
            self.telemetry.arena_frames.push(self.telemetry.frame_ms);
        } else if !self.telemetry.arena_frames.is_empty() {
            if let Some((n, wall, planning)) = self.sections.arena.finished() {
                console::emit(
                    "LP_ARENA",
                    json!({"queries": n, "wall": wall, "planning": planning}),
                );
            }
            log_times(
                "LP_ARENA_FRAMES",
                "frames",
                &mut self.telemetry.arena_frames,
            );
        }
        // Frames with the mesh shown, sixty at a time.
        if self.doc.pipe.manifold.is_some() {
            self.telemetry.mesh_frames.push(self.telemetry.frame_ms);
            if self.telemetry.mesh_frames.len() >= 60 {
                log_times("LP_MESH_FRAMES", "frames", &mut self.telemetry.mesh_frames);
            }
        }
        if let Some(mut body) = self.telemetry.timing_log.take() {
            body.insert("frame".to_owned(), json!(self.telemetry.frame_ms));
            console::emit("LP_TIMING", body);
        }
        self.log_drag();
        self.log_layout();
    }

    /// `LP_LAYOUT`, where the views are (CSS pixels), whenever it changes (compared on a small
    /// key every frame; the line is built only when it changed).
    fn log_layout(&mut self) {
        let r = |r: Option<Rect>| {
            let r = r.unwrap_or(Rect::NOTHING);
            [r.min.x, r.min.y, r.max.x, r.max.y].map(|v| (v * 100.0).round() / 100.0)
        };
        let (arrangement, room) = self.view_layout;
        let key: LayoutKey = (
            [
                r(self.workspace.last_rect),
                r(self.joint.last_rect),
                r(self.latent.last_rect),
            ],
            arrangement,
            [room.x.round(), room.y.round()],
        );
        if self.telemetry.layout_logged == Some(key) {
            return;
        }
        self.telemetry.layout_logged = Some(key);
        let ([workspace, joint, latent], arrangement, room) = key;
        console::emit(
            "LP_LAYOUT",
            json!({
                "workspace": workspace,
                "joint": joint,
                "latent": latent,
                "arrangement": format!("{arrangement:?}"),
                "room": room,
            }),
        );
    }

    /// `LP_DRAG`, once per drag that changed the mask, when the full 128 × 128 map of its last
    /// scene is shown (the exact chart's, where it is chosen, once built): its updates' times
    /// (`updates`, `median`, … as [`log_times`]), how many mapped the coarse and the full grid,
    /// and `full_shown_after`, the time from the start of the frame that saw the pointer let
    /// go to the end of the frame that shows that map (`null` when another drag began first).
    fn log_drag(&mut self) {
        let pipe = &self.doc.pipe;
        let shown = pipe.grid_n() == FULL && pipe.chart != ChartState::Waiting;
        let again = !self.telemetry.drag_updates.is_empty();
        if !(shown || again) {
            return;
        }
        let Some(drag) = self.telemetry.drag_ended.take() else {
            return;
        };
        let full = drag.updates.iter().filter(|u| u.1 == FULL * FULL).count();
        let mut body = times_body("updates", drag.updates.iter().map(|u| u.0).collect());
        body.insert("coarse".to_owned(), json!(drag.updates.len() - full));
        body.insert("full".to_owned(), json!(full));
        let after = (shown && !again).then(|| now_ms() - drag.at);
        body.insert("full_shown_after".to_owned(), json!(after));
        console::emit("LP_DRAG", body);
    }
}

/// Logs G's map of the 128 × 128 planning latents against its own matrix products
/// (`LP_RATIO`, [`yardstick`](latentplan_core::model::yardstick)), for the browser check.
fn log_yardstick(pipe: &crate::pipeline::Pipeline) {
    let Some(sg) = pipe.shipped_scene() else {
        console::emit("LP_RATIO", json!({"error": "no generator"}));
        return;
    };
    let z = latentplan_core::latent::cell_centres(128, 128);
    let y = latentplan_core::model::yardstick::measure(sg, &z, 20);
    console::emit("LP_RATIO", y);
}

/// Logs `tag {"<count>": N, "median": …, "p90": …, "max": …, "slowest": …, "first": …}` for
/// the times (ms) collected in `times` and empties it; nothing when it is empty.
pub(super) fn log_times(tag: &str, count: &str, times: &mut Vec<f64>) {
    if times.is_empty() {
        return;
    }
    console::emit(tag, times_body(count, std::mem::take(times)));
}

/// The count (under `count`), median, p90, max, the slowest's index (0: the first) and the
/// first of the times `v` (not empty).
fn times_body(count: &str, mut v: Vec<f64>) -> serde_json::Map<String, Value> {
    let mut body = serde_json::Map::new();
    body.insert(count.to_owned(), json!(v.len()));
    if v.is_empty() {
        return body;
    }
    // Which time was the slowest (0: the first), before sorting loses the order.
    let slowest = (0..v.len())
        .max_by(|&a, &b| v[a].total_cmp(&v[b]))
        .unwrap_or(0);
    let first = v[0];
    v.sort_by(f64::total_cmp);
    body.insert("median".to_owned(), json!(v[v.len() / 2]));
    body.insert("p90".to_owned(), json!(v[v.len() * 9 / 10]));
    body.insert("max".to_owned(), json!(v[v.len() - 1]));
    body.insert("slowest".to_owned(), json!(slowest));
    body.insert("first".to_owned(), json!(first));
    body
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_body_counts_ranks_and_finds_the_slowest_before_sorting() {
        let b = times_body("frames", vec![5.0, 1.0, 9.0, 3.0]);
        assert_eq!(
            Value::Object(b),
            json!({"frames": 4, "median": 5.0, "p90": 9.0, "max": 9.0, "slowest": 2, "first": 5.0})
        );
    }

    #[test]
    fn a_drag_is_kept_for_its_summary_only_once_it_ends_and_if_it_changed_the_mask() {
        let mut t = Telemetry::default();
        // A drag that changed no mask (a start tip): nothing to summarise.
        t.track_drag(10.0, true, false);
        assert!(t.drag_ended.is_none());
        t.drag_updates = vec![(20.0, 64 * 64), (40.0, FULL * FULL)];
        t.track_drag(11.0, true, true);
        assert!(t.drag_ended.is_none(), "still dragging");
        t.track_drag(12.0, true, false);
        let d = t.drag_ended.as_ref().expect("the ended drag");
        assert_eq!((d.at, d.updates.len()), (12.0, 2));
        assert!(t.drag_updates.is_empty());
    }
}
