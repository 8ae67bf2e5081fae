//! `--refine` / `--refine-steps N`: adapt the generator to the scene before using its map
//! (`latentplan_core::refine`), shared by `eval --scene`, `generate` and `plan`.

use latentplan_core::Joints;
use latentplan_core::collision::CollisionChecker;
use latentplan_core::cspace::{CSpace, JointGrid};
use latentplan_core::mask::Mask;
use latentplan_core::model::{Generator, SceneGenerator};
use latentplan_core::refine::{self, Choice, RefineConfig, Refiner, Target};

use crate::UserError;

/// The refinement options of a command.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RefineArgs {
    /// Adapt the generator to the scene first, with the app's default budget
    /// (300 steps of `latentplan_core::refine`).
    #[arg(long)]
    pub refine: bool,
    /// Adapt the generator to the scene first, for N steps (0: no adaptation).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub refine_steps: Option<u32>,
}

impl RefineArgs {
    /// The steps asked for, if any.
    pub fn steps(&self) -> Option<usize> {
        self.refine_steps
            .map(|n| n as usize)
            .or(self.refine.then_some(refine::DEFAULT_STEPS))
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
    };
    Ok((if kept_adapted { adapted } else { map }, Some(info)))
}
