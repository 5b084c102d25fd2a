//! Streaming reductions of scan columns: min/argmin, max/argmax, sum/count (mean) and
//! histograms, plus per-status counts. Merging two accumulators of consecutive index
//! ranges in order gives the accumulator of the union, exactly (ties keep the first index;
//! sums are added in range order).

/// Reduction state of one column. NaN values are skipped (they mark poses where the
/// metric is undefined; their status says why); ±inf take part in min/max/sum.
#[derive(Debug, Clone, PartialEq)]
pub struct Acc {
    /// Smallest value (+inf when no value was seen).
    pub min: f64,
    /// Global index of the first smallest value (−1 when none).
    pub argmin: i64,
    /// Largest value (−inf when none).
    pub max: f64,
    /// Global index of the first largest value (−1 when none).
    pub argmax: i64,
    /// Sum of the non-NaN values (in index order within a sub-chunk, sub-chunks in order).
    pub sum: f64,
    /// Number of non-NaN values.
    pub count: u64,
    /// Histogram edges (None = no histogram).
    pub edges: Option<Vec<f64>>,
    /// Histogram counts (`edges.len() − 1` bins).
    pub hist: Vec<u64>,
}

impl Acc {
    /// Empty accumulator, optionally with histogram edges.
    pub fn new(edges: Option<Vec<f64>>) -> Self {
        let nb = edges.as_ref().map(|e| e.len().saturating_sub(1)).unwrap_or(0);
        Acc { min: f64::INFINITY, argmin: -1, max: f64::NEG_INFINITY, argmax: -1, sum: 0.0, count: 0, edges, hist: vec![0; nb] }
    }

    /// Add value `v` at global index `i`.
    #[inline]
    pub fn push(&mut self, i: u64, v: f64) {
        if v.is_nan() {
            return;
        }
        if v < self.min || self.argmin < 0 {
            self.min = v;
            self.argmin = i as i64;
        }
        if v > self.max || self.argmax < 0 {
            self.max = v;
            self.argmax = i as i64;
        }
        self.sum += v;
        self.count += 1;
        if let Some(e) = &self.edges {
            if let (Some(first), Some(last)) = (e.first(), e.last()) {
                if v >= *first && v <= *last {
                    // numpy.histogram: bins [e_j, e_{j+1}), the last one closed
                    let j = e.partition_point(|x| *x <= v).saturating_sub(1).min(self.hist.len().saturating_sub(1));
                    if let Some(h) = self.hist.get_mut(j) {
                        *h += 1;
                    }
                }
            }
        }
    }

    /// Merge the accumulator of the *following* index range.
    pub fn merge(&mut self, o: &Acc) {
        if o.argmin >= 0 && (self.argmin < 0 || o.min < self.min) {
            self.min = o.min;
            self.argmin = o.argmin;
        }
        if o.argmax >= 0 && (self.argmax < 0 || o.max > self.max) {
            self.max = o.max;
            self.argmax = o.argmax;
        }
        self.sum += o.sum;
        self.count += o.count;
        for (a, b) in self.hist.iter_mut().zip(&o.hist) {
            *a += *b;
        }
    }

    /// Mean of the non-NaN values (NaN when none).
    pub fn mean(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            self.sum / self.count as f64
        }
    }
}

/// Reduction of a whole range: one [`Acc`] per column and the count of each status code.
#[derive(Debug, Clone, PartialEq)]
pub struct ReduceOut {
    pub cols: Vec<Acc>,
    /// `status_counts[c]` = number of poses with status code `c` (0..=7).
    pub status_counts: [u64; 8],
    /// Number of poses seen.
    pub n: u64,
}

impl ReduceOut {
    /// Empty reduction with the given histogram specs (one per column).
    pub fn new(bins: &[Option<Vec<f64>>]) -> Self {
        ReduceOut { cols: bins.iter().map(|b| Acc::new(b.clone())).collect(), status_counts: [0; 8], n: 0 }
    }
    /// Add one pose's values and status.
    #[inline]
    pub fn push(&mut self, i: u64, vals: &[f64], status: u8) {
        for (a, v) in self.cols.iter_mut().zip(vals) {
            a.push(i, *v);
        }
        if let Some(c) = self.status_counts.get_mut(status as usize) {
            *c += 1;
        }
        self.n += 1;
    }
    /// Merge the reduction of the following range.
    pub fn merge(&mut self, o: &ReduceOut) {
        for (a, b) in self.cols.iter_mut().zip(&o.cols) {
            a.merge(b);
        }
        for (a, b) in self.status_counts.iter_mut().zip(&o.status_counts) {
            *a += *b;
        }
        self.n += o.n;
    }
}
