//! `rockdem genesis`: a material file and a shape in, a bonded specimen file and its genesis
//! report out.
//!
//! Genesis can take minutes, so everything that can be checked up front (the material file,
//! the shape, the output directories) is checked before it starts.

use anyhow::{Context, bail};
use clap::Args;
use rockdem_io::material_file;
use rockdem_io::shape::{describe_shape, parse_shape};
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::material::Material;
use rockdem_lab::shape::Shape;
use rockdem_lab::specimen::GenesisReport;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of `rockdem genesis`.
#[derive(Args, Debug)]
pub struct GenesisArgs {
    /// Material file (TOML with units; see docs/material-file.md).
    pub material: PathBuf,
    /// Specimen shape: rectangle:WxH, disc:D, tension:WxH[,grip=G] (grip default H/10) or
    /// shear-block:WxH, lengths with units (e.g. rectangle:50mmx100mm); a bare number is metres.
    #[arg(long, value_parser = parse_shape)]
    pub shape: Shape,
    /// Specimen file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the grain cloud and of the bond assignment.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Where to write the genesis report as JSON (default: `<out>.report.json`).
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Do not print the report table (warnings are still printed).
    #[arg(long)]
    pub quiet: bool,
}

/// The default report path: the specimen's path with `.report.json` appended, so the two
/// files sort together.
pub fn default_report_path(out: &Path) -> PathBuf {
    let mut name = out.as_os_str().to_owned();
    name.push(".report.json");
    PathBuf::from(name)
}

/// Runs genesis and writes the specimen and its report.
pub fn run(args: &GenesisArgs) -> anyhow::Result<()> {
    let material = material_file::load(&args.material)?;
    let report_path = args.report.clone().unwrap_or_else(|| default_report_path(&args.out));
    for path in [&args.out, &report_path] {
        let dir = parent_dir(path);
        if !dir.is_dir() {
            bail!("{}: the directory {} does not exist", path.display(), dir.display());
        }
    }
    let threads = args.threads.unwrap_or_else(rayon::current_num_threads);
    if threads == 0 {
        bail!("--threads 0: expected at least 1 thread");
    }
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("starting the thread pool")?;
    let specimen = pool
        .install(|| rockdem_lab::genesis::genesis(&material, args.shape, args.seed))
        .with_context(|| format!("genesis of {} failed", args.material.display()))?;
    specimen.write(&args.out).with_context(|| format!("writing the specimen {}", args.out.display()))?;
    let json = serde_json::to_vec_pretty(&specimen.report)?;
    write_atomic(&report_path, &json)
        .with_context(|| format!("writing the genesis report {}", report_path.display()))?;
    if !args.quiet {
        eprint!("{}", format_report(&specimen.report, &material, &args.shape));
        eprintln!("specimen: {}\nreport:   {}", args.out.display(), report_path.display());
    }
    for w in &specimen.report.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The genesis report as a table for the terminal. Warnings are not in it: they are printed
/// as `warning: …` lines, even with `--quiet`.
pub fn format_report(r: &GenesisReport, material: &Material, shape: &Shape) -> String {
    let mut s = String::new();
    // `+ 0.0` turns -0 into 0, so a stress-free specimen does not print "-0.0000".
    let mpa = |v: f64| v * 1e-6 + 0.0;
    let _ = writeln!(s, "genesis of \"{}\": {}, seed {}", material.name, describe_shape(shape), r.seed);
    let row = |s: &mut String, label: &str, value: String| {
        let _ = writeln!(s, "  {label:<22}{value}");
    };
    row(&mut s, "particles", format!("{} (cloud {})", r.particles, r.cloud_particles));
    row(&mut s, "resolution", format!("{:.1} grains across", r.resolution));
    row(
        &mut s,
        "porosity",
        format!("{:.4} (packed {:.4}, cloud {:.4})", r.porosity, r.packed_porosity, r.cloud_porosity),
    );
    row(
        &mut s,
        "coordination number",
        format!("{:.3} (bonded: {:.3})", r.coordination_number, r.bond_coordination_number),
    );
    let b = &r.bonds;
    row(
        &mut s,
        "bonds",
        format!("{} installed: {} bonded, {} gapped, {} slit", b.installed, b.bonded, b.gapped, b.slit),
    );
    let [sxx, syy, sxy] = r.locked_in_stress;
    row(
        &mut s,
        "locked-in stress",
        format!("σxx {:.4} MPa, σyy {:.4} MPa, σxy {:.4} MPa", mpa(sxx), mpa(syy), mpa(sxy)),
    );
    row(
        &mut s,
        "packing pressure",
        format!("{:.4} MPa after {} scaling iterations", mpa(r.pressure), r.scaling_iterations),
    );
    row(&mut s, "grain density", format!("{:.1} kg/m^3", r.grain_density));
    row(&mut s, "unbalanced ratio", format!("{:.2e}", r.ratio));
    row(&mut s, "steps", r.steps.to_string());
    let _ = writeln!(s, "  radius histogram (mm)");
    let most = r.radius_histogram.iter().map(|b| b.count).max().unwrap_or(0).max(1);
    for bin in &r.radius_histogram {
        let bar = "#".repeat((bin.count * 40).div_ceil(most));
        let _ = writeln!(s, "    {:>8.4} – {:<8.4}{:>8}  {bar}", bin.lo * 1e3, bin.hi * 1e3, bin.count);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use rockdem_lab::bonding::BondCount;
    use rockdem_lab::specimen::RadiusBin;

    #[test]
    fn the_report_path_sits_next_to_the_specimen() {
        assert_eq!(default_report_path(Path::new("out/s.rds")), PathBuf::from("out/s.rds.report.json"));
    }

    #[test]
    fn the_report_table_shows_the_figures() {
        let text = include_str!("../../../examples/materials/synthetic-rock.toml");
        let material = material_file::parse(text, "synthetic-rock.toml", "x").unwrap();
        let report = GenesisReport {
            seed: 7,
            particles: 1234,
            cloud_particles: 1300,
            cloud_porosity: 0.08,
            packed_porosity: 0.151,
            porosity: 0.152,
            pressure: 1.0e6,
            scaling_iterations: 12,
            coordination_number: 3.9,
            bond_coordination_number: 3.7,
            bonds: BondCount { installed: 100, bonded: 98, gapped: 0, slit: 2 },
            locked_in_stress: [-1.0e4, -2.0e4, 5.0e2],
            ratio: 5e-3,
            steps: 123_456,
            grain_density: 1300.0,
            resolution: 50.0,
            radius_histogram: vec![
                RadiusBin { lo: 4e-4, hi: 5e-4, count: 10 },
                RadiusBin { lo: 5e-4, hi: 6e-4, count: 20 },
            ],
            warnings: vec![],
        };
        let shape = Shape::Rectangle { width: 0.05, height: 0.1 };
        let table = format_report(&report, &material, &shape);
        for want in
            ["rectangle 50 mm × 100 mm", "seed 7", "1234 (cloud 1300)", "98 bonded", "2 slit", "0.1520"]
        {
            assert!(table.contains(want), "{want} missing from\n{table}");
        }
        assert!(table.contains(&format!("{}  {}", 20, "#".repeat(40))), "{table}");
    }
}
