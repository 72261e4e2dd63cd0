//! Specimen shapes as text, both ways: `--shape rectangle:50mmx100mm` and the `shape` key of
//! a test file in, a shape described in millimetres out.

use crate::format::round_sig;
use crate::units::{self, Kind};
use rockdem_lab::shape::Shape;

/// The forms `--shape` accepts, for error messages.
pub const SHAPE_FORMS: &str =
    "rectangle:WxH, disc:D, tension:WxH[,grip=G] or shear-block:WxH (e.g. rectangle:50mmx100mm)";

/// Parses a `--shape` argument. Lengths go through the units parser, so `50mm`, `5 cm` and
/// `0.05` (metres) are all accepted.
pub fn parse_shape(text: &str) -> Result<Shape, String> {
    let (kind, rest) = text.split_once(':').ok_or_else(|| format!("`{text}`: expected {SHAPE_FORMS}"))?;
    let mut parts = rest.split(',');
    let dims = parts.next().unwrap_or("");
    let mut options = Vec::new();
    for part in parts {
        let (key, value) = part
            .split_once('=')
            .ok_or_else(|| format!("`{part}` in `{text}`: expected an option key=value"))?;
        options.push((key.trim(), value.trim()));
    }
    let length =
        |what: &str, v: &str| units::parse(v, Kind::Length).map_err(|e| format!("{what} in `{text}`: {e}"));
    let two = |dims: &str| -> Result<(f64, f64), String> {
        let (w, h) = dims
            .split_once(['x', 'X', '×'])
            .ok_or_else(|| format!("`{dims}` in `{text}`: expected WIDTHxHEIGHT, e.g. 50mmx100mm"))?;
        Ok((length("width", w)?, length("height", h)?))
    };
    let no_options = |shape: Shape| match options.first() {
        Some((key, _)) => Err(format!("unknown option `{key}` in `{text}`: {kind} takes none")),
        None => Ok(shape),
    };
    let shape = match kind.trim() {
        "rectangle" => {
            let (width, height) = two(dims)?;
            no_options(Shape::Rectangle { width, height })?
        }
        "disc" => no_options(Shape::Disc { diameter: length("diameter", dims)? })?,
        "shear-block" => {
            let (width, height) = two(dims)?;
            no_options(Shape::ShearBlock { width, height })?
        }
        "tension" => {
            let (width, height) = two(dims)?;
            let mut grip = 0.1 * height;
            for (key, value) in &options {
                match *key {
                    "grip" => grip = length("grip", value)?,
                    _ => return Err(format!("unknown option `{key}` in `{text}`: tension takes grip=G")),
                }
            }
            Shape::TensionBar { width, height, grip }
        }
        other => return Err(format!("unknown shape `{other}` in `{text}`: expected {SHAPE_FORMS}")),
    };
    shape.validate().map_err(|e| match e {
        rockdem_engine::EngineError::InvalidParameter { name, value, expected } => {
            format!("{name} {value} m in `{text}`: expected {expected}")
        }
        other => format!("`{text}`: {other}"),
    })?;
    Ok(shape)
}

/// Describes a shape with its dimensions in millimetres.
pub fn describe_shape(shape: &Shape) -> String {
    let mm = |v: f64| format!("{} mm", round_sig(v * 1e3));
    match *shape {
        Shape::Rectangle { width, height } => format!("rectangle {} × {}", mm(width), mm(height)),
        Shape::Disc { diameter } => format!("disc of diameter {}", mm(diameter)),
        Shape::TensionBar { width, height, grip } => {
            format!("tension bar {} × {}, grips {}", mm(width), mm(height), mm(grip))
        }
        Shape::ShearBlock { width, height } => format!("shear block {} × {}", mm(width), mm(height)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
    }

    #[test]
    fn shapes_read_their_dimensions_in_si() {
        match parse_shape("rectangle:50mmx100mm").unwrap() {
            Shape::Rectangle { width, height } => assert!(close(width, 0.05) && close(height, 0.1)),
            s => panic!("{s:?}"),
        }
        match parse_shape("rectangle: 5 cm x 0.1").unwrap() {
            Shape::Rectangle { width, height } => assert!(close(width, 0.05) && close(height, 0.1)),
            s => panic!("{s:?}"),
        }
        match parse_shape("disc:50mm").unwrap() {
            Shape::Disc { diameter } => assert!(close(diameter, 0.05)),
            s => panic!("{s:?}"),
        }
        match parse_shape("tension:50mmx100mm").unwrap() {
            Shape::TensionBar { width, height, grip } => {
                assert!(close(width, 0.05) && close(height, 0.1) && close(grip, 0.01))
            }
            s => panic!("{s:?}"),
        }
        match parse_shape("tension:50mmx100mm,grip=15mm").unwrap() {
            Shape::TensionBar { grip, .. } => assert!(close(grip, 0.015)),
            s => panic!("{s:?}"),
        }
        match parse_shape("shear-block:100mm×50mm").unwrap() {
            Shape::ShearBlock { width, height } => assert!(close(width, 0.1) && close(height, 0.05)),
            s => panic!("{s:?}"),
        }
    }

    #[test]
    fn bad_shapes_say_what_was_expected() {
        let err = |t: &str| parse_shape(t).unwrap_err();
        let e = err("square:50mm");
        assert!(e.contains("unknown shape `square`") && e.contains("rectangle:WxH"), "{e}");
        assert!(err("rectangle50mmx100mm").contains("expected rectangle:WxH"));
        let e = err("rectangle:50mm");
        assert!(e.contains("expected WIDTHxHEIGHT"), "{e}");
        let e = err("rectangle:50kgx100mm");
        assert!(
            e.contains("width") && e.contains("expected a length") && e.contains("`kg` is a mass"),
            "{e}"
        );
        let e = err("disc:-5mm");
        assert!(e.contains("width") && e.contains("expected a length > 0"), "{e}");
        let e = err("tension:50mmx100mm,grip=60mm");
        assert!(e.contains("grip") && e.contains("(0, H/2)"), "{e}");
        let e = err("tension:50mmx100mm,grips=10mm");
        assert!(e.contains("unknown option `grips`"), "{e}");
        let e = err("rectangle:50mmx100mm,grip=10mm");
        assert!(e.contains("unknown option `grip`"), "{e}");
    }
}
