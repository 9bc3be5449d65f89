//! One hop on several cores: the sliced force evaluation of `hop_core::world::sliced` run
//! by a rayon pool, one slice per thread, with growable buffers; for a world without a
//! mass table (the firmware's world types), which the sliced pass needs, the staged one of
//! `hop_core::world::staged`, four chunks per thread. The state after every step is the
//! serial one, bit for bit, for any number of threads (tests/tests/verify/sliced_forces.rs,
//! staged_forces.rs and `host_tools/tests/tool/simulate_cli.rs`).

use hop_core::contact::ContactHistory;
use hop_core::grid::Index;
use hop_core::world::{
    Chunk, ChunkBuffer, Contribution, Parallel, RoverRecord, Slice, SliceBuffer, StagedContact,
    Stepper, close_last_owner,
};
use hop_core::{Real, StepError, World};
use rayon::prelude::*;

/// A chunk buffer in a `Vec` (never full).
#[derive(Debug, Default)]
pub struct VecChunk<R: Real> {
    contacts: Vec<StagedContact<R>>,
    crossing: Vec<u32>,
}

impl<R: Real> ChunkBuffer<R> for VecChunk<R> {
    fn clear(&mut self) {
        self.contacts.clear();
        self.crossing.clear();
    }
    fn push(&mut self, contact: StagedContact<R>) -> bool {
        self.contacts.push(contact);
        true
    }
    fn push_crossing(&mut self, index: u32) -> bool {
        self.crossing.push(index);
        true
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

/// A slice buffer in `Vec`s (never full).
#[derive(Debug, Default)]
pub struct VecSlice<R: Real> {
    starts: Vec<u32>,
    codes: Vec<u32>,
    histories: Vec<ContactHistory<R>>,
    crossings: Vec<Contribution<R>>,
    kept: Vec<Contribution<R>>,
    elastic: Vec<R>,
    rovers: Vec<RoverRecord<R>>,
    rows: Vec<u32>,
    listed: Vec<Index>,
}

impl<R: Real> SliceBuffer<R> for VecSlice<R> {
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
        self.starts.push(at);
        true
    }
    fn push_entry(&mut self, code: u32, history: ContactHistory<R>) -> bool {
        self.codes.push(code);
        self.histories.push(history);
        true
    }
    fn push_crossing(&mut self, c: Contribution<R>) -> bool {
        self.crossings.push(c);
        true
    }
    fn push_kept(&mut self, c: Contribution<R>) -> bool {
        self.kept.push(c);
        true
    }
    fn push_elastic(&mut self, e: R) -> bool {
        self.elastic.push(e);
        true
    }
    fn push_rover(&mut self, r: RoverRecord<R>) -> bool {
        self.rovers.push(r);
        true
    }
    fn close_owner(&mut self) {
        close_last_owner(&mut self.rovers);
    }
    fn clear_rows(&mut self) {
        self.rows.clear();
        self.listed.clear();
    }
    fn push_row(&mut self, at: u32) -> bool {
        self.rows.push(at);
        true
    }
    fn push_listed(&mut self, j: Index) -> bool {
        self.listed.push(j);
        true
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

/// Runs the jobs of a stage on the current rayon pool.
#[derive(Debug, Clone, Copy, Default)]
pub struct Rayon;

impl Parallel for Rayon {
    fn run<T: Send, F: Fn(usize, &mut T) + Sync>(&self, items: &mut [T], job: F) {
        items
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, item)| job(k, item));
    }
}

/// Chunks per thread of the staged pass: enough for rayon to even out the chunks' unequal
/// costs (the rover's neighbourhood, the bed's surface), few enough that the crossing
/// contacts stay rare.
pub const CHUNKS_PER_THREAD: usize = 4;

/// Steps a world with its force evaluation spread over a pool of `threads` threads: one
/// slice each, or [`CHUNKS_PER_THREAD`] staged chunks each for a world without a mass
/// table (one thread: the serial pass).
pub struct Threaded<R: Real> {
    pool: Option<rayon::ThreadPool>,
    slices: Vec<Slice<R, VecSlice<R>>>,
    chunks: Vec<Chunk<VecChunk<R>>>,
}

impl<R: Real> Threaded<R> {
    /// A stepper on `threads` threads (at least 1).
    ///
    /// # Errors
    /// The pool cannot be built.
    pub fn new(threads: usize) -> anyhow::Result<Self> {
        let threads = threads.max(1);
        if threads == 1 {
            return Ok(Threaded {
                pool: None,
                slices: Vec::new(),
                chunks: Vec::new(),
            });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|k| format!("hop-forces-{k}"))
            .build()?;
        let slices = threads.min(hop_core::world::MAX_SLICES);
        let chunks = (threads * CHUNKS_PER_THREAD).min(hop_core::world::MAX_CHUNKS);
        Ok(Threaded {
            pool: Some(pool),
            slices: (0..slices)
                .map(|_| Slice::new(VecSlice::default()))
                .collect(),
            chunks: (0..chunks)
                .map(|_| Chunk::new(VecChunk::default()))
                .collect(),
        })
    }
}

impl<R: Real> Stepper<R> for Threaded<R> {
    fn step<const N: usize, const K: usize, const C: usize, const M: usize>(
        &mut self,
        world: &mut World<R, N, K, C, M>,
    ) -> Result<hop_core::world::StepReport, StepError> {
        match &self.pool {
            None => world.step(),
            Some(pool) if world.grains().len() <= M => {
                let slices = &mut self.slices;
                pool.install(|| world.step_sliced(&Rayon, slices))
            }
            Some(pool) => {
                let chunks = &mut self.chunks;
                pool.install(|| world.step_staged(&Rayon, chunks))
            }
        }
    }
}
