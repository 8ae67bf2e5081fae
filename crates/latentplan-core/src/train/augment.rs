//! Augmenting the training set: a sampler for every environment of the data set, then the
//! training environments mirrored about y = 0 ([`TrainConfig::mirror`]) and shifted by small
//! random offsets ([`TrainConfig::shifts`]), appended to the training pool.

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::TrainConfig;
use super::data::SceneSampler;
use crate::dataset::{Dataset, Environment};

/// The largest offset of [`TrainConfig::shifts`], workspace units per axis (two mask cells).
pub const SHIFT_MAX: f64 = 0.25;

/// A sampler for every environment of the data set, and the training pool: `train`, then with
/// `config.mirror` the mirrored training environments and with `config.shifts` their shifted
/// copies, appended after the data set's.
pub(super) fn samplers(
    config: &TrainConfig,
    dataset: &Dataset,
    train: &[usize],
) -> (Vec<SceneSampler>, Vec<usize>) {
    let sampler = |e: &Environment| {
        let pieces = config.largest_component.then_some(config.piece_ratio);
        let s = SceneSampler::with_target(e, config.margin_deg, pieces);
        if config.lambda_clearance > 0.0 {
            s.with_clearance(config.clearance_deg)
        } else {
            s
        }
    };
    let mut samplers: Vec<SceneSampler> = dataset.environments.iter().map(sampler).collect();
    let mut pool = train.to_vec();
    let mut extra = |e: &Environment, samplers: &mut Vec<SceneSampler>| {
        pool.push(samplers.len());
        samplers.push(sampler(e));
    };
    // The training environments with obstacles, then (with `mirror`) their mirrors, in the
    // fold's order.
    let mut bases: Vec<Environment> = train
        .iter()
        .map(|&k| &dataset.environments[k])
        .filter(|e| !e.obstacles.is_empty())
        .cloned()
        .collect();
    if config.mirror {
        let mirrors: Vec<Environment> = bases.iter().map(Environment::mirrored).collect();
        for e in &mirrors {
            extra(e, &mut samplers);
        }
        bases.extend(mirrors);
    }
    if config.shifts > 0 {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ SHIFT_STREAM);
        for e in &bases {
            for _ in 0..config.shifts {
                if let Some(s) = random_shift(e, &mut rng) {
                    extra(&s, &mut samplers);
                }
            }
        }
    }
    (samplers, pool)
}

/// Mixed into the seed for the shifts' random stream, so that it differs from training's.
const SHIFT_STREAM: u64 = 0x5348_4946_5453;

/// `e` shifted by a random offset of up to [`SHIFT_MAX`] per axis, redrawn until the shifted
/// environment obeys the data set's rules (at most 32 draws; `None` if none did).
fn random_shift(e: &Environment, rng: &mut ChaCha8Rng) -> Option<Environment> {
    (0..32).find_map(|_| {
        let d = DVec2::new(
            rng.random_range(-SHIFT_MAX..=SHIFT_MAX),
            rng.random_range(-SHIFT_MAX..=SHIFT_MAX),
        );
        e.shifted(d)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::random_obstacles;

    /// With `mirror`, the pool gains one mirrored copy of each training environment that has
    /// obstacles; the test environments are never mirrored into it.
    #[test]
    fn mirroring_adds_the_training_environments_mirrored() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let dataset = Dataset {
            seed: 0,
            environments: std::iter::once(Environment::new(Vec::new()))
                .chain((0..4).map(|_| Environment::new(random_obstacles(&mut rng))))
                .collect(),
        };
        let train = [0, 1, 3];
        let plain = TrainConfig::new(0);
        let (s, pool) = samplers(&plain, &dataset, &train);
        assert_eq!((s.len(), pool), (5, train.to_vec()));
        let (s, pool) = samplers(&plain.clone().with_mirror(true), &dataset, &train);
        assert_eq!((s.len(), pool), (7, vec![0, 1, 3, 5, 6]));
        assert_eq!(s[5].mask, dataset.environments[1].mirrored().mask);
        assert_eq!(s[6].mask, dataset.environments[3].mirrored().mask);
        // Shifted copies follow: up to two per training environment with obstacles and per
        // mirror, each a valid layout (see the next test for the offsets).
        let shifted = plain.clone().with_mirror(true).with_shifts(2);
        let (s, pool) = samplers(&shifted, &dataset, &train);
        assert!(s.len() > 7 && s.len() <= 7 + 8, "{}", s.len());
        assert_eq!(
            pool,
            (0..s.len())
                .filter(|&i| i != 2 && i != 4)
                .collect::<Vec<_>>()
        );
        for x in &s[7..] {
            assert!(crate::dataset::respects_keep_out(&x.mask));
            assert!(!x.mask.is_empty());
        }
        let (again, again_pool) = samplers(&shifted, &dataset, &train);
        assert_eq!((again.len(), &again_pool), (s.len(), &pool), "seeded");
        assert!(
            s.iter().zip(&again).all(|(a, b)| a.mask == b.mask),
            "seeded"
        );
        let (other, _) = samplers(&shifted.with_seed(7), &dataset, &train);
        assert!(
            s[7..]
                .iter()
                .zip(&other[7..])
                .any(|(a, b)| a.mask != b.mask)
        );
    }

    /// `piece_ratio` reaches the samplers: with 0.5, a scene split into two pieces of similar
    /// size draws free configurations from both; with 1, from the largest only.
    #[test]
    fn the_piece_ratio_keeps_a_second_piece_of_similar_size() {
        use crate::cspace::{CSpace, JointGrid};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        // The first random environment whose second piece has 60–95 % of the largest's points
        // (also after the default 0° margin), both sizeable.
        let (env, grid, mut pieces) =
            std::iter::repeat_with(|| Environment::new(random_obstacles(&mut rng)))
                .take(2_000)
                .map(|e| {
                    let c = CSpace::compute(&e.mask, JointGrid::EVALUATION);
                    (e, c.grid, c.free_components())
                })
                .find(|(_, _, p)| {
                    p.len() >= 2 && p[1].len() >= 1_000 && {
                        let r = p[1].len() as f64 / p[0].len() as f64;
                        (0.6..0.95).contains(&r)
                    }
                })
                .expect("some random environment should split into two similar pieces");
        let second = pieces.swap_remove(1);
        let in_second = |q: glam::DVec2| second.binary_search(&grid.nearest_index(q)).is_ok();
        let dataset = Dataset {
            seed: 0,
            environments: vec![env],
        };
        let reaches_second = |ratio: f64| {
            let config = TrainConfig::new(0)
                .with_largest_component(true)
                .with_piece_ratio(ratio);
            let (s, _) = samplers(&config, &dataset, &[0]);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
            (0..2_000).any(|_| {
                let q = s[0].sample(false, 2.5, &mut rng).expect("free");
                in_second(crate::kinematics::denormalize(q))
            })
        };
        assert!(reaches_second(0.5));
        assert!(!reaches_second(1.0));
    }

    /// A random shift moves every obstacle by one offset of at most `SHIFT_MAX` per axis.
    #[test]
    fn a_random_shift_moves_all_obstacles_by_one_small_offset() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let mut shifts = ChaCha8Rng::seed_from_u64(1);
        let mut moved = 0;
        for _ in 0..20 {
            let e = Environment::new(random_obstacles(&mut rng));
            let Some(x) = random_shift(&e, &mut shifts) else {
                continue;
            };
            moved += 1;
            assert_eq!(x.obstacles.len(), e.obstacles.len());
            let d = x.obstacles[0].bounds().min - e.obstacles[0].bounds().min;
            assert!(d.abs().max_element() <= SHIFT_MAX + 1e-12, "{d}");
            for (a, b) in e.obstacles.iter().zip(&x.obstacles) {
                assert!((b.bounds().min - a.bounds().min - d).length() < 1e-9);
                assert!((b.bounds().max - a.bounds().max - d).length() < 1e-9);
            }
            assert_eq!(x, Environment::new(x.obstacles.clone()), "labelled afresh");
        }
        assert!(moved >= 15, "most environments have a valid shift, {moved}");
    }
}
