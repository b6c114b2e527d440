//! Every name in a document, where it is declared and where it is used.
//!
//! In: the statements of a syntax tree (possibly of a half-typed file: those that parsed). Out: an
//! [`Index`] of [`Occurrence`]s, sorted by position, each with its [`NameKind`] (one namespace
//! per kind, decided by where the name is written). Definition, references, rename, completion
//! and document symbols are all answered from it.

use crate::name::Name;
use crate::source::Span;
use crate::syntax::ast::{Ident, Statement, SurfaceItem};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NameKind {
    Vertex,
    Curve,
    Surface,
    Volume,
}

impl NameKind {
    pub fn as_str(self) -> &'static str {
        match self {
            NameKind::Vertex => "vertex",
            NameKind::Curve => "curve",
            NameKind::Surface => "surface",
            NameKind::Volume => "volume",
        }
    }
}

/// One name as written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Occurrence {
    pub kind: NameKind,
    /// Inline up to 24 bytes, as in the syntax tree: the index of a large file is rebuilt on
    /// every change, without an allocation per name.
    pub name: Name,
    /// The name alone (no `-` of a reversed curve).
    pub span: Span,
    pub declaration: bool,
}

#[derive(Debug, Clone, Default)]
pub struct Index {
    /// Sorted by position.
    pub occurrences: Vec<Occurrence>,
}

impl Index {
    pub fn build(statements: &[Statement]) -> Index {
        let mut out = Vec::with_capacity(statements.len() * 3);
        let mut add = |kind, ident: &Ident, declaration| {
            out.push(Occurrence {
                kind,
                name: ident.name.clone(),
                span: ident.span,
                declaration,
            })
        };
        for statement in statements {
            match statement {
                Statement::Vertex(v) => add(NameKind::Vertex, &v.name, true),
                Statement::Curve(c) => {
                    add(NameKind::Curve, &c.name, true);
                    if let Some((from, to)) = &c.ends {
                        add(NameKind::Vertex, from, false);
                        add(NameKind::Vertex, to, false);
                    }
                }
                Statement::Surface(s) => {
                    add(NameKind::Surface, &s.name, true);
                    for item in &s.items {
                        match item {
                            SurfaceItem::Loop { curves, .. } | SurfaceItem::Hole { curves, .. } => {
                                for r in curves {
                                    add(NameKind::Curve, &r.name, false);
                                }
                            }
                            SurfaceItem::Corners { vertices, .. } => {
                                for v in vertices {
                                    add(NameKind::Vertex, v, false);
                                }
                            }
                            SurfaceItem::Angle { vertex, .. } => {
                                add(NameKind::Vertex, vertex, false)
                            }
                        }
                    }
                }
                Statement::Volume(v) => {
                    add(NameKind::Volume, &v.name, true);
                    for s in &v.surfaces {
                        add(NameKind::Surface, s, false);
                    }
                }
                Statement::Constrain(c) => {
                    for t in c.lhs.iter().chain(&c.rhs) {
                        if let Some(curve) = &t.curve {
                            add(NameKind::Curve, curve, false);
                        }
                    }
                }
                Statement::DefaultSize { .. } | Statement::DefaultScheme { .. } => {}
            }
        }
        // In the order of the text already, but for a statement's parts written out of order.
        if !out.is_sorted_by_key(|o| (o.span.start(), o.span.end())) {
            out.sort_by_key(|o| (o.span.start(), o.span.end()));
        }
        Index { occurrences: out }
    }

    /// The name under a cursor at byte `offset` (touching its start or its end).
    pub fn at(&self, offset: usize) -> Option<&Occurrence> {
        let i = self.occurrences.partition_point(|o| o.span.end() < offset);
        self.occurrences[i..]
            .iter()
            .take_while(|o| o.span.start() <= offset)
            .next()
    }

    /// The first declaration of `name` as a `kind`.
    pub fn declaration(&self, kind: NameKind, name: &str) -> Option<&Occurrence> {
        self.occurrences
            .iter()
            .find(|o| o.declaration && o.kind == kind && o.name == name)
    }

    /// Every occurrence of `name` as a `kind`, declarations included, in order.
    pub fn uses<'a>(
        &'a self,
        kind: NameKind,
        name: &'a str,
    ) -> impl Iterator<Item = &'a Occurrence> + 'a {
        self.occurrences
            .iter()
            .filter(move |o| o.kind == kind && o.name == name)
    }

    /// The declared names of a kind, each once, in order of declaration.
    pub fn names(&self, kind: NameKind) -> Vec<&str> {
        let mut seen = std::collections::HashSet::new();
        self.occurrences
            .iter()
            .filter(|o| o.declaration && o.kind == kind)
            .filter(|o| seen.insert(o.name.as_str()))
            .map(|o| o.name.as_str())
            .collect()
    }
}
