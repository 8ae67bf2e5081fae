//! The simplest latent planner: a straight line in the latent square between the inverted
//! start and goal (the paper's blue path), sampled and mapped in one generator call.

use super::cost::Cost;
use super::{
    Candidate, LatentAStar, PlanContext, PlanError, Planner, Request, Result, Trace, invert,
};

/// Straight line in the latent square.
///
/// The line is sampled at `samples_per_unit` points per latent unit (default: two per grid
/// spacing of the 128 × 128 grid) and the samples are mapped in one batched call; the joint
/// path joins them by straight joint segments, with the requested start and goal as its ends.
/// Repair step (a) replans with the paper's A* ([`Cost::joint`]).
///
/// # Example
/// ```
/// use latentplan_core::{latent::IdentityMap, planner::{self, PlanContext, Repair, Straight}, Joints, Scene};
/// let ctx = PlanContext::new(&Scene::empty().mask(), &IdentityMap);
/// let (a, b) = (Joints::new(-45.0, 20.0), Joints::new(45.0, 120.0));
/// let plan = planner::plan(&Straight::default(), &ctx, a, b, &Repair::none()).expect("free");
/// // Under the identity map a latent line is a joint-space line.
/// assert!((plan.length_joint_deg() - (b - a).length()).abs() < 1e-6);
/// ```
#[derive(Debug)]
pub struct Straight {
    /// Samples per unit of latent distance.
    pub samples_per_unit: f64,
    replan: LatentAStar,
}

impl Default for Straight {
    fn default() -> Self {
        Straight {
            samples_per_unit: 2.0 * 127.0,
            replan: LatentAStar::new(Cost::joint()),
        }
    }
}

impl Planner for Straight {
    fn name(&self) -> &str {
        "straight"
    }

    /// Maps the segment between the inverted ends: no search, nothing to trace.
    fn search_traced(
        &self,
        ctx: &PlanContext<'_>,
        request: &Request,
        _trace: &mut Trace,
    ) -> Result<Candidate> {
        let grid = ctx.latent_grid();
        let no_path = || PlanError::NoPath("straight".to_owned());
        let s = invert(ctx.map(), grid, request.start, |_| true).ok_or_else(no_path)?;
        let g = invert(ctx.map(), grid, request.goal, |_| true).ok_or_else(no_path)?;
        let n = ((g.z - s.z).length() * self.samples_per_unit)
            .ceil()
            .clamp(1.0, 1e5) as usize;
        let latents: Vec<_> = (0..=n)
            .map(|i| s.z.lerp(g.z, i as f64 / n as f64))
            .collect();
        let mut joints = ctx.map().map(&latents);
        joints[0] = request.start;
        joints[n] = request.goal;
        Ok(Candidate {
            joint_path: joints,
            latent_path: Some(latents),
            nodes: None,
            inversion_residual_deg: Some([s.residual_deg, g.residual_deg]),
        })
    }

    fn replanner(&self) -> Option<&dyn Planner> {
        Some(&self.replan)
    }
}
