//! Minimum-cost perfect matching on a sparse graph, with its optimality certificate checked.
//!
//! In: the number of vertices and the edges `(i, j, cost)`, costs any integers of a type with
//! [`Weight`]'s arithmetic (the wide integers of [`super::tjoin`]). Out ([`min_cost_perfect`]):
//! each vertex's mate in a perfect matching of least total cost, or `None` when the graph has no
//! perfect matching (or, which the checks below should never see, the certificate failed).
//!
//! # The method
//! Edmonds' primal–dual blossom algorithm in the form of Van Rantwijk's `mwmatching` (maximum
//! weight, here of the negated costs, over perfect matchings), with two changes that make it
//! work on large sparse graphs:
//! - **one alternating tree at a time**, grown from a single unmatched vertex until it meets
//!   another, so a stage touches only the region it grows over (the other unmatched vertices
//!   keep their duals, and reaching one is the augmenting path);
//! - **events in a heap**, keyed by the dual change at which they happen: an edge from the tree
//!   becomes tight, or a T-blossom's dual reaches zero. The duals of the tree are kept lazily
//!   (a value, the change at which it was last written, and its direction; a vertex inside a
//!   blossom moves with its top-level blossom's dual), so a dual change costs nothing, and a
//!   stage's work is the events around its tree. Every vertex starts at one dual, the largest
//!   weight, and a greedy matching of the edges tight there starts it (on the gadgets of
//!   [`super::tjoin`], every pair of ports at no cost).
//! - S-blossoms whose dual is zero are kept between stages, as in Blossom V (`mwmatching`
//!   expands them at the end of every stage).
//!
//! The budget counts events, and the caller's deadline stops it; either way it returns `None`.
//! Its worst case is Edmonds' `O(V · E)` stages' work; on the kernels of pave-only grids it is
//! most of a parity block's time (`BENCHMARKS.md`).
//!
//! # The certificate
//! The duals (`u_v` per vertex and `z_B ≥ 0` per blossom, doubled as in `mwmatching`) are
//! checked against every edge: `u_i + u_j + 2 Σ_{B ∋ i, j} z_B ≥ 2 w_ij`, with equality on
//! matched edges, and every blossom with `z_B > 0` holds `(|B| − 1)/2` matched edges. By LP
//! duality on Edmonds' perfect-matching polytope the matching is then optimal, whatever the
//! algorithm did to find it.

use std::cmp::Ordering;
use std::fmt::Debug;
use std::ops::{Add, Sub};

/// The integer arithmetic the matching needs. The `_in` forms work in place: the wide integers
/// of [`super::tjoin`] are up to 2 KB, and copying them was most of a matching's time.
pub(crate) trait Weight:
    Copy + Ord + Debug + Add<Output = Self> + Sub<Output = Self>
{
    const ZERO: Self;
    fn add_in(&mut self, other: &Self);
    fn sub_in(&mut self, other: &Self);
    /// `self /= 2`, only ever asked of even values.
    fn halve_in(&mut self);
}

impl Weight for i64 {
    const ZERO: Self = 0;
    fn add_in(&mut self, other: &Self) {
        *self += other;
    }
    fn sub_in(&mut self, other: &Self) {
        *self -= other;
    }
    fn halve_in(&mut self) {
        *self /= 2;
    }
}

/// `out += v`, or `out -= v` when `negate`.
fn apply<W: Weight>(out: &mut W, v: &W, negate: bool) {
    if negate {
        out.sub_in(v);
    } else {
        out.add_in(v);
    }
}

/// A binary heap of events keyed by when they happen (ties in the order they came), over a
/// slab of their times that reuses the slots of events taken out: only slot numbers move.
struct EventHeap<W> {
    times: Vec<W>,
    events: Vec<Event>,
    order: Vec<u32>,
    free: Vec<u32>,
    sequence: Vec<u64>,
    next: u64,
}

impl<W: Weight> EventHeap<W> {
    fn new() -> Self {
        EventHeap {
            times: Vec::new(),
            events: Vec::new(),
            order: Vec::new(),
            free: Vec::new(),
            sequence: Vec::new(),
            next: 0,
        }
    }

    fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    fn clear(&mut self) {
        self.times.clear();
        self.events.clear();
        self.order.clear();
        self.free.clear();
        self.sequence.clear();
    }

    fn before(&self, a: u32, b: u32) -> bool {
        let (a, b) = (a as usize, b as usize);
        match self.times[a].cmp(&self.times[b]) {
            Ordering::Less => true,
            Ordering::Greater => false,
            Ordering::Equal => self.sequence[a] < self.sequence[b],
        }
    }

    fn push(&mut self, at: W, event: Event) {
        self.next += 1;
        let slot = if let Some(slot) = self.free.pop() {
            let i = slot as usize;
            self.times[i] = at;
            self.events[i] = event;
            self.sequence[i] = self.next;
            slot
        } else {
            self.times.push(at);
            self.events.push(event);
            self.sequence.push(self.next);
            u32::try_from(self.times.len() - 1).expect("fewer than 2^32 events at once")
        };
        self.order.push(slot);
        let mut i = self.order.len() - 1;
        while i > 0 {
            let up = (i - 1) / 2;
            if !self.before(self.order[i], self.order[up]) {
                break;
            }
            self.order.swap(i, up);
            i = up;
        }
    }

    /// The earliest event and its time (written into `now`).
    fn pop(&mut self, now: &mut W) -> Option<Event> {
        let last = self.order.pop()?;
        let top = if self.order.is_empty() {
            last
        } else {
            let top = self.order[0];
            self.order[0] = last;
            let mut i = 0;
            loop {
                let (l, r) = (2 * i + 1, 2 * i + 2);
                let mut best = i;
                if l < self.order.len() && self.before(self.order[l], self.order[best]) {
                    best = l;
                }
                if r < self.order.len() && self.before(self.order[r], self.order[best]) {
                    best = r;
                }
                if best == i {
                    break;
                }
                self.order.swap(i, best);
                i = best;
            }
            top
        };
        let i = top as usize;
        debug_assert!(self.times[i] >= *now, "events come in order");
        *now = self.times[i];
        self.free.push(top);
        Some(self.events[i])
    }
}

const NONE: usize = usize::MAX;

/// Labels of top-level blossoms (and vertices standing alone).
const FREE_LABEL: u8 = 0;
const S: u8 = 1;
const T: u8 = 2;
/// `scan_blossom`'s breadcrumb, or-ed onto `S`.
const CRUMB: u8 = 4;

/// A least-cost perfect matching of the graph: `mate[v]` for every vertex, or `None` when there
/// is none (see the module doc) or when it would take more than `budget` events (edges met,
/// vertices of blossoms relabeled, blossoms expanded; `budget` is lowered by those taken) or
/// run past `deadline`.
pub(crate) fn min_cost_perfect<W: Weight>(
    vertices: usize,
    edges: &[(usize, usize, W)],
    budget: &mut u64,
    deadline: Option<std::time::Instant>,
) -> Option<Vec<usize>> {
    if vertices == 0 {
        return Some(Vec::new());
    }
    if vertices % 2 == 1 {
        return None;
    }
    let mut m = Matcher::new(vertices, edges);
    m.budget = *budget;
    m.deadline = deadline;
    m.greedy();
    let grown = m.grow();
    *budget = budget.saturating_sub(m.events);
    if !grown {
        return None;
    }
    let mate: Vec<usize> = (0..vertices)
        .map(|v| m.endpoint(m.mate[v]))
        .collect::<Vec<_>>();
    if m.certified() {
        Some(mate)
    } else {
        debug_assert!(false, "the matching's certificate failed");
        None
    }
}

/// An event of a stage's heap.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Event {
    /// Edge `k` may have become tight.
    Edge(usize),
    /// T-blossom `b` (of generation `g`) may have reached a zero dual.
    Expand(usize, u32),
}

struct Matcher<'a, W: Weight> {
    n: usize,
    /// Edges with the negated cost (maximised).
    edges: Vec<(usize, usize, W)>,
    /// The edge-endpoint indices at each vertex (`2k + 1` at `i` names `j`, and back).
    neighbours: Vec<Vec<usize>>,
    /// The endpoint index each vertex is matched to, or `NONE`.
    mate: Vec<usize>,
    label: Vec<u8>,
    label_end: Vec<usize>,
    in_blossom: Vec<usize>,
    parent: Vec<usize>,
    children: Vec<Vec<usize>>,
    ends: Vec<Vec<usize>>,
    base: Vec<usize>,
    unused: Vec<usize>,
    /// Lazily kept duals: the value at `since`, moving by `direction` per unit of the stage's
    /// dual change `now` (vertices: S down, T up; top-level blossoms: S up, T down).
    dual: Vec<W>,
    since: Vec<W>,
    direction: Vec<i8>,
    generation: Vec<u32>,
    now: W,
    heap: EventHeap<W>,
    /// Events due at `now` (kept out of the heap).
    tight: Vec<Event>,
    /// The most events [`Matcher::grow`] takes before it gives up, and how many it took.
    budget: u64,
    events: u64,
    /// When [`Matcher::grow`] gives up, whatever its budget.
    deadline: Option<std::time::Instant>,
    /// Per vertex, the sum of the duals of the blossoms holding it below `summed_to`'s
    /// blossom (of that `shape`); see [`Matcher::refresh_between`].
    between: Vec<W>,
    summed_to: Vec<(usize, u32)>,
    /// Bumped when a blossom number is given a new blossom or its blossom is expanded.
    shape: Vec<u32>,
    /// Whether each vertex or blossom is in the tree now grown.
    in_tree: Vec<bool>,
    /// What the tree has held (some may have left it since: see `in_tree`).
    labeled: Vec<usize>,
    /// Scratch for [`Matcher::leaves`]: the leaves found, and the walk's stack.
    found: Vec<usize>,
    walk: Vec<usize>,
    _costs: std::marker::PhantomData<&'a W>,
}

impl<'a, W: Weight> Matcher<'a, W> {
    fn new(n: usize, given: &'a [(usize, usize, W)]) -> Self {
        let edges: Vec<(usize, usize, W)> =
            given.iter().map(|&(i, j, w)| (i, j, W::ZERO - w)).collect();
        let mut neighbours = vec![Vec::new(); n];
        for (k, &(i, j, _)) in edges.iter().enumerate() {
            if i == j {
                continue;
            }
            neighbours[i].push(2 * k + 1);
            neighbours[j].push(2 * k);
        }
        // One u for every vertex, the largest weight: every slack is non-negative, and all
        // vertices start on one parity, which keeps every S–S slack even (below).
        let top = edges.iter().map(|e| e.2).max().unwrap_or(W::ZERO);
        let mut dual = vec![W::ZERO; 2 * n];
        dual[..n].fill(top);
        Matcher {
            n,
            edges,
            neighbours,
            mate: vec![NONE; n],
            label: vec![FREE_LABEL; 2 * n],
            label_end: vec![NONE; 2 * n],
            in_blossom: (0..n).collect(),
            parent: vec![NONE; 2 * n],
            children: vec![Vec::new(); 2 * n],
            ends: vec![Vec::new(); 2 * n],
            base: (0..n).chain(std::iter::repeat_n(NONE, n)).collect(),
            unused: (n..2 * n).rev().collect(),
            dual,
            since: vec![W::ZERO; 2 * n],
            direction: vec![0; 2 * n],
            generation: vec![0; 2 * n],
            now: W::ZERO,
            heap: EventHeap::new(),
            tight: Vec::new(),
            budget: u64::MAX,
            events: 0,
            deadline: None,
            between: vec![W::ZERO; n],
            summed_to: vec![(NONE, 0); n],
            shape: vec![0; 2 * n],
            in_tree: vec![false; 2 * n],
            labeled: Vec::new(),
            found: Vec::new(),
            walk: Vec::new(),
            _costs: std::marker::PhantomData,
        }
    }

    fn endpoint(&self, p: usize) -> usize {
        if p == NONE {
            return NONE;
        }
        let (i, j, _) = self.edges[p / 2];
        if p % 2 == 0 {
            i
        } else {
            j
        }
    }

    /// The dual of vertex or blossom `x` now.
    fn value(&mut self, x: usize) -> W {
        let mut out = W::ZERO;
        self.add_value(x, false, &mut out);
        out
    }

    /// `out ± value(x)`. A vertex inside a blossom has its own part, less the (frozen) duals
    /// of the blossoms between it and its top-level blossom, less that one's dual.
    fn add_value(&mut self, x: usize, negate: bool, out: &mut W) {
        if x < self.n && self.in_blossom[x] != x {
            apply(out, &self.dual[x], negate);
            self.refresh_between(x);
            apply(out, &self.between[x], !negate);
            self.add_moving(self.in_blossom[x], !negate, out);
        } else {
            self.add_moving(x, negate, out);
        }
    }

    /// Brings `between[v]` (the sum of the duals of the blossoms holding `v` below its
    /// top-level one) up to date: from the blossom it was last summed up to, if that one
    /// still exists, adding the blossoms formed above it since; else from `v` itself.
    fn refresh_between(&mut self, v: usize) {
        let top = self.in_blossom[v];
        let (mut at, shape) = self.summed_to[v];
        if at == top && self.shape[at] == shape {
            return;
        }
        if at == NONE || self.shape[at] != shape {
            self.between[v] = W::ZERO;
            at = self.parent[v];
        }
        // `at` is an ancestor of `v` (or `top`): add every blossom from it up to `top`.
        while at != top {
            let z = self.dual[at];
            self.between[v].add_in(&z);
            at = self.parent[at];
        }
        self.summed_to[v] = (top, self.shape[top]);
    }

    /// The dual of a vertex standing alone, or of a blossom, now.
    fn moving(&self, x: usize) -> W {
        let mut out = W::ZERO;
        self.add_moving(x, false, &mut out);
        out
    }

    /// `out ± moving(x)`.
    fn add_moving(&self, x: usize, negate: bool, out: &mut W) {
        apply(out, &self.dual[x], negate);
        match self.direction[x].cmp(&0) {
            Ordering::Greater => {
                apply(out, &self.now, negate);
                apply(out, &self.since[x], !negate);
            }
            Ordering::Less => {
                apply(out, &self.now, !negate);
                apply(out, &self.since[x], negate);
            }
            Ordering::Equal => {}
        }
    }

    /// Writes `x`'s dual down and sets the direction it moves in from now (`x` a blossom, or
    /// a vertex standing alone).
    fn set_direction(&mut self, x: usize, direction: i8) {
        self.dual[x] = self.moving(x);
        self.since[x] = self.now;
        self.direction[x] = direction;
    }

    /// Puts `x` in the tree.
    fn mark(&mut self, x: usize) {
        if !self.in_tree[x] {
            self.in_tree[x] = true;
            self.labeled.push(x);
        }
    }

    /// The slack of an edge between two top-level blossoms (doubled).
    fn slack(&mut self, k: usize) -> W {
        let (i, j) = (self.edges[k].0, self.edges[k].1);
        let mut out = W::ZERO;
        self.add_value(i, false, &mut out);
        self.add_value(j, false, &mut out);
        out.sub_in(&self.edges[k].2);
        out.sub_in(&self.edges[k].2);
        out
    }

    /// The event of edge `k`, due once its slack is used up: at the rate of one end in the
    /// tree (`halve` false) or two.
    fn push_edge(&mut self, k: usize, halve: bool) {
        let mut at = self.slack(k);
        if halve {
            at.halve_in();
        }
        at.add_in(&self.now);
        self.push(at, Event::Edge(k));
    }

    fn push(&mut self, at: W, event: Event) {
        self.events += 1;
        if at == self.now {
            // Tight now: no need to order it (most edges of a zero-cost gadget are).
            self.tight.push(event);
            return;
        }
        self.heap.push(at, event);
    }

    /// The vertices of `b` (each counts as an event of work), in the scratch buffer the caller
    /// hands back with [`Matcher::done_with`]: a labeled blossom is walked often, and its
    /// leaves need no allocation each time.
    fn leaves(&mut self, b: usize) -> Vec<usize> {
        let mut out = std::mem::take(&mut self.found);
        let mut stack = std::mem::take(&mut self.walk);
        self.collect_leaves(b, &mut out, &mut stack);
        self.walk = stack;
        self.events += out.len() as u64;
        out
    }

    /// The vertices of `b` into `out`, with `stack` as the walk's scratch.
    fn collect_leaves(&self, b: usize, out: &mut Vec<usize>, stack: &mut Vec<usize>) {
        out.clear();
        stack.clear();
        stack.push(b);
        while let Some(x) = stack.pop() {
            if x < self.n {
                out.push(x);
            } else {
                stack.extend(self.children[x].iter().copied());
            }
        }
    }

    /// Returns a buffer from [`Matcher::leaves`] for reuse.
    fn done_with(&mut self, buffer: Vec<usize>) {
        if buffer.capacity() > self.found.capacity() {
            self.found = buffer;
        }
    }

    /// A greedy matching of the edges tight under the starting duals.
    fn greedy(&mut self) {
        for v in 0..self.n {
            if self.mate[v] != NONE {
                continue;
            }
            for idx in 0..self.neighbours[v].len() {
                let p = self.neighbours[v][idx];
                let w = self.endpoint(p);
                if self.mate[w] == NONE && self.slack(p / 2) == W::ZERO {
                    self.mate[v] = p;
                    self.mate[w] = p ^ 1;
                    break;
                }
            }
        }
    }

    /// Pushes the events of every edge from S-vertex `v` out of its blossom.
    fn scan(&mut self, v: usize) {
        for idx in 0..self.neighbours[v].len() {
            let p = self.neighbours[v][idx];
            let w = self.endpoint(p);
            let bw = self.in_blossom[w];
            if bw == self.in_blossom[v] {
                continue;
            }
            match self.label[bw] {
                S => self.push_edge(p / 2, true),
                FREE_LABEL => self.push_edge(p / 2, false),
                _ => {}
            }
        }
    }

    fn assign_label(&mut self, w: usize, t: u8, p: usize) {
        let b = self.in_blossom[w];
        self.label[b] = t;
        self.label_end[b] = p;
        self.generation[b] += 1;
        self.mark(b);
        // A blossom's vertices move with its dual (see `value`): one write for all of them.
        let up = if b >= self.n { t == S } else { t == T };
        self.set_direction(b, if up { 1 } else { -1 });
        if t == S {
            let leaves = self.leaves(b);
            for &v in &leaves {
                self.scan(v);
            }
            self.done_with(leaves);
        } else {
            if b >= self.n {
                let at = self.now + self.value(b);
                self.push(at, Event::Expand(b, self.generation[b]));
            }
            let base = self.base[b];
            let mate = self.mate[base];
            debug_assert!(mate != NONE);
            self.assign_label(self.endpoint(mate), S, mate ^ 1);
        }
    }

    /// Grows one tree at a time, from the next unmatched vertex, until it reaches another
    /// unmatched vertex, and augments the path between them; `false` if a tree cannot reach
    /// one (no perfect matching), past the budget, or past the deadline. (Growing every tree
    /// at once measured slower on the kernels of pave-only grids: each augmentation
    /// dissolved two trees whose region the others then grew over again.)
    fn grow(&mut self) -> bool {
        let roots: Vec<usize> = (0..self.n).filter(|&v| self.mate[v] == NONE).collect();
        let mut unmatched = roots.len();
        let mut next_root = 0;
        let mut rounds = 0u32;
        while unmatched > 0 {
            self.events += 1;
            rounds = rounds.wrapping_add(1);
            if self.events > self.budget
                || (rounds % 4096 == 0
                    && self
                        .deadline
                        .is_some_and(|d| std::time::Instant::now() >= d))
            {
                return false;
            }
            if self.heap.is_empty() && self.tight.is_empty() {
                // One tree at a time: the next unmatched vertex starts one.
                while next_root < roots.len() && self.mate[roots[next_root]] != NONE {
                    next_root += 1;
                }
                if next_root == roots.len() {
                    return false;
                }
                if self.in_tree[roots[next_root]] {
                    return false; // its tree found no partner
                }
                self.assign_label(roots[next_root], S, NONE);
            }
            let event = if let Some(event) = self.tight.pop() {
                event
            } else {
                let Some(event) = self.heap.pop(&mut self.now) else {
                    return false;
                };
                event
            };
            match event {
                Event::Expand(b, g) => {
                    if self.generation[b] != g
                        || self.parent[b] != NONE
                        || self.label[b] != T
                        || self.base[b] == NONE
                    {
                        continue;
                    }
                    let z = self.value(b);
                    if z > W::ZERO {
                        self.push(self.now + z, Event::Expand(b, g));
                        continue;
                    }
                    self.expand(b);
                }
                Event::Edge(k) => {
                    let (mut i, mut j, _) = self.edges[k];
                    let (mut bi, mut bj) = (self.in_blossom[i], self.in_blossom[j]);
                    if bi == bj {
                        continue;
                    }
                    // The endpoint index of `i` as seen from `j`.
                    let mut p_i = 2 * k;
                    if self.label[bi] != S {
                        if self.label[bj] != S {
                            continue;
                        }
                        std::mem::swap(&mut i, &mut j);
                        std::mem::swap(&mut bi, &mut bj);
                        p_i = 2 * k + 1;
                    }
                    let slack = self.slack(k);
                    match self.label[bj] {
                        S => {
                            if slack > W::ZERO {
                                // Even (every labeled vertex is on one parity): exact.
                                let mut half = slack;
                                half.halve_in();
                                debug_assert!(half + half == slack, "S–S slacks are even");
                                if half + half != slack {
                                    return false;
                                }
                                half.add_in(&self.now);
                                self.push(half, Event::Edge(k));
                                continue;
                            }
                            // Two S-blossoms of the one tree: their paths meet, and the
                            // edge closes a blossom.
                            let base = self.scan_blossom(i, j);
                            debug_assert!(base != NONE, "one tree: S–S edges close blossoms");
                            if base == NONE {
                                return false;
                            }
                            self.add_blossom(base, k);
                        }
                        FREE_LABEL => {
                            if slack > W::ZERO {
                                let mut at = slack;
                                at.add_in(&self.now);
                                self.push(at, Event::Edge(k));
                                continue;
                            }
                            if self.mate[self.base[bj]] == NONE {
                                // An unmatched vertex outside the tree: augment to it.
                                self.label[bj] = S;
                                self.label_end[bj] = NONE;
                                self.mark(bj);
                                self.augment(k);
                                unmatched -= 2;
                                continue;
                            }
                            self.assign_label(j, T, p_i);
                        }
                        _ => {}
                    }
                }
            }
        }
        // Write every dual down: each vertex's whole dual, then each blossom's.
        let vertex_duals: Vec<W> = (0..self.n).map(|v| self.value(v)).collect::<Vec<_>>();
        for x in self.n..2 * self.n {
            self.set_direction(x, 0);
        }
        self.dual[..self.n].copy_from_slice(&vertex_duals);
        true
    }

    /// Augments along tight edge `k` from the tree to an unmatched vertex, ends the tree, and
    /// drops every pending event (the next tree starts afresh).
    fn augment(&mut self, k: usize) {
        self.augment_matching(k);
        self.dissolve();
        self.heap.clear();
        self.tight.clear();
    }

    /// Ends the tree after an augmentation: its duals are written down and its labels
    /// cleared.
    fn dissolve(&mut self) {
        let mut owned = std::mem::take(&mut self.labeled);
        owned.retain(|&x| self.in_tree[x]);
        for &x in &owned {
            self.set_direction(x, 0);
        }
        // (S-blossoms whose dual is zero stay, as in Blossom V: expanding them at the end
        // of every stage, as `mwmatching` does, rebuilt them over the whole region a stage
        // had grown over, most of a matching's time on the gadgets of `tjoin`.)
        for &x in &owned {
            self.label[x] = FREE_LABEL;
            self.label_end[x] = NONE;
            self.in_tree[x] = false;
            self.generation[x] += 1;
        }
        owned.clear();
        self.labeled = owned;
    }

    /// The base of the blossom that tight edge `v`–`w` between two S-blossoms closes (`NONE`
    /// were they in different trees, which with one tree they never are).
    fn scan_blossom(&mut self, mut v: usize, mut w: usize) -> usize {
        let mut path = Vec::new();
        let mut base = NONE;
        while v != NONE || w != NONE {
            if v != NONE {
                let mut b = self.in_blossom[v];
                if self.label[b] & CRUMB != 0 {
                    base = self.base[b];
                    break;
                }
                path.push(b);
                self.label[b] = S | CRUMB;
                if self.label_end[b] == NONE {
                    v = NONE;
                } else {
                    v = self.endpoint(self.label_end[b]);
                    b = self.in_blossom[v];
                    v = self.endpoint(self.label_end[b]);
                }
            }
            if w != NONE {
                std::mem::swap(&mut v, &mut w);
            }
        }
        for b in path {
            self.label[b] = S;
        }
        base
    }

    fn add_blossom(&mut self, base: usize, k: usize) {
        let (mut v, mut w, _) = self.edges[k];
        let bb = self.in_blossom[base];
        let mut bv = self.in_blossom[v];
        let mut bw = self.in_blossom[w];
        let b = self.unused.pop().expect("at most n/2 blossoms");
        self.shape[b] += 1;
        self.base[b] = base;
        self.parent[b] = NONE;
        self.parent[bb] = b;
        let mut path = Vec::new();
        let mut ends = Vec::new();
        while bv != bb {
            self.parent[bv] = b;
            path.push(bv);
            ends.push(self.label_end[bv]);
            v = self.endpoint(self.label_end[bv]);
            bv = self.in_blossom[v];
        }
        path.push(bb);
        path.reverse();
        ends.reverse();
        ends.push(2 * k);
        while bw != bb {
            self.parent[bw] = b;
            path.push(bw);
            ends.push(self.label_end[bw] ^ 1);
            w = self.endpoint(self.label_end[bw]);
            bw = self.in_blossom[w];
        }
        self.label[b] = S;
        self.label_end[b] = self.label_end[bb];
        self.generation[b] += 1;
        self.dual[b] = W::ZERO;
        self.since[b] = self.now;
        self.direction[b] = 0;
        self.set_direction(b, 1);
        self.mark(b);
        // The sub-blossoms stop moving: their duals are written down, and into their
        // vertices' parts (which from now on move with `b`); their T-vertices turn S.
        let mut rescan = Vec::new();
        for &child in &path {
            self.set_direction(child, 0);
            let was_t = self.label[child] == T;
            if was_t {
                let leaves = self.leaves(child);
                rescan.extend_from_slice(&leaves);
                self.done_with(leaves);
            }
        }
        self.children[b] = path;
        self.ends[b] = ends;
        let leaves = self.leaves(b);
        for &leaf in &leaves {
            self.in_blossom[leaf] = b;
        }
        self.done_with(leaves);
        for leaf in rescan {
            self.scan(leaf);
        }
    }

    fn index(len: usize, j: isize) -> usize {
        j.rem_euclid(len as isize) as usize
    }

    fn expand(&mut self, b: usize) {
        // Sums up to `b` are void from here (its vertices' duals are read while relabeling).
        self.shape[b] += 1;
        // Its dual is zero, so its vertices' duals are their parts (less the children's).
        debug_assert!(
            self.moving(b) == W::ZERO,
            "only blossoms with a zero dual expand"
        );
        let children = self.children[b].clone();
        for &s in &children {
            self.parent[s] = NONE;
            self.label[s] = FREE_LABEL;
            self.label_end[s] = NONE;
            self.direction[s] = 0;
            self.since[s] = self.now;
            if s < self.n {
                self.in_blossom[s] = s;
            } else {
                let leaves = self.leaves(s);
                for &leaf in &leaves {
                    self.in_blossom[leaf] = s;
                }
                self.done_with(leaves);
            }
        }
        if self.label[b] == T {
            let len = children.len();
            let entry = self.in_blossom[self.endpoint(self.label_end[b] ^ 1)];
            let mut j = children.iter().position(|&c| c == entry).expect("entry") as isize;
            let (step, trick): (isize, usize) = if j & 1 == 1 {
                j -= len as isize;
                (1, 0)
            } else {
                (-1, 1)
            };
            let end_at = |m: &Self, j: isize| m.ends[b][Self::index(len, j - trick as isize)];
            let mut p = self.label_end[b];
            while j != 0 {
                let t_vertex = self.endpoint(p ^ 1);
                self.assign_label(t_vertex, T, p);
                j += step;
                p = end_at(self, j) ^ trick;
                j += step;
            }
            // The base sub-blossom: T, without stepping to its mate (outside, S already).
            let bv = children[Self::index(len, j)];
            self.label[bv] = T;
            self.label_end[bv] = p;
            self.mark(bv);
            self.generation[bv] += 1;
            if bv >= self.n {
                self.set_direction(bv, -1);
                let at = self.now + self.value(bv);
                self.push(at, Event::Expand(bv, self.generation[bv]));
            } else {
                self.set_direction(bv, 1);
            }
            j += step;
            let mut rest = Vec::new();
            while children[Self::index(len, j)] != entry {
                let bv = children[Self::index(len, j)];
                j += step;
                if self.label[bv] == S {
                    continue;
                }
                self.in_tree[bv] = false;
                self.set_direction(bv, 0);
                let leaves = self.leaves(bv);
                rest.extend_from_slice(&leaves);
                self.done_with(leaves);
            }
            // The unlabeled sub-blossoms may be reached from the tree: their edges to it.
            for v in rest {
                for idx in 0..self.neighbours[v].len() {
                    let p = self.neighbours[v][idx];
                    let w = self.endpoint(p);
                    if self.label[self.in_blossom[w]] == S {
                        self.push_edge(p / 2, false);
                    }
                }
            }
        }
        self.set_direction(b, 0);
        self.label[b] = FREE_LABEL;
        self.label_end[b] = NONE;
        self.children[b].clear();
        self.ends[b].clear();
        self.base[b] = NONE;
        self.dual[b] = W::ZERO;
        self.generation[b] += 1;
        self.in_tree[b] = false;
        self.unused.push(b);
    }

    fn augment_blossom(&mut self, b: usize, v: usize) {
        let mut t = v;
        while self.parent[t] != b {
            t = self.parent[t];
        }
        if t >= self.n {
            self.augment_blossom(t, v);
        }
        let len = self.children[b].len();
        let i = self.children[b]
            .iter()
            .position(|&c| c == t)
            .expect("child");
        let mut j = i as isize;
        let (step, trick): (isize, usize) = if i & 1 == 1 {
            j -= len as isize;
            (1, 0)
        } else {
            (-1, 1)
        };
        while j != 0 {
            j += step;
            let t = self.children[b][Self::index(len, j)];
            let p = self.ends[b][Self::index(len, j - trick as isize)] ^ trick;
            if t >= self.n {
                self.augment_blossom(t, self.endpoint(p));
            }
            j += step;
            let t = self.children[b][Self::index(len, j)];
            if t >= self.n {
                self.augment_blossom(t, self.endpoint(p ^ 1));
            }
            let (a, c) = (self.endpoint(p), self.endpoint(p ^ 1));
            self.mate[a] = p ^ 1;
            self.mate[c] = p;
        }
        self.children[b].rotate_left(i);
        self.ends[b].rotate_left(i);
        self.base[b] = self.base[self.children[b][0]];
        debug_assert_eq!(self.base[b], v);
    }

    fn augment_matching(&mut self, k: usize) {
        let (v, w, _) = self.edges[k];
        for (mut s, mut p) in [(v, 2 * k + 1), (w, 2 * k)] {
            loop {
                let bs = self.in_blossom[s];
                debug_assert_eq!(self.label[bs], S);
                if bs >= self.n {
                    self.augment_blossom(bs, s);
                }
                self.mate[s] = p;
                if self.label_end[bs] == NONE {
                    break;
                }
                let t = self.endpoint(self.label_end[bs]);
                let bt = self.in_blossom[t];
                debug_assert_eq!(self.label[bt], T);
                s = self.endpoint(self.label_end[bt]);
                let j = self.endpoint(self.label_end[bt] ^ 1);
                if bt >= self.n {
                    self.augment_blossom(bt, j);
                }
                self.mate[j] = self.label_end[bt];
                p = self.label_end[bt] ^ 1;
            }
        }
    }

    /// The certificate of the module doc, on the written-down duals.
    fn certified(&self) -> bool {
        let n = self.n;
        if (0..n).any(|v| self.mate[v] == NONE || self.endpoint(self.mate[v] ^ 1) != v) {
            return false;
        }
        // Σ z over a blossom and the blossoms above it, and each node's depth.
        let mut above = vec![W::ZERO; 2 * n];
        let mut depth = vec![0usize; 2 * n];
        let order: Vec<usize> = {
            // Top-down: each blossom after its parent.
            let mut order = Vec::new();
            let roots: Vec<usize> = (0..2 * n)
                .filter(|&x| self.parent[x] == NONE && (x < n || self.base[x] != NONE))
                .collect();
            let mut stack = roots;
            while let Some(x) = stack.pop() {
                order.push(x);
                if x >= n {
                    stack.extend(self.children[x].iter().copied());
                }
            }
            order
        };
        for &x in &order {
            let (up, d) = match self.parent[x] {
                NONE => (W::ZERO, 0),
                p => (above[p], depth[p] + 1),
            };
            depth[x] = d;
            above[x] = if x >= n {
                if self.dual[x] < W::ZERO {
                    return false;
                }
                up + self.dual[x]
            } else {
                up
            };
        }
        let common = |mut a: usize, mut b: usize| -> W {
            // The innermost blossom holding both leaves, as the sum above it.
            while depth[a] > depth[b] {
                a = self.parent[a];
            }
            while depth[b] > depth[a] {
                b = self.parent[b];
            }
            while a != b {
                a = self.parent[a];
                b = self.parent[b];
                if a == NONE || b == NONE {
                    return W::ZERO;
                }
            }
            if a < n {
                W::ZERO
            } else {
                above[a]
            }
        };
        for (k, &(i, j, w)) in self.edges.iter().enumerate() {
            if i == j {
                continue;
            }
            let z = common(i, j);
            let s = self.dual[i] + self.dual[j] + z + z - (w + w);
            if s < W::ZERO {
                return false;
            }
            let matched = self.mate[i] == 2 * k + 1 && self.mate[j] == 2 * k;
            if matched && s != W::ZERO {
                return false;
            }
        }
        // A blossom with a positive dual is full: one vertex matched out of it.
        for b in n..2 * n {
            if self.base[b] == NONE || self.dual[b] == W::ZERO {
                continue;
            }
            let mut leaves = Vec::new();
            self.collect_leaves(b, &mut leaves, &mut Vec::new());
            let inside = |x: usize| {
                let mut y = x;
                while y != NONE && y != b {
                    y = self.parent[y];
                }
                y == b
            };
            let out = leaves
                .iter()
                .filter(|&&v| !inside(self.endpoint(self.mate[v])))
                .count();
            if out != 1 {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::intervals::testing::Rng;

    /// The least cost of a perfect matching, by brute force.
    fn brute(n: usize, edges: &[(usize, usize, i64)]) -> Option<i64> {
        fn go(used: &mut Vec<bool>, edges: &[(usize, usize, i64)], n: usize) -> Option<i64> {
            let Some(v) = (0..n).find(|&v| !used[v]) else {
                return Some(0);
            };
            used[v] = true;
            let mut best: Option<i64> = None;
            for &(a, b, w) in edges {
                let other = if a == v {
                    b
                } else if b == v {
                    a
                } else {
                    continue;
                };
                if other == v || used[other] {
                    continue;
                }
                used[other] = true;
                if let Some(rest) = go(used, edges, n) {
                    best = Some(best.map_or(rest + w, |x: i64| x.min(rest + w)));
                }
                used[other] = false;
            }
            used[v] = false;
            best
        }
        go(&mut vec![false; n], edges, n)
    }

    fn cost(edges: &[(usize, usize, i64)], mate: &[usize]) -> i64 {
        // The cheapest edge between each matched pair (parallel edges may differ).
        let mut total = 0;
        for v in 0..mate.len() {
            let u = mate[v];
            assert_eq!(mate[u], v);
            if v < u {
                total += edges
                    .iter()
                    .filter(|&&(a, b, _)| (a, b) == (v, u) || (a, b) == (u, v))
                    .map(|e| e.2)
                    .min()
                    .expect("matched along an edge");
            }
        }
        total
    }

    /// Random small graphs, sparse and dense, with ties and parallel edges: the matching is
    /// perfect, its cost is brute force's least, and the certificate holds (`debug_assert`).
    #[test]
    fn the_matching_is_the_brute_force_optimum() {
        let mut rng = Rng::new(0xb10550);
        let mut matched = 0;
        for case in 0..4000 {
            let n = 2 * rng.range(1, 6) as usize;
            let density = rng.range(1, 4);
            let spread = [1, 3, 20, 1000][rng.range(0, 3) as usize];
            let mut edges = Vec::new();
            for a in 0..n {
                for b in a + 1..n {
                    if rng.range(0, 4) < density {
                        edges.push((a, b, rng.range(0, spread) as i64));
                        if rng.range(0, 9) == 0 {
                            edges.push((b, a, rng.range(0, spread) as i64));
                        }
                    }
                }
            }
            let want = brute(n, &edges);
            let got = min_cost_perfect(n, &edges, &mut u64::MAX.clone(), None);
            match (want, got) {
                (None, None) => {}
                (Some(w), Some(mate)) => {
                    matched += 1;
                    assert_eq!(cost(&edges, &mate), w, "case {case}: {n} {edges:?}");
                }
                (w, g) => panic!("case {case}: want {w:?}, got {g:?}: {n} {edges:?}"),
            }
        }
        assert!(matched > 2500, "{matched}");
    }

    /// Larger random graphs (up to 400 vertices, a few edges each): perfect and certified,
    /// and the same cost as the dense `O(V³)` matching of `integer-blossom`.
    #[test]
    fn large_sparse_graphs_match_the_dense_algorithm() {
        let mut rng = Rng::new(0x5ba25e);
        for case in 0..60 {
            let n = 2 * rng.range(10, 200) as usize;
            let mut edges = Vec::new();
            // A ring keeps a perfect matching; chords make odd cycles (blossoms).
            for a in 0..n {
                edges.push((a, (a + 1) % n, rng.range(0, 50) as i64));
            }
            for _ in 0..n {
                let a = rng.range(0, n as u64 - 1) as usize;
                let b = rng.range(0, n as u64 - 1) as usize;
                if a != b {
                    edges.push((a, b, rng.range(0, 50) as i64));
                }
            }
            let mate = min_cost_perfect(n, &edges, &mut u64::MAX.clone(), None)
                .expect("a ring has a perfect matching");
            let inf = i64::MAX / 16;
            let mut dense = vec![inf; n * n];
            for &(a, b, w) in &edges {
                for (x, y) in [(a, b), (b, a)] {
                    dense[x * n + y] = dense[x * n + y].min(w);
                }
            }
            let other = integer_blossom::min_weight_perfect_matching(&dense, n);
            let want: i64 = (0..n)
                .filter(|&v| v < other[v])
                .map(|v| dense[v * n + other[v]])
                .sum();
            assert_eq!(cost(&edges, &mate), want, "case {case}");
        }
    }
}
