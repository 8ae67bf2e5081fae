use super::*;
use crate::Scene;
use crate::latent::{self, IdentityMap};
use crate::metrics::map::{SceneTruth, folded_share_of};

fn scene(json: &str) -> Mask {
    Scene::from_json(json).expect("valid scene").mask()
}

#[test]
fn the_empty_scene_charts_to_the_identity_stretched_by_half_a_degree() {
    let chart = Chart::of_mask(&Mask::EMPTY, None).expect("free space");
    let s = chart.stats();
    assert_eq!(
        (s.piece_points, s.mesh_points, s.holes_cut),
        (26_426, 26_426, 0)
    );
    assert_eq!(s.colliding_boundary_segments, 0);
    // The harmonic embedding of the whole box is already even: no equalising round is taken.
    assert_eq!(s.equalise_rounds, 0, "{s:?}");
    let z = latent::cell_centres(37, 30);
    for (q, id) in chart.map(&z).iter().zip(IdentityMap.map(&z)) {
        // θ1 = -90.5 + 181 z1 against -90 + 180 z1: at most 0.5° apart (θ2 likewise).
        assert!(
            (q.x - id.x).abs() <= 0.5 + 1e-6 && (q.y - id.y).abs() <= 0.5 + 1e-6,
            "{q} {id}"
        );
    }
    assert_eq!(chart.map_one(DVec2::ZERO), Joints::new(-90.0, 5.0));
    assert_eq!(chart.map_one(DVec2::ONE), Joints::new(90.0, 150.0));
}

#[test]
fn a_chart_keeps_every_latent_off_the_obstacles_and_no_triangle_flips() {
    let mask = scene(
        r#"{"version": 1, "obstacles": [
            {"circle": {"center": [1.4, 0.3], "radius": 0.3}},
            {"rect": {"min": [0.3, -1.6], "max": [0.7, -1.2]}},
            {"circle": {"center": [-0.4, 1.2], "radius": 0.2}}]}"#,
    );
    let truth = SceneTruth::new(&mask, None);
    let chart = Chart::of_mask(&mask, None).expect("free space");
    // An obstacle's tip can cut a segment of the pulled boundary; here a few at most.
    assert!(
        chart.stats().colliding_boundary_segments <= 5,
        "{:?}",
        chart.stats()
    );
    let grid = JointGrid::EVALUATION;
    let samples = chart.map(&latent::cell_centres(grid.n1, grid.n2));
    let colliding = samples
        .iter()
        .filter(|&&q| truth.checker.collides(q))
        .count();
    assert_eq!(colliding, 0, "sample precision 1");
    let m = truth.evaluate(&chart);
    assert_eq!(m.paper.precision, 1.0);
    assert!(m.coverage > 0.75, "{m:?}");
    assert!(m.edge_precision > 0.999, "{m:?}");
    // The harmonic embedding turns no triangle over, nor does the mesh in joint space, nor
    // does equalisation carry one over (each round is held back until none turns); the warps
    // are one to one, so the chart folds nothing (the metric's folded cells are quadrilaterals
    // of four samples, which a sharp bend of the map could still turn).
    for pos in [&chart.harmonic, &chart.latent, &chart.joints] {
        assert!(chart.triangles.iter().all(|t| {
            let [a, b, c] = t.map(|v| pos[v as usize]);
            (b - a).perp_dot(c - a) >= -1e-12
        }));
    }
    let thetas = chart.map(&crate::metrics::map::edge_latents());
    assert!(folded_share_of(&thetas) < 0.01, "{m:?}");
    // Deterministic.
    let again = Chart::of_mask(&mask, None).expect("free space");
    assert_eq!(
        again.map(&latent::cell_centres(16, 16)),
        chart.map(&latent::cell_centres(16, 16))
    );
}

#[test]
fn the_boundary_runs_along_the_squares_border() {
    let mask = scene(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.2, 0.8], "radius": 0.35}}]}"#,
    );
    let chart = Chart::of_mask(&mask, None).expect("free space");
    let checker = CollisionChecker::new(&mask);
    let mut count = 0;
    for (z, q) in chart.boundary() {
        let on_border = z.x.abs() < 1e-9
            || z.y.abs() < 1e-9
            || (z.x - 1.0).abs() < 1e-9
            || (z.y - 1.0).abs() < 1e-9;
        assert!(on_border, "{z}");
        assert!(!checker.collides(q), "{q}");
        count += 1;
    }
    assert_eq!(count, chart.stats().boundary_vertices);
}

#[test]
fn a_scene_without_free_space_is_an_error() {
    let mut mask = Mask::EMPTY;
    for r in 0..crate::mask::ROWS {
        for c in 0..crate::mask::COLS {
            mask.set(r, c, true);
        }
    }
    assert_eq!(
        Chart::of_mask(&mask, None).err(),
        Some(ChartError::NoFreeSpace)
    );
}

#[test]
fn the_trim_drops_only_nearly_touched_rim_points_and_keeps_the_piece_in_one_part() {
    use crate::cspace::JointGrid;
    let grid = JointGrid::EVALUATION;
    // Wild scenes of the tuning seed (7). A trim that would cut off a corridor and what lies
    // behind it is undone and keeps the piece as it is.
    let mut kept = 0;
    for index in [1, 2] {
        let mask = crate::wild::scene(7, index).mask();
        let checker = CollisionChecker::new(&mask);
        let cspace = crate::CSpace::compute_with(&checker, grid);
        let piece = cspace.target_piece(None).expect("free space");
        let (points, trimmed) = super::trim::trim(&piece.points, &checker);
        assert_eq!(points.len() + trimmed.dropped, piece.points.len());
        if trimmed.level == super::trim::UNDONE {
            assert_eq!(points, piece.points);
            continue;
        }
        kept += 1;
        assert!(trimmed.dropped > 0, "scene {index}");
        // Every point left out is gone for a reason: nearly touched, or cut off by those.
        let set: std::collections::HashSet<usize> = points.iter().copied().collect();
        let touched = piece
            .points
            .iter()
            .filter(|k| !set.contains(k))
            .filter(|&&k| checker.clearance(grid.point(k)) < super::TRIM)
            .count();
        assert!(
            touched * 2 >= trimmed.dropped,
            "scene {index}: {touched} of {trimmed:?}"
        );
        // What is kept is one 4-connected part.
        let mut seen = std::collections::HashSet::from([points[0]]);
        let mut stack = vec![points[0]];
        while let Some(k) = stack.pop() {
            for m in grid.neighbours4(k).into_iter().flatten() {
                if set.contains(&m) && seen.insert(m) {
                    stack.push(m);
                }
            }
        }
        assert_eq!(seen.len(), points.len(), "scene {index}");
    }
    assert_eq!(kept, 2);
}

#[test]
fn a_piece_along_a_joint_limit_that_an_obstacle_nearly_touches_keeps_its_border_free() {
    // Wild scene 15 of the tuning seed: its target piece runs along θ1 = -90° where link 1
    // nearly touches an obstacle, so poses between the limit's free grid points collide. Its
    // rim points on the limit are trimmed like those next to an obstacle; before, 127 chords
    // of the planner's border nodes along that side collided.
    let mask = crate::wild::scene(7, 15).mask();
    let checker = CollisionChecker::new(&mask);
    let chart = Chart::of_mask(&mask, None).expect("free space");
    assert_eq!(chart.stats().colliding_boundary_segments, 0);
    let border: Vec<Joints> = (0..=127)
        .map(|i| chart.map_one(DVec2::new(0.0, f64::from(i) / 127.0)))
        .collect();
    let colliding = border
        .windows(2)
        .filter(|w| checker.first_collision_on_segment(w[0], w[1]).is_some())
        .count();
    assert_eq!(colliding, 0);
}

#[test]
fn a_ridge_thinner_than_the_grid_is_peeled_and_no_latent_lands_on_it() {
    // Twenty small obstacles: a ridge of one runs on past the rim between free grid points that
    // it nearly touches (about -69°, 43°); before the peel one boundary segment and one latent
    // node of the planner's grid collided there.
    let scene = Scene::from_json(include_str!("../../../../examples/clutter-wild.scene.json"))
        .expect("valid scene");
    let mask = scene.mask();
    let checker = CollisionChecker::new(&mask);
    let chart = Chart::of_mask(&mask, scene.start.zip(scene.goal)).expect("free space");
    assert_eq!(chart.stats().colliding_boundary_segments, 0);
    let z: Vec<DVec2> = (0..128 * 128)
        .map(|k| DVec2::new(f64::from(k / 128) / 127.0, f64::from(k % 128) / 127.0))
        .collect();
    let colliding = chart
        .map(&z)
        .iter()
        .filter(|&&q| checker.collides(q))
        .count();
    assert_eq!(colliding, 0);
}

#[test]
fn a_chart_taken_apart_and_made_again_maps_every_latent_the_same() {
    let mask = scene(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.3], "radius": 0.3}}]}"#,
    );
    let chart = Chart::of_mask(&mask, None).expect("free space");
    let z = crate::latent::cell_centres(57, 43);
    let before = chart.map(&z);
    let again = Chart::from_parts(chart.clone().into_parts()).expect("its own parts");
    assert_eq!(again.map(&z), before);
    assert_eq!(again.stats(), chart.stats());
    assert!(again.boundary().eq(chart.boundary()));
    // The parts of a borrowed chart are the same parts.
    let copied = Chart::from_parts(chart.to_parts()).expect("its own parts");
    assert_eq!(copied.map(&z), before);
}

#[test]
fn parts_that_do_not_make_a_mesh_are_refused() {
    let mask = scene(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.3], "radius": 0.3}}]}"#,
    );
    let parts = Chart::of_mask(&mask, None)
        .expect("free space")
        .into_parts();
    let broken = |f: &dyn Fn(&mut ChartParts)| {
        let mut p = parts.clone();
        f(&mut p);
        Chart::from_parts(p).map(|_| ())
    };
    assert!(broken(&|_| {}).is_ok());
    let n = parts.harmonic.len() as u32;
    assert!(matches!(
        broken(&|p| {
            p.joints.pop();
        }),
        Err(ChartError::Parts(_))
    ));
    assert!(matches!(
        broken(&|p| p.triangles[0][1] = n),
        Err(ChartError::Parts(_))
    ));
    assert!(matches!(
        broken(&|p| p.boundary.push(n)),
        Err(ChartError::Parts(_))
    ));
    assert!(matches!(
        broken(&|p| p.harmonic[0].x = f64::NAN),
        Err(ChartError::Parts(_))
    ));
    assert!(matches!(
        broken(&|p| p.harmonic[0].y = 1.5),
        Err(ChartError::Parts(_))
    ));
    assert!(matches!(
        broken(&|p| p.triangles.clear()),
        Err(ChartError::Parts(_))
    ));
    // A warp that turns a raster cell over, or one of the wrong size.
    assert!(
        !parts.warps.is_empty(),
        "a scene with an obstacle is equalised"
    );
    assert!(matches!(
        broken(&|p| p.warps[0][2 * 33 + 2] = DVec2::new(0.9, 0.9)),
        Err(ChartError::Parts(_))
    ));
    assert!(matches!(
        broken(&|p| {
            p.warps[0].pop();
        }),
        Err(ChartError::Parts(_))
    ));
}

#[test]
fn every_vertex_maps_to_its_own_pose_through_the_warps_and_no_edge_cuts_the_obstacle() {
    // One circle whose C-space obstacle pokes a tip into the piece: equalising in full squeezed
    // the tip's share of the square until 151 of the planner graph's edges cut it.
    let mask = scene(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [1.4, 0.0], "radius": 0.2}}]}"#,
    );
    let chart = Chart::of_mask(&mask, None).expect("free space");
    assert!(chart.stats().equalise_rounds > 0, "{:?}", chart.stats());
    let got = chart.map(&chart.latent);
    for (v, (g, q)) in got.iter().zip(&chart.joints).enumerate() {
        assert!(g.distance(*q) < 1e-6, "vertex {v}: {g} against {q}");
    }
    let checker = CollisionChecker::new(&mask);
    let graph =
        crate::planner::LatentGrid::generate(&chart, crate::planner::LatentGrid::PAPER_SIZE);
    let mut tally = crate::metrics::map::EdgeTally::new(graph.thetas().to_vec(), &checker);
    tally.advance(&checker, crate::planner::LatentGrid::PAPER_SIZE);
    let cut = tally.colliding().expect("every row checked");
    assert_eq!(cut, 0, "planner-graph edges through the obstacle");
}

#[test]
fn pulls_spread_over_rings_of_pixels_leave_no_flattened_border_to_fold() {
    // Wild scene 24 of seed 2020: its boundary pulled onto the pixels' centres left 5 % of the
    // latent cells folded along the square's border before the pulls were spread (0.09 %
    // after). Since the trim joins the pockets it cuts off back through their necks, 2.3 %
    // folded again, in the wedges the necks make; since the loop is laid by the piece's width
    // and smoothed, 0.8 %.
    let mask = crate::wild::scene(2020, 24).mask();
    let chart = Chart::of_mask(&mask, None).expect("free space");
    let thetas = chart.map(&crate::metrics::map::edge_latents());
    let folded = folded_share_of(&thetas);
    assert!(folded < 0.012, "{folded}");
    let checker = CollisionChecker::new(&mask);
    assert!(thetas.iter().all(|&q| !checker.collides(q)));
}

#[test]
fn a_thin_finger_laid_along_the_square_by_its_width_turns_few_latent_cells_over() {
    // Wild scene 10 of seed 2020: a finger one point wide and about 90° long, joined back by
    // the trim, and a second one 3–5° wide. Laid along the square by plain arc length, their
    // sides took two wedges of the square, about a seventh of it each, of slivers whose staircase
    // sides zig-zag by more than a latent cell's joint width there: 4.4 % of the cells turned
    // over. Laid by width and smoothed, 0.6 %.
    let mask = crate::wild::scene(2020, 10).mask();
    let chart = Chart::of_mask(&mask, None).expect("free space");
    let folded = folded_share_of(&chart.map(&crate::metrics::map::edge_latents()));
    // Mesh triangles turned over in joint space, where the pulls put a corner past its pixel's
    // centre: 13 without the smoothing (folded cells 1.8 %), 2 with it.
    let parts = chart.to_parts();
    let turned = parts
        .triangles
        .iter()
        .filter(|t| super::mesh::doubled_area(&parts.joints, t) < 0.0)
        .count();
    assert!(folded < 0.01, "{folded}");
    assert!(turned <= 2, "{turned}");
}

#[test]
fn where_a_planner_chord_cuts_an_obstacle_the_charts_own_image_of_the_latent_edge_does_not() {
    // Wild scene 6 of seed 2020: a piece whose latent cells' images bend around obstacles'
    // tips, so that some straight joint segments between neighbouring nodes' images (the
    // chords) cut a tip.
    let mask = crate::wild::scene(2020, 6).mask();
    let chart = Chart::of_mask(&mask, None).expect("free space");
    let checker = CollisionChecker::new(&mask);
    let n = crate::planner::LatentGrid::PAPER_SIZE;
    let z = crate::planner::LatentGrid::latents(n);
    let theta = chart.map(&z);
    let step = chart
        .follow_step_deg()
        .expect("the chart asks to be followed");
    let (mut cut, mut followed_cut) = (0, 0);
    for i in 0..n {
        for j in 0..n {
            let a = i * n + j;
            for b in crate::metrics::map::edges_leaving(n, i, j) {
                if checker
                    .first_collision_on_segment(theta[a], theta[b])
                    .is_none()
                {
                    continue;
                }
                cut += 1;
                let (_, image, _) =
                    latent::follow(&chart, step, &[z[a], z[b]], &[theta[a], theta[b]]);
                if checker.first_collision_on_path(&image).is_some() {
                    followed_cut += 1;
                }
            }
        }
    }
    assert!(
        cut > 0,
        "this scene's chart should have chords that cut a tip"
    );
    assert_eq!(followed_cut, 0, "of {cut} cut chords");
}

#[test]
fn a_pocket_behind_a_neck_the_trim_cuts_stays_in_the_chart_and_inverts_exactly() {
    // Fold 0's test scene 81 of seed 2020: a pocket of the piece behind a neck whose points
    // the trim leaves out. It used to be dropped with the neck, and latent A* attached a start
    // there (0.086 clear) to a node 33° away by a segment through an obstacle.
    let data = crate::dataset::Dataset::generate(2020, |_, _| {});
    let mask = data.environments[81].scene().mask();
    let (start, goal) = (Joints::new(-45.0, 30.0), Joints::new(55.0, 15.0));
    let chart = Chart::of_mask(&mask, Some((start, goal))).expect("free space");
    let z = chart.preimage(start).expect("the pocket is in the chart");
    assert!(chart.map_one(z).distance(start) < 1e-6);
    let ctx = crate::planner::PlanContext::new(&mask, &chart);
    let astar = crate::planner::LatentAStar::new(crate::planner::Cost::joint());
    let plan = crate::planner::plan(&astar, &ctx, start, goal, &crate::planner::Repair::none())
        .expect("free ends");
    assert!(plan.is_valid(), "{:?}", plan.violation());
    assert!(plan.inversion_residual_deg().expect("latent")[0] < 1e-6);
}

#[test]
fn the_column_beside_a_band_where_link_1_meets_an_obstacle_stays_in_the_chart() {
    use crate::cspace::JointGrid;
    let grid = JointGrid::EVALUATION;
    // A small obstacle within link 1's reach: link 1 meets it over a band of θ1 at every θ2,
    // and the column of points beside the band passes it closer than the trim's clearance.
    let mask = scene(
        r#"{"version": 1, "obstacles": [{"circle": {"center": [0.5, -0.55], "radius": 0.1}}]}"#,
    );
    let checker = CollisionChecker::new(&mask);
    let cspace = crate::CSpace::compute_with(&checker, grid);
    let piece = cspace.target_piece(None).expect("free space");
    let (points, trimmed) = super::trim::trim(&piece.points, &checker);
    let kept: std::collections::HashSet<usize> = points.iter().copied().collect();
    // Link 1's near points that link 2 keeps clear of the obstacle.
    let beside: Vec<usize> = piece
        .points
        .iter()
        .copied()
        .filter(|&k| {
            let [link1, link2] = checker.link_clearances(grid.point(k));
            (0.002..super::TRIM).contains(&link1) && link2 >= super::TRIM
        })
        .collect();
    assert!(beside.len() >= 100, "{}", beside.len());
    assert!(beside.iter().all(|k| kept.contains(k)), "{trimmed:?}");
    // The loop runs along them, free.
    let chart = Chart::new(&checker, &piece).expect("a chart");
    assert_eq!(chart.stats().colliding_boundary_segments, 0);
    assert!(chart.stats().trimmed < beside.len(), "{:?}", chart.stats());
    let z = crate::latent::cell_centres(64, 64);
    assert!(chart.map(&z).iter().all(|&q| !checker.collides(q)));
}
