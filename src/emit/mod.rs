//! Emitters: what `meshc solve` prints and exports; writers only.
//!
//! In: the model, its corners and an [`Assignment`](crate::intervals::Assignment), with what
//! [`solution`](crate::solution) derives from them. Out: the solve JSON of `docs/language.md`
//! ([`json`]), a text report ([`text`]) or a picture ([`render`]). They walk the same
//! [`surface_sides`](crate::solution::surface_sides) so the side sums they print always agree, and both state Theorem 1 per
//! volume from the same [`volumes::statements`]. The exports for other tools:
//! the interval problem as a MILP ([`formulation`], rendered by [`lp`] and [`mps`]) and the
//! gmsh geometry ([`geo`]).

pub mod formulation;
pub mod geo;
pub mod json;
pub mod lp;
pub mod mps;
pub mod render;
pub mod text;
pub mod volumes;

#[cfg(test)]
pub(crate) mod tests {
    /// The text of `examples/NAME.mesh`, for the exports' unit tests.
    pub(crate) fn example(name: &str) -> String {
        std::fs::read_to_string(format!(
            "{}/examples/{name}.mesh",
            env!("CARGO_MANIFEST_DIR")
        ))
        .expect("example readable")
    }
}
