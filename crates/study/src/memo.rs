//! Runs kept by their inputs, so that a set of studies that repeats a run
//! solves it once: in a Sobol design, the row that takes from B only a
//! reading of the post-processing (the u_b divisor, the storey shear)
//! repeats every run of row A, and one that takes only a record's component
//! or the sliding device's law repeats the runs it does not touch.
//!
//! A run's result is a function of its inputs alone (the solvers are
//! deterministic, and the exact solver's caches change no bit: tested in
//! `dynamics`), so a kept result is the one a fresh run would give.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use dynamics::{ExactCache, Method, Structure};
use ode::SolveError;
use rayon::prelude::*;

use crate::paper_study::Variant;
use crate::{Peaks, PreparedMotion};

type Kept = Arc<OnceLock<Result<Peaks, SolveError>>>;

/// Every run made through it, by its inputs: the structure's matrices and
/// bearing, the ground motion (a variant of the records the memo was made
/// for) and the method (unless made by [`RunMemo::motions_only`]), and each
/// variant's record as its runs use it. Shared by threads; a run asked for
/// twice at once is solved by one of them while the other waits for it.
pub struct RunMemo<'r> {
    records: &'r [Vec<motion::Record>],
    /// None: the memo keeps no run ([`RunMemo::motions_only`]).
    runs: Option<Mutex<HashMap<RunKey, Kept>>>,
    /// Each variant's record as its runs use it, by (record, component,
    /// the bits of the factor): kept whether runs are or not.
    motions: Mutex<HashMap<(usize, usize, u64), Arc<PreparedMotion>>>,
}

/// What a run's result depends on, to the bit, as the SHA-256 of it: a
/// fixed 32 bytes per run, whatever the frame's size, so that a design of
/// many thousand runs on a tall frame keeps megabytes, not its matrices.
#[derive(PartialEq, Eq, Hash)]
struct RunKey([u8; 32]);

impl RunKey {
    /// The key of `v` by `method` on the structure whose [`RunKey::structure`]
    /// digest is `structure`.
    fn of(structure: &[u8; 32], v: &Variant, method: Method) -> RunKey {
        use sha2::Digest;
        let mut h = sha2::Sha256::new();
        h.update(structure);
        for x in [v.record as u64, v.component as u64, v.factor.to_bits()] {
            h.update(x.to_le_bytes());
        }
        // The method's tolerances, each printed to the bit (Rust prints the
        // shortest text that reads back to the same f64).
        h.update(format!("{method:?}").as_bytes());
        RunKey(h.finalize().into())
    }

    /// The SHA-256 of a structure's matrices and bearing, worked out once
    /// per structure of a call, not per run (a study's structure runs under
    /// a dozen variants, and its matrices are most of what is hashed).
    fn structure(s: &Structure) -> [u8; 32] {
        use sha2::Digest;
        let mut h = sha2::Sha256::new();
        let mut word = |x: u64| h.update(x.to_le_bytes());
        // Destructured whole, so that a field added to either cannot be
        // left out of the key.
        let Structure { mass, damping, stiffness, gamma, bearing } = s;
        for m in [mass, damping, stiffness] {
            word(m.nrows() as u64);
            word(m.ncols() as u64);
            m.iter().for_each(|x| word(x.to_bits()));
        }
        word(gamma.len() as u64);
        gamma.iter().for_each(|x| word(x.to_bits()));
        match bearing {
            None => word(0),
            Some((dof, b)) => {
                let bearing::BearingParams {
                    theta_rad,
                    mu_r,
                    sliding_force_n,
                    d_m,
                    carried_mass_kg,
                    friction,
                    sliding_friction,
                } = *b;
                word(1);
                word(*dof as u64);
                [theta_rad, mu_r, sliding_force_n, d_m, carried_mass_kg].into_iter().for_each(|x| word(x.to_bits()));
                word(friction as u64);
                word(sliding_friction as u64);
            }
        }
        h.finalize().into()
    }
}

impl<'r> RunMemo<'r> {
    /// An empty memo for runs under `records` (per record entry, per
    /// component): the records it keys its runs by, borrowed for as long as
    /// it lives, so that a variant always names the same samples.
    pub fn new(records: &'r [Vec<motion::Record>]) -> RunMemo<'r> {
        RunMemo { records, runs: Some(Mutex::new(HashMap::new())), motions: Mutex::new(HashMap::new()) }
    }

    /// A memo that keeps no run, only each variant's record as the runs
    /// use it (its ground motion, output times and ground displacement,
    /// the same for every run under it), for studies that never repeat a
    /// run (the uncertainty bands' samples).
    pub fn motions_only(records: &'r [Vec<motion::Record>]) -> RunMemo<'r> {
        RunMemo { runs: None, ..RunMemo::new(records) }
    }

    /// The prepared record of variant `v`, worked out on first use.
    fn motion(&self, v: &Variant) -> Arc<PreparedMotion> {
        let key = (v.record, v.component, v.factor.to_bits());
        let mut held = self.motions.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        held.entry(key)
            .or_insert_with(|| {
                let (dt_s, accel_m_s2) = crate::paper_study::motion_of(self.records, v);
                Arc::new(PreparedMotion::new(dt_s, accel_m_s2))
            })
            .clone()
    }

    /// The records the memo's variants index.
    pub fn records(&self) -> &'r [Vec<motion::Record>] {
        self.records
    }

    /// How many distinct runs it holds.
    pub fn len(&self) -> usize {
        self.runs.as_ref().map_or(0, |runs| runs.lock().map_or(0, |r| r.len()))
    }

    /// Whether it holds no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Each `(structure, variant)` by `method` (the fixed base by
    /// first-order hold), in parallel, in input order: a run already held
    /// is taken from the memo, any other solved and kept.
    pub(crate) fn run_all(&self, runs: &[(&Structure, Variant)], method: Method) -> Vec<Result<Peaks, SolveError>> {
        let motions: Vec<Arc<PreparedMotion>> = runs.iter().map(|(_, v)| self.motion(v)).collect();
        let Some(held) = &self.runs else {
            return runs
                .par_iter()
                .zip(&motions)
                .map_init(ExactCache::default, |cache, ((s, _), m)| crate::run_of(cache, s, m, method))
                .collect();
        };
        let mut digests: Vec<(*const Structure, [u8; 32])> = Vec::new();
        let keys: Vec<RunKey> = runs
            .iter()
            .map(|(s, v)| {
                let digest = match digests.iter().find(|(p, _)| std::ptr::eq(*p, *s)) {
                    Some((_, d)) => *d,
                    None => {
                        let d = RunKey::structure(s);
                        digests.push((*s, d));
                        d
                    }
                };
                RunKey::of(&digest, v, method)
            })
            .collect();
        let kept: Vec<Kept> = {
            let mut held = held.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
            keys.into_iter().map(|k| held.entry(k).or_default().clone()).collect()
        };
        runs.par_iter()
            .zip(&kept)
            .zip(&motions)
            .map_init(ExactCache::default, |cache, (((s, _), kept), m)| {
                kept.get_or_init(|| crate::run_of(cache, s, m, method)).clone()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper_study::{compute_for, compute_for_in, tests::small_study};
    use params::study_file::{ShearReading, StudyReadings, UbDivisor};

    fn readings() -> StudyReadings {
        StudyReadings {
            components: vec![1],
            compression_factor: 2.0,
            compression_candidates: vec![2.0],
            ub_divisor: UbDivisor::PeakGroundDisplacement,
            shear: ShearReading::Elastic,
            damping: frame::IsolatedDamping::RayleighWhole,
            integrator: Default::default(),
        }
    }

    #[test]
    fn a_kept_run_is_the_fresh_run_and_only_new_inputs_are_solved() {
        let (b, designs, records) = small_study();
        let memo = RunMemo::new(&records);
        let r = readings();
        let first = compute_for_in(&memo, &b, &designs, &r, Method::Exact).unwrap();
        // Two variants (as recorded, reduced) on the fixed base and two designs.
        assert_eq!(memo.len(), 6);
        // Only the post-processing differs: every run is taken from the memo.
        let other_divisor = StudyReadings { ub_divisor: UbDivisor::Centimetres, ..r.clone() };
        let again = compute_for_in(&memo, &b, &designs, &other_divisor, Method::Exact).unwrap();
        assert_eq!(memo.len(), 6);
        assert_eq!((again.fixed, again.isolated), (first.fixed.clone(), first.isolated.clone()));
        // Another component: its six runs are new.
        let other_component = StudyReadings { components: vec![2], ..r.clone() };
        compute_for_in(&memo, &b, &designs, &other_component, Method::Exact).unwrap();
        assert_eq!(memo.len(), 12);
        // One design's friction changed: its two runs are solved afresh, and
        // equal a run without the memo.
        let mut changed = designs.clone();
        changed[1].mu_r *= 1.5;
        let kept = compute_for_in(&memo, &b, &changed, &r, Method::Exact).unwrap();
        assert_eq!(memo.len(), 14);
        let fresh = compute_for(&b, &changed, &records, &r, Method::Exact).unwrap();
        assert_eq!(kept.isolated, fresh.isolated);
        assert_eq!(kept.isolated[0], first.isolated[0], "the unchanged design is the kept one");
        assert_ne!(kept.isolated[1], first.isolated[1]);
        // Another method is another run.
        let trbdf2 = Method::TrBdf2(dynamics::Tolerances { rtol: 1e-6, atol: 1e-9, ..Default::default() });
        compute_for_in(&memo, &b, &designs, &r, trbdf2).unwrap();
        assert_eq!(memo.len(), 20, "the method is part of a run's inputs");
    }

    #[test]
    fn a_memo_of_motions_only_keeps_no_run_and_changes_nothing() {
        let (b, designs, records) = small_study();
        let r = readings();
        let fresh = compute_for(&b, &designs, &records, &r, Method::Exact).unwrap();
        let memo = RunMemo::motions_only(&records);
        for _ in 0..2 {
            let again = compute_for_in(&memo, &b, &designs, &r, Method::Exact).unwrap();
            assert_eq!((&again.fixed, &again.isolated), (&fresh.fixed, &fresh.isolated));
        }
        assert_eq!(memo.len(), 0, "no run kept");
        assert!(!memo.motions.lock().unwrap().is_empty(), "the records as the runs use them are");
    }
}
