//! The commands' progress bars on stderr.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over `len` steps (counted as `{pos}/{len}` and then `unit`, e.g. `" environments"`),
/// with `what` in front.
pub fn bar(len: usize, what: &str, unit: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:40}}] {{pos}}/{{len}}{unit} ({{elapsed}})"
        ))
        .expect("the progress template should be valid")
        .progress_chars("=> "),
    );
    bar.set_message(what.to_owned());
    bar
}
