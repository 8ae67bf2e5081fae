//! Checkpoints of a run in its `checkpoint/` folder: both networks, both optimisers and
//! `state.json` (the step, the sampler's stream position and the wall time so far), each file
//! replaced atomically, so that a resumed run continues exactly where the checkpoint was taken.

use std::fs;
use std::path::Path;

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::Bytes;

use super::error::{format_err, io};
use super::{TrainError, Trainer};
use crate::model::Generator;

/// The checkpoint folder's name.
pub const CHECKPOINT_DIR: &str = "checkpoint";

/// A checkpoint's `state.json`.
#[derive(serde::Serialize, serde::Deserialize)]
struct State {
    step: usize,
    /// The sampler's ChaCha word position (a u128 as a decimal string).
    rng_word_pos: String,
    elapsed_s: f64,
}

fn read_bytes(path: &Path) -> Result<Bytes, TrainError> {
    Ok(Bytes::from_bytes_vec(fs::read(path).map_err(io(path))?))
}

/// Writes `bytes` to `path` through a temporary file renamed over it.
pub(super) fn write(path: &Path, bytes: &[u8]) -> Result<(), TrainError> {
    let tmp = path.with_extension("tmp");
    fs::write(&tmp, bytes).map_err(io(&tmp))?;
    fs::rename(&tmp, path).map_err(io(path))
}

/// A module's record (in inference mode) as burnpack bytes.
pub(super) fn record_bytes<M: Module>(m: &M, path: &Path) -> Result<Vec<u8>, TrainError> {
    Ok(m.valid()
        .into_record()
        .into_bytes()
        .map_err(|e| format_err(path, e))?
        .to_vec())
}

impl Trainer {
    /// Writes the checkpoint of the current step into `dir`'s checkpoint folder.
    pub(super) fn save_checkpoint(&self, dir: &Path, elapsed_s: f64) -> Result<(), TrainError> {
        let ck = dir.join(CHECKPOINT_DIR);
        fs::create_dir_all(&ck).map_err(io(&ck))?;
        let p = ck.join("generator.bpk");
        write(&p, &record_bytes(&self.generator, &p)?)?;
        let p = ck.join("discriminator.bpk");
        write(&p, &record_bytes(&self.discriminator, &p)?)?;
        let p = ck.join("optim_g.bpk");
        write(&p, &self.opt_g.into_bytes().map_err(|e| format_err(&p, e))?)?;
        let p = ck.join("optim_d.bpk");
        write(&p, &self.opt_d.into_bytes().map_err(|e| format_err(&p, e))?)?;
        let state = State {
            step: self.step,
            rng_word_pos: self.rng.get_word_pos().to_string(),
            elapsed_s,
        };
        let p = ck.join("state.json");
        write(
            &p,
            serde_json::to_string_pretty(&state)
                .expect("the state should serialise")
                .as_bytes(),
        )
    }

    /// Loads the checkpoint in `dir`; returns the run's wall time so far, seconds.
    /// Starts G from the weights at `path` ([`TrainConfig::init`](super::TrainConfig::init)):
    /// of G's architecture, or of it without the free-border head, which then starts at zero.
    pub(super) fn start_from(&mut self, path: &Path) -> Result<(), TrainError> {
        let bytes = fs::read(path).map_err(io(path))?;
        let load = || Generator::record_of(&bytes).map_err(|e| format_err(path, e));
        let arch = &self.config.generator;
        let same = arch
            .init(self.config.seed, &self.device)
            .try_load_record(load()?);
        self.generator = match same {
            Ok(g) => g,
            Err(e) if arch.free_border => arch
                .clone()
                .with_free_border(false)
                .init(self.config.seed, &self.device)
                .try_load_record(load()?)
                .map_err(|_| format_err(path, e))?
                .with_free_border(),
            Err(e) => return Err(format_err(path, e)),
        };
        Ok(())
    }

    pub(super) fn load_checkpoint(&mut self, dir: &Path) -> Result<f64, TrainError> {
        let ck = dir.join(CHECKPOINT_DIR);
        let p = ck.join("state.json");
        let text = fs::read_to_string(&p).map_err(io(&p))?;
        let state: State = serde_json::from_str(&text).map_err(|e| format_err(&p, e))?;
        let pos: u128 = state.rng_word_pos.parse().map_err(|e| format_err(&p, e))?;
        let load = |name: &str| -> Result<ModuleRecord, TrainError> {
            let p = ck.join(name);
            ModuleRecord::from_bytes(read_bytes(&p)?).map_err(|e| format_err(&p, e))
        };
        let p = ck.join("generator.bpk");
        self.generator = self
            .generator
            .clone()
            .try_load_record(load("generator.bpk")?)
            .map_err(|e| format_err(&p, e))?;
        let p = ck.join("discriminator.bpk");
        self.discriminator = self
            .discriminator
            .clone()
            .try_load_record(load("discriminator.bpk")?)
            .map_err(|e| format_err(&p, e))?;
        let p = ck.join("optim_g.bpk");
        self.opt_g = self
            .opt_g
            .clone()
            .from_bytes(read_bytes(&p)?)
            .map_err(|e| format_err(&p, e))?;
        let p = ck.join("optim_d.bpk");
        self.opt_d = self
            .opt_d
            .clone()
            .from_bytes(read_bytes(&p)?)
            .map_err(|e| format_err(&p, e))?;
        self.rng.set_word_pos(pos);
        self.step = state.step;
        Ok(state.elapsed_s)
    }
}
