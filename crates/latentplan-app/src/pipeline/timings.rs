//! What each stage of the pipeline cost, for the metrics panel and the `LP_TIMING` line.

/// Costs of the last run of each stage, in milliseconds.
#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    /// Everything a new mask costs before mapping: the condition folded into the shipped
    /// generator, the checker, the exact C-space and its free pieces.
    pub cspace: f64,
    /// Of which the condition folded into the shipped generator.
    pub condition: f64,
    /// Of which the free pieces.
    pub pieces: f64,
    /// Generator on the latent grid.
    pub inference: f64,
    /// Latents in that run.
    pub inference_count: usize,
    /// Whether the background mapped the grid (`inference` is then only the UI thread's part).
    pub inference_in_background: bool,
    /// The exact check of each of those latents' configurations.
    pub node_checks: f64,
    /// Planning: endpoint checks, inversion, search and validation.
    pub plan: f64,
    /// The search alone.
    pub search: f64,
    /// Exact validation of the path.
    pub validate: f64,
    /// Metrics (inference of 26,426 samples and scoring).
    pub metrics: f64,
    /// The whole update of the last frame in which the mask changed.
    pub mask_update: f64,
    /// The whole update of the last frame that did any work.
    pub last_update: f64,
    /// Grid size in use when the path was planned.
    pub plan_grid: usize,
    /// Adaptation steps in the last frame that ran any, and their time.
    pub adapt_steps: usize,
    /// Their time (ms).
    pub adapt: f64,
    /// Scoring the shipped and the adapted map at the end of adaptation (ms).
    pub choose: f64,
    /// Building the exact chart (ms), the last time it was built.
    pub chart: f64,
}
