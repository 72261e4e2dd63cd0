//! The progress line of a running test: phase, step, controlling stress, cracks and an ETA
//! when the stage knows how far it has got. Silent with `--quiet` or when stderr is not a
//! terminal, so logs and CI output stay clean.

use indicatif::{ProgressBar, ProgressStyle};
use rockdem_lab::machines::outcome::Progress;
use std::io::IsTerminal;

/// A progress display, or nothing.
pub struct Display {
    bar: Option<ProgressBar>,
}

const SCALE: u64 = 1000;

impl Display {
    /// A display on stderr unless `quiet` or stderr is not a terminal.
    pub fn new(quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Display { bar: None };
        }
        let bar = ProgressBar::new(SCALE);
        let style = ProgressStyle::with_template("{bar:30} {percent:>3}% eta {eta:>4} {msg}")
            .expect("static template")
            .progress_chars("=> ");
        bar.set_style(style);
        Display { bar: Some(bar) }
    }

    /// Shows one report.
    pub fn update(&self, p: &Progress) {
        let Some(bar) = &self.bar else { return };
        bar.set_message(format!(
            "{:<8} step {:>8}  stress {:>8.3} MPa  cracks {:>6}",
            p.phase,
            p.step,
            p.stress / 1e6,
            p.cracks.len()
        ));
        if let Some(f) = p.fraction {
            bar.set_position((f.clamp(0.0, 1.0) * SCALE as f64) as u64);
        }
    }

    /// Removes the line.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
