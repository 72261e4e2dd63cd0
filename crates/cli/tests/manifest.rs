//! The default build needs no MPI library: the MPI back end is an optional dependency behind
//! the `mpi` feature, which no default feature turns on.

#[test]
fn the_mpi_back_end_is_optional_and_off_by_default() {
    let manifest: toml::Table =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml")).unwrap().parse().unwrap();
    let mpi = &manifest["dependencies"]["mpi"];
    assert_eq!(
        mpi.get("optional").and_then(toml::Value::as_bool),
        Some(true),
        "mpi must be optional: {mpi:?}"
    );
    let features = manifest["features"].as_table().unwrap();
    assert_eq!(features["mpi"].as_array().unwrap(), &[toml::Value::from("dep:mpi")]);
    let default = features.get("default").and_then(toml::Value::as_array).cloned().unwrap_or_default();
    assert!(!default.iter().any(|f| f.as_str() == Some("mpi")), "mpi is on by default: {default:?}");
}
