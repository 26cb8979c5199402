//! Shards: a slice of a run's samples, so that a run can be split across
//! processes or machines and merged back (`--shard K/N`).

use std::ops::Range;

use crate::UncertaintyError;

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 1..=count.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// The whole run as one shard.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Shard, UncertaintyError> {
        let bad = |reason: String| UncertaintyError::Shard { shard: text.to_string(), reason };
        let (k, n) = text.split_once('/').ok_or_else(|| bad("write it as K/N, for example 2/4".into()))?;
        let k: usize = k.trim().parse().map_err(|_| bad(format!("`{k}` is not a shard number")))?;
        let n: usize = n.trim().parse().map_err(|_| bad(format!("`{n}` is not a shard count")))?;
        if n == 0 {
            return Err(bad("the shard count must be at least 1".into()));
        }
        if k == 0 || k > n {
            return Err(bad(format!("the shard number must be in 1..={n}")));
        }
        Ok(Shard { index: k, count: n })
    }

    /// The samples of this shard among `samples`: contiguous, the shards
    /// together covering 0..samples once. More shards than samples is an
    /// error, since a shard would be empty.
    pub fn range(&self, samples: usize) -> Result<Range<usize>, UncertaintyError> {
        if self.count > samples {
            return Err(UncertaintyError::Shard {
                shard: format!("{}/{}", self.index, self.count),
                reason: format!("{} shards for {samples} samples: a shard would be empty", self.count),
            });
        }
        Ok((self.index - 1) * samples / self.count..self.index * samples / self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_sample_once() {
        for n in 1..=7 {
            let mut all = Vec::new();
            for k in 1..=n {
                all.extend(Shard { index: k, count: n }.range(20).unwrap());
            }
            assert_eq!(all, (0..20).collect::<Vec<_>>(), "{n} shards");
        }
    }

    #[test]
    fn bad_shards_are_errors() {
        for bad in ["0/4", "5/4", "1/0", "a/4", "3", "2/x"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        assert!(Shard { index: 1, count: 9 }.range(8).unwrap_err().to_string().contains("would be empty"));
    }
}
