//! A histogram in logarithmic bins (the impact speeds of detected contacts).

/// Counts in logarithmic bins: bin k holds values in [lo 10^(k/per_decade), lo 10^((k+1)/per_decade)).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LogHistogram {
    pub lo: f64,
    pub per_decade: u32,
    /// Below `lo`, the bins, above the last bin.
    pub under: u64,
    pub counts: Vec<u64>,
    pub over: u64,
}

impl LogHistogram {
    /// Impact speeds in gamma d: 1e-6 to 1e4, 20 bins a decade.
    pub fn impact_speeds() -> Self {
        Self {
            lo: 1e-6,
            per_decade: 20,
            under: 0,
            counts: vec![0; 200],
            over: 0,
        }
    }

    /// Add the counts of another histogram of the same bins.
    pub fn merge(&mut self, o: &LogHistogram) {
        debug_assert!(self.lo == o.lo && self.counts.len() == o.counts.len());
        self.under += o.under;
        self.over += o.over;
        for (c, a) in self.counts.iter_mut().zip(&o.counts) {
            *c += a;
        }
    }

    #[inline]
    pub fn add(&mut self, value: f64) {
        if value.is_nan() || value < self.lo {
            self.under += 1;
            return;
        }
        let k = ((value / self.lo).log10() * self.per_decade as f64) as usize;
        match self.counts.get_mut(k) {
            Some(c) => *c += 1,
            None => self.over += 1,
        }
    }
}
