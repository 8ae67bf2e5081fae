//! The per-frame pipeline update within a frame budget, and the timing lines the browser
//! checks read from the console.

use egui::Rect;

use crate::pipeline::Adaptation;
use crate::platform::now_ms;

use super::LatentPlanApp;

/// What the app measures of its own frames, and what its console lines (`LP_…`, read by the
/// browser checks) have said so far.
#[derive(Default)]
pub(super) struct Telemetry {
    /// Frames shown so far.
    pub(super) frames: u64,
    /// The last frame's time (ms).
    pub(super) frame_ms: f64,
    /// The mask updates of the current drag (ms), logged when it ends.
    drag_updates: Vec<f64>,
    /// The last obstacle edit's `LP_TIMING` line, logged with its frame's time.
    timing_log: Option<String>,
    /// Whether `LP_READY` was logged.
    ready: bool,
    /// Whether the current adaptation's end was logged.
    adapted_logged: bool,
    /// The app's frame times while adaptation runs (logged when it ends).
    adapt_frames: Vec<f64>,
    /// The app's frame times while a replay plays (logged when it stops).
    replay_frames: Vec<f64>,
    /// The app's frame times while the arena runs (logged when it ends).
    arena_frames: Vec<f64>,
    /// The app's frame times while the mesh is shown.
    mesh_frames: Vec<f64>,
    /// The last `LP_LAYOUT` line, logged again only when it changes.
    layout_log: String,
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
                self.telemetry.drag_updates.push(t.mask_update);
            }
            self.telemetry.timing_log = Some(format!(
                "LP_TIMING mask_update={:.2}ms cspace={:.2}ms condition={:.2}ms pieces={:.2}ms inference={:.2}ms/{} nodes={:.2}ms plan={:.2}ms validate={:.2}ms dragging={}",
                t.mask_update,
                t.cspace,
                t.condition,
                t.pieces,
                t.inference,
                t.inference_count,
                t.node_checks,
                t.plan,
                t.validate,
                self.doc.interacting()
            ));
        }
        if !self.doc.interacting() {
            log_times("LP_DRAG updates", &mut self.telemetry.drag_updates);
        }
        if self.doc.pipe.pending() {
            ctx.request_repaint();
        }
    }

    /// Console lines a browser test reads: first frame, readiness, obstacle-edit timings and
    /// where the views are (CSS pixels), so a script can drag things.
    pub(super) fn log_frame(&mut self) {
        if self.telemetry.frames == 1 {
            log::info!(
                "LP_FIRST_FRAME at={:.1}ms frame={:.1}ms",
                now_ms(),
                self.telemetry.frame_ms
            );
        }
        if !self.telemetry.ready && self.doc.pipe.shipped_ready() {
            self.telemetry.ready = true;
            log::info!(
                "LP_READY at={:.1}ms frame={:.1}ms obstacles={} cells={}",
                now_ms(),
                self.telemetry.frame_ms,
                self.doc.scene().obstacles.len(),
                self.doc.scene().cells.len()
            );
            if crate::platform::query()
                .split('&')
                .any(|kv| kv == "bench=ratio")
            {
                log_yardstick(&self.doc.pipe);
            }
        }
        let done = match self.doc.pipe.adaptation {
            Adaptation::Done { steps, ms, choice } => Some((steps, ms, choice.keeps_adapted())),
            _ => None,
        };
        if let (Some((steps, ms, kept)), false) = (done, self.telemetry.adapted_logged) {
            log::info!(
                "LP_ADAPTED at={:.1}ms steps={steps} refine={ms:.1}ms choose={:.1}ms kept_adapted={kept} frame={:.1}ms",
                now_ms(),
                self.doc.pipe.timings.choose,
                self.telemetry.frame_ms
            );
        }
        self.telemetry.adapted_logged = done.is_some();
        if matches!(
            self.doc.pipe.adaptation,
            Adaptation::Running { .. } | Adaptation::Choosing { .. }
        ) {
            self.telemetry.adapt_frames.push(self.telemetry.frame_ms);
        } else {
            log_times("LP_ADAPT_FRAMES frames", &mut self.telemetry.adapt_frames);
        }
        // A replay's frames, from the one that records it to the end of its play.
        if self.doc.replay.as_ref().is_some_and(|r| r.playing) {
            self.telemetry.replay_frames.push(self.telemetry.frame_ms);
        } else {
            log_times("LP_REPLAY_FRAMES frames", &mut self.telemetry.replay_frames);
        }
        // The arena's frames, and its time once it is done.
        if self.arena.running() {
            self.telemetry.arena_frames.push(self.telemetry.frame_ms);
        } else if !self.telemetry.arena_frames.is_empty() {
            if let Some((n, wall, planning)) = self.arena.finished() {
                log::info!("LP_ARENA queries={n} wall={wall:.0}ms planning={planning:.0}ms");
            }
            log_times("LP_ARENA_FRAMES frames", &mut self.telemetry.arena_frames);
        }
        // Frames with the mesh shown, sixty at a time.
        if self.doc.manifold.is_some() {
            self.telemetry.mesh_frames.push(self.telemetry.frame_ms);
            if self.telemetry.mesh_frames.len() >= 60 {
                log_times("LP_MESH_FRAMES frames", &mut self.telemetry.mesh_frames);
            }
        }
        if let Some(line) = self.telemetry.timing_log.take() {
            log::info!("{line} frame={:.2}ms", self.telemetry.frame_ms);
        }
        let r = |r: Option<Rect>| {
            let r = r.unwrap_or(Rect::NOTHING);
            format!(
                "{:.1},{:.1},{:.1},{:.1}",
                r.min.x, r.min.y, r.max.x, r.max.y
            )
        };
        let (arrangement, room) = self.view_layout;
        let layout = format!(
            "LP_LAYOUT workspace={} joint={} latent={} arrangement={arrangement:?} room={:.0}x{:.0}",
            r(self.workspace.last_rect),
            r(self.joint.last_rect),
            r(self.latent.last_rect),
            room.x,
            room.y
        );
        if layout != self.telemetry.layout_log {
            log::info!("{layout}");
            self.telemetry.layout_log = layout;
        }
    }
}

/// Logs G's map of the 128 × 128 planning latents against its own matrix products
/// (`LP_RATIO …`, [`yardstick`](latentplan_core::model::yardstick)), for the browser check.
fn log_yardstick(pipe: &crate::pipeline::Pipeline) {
    let Some(sg) = pipe.shipped_scene() else {
        log::info!("LP_RATIO none (no generator)");
        return;
    };
    let z = latentplan_core::latent::cell_centres(128, 128);
    let y = latentplan_core::model::yardstick::measure(sg, &z, 20);
    log::info!("LP_RATIO {}", y.line());
}

/// Logs `"{what}=N median=…ms max=…ms"` for the times collected in `times` and empties it;
/// nothing when it is empty.
pub(super) fn log_times(what: &str, times: &mut Vec<f64>) {
    if times.is_empty() {
        return;
    }
    let mut v = std::mem::take(times);
    // Which frame was the slowest (0: the first), before sorting loses the order.
    let slowest = (0..v.len())
        .max_by(|&a, &b| v[a].total_cmp(&v[b]))
        .unwrap_or(0);
    let first = v[0];
    v.sort_by(f64::total_cmp);
    log::info!(
        "{what}={} median={:.2}ms p90={:.2}ms max={:.2}ms slowest={slowest} first={first:.2}ms",
        v.len(),
        v[v.len() / 2],
        v[v.len() * 9 / 10],
        v[v.len() - 1]
    );
}
