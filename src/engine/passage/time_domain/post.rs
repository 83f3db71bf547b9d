//! The workers that post-process the non-Hertzian non-steady contact along the rail
//! (`time_domain`): the measured pass of each site cut into chunks, shared among threads
//! (workers 1.. beside the time loop, reading the record as it is published), combined in
//! chunk order so the result is bit-identical for any number of threads and any timing.

use std::sync::Arc;

use super::law::contact_friction;
use super::nonhertz::{NonHertz, PostPlan};
use super::outcome::{PassageStats, TimeDomainError};
use super::plan::TimeDomainPassage;
use crate::engine::contact::Friction;
use crate::engine::contact::wear::WearLaw;
use crate::engine::passage::friction::FrictionModifier;
use crate::engine::rail::Rail;

/// How often a post-processing chunk asks whether to go on: every this many non-Hertzian
/// evaluations.
const ASK_EVERY_EVALUATIONS: usize = 64;

impl TimeDomainPassage {
    /// Plans the post-processed non-Hertzian non-steady contact of every evaluated site
    /// (`time_domain`) and starts its workers 1.. beside the time loop: the measured pass
    /// of each site is cut into `chunks_per_site` chunks ([`PostOptions`]), each rolled by
    /// [`post_chunk`] from rest with its own run-in; the chunks are independent, so they are
    /// shared among `threads` workers (each with its own copy of the plans) and combined in
    /// chunk order: the result does not depend on the number of threads or on the timing,
    /// bit for bit. The workers started here read the record as the time loop publishes it
    /// ([`PostJob::publish`]) and wait where it has not got yet; worker 0 (the caller's
    /// thread) joins them in [`Self::finish_post`]. None for the other modes.
    pub(super) fn start_post(
        &mut self,
        z: &[(Rail, &[f64])],
        record_len: usize,
    ) -> Option<PostJob> {
        use std::sync::atomic::{AtomicBool, AtomicUsize};
        if self.online {
            return None;
        }
        let plans = self.post.as_ref()?;
        let n = self.n_samples;
        let ns = self.sites.len();
        let h = self.law.speed_m_s * self.law.dt_s;
        let law = self.wear_law();
        let chunks = self.post_options.chunks_per_site;
        // Work units: (site, first measured evaluation, end), evaluated rails only.
        let mut units: Vec<(usize, usize, usize)> = Vec::new();
        let mut starts: Vec<f64> = Vec::new();
        let mut total_evals = 0usize;
        for (i, site) in self.sites.iter().enumerate() {
            if !self.rails.contains(&site.rail) {
                continue;
            }
            let steps = plans[i].steps;
            let c = chunks.min(steps).max(1);
            for k in 0..c {
                let (m0, m1) = (k * steps / c, (k + 1) * steps / c);
                units.push((i, m0, m1));
                starts.push(m0 as f64 / steps as f64);
                total_evals += plans[i].pre_steps + (m1 - m0);
            }
        }
        // Hand the units out in the order the time loop records their motion.
        let mut order: Vec<usize> = (0..units.len()).collect();
        order.sort_by(|&a, &b| starts[a].total_cmp(&starts[b]).then(a.cmp(&b)));
        let zs: Vec<Option<Arc<[f64]>>> = self
            .sites
            .iter()
            .map(|site| {
                z.iter()
                    .find(|(r, _)| *r == site.rail)
                    .map(|(_, x)| Arc::<[f64]>::from(*x))
            })
            .collect();
        let inputs: Vec<ChunkInput> = self
            .sites
            .iter()
            .enumerate()
            .map(|(i, site)| ChunkInput {
                z: zs[i].clone(),
                first: self.run_in_steps + site.offset_steps,
                record_len,
                h,
                dx: self.dx_m,
                n,
                v: self.law.speed_m_s,
                b0: site.steady.b_m,
                friction: self.friction_law[i],
                modifier: self.friction_modifier[i],
                law,
            })
            .collect();
        let workers = self.post_options.threads.min(units.len()).max(1);
        // Plan copies for workers 1.. (clones: the kernels and FFT plans are computed once;
        // a passage that failed mid-way may have lost its copies).
        while self.post_spare.len() < workers - 1 {
            self.post_spare.push(plans.clone());
        }
        let shared = Arc::new(PostShared {
            next: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            feed: std::sync::Mutex::new(FeedState {
                record: vec![Vec::with_capacity(record_len); ns],
                closed: false,
            }),
            ready: std::sync::Condvar::new(),
            status: std::sync::Mutex::new((0, 0)),
            reported: std::sync::Condvar::new(),
        });
        let (units, order, inputs) = (Arc::new(units), Arc::new(order), Arc::new(inputs));
        let mut handles = Vec::with_capacity(workers - 1);
        for _ in 1..workers {
            let Some(mut plans) = self.post_spare.pop() else {
                break;
            };
            let (units, order, inputs, shared) =
                (units.clone(), order.clone(), inputs.clone(), shared.clone());
            if let Ok(mut g) = shared.status.lock() {
                g.0 += 1;
            }
            handles.push(std::thread::spawn(move || {
                let _finished = FinishedOnDrop(shared.clone());
                let r = run_post_worker(
                    &mut plans,
                    (&units, &order, &inputs, &shared),
                    None,
                    &mut |evals| {
                        use std::sync::atomic::Ordering;
                        shared.done.fetch_add(evals, Ordering::Relaxed);
                        shared.report(false);
                        !shared.stop.load(Ordering::Relaxed)
                    },
                );
                (plans, r)
            }));
        }
        Some(PostJob {
            units,
            order,
            inputs,
            shared,
            handles,
            total_evals,
            published: 0,
        })
    }

    /// Completes the post-processing started by [`Self::start_post`] with the complete
    /// record: worker 0 (this thread) takes the units left, the others are joined, and the
    /// chunks are combined in chunk order. Only worker 0 asks `keep_going`; a stop reaches
    /// the others through a flag they read every [`ASK_EVERY_EVALUATIONS`] evaluations.
    pub(super) fn finish_post(
        &mut self,
        mut job: PostJob,
        record: &[Vec<[f64; 3]>],
        stats: &mut PassageStats,
        keep_going: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Vec<Vec<f64>>, TimeDomainError> {
        use std::sync::atomic::Ordering;
        let ns = self.sites.len();
        job.publish(record, true);
        let Some(plans) = self.post.as_mut() else {
            return Ok(vec![Vec::new(); ns]);
        };
        let shared = job.shared.clone();
        let total_evals = job.total_evals.max(1);
        let mut results = run_post_worker(
            plans,
            (&job.units, &job.order, &job.inputs, &shared),
            Some(record),
            &mut |evals| {
                let d = shared.done.fetch_add(evals, Ordering::Relaxed) + evals;
                if shared.stop.load(Ordering::Relaxed) {
                    return false;
                }
                if !keep_going(0.5 + 0.5 * d as f64 / total_evals as f64) {
                    shared.stop.store(true, Ordering::Relaxed);
                }
                !shared.stop.load(Ordering::Relaxed)
            },
        );
        // Wait for workers 1.., passing their progress on (and a stop back): a cancel must
        // not wait for the chunks still running on them.
        let mut seen: Option<u64> = None;
        loop {
            let Ok(g) = shared.status.lock() else {
                break;
            };
            let (running, reports) = *g;
            drop(g);
            if seen != Some(reports) {
                seen = Some(reports);
                if !shared.stop.load(Ordering::Relaxed) {
                    let d = shared.done.load(Ordering::Relaxed);
                    if !keep_going(0.5 + 0.5 * d as f64 / total_evals as f64) {
                        shared.stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            if running == 0 {
                break;
            }
            let Ok(g) = shared.status.lock() else {
                break;
            };
            let waited = shared
                .reported
                .wait_while(g, |st| st.0 > 0 && Some(st.1) == seen);
            if waited.is_err() {
                break;
            }
        }
        for hnd in job.handles.drain(..) {
            match hnd.join() {
                Ok((plans, r)) => {
                    self.post_spare.push(plans);
                    results.extend(r);
                }
                Err(_) => results.push((
                    usize::MAX,
                    Err(TimeDomainError::Contact {
                        step: 0,
                        what: "a post-processing worker panicked".into(),
                    }),
                )),
            }
        }
        results.sort_by_key(|(u, _)| *u);
        // A real failure wins over the stops it caused in the other workers.
        if let Some(pos) = results
            .iter()
            .position(|(_, r)| matches!(r, Err(e) if *e != TimeDomainError::Stopped))
        {
            return Err(results
                .swap_remove(pos)
                .1
                .err()
                .unwrap_or(TimeDomainError::Stopped));
        }
        let mut per_site = vec![Vec::new(); ns];
        let mut got = 0usize;
        for (u, r) in results {
            let (w, st) = r?;
            let i = job.units[u].0;
            if per_site[i].is_empty() {
                per_site[i] = w;
            } else {
                for (a, b) in per_site[i].iter_mut().zip(&w) {
                    *a += b;
                }
            }
            merge_contact_stats(stats, &st);
            got += 1;
        }
        if got < job.units.len() {
            // Not every chunk ran: the caller stopped the passage.
            return Err(TimeDomainError::Stopped);
        }
        for (i, plan) in plans.iter().enumerate() {
            if self.rails.contains(&self.sites[i].rail) {
                stats.contact_step_m = plan.step_m;
            }
        }
        Ok(per_site)
    }
}

/// What one chunk of the post-processing reads (shared, immutable; owned, so a worker
/// thread started before the time loop can hold it).
#[derive(Clone)]
pub(super) struct ChunkInput {
    /// The rail's irregularity (None: smooth).
    pub(super) z: Option<Arc<[f64]>>,
    /// Record index of the step at position h (j = 1) of the measured pass.
    pub(super) first: usize,
    /// Length of the complete record of the passage (time steps).
    pub(super) record_len: usize,
    pub(super) h: f64,
    pub(super) dx: f64,
    pub(super) n: usize,
    pub(super) v: f64,
    pub(super) b0: f64,
    pub(super) friction: Friction,
    /// The friction modifier where it treats the site ([`contact_friction`]).
    pub(super) modifier: Option<FrictionModifier>,
    pub(super) law: WearLaw,
}

/// The simulated motion a post-processing chunk reads: the complete record (after the time
/// loop), or the record as the running time loop publishes it ([`RecordFeed`]), copied into
/// a local buffer as far as the chunk has got.
pub(super) enum RecordSource<'a> {
    Full(&'a [[f64; 3]]),
    Feed {
        feed: &'a PostShared,
        site: usize,
        local: Vec<[f64; 3]>,
    },
}

impl RecordSource<'_> {
    /// Makes at least `need` steps of the record available; false if the passage stopped
    /// before they were published.
    pub(super) fn ensure(&mut self, need: usize) -> bool {
        match self {
            RecordSource::Full(r) => r.len() >= need,
            RecordSource::Feed { feed, site, local } => {
                if local.len() >= need {
                    return true;
                }
                let Ok(mut g) = feed.feed.lock() else {
                    return false;
                };
                loop {
                    let avail = &g.record[*site];
                    if avail.len() > local.len() {
                        local.extend_from_slice(&avail[local.len()..]);
                    }
                    if local.len() >= need {
                        return true;
                    }
                    if g.closed || feed.stop.load(std::sync::atomic::Ordering::Relaxed) {
                        return false;
                    }
                    g = match feed.ready.wait(g) {
                        Ok(g) => g,
                        Err(_) => return false,
                    };
                }
            }
        }
    }

    pub(super) fn data(&self) -> &[[f64; 3]] {
        match self {
            RecordSource::Full(r) => r,
            RecordSource::Feed { local, .. } => local,
        }
    }
}

/// The record as published by the running time loop (every [`PUBLISH_EVERY_STEPS`]).
pub(super) struct FeedState {
    pub(super) record: Vec<Vec<[f64; 3]>>,
    /// The time loop has ended (everything is published, or it failed).
    pub(super) closed: bool,
}

/// What the post-processing workers share: the work queue, counters, the stop flag and the
/// record feed.
pub(super) struct PostShared {
    pub(super) next: std::sync::atomic::AtomicUsize,
    pub(super) done: std::sync::atomic::AtomicUsize,
    pub(super) stop: std::sync::atomic::AtomicBool,
    pub(super) feed: std::sync::Mutex<FeedState>,
    pub(super) ready: std::sync::Condvar,
    /// Workers 1.. still running and the number of progress reports they have made, so
    /// worker 0 can pass their progress on to `keep_going` (and a stop back) while it waits.
    pub(super) status: std::sync::Mutex<(usize, u64)>,
    pub(super) reported: std::sync::Condvar,
}

impl PostShared {
    /// A worker 1.. has made progress (or ended, `finished`).
    pub(super) fn report(&self, finished: bool) {
        if let Ok(mut g) = self.status.lock() {
            g.1 += 1;
            if finished {
                g.0 = g.0.saturating_sub(1);
            }
        }
        self.reported.notify_all();
    }
}

/// Marks a worker 1.. finished however its thread ends (a panic too), so worker 0 does not
/// wait for it forever.
pub(super) struct FinishedOnDrop(Arc<PostShared>);

impl Drop for FinishedOnDrop {
    fn drop(&mut self) {
        self.0.report(true);
    }
}

/// How often the time loop publishes its record to the post-processing workers that run
/// beside it (steps; ≈ 5 ms of time loop).
pub(super) const PUBLISH_EVERY_STEPS: usize = 384;

/// Result of one work unit: (unit index, wear of the chunk and its counters).
pub(super) type Slot = (usize, Result<(Vec<f64>, PassageStats), TimeDomainError>);

/// The post-processing of one passage, started before the time loop (`time_domain`,
/// [`PostOptions::threads`] > 1): workers 1.. run beside the time loop on the chunks whose
/// motion it has already recorded (pipelining: the serial time loop no longer adds to the
/// post-processing's wall time); worker 0 (the caller's thread) joins them after the loop.
/// Each chunk is a function of its inputs only, and the chunks are combined in chunk order,
/// so the result is bit-identical for any number of threads and any timing.
pub(super) struct PostJob {
    /// Work units (site, first measured evaluation, end) in combination order.
    pub(super) units: Arc<Vec<(usize, usize, usize)>>,
    /// The order in which units are handed out (by where their motion starts along the rail).
    pub(super) order: Arc<Vec<usize>>,
    pub(super) inputs: Arc<Vec<ChunkInput>>,
    pub(super) shared: Arc<PostShared>,
    pub(super) handles: Vec<std::thread::JoinHandle<(Vec<PostPlan>, Vec<Slot>)>>,
    pub(super) total_evals: usize,
    /// Published record length per site.
    pub(super) published: usize,
}

impl PostJob {
    /// Publishes the record steps not yet published (all of them if `close`).
    pub(super) fn publish(&mut self, record: &[Vec<[f64; 3]>], close: bool) {
        if self.handles.is_empty() {
            return;
        }
        let len = record.first().map(|r| r.len()).unwrap_or(0);
        if !close && len < self.published + PUBLISH_EVERY_STEPS {
            return;
        }
        if let Ok(mut g) = self.shared.feed.lock() {
            for (dst, src) in g.record.iter_mut().zip(record) {
                dst.extend_from_slice(&src[dst.len()..]);
            }
            g.closed |= close;
        }
        self.published = len;
        self.shared.ready.notify_all();
    }
}

impl Drop for PostJob {
    /// A passage that ends early (error, stop) stops its workers and waits for them.
    fn drop(&mut self) {
        if self.handles.is_empty() {
            return;
        }
        self.shared
            .stop
            .store(true, std::sync::atomic::Ordering::Relaxed);
        if let Ok(mut g) = self.shared.feed.lock() {
            g.closed = true;
        }
        self.shared.ready.notify_all();
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

/// What a worker reads of a [`PostJob`]: units, hand-out order, inputs, shared state.
pub(super) type JobView<'a> = (
    &'a [(usize, usize, usize)],
    &'a [usize],
    &'a [ChunkInput],
    &'a PostShared,
);

/// The worker loop: takes units in `order` until none is left or the passage stops; `ask`
/// reports evaluations done and says whether to go on.
pub(super) fn run_post_worker(
    plans: &mut [PostPlan],
    job: JobView,
    full: Option<&[Vec<[f64; 3]>]>,
    ask: &mut dyn FnMut(usize) -> bool,
) -> Vec<Slot> {
    use std::sync::atomic::Ordering;
    let (units, order, inputs, shared) = job;
    let mut res: Vec<Slot> = Vec::new();
    loop {
        let q = shared.next.fetch_add(1, Ordering::Relaxed);
        if q >= order.len() || shared.stop.load(Ordering::Relaxed) {
            break;
        }
        let u = order[q];
        let (i, m0, m1) = units[u];
        let mut src = match full {
            Some(rec) => RecordSource::Full(&rec[i]),
            None => RecordSource::Feed {
                feed: shared,
                site: i,
                local: Vec::with_capacity(inputs[i].record_len),
            },
        };
        let r = post_chunk(&mut plans[i], &inputs[i], &mut src, m0, m1, ask);
        let failed = r.is_err();
        res.push((u, r));
        if failed {
            shared.stop.store(true, Ordering::Relaxed);
            break;
        }
    }
    res
}

/// The non-Hertzian non-steady contact of one site for the measured evaluations
/// `m0..m1` (contact module doc, "the per-position path along the rail"), rolled from rest
/// over `pre_steps` evaluations before m0 (not deposited: the material passes the grid three
/// times, so the traction is the one this motion makes, to the solver tolerance): the grid
/// rolls k elements per evaluation through [`NonHertz::eval`]. Each element column's wear,
/// averaged over the running band 2b0, is deposited over the rail it swept (exact overlap,
/// so consecutive evaluations tile the rail and a smooth rail wears uniformly). `ask(evals
/// done since the last call)` every [`ASK_EVERY_EVALUATIONS`]: false stops the chunk.
pub(super) fn post_chunk(
    pp: &mut PostPlan,
    inp: &ChunkInput,
    rec: &mut RecordSource,
    m0: usize,
    m1: usize,
    ask: &mut dyn FnMut(usize) -> bool,
) -> Result<(Vec<f64>, PassageStats), TimeDomainError> {
    let mut stats = PassageStats {
        min_nonhertz_force_n: f64::INFINITY,
        ..PassageStats::default()
    };
    let mut nh = NonHertz::new(&pp.grid);
    let mut out = vec![0.0; inp.n];
    // Evaluation k rolls the wheel to (k − pre_steps + ½) steps past x_ref; measured from
    // k = m0 + pre_steps on, so the chunk starts its run-in at k = m0.
    let (k0, k1) = (m0, m1 + pp.pre_steps);
    let mut since = 0usize;
    for k in k0..k1 {
        if since == ASK_EVERY_EVALUATIONS {
            if !ask(since) {
                return Err(TimeDomainError::Stopped);
            }
            since = 0;
        }
        since += 1;
        // Wheel position relative to x_ref (the centre of the grid).
        let s_pos = (k as f64 - pp.pre_steps as f64 + 0.5) * pp.step_m;
        // Simulated motion at s_pos: record index of position j·h is j + first − 1.
        let u = s_pos / inp.h + inp.first as f64 - 1.0;
        let i0 = (u.floor().max(0.0) as usize).min(inp.record_len.saturating_sub(2));
        let fr = (u - i0 as f64).clamp(0.0, 1.0);
        if !rec.ensure(i0 + 2) {
            return Err(TimeDomainError::Stopped);
        }
        let rec = rec.data();
        let mut m = [0.0; 3];
        for (c, mc) in m.iter_mut().enumerate() {
            *mc = rec[i0][c] * (1.0 - fr) + rec[i0 + 1][c] * fr;
        }
        let measured = k >= m0 + pp.pre_steps;
        let step_m = pp.step_m;
        let forces = nh
            .eval(
                pp,
                s_pos,
                m,
                step_m,
                inp.z.as_deref(),
                inp.dx,
                &contact_friction(&inp.friction, inp.modifier),
                inp.v,
                &inp.law,
                measured,
                &mut stats,
            )
            .map_err(|what| TimeDomainError::Contact {
                step: k,
                what: format!("post-processed contact: {what}"),
            })?;
        if measured {
            nh.deposit(
                &pp.grid,
                &mut out,
                inp.dx,
                s_pos,
                step_m,
                inp.b0,
                forces.is_some(),
            );
        }
    }
    if since > 0 && !ask(since) {
        return Err(TimeDomainError::Stopped);
    }
    Ok((out, stats))
}

/// Adds the non-Hertzian counters of one chunk to the passage's.
pub(super) fn merge_contact_stats(into: &mut PassageStats, c: &PassageStats) {
    into.contact_steps += c.contact_steps;
    into.normal_iterations += c.normal_iterations;
    into.tangential_iterations += c.tangential_iterations;
    into.max_normal_residual = into.max_normal_residual.max(c.max_normal_residual);
    into.max_tangential_residual = into.max_tangential_residual.max(c.max_tangential_residual);
    into.min_nonhertz_force_n = into.min_nonhertz_force_n.min(c.min_nonhertz_force_n);
    into.max_nonhertz_force_n = into.max_nonhertz_force_n.max(c.max_nonhertz_force_n);
}
