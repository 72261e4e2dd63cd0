//! Materials and specimens as Python objects: a material read from its file, a specimen made
//! by genesis or read from a `.rds` file, with its grains and bonds as numpy arrays.

use crate::errors::IntoPy;
use crate::supervise::supervise;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use rockdem_io::{material_file, shape};
use std::path::PathBuf;

/// A material read from a material file (docs/material-file.md).
#[pyclass(module = "rockdem", frozen)]
pub struct Material {
    pub(crate) inner: rockdem_lab::material::Material,
}

#[pymethods]
impl Material {
    /// The material's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Every micro-parameter, SI, as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.inner)?)
    }

    fn __repr__(&self) -> String {
        format!("<rockdem.Material \"{}\">", self.inner.name)
    }
}

/// Reads a material file, with the command line's checks and messages.
#[pyfunction]
pub fn load_material(path: PathBuf) -> PyResult<Material> {
    Ok(Material { inner: material_file::load(&path).py_err()? })
}

/// A bonded specimen: its grains, bonds, shape and genesis report.
#[pyclass(module = "rockdem", frozen)]
pub struct Specimen {
    pub(crate) inner: rockdem_lab::specimen::Specimen,
}

#[pymethods]
impl Specimen {
    /// Grain centres (m), shape (n, 2).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = &self.inner.world.particles.pos;
        let rows: Vec<Vec<f64>> = p.iter().map(|v| vec![v.x, v.y]).collect();
        Ok(PyArray2::from_vec2(py, &rows)?)
    }

    /// Grain radii (m), shape (n,).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.world.particles.radius.clone().into_pyarray(py)
    }

    /// The grain pairs of the intact bonds, shape (m, 2).
    #[getter]
    fn bonds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let pairs: Vec<Vec<u32>> = self
            .inner
            .world
            .contacts()
            .iter()
            .filter(|c| !c.is_wall() && c.law.is_bonded())
            .map(|c| vec![c.i, c.j])
            .collect();
        if pairs.is_empty() {
            return Ok(PyArray2::zeros(py, [0, 2], false));
        }
        Ok(PyArray2::from_vec2(py, &pairs)?)
    }

    /// The shape, as `--shape` writes it in millimetres.
    #[getter]
    fn shape(&self) -> String {
        shape::describe_shape(&self.inner.shape)
    }

    /// The material it was made of.
    #[getter]
    fn material(&self) -> Material {
        Material { inner: self.inner.material.clone() }
    }

    /// The genesis report (porosity, coordination, bonds, locked-in stress …), as
    /// `genesis-report.json`.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.inner.report)?)
    }

    /// Reads a specimen file (`.rds`), as `load_specimen`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Specimen> {
        load_specimen(path)
    }

    /// Writes the specimen file (`.rds`), atomically.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.inner.write(&path).py_err()
    }

    fn __len__(&self) -> usize {
        self.inner.world.particles.pos.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "<rockdem.Specimen of \"{}\": {}, {} grains, porosity {:.4}, seed {}>",
            self.inner.material.name,
            shape::describe_shape(&self.inner.shape),
            self.inner.report.particles,
            self.inner.report.porosity,
            self.inner.report.seed
        )
    }
}

/// Reads a specimen file (`.rds`).
#[pyfunction]
pub fn load_specimen(path: PathBuf) -> PyResult<Specimen> {
    let inner = rockdem_lab::specimen::Specimen::read(&path)
        .map_err(|e| anyhow::Error::new(e).context(format!("cannot read the specimen {}", path.display())))
        .py_err()?;
    Ok(Specimen { inner })
}

/// Makes a specimen of `material` (a Material or a material file's path) in `shape`
/// (`rectangle:50mmx100mm`, `disc:50mm`, `tension:WxH[,grip=G]`, `shear-block:WxH`).
#[pyfunction]
#[pyo3(signature = (material, shape, seed = 1))]
pub fn genesis(py: Python<'_>, material: &Bound<'_, PyAny>, shape: &str, seed: u64) -> PyResult<Specimen> {
    let material = match material.cast::<Material>() {
        Ok(m) => m.get().inner.clone(),
        Err(_) => material_file::load(&material.extract::<PathBuf>()?).py_err()?,
    };
    let shape = shape::parse_shape(shape).map_err(|e| anyhow::anyhow!("shape {e}")).py_err()?;
    let inner = supervise(py, None, move |_| {
        rockdem_lab::genesis::genesis(&material, shape, seed)
            .map_err(|e| anyhow::Error::new(e).context(format!("genesis of \"{}\" failed", material.name)))
    })?;
    Ok(Specimen { inner })
}
