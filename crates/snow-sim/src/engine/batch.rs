//! The batched evaluation of the contact laws over a list of candidates.

use super::*;

/// Computes the contacts of the candidates `0..touched.len()`, in order;
/// candidate k owns history row `row_of(k)` of `history`:
///
/// 1. chunk by chunk, `touching(start, flags)` marks which of the
///    candidates `start..start + flags.len()` touch (a few operations
///    each); the history of a candidate that has just separated (it
///    touched at the last pass, `touched[k]`) is cleared;
/// 2. the touching candidates are collected into batches of [`BATCH`];
///    for each candidate k in lane a, its history is gathered (one array
///    per field) and `fill(a, k, geometry)` writes its kinematics and
///    returns its two members;
/// 3. the contact model runs on the batch, the history is written back,
///    and `sink(members, force)` receives the force of each candidate in
///    order.
///
/// Batches are full except the last, so the laws' loops run on whole
/// vectors.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn process_pairs(
    model: &ContactModel,
    ctx: &StepContext,
    layout: Layout,
    history: &mut [f64],
    touched: &mut [bool],
    row_of: impl Fn(usize) -> usize,
    mut touching: impl FnMut(usize, &mut [bool]),
    mut fill: impl FnMut(usize, usize, &mut GeometryBatch) -> [u32; 2],
    scratch: &mut ChunkScratch,
    mut sink: impl FnMut([u32; 2], &PairForce),
) -> ChunkStats {
    let width = layout.width;
    let n = touched.len();
    let ChunkScratch {
        touching: flags,
        local,
        batch,
    } = scratch;
    flags.resize(CHUNK, false);
    // room for a batch short of one candidate and a whole chunk
    local.resize(BATCH + CHUNK, 0);
    let mut stats = ChunkStats::default();
    let mut m = 0;
    for start in (0..n).step_by(CHUNK) {
        let len = CHUNK.min(n - start);
        touching(start, &mut flags[..len]);
        let was = &mut touched[start..start + len];
        // about half the candidates touch, in no order a branch predictor
        // can follow: this loop has no branch on `t`
        for (c, (&t, was)) in flags[..len].iter().zip(was).enumerate() {
            let k = start + c;
            local[m.min(BATCH + CHUNK - 1)] = k as u32;
            m += usize::from(t);
            // the history of a pair apart is zero; only a pair that has
            // just separated needs clearing, a rare and so predictable
            // case, and the rows of the others are not read at all (one
            // comparison, so that the compiler branches once, on the rare
            // outcome, not on `was` and `t` in turn)
            if u8::from(*was) > u8::from(t) {
                let row = row_of(k);
                if let Some(row) = history.get_mut(row * width..(row + 1) * width) {
                    row.fill(0.0);
                }
            }
            *was = t;
        }
        let mut done = 0;
        while m - done >= BATCH {
            evaluate_batch(
                model,
                ctx,
                layout,
                history,
                &local[done..done + BATCH],
                &row_of,
                &mut fill,
                batch,
                &mut sink,
                &mut stats,
            );
            done += BATCH;
        }
        local.copy_within(done..m, 0);
        m -= done;
    }
    if m > 0 {
        evaluate_batch(
            model,
            ctx,
            layout,
            history,
            &local[..m],
            &row_of,
            &mut fill,
            batch,
            &mut sink,
            &mut stats,
        );
    }
    stats
}

/// How many history values the laws keep per contact (the normal law's
/// and the tangential law's together), and how a contact's row is moved
/// between the store and the lanes of a batch. The widths of the built-in
/// laws are compile-time constants ([`Fixed`]), so that moving a row is
/// one bounds check and a fixed run of copies; any other width is
/// [`AnyWidth`], which picks the fixed run of its width (up to
/// [`MAX_FIXED_WIDTH`]) per row, a jump the branch predictor always gets
/// right, without a copy of the whole pass per width.
/// `bench_granular --pad-history N` measures it.
trait RowWidth: Copy {
    /// The width, values per contact.
    fn get(self) -> usize;

    /// Copies `row` (this many values) into lane `a` of `lanes`.
    #[inline(always)]
    fn gather(self, lanes: &mut [Lanes], row: &[f64], a: usize) {
        copy_in(lanes, row, a);
    }

    /// Copies lane `a` of `lanes` into `row` (this many values).
    #[inline(always)]
    fn scatter(self, row: &mut [f64], lanes: &[Lanes], a: usize) {
        copy_out(row, lanes, a);
    }
}

/// Widest row moved as a fixed run of copies by [`AnyWidth`].
const MAX_FIXED_WIDTH: usize = 8;

/// `row` into lane `a` of `lanes` (of one length).
#[inline(always)]
fn copy_in(lanes: &mut [Lanes], row: &[f64], a: usize) {
    for (h, v) in lanes.iter_mut().zip(row) {
        h[a] = *v;
    }
}

/// Lane `a` of `lanes` into `row` (of one length).
#[inline(always)]
fn copy_out(row: &mut [f64], lanes: &[Lanes], a: usize) {
    for (v, h) in row.iter_mut().zip(lanes) {
        *v = h[a];
    }
}

/// A width known at compile time.
#[derive(Clone, Copy)]
struct Fixed<const N: usize>;

impl<const N: usize> RowWidth for Fixed<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

/// A width known only at run time.
#[derive(Clone, Copy)]
struct AnyWidth(usize);

/// Runs `$copy` with the slices cut to a constant length, for each width
/// from 1 to [`MAX_FIXED_WIDTH`]; a wider row is copied by a loop.
macro_rules! by_width {
    ($w:expr, $copy:ident, $dst:expr, $src:expr, $a:expr) => {
        match $w {
            1 => $copy(&mut $dst[..1], &$src[..1], $a),
            2 => $copy(&mut $dst[..2], &$src[..2], $a),
            3 => $copy(&mut $dst[..3], &$src[..3], $a),
            4 => $copy(&mut $dst[..4], &$src[..4], $a),
            5 => $copy(&mut $dst[..5], &$src[..5], $a),
            6 => $copy(&mut $dst[..6], &$src[..6], $a),
            7 => $copy(&mut $dst[..7], &$src[..7], $a),
            MAX_FIXED_WIDTH => $copy(&mut $dst[..MAX_FIXED_WIDTH], &$src[..MAX_FIXED_WIDTH], $a),
            _ => $copy($dst, $src, $a),
        }
    };
}

impl RowWidth for AnyWidth {
    #[inline(always)]
    fn get(self) -> usize {
        self.0
    }

    #[inline(always)]
    fn gather(self, lanes: &mut [Lanes], row: &[f64], a: usize) {
        by_width!(self.0.min(lanes.len()).min(row.len()), copy_in, lanes, row, a);
    }

    #[inline(always)]
    fn scatter(self, row: &mut [f64], lanes: &[Lanes], a: usize) {
        by_width!(self.0.min(lanes.len()).min(row.len()), copy_out, row, lanes, a);
    }
}

/// Steps 2 and 3 of [`process_pairs`] for the touching candidates `local`:
/// picks the row width and hands on to [`evaluate_rows`]. A function of
/// its own on purpose: with this dispatch in a closure of `process_pairs`
/// the compiler inlines less (instructions per step of `bench_granular`
/// under callgrind).
#[allow(clippy::too_many_arguments)]
#[inline]
fn evaluate_batch(
    model: &ContactModel,
    ctx: &StepContext,
    layout: Layout,
    history: &mut [f64],
    local: &[u32],
    row_of: &impl Fn(usize) -> usize,
    fill: &mut impl FnMut(usize, usize, &mut GeometryBatch) -> [u32; 2],
    scratch: &mut BatchScratch,
    sink: &mut impl FnMut([u32; 2], &PairForce),
    stats: &mut ChunkStats,
) {
    // the pass is compiled for the widths of the built-in laws with a
    // tangential spring (Hooke or Hertz: 3, Walton–Braun: 4); any other
    // width is `AnyWidth`, fixed runs per row up to MAX_FIXED_WIDTH. More
    // widths compiled here make this function too large to inline into
    // the pass, which costs the built-in widths more than it saves the
    // others; `bench_granular --pad-history N` measures both
    macro_rules! with_width {
        ($rows:expr) => {
            evaluate_rows(
                $rows, model, ctx, layout, history, local, row_of, fill, scratch, sink, stats,
            )
        };
    }
    match layout.normal + layout.tangential {
        3 => with_width!(Fixed::<3>),
        4 => with_width!(Fixed::<4>),
        w => with_width!(AnyWidth(w)),
    }
}

/// [`evaluate_batch`] for history rows of `rows` values of the laws.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn evaluate_rows(
    rows: impl RowWidth,
    model: &ContactModel,
    ctx: &StepContext,
    layout: Layout,
    history: &mut [f64],
    local: &[u32],
    row_of: &impl Fn(usize) -> usize,
    fill: &mut impl FnMut(usize, usize, &mut GeometryBatch) -> [u32; 2],
    scratch: &mut BatchScratch,
    sink: &mut impl FnMut([u32; 2], &PairForce),
    stats: &mut ChunkStats,
) {
    let (width, wn, w) = (layout.width, layout.normal, rows.get());
    scratch.history.resize(w, [0.0; BATCH]);
    let local = &local[..local.len().min(BATCH)];
    let geometry = &mut *scratch.geometry;
    let lanes = &mut scratch.history[..w];
    let mut members = [[0u32; 2]; BATCH];
    let mut rows_of = [0usize; BATCH];
    // one loop gathers each contact's history and computes its geometry,
    // so that the loads of the history rows overlap with the arithmetic
    for (((a, &k), m), r) in local.iter().enumerate().zip(&mut members).zip(&mut rows_of) {
        *r = row_of(k as usize);
        rows.gather(lanes, &history[*r * width..][..w], a);
        *m = fill(a, k as usize, geometry);
    }
    let rows_of = &rows_of[..local.len()];
    geometry.set_len(local.len());
    let (normal_history, tangential_history) = lanes.split_at_mut(wn.min(w));
    let forces = model.evaluate(geometry, normal_history, tangential_history, ctx, &mut scratch.contact);
    if ctx.energy {
        stats.energy += forces.stored_energy();
    }
    stats.active += local.len();
    let lanes = &scratch.history[..w];
    for (a, &r) in rows_of.iter().enumerate() {
        rows.scatter(&mut history[r * width..][..w], lanes, a);
    }
    if let Some(age) = layout.age {
        for &r in rows_of {
            // waiting times run S times faster under time scaling
            history[r * width + age] += ctx.rate_dt();
        }
    }
    // the forces and torques as vector code, then handed on one by one
    let pair = &mut *scratch.forces;
    forces.pair_forces(pair);
    let members = &members[..local.len()];
    // elastic overlap / R* > worst, without a division per contact: first
    // whether any contact of the batch has a (whole) overlap above it
    // (vector code; rarely true once a few batches are done), then which
    // has an elastic one, read from the history the law just wrote
    let n = members.len();
    let (overlap, radius) = (&geometry.overlap[..n], &geometry.effective_radius[..n]);
    let worst = stats.worst_ratio;
    if overlap
        .iter()
        .zip(radius)
        .fold(false, |any, (&o, &r)| any | (o > worst * r))
    {
        for (((&o, &r), m), &row) in overlap.iter().zip(radius).zip(members).zip(rows_of) {
            if o > stats.worst_ratio * r {
                let elastic = model.elastic_overlap(o, &history[row * width..][..w]);
                if elastic > stats.worst_ratio * r {
                    stats.worst_ratio = elastic / r;
                    stats.worst_first = m[0];
                }
            }
        }
    }
    for (a, &m) in members.iter().enumerate() {
        sink(m, &pair.get(a));
    }
}
