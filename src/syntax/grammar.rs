//! The grammar: the pest parser of `grammar/mesh.pest`, its [`Rule`]s, and the one list of the
//! language's keywords (a test checks it against the grammar's quoted words).
//!
//! In: `grammar/mesh.pest`. Out: [`MeshParser`], [`Rule`], [`KEYWORDS`], [`STATEMENT_KEYWORDS`].

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/mesh.pest"]
pub(super) struct MeshParser;

/// Every keyword of the language; none of them can be used as a name.
pub const KEYWORDS: &[&str] = &[
    "angle",
    "arc",
    "auto",
    "ccw",
    "center",
    "circle",
    "constrain",
    "corners",
    "curve",
    "cw",
    "default",
    "even",
    "hard",
    "hexable",
    "hole",
    "loop",
    "map",
    "max",
    "min",
    "normal",
    "pave",
    "scheme",
    "size",
    "soft",
    "submap",
    "surface",
    "surfaces",
    "triangle",
    "vertex",
    "via",
    "volume",
];

/// The keywords that start a statement (and where the parser resynchronises after an error).
pub const STATEMENT_KEYWORDS: &[&str] = &[
    "default",
    "vertex",
    "curve",
    "surface",
    "volume",
    "constrain",
];

/// Whether `word` is one of [`KEYWORDS`] (which are sorted, so a binary search finds it).
pub fn is_keyword(word: &str) -> bool {
    KEYWORDS.binary_search(&word).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_keyword_list_is_sorted_and_matches_the_grammar() {
        let mut sorted = KEYWORDS.to_vec();
        sorted.sort_unstable();
        assert_eq!(sorted, KEYWORDS, "KEYWORDS is listed in alphabetical order");
        assert!(KEYWORDS.iter().all(|k| is_keyword(k)));
        for word in ["", "a", "curves", "Curve", "soft_", "mapp", "surfac"] {
            assert!(!is_keyword(word), "{word}");
        }
        let grammar = include_str!("../../grammar/mesh.pest");
        // every quoted word in the grammar (outside comments) is a keyword, but for the
        // exponent's `e`
        let mut in_grammar: Vec<&str> = grammar
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .flat_map(|l| l.split('"').skip(1).step_by(2))
            .filter(|w| w.len() > 1 && w.starts_with(|c: char| c.is_ascii_alphabetic()))
            .collect();
        in_grammar.sort_unstable();
        in_grammar.dedup();
        assert_eq!(in_grammar, KEYWORDS);
        assert!(STATEMENT_KEYWORDS.iter().all(|k| is_keyword(k)));
    }
}
