//! A random, structurally valid `.mesh` model from a stream of choices, shared by the property
//! tests (`tests/properties.rs`, choices from proptest) and the `solve` fuzz target
//! (`fuzz/fuzz_targets/solve.rs`, choices from the fuzzer's bytes).
//!
//! In: `choose(n)`, which returns a number in `0..n` (any, when the source runs dry: 0).
//! Out: the text of a model that parses and resolves without errors: an R × C grid of unit
//! cells (some horizontal sides split at a midpoint vertex), each cell a surface with a random
//! scheme, each curve soft, hard or bounded, and a few `constrain` rows between curves. Whether
//! corners and intervals exist is left to chance: that is what the callers test.

use std::fmt::Write;

pub fn random_model(choose: &mut dyn FnMut(u32) -> u32) -> String {
    let rows = 1 + choose(3) as usize;
    let cols = 1 + choose(3) as usize;
    let mut t = String::new();
    if choose(4) == 0 {
        let _ = writeln!(t, "default size 0.{}", 2 + choose(7));
    }
    for i in 0..=cols {
        for j in 0..=rows {
            let _ = writeln!(t, "vertex v{i}_{j} ({i}, {j})");
        }
    }
    let mut curves: Vec<String> = Vec::new();
    let attributes = |choose: &mut dyn FnMut(u32) -> u32| -> String {
        match choose(8) {
            0 => format!(" hard {}", 1 + choose(8)),
            1 => format!(
                " soft {}.{} min {}",
                1 + choose(9),
                choose(10),
                1 + choose(3)
            ),
            2 => format!(" soft {} max {}", 1 + choose(9), 6 + choose(6)),
            3 => format!(" soft {} even", 1 + choose(9)),
            4 => format!(" size 0.{}", 1 + choose(9)),
            5 => String::new(),
            _ => format!(" soft {}.{}", 1 + choose(9), choose(10)),
        }
    };
    // Horizontal sides; a split one is two curves through a midpoint vertex.
    let mut horizontal: Vec<Vec<String>> = Vec::new();
    for i in 0..cols {
        for j in 0..=rows {
            let name = format!("h{i}_{j}");
            if choose(6) == 0 {
                let _ = writeln!(t, "vertex m{i}_{j} ({}.5, {j})", i);
                let a = attributes(choose);
                let b = attributes(choose);
                let _ = writeln!(t, "curve {name}a v{i}_{j} -> m{i}_{j}{a}");
                let _ = writeln!(t, "curve {name}b m{i}_{j} -> v{}_{j}{b}", i + 1);
                curves.push(format!("{name}a"));
                curves.push(format!("{name}b"));
                horizontal.push(vec![format!("{name}a"), format!("{name}b")]);
            } else {
                let a = attributes(choose);
                let _ = writeln!(t, "curve {name} v{i}_{j} -> v{}_{j}{a}", i + 1);
                curves.push(name.clone());
                horizontal.push(vec![name]);
            }
        }
    }
    for i in 0..=cols {
        for j in 0..rows {
            let a = attributes(choose);
            let _ = writeln!(t, "curve w{i}_{j} v{i}_{j} -> v{i}_{}{a}", j + 1);
            curves.push(format!("w{i}_{j}"));
        }
    }
    let side = |i: usize, j: usize| &horizontal[i * (rows + 1) + j];
    for i in 0..cols {
        for j in 0..rows {
            let scheme = ["map", "submap", "pave", "auto", "map"][choose(5) as usize];
            // Counter-clockwise: bottom left to right, right side up, top right to left, left down.
            let mut refs: Vec<String> = side(i, j).clone();
            refs.push(format!("w{}_{j}", i + 1));
            refs.extend(side(i, j + 1).iter().rev().map(|c| format!("-{c}")));
            refs.push(format!("-w{i}_{j}"));
            let mut items = format!("loop {}", refs.join(" "));
            if scheme == "map" && choose(4) == 0 {
                let _ = write!(
                    items,
                    " corners v{i}_{j} v{}_{j} v{}_{} v{i}_{}",
                    i + 1,
                    i + 1,
                    j + 1,
                    j + 1
                );
            }
            let _ = writeln!(t, "surface s{i}_{j} {scheme} {{ {items} }}");
        }
    }
    for _ in 0..choose(3) {
        // Two different curves (a row over one curve alone may cancel out, an input error).
        let n = curves.len();
        let first = choose(n as u32) as usize;
        let a = &curves[first];
        let b = &curves[(first + 1 + choose(n as u32 - 1) as usize) % n];
        let _ = match choose(4) {
            0 => writeln!(t, "constrain {a} = {b}"),
            1 => writeln!(t, "constrain {a} + {b} >= {}", 2 + choose(10)),
            2 => writeln!(t, "constrain 2 {a} <= {b} + {}", choose(6)),
            _ => writeln!(t, "constrain {a} + {b} even"),
        };
    }
    t
}
