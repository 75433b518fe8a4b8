//! A sampled closed-loop run.

use crate::law::Output;
use crate::reference::Reference;

/// Samples of a closed-loop run: at each time `t()[k]` the state `x()[k]`,
/// the reference `reference()[k]` and the law's output `out()[k]` there.
/// Built sample by sample with [`push`](Trajectory::push), so the four
/// always have the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory<const N: usize> {
    pub(crate) t: Vec<f64>,
    pub(crate) x: Vec<[f64; N]>,
    pub(crate) reference: Vec<Reference<N>>,
    pub(crate) out: Vec<Output<N>>,
}

impl<const N: usize> Trajectory<N> {
    /// An empty trajectory.
    pub fn new() -> Self {
        Trajectory {
            t: Vec::new(),
            x: Vec::new(),
            reference: Vec::new(),
            out: Vec::new(),
        }
    }

    /// An empty trajectory with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        Trajectory {
            t: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            reference: Vec::with_capacity(n),
            out: Vec::with_capacity(n),
        }
    }

    /// Empties the trajectory for another run, keeping its memory and
    /// making room for `n` samples (a sweep reuses one a worker: its pages
    /// stay mapped from run to run).
    pub(crate) fn reuse(mut self, n: usize) -> Self {
        self.t.clear();
        self.x.clear();
        self.reference.clear();
        self.out.clear();
        self.t.reserve(n);
        self.x.reserve(n);
        self.reference.reserve(n);
        self.out.reserve(n);
        self
    }

    /// Sample times, in the order pushed (increasing for a simulated run).
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// States x1..xN at each sample.
    pub fn x(&self) -> &[[f64; N]] {
        &self.x
    }

    /// y_d and its derivatives at each sample.
    pub fn reference(&self) -> &[Reference<N>] {
        &self.reference
    }

    /// u, z, α, V, V̇ of the law at each sample.
    pub fn out(&self) -> &[Output<N>] {
        &self.out
    }

    /// Appends one sample.
    pub fn push(&mut self, t: f64, x: [f64; N], reference: Reference<N>, out: Output<N>) {
        self.t.push(t);
        self.x.push(x);
        self.reference.push(reference);
        self.out.push(out);
    }

    /// Every `stride`-th sample (0, stride, 2·stride, …) and the last one:
    /// a smaller copy for files and figures. A stride of 0 or 1 copies all.
    ///
    /// ```
    /// use blf_runtime::{Output, Reference, Trajectory};
    /// let mut run = Trajectory::<1>::new();
    /// let out = Output { u: 0.0, z: [0.0], alpha: [0.0], v: 0.0, v_dot: 0.0 };
    /// for k in 0..=10 {
    ///     run.push(k as f64, [0.0], Reference::new(0.0, [0.0]), out);
    /// }
    /// assert_eq!(run.decimate(4).t(), [0.0, 4.0, 8.0, 10.0]);
    /// ```
    pub fn decimate(&self, stride: usize) -> Trajectory<N> {
        let stride = stride.max(1);
        let n = self.len();
        let keep = |k: &usize| k.is_multiple_of(stride) || k + 1 == n;
        Trajectory {
            t: (0..n).filter(keep).map(|k| self.t[k]).collect(),
            x: (0..n).filter(keep).map(|k| self.x[k]).collect(),
            reference: (0..n).filter(keep).map(|k| self.reference[k]).collect(),
            out: (0..n).filter(keep).map(|k| self.out[k]).collect(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The output y = x1 at each sample.
    pub fn y(&self) -> impl Iterator<Item = f64> + '_ {
        self.x.iter().map(|x| x[0])
    }

    /// The tracking error z1 at each sample.
    pub fn z1(&self) -> impl Iterator<Item = f64> + '_ {
        self.out.iter().map(|o| o.z[0])
    }

    /// The control u at each sample.
    pub fn u(&self) -> impl Iterator<Item = f64> + '_ {
        self.out.iter().map(|o| o.u)
    }
}
