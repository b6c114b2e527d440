//! Name resolution, topology and loop building: the AST becomes a [`Model`].
//!
//! In: an [`Ast`] and its source. Out: the model, or `None` when any error was found, plus
//! every diagnostic found in one pass (E02xx names and topology, E01xx attribute values, E03xx
//! geometry, W0001/W02xx/W03xx warnings). Statements are declarative: order in the file does
//! not matter, and `default size` / `default scheme` apply to every curve and surface.
//!
//! Order of work: defaults; names of every kind (so references may point forwards); vertices;
//! curves (ends, geometry, attributes); the model size and goals; surfaces (loops walked,
//! holes, pins, angles); volumes; per-surface geometry (orientation, hexable cuts, angles);
//! constraints; unused-item warnings; the graph and components; last, on the finished model,
//! each volume's shell ([`super::shell::check`]: closed, facing one way, disks).

use super::curves::{self, GoalSource, ShapeSite};
use super::geometry::Bounds;
use super::loops::{self, Cut};
use super::names::{self, Kind, Names, SUGGESTION_LIMIT};
use super::topology::{self, BoundRef};
use super::{
    Curve, CurveId, Firmness, Loop, LoopKind, Model, Pin, Surface, SurfaceId, UserConstraint,
    Vertex, VertexId, Volume, VolumeId, MAX_INTERVALS,
};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::limits::{MAX_CURVES_PER_LOOP, MAX_SURFACES};
use crate::source::{Source, Span};
use crate::syntax::ast::{
    Ast, ConstrainDecl, CurveDecl, CurveRef, CurveShape, Ident, Number, Point, Scheme, Statement,
    SurfaceDecl, SurfaceItem, VertexDecl, VolumeDecl,
};
use std::collections::{BTreeMap, HashMap, HashSet};

/// Resolve a parsed file. See the module docs.
pub fn resolve(ast: &Ast, source: &Source) -> (Option<Model>, Vec<Diagnostic>) {
    let mut r = Resolver::new(ast);
    let mut model = r.run(ast);
    if let Some(m) = model.as_mut() {
        line_removals(m, ast, source);
    }
    let failed = r.diags.iter().any(Diagnostic::is_error);
    (if failed { None } else { model }, r.diags)
}

/// What deleting a `corners` item or a `constrain` statement removes: its whole line when it
/// has one of its own (fixes delete lines cleanly). Surfaces are matched to their declarations
/// by name, in declaration order.
fn line_removals(model: &mut Model, ast: &Ast, source: &Source) {
    let mut surfaces = model.surfaces.iter_mut().peekable();
    for st in &ast.statements {
        let Statement::Surface(decl) = st else {
            continue;
        };
        let Some(surface) = surfaces.next_if(|s| s.name == decl.name.name) else {
            continue;
        };
        surface.corners_items = decl
            .items
            .iter()
            .filter_map(|item| match item {
                SurfaceItem::Corners { span, .. } => Some(source.line_removal(*span)),
                _ => None,
            })
            .collect();
    }
    for c in &mut model.constraints {
        c.removal = source.line_removal(c.span);
    }
}

/// Where deleting the `even`, `min` and `max` kept in `spans` starts (see
/// [`AttrSpans::removal_starts`](crate::model::AttrSpans::removal_starts)): each attribute of
/// the declaration is removed with the blanks before it, from the end of the token before it
/// (the previous attribute, the shape, the `to` vertex or the name).
fn attribute_removal_starts(c: &CurveDecl, spans: &crate::model::AttrSpans) -> [u32; 3] {
    let mut before = match (c.shape.span(), &c.ends) {
        (Some(shape), Some(_)) => shape.end(),
        (_, ends) => ends
            .as_ref()
            .map_or(c.name.span.end(), |(_, to)| to.span.end()),
    };
    let mut starts = [crate::model::AttrSpans::NO_REMOVAL; 3];
    for a in &c.attrs {
        let (start, end) = (before.min(a.span.start()), a.span.end());
        for (slot, kept) in starts.iter_mut().zip([spans.even, spans.min, spans.max]) {
            let ends_there = kept.is_some_and(|k| k.end() == end && start <= k.start());
            if *slot == crate::model::AttrSpans::NO_REMOVAL && ends_there {
                // A span's start fits in a `u32` below `NO_REMOVAL`.
                *slot = Span::new(start, end).start() as u32;
            }
        }
        before = a.span.end();
    }
    starts
}

struct Resolver<'a> {
    diags: Vec<Diagnostic>,
    vertex_names: Names<'a>,
    curve_names: Names<'a>,
    surface_names: Names<'a>,
    volume_names: Names<'a>,
    suggestions_left: usize,
    /// Per curve: the stamp of the last surface that used it, and where (E0204 without a
    /// per-surface map).
    first_use: Vec<(usize, Span)>,
    surface_stamp: usize,
    /// Each curve's ends, compact (loop walking reads nothing else of a curve).
    ends: Vec<Option<(VertexId, VertexId)>>,
}

/// A surface while it is being built: the surface itself (its orientation, normal and angles
/// still to come) and what building it needs besides. The surface is held whole, so that a
/// draft is larger than a surface and the list of drafts becomes the list of surfaces in its
/// own memory (`Vec`'s in-place collect), not beside a second list (10 MB at 100,000 curves).
struct Draft {
    surface: Surface,
    /// Whether `surface.outer` is the outer loop (else it is an empty placeholder: there was
    /// none, or it failed and was reported).
    has_outer: bool,
    /// False when a loop or hole could not be walked.
    walked: bool,
    overrides: Vec<(VertexId, f64, Span)>,
}

impl Draft {
    fn outer(&self) -> Option<&Loop> {
        self.has_outer.then_some(&self.surface.outer)
    }
}

/// `default size` and `default scheme`.
struct Defaults<'a> {
    size: Option<&'a Number>,
    /// False when the size was reported as invalid (the automatic size is used instead).
    size_valid: bool,
    /// The scheme and where its keyword was written.
    scheme: Option<(Scheme, Span)>,
}

/// The statements whose names were defined (repeats left out), by kind.
struct Declarations<'a> {
    vertices: Vec<&'a VertexDecl>,
    curves: Vec<&'a CurveDecl>,
    surfaces: Vec<&'a SurfaceDecl>,
    volumes: Vec<&'a VolumeDecl>,
    constraints: Vec<&'a ConstrainDecl>,
    /// Every written point has z = 0 (surface normals are then +z).
    model_is_2d: bool,
}

/// What per-surface geometry needs from the rest of the model.
struct GeometryContext<'a> {
    vertices: &'a [Vertex],
    volumes: &'a [Volume],
    size: f64,
    model_is_2d: bool,
}

/// Whether a point lies in z = 0 (2D points do).
fn point_is_flat(p: &Point) -> bool {
    p.coords.len() < 3 || p.coords[2].value == 0.0
}

impl<'a> Resolver<'a> {
    fn new(ast: &Ast) -> Resolver<'a> {
        // Size the name tables up front: rehashing 100,000 names shows in the profile.
        let mut counts = [0usize; 4];
        for st in &ast.statements {
            match st {
                Statement::Vertex(_) => counts[0] += 1,
                Statement::Curve(_) => counts[1] += 1,
                Statement::Surface(_) => counts[2] += 1,
                Statement::Volume(_) => counts[3] += 1,
                _ => {}
            }
        }
        Resolver {
            diags: Vec::new(),
            vertex_names: Names::with_capacity(Kind::Vertex, counts[0]),
            curve_names: Names::with_capacity(Kind::Curve, counts[1]),
            surface_names: Names::with_capacity(Kind::Surface, counts[2]),
            volume_names: Names::with_capacity(Kind::Volume, counts[3]),
            suggestions_left: SUGGESTION_LIMIT,
            first_use: Vec::new(),
            surface_stamp: 0,
            ends: Vec::new(),
        }
    }

    fn lookup(&mut self, kind: Kind, ident: &Ident) -> Option<usize> {
        let (table, others): (&Names, [&Names; 3]) = match kind {
            Kind::Vertex => (
                &self.vertex_names,
                [&self.curve_names, &self.surface_names, &self.volume_names],
            ),
            Kind::Curve => (
                &self.curve_names,
                [&self.vertex_names, &self.surface_names, &self.volume_names],
            ),
            Kind::Surface => (
                &self.surface_names,
                [&self.volume_names, &self.curve_names, &self.vertex_names],
            ),
            Kind::Volume => (
                &self.volume_names,
                [&self.surface_names, &self.curve_names, &self.vertex_names],
            ),
        };
        if let Some(i) = table.get(&ident.name) {
            return Some(i);
        }
        let suggest = self.suggestions_left > 0;
        self.suggestions_left = self.suggestions_left.saturating_sub(1);
        let d = names::unknown(kind, table, &others, ident, suggest);
        self.diags.push(d);
        None
    }

    fn run(&mut self, ast: &'a Ast) -> Option<Model> {
        if !self.within_limits(ast) {
            return None;
        }
        if ast.statements.is_empty() {
            self.diags.push(
                Diagnostic::at(
                    Code::W0001,
                    "file defines nothing",
                    Span::new(0, 0),
                    "empty",
                )
                .with_help(
                    "define vertices, curves and surfaces, starting with e.g. `vertex a (0, 0)`",
                ),
            );
            return Some(Model {
                vertices: vec![],
                curves: vec![],
                surfaces: vec![],
                volumes: vec![],
                constraints: vec![],
                topology: petgraph::graph::UnGraph::default(),
                components: vec![],
                size: 1.0,
                size_is_automatic: true,
            });
        }
        let defaults = self.defaults(ast);
        let decls = self.declare(ast);
        let vertices = self.vertices(&decls.vertices);
        let mut vertex_used = vec![false; vertices.len()];
        let (mut curves, attrs, has_ends) = self.curves(&decls.curves, &vertices, &mut vertex_used);
        let (size, size_is_automatic) =
            self.goals(&mut curves, &attrs, &has_ends, &vertices, &defaults);
        // Read by the goals only (5 MB at 100,000 curves): its memory serves the surfaces.
        drop(attrs);
        let mut curve_used = vec![false; curves.len()];
        self.ends = curves.iter().map(|c| c.ends).collect();
        let mut drafts: Vec<Draft> = decls
            .surfaces
            .iter()
            .map(|s| {
                self.surface(
                    s,
                    defaults.scheme,
                    &curves,
                    &has_ends,
                    &vertices,
                    &mut curve_used,
                )
            })
            .collect();
        // Only loop walking reads these (4 MB at 100,000 curves): freed before the surfaces
        // are built, which allocate about as much.
        self.ends = Vec::new();
        self.first_use = Vec::new();
        let volumes = self.volumes(&decls.volumes, &mut drafts);
        let ctx = GeometryContext {
            vertices: &vertices,
            volumes: &volumes,
            size,
            model_is_2d: decls.model_is_2d,
        };
        // A surface without an outer loop is left out (and was reported, so no model is made).
        // Collected in the drafts' memory (see [`Draft`]): no second list, and none grown by
        // doubling.
        let surfaces: Vec<Surface> = drafts
            .into_iter()
            .filter_map(|d| self.surface_geometry(d, &mut curves, &ctx))
            .collect();
        // Generated cuts are used by construction, and constraints may name them.
        for c in curves.iter().filter(|c| c.generated) {
            // Cut names were chosen to be free, so this cannot clash.
            let _ = self
                .curve_names
                .define_owned(c.name.to_string(), c.name_span);
        }
        curve_used.resize(curves.len(), true);
        let constraints: Vec<UserConstraint> = decls
            .constraints
            .iter()
            .filter_map(|c| self.constraint(c, &mut curve_used))
            .collect();
        // An unresolved name may be the missing use: warn only when every name resolved.
        if !self.diags.iter().any(|d| d.code == Code::E0202) {
            self.warn_unused(&vertices, &vertex_used, &curves, &curve_used);
        }

        // Every name is resolved: the tables (8 MB at 100,000 curves) go before the graph,
        // the components and the shell checks allocate theirs.
        for table in [
            &mut self.vertex_names,
            &mut self.curve_names,
            &mut self.surface_names,
            &mut self.volume_names,
        ] {
            table.release();
        }
        if self.diags.iter().any(Diagnostic::is_error) {
            return None;
        }
        // Without errors every surface was built, so ids still index `surfaces`.
        if surfaces.len() != decls.surfaces.len() {
            return None;
        }
        let topology = topology::graph(&vertices, &curves);
        let mut model = Model {
            vertices,
            curves,
            surfaces,
            volumes,
            constraints,
            topology,
            components: vec![],
            size,
            size_is_automatic,
        };
        model.components = topology::components(&model);
        let shells = super::shell::check(&model);
        let closed = !shells.iter().any(Diagnostic::is_error);
        self.diags.extend(shells);
        closed.then_some(model)
    }

    /// `default size` and `default scheme`, each at most once (E0107), the size positive (E0106).
    /// E0110 for a loop of more than [`MAX_CURVES_PER_LOOP`] curves and for the surface past
    /// [`MAX_SURFACES`]; such a model is not resolved further (it would not fit the later
    /// stages' time and memory).
    fn within_limits(&mut self, ast: &Ast) -> bool {
        let before = self.diags.len();
        let mut surfaces = 0usize;
        for st in &ast.statements {
            let Statement::Surface(s) = st else { continue };
            surfaces += 1;
            if surfaces == MAX_SURFACES + 1 {
                self.diags.push(
                    Diagnostic::at(
                        Code::E0110,
                        format!("surface `{}` is one more than the {MAX_SURFACES} surfaces meshc allows in one model", s.name.name),
                        s.name.span,
                        "too many surfaces",
                    )
                    .with_help("split the model into several files"),
                );
            }
            for item in &s.items {
                let (SurfaceItem::Loop { curves, span } | SurfaceItem::Hole { curves, span }) =
                    item
                else {
                    continue;
                };
                if curves.len() > MAX_CURVES_PER_LOOP {
                    self.diags.push(
                        Diagnostic::at(
                            Code::E0110,
                            format!(
                                "a loop of surface `{}` has {} curves, more than the {MAX_CURVES_PER_LOOP} meshc allows in one loop",
                                s.name.name,
                                curves.len()
                            ),
                            *span,
                            "too many curves",
                        )
                        .with_help("join runs of curves into fewer, longer curves, or split the surface"),
                    );
                }
            }
        }
        self.diags.len() == before
    }

    fn defaults(&mut self, ast: &'a Ast) -> Defaults<'a> {
        let mut out = Defaults {
            size: None,
            size_valid: true,
            scheme: None,
        };
        let mut size_span = None;
        let mut scheme_statement = None;
        for st in &ast.statements {
            match st {
                Statement::DefaultSize { size, span } => {
                    if let Some(first) = size_span {
                        self.twice("default size", *span, first);
                        continue;
                    }
                    size_span = Some(*span);
                    if !(size.value.is_finite() && size.value > 0.0) {
                        self.diags.push(
                            Diagnostic::at(
                                Code::E0106,
                                "invalid default size",
                                size.span,
                                format!("`default size {}`: must be greater than 0", size.text),
                            )
                            .with_help("give the wanted mesh edge length, e.g. `default size 0.5`"),
                        );
                        out.size_valid = false;
                    }
                    out.size = Some(size);
                }
                Statement::DefaultScheme {
                    scheme,
                    scheme_span,
                    span,
                } => {
                    if let Some(first) = scheme_statement {
                        self.twice("default scheme", *span, first);
                        continue;
                    }
                    scheme_statement = Some(*span);
                    out.scheme = Some((*scheme, *scheme_span));
                }
                _ => {}
            }
        }
        out
    }

    /// Define every name (E0201 for repeats), so references may point anywhere in the file.
    fn declare(&mut self, ast: &'a Ast) -> Declarations<'a> {
        let mut d = Declarations {
            vertices: Vec::new(),
            curves: Vec::new(),
            surfaces: Vec::new(),
            volumes: Vec::new(),
            constraints: Vec::new(),
            model_is_2d: true,
        };
        // The first point written fixes whether the model is 2D or 3D.
        let mut first_point: Option<(usize, Span)> = None;
        for st in &ast.statements {
            match st {
                Statement::Vertex(v) => {
                    d.model_is_2d &= point_is_flat(&v.position);
                    self.check_dimension(&v.position, &mut first_point);
                    match self.vertex_names.define(&v.name) {
                        Ok(_) => d.vertices.push(v),
                        Err(e) => self.diags.push(*e),
                    }
                }
                Statement::Curve(c) => {
                    // Normals are directions, always (x, y, z): only points count.
                    let points: &[Point] = match &c.shape {
                        CurveShape::Line => &[],
                        CurveShape::Arc(round) | CurveShape::Circle(round) => {
                            std::slice::from_ref(&round.center)
                        }
                        CurveShape::Via(via) => &via.points,
                    };
                    for p in points {
                        d.model_is_2d &= point_is_flat(p);
                        self.check_dimension(p, &mut first_point);
                    }
                    match self.curve_names.define(&c.name) {
                        Ok(_) => d.curves.push(c),
                        Err(e) => {
                            self.diags.push(*e);
                            // Still report problems in its attributes.
                            curves::check_attrs(&c.name.name, &c.attrs, &mut self.diags);
                        }
                    }
                }
                Statement::Surface(s) => match self.surface_names.define(&s.name) {
                    Ok(_) => d.surfaces.push(s),
                    Err(e) => self.diags.push(*e),
                },
                Statement::Volume(v) => match self.volume_names.define(&v.name) {
                    Ok(_) => d.volumes.push(v),
                    Err(e) => self.diags.push(*e),
                },
                Statement::Constrain(c) => d.constraints.push(c),
                Statement::DefaultSize { .. } | Statement::DefaultScheme { .. } => {}
            }
        }
        d
    }

    /// E0306 when `p` has a different number of coordinates than the model's first point.
    fn check_dimension(&mut self, p: &Point, first: &mut Option<(usize, Span)>) {
        let n = p.coords.len();
        match *first {
            None => *first = Some((n, p.span)),
            Some((m, first_span)) if m != n && (2..=3).contains(&n) => {
                let dim = |k: usize| if k == 2 { "2D" } else { "3D" };
                self.diags.push(
                    Diagnostic::at(
                        Code::E0306,
                        format!("a {} point in a {} model", dim(n), dim(m)),
                        p.span,
                        format!("{n} coordinates"),
                    )
                    .with_secondary(first_span, format!("the first point is {}", dim(m)))
                    .with_help(if m == 3 {
                        "give every point three coordinates, e.g. `(x, y, 0)`"
                    } else {
                        "give every point two coordinates, or every point three"
                    }),
                );
            }
            Some(_) => {}
        }
    }

    fn vertices(&mut self, decls: &[&VertexDecl]) -> Vec<Vertex> {
        decls
            .iter()
            .map(|v| Vertex {
                name: v.name.name.clone(),
                name_span: v.name.span,
                span: v.span,
                // A bad point was reported; the origin keeps the ids in step.
                position: curves::position(&v.position, &mut self.diags).unwrap_or([0.0; 3]),
            })
            .collect()
    }

    /// Each curve's ends, geometry and checked attributes (goals come later, once the model
    /// size is known). Also returns whether each curve was written with ends.
    fn curves(
        &mut self,
        decls: &[&CurveDecl],
        vertices: &[Vertex],
        vertex_used: &mut [bool],
    ) -> (Vec<Curve>, Vec<GoalSource>, Vec<bool>) {
        let mut out = Vec::with_capacity(decls.len());
        let mut all_attrs = Vec::with_capacity(decls.len());
        let mut has_ends = Vec::with_capacity(decls.len());
        for c in decls {
            let attrs = curves::check_attrs(&c.name.name, &c.attrs, &mut self.diags);
            let goal_source = attrs.goal_source();
            let mut ends = None;
            let mut geometry = None;
            if let Some((from, to)) = &c.ends {
                let a = self.lookup(Kind::Vertex, from).map(VertexId);
                let b = self.lookup(Kind::Vertex, to).map(VertexId);
                for v in [a, b].into_iter().flatten() {
                    vertex_used[v.0] = true;
                }
                if let (Some(a), Some(b)) = (a, b) {
                    ends = Some((a, b));
                    let site = ShapeSite {
                        name: &c.name.name,
                        from: (&from.name, from.span),
                        to: (&to.name, to.span),
                        same_vertex: a == b,
                    };
                    geometry = curves::build(
                        &site,
                        &c.shape,
                        vertices[a.0].position,
                        vertices[b.0].position,
                        &mut self.diags,
                    );
                }
            }
            has_ends.push(c.ends.is_some());
            out.push(Curve {
                name: c.name.name.clone(),
                name_span: c.name.span,
                span: c.span,
                ends,
                geometry,
                firmness: Firmness::Free,
                goal: None,
                hard: attrs.hard,
                even: attrs.even,
                min: attrs.min,
                max: attrs.max,
                attrs: crate::model::AttrSpans {
                    removal_starts: attribute_removal_starts(c, &attrs.spans),
                    ..attrs.spans
                },
                generated: false,
            });
            all_attrs.push(goal_source);
        }
        (out, all_attrs, has_ends)
    }

    /// The model size ([`curves::model_size`]) and every curve's firmness and goal. A
    /// `default size` so small that some curve's goal passes the limit is E0106.
    fn goals(
        &mut self,
        model_curves: &mut [Curve],
        attrs: &[GoalSource],
        has_ends: &[bool],
        vertices: &[Vertex],
        defaults: &Defaults,
    ) -> (f64, bool) {
        let mut bounds = Bounds::empty();
        vertices.iter().for_each(|v| bounds.include(v.position));
        for g in model_curves.iter().filter_map(|c| c.geometry.as_ref()) {
            g.extend_bounds(&mut bounds);
        }
        let given = defaults
            .size
            .filter(|_| defaults.size_valid)
            .map(|n| n.value);
        let (size, automatic) = curves::model_size(given, &bounds);
        let mut longest_default: Option<(f64, usize)> = None;
        for (i, c) in model_curves.iter_mut().enumerate() {
            let a = &attrs[i];
            let length = c.geometry.as_ref().map(|g| g.length);
            (c.firmness, c.goal) =
                curves::goal(&c.name, a, length, size, has_ends[i], &mut self.diags);
            if let (false, Some(len)) = (a.is_own(), length) {
                if longest_default.is_none_or(|(l, _)| len > l) {
                    longest_default = Some((len, i));
                }
            }
        }
        if let (Some(number), Some((len, i)), false) = (defaults.size, longest_default, automatic) {
            let g = len / size;
            if g > f64::from(MAX_INTERVALS) {
                self.diags.push(
                    Diagnostic::at(
                        Code::E0106,
                        "invalid default size",
                        number.span,
                        format!(
                            "gives curve `{}` a goal of {g:.3e} intervals, more than the {MAX_INTERVALS} allowed",
                            model_curves[i].name
                        ),
                    )
                    .with_secondary(model_curves[i].name_span, "the longest curve without a goal")
                    .with_help(format!(
                        "use a default size of at least {}",
                        curves::show(len / f64::from(MAX_INTERVALS))
                    )),
                );
            }
        }
        (size, automatic)
    }

    /// Bind each volume's surfaces (E0202, E0209) and tell the surfaces their volumes.
    fn volumes(&mut self, decls: &[&VolumeDecl], drafts: &mut [Draft]) -> Vec<Volume> {
        let mut volumes = Vec::with_capacity(decls.len());
        for (vi, v) in decls.iter().enumerate() {
            let mut listed: HashMap<usize, Span> = HashMap::new();
            let mut surfaces = Vec::with_capacity(v.surfaces.len());
            for ident in &v.surfaces {
                let Some(si) = self.lookup(Kind::Surface, ident) else {
                    continue;
                };
                if let Some(&first) = listed.get(&si) {
                    self.diags.push(
                        Diagnostic::at(
                            Code::E0209,
                            format!(
                                "surface `{}` is listed twice in volume `{}`",
                                ident.name, v.name.name
                            ),
                            ident.span,
                            "listed again here",
                        )
                        .with_secondary(first, "first listed here")
                        .with_help("list each surface of a volume once"),
                    );
                    continue;
                }
                listed.insert(si, ident.span);
                surfaces.push(SurfaceId(si));
                drafts[si].surface.volumes.push(VolumeId(vi));
            }
            volumes.push(Volume {
                name: v.name.name.clone(),
                name_span: v.name.span,
                span: v.span,
                hexable: v.hexable,
                hexable_removal: v
                    .hexable
                    .map(|h| Span::new(v.name.span.end().min(h.start()), h.end())),
                surfaces,
            });
        }
        volumes
    }

    /// Orient a walked surface, cut its holes if a hexable volume lists it, and measure its
    /// angles. `None` if it has no outer loop (already reported).
    fn surface_geometry(
        &mut self,
        d: Draft,
        model_curves: &mut Vec<Curve>,
        ctx: &GeometryContext,
    ) -> Option<Surface> {
        if !d.has_outer {
            return None;
        }
        let mut surface = d.surface;
        let usable = d.walked
            && surface
                .loops()
                .flat_map(|l| l.uses.iter())
                .all(|u| model_curves[u.curve.0].geometry.is_some());
        if !usable || !loops::orient(&mut surface, model_curves, ctx.model_is_2d, &mut self.diags) {
            return Some(surface);
        }
        let hexable = surface
            .volumes
            .iter()
            .any(|v| ctx.volumes[v.0].hexable.is_some());
        if hexable && !surface.holes.is_empty() {
            let surface_name = surface.name.clone();
            let mut k = 0;
            let curve_names = &self.curve_names;
            let cut_name = || loop {
                k += 1;
                let name = format!("{surface_name}_cut{k}");
                if curve_names.get(&name).is_none() {
                    return name;
                }
            };
            let size = ctx.size;
            let make_cut = |curves: &mut Vec<Curve>, cut: Cut| {
                let id = CurveId(curves.len());
                let goal = (cut.geometry.length / size).clamp(1.0, f64::from(MAX_INTERVALS));
                curves.push(Curve {
                    name: cut.name.into(),
                    name_span: cut.span,
                    span: cut.span,
                    ends: Some((cut.from, cut.to)),
                    geometry: Some(cut.geometry),
                    firmness: Firmness::Soft,
                    goal: Some(goal),
                    hard: None,
                    even: false,
                    min: 1,
                    max: None,
                    attrs: Default::default(),
                    generated: true,
                });
                id
            };
            if !loops::cut_holes(
                &mut surface,
                model_curves,
                ctx.vertices,
                make_cut,
                cut_name,
                &mut self.diags,
            ) {
                return Some(surface);
            }
        }
        loops::measure(
            &mut surface,
            model_curves,
            ctx.vertices,
            &d.overrides,
            ctx.model_is_2d,
            &mut self.diags,
        );
        Some(surface)
    }

    /// W0201 for vertices no curve uses, W0202 for curves in no loop and no constraint.
    fn warn_unused(
        &mut self,
        vertices: &[Vertex],
        vertex_used: &[bool],
        model_curves: &[Curve],
        curve_used: &[bool],
    ) {
        for (v, _) in vertices.iter().zip(vertex_used).filter(|(_, &used)| !used) {
            self.diags.push(
                Diagnostic::at(
                    Code::W0201,
                    format!("vertex `{}` is not used", v.name),
                    v.name_span,
                    "no curve starts or ends here",
                )
                .with_help(format!(
                    "remove it, or use it as a curve end, e.g. `curve c {} -> OTHER`",
                    v.name
                )),
            );
        }
        for (c, _) in model_curves
            .iter()
            .zip(curve_used)
            .filter(|(c, &used)| !used && !c.generated)
        {
            self.diags.push(
                Diagnostic::at(
                    Code::W0202,
                    format!("curve `{}` is not used", c.name),
                    c.name_span,
                    "in no loop and no constraint",
                )
                .with_help("add it to a surface's `loop`, use it in `constrain`, or remove it"),
            );
        }
    }

    /// E0107 for a statement or item given twice.
    fn twice(&mut self, what: &str, again: Span, first: Span) {
        self.diags.push(
            Diagnostic::at(
                Code::E0107,
                format!("`{what}` is given twice"),
                again,
                "given again here",
            )
            .with_secondary(first, "first given here")
            .with_help(format!("keep one `{what}`")),
        );
    }

    /// Bind a loop's curve references. Unknown names (E0202), curves without geometry (E0206)
    /// and curves already used in this surface (E0204) are reported and left out; the result
    /// is `None` if anything other than a repeat was wrong (the loop cannot be walked), else
    /// the references without the repeats and, when there were repeats, all of them as
    /// written (see [`Resolver::surface_loops`]).
    fn bind_loop(
        &mut self,
        refs: &[CurveRef],
        surface: &str,
        curves: &[Curve],
        has_ends: &[bool],
        curve_used: &mut [bool],
    ) -> Option<(Vec<BoundRef>, Option<Vec<BoundRef>>)> {
        let mut bound = Vec::with_capacity(refs.len());
        let mut written = Vec::with_capacity(refs.len());
        let mut repeated = false;
        let mut ok = true;
        for r in refs {
            let Some(ci) = self.lookup(Kind::Curve, &r.name) else {
                ok = false;
                continue;
            };
            curve_used[ci] = true;
            let id = CurveId(ci);
            if self.ends[ci].is_none() && has_ends[ci] {
                // Its ends did not resolve (already reported): the loop cannot be walked.
                ok = false;
                continue;
            }
            if self.ends[ci].is_none() {
                let curve = &curves[ci];
                self.diags.push(
                    Diagnostic::at(
                        Code::E0206,
                        format!(
                            "curve `{}` has no geometry, so it cannot bound a surface",
                            curve.name
                        ),
                        r.span,
                        "no ends",
                    )
                    .with_secondary(curve.name_span, "defined without ends here")
                    .with_help(format!(
                        "give it ends (`curve {} FROM -> TO`), or use it only in `constrain`",
                        curve.name
                    )),
                );
                ok = false;
                continue;
            }
            let (stamp, first) = self.first_use[ci];
            if stamp == self.surface_stamp {
                let curve = &curves[ci];
                self.diags.push(
                    Diagnostic::at(
                        Code::E0204,
                        format!("curve `{}` is used twice in surface `{surface}`", curve.name),
                        r.span,
                        "used again here",
                    )
                    .with_secondary(first, "first used here")
                    .with_help(
                        "a surface's boundary uses each curve once; split the curve if it must appear twice",
                    ),
                );
                repeated = true;
                written.push(BoundRef {
                    curve: id,
                    forced_reverse: r.reversed,
                    span: r.span,
                });
                continue;
            }
            self.first_use[ci] = (self.surface_stamp, r.span);
            let reference = BoundRef {
                curve: id,
                forced_reverse: r.reversed,
                span: r.span,
            };
            bound.push(reference);
            written.push(reference);
        }
        (ok && !bound.is_empty()).then_some((bound, repeated.then_some(written)))
    }

    fn surface(
        &mut self,
        s: &'a SurfaceDecl,
        default_scheme: Option<(Scheme, Span)>,
        curves: &[Curve],
        has_ends: &[bool],
        vertices: &[Vertex],
        curve_used: &mut [bool],
    ) -> Draft {
        let (scheme, scheme_span) = match (s.scheme, default_scheme) {
            (Some((sc, span)), _) => (sc, Some(span)),
            (None, Some((sc, span))) => (sc, Some(span)),
            (None, None) => (Scheme::Auto, None),
        };
        let mut draft = Draft {
            surface: Surface {
                name: s.name.name.clone(),
                name_span: s.name.span,
                span: s.span,
                scheme,
                scheme_span,
                outer: Loop {
                    kind: LoopKind::Outer,
                    uses: Vec::new(),
                    span: s.span,
                },
                holes: Vec::new(),
                pins: Vec::new(),
                corners_items: Vec::new(),
                normal: [0.0, 0.0, 1.0],
                planar: true,
                volumes: Vec::new(),
            },
            has_outer: false,
            walked: true,
            overrides: Vec::new(),
        };
        // A new stamp: no curve has been used in this surface yet.
        self.surface_stamp += 1;
        self.first_use.resize(curves.len(), (0, Span::default()));
        let outer_span = self.surface_loops(s, &mut draft, curves, has_ends, vertices, curve_used);
        let pins_or_angles = s
            .items
            .iter()
            .any(|i| matches!(i, SurfaceItem::Corners { .. } | SurfaceItem::Angle { .. }));
        if !pins_or_angles {
            return draft;
        }
        self.pins_and_angles(s, &mut draft, outer_span);
        draft
    }

    /// The loops of surface `s` bound and walked into `draft` (E0107 for a second outer loop,
    /// E0205 for a hole its scheme allows none of, E0305 for no outer loop); `draft.walked`
    /// stays true only when every loop walked. Returns the span of the outer loop.
    fn surface_loops(
        &mut self,
        s: &'a SurfaceDecl,
        draft: &mut Draft,
        curves: &[Curve],
        has_ends: &[bool],
        vertices: &[Vertex],
        curve_used: &mut [bool],
    ) -> Option<Span> {
        let name = s.name.name.as_str();
        let (scheme, scheme_span) = (draft.surface.scheme, draft.surface.scheme_span);
        let mut outer_span: Option<Span> = None;
        let holes_allowed = matches!(scheme, Scheme::Submap | Scheme::Pave | Scheme::Auto);
        // Loops first (pins and angles are checked against them).
        for item in &s.items {
            let (refs, span, kind) = match item {
                SurfaceItem::Loop { curves, span } => (curves, *span, LoopKind::Outer),
                SurfaceItem::Hole { curves, span } => (curves, *span, LoopKind::Hole),
                _ => continue,
            };
            if kind == LoopKind::Outer {
                if let Some(first) = outer_span {
                    self.diags.push(
                        Diagnostic::at(
                            Code::E0107,
                            format!("surface `{name}` has two outer loops"),
                            span,
                            "second `loop`",
                        )
                        .with_secondary(first, "first `loop`")
                        .with_help("a surface has one `loop`; write inner boundaries with `hole`"),
                    );
                    draft.walked = false;
                    continue;
                }
                outer_span = Some(span);
            } else if !holes_allowed {
                let mut d = Diagnostic::at(
                    Code::E0205,
                    format!(
                        "surface `{name}` has a hole, but `{}` allows none",
                        scheme.as_str()
                    ),
                    span,
                    "hole here",
                );
                if let Some(ss) = scheme_span {
                    d = d.with_secondary(ss, format!("`{}` chosen here", scheme.as_str()));
                }
                self.diags.push(d.with_help(format!(
                    "mesh `{name}` with `submap` or `pave`, or remove the hole"
                )));
                draft.walked = false;
            }
            let Some((bound, written)) = self.bind_loop(refs, name, curves, has_ends, curve_used)
            else {
                draft.walked = false;
                continue;
            };
            let search_all = self.suggestions_left > 0;
            let walked =
                topology::walk(name, kind, &bound, &self.ends, curves, vertices, search_all);
            if let (Err(_), Some(written)) = (&walked, &written) {
                // A loop with a repeat (E0204, reported) that closes only as written, such as
                // a seam walked once each way (`loop c1 c2 -c2 -c1`), has no gap: no E0203
                // (the loop without its repeats does not close, so the surface is not walked).
                let closes = |refs: &[BoundRef]| {
                    topology::walk(name, kind, refs, &self.ends, curves, vertices, false).is_ok()
                };
                if closes(written) {
                    draft.walked = false;
                    continue;
                }
            }
            match walked {
                Ok(uses) => {
                    let l = Loop { kind, uses, span };
                    match kind {
                        LoopKind::Outer => (draft.surface.outer, draft.has_outer) = (l, true),
                        LoopKind::Hole => draft.surface.holes.push(l),
                    }
                }
                Err(d) => {
                    self.suggestions_left = self.suggestions_left.saturating_sub(1);
                    self.diags.push(*d);
                    draft.walked = false;
                }
            }
        }
        if outer_span.is_none() {
            self.diags.push(
                Diagnostic::at(
                    Code::E0305,
                    format!("surface `{name}` has no outer loop"),
                    s.name.span,
                    "no `loop` in this surface",
                )
                .with_help("list its boundary curves in order with `loop CURVES`"),
            );
        }
        if outer_span.is_none() || !draft.has_outer {
            draft.walked = false;
        }
        outer_span
    }

    /// The `corners` pins and `angle` overrides of surface `s` into `draft`, each checked
    /// against its loops once they are known (E0107, E0109, E0207).
    fn pins_and_angles(&mut self, s: &'a SurfaceDecl, draft: &mut Draft, outer_span: Option<Span>) {
        let name = s.name.name.as_str();
        // Vertices of the outer loop and of all loops, for pin and angle checks.
        let outer_vertices: HashSet<VertexId> = draft
            .outer()
            .into_iter()
            .flat_map(|l| l.uses.iter().map(|u| u.start))
            .collect();
        let all_vertices: HashSet<VertexId> = draft
            .surface
            .holes
            .iter()
            .flat_map(|l| l.uses.iter().map(|u| u.start))
            .chain(outer_vertices.iter().copied())
            .collect();
        let mut pinned: HashMap<VertexId, Span> = HashMap::new();
        let mut angle_seen: HashMap<VertexId, Span> = HashMap::new();
        for item in &s.items {
            match item {
                SurfaceItem::Corners { vertices: pins, .. } => {
                    for ident in pins {
                        let Some(vi) = self.lookup(Kind::Vertex, ident) else {
                            continue;
                        };
                        let v = VertexId(vi);
                        if let Some(&first) = pinned.get(&v) {
                            self.diags.push(
                                Diagnostic::at(
                                    Code::E0107,
                                    format!(
                                        "vertex `{}` is pinned twice in surface `{name}`",
                                        ident.name
                                    ),
                                    ident.span,
                                    "pinned again here",
                                )
                                .with_secondary(first, "first pinned here")
                                .with_help("list each corner once"),
                            );
                            continue;
                        }
                        // Only judge membership once the loop is known.
                        if draft.walked && !outer_vertices.contains(&v) {
                            let label = if all_vertices.contains(&v) {
                                "on a hole, not on the outer loop".to_string()
                            } else {
                                format!("not a vertex of `{name}`")
                            };
                            let mut d = Diagnostic::at(
                                Code::E0207,
                                format!(
                                    "corner `{}` is not on the outer loop of surface `{name}`",
                                    ident.name
                                ),
                                ident.span,
                                label,
                            );
                            if let Some(os) = outer_span {
                                d = d.with_secondary(os, "the outer loop");
                            }
                            self.diags.push(
                                d.with_help("pin vertices where two curves of the outer loop meet"),
                            );
                            continue;
                        }
                        pinned.insert(v, ident.span);
                        draft.surface.pins.push(Pin {
                            vertex: v,
                            span: ident.span,
                        });
                    }
                }
                SurfaceItem::Angle {
                    vertex,
                    degrees,
                    span,
                } => {
                    let vi = self.lookup(Kind::Vertex, vertex);
                    let deg = degrees.value;
                    let valid = deg.is_finite() && deg > 0.0 && deg < 360.0;
                    if !valid {
                        self.diags.push(
                            Diagnostic::at(
                                Code::E0109,
                                format!("invalid angle at vertex `{}`", vertex.name),
                                degrees.span,
                                format!("`{}` is not between 0 and 360 degrees", degrees.text),
                            )
                            .with_help("give the interior angle in degrees, strictly between 0 and 360, e.g. `angle b 90`"),
                        );
                    }
                    let Some(vi) = vi else { continue };
                    let v = VertexId(vi);
                    if let Some(&first) = angle_seen.get(&v) {
                        self.twice(&format!("angle {}", vertex.name), *span, first);
                        continue;
                    }
                    angle_seen.insert(v, *span);
                    if draft.walked && !all_vertices.contains(&v) {
                        let mut d = Diagnostic::at(
                            Code::E0207,
                            format!("angle vertex `{}` is not on surface `{name}`", vertex.name),
                            vertex.span,
                            format!("not a vertex of `{name}`'s loops"),
                        );
                        if let Some(os) = outer_span {
                            d = d.with_secondary(os, "the outer loop");
                        }
                        self.diags.push(d.with_help(
                            "give angles only at vertices where two curves of the surface meet",
                        ));
                        continue;
                    }
                    if valid {
                        draft.overrides.push((v, deg.to_radians(), *span));
                    }
                }
                SurfaceItem::Loop { .. } | SurfaceItem::Hole { .. } => {}
            }
        }
    }

    /// Bring a constraint to `Σ coefficient·curve relation constant` form.
    fn constraint(&mut self, c: &ConstrainDecl, curve_used: &mut [bool]) -> Option<UserConstraint> {
        let mut terms: BTreeMap<CurveId, i64> = BTreeMap::new();
        let mut constant: i64 = 0;
        let mut ok = true;
        let mut overflow = false;
        let sides = c
            .lhs
            .iter()
            .map(|t| (t, 1i64))
            .chain(c.rhs.iter().map(|t| (t, -1i64)));
        for (t, side) in sides {
            match &t.curve {
                Some(ident) => {
                    let Some(ci) = self.lookup(Kind::Curve, ident) else {
                        ok = false;
                        continue;
                    };
                    if let Some(u) = curve_used.get_mut(ci) {
                        *u = true;
                    }
                    let e = terms.entry(CurveId(ci)).or_insert(0);
                    match t
                        .coefficient
                        .checked_mul(side)
                        .and_then(|k| e.checked_add(k))
                    {
                        Some(v) => *e = v,
                        None => overflow = true,
                    }
                }
                None => match t
                    .coefficient
                    .checked_mul(-side)
                    .and_then(|k| constant.checked_add(k))
                {
                    Some(v) => constant = v,
                    None => overflow = true,
                },
            }
        }
        if overflow {
            self.diags.push(
                Diagnostic::at(
                    Code::E0108,
                    "constraint coefficients are too large",
                    c.span,
                    "the sums overflow 64-bit integers",
                )
                .with_help("use smaller coefficients and constants"),
            );
            return None;
        }
        if !ok {
            return None;
        }
        let terms: Vec<(i64, CurveId)> = terms
            .into_iter()
            .filter(|&(_, k)| k != 0)
            .map(|(id, k)| (k, id))
            .collect();
        if terms.is_empty() {
            self.diags.push(
                Diagnostic::at(
                    Code::E0108,
                    "constraint has no curves left",
                    c.span,
                    "the curves cancel out",
                )
                .with_help("remove it, or fix the coefficients so some curve remains"),
            );
            return None;
        }
        Some(UserConstraint {
            terms,
            relation: c.relation,
            constant,
            span: c.span,
            removal: c.span,
        })
    }
}
