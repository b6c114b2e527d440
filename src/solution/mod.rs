//! What every consumer of a solved model reads: the sides of each surface with their sums
//! ([`sides`]), a submapped surface cut into mapped patches ([`submap`]), the preview grids
//! gmsh will mesh and their quality ([`preview`]), and whether those grids fold ([`folds`]). The writers (`emit`), the language server and `auto`'s
//! revisits read this layer; it reads only the stages below it.
//!
//! In: the model, its corners and an assignment. Out: sides, submap patches, grids, qualities,
//! fold warnings.
//!
//! | file | what |
//! |---|---|
//! | `sides.rs` | corners on vertices or mesh nodes, sides as pieces of curves, submap sides |
//! | `submap.rs` | a submap's (i, j) layout, its cuts from the reflex vertices, the rectangles they leave |
//! | `preview.rs` | the transfinite patches and grids of mapped, triangle and submapped surfaces; quality |
//! | `folds.rs` | the worst cell angle gmsh's mesh will have; W0601 |

pub mod folds;
pub mod preview;
pub mod sides;
pub mod submap;

pub use sides::{
    layout_of_surface, layouts, submap_sides, submap_vertex_types, surface_sides, CornerAt, Piece,
    SideOut, SubmapSide,
};

/// A goal for people: at most three decimals, no trailing zeros (`8`, `7.5`, `5.657`).
pub fn number(value: f64) -> String {
    let s = format!("{value:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}
