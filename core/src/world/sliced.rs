//! The sliced force evaluation: owners `0..n` split into T contiguous slices, each slice
//! run through the serial pass's own stages (find, look up the history, resolve, apply)
//! on a thread of its own, and the few sums that cross a slice boundary replayed after,
//! in the serial order, so that the state after the step is the serial one, bit for bit.
//!
//! **Why it is exact.** The serial pass adds to sphere k, after its weight, the
//! contributions of the owners i < k that list it (in increasing i), then its own
//! contacts'. A slice writes the forces of its own spheres directly, except for its
//! *boundary* spheres: those that an owner of an earlier slice lists as a neighbour (the
//! only ones an earlier slice's contact can reach, computed from the neighbour list when
//! it changes and kept in the world). For those it keeps its contributions in order;
//! after all slices have run, the contributions that crossed from earlier slices are
//! added (slices in order, each in owner order), then the kept ones. Contacts look up
//! their history in the pool as the last evaluation left it (read only, so the slices
//! may do it at once) and the pool is rewritten afterwards as a sweep would have left it,
//! peaks included. The elastic energy and the rover's force and torque are summed by the
//! first slice and replayed from the others' records in the serial order.
//!
//! **What it needs.** The world's mass table (M ≥ the spheres in use), which also holds
//! the boundary marks' storage: a world without one steps serially. The slices' buffers
//! are the caller's ([`SliceBuffer`]), so a host gives growable ones. A failure is the
//! first the serial pass would meet; the world is then left in a failed state that may
//! differ from the serial pass's.

use core::ops::Range;

use crate::contact::store::HeldRun;
use crate::contact::{ContactHistory, ContactOutput, Partner, resolve};
use crate::error::{Capacity, CapacityError, StepError};
use crate::grid::Index;
use crate::math::{Real, Vec2};
use crate::neighbours::RowScan;

use super::forces::{ForceSums, OwnerContacts, Scene};
use super::staged::{MAX_CHUNKS, Parallel, Stepper, owner_range};
use super::{StepReport, World};

/// A force and torque to add to one sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contribution<R: Real> {
    sphere: u32,
    force: Vec2<R>,
    torque: R,
}

/// What a contact with the rover adds to the sums, and where it falls among the slice's
/// elastic energies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoverRecord<R: Real> {
    at: u32,
    clump: bool,
    /// The owner's last contact with a clumped rover's spheres (its clump sums close).
    closes_owner: bool,
    force_on_sphere: Vec2<R>,
    torque_on_rover: R,
}

/// Storage of one slice's records: each owner's first entry, the contacts' pool entries
/// (partner codes and histories), the contributions that cross to later slices, those kept
/// for the slice's boundary spheres, and (slices after the first) the sums' records.
/// Each push returns false when the buffer is full.
pub trait SliceBuffer<R: Real>: Send + Sync {
    /// Forget everything.
    fn clear(&mut self);
    /// Append an owner's first entry (counted from the slice's first).
    fn push_start(&mut self, at: u32) -> bool;
    /// Append a contact's pool entry.
    fn push_entry(&mut self, code: u32, history: ContactHistory<R>) -> bool;
    /// Append a contribution to a sphere of a later slice.
    fn push_crossing(&mut self, c: Contribution<R>) -> bool;
    /// Append a contribution to a boundary sphere of this slice.
    fn push_kept(&mut self, c: Contribution<R>) -> bool;
    /// Append a contact's elastic energy.
    fn push_elastic(&mut self, e: R) -> bool;
    /// Append a contact with the rover.
    fn push_rover(&mut self, r: RoverRecord<R>) -> bool;
    /// Mark the last rover record as its owner's last clump contact.
    fn close_owner(&mut self);
    /// Forget the neighbour rows (at a rebuild of the list).
    fn clear_rows(&mut self);
    /// Append a sphere's first neighbour-list entry (counted from the slice's first).
    fn push_row(&mut self, at: u32) -> bool;
    /// Append a listed partner.
    fn push_listed(&mut self, j: Index) -> bool;
    /// The spheres' first neighbour-list entries.
    fn rows(&self) -> &[u32];
    /// The listed partners, in order.
    fn listed(&self) -> &[Index];
    /// The owners' first entries.
    fn starts(&self) -> &[u32];
    /// The entries' partner codes.
    fn codes(&self) -> &[u32];
    /// The entries' histories.
    fn histories(&self) -> &[ContactHistory<R>];
    /// The crossing contributions, in order.
    fn crossings(&self) -> &[Contribution<R>];
    /// The kept contributions, in order.
    fn kept(&self) -> &[Contribution<R>];
    /// The elastic energies, in order.
    fn elastic(&self) -> &[R];
    /// The rover records, in order.
    fn rovers(&self) -> &[RoverRecord<R>];
}

/// A slice buffer of fixed capacity M per record kind.
#[derive(Debug, Clone)]
pub struct FixedSlice<R: Real, const M: usize> {
    starts: heapless::Vec<u32, M>,
    codes: heapless::Vec<u32, M>,
    histories: heapless::Vec<ContactHistory<R>, M>,
    crossings: heapless::Vec<Contribution<R>, M>,
    kept: heapless::Vec<Contribution<R>, M>,
    elastic: heapless::Vec<R, M>,
    rovers: heapless::Vec<RoverRecord<R>, M>,
    rows: heapless::Vec<u32, M>,
    listed: heapless::Vec<Index, M>,
}

impl<R: Real, const M: usize> FixedSlice<R, M> {
    /// An empty buffer.
    pub const fn new() -> Self {
        FixedSlice {
            starts: heapless::Vec::new(),
            codes: heapless::Vec::new(),
            histories: heapless::Vec::new(),
            crossings: heapless::Vec::new(),
            kept: heapless::Vec::new(),
            elastic: heapless::Vec::new(),
            rovers: heapless::Vec::new(),
            rows: heapless::Vec::new(),
            listed: heapless::Vec::new(),
        }
    }
}

impl<R: Real, const M: usize> Default for FixedSlice<R, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: Real, const M: usize> SliceBuffer<R> for FixedSlice<R, M> {
    fn clear(&mut self) {
        self.starts.clear();
        self.codes.clear();
        self.histories.clear();
        self.crossings.clear();
        self.kept.clear();
        self.elastic.clear();
        self.rovers.clear();
    }
    fn push_start(&mut self, at: u32) -> bool {
        self.starts.push(at).is_ok()
    }
    fn push_entry(&mut self, code: u32, history: ContactHistory<R>) -> bool {
        self.codes.push(code).is_ok() && self.histories.push(history).is_ok()
    }
    fn push_crossing(&mut self, c: Contribution<R>) -> bool {
        self.crossings.push(c).is_ok()
    }
    fn push_kept(&mut self, c: Contribution<R>) -> bool {
        self.kept.push(c).is_ok()
    }
    fn push_elastic(&mut self, e: R) -> bool {
        self.elastic.push(e).is_ok()
    }
    fn push_rover(&mut self, r: RoverRecord<R>) -> bool {
        self.rovers.push(r).is_ok()
    }
    fn close_owner(&mut self) {
        close_last_owner(&mut self.rovers);
    }
    fn clear_rows(&mut self) {
        self.rows.clear();
        self.listed.clear();
    }
    fn push_row(&mut self, at: u32) -> bool {
        self.rows.push(at).is_ok()
    }
    fn push_listed(&mut self, j: Index) -> bool {
        self.listed.push(j).is_ok()
    }
    fn rows(&self) -> &[u32] {
        &self.rows
    }
    fn listed(&self) -> &[Index] {
        &self.listed
    }
    fn starts(&self) -> &[u32] {
        &self.starts
    }
    fn codes(&self) -> &[u32] {
        &self.codes
    }
    fn histories(&self) -> &[ContactHistory<R>] {
        &self.histories
    }
    fn crossings(&self) -> &[Contribution<R>] {
        &self.crossings
    }
    fn kept(&self) -> &[Contribution<R>] {
        &self.kept
    }
    fn elastic(&self) -> &[R] {
        &self.elastic
    }
    fn rovers(&self) -> &[RoverRecord<R>] {
        &self.rovers
    }
}

/// One slice of a sliced evaluation: its buffer and what its run found.
#[derive(Debug, Clone)]
pub struct Slice<R: Real, B> {
    buf: B,
    owners: Range<usize>,
    failure: Option<StepError>,
    sums: ForceSums<R>,
    /// Entries written.
    count: u32,
    /// Most entries of one owner.
    peak: u32,
    /// Most pool entries in use at an owner's last contact, as far as the slice knows:
    /// with the old entries still to be read when the slice visited an owner that held
    /// entries (`held`), or without them before it had (`before_held`).
    held: u32,
    before_held: Option<u32>,
    /// The slice's last active owner that held entries.
    last_held: Option<usize>,
    /// The spheres whose neighbour rows the buffer holds, and whether it filled.
    rows: Range<usize>,
    rows_full: bool,
}

impl<R: Real, B> Slice<R, B> {
    /// A slice over `buf`.
    pub fn new(buf: B) -> Self {
        Slice {
            buf,
            owners: 0..0,
            failure: None,
            sums: ForceSums::new(),
            count: 0,
            peak: 0,
            held: 0,
            before_held: None,
            last_held: None,
            rows: 0..0,
            rows_full: false,
        }
    }
}

fn buffer_full(limit: u32) -> StepError {
    StepError::Capacity(CapacityError {
        what: Capacity::Contacts,
        limit,
    })
}

/// The part of the world a slice reads beside the scene.
struct SliceInput<'s, 'w, R: Real, const N: usize, const C: usize, const M: usize, S> {
    scene: &'s Scene<'w, R, N, C, M>,
    held: &'s S,
    marks: &'s [bool],
}

/// Read access to the pool as the last evaluation left it.
trait Held<R: Real>: Sync {
    fn history(&self, owner: usize, code: u32) -> Option<ContactHistory<R>>;
    fn owners(&self) -> usize;
    fn after(&self, owner: usize) -> u32;
}

impl<R: Real, const N: usize, const K: usize> Held<R>
    for crate::contact::store::ContactStore<R, N, K>
{
    #[inline]
    fn history(&self, owner: usize, code: u32) -> Option<ContactHistory<R>> {
        self.held_history(owner, code)
    }
    fn owners(&self) -> usize {
        self.held_owners()
    }
    fn after(&self, owner: usize) -> u32 {
        self.held_after(owner)
    }
}

impl<R: Real, B: SliceBuffer<R>> Slice<R, B> {
    /// Run slice `c` over `owners`; `force` and `torque` are those of its spheres.
    fn run<const N: usize, const C: usize, const M: usize, S: Held<R>>(
        &mut self,
        c: usize,
        owners: Range<usize>,
        input: &SliceInput<'_, '_, R, N, C, M, S>,
        force: &mut [Vec2<R>],
        torque: &mut [R],
    ) {
        self.buf.clear();
        self.owners = owners.clone();
        self.failure = None;
        self.sums = ForceSums::new();
        self.count = 0;
        self.peak = 0;
        self.held = 0;
        self.before_held = None;
        self.last_held = None;
        if let Err(e) = self.run_owners(c, owners, input, force, torque) {
            self.failure = Some(e);
        }
    }

    fn run_owners<const N: usize, const C: usize, const M: usize, S: Held<R>>(
        &mut self,
        c: usize,
        owners: Range<usize>,
        input: &SliceInput<'_, '_, R, N, C, M, S>,
        force: &mut [Vec2<R>],
        torque: &mut [R],
    ) -> Result<(), StepError> {
        let scene = input.scene;
        let (lo, hi) = (owners.start, owners.end);
        let held_owners = input.held.owners();
        let marked = |k: usize| input.marks.get(k).copied().unwrap_or(false);
        let full = buffer_full(u32::MAX);
        let mut list = OwnerContacts::<R>::new();
        for i in owners {
            if !self.buf.push_start(self.count) {
                return Err(full);
            }
            if !scene.active.get(i).copied().unwrap_or(false) {
                continue;
            }
            if i < held_owners {
                self.last_held = Some(i);
            }
            let failure = scene.find_contacts(i, &mut list);
            let mut clump = false;
            for f in &list {
                let code = f.partner.code();
                let mut h = input.held.history(i, code).unwrap_or(ContactHistory::NEW);
                let p = scene.prepare(i, f)?;
                let out = resolve_out_of_line(
                    &f.geom,
                    p.m_star,
                    p.rolling_inertia,
                    &p.kin,
                    p.law,
                    &mut h,
                    scene.dt(),
                );
                if !self.buf.push_entry(code, h) {
                    return Err(full);
                }
                self.count += 1;
                let own = Contribution {
                    sphere: i as u32,
                    force: out.force_on_i,
                    torque: out.torque_on_i,
                };
                if marked(i) {
                    if !self.buf.push_kept(own) {
                        return Err(full);
                    }
                } else {
                    add(force, torque, lo, &own);
                }
                if let Partner::Sphere(j) = f.partner {
                    let to = Contribution {
                        sphere: j,
                        force: -out.force_on_i,
                        torque: out.torque_on_j,
                    };
                    let j = j as usize;
                    let pushed = if j >= hi {
                        self.buf.push_crossing(to)
                    } else if marked(j) {
                        self.buf.push_kept(to)
                    } else {
                        add(force, torque, lo, &to);
                        true
                    };
                    if !pushed {
                        return Err(full);
                    }
                }
                if c == 0 {
                    self.sums.add(f.partner, &out);
                } else {
                    clump |= matches!(f.partner, Partner::RoverSphere(_));
                    self.record_sum(f.partner, &out)?;
                }
            }
            if !list.is_empty() {
                self.peak = self.peak.max(list.len() as u32);
                match self.last_held {
                    Some(v) => self.held = self.held.max(self.count + input.held.after(v)),
                    None => self.before_held = Some(self.before_held.unwrap_or(0).max(self.count)),
                }
                if c == 0 {
                    self.sums.end_owner();
                } else if clump {
                    self.buf.close_owner();
                }
            }
            if let Some(e) = failure {
                return Err(e);
            }
        }
        Ok(())
    }

    /// List the neighbour rows of `spheres` into the buffer.
    fn list_rows<const N: usize, const C: usize>(
        &mut self,
        scan: &RowScan<'_, R, N, C>,
        spheres: Range<usize>,
    ) {
        self.buf.clear_rows();
        self.rows = spheres.clone();
        self.rows_full = false;
        let mut count = 0u32;
        for i in spheres {
            let buf = &mut self.buf;
            if !buf.push_row(count)
                || !scan.row(i, |j| {
                    count += 1;
                    buf.push_listed(j)
                })
            {
                self.rows_full = true;
                return;
            }
        }
    }

    /// Record what contact `out` with `partner` adds to the sums.
    fn record_sum(&mut self, partner: Partner, out: &ContactOutput<R>) -> Result<(), StepError> {
        let at = self.buf.elastic().len() as u32;
        if !self.buf.push_elastic(out.elastic_energy) {
            return Err(buffer_full(u32::MAX));
        }
        let clump = match partner {
            Partner::Rover => false,
            Partner::RoverSphere(_) => true,
            Partner::Sphere(_) | Partner::Wall(_) => return Ok(()),
        };
        let r = RoverRecord {
            at,
            clump,
            closes_owner: false,
            force_on_sphere: out.force_on_i,
            torque_on_rover: out.torque_on_j,
        };
        if self.buf.push_rover(r) {
            Ok(())
        } else {
            Err(buffer_full(u32::MAX))
        }
    }

    /// Add this slice's records of the sums to `sums`, in order.
    fn replay_sums(&self, sums: &mut ForceSums<R>) {
        let mut rovers = self.buf.rovers().iter().peekable();
        for (k, e) in self.buf.elastic().iter().enumerate() {
            match rovers.next_if(|r| r.at as usize == k) {
                Some(r) => {
                    let out = ContactOutput {
                        force_on_i: r.force_on_sphere,
                        torque_on_i: R::ZERO,
                        torque_on_j: r.torque_on_rover,
                        normal_force: R::ZERO,
                        elastic_energy: *e,
                        sliding: false,
                    };
                    let partner = if r.clump {
                        Partner::RoverSphere(0)
                    } else {
                        Partner::Rover
                    };
                    sums.add(partner, &out);
                    if r.closes_owner {
                        sums.end_owner();
                    }
                }
                None => sums.elastic += *e,
            }
        }
    }
}

/// The contact law, called: inlined into a slice's run (as the serial pass inlines it on
/// the host) it makes a two-thread hop a third slower (docs/NOTES.md, "Inlining").
#[inline(never)]
fn resolve_out_of_line<R: Real>(
    g: &crate::contact::geometry::ContactGeometry<R>,
    m_star: R,
    rolling_inertia: R,
    kin: &crate::contact::Kinematics<R>,
    law: &crate::contact::PairLaw<R>,
    hist: &mut ContactHistory<R>,
    dt: R,
) -> ContactOutput<R> {
    resolve(g, m_star, rolling_inertia, kin, law, hist, dt)
}

/// Add `c` to its sphere if it lies in the slice's spheres (which start at `lo`).
#[inline]
fn add<R: Real>(force: &mut [Vec2<R>], torque: &mut [R], lo: usize, c: &Contribution<R>) {
    if let Some(k) = (c.sphere as usize).checked_sub(lo) {
        if let Some(f) = force.get_mut(k) {
            *f += c.force;
        }
        if let Some(t) = torque.get_mut(k) {
            *t += c.torque;
        }
    }
}

impl<R: Real> RoverRecord<R> {
    fn close(&mut self) {
        self.closes_owner = true;
    }
}

/// Marks the last rover record of `rovers` as closing its owner (for [`SliceBuffer`]
/// implementations).
pub fn close_last_owner<R: Real>(rovers: &mut [RoverRecord<R>]) {
    if let Some(r) = rovers.last_mut() {
        r.close();
    }
}

/// Most slices one sliced evaluation uses (more are left idle).
pub const MAX_SLICES: usize = MAX_CHUNKS;

impl<R: Real, const N: usize, const K: usize, const C: usize, const M: usize> World<R, N, K, C, M> {
    /// [`Self::step`] with the contact forces evaluated in `slices` by `exec` (module
    /// [`crate::world::sliced`]): the same state after the step, bit for bit, for any
    /// number of slices (at most [`MAX_SLICES`] are used; none, or a world whose mass
    /// table does not hold its spheres, is the serial pass).
    ///
    /// # Errors
    /// As [`Self::step`]; a slice buffer that fills is [`Capacity::Contacts`].
    pub fn step_sliced<P: Parallel, B: SliceBuffer<R>>(
        &mut self,
        exec: &P,
        slices: &mut [Slice<R, B>],
    ) -> Result<StepReport, StepError> {
        let used = slices.len().min(MAX_SLICES);
        let n = self.grains.len();
        match slices.get_mut(..used) {
            Some(slices) if used > 1 && n <= M => {
                let t = slices.len();
                self.step_by(exec, t, |w, rebuild| {
                    if rebuild {
                        w.rebuild_neighbours_sliced(exec, slices)?;
                    }
                    w.evaluate_forces_sliced(exec, slices)
                })
            }
            _ => self.step(),
        }
    }

    /// [`Self::rebuild_neighbours`] with each slice listing its spheres' rows: the grid
    /// sorted on this thread, the rows scanned by `exec`, then copied into the list in
    /// order (the same list).
    fn rebuild_neighbours_sliced<P: Parallel, B: SliceBuffer<R>>(
        &mut self,
        exec: &P,
        slices: &mut [Slice<R, B>],
    ) -> Result<(), StepError> {
        self.slice_key = 0;
        let t = slices.len();
        let n = self.grains.len();
        let g = &self.grains;
        self.grid.rebuild(&g.pos, &g.active, n)?;
        let scan = RowScan::new(
            &self.grid,
            &g.pos,
            &g.radius,
            &g.active,
            self.largest_radius(),
            self.p.skin,
        );
        exec.run(slices, |c, slice| {
            slice.list_rows(&scan, owner_range(c, t, n))
        });
        if slices.iter().any(|s| s.rows_full) {
            self.neighbours.invalidate();
            return Err(StepError::Capacity(CapacityError {
                what: Capacity::Neighbours,
                limit: u32::MAX,
            }));
        }
        self.neighbours.assemble(
            n,
            slices
                .iter()
                .map(|s| (s.rows.clone(), s.buf.rows(), s.buf.listed())),
        )?;
        Ok(())
    }

    /// Mark the spheres that an owner of an earlier one of `t` slices lists as a
    /// neighbour, unless the marks are those of this list and `t`.
    fn mark_boundaries(&mut self, t: usize) {
        let n = self.grains.len();
        // t ≤ MAX_SLICES; the spheres cannot change without a rebuild of the list.
        let key = t.min(MAX_SLICES) as u8;
        if self.slice_key == key {
            return;
        }
        for m in self.slice_marks.iter_mut() {
            *m = false;
        }
        for c in 0..t {
            let r = owner_range(c, t, n);
            for i in r.clone() {
                for &j in self.neighbours.partners(i) {
                    let j = usize::from(j);
                    if j >= r.end
                        && let Some(m) = self.slice_marks.get_mut(j)
                    {
                        *m = true;
                    }
                }
            }
        }
        self.slice_key = key;
    }

    fn evaluate_forces_sliced<P: Parallel, B: SliceBuffer<R>>(
        &mut self,
        exec: &P,
        slices: &mut [Slice<R, B>],
    ) -> Result<(), StepError> {
        let t = slices.len();
        self.mark_boundaries(t);
        let n = self.grains.len();
        let (scene, force, torque, contacts, marks) = self.split_for_slices();
        {
            let input = SliceInput {
                scene: &scene,
                held: &*contacts,
                marks: marks.as_slice(),
            };
            let mut force_rest = force.as_mut_slice();
            let mut torque_rest = torque.as_mut_slice();
            let mut items = heapless::Vec::<_, MAX_SLICES>::new();
            for (c, slice) in slices.iter_mut().enumerate() {
                let r = owner_range(c, t, n);
                let len = r.len().min(force_rest.len()).min(torque_rest.len());
                let (f, fl) = core::mem::take(&mut force_rest).split_at_mut(len);
                let (q, ql) = core::mem::take(&mut torque_rest).split_at_mut(len);
                force_rest = fl;
                torque_rest = ql;
                let _ = items.push((slice, r, f, q));
            }
            exec.run(&mut items, |c, (slice, r, f, q)| {
                slice.run(c, r.clone(), &input, f, q);
            });
        }

        // The first failure in owner order, then the pool's peaks as the serial sweep
        // counts them: at an owner's last contact, the entries written so far plus the old
        // entries still to be read.
        let held_end = contacts.held_end();
        let mut base = 0u32;
        let mut carry: Option<usize> = None;
        let (mut peak, mut pool_peak) = (0u32, 0u32);
        let cap = (N * K) as u32;
        for slice in slices.iter() {
            let before = carry.map_or(held_end, |v| contacts.held_after(v));
            pool_peak = pool_peak.max(base + slice.held);
            if let Some(b) = slice.before_held {
                pool_peak = pool_peak.max(base + b + before);
            }
            // A full pool is met at one of the owners the slice ran, before its failure.
            if pool_peak > cap {
                return Err(StepError::Capacity(CapacityError {
                    what: Capacity::Contacts,
                    limit: cap,
                }));
            }
            if let Some(e) = slice.failure {
                return Err(e);
            }
            peak = peak.max(slice.peak);
            if slice.last_held.is_some() {
                carry = slice.last_held;
            }
            base += slice.count;
        }
        let runs = slices.iter().map(|s| HeldRun {
            owners: s.owners.clone(),
            starts: s.buf.starts(),
            codes: s.buf.codes(),
            histories: s.buf.histories(),
        });
        contacts
            .rewrite(n, runs, (peak, pool_peak))
            .map_err(StepError::Capacity)?;

        let mut sums = ForceSums::new();
        for (c, slice) in slices.iter().enumerate() {
            if c == 0 {
                sums = slice.sums;
            } else {
                slice.replay_sums(&mut sums);
            }
        }
        for slice in slices.iter() {
            for x in slice.buf.crossings() {
                add(force.as_mut_slice(), torque.as_mut_slice(), 0, x);
            }
        }
        for slice in slices.iter() {
            for x in slice.buf.kept() {
                add(force.as_mut_slice(), torque.as_mut_slice(), 0, x);
            }
        }
        self.finish_forces(sums)
    }
}

/// [`World::step_sliced`] with an executor and slices.
pub struct Sliced<'a, P, S> {
    /// The executor of the slices.
    pub exec: &'a P,
    /// The slices (one per job).
    pub slices: &'a mut [S],
}

impl<R: Real, P: Parallel, B: SliceBuffer<R>> Stepper<R> for Sliced<'_, P, Slice<R, B>> {
    #[inline]
    fn step<const N: usize, const K: usize, const C: usize, const M: usize>(
        &mut self,
        world: &mut World<R, N, K, C, M>,
    ) -> Result<StepReport, StepError> {
        world.step_sliced(self.exec, self.slices)
    }
}
