//! Specimen shapes: the vessel each is packed in and which grains carving keeps. Specimens
//! are centred on the origin, with y the axial (loading) direction.

use glam::DVec2;
use rockdem_engine::EngineError;
use rockdem_engine::measure::Region;

/// The shape of a specimen.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Shape {
    /// A W × H rectangle (UCS, biaxial).
    Rectangle {
        /// Width W (m).
        width: f64,
        /// Height H (m).
        height: f64,
    },
    /// A disc of diameter D (Brazilian), carved from a D × D vessel (fistPkg DiamCompTest).
    Disc {
        /// Diameter D (m).
        diameter: f64,
    },
    /// A W × H rectangle whose grains within `grip` of the top and bottom form the grips
    /// (direct tension; fistPkg `tt_gripThick`, default 0.1 H).
    TensionBar {
        /// Width W (m).
        width: f64,
        /// Height H (m).
        height: f64,
        /// Grip depth t_g (m).
        grip: f64,
    },
    /// A W × H block split at mid-height (y = 0) into the lower and upper halves of a shear
    /// box (direct shear).
    ShearBlock {
        /// Width W (m), along the shear direction.
        width: f64,
        /// Height H (m).
        height: f64,
    },
}

/// Which part of a specimen a grain belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Zone {
    /// The body of the specimen.
    Body = 0,
    /// Bottom grip (direct tension).
    BottomGrip = 1,
    /// Top grip (direct tension).
    TopGrip = 2,
    /// Below the split plane (direct shear).
    Lower = 3,
    /// Above the split plane (direct shear).
    Upper = 4,
}

impl Shape {
    /// Width and height of the packing vessel (m).
    pub fn vessel(&self) -> DVec2 {
        match *self {
            Shape::Rectangle { width, height }
            | Shape::TensionBar { width, height, .. }
            | Shape::ShearBlock { width, height } => DVec2::new(width, height),
            Shape::Disc { diameter } => DVec2::splat(diameter),
        }
    }

    /// The smallest dimension across the specimen (m), for the resolution min(W, H)/D_avg.
    pub fn across(&self) -> f64 {
        let v = self.vessel();
        v.x.min(v.y)
    }

    /// Whether carving keeps a grain centred at `x`: fistPkg keeps grains whose centres lie
    /// inside the shape. Only a disc is carved; a straight-faced shape is its packed vessel,
    /// whose walls made its faces flat (see [`crate::genesis::pack`]), and keeps every grain.
    pub fn keeps(&self, x: DVec2) -> bool {
        match *self {
            Shape::Disc { diameter } => x.length() <= 0.5 * diameter,
            _ => true,
        }
    }

    /// The measurement region covering the shape.
    pub fn region(&self) -> Region {
        match *self {
            Shape::Disc { diameter } => Region::Circle { centre: DVec2::ZERO, radius: 0.5 * diameter },
            _ => {
                let half = 0.5 * self.vessel();
                Region::Rect { min: -half, max: half }
            }
        }
    }

    /// The zone of a grain centred at `x`.
    pub fn zone(&self, x: DVec2) -> Zone {
        match *self {
            Shape::TensionBar { height, grip, .. } if x.y <= -0.5 * height + grip => Zone::BottomGrip,
            Shape::TensionBar { height, grip, .. } if x.y >= 0.5 * height - grip => Zone::TopGrip,
            Shape::ShearBlock { .. } if x.y < 0.0 => Zone::Lower,
            Shape::ShearBlock { .. } => Zone::Upper,
            _ => Zone::Body,
        }
    }

    /// Checks the dimensions.
    pub fn validate(&self) -> Result<(), EngineError> {
        let dim = |name, value: f64| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(EngineError::InvalidParameter { name, value, expected: "a length > 0" })
            }
        };
        let v = self.vessel();
        dim("width", v.x)?;
        dim("height", v.y)?;
        if let Shape::TensionBar { height, grip, .. } = *self
            && !(grip > 0.0 && grip < 0.5 * height)
        {
            return Err(EngineError::InvalidParameter {
                name: "grip",
                value: grip,
                expected: "a grip depth in (0, H/2)",
            });
        }
        Ok(())
    }
}
