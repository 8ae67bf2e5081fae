//! Each view rendered alone, as egui_demo_lib tests its demos: the view's own `ui` in a bare
//! harness over a document whose pipeline has finished, compared with a committed snapshot.
//! A change that breaks one view fails that view's snapshot here, whatever the app's layout.

use egui::Vec2;
use egui_kittest::kittest::Queryable as _;
use latentplan_app::doc::Doc;
use latentplan_app::pipeline::Timings;
use latentplan_app::plan::PlannerKind;
use latentplan_app::views::section::{Sections, canvases};
use latentplan_harness::{JOINT, LATENT, WORKSPACE, builder, scene, settled_doc};

/// A canvas view's size: the box its `ui` fills.
const CANVAS: [f32; 2] = [360.0, 300.0];
/// A side-panel section's size.
const PANEL: [f32; 2] = [340.0, 420.0];

/// Renders `show` over `doc` in a harness of `size` and compares it with `NAME.png`; the
/// failure message, if it differs.
fn snapshot<S: 'static>(
    name: &str,
    size: [f32; 2],
    state: S,
    show: impl FnMut(&mut egui::Ui, &mut S) + 'static,
) -> (Option<String>, egui_kittest::Harness<'static, S>) {
    let mut h = builder(size).build_ui_state(show, state);
    h.run();
    let failed = h.try_snapshot(name).err().map(|e| format!("{name}: {e}"));
    (failed, h)
}

fn clutter() -> Doc {
    settled_doc(&scene("clutter"), PlannerKind::LatentAstar)
}

/// Every canvas of [`canvases`] alone: `alone_NAME.png`, and found by its accessibility label.
#[test]
fn each_canvas_view_alone_matches_its_snapshot() {
    let max = Vec2::from(CANVAS);
    let mut failures = Vec::new();
    let mut labels = Vec::new();
    for view in canvases() {
        let (name, label) = (view.name(), view.label());
        let (f, h) = snapshot(
            &format!("alone_{name}"),
            CANVAS,
            (view, clutter()),
            move |ui, (view, doc)| view.ui(ui, doc, max),
        );
        failures.extend(f);
        assert!(
            h.query_by_label(label).is_some(),
            "{name} labels itself {label:?}"
        );
        labels.push(label);
    }
    assert_eq!(
        labels,
        [WORKSPACE, JOINT, LATENT],
        "the harness finds the views by these labels"
    );
    assert!(
        failures.is_empty(),
        "snapshots differ:\n{}",
        failures.join("\n")
    );
}

/// Every section of [`Sections`] alone, as the side panel draws it: `alone_NAME.png`. A new
/// section gets its snapshot here without new test code.
#[test]
fn each_panel_section_alone_matches_its_snapshot() {
    let mut failures = Vec::new();
    let count = Sections::default().all().len();
    for k in 0..count {
        let mut sections = Sections::default();
        // The frame time shown by the metrics, fixed.
        sections.metrics.frame_ms = 16.0;
        let name = sections.all()[k].name();
        let mut doc = clutter();
        if name == "metrics" {
            // The stage costs differ from run to run: the snapshot shows them zeroed.
            doc.pipe.timings = Timings::default();
        }
        let (f, h) = snapshot(
            &format!("alone_{name}"),
            PANEL,
            (sections, doc),
            move |ui, (sections, doc)| sections.all()[k].ui(ui, doc),
        );
        failures.extend(f);
        match name {
            // The status line reports the exact check of the document's path.
            "planning" => assert!(
                h.query_by_label_contains("Valid: the exact check finds no collision")
                    .is_some()
            ),
            "metrics" => assert!(
                h.query_by_label_contains("IoU").is_some(),
                "the metrics name the IoU"
            ),
            _ => {}
        }
    }
    assert!(
        failures.is_empty(),
        "snapshots differ:\n{}",
        failures.join("\n")
    );
}
