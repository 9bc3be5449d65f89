//! One hop on several cores: the staged force evaluation of `hop_core::world::staged` run
//! by a rayon pool, with growable chunk buffers. The state after every step is the serial
//! one, bit for bit, for any number of threads (tests/tests/verify/staged_forces.rs and
//! `host_tools/tests/tool/simulate_cli.rs`).

use hop_core::world::{Chunk, ChunkBuffer, Parallel, StagedContact, Stepper};
use hop_core::{Real, StepError, World};
use rayon::prelude::*;

/// Chunks per thread: enough for rayon to even out the chunks' unequal costs (the rover's
/// neighbourhood, the bed's surface), few enough that the crossing contacts stay rare.
pub const CHUNKS_PER_THREAD: usize = 4;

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

/// Steps a world with its force evaluation spread over a pool of `threads` threads (one
/// thread: the serial pass).
pub struct Threaded<R: Real> {
    pool: Option<rayon::ThreadPool>,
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
                chunks: Vec::new(),
            });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|k| format!("hop-forces-{k}"))
            .build()?;
        let n = (threads * CHUNKS_PER_THREAD).min(hop_core::world::MAX_CHUNKS);
        Ok(Threaded {
            pool: Some(pool),
            chunks: (0..n).map(|_| Chunk::new(VecChunk::default())).collect(),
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
            Some(pool) => {
                let chunks = &mut self.chunks;
                pool.install(|| world.step_staged(&Rayon, chunks))
            }
        }
    }
}
