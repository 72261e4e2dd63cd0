//! The machine's extent as the model's domain: a grain that flies out of it touching
//! nothing (squeezed out of a shear box, spalled off a specimen) is stopped where it is, so
//! that its flight neither rebuilds the contact list every half skin nor stays in the
//! kinetic energy; the summary counts it (`escaped_grains`).

use rockdem_engine::{Domain, EngineError, World};

/// Sets the domain to the box around the specimen's grains and the machine's walls as they
/// stand, widened by the largest radius, so that a grain counts as out only once it is
/// wholly beyond everything the machine holds.
pub(crate) fn enclose(w: &mut World) -> Result<(), EngineError> {
    let domain = Domain::around(&w.particles, &w.walls, w.particles.max_radius());
    w.set_domain(domain)
}
