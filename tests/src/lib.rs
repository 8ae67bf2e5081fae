//! The offscreen harness of the latentplan app.
//!
//! [egui_kittest] runs the real [`LatentPlanApp`] (the same code as the browser and the native
//! window) in a headless [`Harness`], renders its frames with wgpu — on this machine's CPU via
//! Mesa's lavapipe — and hands the tests the pixels. The helpers here open the app on a fixed
//! scene, let its pipeline finish (C-space, the generator's mapping, the plan), find each view
//! by its accessibility label and crop it from the frame, and map world coordinates of a view
//! (workspace x/y, joint degrees, latents) to pixels, so a test can look for the path where it
//! must be drawn.
//!
//! Snapshots are compared with the committed PNGs in `tests/snapshots/` under the thresholds of
//! `tests/kittest.toml`; `UPDATE_SNAPSHOTS=1 cargo test -p latentplan-harness` rewrites them
//! (after a deliberate change of the views or of the shipped weights).
#![warn(missing_docs)]

use egui::{Pos2, Rect, pos2};
use egui_kittest::{Harness, SnapshotOptions, kittest::Queryable as _};
use image::{Rgba, RgbaImage};
use latentplan_app::app::{AppState, Theme};
use latentplan_app::doc::Options;
use latentplan_app::pipeline::MapChoice;
use latentplan_app::plan::PlannerKind;
use latentplan_app::{LatentPlanApp, views};
use latentplan_core::Scene;

/// Window size of every run, in points (one point is one pixel).
pub const WINDOW: [f32; 2] = [1280.0, 760.0];

/// The accessibility labels of the three views (each view's own `LABEL`).
pub const WORKSPACE: &str = views::workspace::LABEL;
/// The joint-space view's label.
pub const JOINT: &str = views::joint::LABEL;
/// The latent view's label.
pub const LATENT: &str = views::latent::LABEL;

/// Frames the app may take to finish its pipeline after a change.
pub const MAX_SETTLE_FRAMES: usize = 400;

/// A scene of the harness: `tests/scenes/NAME.json`, else the repository's
/// `examples/NAME.scene.json` (the conventions' scene format).
///
/// # Panics
/// When the file is missing or not a valid scene (the scenes are part of the harness).
pub fn scene(name: &str) -> Scene {
    let root = env!("CARGO_MANIFEST_DIR");
    let own = format!("{root}/scenes/{name}.json");
    let path = if std::path::Path::new(&own).exists() {
        own
    } else {
        format!("{root}/../examples/{name}.scene.json")
    };
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scene::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The app on `scene` with `planner`, light theme, generated colours on, at [`WINDOW`], its
/// pipeline finished.
pub fn open(scene: &Scene, planner: PlannerKind) -> Harness<'static, LatentPlanApp> {
    open_with(scene, planner, Theme::Light, WINDOW)
}

/// The app on `scene` with `planner` in `theme` in a window of `size` points, its pipeline
/// finished.
pub fn open_with(
    scene: &Scene,
    planner: PlannerKind,
    theme: Theme,
    size: [f32; 2],
) -> Harness<'static, LatentPlanApp> {
    let state = AppState {
        scene_json: scene.to_json(),
        planner,
        theme,
        teach_open: false,
        // The snapshots show the shipped generator's own map; `open_state` can adapt it or
        // chart the scene.
        options: Options {
            map: MapChoice::Generator,
            adapt: false,
            replan: false,
        },
        ..AppState::default()
    };
    open_state(state, size)
}

/// The app in `state` in a window of `size` points, its pipeline finished.
pub fn open_state(state: AppState, size: [f32; 2]) -> Harness<'static, LatentPlanApp> {
    // The app's fonts are installed before the first frame, as `LatentPlanApp::new` does.
    let mut harness = builder(size).build_ui_state(
        |ui, app: &mut LatentPlanApp| app.show(ui),
        LatentPlanApp::with_state(state, ""),
    );
    settle(&mut harness);
    harness
}

/// The app in `state` opened on the URL fragment `fragment` (a share or lesson link) in a
/// [`WINDOW`], its pipeline finished.
pub fn open_fragment(state: AppState, fragment: &str) -> Harness<'static, LatentPlanApp> {
    let mut harness = builder(WINDOW).build_ui_state(
        |ui, app: &mut LatentPlanApp| app.show(ui),
        LatentPlanApp::with_state(state, fragment),
    );
    settle(&mut harness);
    harness
}

/// A harness builder as every test here uses it: `size` points at one pixel per point, the
/// app's fonts installed, rendered by lavapipe.
pub fn builder<S>(size: [f32; 2]) -> egui_kittest::HarnessBuilder<S> {
    Harness::builder()
        .with_size(size)
        .with_pixels_per_point(1.0)
        .with_max_steps(MAX_SETTLE_FRAMES as u64)
        .with_context_setup(latentplan_app::fonts::install)
        .wgpu_setup(lavapipe())
}

/// A document on `scene` with `planner` and the shipped generator (not adapted), its pipeline
/// finished: what a single view is rendered from.
///
/// # Panics
/// When the pipeline does not finish within [`MAX_SETTLE_FRAMES`] updates.
pub fn settled_doc(scene: &Scene, planner: PlannerKind) -> latentplan_app::doc::Doc {
    let (source, _) = latentplan_app::mapping_source();
    let mut doc = latentplan_app::doc::Doc::new(latentplan_app::pipeline::Pipeline::new(source));
    doc.open(scene.clone());
    doc.set_planner(planner);
    let options = doc.options_mut();
    options.map = MapChoice::Generator;
    options.adapt = false;
    let inputs = doc.inputs();
    assert!(
        doc.pipe.settle(&inputs, MAX_SETTLE_FRAMES),
        "the pipeline did not finish within {MAX_SETTLE_FRAMES} updates"
    );
    doc
}

/// wgpu on Mesa's lavapipe (Vulkan on the CPU), the renderer the snapshots were taken with.
/// Where it is missing, building the harness fails and says so, instead of rendering with
/// another adapter (Mesa's GL llvmpipe differs from the snapshots by a hundred pixels).
fn lavapipe() -> egui_wgpu::WgpuSetup {
    use egui_wgpu::wgpu::{Backend, Backends, DeviceType};
    let mut setup = egui_kittest::wgpu::default_wgpu_setup();
    if let egui_wgpu::WgpuSetup::CreateNew(new) = &mut setup {
        new.instance_descriptor.backends = Backends::VULKAN;
        new.native_adapter_selector = Some(std::sync::Arc::new(|adapters, _surface| {
            adapters
                .iter()
                .find(|a| {
                    let info = a.get_info();
                    info.backend == Backend::Vulkan && info.device_type == DeviceType::Cpu
                })
                .cloned()
                .ok_or_else(|| {
                    let found: Vec<String> = adapters
                        .iter()
                        .map(|a| format!("{:?}", a.get_info().name))
                        .collect();
                    format!(
                        "no lavapipe Vulkan adapter (found: [{}]): the snapshots need Mesa's \
                         lavapipe — apt-get install mesa-vulkan-drivers (./check.sh installs it)",
                        found.join(", ")
                    )
                })
        }));
    }
    setup
}

/// Steps frames until the pipeline has nothing pending, no search is being recorded for the
/// replay and the arm is not animating, before a frame and after it (a frame that finishes the
/// plan may start the replay's recording).
///
/// # Panics
/// When that takes more than [`MAX_SETTLE_FRAMES`] frames.
pub fn settle(harness: &mut Harness<'_, LatentPlanApp>) {
    fn quiet(harness: &Harness<'_, LatentPlanApp>) -> bool {
        let doc = &harness.state().doc;
        !doc.pipe.pending() && !doc.anim.playing && !doc.recording_replay()
    }
    // A few frames first: an input event takes a frame to reach the document.
    for _ in 0..3 {
        harness.step();
    }
    for _ in 0..MAX_SETTLE_FRAMES {
        if quiet(harness) {
            harness.step();
            if quiet(harness) {
                return;
            }
            continue;
        }
        // A chart being built, or a search being recorded for the replay, off the UI thread:
        // its frame comes once it is in.
        let doc = &mut harness.state_mut().doc;
        if doc.recording_replay() {
            doc.wait_for_recording(1e3);
        } else {
            doc.pipe.wait_for_background(1e3);
        }
        harness.step();
    }
    panic!("the app did not settle within {MAX_SETTLE_FRAMES} frames");
}

/// The screen rectangle of the view labelled `label` (points = pixels here).
pub fn view_rect(harness: &Harness<'_, LatentPlanApp>, label: &str) -> Rect {
    harness.get_by_label(label).rect()
}

/// The current frame, rendered offscreen.
///
/// # Panics
/// When wgpu cannot render (no adapter: install Mesa's `mesa-vulkan-drivers`).
pub fn frame(harness: &mut Harness<'_, LatentPlanApp>) -> RgbaImage {
    harness
        .render()
        .unwrap_or_else(|e| panic!("offscreen rendering failed ({e}); is lavapipe installed?"))
}

/// With `LP_DUMP=DIR` in the environment, saves `image` as `DIR/NAME.png` (to look at what a
/// test saw); otherwise does nothing.
pub fn dump(image: &RgbaImage, name: &str) {
    if let Ok(dir) = std::env::var("LP_DUMP") {
        let path = std::path::Path::new(&dir).join(format!("{name}.png"));
        if let Err(e) = image.save(&path) {
            eprintln!("LP_DUMP: {}: {e}", path.display());
        }
    }
}

/// The pixels of `rect` (rounded to whole pixels, clipped to the image).
pub fn crop(image: &RgbaImage, rect: Rect) -> RgbaImage {
    let x0 = rect.min.x.round().max(0.0) as u32;
    let y0 = rect.min.y.round().max(0.0) as u32;
    let x1 = (rect.max.x.round() as u32).min(image.width());
    let y1 = (rect.max.y.round() as u32).min(image.height());
    image::imageops::crop_imm(image, x0, y0, x1.saturating_sub(x0), y1.saturating_sub(y0))
        .to_image()
}

/// Each view cropped from the frame, as `(label, pixels)`.
pub fn views(harness: &mut Harness<'_, LatentPlanApp>) -> Vec<(&'static str, RgbaImage)> {
    let image = frame(harness);
    dump(&image, &format!("frame_{}", harness.state().doc.revision()));
    [WORKSPACE, JOINT, LATENT]
        .into_iter()
        .map(|label| (label, crop(&image, view_rect(harness, label))))
        .collect()
}

/// Fails with every snapshot difference at once (the messages of [`snapshot_views`]).
///
/// # Panics
/// When `failed` is not empty.
pub fn failed_if_any(failed: Vec<String>) {
    assert!(failed.is_empty(), "{failed:#?}");
}

/// The file-name part of a view's snapshot.
pub fn short_name(label: &str) -> &'static str {
    match label {
        WORKSPACE => "workspace",
        JOINT => "joint",
        _ => "latent",
    }
}

/// Compares each view of the current frame with its committed snapshot `NAME_VIEW.png`.
/// Returns the failures (empty when all match), so a test can report every view at once.
pub fn snapshot_views(harness: &mut Harness<'_, LatentPlanApp>, name: &str) -> Vec<String> {
    let options = SnapshotOptions::default();
    views(harness)
        .into_iter()
        .filter_map(|(label, image)| {
            let file = format!("{name}_{}", short_name(label));
            egui_kittest::try_image_snapshot_options(&image, &file, &options)
                .err()
                .map(|e| format!("{file}: {e}"))
        })
        .collect()
}

/// A world → pixel map of one view: the canvas rectangle and the world box it shows (top
/// edge at the upper y).
#[derive(Debug, Clone, Copy)]
pub struct ViewMap {
    /// The canvas on screen.
    pub rect: Rect,
    /// World x range.
    pub x: (f64, f64),
    /// World y range (drawn upwards).
    pub y: (f64, f64),
}

impl ViewMap {
    /// The three views' maps, from their labels' rectangles and the views' world boxes.
    pub fn of(harness: &Harness<'_, LatentPlanApp>, label: &str) -> ViewMap {
        let (x, y) = match label {
            WORKSPACE => (views::workspace::WORLD_X, views::workspace::WORLD_Y),
            JOINT => (views::joint::WORLD_X, views::joint::WORLD_Y),
            _ => ((0.0, 1.0), (0.0, 1.0)),
        };
        ViewMap {
            rect: view_rect(harness, label),
            x,
            y,
        }
    }

    /// The screen position of world point `(px, py)`.
    pub fn pos(&self, px: f64, py: f64) -> Pos2 {
        let fx = (px - self.x.0) / (self.x.1 - self.x.0);
        let fy = (self.y.1 - py) / (self.y.1 - self.y.0);
        pos2(
            self.rect.min.x + fx as f32 * self.rect.width(),
            self.rect.min.y + fy as f32 * self.rect.height(),
        )
    }

    /// The world point at screen position `p`.
    pub fn world(&self, p: Pos2) -> (f64, f64) {
        let fx = f64::from((p.x - self.rect.min.x) / self.rect.width());
        let fy = f64::from((p.y - self.rect.min.y) / self.rect.height());
        (
            self.x.0 + fx * (self.x.1 - self.x.0),
            self.y.1 - fy * (self.y.1 - self.y.0),
        )
    }
}

/// Whether some pixel within `radius` of `at` has a colour within `tolerance` (largest channel
/// difference) of `color`.
pub fn color_near(image: &RgbaImage, at: Pos2, radius: i32, color: [u8; 3], tolerance: u8) -> bool {
    let (cx, cy) = (at.x.round() as i32, at.y.round() as i32);
    (-radius..=radius).any(|dy| {
        (-radius..=radius).any(|dx| {
            let (x, y) = (cx + dx, cy + dy);
            x >= 0
                && y >= 0
                && (x as u32) < image.width()
                && (y as u32) < image.height()
                && close(*image.get_pixel(x as u32, y as u32), color, tolerance)
        })
    })
}

/// Whether `p` is within `tolerance` of `color` in every channel.
pub fn close(p: Rgba<u8>, color: [u8; 3], tolerance: u8) -> bool {
    (0..3).all(|c| p.0[c].abs_diff(color[c]) <= tolerance)
}

/// Pixels that differ between two images of the same size (any channel by more than 8).
pub fn changed_pixels(a: &RgbaImage, b: &RgbaImage) -> usize {
    assert_eq!(a.dimensions(), b.dimensions(), "images of different sizes");
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|c| p.0[c].abs_diff(q.0[c]) > 8))
        .count()
}
