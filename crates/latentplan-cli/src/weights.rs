//! Which generator a command uses: the shipped one, or `--weights PATH`.
//!
//! A weights file is decoded into the architecture recorded beside it, when there is one: a
//! `model.json` (key `architecture`) or a training run's `config.json` (key `generator`) in
//! the same folder; otherwise into the current default architecture.

use std::path::Path;

use latentplan_core::latent::{self, LatentMap};
use latentplan_core::model::{self, Generator, GeneratorConfig, MapSource};
use latentplan_core::{Scene, metrics};

use crate::UserError;

/// The architecture recorded beside `path`, if any.
pub fn sibling_config(path: &Path) -> Result<Option<GeneratorConfig>, UserError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    for (file, key) in [("model.json", "architecture"), ("config.json", "generator")] {
        let p = dir.join(file);
        let Ok(text) = std::fs::read_to_string(&p) else {
            continue;
        };
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| UserError(format!("{}: {e}", p.display())))?;
        if let Some(arch) = v.get(key) {
            let c = GeneratorConfig::from_json(arch).map_err(|e| {
                UserError(format!(
                    "{}: `{key}` is not a generator architecture: {e}",
                    p.display()
                ))
            })?;
            return Ok(Some(c));
        }
    }
    Ok(None)
}

/// The generator of `--weights PATH`, or the shipped one.
pub fn load(weights: Option<&Path>) -> Result<Generator, UserError> {
    match weights {
        None => model::shipped().map_err(|e| UserError(format!("shipped weights: {e}"))),
        Some(path) => read(path).map(|(g, _, _)| g),
    }
}

/// The generator in the file `path`, the architecture it was decoded into and the file's
/// bytes.
fn read(path: &Path) -> Result<(Generator, GeneratorConfig, Vec<u8>), UserError> {
    let bytes = std::fs::read(path).map_err(|e| UserError(format!("{}: {e}", path.display())))?;
    let config = sibling_config(path)?.unwrap_or_default();
    let g = Generator::from_bytes_with(&config, &bytes)
        .map_err(|e| UserError(format!("{}: {e}", path.display())))?;
    Ok((g, config, bytes))
}

/// What the generator of `--weights` is, for output.
pub fn name(weights: Option<&Path>) -> String {
    match weights {
        None => MapSource::SHIPPED_NAME.to_owned(),
        Some(p) => format!("the generator of {}", p.display()),
    }
}

/// `latentplan half`: writes `weights` in f16 to `out` and prints what it changes on `scene`.
pub fn half(weights: &Path, out: &Path, scene: &Scene) -> Result<(), UserError> {
    let (g, config, input) = read(weights)?;
    let bytes = g
        .to_bytes_f16()
        .map_err(|e| UserError(format!("{}: {e}", weights.display())))?;
    let h = Generator::from_bytes_with(&config, &bytes)
        .map_err(|e| UserError(format!("the f16 weights do not decode: {e}")))?;
    let mask = scene.mask();
    let (full, halved) = (g.scene(&mask), h.scene(&mask));
    let z = latent::cell_centres(128, 128);
    let worst = full
        .map(&z)
        .iter()
        .zip(&halved.map(&z))
        .map(|(a, b)| (*a - *b).abs().max_element())
        .fold(0.0, f64::max);
    let (a, b) = (
        metrics::evaluate(&full, &mask),
        metrics::evaluate(&halved, &mask),
    );
    std::fs::write(out, &bytes).map_err(|e| UserError(format!("{}: {e}", out.display())))?;
    let row = |name: &str, size: u64, m: &metrics::Metrics| {
        format!(
            "{name:<6} {size:>9} {:>7.4} {:>9.4} {:>6} {:>6} {:>6}\n",
            m.iou, m.precision, m.tp, m.fp, m.fn_
        )
    };
    let mut text = String::from("weights     bytes     IoU precision     tp     fp     fn\n");
    text.push_str(&row("input", input.len() as u64, &a));
    text.push_str(&row("f16", bytes.len() as u64, &b));
    text.push_str(&format!(
        "largest joint difference over 128 x 128 latents: {worst:.4} degrees\nwrote {}\n",
        out.display()
    ));
    crate::emit(&text)
}
