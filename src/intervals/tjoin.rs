//! The exact least-cost T-join of one connected component of a parity block, under the ranked
//! cost of `docs/solver.md` (levels first, then the tie-break), for the components where the
//! level-by-level method of [`super::parity`] meets a tie.
//!
//! In: the component's nodes (rows, and `FREE` as an ordinary node whose parity the caller has
//! made even overall), its arcs (one unit step each: the levels it adds and removes, its variable
//! and direction) and the set `T` of odd nodes. Out ([`solve`]): the arcs of the unique least
//! join, or `None` when the work budget or the deadline runs out first (the caller then keeps its
//! unproven join and says so).
//!
//! # The method (Edmonds–Johnson)
//! 1. **Exact reductions**, repeated until none applies: a node with one arc takes it iff the
//!    node is odd; a node with two arcs that is even turns them into one arc (both or neither); an
//!    odd one takes the cheaper and turns the pair into one arc that *switches* to the dearer at
//!    the difference of their costs; of parallel arcs only the cheaper can be in a join; an arc
//!    for which a path of other arcs is cheaper is in no least join; a bridge is taken iff the
//!    side it cuts off holds an odd number of odd nodes. What is left, the kernel, has every
//!    node on at least three arcs.
//! 2. For each connected part of the kernel, a **minimum-cost perfect matching** on the kernel
//!    itself ([`gadget_matching`]: a port per arc end, paired at no cost inside each node,
//!    so that the matchings are the joins), by the sparse blossom algorithm of
//!    [`super::matching`], whose certificate is checked. Its work is bounded per block
//!    ([`MATCHING_BUDGET`]); a part beyond it is left to the caller, unproven.
//!
//! # The cost as one integer
//! A join's cost is a vector: a count per deviation level (highest first), then the tie-break
//! (`±ε^i` per variable that moves, smaller `i` first). Over sets of kernel arcs it is encoded
//! exactly as one wide integer: each level rank gets a field wide enough for any sum of counts,
//! above all tie-break bits; and because kernel arcs stand for disjoint sets of variables, two
//! joins compare on the tie-break by the arc holding the smallest variable where they differ,
//! so arc `k` needs only one bit, `±2^pos(k)`, at the position of its smallest variable's rank
//! among the arcs. Every arc costs more than nothing, so the matching works on these integers as
//! on any non-negative weights, and distinct joins have distinct costs: the optimum is unique,
//! which is the tie-break of the general path.

use super::network;
use crate::intervals::problem::UnionFind;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// One unit step of the component, as [`solve`] sees it.
#[derive(Debug, Clone)]
pub(crate) struct Arc {
    pub a: usize,
    pub b: usize,
    /// `(rank, coefficient)`: +1 at the deviation it moves to, −1 at the one it leaves.
    pub levels: Vec<(usize, i64)>,
    /// The variable's index in the block (its tie-break rank: smaller weighs more).
    pub var: usize,
    /// +1 or −1: what taking the step does to the variable.
    pub delta: i64,
}

/// A live arc of the reduced graph: what taking it changes.
#[derive(Debug, Clone)]
struct KernelArc {
    a: usize,
    b: usize,
    /// Count change per rank (see [`Counts`]).
    level: Counts,
    /// The input arcs whose membership flips when this arc is taken.
    toggles: Vec<usize>,
    /// The smallest variable among the toggles, and what taking this arc does to it.
    lead: (usize, i64),
    alive: bool,
}

impl KernelArc {
    /// The end of this arc that is not `v`.
    fn across(&self, v: usize) -> usize {
        if self.a == v {
            self.b
        } else {
            self.a
        }
    }
}

/// The lexicographic comparison of two kernel arcs' costs (disjoint toggles).
fn cmp_arcs(x: &KernelArc, y: &KernelArc) -> Ordering {
    cmp_costs((&x.level, x.lead), (&y.level, y.lead))
}

/// Count changes per rank, sparse: `(rank, count)` with no zero count, highest rank first,
/// the form of [`network::Cost`]'s levels, so that [`network::merge`] adds them and
/// [`network::first_difference`] compares them. A merged arc or a path changes few of a
/// component's hundreds of ranks, and the reductions' path searches copy these at every step
/// (dense, they were most of a pave grid's solve).
type Counts = Vec<(u32, i32)>;

/// `a − b`.
fn minus(a: &[(u32, i32)], b: &[(u32, i32)]) -> Counts {
    let negated: Counts = b.iter().map(|&(r, c)| (r, -c)).collect();
    network::merge(a, &negated, true)
}

/// The counts of `(rank, coefficient)` pairs, summed per rank.
fn counts_of(pairs: &[(usize, i64)]) -> Counts {
    // (`merge` drops a sum that cancels, not a zero it is given.)
    pairs
        .iter()
        .filter(|&&(_, c)| c != 0)
        .fold(Vec::new(), |sum, &(r, c)| {
            let rank = u32::try_from(r).expect("ranks fit in 32 bits");
            network::merge(
                &sum,
                &[(rank, i32::try_from(c).expect("a unit step's count"))],
                true,
            )
        })
}

/// The comparison of two costs given as count changes per rank and leading variable (exact for
/// disjoint sets of variables): the highest rank that differs, then the smaller leading
/// variable, which makes its side dearer when it raises it.
fn cmp_costs(x: (&[(u32, i32)], (usize, i64)), y: (&[(u32, i32)], (usize, i64))) -> Ordering {
    match network::first_difference(x.0, &[], y.0, true) {
        Ordering::Equal => {}
        other => return other,
    }
    match x.1 .0.cmp(&y.1 .0) {
        Ordering::Less => x.1 .1.cmp(&0),
        Ordering::Greater => 0.cmp(&y.1 .1),
        Ordering::Equal => Ordering::Equal,
    }
}

/// The work the matchings of one block may take, in events times the words of their wide
/// integers (an event, an edge met, a vertex of a blossom relabeled or a blossom expanded,
/// costs a few wide additions), the reductions' path searches included: about 10 s on the
/// 2-core machine of `BENCHMARKS.md`, whose matcher did 1.9·10⁹ of them a second and whose
/// pruning was charged 1.1·10⁹ a second on e-pave-10000 (less where the solve's deadline comes
/// first). That model's one tied component took 8·10⁹, half of this: a budget at the edge of
/// what a model needs turns a small change of the accounting into a lost proof. A part beyond
/// what is left keeps the level method's join, not proven, so that a solve's time stays
/// bounded.
pub(crate) const MATCHING_BUDGET: u64 = 16_000_000_000;

/// The most rank counts (arcs × ranks) a component may carry into the reductions; see
/// [`solve`].
const MOST_LEVELS: u128 = 4_000_000;

/// What the matchings of one block may still take: work (see [`MATCHING_BUDGET`]) and time.
pub(crate) struct Budget {
    pub left: u64,
    pub deadline: Option<std::time::Instant>,
}

impl Budget {
    /// Whether the deadline has passed: then no further search starts (a component's
    /// reductions and pruning run for seconds on a large kernel, and the caller keeps its
    /// join, not proven).
    pub(crate) fn late(&self) -> bool {
        self.deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
    }
}

/// The least-cost join (see the module doc), `None` when the budget runs out or the
/// component has no join (an odd number of odd nodes somewhere).
pub(crate) fn solve(
    nodes: usize,
    arcs: &[Arc],
    t: &[bool],
    ranks: usize,
    budget: &mut Budget,
) -> Option<Vec<usize>> {
    // The reductions and their path searches work on every arc's counts and are not under
    // the budget: past this much, the component is left to the caller unproven (the
    // reductions alone ran for minutes on a pave-only strip of 100,000 curves; a pave-only
    // grid of 10,000 curves has components of 3.3·10⁶; larger ones are not settled yet).
    if budget.left == 0 || budget.late() || (ranks as u128) * (arcs.len() as u128) > MOST_LEVELS {
        return None;
    }
    let mut t = t.to_vec();
    let mut chosen = vec![false; arcs.len()];
    let mut kernel: Vec<KernelArc> = Vec::with_capacity(arcs.len());
    let mut adjacency: Vec<Vec<usize>> = vec![Vec::new(); nodes];
    for (i, arc) in arcs.iter().enumerate() {
        if arc.a == arc.b {
            continue; // flips no parity and costs more than nothing
        }
        let level = counts_of(&arc.levels);
        adjacency[arc.a].push(kernel.len());
        adjacency[arc.b].push(kernel.len());
        kernel.push(KernelArc {
            a: arc.a,
            b: arc.b,
            level,
            toggles: vec![i],
            lead: (arc.var, arc.delta),
            alive: true,
        });
    }
    // Reductions, then arcs that a cheaper path replaces, until neither finds anything (or
    // for a bounded number of rounds: pruning only shrinks the matching, each round a pass
    // over every arc).
    reduce(&mut kernel, &mut adjacency, &mut t, &mut chosen)?;
    for _ in 0..PRUNE_ROUNDS {
        if budget.late() {
            return None;
        }
        let pruned = prune_dominated(&mut kernel, &adjacency, budget)?;
        let cut = cut_bridges(&mut kernel, &adjacency, &mut t, &mut chosen);
        if !pruned && !cut {
            break;
        }
        reduce(&mut kernel, &mut adjacency, &mut t, &mut chosen)?;
    }
    // The reductions can split the kernel: each connected part is matched on its own.
    for (part, odd) in kernel_parts(&kernel, &t) {
        if budget.left == 0 || budget.late() || odd.len() % 2 == 1 {
            return None;
        }
        let (sub, sub_adjacency, local_odd) = restrict(&kernel, &part, &odd);
        let taken = match_odd_nodes(&sub, &sub_adjacency, &local_odd, budget)?;
        for k in taken {
            take(&sub[k], &mut chosen);
        }
    }
    Some((0..arcs.len()).filter(|&i| chosen[i]).collect())
}

/// The connected parts of the live kernel that hold odd nodes: each part's live arcs and its
/// odd nodes, in order of their smallest node.
fn kernel_parts(kernel: &[KernelArc], t: &[bool]) -> Vec<(Vec<usize>, Vec<usize>)> {
    let mut uf = UnionFind::new(t.len());
    for arc in kernel.iter().filter(|k| k.alive) {
        uf.union(arc.a, arc.b);
    }
    let mut slot: HashMap<usize, usize> = HashMap::new();
    let mut parts: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for v in (0..t.len()).filter(|&v| t[v]) {
        let root = uf.find(v);
        let i = *slot.entry(root).or_insert_with(|| {
            parts.push((Vec::new(), Vec::new()));
            parts.len() - 1
        });
        parts[i].1.push(v);
    }
    for (k, arc) in kernel.iter().enumerate().filter(|(_, k)| k.alive) {
        if let Some(&i) = slot.get(&uf.find(arc.a)) {
            parts[i].0.push(k);
        }
    }
    parts
}

/// One part of the kernel on its own: its arcs, renumbered nodes and adjacency, and its odd
/// nodes in the new numbering.
fn restrict(
    kernel: &[KernelArc],
    part: &[usize],
    odd: &[usize],
) -> (Vec<KernelArc>, Vec<Vec<usize>>, Vec<usize>) {
    let mut local: HashMap<usize, usize> = HashMap::new();
    let number = |v: usize, local: &mut HashMap<usize, usize>| {
        let n = local.len();
        *local.entry(v).or_insert(n)
    };
    for &v in odd {
        number(v, &mut local);
    }
    let mut sub = Vec::with_capacity(part.len());
    for &k in part {
        let mut arc = kernel[k].clone();
        arc.a = number(arc.a, &mut local);
        arc.b = number(arc.b, &mut local);
        sub.push(arc);
    }
    let mut adjacency = vec![Vec::new(); local.len()];
    for (k, arc) in sub.iter().enumerate() {
        adjacency[arc.a].push(k);
        adjacency[arc.b].push(k);
    }
    (sub, adjacency, (0..odd.len()).collect())
}

/// Step 1 of the module doc, in place; `None` if a node is left odd with no arc.
fn reduce(
    kernel: &mut Vec<KernelArc>,
    adjacency: &mut [Vec<usize>],
    t: &mut [bool],
    chosen: &mut [bool],
) -> Option<()> {
    let nodes = adjacency.len();
    let mut queue: Vec<usize> = (0..nodes).collect();
    let mut queued = vec![true; nodes];
    let live = |adjacency: &mut [Vec<usize>], kernel: &[KernelArc], v: usize| {
        adjacency[v].retain(|&k| kernel[k].alive);
        adjacency[v].clone()
    };
    loop {
        while let Some(v) = queue.pop() {
            queued[v] = false;
            let incident = live(adjacency, kernel, v);
            match incident.as_slice() {
                [] if t[v] => return None,
                [] => {}
                [k] => {
                    let u = kernel[*k].across(v);
                    if t[v] {
                        take(&kernel[*k], chosen);
                        t[v] = false;
                        t[u] ^= true;
                    }
                    kernel[*k].alive = false;
                    enqueue(&mut queue, &mut queued, u);
                }
                [k1, k2] => {
                    let (a, b) = (kernel[*k1].across(v), kernel[*k2].across(v));
                    let (cheap, dear) = if cmp_arcs(&kernel[*k1], &kernel[*k2]).is_le() {
                        (*k1, *k2)
                    } else {
                        (*k2, *k1)
                    };
                    kernel[*k1].alive = false;
                    kernel[*k2].alive = false;
                    if a == b {
                        // Parallel: at most the cheaper, and only to fix this node.
                        if t[v] {
                            take(&kernel[cheap], chosen);
                            t[v] = false;
                            t[a] ^= true;
                        }
                        enqueue(&mut queue, &mut queued, a);
                        continue;
                    }
                    let merged = if t[v] {
                        // Take the cheaper; the new arc switches to the dearer.
                        take(&kernel[cheap], chosen);
                        t[v] = false;
                        let end = kernel[cheap].across(v);
                        t[end] ^= true;
                        let (c, d) = (&kernel[cheap], &kernel[dear]);
                        let level = minus(&d.level, &c.level);
                        let lead = if c.lead.0 < d.lead.0 {
                            (c.lead.0, -c.lead.1)
                        } else {
                            d.lead
                        };
                        (level, lead)
                    } else {
                        let (c, d) = (&kernel[cheap], &kernel[dear]);
                        let level = network::merge(&d.level, &c.level, true);
                        (level, c.lead.min(d.lead))
                    };
                    let mut toggles = std::mem::take(&mut kernel[cheap].toggles);
                    toggles.append(&mut kernel[dear].toggles);
                    let id = kernel.len();
                    kernel.push(KernelArc {
                        a,
                        b,
                        level: merged.0,
                        toggles,
                        lead: merged.1,
                        alive: true,
                    });
                    adjacency[a].push(id);
                    adjacency[b].push(id);
                    enqueue(&mut queue, &mut queued, a);
                    enqueue(&mut queue, &mut queued, b);
                }
                _ => {}
            }
        }
        // Parallel arcs between nodes of degree three or more: keep the cheaper.
        let mut best: HashMap<(usize, usize), usize> = HashMap::new();
        let mut changed = false;
        for k in 0..kernel.len() {
            if !kernel[k].alive {
                continue;
            }
            let key = (kernel[k].a.min(kernel[k].b), kernel[k].a.max(kernel[k].b));
            match best.get(&key).copied() {
                None => {
                    best.insert(key, k);
                }
                Some(j) => {
                    let drop = if cmp_arcs(&kernel[k], &kernel[j]).is_lt() {
                        best.insert(key, k);
                        j
                    } else {
                        k
                    };
                    kernel[drop].alive = false;
                    changed = true;
                    enqueue(&mut queue, &mut queued, key.0);
                    enqueue(&mut queue, &mut queued, key.1);
                }
            }
        }
        if !changed {
            return Some(());
        }
    }
}

/// Puts `u` on the queue of nodes to look at again, unless it is there.
fn enqueue(queue: &mut Vec<usize>, queued: &mut [bool], u: usize) {
    if !queued[u] {
        queued[u] = true;
        queue.push(u);
    }
}

/// Takes `arc`: flips the membership of the input arcs it stands for.
fn take(arc: &KernelArc, chosen: &mut [bool]) {
    for &i in &arc.toggles {
        chosen[i] ^= true;
    }
}

/// Step 2: the kernel arcs of the least join of the odd nodes, with the cost in the narrowest
/// wide integer that holds it.
fn match_odd_nodes(
    kernel: &[KernelArc],
    adjacency: &[Vec<usize>],
    odd: &[usize],
    budget: &mut Budget,
) -> Option<Vec<usize>> {
    let (layout, bits) = layout(kernel, odd.len());
    macro_rules! with_width {
        ($($n:literal),*) => {
            $(if bits < 64 * $n - 8 {
                return gadget_matching::<$n>(kernel, adjacency, odd, &layout, budget);
            })*
        };
    }
    // Widths about 1.25–1.5 apart: the work grows with the width, and a cost of 8,323 bits
    // (e-pave-10000) took 256 words where 144 hold it.
    with_width!(2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 144, 160, 192, 224, 256);
    None
}

/// Where each live arc's cost goes in the wide integer, and how many bits the sums of up to
/// `terms` sets of live arcs need.
fn layout(kernel: &[KernelArc], terms: usize) -> (Layout, usize) {
    let live: Vec<usize> = (0..kernel.len()).filter(|&k| kernel[k].alive).collect();
    // (Ranks above every live arc's highest take no room, so they need no field.)
    let ranks = live
        .iter()
        .filter_map(|&k| kernel[k].level.first())
        .map(|&(r, _)| r as usize + 1)
        .max()
        .unwrap_or(0);
    let mut totals = vec![0i64; ranks];
    for &k in &live {
        for &(r, c) in &kernel[k].level {
            totals[r as usize] += i64::from(c).abs();
        }
    }
    // Tie-break bits: one per live arc, the smallest leading variable highest.
    let mut by_lead = live.clone();
    by_lead.sort_by_key(|&k| kernel[k].lead.0);
    let mut position = vec![0usize; kernel.len()];
    for (i, &k) in by_lead.iter().enumerate() {
        position[k] = by_lead.len() - 1 - i;
    }
    // A rank's field holds any difference of two sums of its counts over sets of live arcs,
    // with its sign; ranks no live arc changes take no room.
    let base = live.len() + 2;
    let mut offset = Vec::with_capacity(ranks);
    let mut top = base;
    for &total in &totals {
        offset.push(top);
        if total > 0 {
            top += (u64::BITS - total.unsigned_abs().leading_zeros()) as usize + 2;
        }
    }
    let bits = top + 16 + 2 * (usize::BITS - terms.leading_zeros()) as usize;
    (Layout { position, offset }, bits)
}

/// Each arc's cost as a wide integer (zero for dead arcs).
fn costs<const N: usize>(kernel: &[KernelArc], layout: &Layout) -> Vec<Wide<N>> {
    kernel
        .iter()
        .enumerate()
        .map(|(k, arc)| {
            if !arc.alive {
                return Wide::ZERO;
            }
            let mut w = Wide::ZERO;
            for &(r, c) in &arc.level {
                w.add_shifted(i64::from(c), layout.offset[r as usize]);
            }
            w.add_shifted(arc.lead.1, layout.position[k]);
            debug_assert!(w > Wide::ZERO, "every arc costs more than nothing");
            w
        })
        .collect()
}

/// The cost of a path of kernel arcs as far as [`prune_dominated`] needs it: the count change
/// per rank, and the smallest leading variable with what the path does to it. Against a single
/// arc not on the path this is the exact comparison ([`cmp_arcs`]: disjoint variables); between
/// two paths it is only a consistent order for the search, which can cost completeness, never
/// soundness.
#[derive(Clone, PartialEq, Eq)]
struct PathCost {
    level: Counts,
    lead: (usize, i64),
}

impl PathCost {
    /// The empty path: no change, and a leading variable after every real one.
    fn empty() -> PathCost {
        PathCost {
            level: Vec::new(),
            lead: (usize::MAX, 0),
        }
    }
    fn plus(&self, arc: &KernelArc) -> PathCost {
        PathCost {
            level: network::merge(&self.level, &arc.level, true),
            lead: self.lead.min(arc.lead),
        }
    }
    /// Against one arc not on the path: exact ([`cmp_costs`]).
    fn cmp_arc(&self, arc: &KernelArc) -> Ordering {
        cmp_costs((&self.level, self.lead), (&arc.level, arc.lead))
    }
}

impl Ord for PathCost {
    fn cmp(&self, other: &Self) -> Ordering {
        cmp_costs((&self.level, self.lead), (&other.level, other.lead))
    }
}

impl PartialOrd for PathCost {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Settles every bridge of the live kernel (an arc whose removal disconnects its part): a join
/// takes it iff the side it cuts off holds an odd number of odd nodes. Nested bridges do not
/// change each other's sides' parity (both ends of a deeper one lie on one side), so all are
/// decided from one depth-first search. Returns whether there was any.
fn cut_bridges(
    kernel: &mut [KernelArc],
    adjacency: &[Vec<usize>],
    t: &mut [bool],
    chosen: &mut [bool],
) -> bool {
    let nodes = adjacency.len();
    let mut order = vec![usize::MAX; nodes];
    let mut low = vec![0usize; nodes];
    let mut odd_below = t.to_vec();
    let mut bridges: Vec<(usize, bool)> = Vec::new();
    let mut clock = 0;
    for root in 0..nodes {
        if order[root] != usize::MAX {
            continue;
        }
        order[root] = clock;
        low[root] = clock;
        clock += 1;
        // (node, the arc it was reached by, next adjacency index)
        let mut stack = vec![(root, usize::MAX, 0usize)];
        while let Some(&mut (v, via, ref mut next)) = stack.last_mut() {
            if let Some(&k) = adjacency[v].get(*next) {
                *next += 1;
                if k == via || !kernel[k].alive {
                    continue;
                }
                let w = kernel[k].across(v);
                if order[w] == usize::MAX {
                    order[w] = clock;
                    low[w] = clock;
                    clock += 1;
                    stack.push((w, k, 0));
                } else {
                    low[v] = low[v].min(order[w]);
                }
                continue;
            }
            stack.pop();
            if let Some(&(parent, _, _)) = stack.last() {
                low[parent] = low[parent].min(low[v]);
                odd_below[parent] ^= odd_below[v];
                if low[v] > order[parent] {
                    bridges.push((via, odd_below[v]));
                }
            }
        }
    }
    for &(k, take_it) in &bridges {
        if take_it {
            take(&kernel[k], chosen);
            t[kernel[k].a] ^= true;
            t[kernel[k].b] ^= true;
        }
        kernel[k].alive = false;
    }
    !bridges.is_empty()
}

/// What one node settled by [`prune_dominated`]'s searches takes of the block's budget.
const PRUNE_NODE_WORK: u64 = 1_000;

/// How many rounds of pruning and reductions run at most.
const PRUNE_ROUNDS: usize = 16;

/// How many nodes one search for a cheaper path may settle before it gives up (and the arc
/// stays: pruning is only a speed-up, the matching is exact either way).
const PRUNE_SEARCH_NODES: usize = 64;

/// Removes every live arc for which a path of other live arcs between its ends is cheaper: no
/// least join uses it (swapping it for the path would cost less). Returns whether any went,
/// or `None` once the block's budget is spent (the component is then left unproven).
fn prune_dominated(
    kernel: &mut [KernelArc],
    adjacency: &[Vec<usize>],
    budget: &mut Budget,
) -> Option<bool> {
    let mut removed = false;
    let mut best: HashMap<usize, PathCost> = HashMap::new();
    for k in 0..kernel.len() {
        if !kernel[k].alive {
            continue;
        }
        // A search costs microseconds (tens of them in a debug build), the clock tens of
        // nanoseconds: the deadline is looked at before each.
        if budget.late() {
            return None;
        }
        let (from, to) = (kernel[k].a, kernel[k].b);
        best.clear();
        // The empty path is cheaper than any other, so no path back to `from` is kept.
        let start = PathCost::empty();
        best.insert(from, start.clone());
        let mut heap = BinaryHeap::new();
        heap.push(std::cmp::Reverse((start, from)));
        let mut settled = 0;
        while let Some(std::cmp::Reverse((d, v))) = heap.pop() {
            if settled == PRUNE_SEARCH_NODES {
                break;
            }
            if best.get(&v).is_some_and(|b| *b < d) {
                continue;
            }
            if v == to {
                // A path of other arcs, cheaper than this arc on the exact comparison.
                kernel[k].alive = false;
                removed = true;
                break;
            }
            // (The search's own start does not count against its budget.)
            settled += usize::from(v != from);
            // Each node settled costs about as much as 1,000 word-events of a matching.
            budget.left = budget.left.checked_sub(PRUNE_NODE_WORK)?;
            for &j in &adjacency[v] {
                if j == k || !kernel[j].alive {
                    continue;
                }
                let u = kernel[j].across(v);
                let nd = d.plus(&kernel[j]);
                if nd.cmp_arc(&kernel[k]).is_lt() && best.get(&u).is_none_or(|b| nd < *b) {
                    best.insert(u, nd.clone());
                    heap.push(std::cmp::Reverse((nd, u)));
                }
            }
        }
    }
    Some(removed)
}

/// Where each part of a kernel arc's cost sits in the wide integer.
struct Layout {
    /// The tie-break bit of each live arc.
    position: Vec<usize>,
    /// The lowest bit of each rank's field, all above the tie-break bits.
    offset: Vec<usize>,
}

#[cfg(test)]
thread_local! {
    /// How many matchings ran on this thread (tests check that the matching, not only the
    /// reductions, was exercised).
    static MATCHINGS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// The least join of one kernel part as a minimum-cost perfect matching on the kernel itself
/// (no shortest paths between odd nodes): every node becomes one *port* per arc end, plus a
/// dummy when its degree and its parity differ, with the ports and the dummy joined pairwise at
/// no cost, and each arc joins its two ports at its cost. A perfect matching takes an arc where
/// it matches the arc's ports, and pairs the ports it does not take at each node, which can be
/// done exactly when the node's taken arcs have its parity: the matchings are the joins, at
/// their costs. A node of more than [`GADGET_DEGREE`] arcs is first split into a path of nodes
/// joined by arcs of no cost (parity moves along them freely), so that no node's pairwise
/// edges grow with the square of its degree. `None` if the matching's certificate fails.
fn gadget_matching<const N: usize>(
    kernel: &[KernelArc],
    adjacency: &[Vec<usize>],
    odd: &[usize],
    layout: &Layout,
    budget: &mut Budget,
) -> Option<Vec<usize>> {
    #[cfg(test)]
    MATCHINGS.with(|m| m.set(m.get() + 1));
    let cost = costs::<N>(kernel, layout);
    let mut parity = vec![false; adjacency.len()];
    for &v in odd {
        parity[v] = true;
    }
    // The split graph: arcs (ends, cost, the kernel arc or none) and each node's arcs.
    let mut arcs: Vec<(usize, usize, Wide<N>, Option<usize>)> = Vec::new();
    let mut incident: Vec<Vec<usize>> = Vec::new();
    let mut odd_split: Vec<bool> = Vec::new();
    const NONE: usize = usize::MAX;
    // Per kernel arc, the split nodes its ends `a` and `b` are on.
    let mut end_node = vec![[NONE; 2]; kernel.len()];
    for (v, around) in adjacency.iter().enumerate() {
        let live: Vec<usize> = around
            .iter()
            .copied()
            .filter(|&k| kernel[k].alive)
            .collect();
        let chunks: Vec<&[usize]> = if live.len() <= GADGET_DEGREE {
            vec![&live[..]]
        } else {
            live.chunks(2).collect()
        };
        let first = incident.len();
        for (c, chunk) in chunks.iter().enumerate() {
            let node = incident.len();
            incident.push(Vec::new());
            odd_split.push(c == 0 && parity[v]);
            for &k in *chunk {
                let side = usize::from(kernel[k].a != v || end_node[k][0] != NONE);
                end_node[k][side] = node;
            }
            if c > 0 {
                incident[node - 1].push(arcs.len());
                incident[node].push(arcs.len());
                arcs.push((node - 1, node, Wide::ZERO, None));
            }
        }
        debug_assert!(incident.len() > first || live.is_empty());
    }
    for (k, arc) in kernel.iter().enumerate() {
        if !arc.alive {
            continue;
        }
        let [a, b] = end_node[k];
        incident[a].push(arcs.len());
        incident[b].push(arcs.len());
        arcs.push((a, b, cost[k], Some(k)));
    }
    // Ports and dummies, and the matching's edges.
    let mut vertices = 0;
    // Per split arc, the ports of its two ends.
    let mut port = vec![[NONE; 2]; arcs.len()];
    let mut edges: Vec<(usize, usize, Wide<N>)> = Vec::new();
    for (x, around) in incident.iter().enumerate() {
        let first = vertices;
        for &e in around {
            let side = usize::from(arcs[e].0 != x || port[e][0] != NONE);
            port[e][side] = vertices;
            vertices += 1;
        }
        if (around.len() + usize::from(odd_split[x])) % 2 == 1 {
            vertices += 1; // the dummy
        }
        for p in first..vertices {
            for q in p + 1..vertices {
                edges.push((p, q, Wide::ZERO));
            }
        }
    }
    let mut arc_edge = Vec::with_capacity(arcs.len());
    for (&(_, _, w, _), &[p, q]) in arcs.iter().zip(&port) {
        arc_edge.push((p, q));
        edges.push((p, q, w));
    }
    // The budget counts events times words (an event's work is a few wide additions).
    let words = N as u64;
    let mut events = budget.left / words;
    let allowed = events;
    let mate = super::matching::min_cost_perfect(vertices, &edges, &mut events, budget.deadline);
    budget.left = budget.left.saturating_sub((allowed - events) * words);
    let mate = mate?;
    Some(
        arcs.iter()
            .zip(&arc_edge)
            .filter_map(|(&(_, _, _, k), &(p, q))| k.filter(|_| mate[p] == q))
            .collect(),
    )
}

/// The most arcs a node of [`gadget_matching`] keeps before it is split.
const GADGET_DEGREE: usize = 4;

/// A signed two's-complement integer of `64·N` bits (little-endian words): the cost of a set of
/// kernel arcs.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Wide<const N: usize>([u64; N]);

impl<const N: usize> Wide<N> {
    #[inline(always)]
    fn negative(&self) -> bool {
        (self.0[N - 1] as i64) < 0
    }

    /// `self += value · 2^shift`.
    fn add_shifted(&mut self, value: i64, shift: usize) {
        if value == 0 {
            return;
        }
        let magnitude = value.unsigned_abs() as u128;
        let mut term = [0u64; N];
        let (word, bit) = (shift / 64, shift % 64);
        let shifted = magnitude << bit; // at most 127 bits
        if word < N {
            term[word] = shifted as u64;
        }
        if word + 1 < N {
            term[word + 1] = (shifted >> 64) as u64;
        }
        let term = Wide(term);
        if value > 0 {
            *self += term;
        } else {
            *self -= term;
        }
    }
}

impl<const N: usize> Ord for Wide<N> {
    #[inline(always)]
    fn cmp(&self, other: &Self) -> Ordering {
        match (self.negative(), other.negative()) {
            (true, false) => return Ordering::Less,
            (false, true) => return Ordering::Greater,
            _ => {}
        }
        for i in (0..N).rev() {
            match self.0[i].cmp(&other.0[i]) {
                Ordering::Equal => {}
                o => return o,
            }
        }
        Ordering::Equal
    }
}

impl<const N: usize> PartialOrd for Wide<N> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl<const N: usize> std::ops::Add for Wide<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, other: Self) -> Self {
        super::matching::Weight::add_in(&mut self, &other);
        self
    }
}

impl<const N: usize> std::ops::Sub for Wide<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, other: Self) -> Self {
        super::matching::Weight::sub_in(&mut self, &other);
        self
    }
}

impl<const N: usize> std::ops::AddAssign for Wide<N> {
    #[inline(always)]
    fn add_assign(&mut self, other: Self) {
        *self = *self + other;
    }
}

impl<const N: usize> std::ops::SubAssign for Wide<N> {
    #[inline(always)]
    fn sub_assign(&mut self, other: Self) {
        *self = *self - other;
    }
}

impl<const N: usize> Wide<N> {
    const ZERO: Self = Wide([0; N]);
}

impl<const N: usize> super::matching::Weight for Wide<N> {
    const ZERO: Self = Wide([0; N]);
    #[inline]
    fn add_in(&mut self, other: &Self) {
        let mut carry = false;
        for (slot, &o) in self.0.iter_mut().zip(other.0.iter()) {
            let (s, c1) = slot.overflowing_add(o);
            let (s, c2) = s.overflowing_add(u64::from(carry));
            *slot = s;
            carry = c1 || c2;
        }
    }
    #[inline]
    fn sub_in(&mut self, other: &Self) {
        let mut borrow = false;
        for (slot, &o) in self.0.iter_mut().zip(other.0.iter()) {
            let (s, b1) = slot.overflowing_sub(o);
            let (s, b2) = s.overflowing_sub(u64::from(borrow));
            *slot = s;
            borrow = b1 || b2;
        }
    }
    /// An arithmetic shift right by one (exact: only even values are halved).
    #[inline]
    fn halve_in(&mut self) {
        let negative = self.negative();
        for i in 0..N {
            let high = if i + 1 < N {
                self.0[i + 1] << 63
            } else if negative {
                1 << 63
            } else {
                0
            };
            self.0[i] = (self.0[i] >> 1) | high;
        }
    }
}

#[cfg(test)]
impl<const N: usize> integer_blossom::Weight for Wide<N> {
    const ZERO: Self = Wide([0; N]);
    const ONE: Self = {
        let mut w = [0u64; N];
        w[0] = 1;
        Wide(w)
    };

    fn inf() -> Self {
        // MAX / 4, as for the machine integers.
        let mut w = [u64::MAX; N];
        w[N - 1] = u64::MAX >> 3;
        Wide(w)
    }

    fn double(self) -> Self {
        let mut out = [0u64; N];
        let mut carry = 0u64;
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = (self.0[i] << 1) | carry;
            carry = self.0[i] >> 63;
        }
        Wide(out)
    }

    fn half(self) -> Self {
        // Division by two rounding toward zero, as `/ 2` does for machine integers: the
        // arithmetic shift (which rounds down), corrected for odd negative values.
        let negative = self.negative();
        let odd = self.0[0] & 1 == 1;
        let mut w = self;
        super::matching::Weight::halve_in(&mut w);
        if negative && odd {
            w += <Self as integer_blossom::Weight>::ONE;
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::intervals::testing::Rng;
    use integer_blossom::Weight;

    /// Sparse counts add and compare as the dense vectors they stand for (compared from the
    /// highest rank), zeros dropped.
    #[test]
    fn sparse_counts_are_the_dense_vectors() {
        let mut rng = Rng::new(0x5ca7);
        let dense = |c: &[(u32, i32)]| {
            let mut v = vec![0i64; 8];
            for &(r, x) in c {
                v[r as usize] += i64::from(x);
            }
            v.reverse();
            v
        };
        for _ in 0..2_000 {
            let draw = |rng: &mut Rng| -> Vec<(usize, i64)> {
                (0..rng.range(0, 6))
                    .map(|_| (rng.range(0, 7) as usize, rng.range(0, 4) as i64 - 2))
                    .collect()
            };
            let (a, b) = (counts_of(&draw(&mut rng)), counts_of(&draw(&mut rng)));
            for c in [&a, &b] {
                assert!(c.windows(2).all(|w| w[0].0 > w[1].0), "{c:?}");
                assert!(c.iter().all(|&(_, x)| x != 0), "{c:?}");
            }
            let no_lead = (usize::MAX, 0);
            assert_eq!(
                cmp_costs((&a, no_lead), (&b, no_lead)),
                dense(&a).cmp(&dense(&b)),
                "{a:?} {b:?}"
            );
            for sign in [1, -1] {
                let sum = if sign == 1 {
                    network::merge(&a, &b, true)
                } else {
                    minus(&a, &b)
                };
                let want: Vec<i64> = dense(&a)
                    .iter()
                    .zip(dense(&b))
                    .map(|(x, y)| x + sign * y)
                    .collect();
                assert_eq!(dense(&sum), want, "{a:?} {sign} {b:?}");
                assert!(sum.iter().all(|&(_, x)| x != 0), "{sum:?}");
            }
        }
    }

    /// The order of `docs/solver.md` on a set of arcs, as brute force sees it: counts per rank
    /// from the top, then the values in variable order (smaller first).
    fn brute_cost(arcs: &[Arc], set: &[bool], ranks: usize) -> (Vec<i64>, Vec<i64>) {
        let mut level = vec![0i64; ranks];
        let mut values = vec![0i64; arcs.len()];
        for (i, arc) in arcs.iter().enumerate() {
            if set[i] {
                for &(r, c) in &arc.levels {
                    level[r] += c;
                }
                values[arc.var] += arc.delta;
            }
        }
        level.reverse();
        (level, values)
    }

    /// Random small graphs (parallel steps and loops included) with random ranked costs and
    /// random odd sets: the join is brute force's least one, or both find none.
    #[test]
    fn the_matched_join_is_the_brute_force_optimum() {
        let mut rng = Rng::new(0x71a2);
        let (mut joins, mut kernels) = (0, 0);
        for case in 0..3000 {
            // Half the cases: dense graphs of nearly equal steps (one level), where the
            // reductions leave a kernel and the matching decides.
            let dense = case % 2 == 0;
            let nodes = if dense {
                rng.range(5, 6)
            } else {
                rng.range(2, 6)
            } as usize;
            let count = if dense {
                rng.range(11, 13)
            } else {
                rng.range(1, 13)
            } as usize;
            let ranks = if dense { 1 } else { rng.range(1, 4) as usize };
            let mut vars: Vec<usize> = (0..count).collect();
            for i in (1..count).rev() {
                vars.swap(i, rng.range(0, i as u64) as usize);
            }
            let arcs: Vec<Arc> = (0..count)
                .map(|i| {
                    let a = rng.range(0, nodes as u64 - 1) as usize;
                    let b = if dense {
                        (a + rng.range(1, nodes as u64 - 1) as usize) % nodes
                    } else {
                        rng.range(0, nodes as u64 - 1) as usize
                    };
                    // A free step (tie-break only, so it raises its variable), or one that
                    // moves a curve up from one deviation rank to a higher one.
                    let free = !dense && rng.range(0, 3) == 0;
                    let (levels, delta) = if free {
                        (Vec::new(), 1)
                    } else {
                        let to = rng.range(1, ranks as u64) as usize;
                        let from = rng.range(0, to as u64 - 1) as usize;
                        let delta = if rng.range(0, 1) == 0 { 1 } else { -1 };
                        (vec![(to, 1), (from, -1)], delta)
                    };
                    Arc {
                        a,
                        b,
                        levels,
                        var: vars[i],
                        delta,
                    }
                })
                .collect();
            let t: Vec<bool> = (0..nodes)
                .map(|_| rng.range(0, 3) < if dense { 3 } else { 2 })
                .collect();
            let mut best: Option<(Vec<i64>, Vec<i64>, Vec<usize>)> = None;
            for mask in 0u32..(1 << count) {
                let set: Vec<bool> = (0..count).map(|i| mask >> i & 1 == 1).collect();
                let mut parity = t.clone();
                for (i, arc) in arcs.iter().enumerate() {
                    if set[i] {
                        parity[arc.a] ^= true;
                        parity[arc.b] ^= true;
                    }
                }
                if parity.iter().any(|&p| p) {
                    continue;
                }
                let (level, values) = brute_cost(&arcs, &set, ranks + 1);
                let chosen: Vec<usize> = (0..count).filter(|&i| set[i]).collect();
                if best
                    .as_ref()
                    .is_none_or(|(l, v, _)| (&level, &values) < (l, v))
                {
                    best = Some((level, values, chosen));
                }
            }
            let got = solve(
                nodes,
                &arcs,
                &t,
                ranks + 1,
                &mut Budget {
                    left: u64::MAX,
                    deadline: None,
                },
            );
            match best {
                None => assert_eq!(got, None, "case {case}: {arcs:?} {t:?}"),
                Some((_, _, want)) => {
                    joins += 1;
                    kernels += usize::from(want.len() > 1);
                    assert_eq!(got, Some(want), "case {case}: {arcs:?} {t:?}");
                }
            }
        }
        let matchings = MATCHINGS.with(|m| m.get());
        assert!(
            joins >= 1000 && kernels >= 300 && matchings >= 200,
            "{joins} joins, {kernels} of several arcs, {matchings} matchings"
        );
    }

    #[test]
    fn wide_integers_add_compare_and_halve_like_machine_integers() {
        let values: [i64; 9] = [
            0,
            1,
            -1,
            7,
            -7,
            i64::MAX / 3,
            -(i64::MAX / 3),
            1 << 40,
            -(1 << 41),
        ];
        for &a in &values {
            for &b in &values {
                let (mut x, mut y) = (Wide::<2>::ZERO, Wide::<2>::ZERO);
                x.add_shifted(a, 0);
                y.add_shifted(b, 0);
                assert_eq!(x.cmp(&y), a.cmp(&b), "{a} vs {b}");
                let mut sum = Wide::<2>::ZERO;
                sum.add_shifted(a / 2 + b / 2, 0);
                let mut halves = Wide::<2>::ZERO;
                halves.add_shifted(a / 2, 0);
                halves.add_shifted(b / 2, 0);
                assert_eq!(sum, halves);
                assert_eq!(x.half(), {
                    let mut h = Wide::<2>::ZERO;
                    h.add_shifted(a / 2, 0);
                    h
                });
                assert_eq!(x.double(), x + x);
            }
        }
        let mut big = Wide::<4>::ZERO;
        big.add_shifted(1, 200);
        let mut small = Wide::<4>::ZERO;
        small.add_shifted(i64::MAX, 130);
        assert!(big > small && small > Wide::<4>::ZERO && Wide::<4>::inf() > big);
    }
}
