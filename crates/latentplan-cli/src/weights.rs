//! Which generator a command uses: the shipped one, or `--weights PATH`.
//!
//! A weights file is decoded into the architecture recorded beside it, when there is one: a
//! `model.json` (key `architecture`) or a training run's `config.json` (key `generator`) in
//! the same folder; otherwise into the current default architecture.

use std::path::Path;

use latentplan_core::model::{self, Generator, GeneratorConfig};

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
            let c: GeneratorConfig = serde_json::from_value(arch.clone()).map_err(|e| {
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
        Some(path) => {
            let bytes =
                std::fs::read(path).map_err(|e| UserError(format!("{}: {e}", path.display())))?;
            let config = sibling_config(path)?.unwrap_or_default();
            Generator::from_bytes_with(&config, &bytes)
                .map_err(|e| UserError(format!("{}: {e}", path.display())))
        }
    }
}

/// What the generator of `--weights` is, for output.
pub fn name(weights: Option<&Path>) -> String {
    match weights {
        None => "the shipped generator (trained/generator.bpk)".to_owned(),
        Some(p) => format!("the generator of {}", p.display()),
    }
}
