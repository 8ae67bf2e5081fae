//! `--map shipped|adapted|chart|chart-adapted`, `--refine` / `--refine-steps N`: which latent
//! map a command uses on a scene — the generator's own, the generator adapted to the scene
//! (`latentplan_core::refine`), the exact chart of the scene's target piece
//! (`latentplan_core::chart`), or the generator regressed toward that chart; shared by
//! `eval --scene`, `generate`, `plan` and `bench success`.

use latentplan_core::Joints;
use latentplan_core::chart::{Chart, ChartStats};
use latentplan_core::collision::CollisionChecker;
use latentplan_core::cspace::{CSpace, JointGrid};
use latentplan_core::latent::LatentMap;
use latentplan_core::mask::Mask;
use latentplan_core::model::{Generator, SceneGenerator};
use latentplan_core::refine::{self, Choice, RefineConfig, Refiner, Target};

use crate::UserError;

/// Which latent map a command plans and scores on.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapKind {
    /// The generator's own map (the shipped weights, or `--weights`).
    Shipped,
    /// The generator adapted to the scene (as `--refine`; `--refine-steps` sets the budget).
    Adapted,
    /// The exact chart of the scene's target piece (no generator).
    Chart,
    /// The generator, with a free-border head, regressed toward the exact chart of the scene's
    /// target piece (`--refine-steps` sets the budget).
    ChartAdapted,
}

impl MapKind {
    /// Its name on the command line (`chart-adapted`).
    pub fn name(self) -> String {
        use clap::ValueEnum as _;
        self.to_possible_value()
            .map_or_else(String::new, |v| v.get_name().to_owned())
    }
}

/// The map options of a command.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RefineArgs {
    /// Which latent map: `shipped` (the generator's own), `adapted` (the generator adapted to
    /// the scene, as --refine), `chart` (the exact chart of the scene's target piece) or
    /// `chart-adapted` (the generator regressed toward that chart).
    #[arg(long, value_enum, value_name = "MAP")]
    pub map: Option<MapKind>,
    /// Adapt the generator to the scene first, with the default budget (300 steps of
    /// `latentplan_core::refine`).
    #[arg(long)]
    pub refine: bool,
    /// Adapt the generator to the scene first, for N steps (0: no adaptation).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub refine_steps: Option<u32>,
}

impl RefineArgs {
    /// The adaptation steps asked for, if any (`--map adapted` alone: the default budget;
    /// `--map chart-adapted` alone: the budget toward a chart, the app's).
    pub fn steps(&self) -> Option<usize> {
        let budget = if self.map == Some(MapKind::ChartAdapted) {
            refine::CHART_STEPS
        } else {
            refine::DEFAULT_STEPS
        };
        let adapting = matches!(self.map, Some(MapKind::Adapted | MapKind::ChartAdapted));
        self.refine_steps
            .map(|n| n as usize)
            .or((self.refine || adapting).then_some(budget))
    }

    /// The map asked for.
    ///
    /// # Errors
    /// When `--map shipped` or `--map chart` comes with `--refine` or `--refine-steps`, or
    /// `--map chart-adapted` with `--refine` (which names the default objective).
    pub fn kind(&self) -> Result<MapKind, UserError> {
        let adapting = self.refine || self.refine_steps.is_some();
        match self.map {
            Some(k @ (MapKind::Shipped | MapKind::Chart)) if adapting => Err(UserError(format!(
                "--refine adapts the generator: it goes with --map adapted, not --map {}",
                k.name()
            ))),
            Some(MapKind::ChartAdapted) if self.refine => Err(UserError(
                "--refine adapts with the default objective: --map chart-adapted takes --refine-steps"
                    .to_owned(),
            )),
            Some(k) => Ok(k),
            None if adapting => Ok(MapKind::Adapted),
            None => Ok(MapKind::Shipped),
        }
    }
}

/// A scene's latent map, as a command chose it.
pub struct SceneMap {
    /// The map.
    pub map: Box<dyn LatentMap>,
    /// What adaptation did (`--map adapted`).
    pub adapted: Option<Adapted>,
    /// What building the chart did and took (`--map chart`).
    pub chart: Option<ChartStats>,
}

/// The map `args` ask for on `mask`, with `g` as the generator (the target piece chosen for
/// `query`).
pub fn chosen_map(
    g: &Generator,
    mask: &Mask,
    query: Option<(Joints, Joints)>,
    args: &RefineArgs,
) -> Result<SceneMap, UserError> {
    match args.kind()? {
        MapKind::Chart => {
            let chart = Chart::of_mask(mask, query)
                .map_err(|e| UserError(format!("cannot chart the scene: {e}")))?;
            Ok(SceneMap {
                chart: Some(*chart.stats()),
                map: Box::new(chart),
                adapted: None,
            })
        }
        MapKind::ChartAdapted => {
            let steps = args.steps().unwrap_or(refine::CHART_STEPS);
            if steps == 0 {
                // As `--map adapted` with a budget of 0: the generator's own map, said so.
                let (map, adapted) = scene_map(g, mask, query, Some(0))?;
                return Ok(SceneMap {
                    map: Box::new(map),
                    adapted,
                    chart: None,
                });
            }
            let checker = CollisionChecker::new(mask);
            let truth = CSpace::compute_with(&checker, JointGrid::EVALUATION);
            let piece = truth
                .target_piece(query)
                .ok_or_else(|| UserError("cannot chart the scene: no free space".to_owned()))?;
            let chart = Chart::new(&checker, &piece)
                .map_err(|e| UserError(format!("cannot chart the scene: {e}")))?;
            let (map, mut adapted) = toward_chart(g, &checker, piece, &chart, steps);
            adapted.seconds += chart.stats().total_millis() / 1e3;
            Ok(SceneMap {
                map: Box::new(map),
                adapted: Some(adapted),
                chart: Some(*chart.stats()),
            })
        }
        MapKind::Shipped | MapKind::Adapted => {
            let (map, adapted) = scene_map(g, mask, query, args.steps())?;
            Ok(SceneMap {
                map: Box::new(map),
                adapted,
                chart: None,
            })
        }
    }
}

/// What adaptation did, for the output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adapted {
    /// Steps run.
    pub steps: usize,
    /// Wall time in seconds.
    pub seconds: f64,
    /// Where it started.
    pub started_from: refine::Start,
    /// Whether the adapted map was kept (else the shipped one: `refine::Choice`).
    pub kept_adapted: bool,
    /// Whether the run diverged and handed over its best checkpoint instead of its last map
    /// (`Refiner::result`; toward the chart only).
    pub from_checkpoint: bool,
}

/// `g` conditioned on `mask`, adapted for `steps` when asked (the target piece chosen for
/// `query`), and then the better of the two by the exact check (`refine::Choice`). A budget
/// of 0 says so on stderr and keeps the generator's own map.
pub fn scene_map(
    g: &Generator,
    mask: &Mask,
    query: Option<(Joints, Joints)>,
    steps: Option<usize>,
) -> Result<(SceneGenerator, Option<Adapted>), UserError> {
    let map = g.scene(mask);
    let Some(steps) = steps else {
        return Ok((map, None));
    };
    if steps == 0 {
        eprintln!("latentplan: refinement budget 0: using the generator's own map");
        return Ok((map, None));
    }
    let t0 = std::time::Instant::now();
    let checker = CollisionChecker::new(mask);
    let truth = CSpace::compute_with(&checker, JointGrid::EVALUATION);
    let target =
        Target::new(&truth, query).map_err(|e| UserError(format!("cannot adapt the map: {e}")))?;
    let config = RefineConfig {
        steps,
        ..RefineConfig::default()
    };
    let mut r = Refiner::new(&map, target, config);
    r.run(steps, None);
    let adapted = r.map();
    let kept_adapted = Choice::between(&map, &adapted, &checker, r.target()).keeps_adapted();
    let info = Adapted {
        steps: r.steps(),
        seconds: t0.elapsed().as_secs_f64(),
        started_from: r.started_from(),
        kept_adapted,
        from_checkpoint: false,
    };
    Ok((if kept_adapted { adapted } else { map }, Some(info)))
}

/// `g` conditioned on the mask of `checker`, given a free-border head and regressed for `steps`
/// toward `chart`, the exact chart of `piece` on that scene (`RefineConfig::toward_chart`,
/// `Target::toward_chart`; a run that diverged hands over its best checkpoint,
/// `Refiner::result`); what adaptation did (its time not counting the chart's build).
pub fn toward_chart(
    g: &Generator,
    checker: &CollisionChecker,
    piece: latentplan_core::cspace::TargetPiece,
    chart: &Chart,
    steps: usize,
) -> (SceneGenerator, Adapted) {
    let t0 = std::time::Instant::now();
    let target = Target::toward_chart(piece, chart, checker);
    let config = RefineConfig {
        steps,
        ..RefineConfig::toward_chart()
    };
    let mut r = Refiner::new(&g.scene(checker.mask()).with_free_border(), target, config);
    r.run(steps, None);
    let (map, from_checkpoint) = r.result();
    let info = Adapted {
        steps: r.steps(),
        seconds: t0.elapsed().as_secs_f64(),
        started_from: r.started_from(),
        kept_adapted: true,
        from_checkpoint,
    };
    (map, info)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(map: Option<MapKind>, refine: bool, steps: Option<u32>) -> RefineArgs {
        RefineArgs {
            map,
            refine,
            refine_steps: steps,
        }
    }

    #[test]
    fn the_map_options_say_which_map_and_how_many_steps() {
        assert_eq!(args(None, false, None).kind().ok(), Some(MapKind::Shipped));
        assert_eq!(args(None, true, None).kind().ok(), Some(MapKind::Adapted));
        let toward = args(Some(MapKind::ChartAdapted), false, None);
        assert_eq!(toward.kind().ok(), Some(MapKind::ChartAdapted));
        assert_eq!(toward.steps(), Some(refine::CHART_STEPS));
        assert_eq!(
            args(Some(MapKind::Adapted), false, None).steps(),
            Some(refine::DEFAULT_STEPS)
        );
        assert_eq!(
            args(Some(MapKind::ChartAdapted), false, Some(7)).steps(),
            Some(7)
        );
        assert_eq!(args(Some(MapKind::Chart), false, None).steps(), None);
        for bad in [
            args(Some(MapKind::Chart), true, None),
            args(Some(MapKind::Shipped), false, Some(3)),
            args(Some(MapKind::ChartAdapted), true, None),
        ] {
            assert!(bad.kind().is_err(), "{bad:?}");
        }
    }

    #[test]
    fn chart_adapted_regresses_the_generator_toward_the_chart() {
        let g = crate::testing::tiny_generator();
        let mask = latentplan_core::wild::scene(1, 0).mask();
        let chosen = chosen_map(
            &g,
            &mask,
            None,
            &args(Some(MapKind::ChartAdapted), false, Some(4)),
        )
        .expect("a chart and its regression");
        let adapted = chosen.adapted.expect("adaptation ran");
        assert_eq!(adapted.steps, 4);
        assert!(adapted.kept_adapted);
        assert!(chosen.chart.is_some_and(|c| c.mesh_points > 0));
        let z = latentplan_core::latent::cell_centres(8, 8);
        assert!(
            chosen
                .map
                .map(&z)
                .iter()
                .all(|q| latentplan_core::kinematics::within_limits(*q))
        );
    }
}
