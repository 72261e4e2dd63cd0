//! The tiny two-seed study of the end-to-end tests, run by `rockdem study` locally and under
//! MPI.

use std::path::{Path, PathBuf};

/// The test files and laboratory data of the tiny study, written into `dir`; returns the
/// study file. `extra` is appended to the study file.
#[allow(dead_code)]
pub fn tiny_study(dir: &Path, extra: &str) -> PathBuf {
    let material = super::paths::examples()
        .join("materials/synthetic-rock.toml")
        .display()
        .to_string()
        .replace('\\', "/");
    let write = |name: &str, body: &str| {
        std::fs::write(dir.join(name), format!("material = \"{material}\"\n{body}")).unwrap()
    };
    write(
        "ucs.toml",
        "test = \"ucs\"\nshape = \"rectangle:10mmx20mm\"\n[loading]\nstrain_rate = \"2 /s\"\n[record]\nevery = 20\n[ae]\n",
    );
    write("brazilian.toml", "test = \"brazilian\"\nshape = \"disc:12mm\"\n[record]\nevery = 10\n");
    write(
        "biaxial.toml",
        "test = \"biaxial\"\nshape = \"rectangle:10mmx20mm\"\n[loading]\nconfinement = [\"0 MPa\"]\nstrain_rate = \"2 /s\"\n\
         post_peak = 0.9\n[record]\nevery = 20\n",
    );
    write(
        "shear.toml",
        "test = \"direct_shear\"\nshape = \"shear-block:20mmx10mm\"\n[loading]\nnormal_stress = \"0.51 MPa\"\n\
         max_shear_displacement = \"0.1 mm\"\nramp_steps = 200\nseating_ratio = 1e-3\nseating_max_steps = 3000\n\
         [record]\nevery = 20\n[ae]\n",
    );
    std::fs::copy(
        super::paths::examples().join("data/synthetic-rock/properties.csv"),
        dir.join("properties.csv"),
    )
    .unwrap();
    std::fs::write(dir.join("triaxial.csv"), "sigma3 [MPa],sigma1 [MPa]\n0,12.4\n1,20.85\n").unwrap();
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        format!(
            "material = \"{material}\"\nseeds = [1, 2]\n[laboratory]\nproperties = \"properties.csv\"\n\
             triaxial = {{ file = \"triaxial.csv\", sigma3 = \"sigma3\", sigma1 = \"sigma1\" }}\n\
             [tests]\nucs = \"ucs.toml\"\nbrazilian = \"brazilian.toml\"\nbiaxial = \"biaxial.toml\"\n\
             direct_shear = \"shear.toml\"\n{extra}"
        ),
    )
    .unwrap();
    study
}
