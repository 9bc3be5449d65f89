//! The staged force evaluation: the contact stages (`world/forces.rs`) run over chunks of
//! owners, each chunk a job a caller's executor may run on its own thread, with the
//! same sums, bit for bit, as the serial pass.
//!
//! **Stages.** Owners `0..n` are split into T contiguous chunks.
//! 1. *Find* (parallel): each chunk lists its owners' contacts in the canonical order,
//!    and remembers which of them name a sphere of a later chunk (*crossing* contacts).
//! 2. *Enter* (serial): one sweep of the contact pool over the chunks in order gives
//!    each contact its history's pool entry. The entries of chunk c follow those of
//!    chunk c − 1, so the chunks' histories are disjoint slices of the pool.
//! 3. *Resolve* (parallel): each chunk resolves its contacts against its slice, in
//!    batches of the batched law ([`crate::contact::LawBatch`]).
//! 4. *Gather* (parallel): each chunk writes the forces and torques of its own spheres:
//!    first the crossing contacts of the earlier chunks (in chunk order, each in owner
//!    order), then its own contacts in owner order. A sphere k thus receives, as in the
//!    serial pass, the contacts of the owners i < k in increasing i, then its own.
//! 5. *Sum* (serial): the elastic energy and the rover's force and torque over every
//!    contact in owner order.
//!
//! A failure found in stage 1 is raised in stage 2 after the contacts before it are
//! entered, as the serial pass raises it; a step that fails may leave the pool and the
//! forces in a different (failed) state than the serial pass leaves them.
//!
//! The executor ([`Parallel`]) and the chunks' storage ([`ChunkBuffer`]) are the
//! caller's: [`InOrder`] and [`FixedChunk`] here run everything on the calling thread in
//! fixed memory; a host gives a thread pool and growable buffers.

use core::ops::Range;

use crate::contact::Partner;
use crate::contact::store::{ContactStore, EnterContacts, EnterOwner};
use crate::contact::{ContactHistory, ContactOutput, LANES_F32, LANES_F64, LawBatch};
use crate::error::{Capacity, CapacityError, StepError};
use crate::math::{Real, Vec2};

use super::forces::{ForceSums, Found, OwnerContacts, Scene, apply, apply_to_partner};
use super::{StepReport, World};

/// Most chunks one staged evaluation uses (more are left idle).
pub const MAX_CHUNKS: usize = 64;

/// Runs independent jobs, each on its own item, possibly at once on several threads.
pub trait Parallel {
    /// Call `job(k, &mut items[k])` for every k, in any order or at once; returns when all
    /// have returned.
    fn run<T: Send, F: Fn(usize, &mut T) + Sync>(&self, items: &mut [T], job: F);
}

/// Runs the jobs one after another on the calling thread.
#[derive(Debug, Clone, Copy, Default)]
pub struct InOrder;

impl Parallel for InOrder {
    fn run<T: Send, F: Fn(usize, &mut T) + Sync>(&self, items: &mut [T], job: F) {
        for (k, item) in items.iter_mut().enumerate() {
            job(k, item);
        }
    }
}

/// A contact of a staged evaluation: its owner, what it touches, its history's pool entry
/// and, once resolved, what it does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StagedContact<R: Real> {
    owner: u32,
    found: Found<R>,
    entry: u32,
    out: ContactOutput<R>,
}

/// The output of a contact not yet resolved.
fn zero_output<R: Real>() -> ContactOutput<R> {
    ContactOutput {
        force_on_i: Vec2::zeros(),
        torque_on_i: R::ZERO,
        torque_on_j: R::ZERO,
        normal_force: R::ZERO,
        elastic_energy: R::ZERO,
        sliding: false,
    }
}

/// Storage of one chunk's contacts and of the indices of its crossing ones.
pub trait ChunkBuffer<R: Real>: Send + Sync {
    /// Forget every contact and crossing index.
    fn clear(&mut self);
    /// Append a contact; false when the buffer is full.
    fn push(&mut self, contact: StagedContact<R>) -> bool;
    /// Append the index of a crossing contact; false when full.
    fn push_crossing(&mut self, index: u32) -> bool;
    /// The contacts, in the order pushed.
    fn contacts(&self) -> &[StagedContact<R>];
    /// The contacts, mutable.
    fn contacts_mut(&mut self) -> &mut [StagedContact<R>];
    /// The crossing indices, in the order pushed.
    fn crossing(&self) -> &[u32];
}

/// A chunk buffer of fixed capacity M (contacts and crossing indices).
#[derive(Debug, Clone)]
pub struct FixedChunk<R: Real, const M: usize> {
    contacts: heapless::Vec<StagedContact<R>, M>,
    crossing: heapless::Vec<u32, M>,
}

impl<R: Real, const M: usize> FixedChunk<R, M> {
    /// An empty buffer.
    pub const fn new() -> Self {
        FixedChunk {
            contacts: heapless::Vec::new(),
            crossing: heapless::Vec::new(),
        }
    }
}

impl<R: Real, const M: usize> Default for FixedChunk<R, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: Real, const M: usize> ChunkBuffer<R> for FixedChunk<R, M> {
    fn clear(&mut self) {
        self.contacts.clear();
        self.crossing.clear();
    }
    fn push(&mut self, contact: StagedContact<R>) -> bool {
        self.contacts.push(contact).is_ok()
    }
    fn push_crossing(&mut self, index: u32) -> bool {
        self.crossing.push(index).is_ok()
    }
    fn contacts(&self) -> &[StagedContact<R>] {
        &self.contacts
    }
    fn contacts_mut(&mut self) -> &mut [StagedContact<R>] {
        &mut self.contacts
    }
    fn crossing(&self) -> &[u32] {
        &self.crossing
    }
}

/// One chunk of a staged evaluation: its owners, its buffer, and the failure that ended
/// its stage 1, if any.
#[derive(Debug, Clone)]
pub struct Chunk<B> {
    buf: B,
    owners: Range<usize>,
    failure: Option<(usize, StepError)>,
    /// One past the pool entry of its last contact (stage 2).
    entries_end: usize,
}

impl<B> Chunk<B> {
    /// A chunk over `buf`.
    pub const fn new(buf: B) -> Self {
        Chunk {
            buf,
            owners: 0..0,
            failure: None,
            entries_end: 0,
        }
    }
}

fn buffer_full(limit: usize) -> StepError {
    StepError::Capacity(CapacityError {
        what: Capacity::Contacts,
        limit: limit as u32,
    })
}

impl<B> Chunk<B> {
    /// Stage 1 over `owners`.
    fn find<R: Real, const N: usize, const C: usize, const M: usize>(
        &mut self,
        scene: &Scene<'_, R, N, C, M>,
        owners: Range<usize>,
    ) where
        B: ChunkBuffer<R>,
    {
        self.buf.clear();
        self.failure = None;
        self.owners = owners.clone();
        let mut list = OwnerContacts::<R>::new();
        for i in owners.clone() {
            if !scene.active.get(i).copied().unwrap_or(false) {
                continue;
            }
            let mut failure = scene.find_contacts(i, &mut list);
            for f in &list {
                let index = self.buf.contacts().len();
                let staged = StagedContact {
                    owner: i as u32,
                    found: *f,
                    entry: 0,
                    out: zero_output(),
                };
                let crossing = matches!(f.partner, Partner::Sphere(j) if j as usize >= owners.end);
                if !self.buf.push(staged) || (crossing && !self.buf.push_crossing(index as u32)) {
                    failure = Some(buffer_full(index));
                    break;
                }
            }
            if let Some(e) = failure {
                self.failure = Some((i, e));
                return;
            }
        }
    }

    /// Stage 2: visit this chunk's active owners in the sweep and enter their contacts.
    fn enter<R: Real, const N: usize>(
        &mut self,
        active: &[bool; N],
        contacts: &mut impl EnterContacts,
    ) -> Result<(), StepError>
    where
        B: ChunkBuffer<R>,
    {
        let staged = self.buf.contacts_mut();
        let mut k = 0;
        for i in self.owners.clone() {
            if !active.get(i).copied().unwrap_or(false) {
                continue;
            }
            let mut visit = contacts.visit_owner(i)?;
            while let Some(c) = staged.get_mut(k)
                && c.owner as usize == i
            {
                c.entry = visit.enter(c.found.partner)? as u32;
                k += 1;
            }
            if let Some((owner, e)) = self.failure
                && owner == i
            {
                return Err(e);
            }
        }
        self.entries_end = contacts.written_end();
        Ok(())
    }

    /// Stage 3: resolve this chunk's contacts; `histories` are the pool entries from
    /// `first` on. The law runs over batches of L contacts ([`LawBatch`], each lane the
    /// bits of the scalar law; the caller takes [`LANES_F32`] or [`LANES_F64`]): each batch
    /// gathered, resolved, and its outputs and histories written back. A contact that
    /// fails ends the stage after the contacts before it are resolved, as in a
    /// contact-by-contact pass.
    fn resolve<R: Real, const N: usize, const C: usize, const M: usize, const L: usize>(
        &mut self,
        scene: &Scene<'_, R, N, C, M>,
        histories: &mut [ContactHistory<R>],
        first: usize,
    ) -> Result<(), StepError>
    where
        B: ChunkBuffer<R>,
    {
        let dt = scene.dt();
        let mut batch = LawBatch::<R, L>::new();
        for group in self.buf.contacts_mut().chunks_mut(L.max(1)) {
            batch.clear();
            let mut failure = None;
            for c in group.iter() {
                let Some(h) = history_index(c.entry, first, histories.len()) else {
                    failure = Some(buffer_full(c.entry as usize));
                    break;
                };
                let p = match scene.prepare(c.owner as usize, &c.found) {
                    Ok(p) => p,
                    Err(e) => {
                        failure = Some(e);
                        break;
                    }
                };
                let hist = histories.get(h).copied().unwrap_or(ContactHistory::NEW);
                batch.push(
                    &c.found.geom,
                    p.m_star,
                    p.rolling_inertia,
                    &p.kin,
                    p.law,
                    &hist,
                );
            }
            batch.resolve(dt);
            for (lane, c) in group.iter_mut().enumerate().take(batch.len()) {
                let (Some(out), Some(new)) = (batch.output(lane), batch.history(lane)) else {
                    break;
                };
                c.out = out;
                if let Some(h) = history_index(c.entry, first, histories.len())
                    .and_then(|h| histories.get_mut(h))
                {
                    *h = new;
                }
            }
            if let Some(e) = failure {
                return Err(e);
            }
        }
        Ok(())
    }
}

/// Where pool entry `entry` lies in a slice of `len` histories that starts at entry
/// `first`.
#[inline]
fn history_index(entry: u32, first: usize, len: usize) -> Option<usize> {
    (entry as usize).checked_sub(first).filter(|&k| k < len)
}

/// Stage 4 for chunk `c` of `chunks`: the forces and torques of its spheres, which start
/// at `lo` in `force` and `torque`.
fn gather<R: Real, B: ChunkBuffer<R>>(
    chunks: &[Chunk<B>],
    c: usize,
    lo: usize,
    force: &mut [Vec2<R>],
    torque: &mut [R],
) {
    for earlier in chunks.iter().take(c) {
        let contacts = earlier.buf.contacts();
        for &k in earlier.buf.crossing() {
            if let Some(s) = contacts.get(k as usize)
                && let Partner::Sphere(j) = s.found.partner
            {
                apply_to_partner(force, torque, lo, j as usize, &s.out);
            }
        }
    }
    if let Some(chunk) = chunks.get(c) {
        for s in chunk.buf.contacts() {
            apply(force, torque, lo, s.owner as usize, s.found.partner, &s.out);
        }
    }
}

/// Stage 2: enter every chunk's contacts in the contact pool, the chunks at once when the
/// pool has room to keep the entries written apart from those still to be read, else in
/// one serial sweep. Either way the pool, its peaks and each contact's entry are those of
/// the serial pass, and the error is the first the serial pass would meet.
fn enter_all<
    R: Real,
    P: Parallel,
    B: ChunkBuffer<R>,
    const N: usize,
    const K: usize,
    const C: usize,
    const M: usize,
>(
    exec: &P,
    scene: &Scene<'_, R, N, C, M>,
    contacts: &mut ContactStore<R, N, K>,
    chunks: &mut [Chunk<B>],
    n: usize,
) -> Result<(), StepError> {
    let total: usize = chunks.iter().map(|c| c.buf.contacts().len()).sum();
    if chunks.len() > 1
        && let Some(mut plan) = contacts.parallel_sweep(total)
    {
        let mut specs = heapless::Vec::<_, MAX_CHUNKS>::new();
        for chunk in chunks.iter() {
            let below = chunk.owners.end.min(plan.old_owners());
            let last_old = (chunk.owners.start..below)
                .rev()
                .find(|&i| scene.active.get(i).copied().unwrap_or(false));
            let _ = specs.push((chunk.owners.clone(), chunk.buf.contacts().len(), last_old));
        }
        let mut results = [Ok((0, 0)); MAX_CHUNKS];
        {
            let mut parts = plan.parts::<MAX_CHUNKS>(&specs);
            let mut items = heapless::Vec::<_, MAX_CHUNKS>::new();
            for ((part, chunk), result) in parts
                .iter_mut()
                .zip(chunks.iter_mut())
                .zip(results.iter_mut())
            {
                let _ = items.push((part, chunk, result));
            }
            exec.run(&mut items, |_, (part, chunk, result)| {
                **result = chunk.enter(scene.active, *part).map(|()| part.finish());
            });
        }
        let mut peaks = (0, 0);
        for r in results.iter().take(chunks.len()) {
            let (peak, pool_peak) = (*r)?;
            peaks = (peaks.0.max(peak), peaks.1.max(pool_peak));
        }
        plan.finish(n, total, peaks);
        return Ok(());
    }
    let mut sweep = contacts.sweep();
    for chunk in chunks.iter_mut() {
        chunk.enter(scene.active, &mut sweep)?;
    }
    sweep.finish(n);
    Ok(())
}

/// Owners `0..n` split into `t` contiguous chunks: chunk `c`'s range.
pub(super) fn owner_range(c: usize, t: usize, n: usize) -> Range<usize> {
    let t = t.max(1);
    (c * n / t)..((c + 1) * n / t)
}

impl<R: Real, const N: usize, const K: usize, const C: usize, const M: usize> World<R, N, K, C, M> {
    /// [`Self::step`] with the contact forces evaluated in stages over `chunks`, run by
    /// `exec` (module [`crate::world::staged`]): the same state after the step, bit for
    /// bit, for any number of chunks (at most [`MAX_CHUNKS`] are used; none is the serial
    /// pass).
    ///
    /// # Errors
    /// As [`Self::step`]; a chunk buffer that fills is [`Capacity::Contacts`].
    pub fn step_staged<P: Parallel, B: ChunkBuffer<R>>(
        &mut self,
        exec: &P,
        chunks: &mut [Chunk<B>],
    ) -> Result<StepReport, StepError> {
        let used = chunks.len().min(MAX_CHUNKS);
        match chunks.get_mut(..used) {
            Some(chunks) if !chunks.is_empty() => {
                let t = chunks.len();
                self.step_by(exec, t, |w, rebuild| {
                    if rebuild {
                        w.rebuild_neighbours()?;
                    }
                    w.evaluate_forces_staged(exec, chunks)
                })
            }
            _ => self.step(),
        }
    }

    fn evaluate_forces_staged<P: Parallel, B: ChunkBuffer<R>>(
        &mut self,
        exec: &P,
        chunks: &mut [Chunk<B>],
    ) -> Result<(), StepError> {
        let n = self.grains.len();
        let t = chunks.len();
        let (scene, force, torque, contacts) = self.split_for_forces();
        exec.run(chunks, |c, chunk| chunk.find(&scene, owner_range(c, t, n)));

        enter_all(exec, &scene, contacts, chunks, n)?;

        let mut results = [Ok(()); MAX_CHUNKS];
        {
            let mut rest = contacts.histories_in_use_mut();
            let mut first = 0;
            let mut items = heapless::Vec::<_, MAX_CHUNKS>::new();
            for (chunk, result) in chunks.iter_mut().zip(results.iter_mut()) {
                let len = chunk.entries_end.saturating_sub(first).min(rest.len());
                let (mine, later) = rest.split_at_mut(len);
                rest = later;
                let _ = items.push((chunk, mine, first, result));
                first += len;
            }
            exec.run(&mut items, |_, (chunk, hist, first, result)| {
                **result = if core::mem::size_of::<R>() == core::mem::size_of::<f32>() {
                    chunk.resolve::<R, N, C, M, LANES_F32>(&scene, hist, *first)
                } else {
                    chunk.resolve::<R, N, C, M, LANES_F64>(&scene, hist, *first)
                };
            });
        }
        for r in results.iter().take(t) {
            (*r)?;
        }

        {
            let mut force_rest = force.as_mut_slice();
            let mut torque_rest = torque.as_mut_slice();
            let mut items = heapless::Vec::<_, MAX_CHUNKS>::new();
            for r in chunks.iter().map(|c| c.owners.clone()) {
                let len = r.len().min(force_rest.len()).min(torque_rest.len());
                let (f, fl) = force_rest.split_at_mut(len);
                let (q, ql) = torque_rest.split_at_mut(len);
                force_rest = fl;
                torque_rest = ql;
                let _ = items.push((r.start, f, q));
            }
            let chunks = &*chunks;
            exec.run(&mut items, |c, (lo, f, q)| gather(chunks, c, *lo, f, q));
        }

        let mut sums = ForceSums::new();
        for chunk in chunks.iter() {
            let mut owner = None;
            for s in chunk.buf.contacts() {
                if owner != Some(s.owner) {
                    sums.end_owner();
                    owner = Some(s.owner);
                }
                sums.add(s.found.partner, &s.out);
            }
            sums.end_owner();
        }
        self.finish_forces(sums)
    }
}

/// How a hop advances its world: one step at a time, serially ([`Serial`]) or in stages
/// ([`Staged`]).
pub trait Stepper<R: Real> {
    /// Advance `world` by one step.
    ///
    /// # Errors
    /// As [`World::step`].
    fn step<const N: usize, const K: usize, const C: usize, const M: usize>(
        &mut self,
        world: &mut World<R, N, K, C, M>,
    ) -> Result<StepReport, StepError>;
}

/// [`World::step`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Serial;

impl<R: Real> Stepper<R> for Serial {
    #[inline]
    fn step<const N: usize, const K: usize, const C: usize, const M: usize>(
        &mut self,
        world: &mut World<R, N, K, C, M>,
    ) -> Result<StepReport, StepError> {
        world.step()
    }
}

/// [`World::step_staged`] with an executor and chunks.
pub struct Staged<'a, P, B> {
    /// The executor of the parallel stages.
    pub exec: &'a P,
    /// The chunks (one per job).
    pub chunks: &'a mut [Chunk<B>],
}

impl<R: Real, P: Parallel, B: ChunkBuffer<R>> Stepper<R> for Staged<'_, P, B> {
    #[inline]
    fn step<const N: usize, const K: usize, const C: usize, const M: usize>(
        &mut self,
        world: &mut World<R, N, K, C, M>,
    ) -> Result<StepReport, StepError> {
        world.step_staged(self.exec, self.chunks)
    }
}
