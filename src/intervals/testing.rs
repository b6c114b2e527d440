//! Test helpers: a small deterministic random number generator.

/// xorshift64*: deterministic, no dependency, good enough to draw test cases.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.max(1))
    }

    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in `lo..=hi`.
    pub fn range(&mut self, lo: u64, hi: u64) -> u64 {
        lo + self.next() % (hi - lo + 1)
    }
}

use crate::corners::{Corners, Layout, LayoutKind, Quality};
use crate::model::{
    AttrSpans, Component, Curve, CurveId, CurveUse, Firmness, Loop, LoopKind, Model, Surface,
    SurfaceId, UserConstraint, Vertex, VertexId, Volume,
};
use crate::source::Span;
use crate::syntax::ast::{Relation, Scheme};

/// Builds a [`Model`] and its [`Corners`] directly, for tests that must not depend on the
/// parser, the model stage or corner picking. Every item gets its own made-up span.
pub struct Builder {
    pub model: Model,
    pub layouts: Vec<Layout>,
    next_span: usize,
}

impl Default for Builder {
    fn default() -> Self {
        Builder::new()
    }
}

impl Builder {
    pub fn new() -> Builder {
        Builder {
            model: Model {
                vertices: Vec::new(),
                curves: Vec::new(),
                surfaces: Vec::new(),
                volumes: Vec::new(),
                constraints: Vec::new(),
                topology: Default::default(),
                components: Vec::new(),
                size: 1.0,
                size_is_automatic: false,
            },
            layouts: Vec::new(),
            next_span: 0,
        }
    }

    pub fn span(&mut self) -> Span {
        self.next_span += 10;
        Span::new(self.next_span, self.next_span + 5)
    }

    /// A curve: `goal` for soft ones, `hard` fixes it, neither makes it don't-care.
    pub fn curve(&mut self, name: &str, goal: Option<f64>, hard: Option<u32>) -> CurveId {
        let firmness = match (hard, goal) {
            (Some(_), _) => Firmness::Hard,
            (None, Some(_)) => Firmness::Soft,
            (None, None) => Firmness::Free,
        };
        let hard_span = hard.map(|_| self.span());
        let attrs = AttrSpans {
            hard: hard_span,
            // `hard N`: the number after the keyword.
            hard_value: hard_span.map(|s| Span::new(s.start() + 4, s.end())),
            soft: goal.map(|_| self.span()),
            ..AttrSpans::default()
        };
        let name_span = self.span();
        self.model.curves.push(Curve {
            name: name.into(),
            name_span,
            span: name_span,
            ends: None,
            geometry: None,
            firmness,
            goal: hard.map(f64::from).or(goal),
            hard,
            even: false,
            min: 1,
            max: None,
            attrs,
            generated: false,
        });
        CurveId(self.model.curves.len() - 1)
    }

    pub fn soft(&mut self, name: &str, goal: f64) -> CurveId {
        self.curve(name, Some(goal), None)
    }

    pub fn hard(&mut self, name: &str, n: u32) -> CurveId {
        self.curve(name, None, Some(n))
    }

    pub fn set_max(&mut self, c: CurveId, max: u32) {
        let span = self.span();
        let curve = &mut self.model.curves[c.0];
        curve.max = Some(max);
        curve.attrs.max = Some(span);
    }

    pub fn set_min(&mut self, c: CurveId, min: u32) {
        let span = self.span();
        let curve = &mut self.model.curves[c.0];
        curve.min = min;
        curve.attrs.min = Some(span);
    }

    pub fn set_even(&mut self, c: CurveId) {
        let span = self.span();
        let curve = &mut self.model.curves[c.0];
        curve.even = true;
        curve.attrs.even = Some(span);
    }

    fn make_loop(&mut self, surface: &str, kind: LoopKind, curves: &[CurveId]) -> Loop {
        let uses = curves
            .iter()
            .enumerate()
            .map(|(k, &curve)| {
                let span = self.span();
                self.model.vertices.push(Vertex {
                    name: crate::name::Name::from(format!(
                        "{surface}_{}{k}",
                        if kind == LoopKind::Hole { "h" } else { "" }
                    )),
                    name_span: span,
                    span,
                    position: [k as f64, 0.0, 0.0],
                });
                CurveUse {
                    curve,
                    reversed: k % 2 == 1,
                    span,
                    start: VertexId(self.model.vertices.len() - 1),
                    angle: std::f64::consts::FRAC_PI_2,
                    angle_span: None,
                    turning: 0.0,
                }
            })
            .collect();
        Loop {
            kind,
            uses,
            span: self.span(),
        }
    }

    pub fn surface(
        &mut self,
        name: &str,
        scheme: Scheme,
        outer: &[CurveId],
        holes: &[Vec<CurveId>],
        kind: LayoutKind,
    ) -> SurfaceId {
        let name_span = self.span();
        let outer = self.make_loop(name, LoopKind::Outer, outer);
        let holes = holes
            .iter()
            .map(|h| self.make_loop(name, LoopKind::Hole, h))
            .collect();
        self.model.surfaces.push(Surface {
            name: name.into(),
            name_span,
            span: name_span,
            scheme,
            scheme_span: None,
            outer,
            holes,
            pins: Vec::new(),
            corners_items: Vec::new(),
            normal: [0.0, 0.0, 1.0],
            planar: true,
            volumes: Vec::new(),
        });
        let id = SurfaceId(self.model.surfaces.len() - 1);
        let method = (kind != LayoutKind::Pave).then_some(crate::corners::Method::Pinned);
        self.layouts.push(Layout {
            surface: id,
            scheme,
            kind,
            method,
            auto: None,
            provisional: None,
        });
        id
    }

    pub fn map(&mut self, name: &str, outer: &[CurveId], corners: [usize; 4]) -> SurfaceId {
        let kind = LayoutKind::Map {
            corners,
            quality: Quality::default(),
        };
        self.surface(name, Scheme::Map, outer, &[], kind)
    }

    pub fn triangle(&mut self, name: &str, outer: &[CurveId], corners: [usize; 3]) -> SurfaceId {
        let kind = LayoutKind::Triangle {
            corners,
            quality: Quality::default(),
        };
        self.surface(name, Scheme::Triangle, outer, &[], kind)
    }

    pub fn pave(&mut self, name: &str, outer: &[CurveId], holes: &[Vec<CurveId>]) -> SurfaceId {
        self.surface(name, Scheme::Pave, outer, holes, LayoutKind::Pave)
    }

    pub fn constrain(&mut self, terms: &[(i64, CurveId)], relation: Relation, constant: i64) {
        let mut merged: Vec<(i64, CurveId)> = Vec::new();
        let mut sorted = terms.to_vec();
        sorted.sort_by_key(|t| t.1);
        for (c, v) in sorted {
            match merged.last_mut() {
                Some((mc, mv)) if *mv == v => *mc += c,
                _ => merged.push((c, v)),
            }
        }
        merged.retain(|t| t.0 != 0);
        let span = self.span();
        self.model.constraints.push(UserConstraint {
            terms: merged,
            relation,
            constant,
            span,
            removal: span,
        });
    }

    pub fn hexable(&mut self, name: &str, surfaces: &[SurfaceId]) {
        let span = self.span();
        let hexable = Some(self.span());
        self.model.volumes.push(Volume {
            name: name.into(),
            name_span: span,
            span,
            hexable,
            hexable_removal: hexable,
            surfaces: surfaces.to_vec(),
        });
    }

    /// The model (with its components computed here by union-find) and its corners.
    pub fn finish(mut self) -> (Model, Corners) {
        let n = self.model.curves.len();
        let mut sets = crate::intervals::problem::UnionFind::new(n);
        let mut groups: Vec<Vec<CurveId>> = Vec::new();
        for s in &self.model.surfaces {
            groups.push(
                s.loops()
                    .flat_map(|l| l.uses.iter().map(|u| u.curve))
                    .collect(),
            );
        }
        for c in &self.model.constraints {
            groups.push(c.terms.iter().map(|t| t.1).collect());
        }
        for v in &self.model.volumes {
            groups.push(
                v.surfaces
                    .iter()
                    .flat_map(|s| self.model.surfaces[s.0].loops())
                    .flat_map(|l| l.uses.iter().map(|u| u.curve))
                    .collect(),
            );
        }
        for g in &groups {
            for w in g.windows(2) {
                sets.union(w[0].0, w[1].0);
            }
        }
        let mut components: Vec<Component> = Vec::new();
        let mut index = vec![usize::MAX; n];
        for c in 0..n {
            let r = sets.find(c);
            if index[r] == usize::MAX {
                index[r] = components.len();
                components.push(Component::default());
            }
            components[index[r]].curves.push(CurveId(c));
        }
        for (s, surface) in self.model.surfaces.iter().enumerate() {
            if let Some(u) = surface.outer.uses.first() {
                let r = sets.find(u.curve.0);
                components[index[r]].surfaces.push(SurfaceId(s));
            }
        }
        self.model.components = components;
        (
            self.model,
            Corners {
                layouts: self.layouts,
            },
        )
    }
}
