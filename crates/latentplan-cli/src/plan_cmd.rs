//! `latentplan plan`: one start/goal query on a scene with a planner of the catalogue.
//!
//! `--json` prints one object with exactly the keys `planner`, `valid`, `joint_path`,
//! `latent_path`, `length_joint_deg`, `length_tip`, `time_ms`, `first_collision`,
//! `fallback_used` (see docs/cli.md, "Output of `plan --json`").

use std::path::PathBuf;

use latentplan_core::Joints;
use latentplan_core::latent::LatentMap;
use latentplan_core::model::MapSource;
use latentplan_core::planner::{self, Plan, PlanContext, PlannerId, Repair};
use serde_json::{Value, json};

use crate::{UserError, load_scene};

/// `latentplan plan` on the command line.
#[derive(clap::Args, Debug, Clone)]
pub struct PlanCli {
    /// List the planners and exit.
    #[arg(long)]
    pub list: bool,
    /// Scene file (JSON).
    #[arg(long, required_unless_present = "list")]
    pub scene: Option<PathBuf>,
    /// Start `T1,T2` in degrees (default: the scene's `start`).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    pub start: Option<Joints>,
    /// Goal `T1,T2` in degrees (default: the scene's `goal`).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    pub goal: Option<Joints>,
    /// Planner name (`--list` names them).
    #[arg(long, required_unless_present = "list")]
    pub planner: Option<PlannerId>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Return an invalid latent path as it is, without repair.
    #[arg(long)]
    pub no_repair: bool,
    /// Joint-space planner of repair step (b).
    #[arg(long, value_enum, default_value_t = Fallback::GridAstar)]
    pub fallback: Fallback,
    /// Seed of RRT-Connect (as the planner or the fallback).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Generator weights (a `.bpk`; default: the shipped ones).
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Adapting the map to the scene (its piece holding start and goal) first.
    #[command(flatten)]
    pub refine: crate::adapt::RefineArgs,
}

impl PlanCli {
    /// Runs the command.
    pub fn run(&self) -> Result<(), UserError> {
        if self.list {
            let list: String = PlannerId::ALL
                .iter()
                .map(|id| format!("{:<16} {}\n", id.name(), id.describe()))
                .collect();
            return crate::emit(&list);
        }
        let path = self
            .scene
            .as_deref()
            .ok_or_else(|| UserError("--scene is required".into()))?;
        let id = self
            .planner
            .ok_or_else(|| UserError("--planner is required".into()))?;
        let scene = load_scene(path)?;
        let start = self.start.or(scene.start).ok_or_else(|| {
            UserError(format!(
                "--start is required ({} has no start)",
                path.display()
            ))
        })?;
        let goal = self.goal.or(scene.goal).ok_or_else(|| {
            UserError(format!(
                "--goal is required ({} has no goal)",
                path.display()
            ))
        })?;
        let mask = scene.mask();
        let (map, generator): (Box<dyn LatentMap>, String) = match self.refine.kind()? {
            crate::adapt::MapKind::Shipped => {
                let source = map_source(self.weights.as_deref())?;
                (source.for_scene(&mask), source.name().to_owned())
            }
            kind => {
                let g = crate::weights::load(self.weights.as_deref())?;
                let chosen = crate::adapt::chosen_map(&g, &mask, Some((start, goal)), &self.refine)
                    .map_err(|e| UserError(format!("{}: {}", path.display(), e.0)))?;
                let name = crate::weights::name(self.weights.as_deref());
                let name = match (kind, chosen.adapted, chosen.chart) {
                    (crate::adapt::MapKind::ChartAdapted, Some(a), _) => format!(
                        "{name}, regressed toward the exact chart ({} steps, {:.2} s{})",
                        a.steps,
                        a.seconds,
                        if a.from_checkpoint {
                            "; it diverged: its best checkpoint is used"
                        } else {
                            ""
                        }
                    ),
                    (_, Some(a), _) => format!(
                        "{name}, adapted to the scene ({} steps, {:.2} s)",
                        a.steps, a.seconds
                    ),
                    (_, _, Some(c)) => format!(
                        "the exact chart of the piece holding start and goal ({} points, {:.1} ms)",
                        c.mesh_points,
                        c.total_millis()
                    ),
                    _ => name,
                };
                (chosen.map, name)
            }
        };
        let ctx = PlanContext::new(&mask, map.as_ref());
        let planner = id.build(self.seed);
        let repair = if self.no_repair {
            Repair::none()
        } else {
            self.repair()
        };
        let plan = planner::plan(planner.as_ref(), &ctx, start, goal, &repair)
            .map_err(|e| UserError(format!("{}: {e}", path.display())))?;
        if self.json {
            crate::emit(&format!("{}\n", plan_json(&plan)))?;
        } else {
            crate::emit(&plan_text(&plan, &generator))?;
        }
        Ok(())
    }

    fn repair(&self) -> Repair {
        let fallback = match self.fallback {
            Fallback::GridAstar => Some(PlannerId::GridAStar),
            Fallback::RrtConnect => Some(PlannerId::RrtConnect),
            Fallback::None => None,
        };
        Repair {
            fallback: fallback.map(|id| id.build(self.seed)),
            ..Repair::default()
        }
    }
}

/// The joint-space planner of repair step (b).
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fallback {
    /// A* on the 1° joint grid.
    GridAstar,
    /// RRT-Connect (seeded with `--seed`).
    RrtConnect,
    /// No step (b).
    None,
}

/// The map the `plan` and `bench` commands use: the shipped generator, or the one of
/// `--weights PATH`, conditioned on each scene.
pub fn map_source(weights: Option<&std::path::Path>) -> Result<MapSource, UserError> {
    let g = crate::weights::load(weights)?;
    Ok(MapSource::generator(g, crate::weights::name(weights)))
}

/// Parses `T1,T2` in degrees (`-30,40`, `-30, 40`).
pub fn parse_joints(s: &str) -> Result<Joints, String> {
    let err = || format!("expected T1,T2 in degrees (e.g. -30,40), found `{s}`");
    let (a, b) = s.split_once(',').ok_or_else(err)?;
    let a: f64 = a.trim().parse().map_err(|_| err())?;
    let b: f64 = b.trim().parse().map_err(|_| err())?;
    if !a.is_finite() || !b.is_finite() {
        return Err(err());
    }
    Ok(Joints::new(a, b))
}

fn pair(q: Joints) -> Value {
    json!([q.x, q.y])
}

/// The JSON contract of `latentplan plan --json`.
pub fn plan_json(plan: &Plan) -> Value {
    json!({
        "planner": plan.planner(),
        "valid": plan.is_valid(),
        "joint_path": plan.joint_path().iter().map(|q| pair(*q)).collect::<Vec<_>>(),
        "latent_path": plan.latent_path().map(|z| z.iter().map(|z| pair(*z)).collect::<Vec<_>>()),
        "length_joint_deg": plan.length_joint_deg(),
        "length_tip": plan.length_tip(),
        "time_ms": plan.time().as_secs_f64() * 1e3,
        "first_collision": plan.first_collision().map(|q| json!({"theta": pair(q)})),
        "fallback_used": plan.fallback_used().map(ToString::to_string),
    })
}

fn plan_text(plan: &Plan, generator: &str) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let valid = match (plan.is_valid(), plan.first_collision(), plan.violation()) {
        (true, _, _) => "yes".to_owned(),
        (false, Some(q), _) => format!("no: first collision at θ = ({:.3}, {:.3})", q.x, q.y),
        (false, None, v) => format!("no: {v:?}"),
    };
    let _ = writeln!(s, "planner      {}", plan.planner());
    let _ = writeln!(s, "valid        {valid}");
    let _ = writeln!(
        s,
        "produced by  {}",
        plan.fallback_used()
            .map_or_else(|| plan.planner().to_owned(), ToString::to_string)
    );
    let _ = writeln!(
        s,
        "joint path   {} vertices, {:.2}°",
        plan.joint_path().len(),
        plan.length_joint_deg()
    );
    let _ = writeln!(s, "tip path     {:.4}", plan.length_tip());
    if let Some([a, b]) = plan.inversion_residual_deg() {
        let _ = writeln!(s, "inversion    residual start {a:.4}°, goal {b:.4}°");
        let _ = writeln!(s, "generator    {generator}");
    }
    let _ = writeln!(s, "time         {:.2} ms", plan.time().as_secs_f64() * 1e3);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Cli, Command};
    use clap::Parser;

    fn parse(args: &[&str]) -> Result<PlanCli, clap::Error> {
        let cli = Cli::try_parse_from(std::iter::once("latentplan").chain(args.iter().copied()))?;
        match cli.command {
            Command::Plan(p) => Ok(p),
            other => panic!("parsed as {other:?}"),
        }
    }

    #[test]
    fn negative_angles_parse_as_typed() {
        let p = parse(&[
            "plan",
            "--scene",
            "s.json",
            "--start",
            "-30,40",
            "--goal",
            "-90,5",
            "--planner",
            "astar",
        ])
        .expect("negative angles should parse");
        assert_eq!(p.start, Some(Joints::new(-30.0, 40.0)));
        assert_eq!(p.goal, Some(Joints::new(-90.0, 5.0)));
        let p = parse(&[
            "plan",
            "--scene",
            "s.json",
            "--start=-30.5, 40",
            "--planner",
            "grid-astar",
        ])
        .expect("= form");
        assert_eq!(p.start, Some(Joints::new(-30.5, 40.0)));
        assert!(parse(&["plan", "--list"]).expect("--list alone").list);
    }

    #[test]
    fn bad_arguments_are_rejected() {
        assert!(
            parse(&[
                "plan",
                "--scene",
                "s.json",
                "--start",
                "-30",
                "--planner",
                "astar"
            ])
            .is_err()
        );
        assert!(
            parse(&[
                "plan",
                "--scene",
                "s.json",
                "--start",
                "a,b",
                "--planner",
                "astar"
            ])
            .is_err()
        );
        assert!(parse(&["plan", "--scene", "s.json", "--planner", "dijkstra"]).is_err());
        assert!(parse(&["plan", "--scene", "s.json"]).is_err());
        assert_eq!(
            parse_joints("1,nan"),
            Err("expected T1,T2 in degrees (e.g. -30,40), found `1,nan`".into())
        );
    }

    #[test]
    fn json_has_exactly_the_contract_keys() {
        let mask = latentplan_core::mask::Mask::EMPTY;
        let ctx = PlanContext::new(&mask, &latentplan_core::latent::IdentityMap);
        for id in PlannerId::ALL {
            let p = id.build(0);
            let plan = planner::plan(
                p.as_ref(),
                &ctx,
                Joints::new(-30.0, 40.0),
                Joints::new(50.0, 100.0),
                &Repair::default(),
            )
            .expect("free endpoints");
            let v = plan_json(&plan);
            let mut keys: Vec<&str> = v
                .as_object()
                .expect("an object")
                .keys()
                .map(String::as_str)
                .collect();
            keys.sort_unstable();
            assert_eq!(
                keys,
                [
                    "fallback_used",
                    "first_collision",
                    "joint_path",
                    "latent_path",
                    "length_joint_deg",
                    "length_tip",
                    "planner",
                    "time_ms",
                    "valid"
                ]
            );
            assert_eq!(v["planner"], id.name());
            assert_eq!(v["joint_path"][0], json!([-30.0, 40.0]));
            assert_eq!(v["latent_path"].is_array(), id.is_latent(), "{id}");
        }
    }
}
