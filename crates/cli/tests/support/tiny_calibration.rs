//! The tiny calibration of the end-to-end tests (two parameters, tiny specimens), run by
//! `rockdem calibrate` locally and under MPI.

use std::path::{Path, PathBuf};

/// A calibration of two parameters on tiny specimens, cheap enough for the test suite.
#[allow(dead_code)]
pub fn tiny(dir: &Path) -> PathBuf {
    std::fs::copy(super::paths::examples().join("materials/synthetic-rock.toml"), dir.join("rock.toml"))
        .unwrap();
    let file = dir.join("tiny.toml");
    std::fs::write(
        &file,
        "material = \"rock.toml\"\nseeds = [1, 2]\n[budget]\nevaluations = 6\n[stages]\niterations = 1\n\
         [parameters]\n\"flat_joint.tensile_strength\" = [\"1 MPa\", \"12 MPa\"]\n\
         \"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]\n\
         [targets]\nucs = \"6 MPa\"\nbrazilian_strength = \"1 MPa\"\n\
         [specimens]\ncompression = \"rectangle:8mmx16mm\"\nbrazilian = \"disc:10mm\"\n\
         [loading.compression]\nstrain_rate = \"2 /s\"\npost_peak = 0.9\nseating_max_steps = 2000\n",
    )
    .unwrap();
    file
}
