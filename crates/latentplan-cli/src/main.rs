//! `latentplan`: the command line of latentplan.
//!
//! Output formats are a contract other tools parse (see docs/cli.md): keep them exact.
//! Every user error prints one line naming the file and the problem and exits with status 2.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use latentplan_core::{CSpace, JointGrid, Scene};

mod adapt;
mod alloc;
mod bench;
mod csv_out;
mod cv_cmd;
mod dataset_cmd;
mod eval;
mod generate_cmd;
mod plan_cmd;
pub mod plot;
mod progress;
#[cfg(test)]
mod testing;
mod train_cmd;
mod weights;

/// Collision-free path planning in the latent space of a conditional GAN (Ando et al., CoRL 2020).
#[derive(Parser, Debug)]
#[command(name = "latentplan", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print a scene's 32 × 24 obstacle mask: 32 lines of 24 characters, `#` occupied, `.` free.
    Mask {
        /// Scene file (JSON, see docs/conventions.md).
        #[arg(long)]
        scene: PathBuf,
    },
    /// Print a scene's C-space as CSV `theta1,theta2,collides` (θ1 outer, θ2 inner, degrees).
    Cspace {
        /// Scene file (JSON).
        #[arg(long)]
        scene: PathBuf,
        /// Grid step in degrees.
        #[arg(long, default_value_t = 1.0)]
        step: f64,
    },
    /// Build the paper's data set (1,000 random environments + the empty one) into a folder,
    /// or (`--family wild`) scene files of the kinds people draw and the paper's lacks.
    Dataset {
        /// Seed of the random environments; the same seed gives the same bytes.
        #[arg(long)]
        seed: u64,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Which scenes: the paper's data set, or the wild family (`NN-kind.scene.json` files).
        #[arg(long, value_enum, default_value_t = dataset_cmd::Family::Paper)]
        family: dataset_cmd::Family,
        /// Scenes of the wild family.
        #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=1000))]
        count: u32,
    },
    /// Train the cGAN on one fold: checkpoints, log.csv, generator.bpk and model.json in --out.
    Train(train_cmd::TrainCli),
    /// Score a generator on a scene or a fold with the paper's metrics.
    Eval(eval::EvalCli),
    /// Print the generator's map on a latent grid as CSV `z1,z2,theta1,theta2`.
    Generate(generate_cmd::GenerateCli),
    /// Train and score all five folds (long) and write the cross-validation table.
    Cv(cv_cmd::CvCli),
    /// Plan a path on a scene with one planner; `--list` names the planners.
    Plan(plan_cmd::PlanCli),
    /// Benchmarks: `scalability` (the paper's Fig. 10) and `success` (valid-path shares).
    Bench(bench::BenchCli),
    /// Store a generator's weights in half precision (f16, half the bytes; batch norm stays
    /// f32) and print what that changes on a scene: the paper's metrics and the largest joint
    /// difference over a 128 × 128 latent grid.
    Half {
        /// Weights to convert (burnpack, f32 or f16).
        #[arg(long)]
        weights: PathBuf,
        /// Where to write the f16 weights.
        #[arg(long)]
        out: PathBuf,
        /// Scene to compare the two on (JSON).
        #[arg(long)]
        scene: PathBuf,
    },
}

/// A user-facing failure: printed as one line, exit status 2.
#[derive(Debug)]
pub struct UserError(pub String);

impl<E: std::fmt::Display> From<E> for UserError {
    fn from(e: E) -> Self {
        UserError(e.to_string())
    }
}

/// Reads and validates a scene file; the error names the file.
pub fn load_scene(path: &Path) -> Result<Scene, UserError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| UserError(format!("{}: {e}", path.display())))?;
    Scene::from_json(&text).map_err(|e| UserError(format!("{}: {e}", path.display())))
}

/// Writes command output to stdout; a closed pipe (`latentplan cspace … | head`) is not an error.
pub fn emit(text: &str) -> Result<(), UserError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(UserError(format!("stdout: {e}")))
        }
        _ => Ok(()),
    }
}

fn run(cli: Cli) -> Result<(), UserError> {
    match cli.command {
        Command::Mask { scene } => {
            emit(&load_scene(&scene)?.mask().to_text())?;
        }
        Command::Cspace { scene, step } => {
            let grid = JointGrid::new(step).map_err(|e| UserError(format!("--step: {e}")))?;
            let scene = load_scene(&scene)?;
            emit(&CSpace::compute(&scene.mask(), grid).to_csv())?;
        }
        Command::Dataset {
            seed,
            out,
            family,
            count,
        } => match family {
            dataset_cmd::Family::Paper => dataset_cmd::run(seed, &out)?,
            dataset_cmd::Family::Wild => dataset_cmd::run_wild(seed, count as usize, &out)?,
        },
        Command::Plan(a) => a.run()?,
        Command::Bench(a) => a.run()?,
        Command::Train(a) => {
            alloc::keep_freed_memory();
            a.run()?
        }
        Command::Eval(a) => a.run()?,
        Command::Half {
            weights,
            out,
            scene,
        } => weights::half(&weights, &out, &load_scene(&scene)?)?,
        Command::Generate(a) => a.run()?,
        Command::Cv(a) => {
            alloc::keep_freed_memory();
            a.run()?
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(UserError(msg)) => {
            eprintln!("latentplan: {msg}");
            ExitCode::from(2)
        }
    }
}
