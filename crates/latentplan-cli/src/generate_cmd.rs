//! `latentplan generate`: the generator's output on a latent grid, as CSV
//! `z1,z2,theta1,theta2` (latents at cell centres, z1 outer; angles in degrees, unrounded).

use std::path::Path;

use latentplan_core::latent;
use serde::Serialize;

use crate::{UserError, csv_out, load_scene, weights};

/// `latentplan generate` on the command line.
#[derive(clap::Args, Debug, Clone)]
pub struct GenerateCli {
    /// Scene file (JSON).
    #[arg(long)]
    pub scene: std::path::PathBuf,
    /// Latent grid `N1xN2` (z1 × z2 cells).
    #[arg(long, default_value = "181x146", value_parser = parse_grid)]
    pub grid: (usize, usize),
    /// Generator weights (burnpack) instead of the shipped ones.
    #[arg(long)]
    pub weights: Option<std::path::PathBuf>,
    /// Adapting the map to the scene first.
    #[command(flatten)]
    pub refine: crate::adapt::RefineArgs,
}

impl GenerateCli {
    /// Runs the command.
    pub fn run(&self) -> Result<(), UserError> {
        run(
            &self.scene,
            self.grid,
            self.weights.as_deref(),
            &self.refine,
        )
    }
}

/// The most cells a side of `--grid` may have (2048 × 2048 = 4.2 million latents).
pub const MAX_GRID_SIDE: usize = 2048;

/// Parses `N1xN2`, each in `1..=MAX_GRID_SIDE`.
pub fn parse_grid(s: &str) -> Result<(usize, usize), String> {
    let (a, b) = s
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("expected N1xN2, found `{s}`"))?;
    let n = |t: &str| {
        t.trim()
            .parse::<usize>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| format!("`{t}` is not a positive count"))
            .and_then(|n| {
                if n <= MAX_GRID_SIDE {
                    Ok(n)
                } else {
                    Err(format!("{n} cells is more than {MAX_GRID_SIDE} a side"))
                }
            })
    };
    Ok((n(a)?, n(b)?))
}

pub fn run(
    scene: &Path,
    grid: (usize, usize),
    weights_path: Option<&Path>,
    args: &crate::adapt::RefineArgs,
) -> Result<(), UserError> {
    let scene = load_scene(scene)?;
    let g = weights::load(weights_path)?;
    let query = scene.start.zip(scene.goal);
    let map = crate::adapt::chosen_map(&g, &scene.mask(), query, args)?.map;
    let z = latent::cell_centres(grid.0, grid.1);
    let thetas = map.map(&z);
    let rows = z.iter().zip(&thetas).map(|(z, q)| Line {
        z1: z.x,
        z2: z.y,
        theta1: q.x,
        theta2: q.y,
    });
    crate::emit(&csv_out::text_or_header(rows))
}

/// A line of the listing: a latent and its configuration, as `{}` writes them (unrounded).
#[derive(Default, Serialize)]
struct Line {
    #[serde(serialize_with = "csv_out::display")]
    z1: f64,
    #[serde(serialize_with = "csv_out::display")]
    z2: f64,
    #[serde(serialize_with = "csv_out::display")]
    theta1: f64,
    #[serde(serialize_with = "csv_out::display")]
    theta2: f64,
}

#[cfg(test)]
mod tests {
    use super::parse_grid;

    #[test]
    fn grids_parse() {
        assert_eq!(parse_grid("181x146"), Ok((181, 146)));
        assert_eq!(parse_grid("128X128"), Ok((128, 128)));
        assert!(parse_grid("0x5").is_err());
        assert!(parse_grid("12").is_err());
        assert_eq!(parse_grid("2048x1"), Ok((2048, 1)));
        let e = parse_grid("100000x100000").expect_err("too large");
        assert!(e.contains("more than 2048"), "{e}");
    }
}
