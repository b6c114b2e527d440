//! Name tables, one per kind of item, and the "unknown name" diagnostic.
//!
//! In: definitions (name and span) in file order, then references. Out: the id a reference
//! binds to, or an E0202 diagnostic that suggests a close name of the same kind ("did you
//! mean"), says when the name belongs to another kind, and shows how to define it.

use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::Span;
use crate::syntax::ast::Ident;
use std::collections::HashMap;

/// Names are hashed with foldhash: lookups dominate resolution of large models, and a fixed
/// seed keeps runs identical (iteration order never reaches the output anyway). Buckets are
/// kept small (a borrowed `&str` and a `u32`), since a large model's lookups are bound by
/// cache misses.
type NameMap<'a> = HashMap<&'a str, u32, foldhash::fast::FixedState>;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Vertex,
    Curve,
    Surface,
    Volume,
}

impl Kind {
    pub fn word(self) -> &'static str {
        match self {
            Kind::Vertex => "vertex",
            Kind::Curve => "curve",
            Kind::Surface => "surface",
            Kind::Volume => "volume",
        }
    }

    /// An example definition of `name`, for help lines.
    pub fn definition_example(self, name: &str) -> String {
        match self {
            Kind::Vertex => format!("`vertex {name} (x, y)`"),
            Kind::Curve => format!("`curve {name} FROM -> TO`"),
            Kind::Surface => format!("`surface {name} {{ loop CURVES }}`"),
            Kind::Volume => format!("`volume {name} {{ surfaces SURFACES }}`"),
        }
    }
}

/// The names of one kind: name → index in definition order, and each definition's span.
/// Names borrow the AST's strings; generated names (cutting curves) are owned, in a second map.
#[derive(Debug)]
pub struct Names<'a> {
    kind: Kind,
    map: NameMap<'a>,
    generated: HashMap<String, u32>,
    spans: Vec<Span>,
}

impl<'a> Names<'a> {
    pub fn with_capacity(kind: Kind, capacity: usize) -> Names<'a> {
        Names {
            kind,
            map: NameMap::with_capacity_and_hasher(capacity, Default::default()),
            generated: HashMap::new(),
            spans: Vec::with_capacity(capacity),
        }
    }

    /// Forget every name and free the tables (once nothing is looked up any more).
    pub fn release(&mut self) {
        *self = Names::with_capacity(self.kind, 0);
    }

    /// Bind `ident` to the next index, or report E0201 (labelling both) if it is taken.
    /// Returns the new index.
    pub fn define(&mut self, ident: &'a Ident) -> Result<usize, Box<Diagnostic>> {
        if let Some(&i) = self.generated.get(ident.name.as_str()) {
            return Err(self.duplicate(&ident.name, ident.span, self.spans[i as usize]));
        }
        // One probe of the table, not a lookup and then an insert: 200,000 names show.
        let next = self.spans.len() as u32;
        match self.map.entry(&ident.name) {
            std::collections::hash_map::Entry::Occupied(taken) => {
                let first = self.spans[*taken.get() as usize];
                Err(self.duplicate(&ident.name, ident.span, first))
            }
            std::collections::hash_map::Entry::Vacant(free) => {
                free.insert(next);
                self.spans.push(ident.span);
                Ok(next as usize)
            }
        }
    }

    /// [`Names::define`] for a name that is not in the AST (a generated curve).
    pub fn define_owned(&mut self, name: String, span: Span) -> Result<usize, Box<Diagnostic>> {
        self.check_free(&name, span)?;
        self.generated.insert(name, self.spans.len() as u32);
        self.spans.push(span);
        Ok(self.spans.len() - 1)
    }

    fn check_free(&self, name: &str, span: Span) -> Result<(), Box<Diagnostic>> {
        match self.span(name) {
            Some(first) => Err(self.duplicate(name, span, first)),
            None => Ok(()),
        }
    }

    /// E0201 for `name`, defined again at `span`, first at `first`.
    fn duplicate(&self, name: &str, span: Span, first: Span) -> Box<Diagnostic> {
        let word = self.kind.word();
        Box::new(
            Diagnostic::at(
                Code::E0201,
                format!("{word} `{name}` is defined twice"),
                span,
                format!("second definition of `{name}`"),
            )
            .with_secondary(first, "first defined here")
            .with_help(format!(
                "rename one of them; each {word} needs its own name"
            )),
        )
    }

    pub fn get(&self, name: &str) -> Option<usize> {
        match self.map.get(name) {
            Some(&i) => Some(i as usize),
            None if self.generated.is_empty() => None,
            None => self.generated.get(name).map(|&i| i as usize),
        }
    }

    pub fn span(&self, name: &str) -> Option<Span> {
        self.get(name).map(|i| self.spans[i])
    }

    /// The closest defined name, if it is close enough to be a likely typo (optimal string
    /// alignment distance at most a third of the longer name; ties go to the first defined).
    pub fn suggest(&self, name: &str) -> Option<&str> {
        let len = name.chars().count();
        let mut best: Option<(usize, u32, &str)> = None;
        let all = self
            .map
            .iter()
            .map(|(n, &i)| (*n, i))
            .chain(self.generated.iter().map(|(n, &i)| (n.as_str(), i)));
        for (candidate, index) in all {
            let clen = candidate.chars().count();
            let limit = len.max(clen) / 3;
            if limit == 0 || len.abs_diff(clen) > limit {
                continue;
            }
            let d = strsim::osa_distance(name, candidate);
            if d <= limit && best.is_none_or(|b| (d, index) < (b.0, b.1)) {
                best = Some((d, index, candidate));
            }
        }
        best.map(|(_, _, n)| n)
    }
}

/// How many unknown names get a spelling suggestion per run: each one scans every name of its
/// kind, so the cap keeps a file full of bad references from taking quadratic time.
pub const SUGGESTION_LIMIT: usize = 20;

/// E0202 for a reference to an undefined `kind`. `others` are the tables of the other kinds
/// (to say "`a` is a vertex, not a curve"); `suggest` turns the spelling suggestion on.
pub fn unknown(
    kind: Kind,
    table: &Names<'_>,
    others: &[&Names<'_>],
    ident: &Ident,
    suggest: bool,
) -> Diagnostic {
    let word = kind.word();
    let name = &ident.name;
    let mut d;
    let mut help = format!("define it with {}", kind.definition_example(name));
    if let Some(other) = others.iter().find(|t| t.get(name).is_some()) {
        help = format!(
            "name a {word} here, or define one with {}",
            kind.definition_example(name)
        );
        d = Diagnostic::at(
            Code::E0202,
            format!("unknown {word} `{name}`"),
            ident.span,
            format!("`{name}` is a {}, not a {word}", other.kind.word()),
        );
        if let Some(span) = other.span(name) {
            d = d.with_secondary(
                span,
                format!("{} `{name}` is defined here", other.kind.word()),
            );
        }
    } else if let Some(close) = suggest.then(|| table.suggest(name)).flatten() {
        d = Diagnostic::at(
            Code::E0202,
            format!("unknown {word} `{name}`"),
            ident.span,
            format!("did you mean `{close}`?"),
        );
        if let Some(span) = table.span(close) {
            d = d.with_secondary(span, format!("{word} `{close}` is defined here"));
        }
    } else {
        d = Diagnostic::at(
            Code::E0202,
            format!("unknown {word} `{name}`"),
            ident.span,
            format!("no {word} is named `{name}`"),
        );
    }
    d.with_help(help)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn def(t: &mut Names<'_>, name: &str, at: usize) -> Result<usize, Box<Diagnostic>> {
        t.define_owned(name.to_string(), Span::new(at, at + name.len()))
    }

    fn ident(name: &str, at: usize) -> Ident {
        Ident {
            name: name.into(),
            span: Span::new(at, at + name.len()),
        }
    }

    #[test]
    fn duplicate_labels_both_definitions() {
        let mut t = Names::with_capacity(Kind::Curve, 0);
        assert_eq!(def(&mut t, "top", 10), Ok(0));
        let d = def(&mut t, "top", 40).unwrap_err();
        assert_eq!(d.code, Code::E0201);
        assert_eq!(d.message, "curve `top` is defined twice");
        assert_eq!(d.primary.span, Span::new(40, 43));
        assert_eq!(d.secondary[0].span, Span::new(10, 13));
        assert_eq!(
            d.secondary[0].message.as_deref(),
            Some("first defined here")
        );
        assert_eq!(t.get("top"), Some(0));
    }

    #[test]
    fn long_and_generated_names_are_found() {
        let mut t = Names::with_capacity(Kind::Curve, 0);
        let long = "a_rather_long_curve_name_beyond_sixteen_bytes";
        let ident = ident(long, 20);
        t.define(&ident).unwrap();
        def(&mut t, "plate_cut1", 90).unwrap();
        assert_eq!(t.get(long), Some(0));
        assert_eq!(t.get("plate_cut1"), Some(1));
        assert_eq!(t.span("plate_cut1"), Some(Span::new(90, 100)));
        assert_eq!(t.suggest("plate_cut2"), Some("plate_cut1"));
        assert!(
            def(&mut t, long, 200).is_err(),
            "generated names cannot clash"
        );
    }

    #[test]
    fn suggestions_only_when_close() {
        let mut t = Names::with_capacity(Kind::Curve, 0);
        for (i, n) in ["bottom", "right", "top", "left", "a"].iter().enumerate() {
            def(&mut t, n, i * 10).unwrap();
        }
        assert_eq!(t.suggest("botom"), Some("bottom"));
        assert_eq!(t.suggest("rigth"), Some("right"));
        assert_eq!(t.suggest("Top"), Some("top"));
        assert_eq!(t.suggest("b"), None, "one-letter names are never typos");
        assert_eq!(t.suggest("middle"), None);
    }

    #[test]
    fn unknown_name_says_how_to_define_it() {
        let mut curves = Names::with_capacity(Kind::Curve, 0);
        def(&mut curves, "bottom", 0).unwrap();
        let mut vertices = Names::with_capacity(Kind::Vertex, 0);
        def(&mut vertices, "a", 20).unwrap();
        let d = unknown(
            Kind::Curve,
            &curves,
            &[&vertices],
            &ident("botom", 50),
            true,
        );
        assert_eq!(d.message, "unknown curve `botom`");
        assert_eq!(d.primary.span, Span::new(50, 55));
        assert_eq!(d.primary.message.as_deref(), Some("did you mean `bottom`?"));
        assert_eq!(d.secondary[0].span, Span::new(0, 6));
        assert_eq!(
            d.help.as_deref(),
            Some("define it with `curve botom FROM -> TO`")
        );
        let d = unknown(Kind::Curve, &curves, &[&vertices], &ident("a", 60), true);
        assert_eq!(
            d.primary.message.as_deref(),
            Some("`a` is a vertex, not a curve")
        );
        let d = unknown(Kind::Curve, &curves, &[&vertices], &ident("zzz", 70), true);
        assert_eq!(
            d.primary.message.as_deref(),
            Some("no curve is named `zzz`")
        );
    }
}
