//! `latentplan train`: trains the cGAN on one fold (see `latentplan_core::train`), then scores
//! the result on the whole fold and writes `model.json`, the training curves and the IoU
//! histograms beside the weights.

use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;
use burn::tensor::Device;
use indicatif::{ProgressBar, ProgressStyle};
use latentplan_core::dataset::Dataset;
use latentplan_core::latent;
use latentplan_core::metrics;
use latentplan_core::model::Generator;
use latentplan_core::model::card::{
    DiscriminatorCard, LatentMlp, Machine, ModelCard, ReferenceScene, SceneFigures,
};
use latentplan_core::train::{self, LOG_FILE, RunEvent, TrainConfig};

use crate::eval::{self, FoldEval};
use crate::{UserError, plot};

/// The scene whose metrics `model.json` records for the shipped-weights test.
pub const REFERENCE_SCENE: &str = "examples/two-obstacles.scene.json";
const REFERENCE_SCENE_JSON: &str = include_str!("../../../examples/two-obstacles.scene.json");

/// What a training run shares with `latentplan cv`: data set, seed, steps, configuration, note.
#[derive(clap::Args, Debug, Clone)]
pub struct RunOptions {
    /// The data set (`latentplan dataset` output folder or its dataset.lpds).
    #[arg(long, default_value = "data")]
    pub data: PathBuf,
    /// Seed of initialisation and sampling (default: the configuration's, 2020).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Optimisation steps (default: the configuration's).
    #[arg(long)]
    pub steps: Option<usize>,
    /// A TrainConfig JSON file (as written to config.json) to start from.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// A note on the run recorded in model.json (machine load, …).
    #[arg(long)]
    pub note: Option<String>,
    /// CPU threads of a training run's kernels. The networks are small: on the project's 2-core
    /// machine a second thread makes one run at most 5 % faster, while two one-thread runs side
    /// by side (`cv --jobs`) train about 1.7 times the steps of one two-thread run. The result
    /// does not depend on it.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: u16,
}

/// `latentplan train` on the command line (and what `latentplan cv` asks of each fold).
#[derive(clap::Args, Debug, Clone)]
pub struct TrainCli {
    /// Cross-validation fold to train (0..5): tests on environments 200k+1..=200k+200.
    #[arg(long)]
    pub fold: usize,
    /// Output folder: config.json, log.csv, checkpoint/, generator.bpk, model.json, PNGs.
    #[arg(long)]
    pub out: PathBuf,
    /// Data set, seed, steps, configuration and note.
    #[command(flatten)]
    pub options: RunOptions,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// Training device: `cpu` (burn flex with autodiff), or `wgpu` in a build with `--features wgpu`.
    #[arg(long, value_enum, default_value_t = TrainDevice::Cpu)]
    pub device: TrainDevice,
    /// Skip scoring the whole fold after training.
    #[arg(long)]
    pub skip_eval: bool,
}

impl TrainCli {
    /// Runs the command.
    pub fn run(&self) -> Result<(), UserError> {
        run(self)
    }
}

/// Where training runs.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrainDevice {
    /// burn's flex CPU backend with autodiff.
    Cpu,
    /// burn's wgpu backend (a build with `--features wgpu`).
    Wgpu,
}

fn training_device(device: TrainDevice) -> Result<Device, UserError> {
    match device {
        TrainDevice::Cpu => Ok(Device::flex().autodiff()),
        #[cfg(feature = "wgpu")]
        TrainDevice::Wgpu => Ok(Device::wgpu(burn::tensor::DeviceKind::DefaultDevice).autodiff()),
        #[cfg(not(feature = "wgpu"))]
        TrainDevice::Wgpu => Err(UserError(
            "--device wgpu: this build trains on `cpu` (build with --features wgpu for `wgpu`)"
                .into(),
        )),
    }
}

/// The configuration: the saved one when resuming, else `--config` or the defaults, with
/// `--fold`, `--seed` and `--steps` applied.
pub fn resolve_config(a: &TrainCli) -> Result<TrainConfig, UserError> {
    if a.resume {
        let p = a.out.join("config.json");
        let c = TrainConfig::read(&p).map_err(|e| UserError(format!("{}: {e}", p.display())))?;
        if c.fold != a.fold {
            return Err(UserError(format!(
                "{} trains fold {}, not {}",
                a.out.display(),
                c.fold,
                a.fold
            )));
        }
        return Ok(c);
    }
    let mut c = match &a.options.config {
        Some(p) => TrainConfig::read(p).map_err(|e| UserError(format!("{}: {e}", p.display())))?,
        None => TrainConfig::new(a.fold),
    };
    c.fold = a.fold;
    if let Some(s) = a.options.seed {
        c.seed = s;
    }
    if let Some(s) = a.options.steps {
        c.steps = s;
    }
    Ok(c)
}

/// A training run's progress bar over `steps`, its prefix (`cv`'s fold name) at the front.
pub fn progress_bar(steps: usize) -> ProgressBar {
    ProgressBar::new(steps as u64).with_style(
        ProgressStyle::with_template(
            "{prefix}{bar:30} {pos}/{len} steps ({elapsed} / ~{duration}) {msg}",
        )
        .expect("the progress template should be valid")
        .progress_chars("=> "),
    )
}

/// Draws `log.csv` as two PNGs: the losses and the hold-out metrics.
pub fn plot_log(dir: &Path) -> Result<Vec<PathBuf>, UserError> {
    let p = dir.join(LOG_FILE);
    let text =
        std::fs::read_to_string(&p).map_err(|e| UserError(format!("{}: {e}", p.display())))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let col = |name: &str| -> Vec<(f64, f64)> {
        let Some(i) = header.iter().position(|h| *h == name) else {
            return Vec::new();
        };
        rows.iter()
            .filter_map(|r| Some((r[0], *r.get(i)?)))
            .filter(|(_, y)| y.is_finite())
            .collect()
    };
    let losses: Vec<plot::Series> = [
        "loss_d",
        "loss_gan",
        "loss_fm",
        "loss_identity",
        "loss_collision",
    ]
    .iter()
    .map(|n| (n.to_string(), col(n)))
    .collect();
    let a = dir.join("training_losses.png");
    plot::line_chart(&a, "Training losses", "step", "loss", &losses, true).map_err(UserError)?;
    let held: Vec<plot::Series> = [
        ("holdout_iou", "IoU"),
        ("holdout_precision", "precision"),
        ("holdout_sample_precision", "sample precision"),
    ]
    .iter()
    .map(|(n, label)| (label.to_string(), col(n)))
    .collect();
    let b = dir.join("training_holdout.png");
    plot::line_chart(
        &b,
        "Held-out test scenes during training",
        "step",
        "mean over the hold-out scenes",
        &held,
        false,
    )
    .map_err(UserError)?;
    Ok(vec![a, b])
}

/// Writes `model.json` for a trained generator in `dir`.
pub fn write_model_json(
    dir: &Path,
    config: &TrainConfig,
    g: &Generator,
    data: &Dataset,
    eval: Option<&FoldEval>,
    wall_s: f64,
    note: Option<&str>,
) -> Result<PathBuf, UserError> {
    let weights = dir.join("generator.bpk");
    let bytes = std::fs::metadata(&weights).map(|m| m.len()).unwrap_or(0);
    let d = config
        .discriminator
        .init(0, &latentplan_core::model::device());
    let reference = latentplan_core::Scene::from_json(REFERENCE_SCENE_JSON)
        .map_err(|e| UserError(format!("{REFERENCE_SCENE}: {e}")))?
        .mask();
    let reference_metrics = metrics::evaluate(&g.scene(&reference), &reference);
    let empty = latentplan_core::mask::Mask::EMPTY;
    let card = ModelCard {
        architecture: config.generator.clone(),
        dataset_seed: data.seed,
        discriminator: DiscriminatorCard {
            architecture: config.discriminator.clone(),
            parameters: d.num_params(),
        },
        empty_scene: SceneFigures {
            metrics: metrics::evaluate(&g.scene(&empty), &empty),
        },
        first_latent: latent::cell_centres(1, 1)[0].to_array(),
        fold: config.fold,
        format: "latentplan generator".into(),
        latent_grid_for_metrics: [
            latentplan_core::JointGrid::EVALUATION.n1,
            latentplan_core::JointGrid::EVALUATION.n2,
        ],
        latent_mlp: LatentMlp {
            depth: config.generator.depth,
            fourier_bands: config.generator.bands,
            width: config.generator.width,
        },
        machine: Machine::this(),
        metrics: eval.map(FoldEval::to_json),
        metrics_f32: None,
        note: note.map(str::to_owned),
        parameters: g.num_params(),
        reference_scene: ReferenceScene {
            file: REFERENCE_SCENE.into(),
            metrics: reference_metrics,
        },
        seed: config.seed,
        steps: config.steps,
        training: serde_json::to_value(config).expect("a training configuration serializes"),
        wall_time_s: wall_s,
        weights: "generator.bpk".into(),
        weights_bytes: bytes,
        weights_precision: None,
    };
    let p = dir.join("model.json");
    std::fs::write(&p, card.to_json()).map_err(|e| UserError(format!("{}: {e}", p.display())))?;
    Ok(p)
}

/// Trains per `a`, with a progress bar on the terminal; returns the configuration and the
/// run's wall time.
pub fn train(a: &TrainCli, data: &Dataset) -> Result<(TrainConfig, f64), UserError> {
    train_with(a, data, progress_bar)
}

/// [`train`](fn@train), with the progress bar made by `make_bar(steps)` (`cv` puts several on one
/// terminal), in a pool of `a.options.threads` threads of its own.
pub fn train_with(
    a: &TrainCli,
    data: &Dataset,
    make_bar: impl FnOnce(usize) -> ProgressBar,
) -> Result<(TrainConfig, f64), UserError> {
    let config = resolve_config(a)?;
    let device = training_device(a.device)?;
    let bar = make_bar(config.steps);
    let pool = training_pool(usize::from(a.options.threads))
        .map_err(|e| UserError(format!("--threads {}: {e}", a.options.threads)))?;
    pool.install(|| train_in_pool(a, data, config, device, &bar))
}

/// The thread pool a training run's kernels run in (`--threads`).
fn training_pool(threads: usize) -> Result<rayon::ThreadPool, rayon::ThreadPoolBuildError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("train-{i}"))
        .build()
}

fn train_in_pool(
    a: &TrainCli,
    data: &Dataset,
    config: TrainConfig,
    device: Device,
    bar: &ProgressBar,
) -> Result<(TrainConfig, f64), UserError> {
    let mut holdout = String::from("hold-out IoU –");
    let summary = train::run(
        config.clone(),
        data,
        &a.out,
        a.resume,
        device,
        |ev| match ev {
            RunEvent::Started { step, .. } => bar.set_position(step as u64),
            RunEvent::Step(s) => {
                bar.set_position(s.step as u64);
                if s.step % 10 == 0 {
                    let teacher = if config.lambda_teacher > 0.0 {
                        format!(" T {:.2e}", s.loss_teacher)
                    } else {
                        String::new()
                    };
                    bar.set_message(format!(
                        "D {:.3} G {:.3} fm {:.2e} id {:.2e} col {:.3}{teacher} | {holdout}",
                        s.loss_d, s.loss_gan, s.loss_fm, s.loss_identity, s.loss_collision
                    ));
                }
            }
            RunEvent::Eval { iou, precision, .. } => {
                holdout = format!("hold-out IoU {iou:.3} P {precision:.3}")
            }
            RunEvent::Checkpoint { .. } => {}
        },
    )
    .map_err(|e| UserError(e.to_string()))?;
    bar.finish();
    Ok((config, summary.wall_s))
}

pub fn run(a: &TrainCli) -> Result<(), UserError> {
    let data = eval::read_dataset(&a.options.data)?;
    let t = Instant::now();
    let (config, wall_s) = train(a, &data)?;
    let pngs = plot_log(&a.out).unwrap_or_else(|UserError(e)| {
        eprintln!("latentplan: no training curves: {e}");
        Vec::new()
    });
    let weights = a.out.join("generator.bpk");
    let bytes =
        std::fs::read(&weights).map_err(|e| UserError(format!("{}: {e}", weights.display())))?;
    let g = Generator::from_bytes_with(&config.generator, &bytes)
        .map_err(|e| UserError(format!("{}: {e}", weights.display())))?;
    let eval = if a.skip_eval {
        None
    } else {
        Some(eval::evaluate_fold(&g, &data, config.fold)?)
    };
    if let Some(e) = &eval {
        eval::write_histograms(e, &a.out)?;
        eval::write_csv(e, &a.out.join(eval::csv_name(e.fold)))?;
        eprint!("{}", e.to_text());
    }
    let p = write_model_json(
        &a.out,
        &config,
        &g,
        &data,
        eval.as_ref(),
        wall_s,
        a.options.note.as_deref(),
    )?;
    for png in pngs {
        eprintln!("wrote {}", png.display());
    }
    eprintln!(
        "wrote {} and {} ({:.0} s in all)",
        weights.display(),
        p.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use latentplan_core::dataset::{Environment, random_obstacles};
    use latentplan_core::latent::cell_centres;
    use latentplan_core::model::SceneGenerator;
    use latentplan_core::train::Trainer;
    use latentplan_core::train::data::SceneSampler;
    use rand::SeedableRng;

    use super::*;

    /// `--threads` changes only the speed: a few steps of the shipped architecture at the
    /// shipped batch size (big enough for burn's matrix products to split across threads)
    /// end with the same generator on one thread and on three.
    #[test]
    fn the_generator_does_not_depend_on_the_thread_count() {
        let config = TrainConfig::read(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../trained/config.json"),
        )
        .expect("the shipped training configuration should load")
        .with_steps(3);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let envs: Vec<Environment> = (0..4)
            .map(|_| Environment::new(random_obstacles(&mut rng)))
            .collect();
        let z = cell_centres(32, 32);
        let map = |g: &Generator| SceneGenerator::new(g, &envs[1].mask).map_normalized(&z);
        let train_on = |threads: usize| {
            let samplers = envs.iter().map(SceneSampler::new).collect();
            let pool = training_pool(threads).expect("a thread pool should start");
            pool.install(|| {
                let mut t = Trainer::new(
                    config.clone(),
                    samplers,
                    (0..envs.len()).collect(),
                    Device::flex().autodiff(),
                );
                for _ in 0..config.steps {
                    t.step();
                }
                map(&t.inference_generator())
            })
        };
        let one = train_on(1);
        assert!(one == train_on(3), "one thread and three train differently");
        // The steps did train: the map left the initial one.
        let initial = map(&config.generator.init(config.seed, &Device::flex()));
        assert!(one != initial, "three steps left the generator as it was");
    }
}
