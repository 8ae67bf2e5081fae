//! The manifold view (*mesh*): the latent square's grid bent through the map into joint space
//! and, through the arm's kinematics, the workspace; a cell hovered in any view is lit in all
//! three.

use egui::Event;
use egui_kittest::kittest::Queryable as _;
use glam::DVec2;
use latentplan_app::pipeline::manifold::Manifold;
use latentplan_app::plan::PlannerKind;
use latentplan_app::views::Palette;
use latentplan_harness::*;

const fn rgb(c: egui::Color32) -> [u8; 3] {
    [c.r(), c.g(), c.b()]
}

#[test]
fn a_mesh_cell_hovered_in_the_latent_square_lights_in_every_view() {
    let mut h = open(&scene("one-obstacle"), PlannerKind::LatentAstar);
    let before = views(&mut h);
    h.get_by_label("mesh").click();
    h.step();
    h.step();
    assert!(h.state().doc.pipe.manifold.is_some(), "the mesh is on");
    let z = DVec2::new(0.62, 0.38);
    let lv = ViewMap::of(&h, LATENT);
    h.event(Event::PointerMoved(lv.pos(z.x, z.y)));
    h.step();
    h.step();
    let cell = Manifold::cell_of_latent(z);
    assert_eq!(h.state().doc.manifold_hover(), Some(cell));
    let after = views(&mut h);
    let goal = rgb(Palette::LIGHT.goal);
    for ((label, a), (_, b)) in after.iter().zip(&before) {
        let lit = a.pixels().filter(|p| close(**p, goal, 12)).count();
        let was = b.pixels().filter(|p| close(**p, goal, 12)).count();
        assert!(
            lit > was + 40,
            "{label}: the hovered cell is outlined ({was} → {lit} pixels)"
        );
    }
    // The workspace draws the bent grid too (tip positions): it changed beyond the cell.
    assert!(changed_pixels(&after[0].1, &before[0].1) > 1000);
    let failed = snapshot_views(&mut h, "mesh_hover");
    assert!(failed.is_empty(), "{failed:#?}");
}
