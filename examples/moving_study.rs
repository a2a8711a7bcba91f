//! Prints the cost and the report sections of the paper's stage "fig 19:
//! the moving wheel on a real track" (a measurement, no assertion). Run
//! with `cargo run --release --example moving_study`.

use std::time::Instant;

use corrugation::paper::{PaperRun, PaperSettings, moving_figures};

fn main() -> corrugation::Result<()> {
    let t = Instant::now();
    let mut run = PaperRun::default();
    moving_figures::stage(&PaperSettings::default(), &mut run)?;
    let total = t.elapsed();
    for (title, body) in &run.sections {
        println!("## {title}\n\n{body}");
    }
    for (k, v) in &run.settings {
        println!("{k}: {v}");
    }
    println!("stage: {total:.3?} ({} figures)", run.figures.len());
    Ok(())
}
