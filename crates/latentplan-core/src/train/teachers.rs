//! The chart teachers of a run's scenes ([`Teachers`]): for each training environment, the exact
//! chart of its largest free piece ([`Chart::of_mask`]) sampled on a coarse raster
//! ([`Teacher::of_map_with`]), built the first time a batch draws the scene, the scenes of one
//! batch in parallel.

use std::sync::OnceLock;

use glam::DVec2;
use rayon::prelude::*;

use super::data::SceneSampler;
use crate::chart::Chart;
use crate::refine::Teacher;

/// Raster intervals per side of a training teacher (65 × 65 samples, 68 KB a scene): a batch
/// asks each scene for 64 latents only.
pub const TEACHER_RASTER: usize = 64;

/// One teacher slot per sampler; `None` once built means the scene has no chart.
#[derive(Debug, Default)]
pub(super) struct Teachers {
    slots: Vec<OnceLock<Option<Teacher>>>,
}

impl Teachers {
    /// Empty slots for `n` samplers.
    pub(super) fn new(n: usize) -> Teachers {
        Teachers {
            slots: (0..n).map(|_| OnceLock::new()).collect(),
        }
    }

    /// Builds the teachers of `scenes` (sampler indices) not built yet, in parallel.
    pub(super) fn prepare(&self, samplers: &[SceneSampler], scenes: &[usize]) {
        let mut missing: Vec<usize> = scenes
            .iter()
            .copied()
            .filter(|&k| self.slots[k].get().is_none())
            .collect();
        missing.sort_unstable();
        missing.dedup();
        missing.par_iter().for_each(|&k| {
            self.slots[k].get_or_init(|| teacher_of(&samplers[k]));
        });
    }

    /// The teacher's normalised configuration for latent `z` of sampler `k`, if it has one
    /// (after [`Teachers::prepare`]).
    pub(super) fn at(&self, k: usize, z: DVec2) -> Option<DVec2> {
        self.slots[k]
            .get()
            .and_then(Option::as_ref)
            .map(|t| t.at(z))
    }

    /// Slots built so far, and of them those with a chart.
    pub(super) fn built(&self) -> (usize, usize) {
        let built = self.slots.iter().filter_map(OnceLock::get);
        let (mut n, mut with) = (0, 0);
        for t in built {
            n += 1;
            with += usize::from(t.is_some());
        }
        (n, with)
    }
}

/// The chart teacher of a sampler's scene (`None` where the scene has no chart).
fn teacher_of(s: &SceneSampler) -> Option<Teacher> {
    let chart = Chart::of_mask(&s.mask, None).ok()?;
    Some(Teacher::of_map_with(&chart, TEACHER_RASTER))
}
