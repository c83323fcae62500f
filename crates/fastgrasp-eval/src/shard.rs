//! Deterministic slices of an evaluation: shard `i/N` owns the global trials with
//! `trial % N == i` (interleaved, so every shard sees every object and takes about the same
//! time). A trial's outcome depends only on its id, so the union of all shards is the
//! unsharded run.

/// Shard `index` of `count` (0-based index).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ShardSpec {
    pub index: u32,
    pub count: u32,
}

impl Default for ShardSpec {
    /// The whole run: shard 0/1.
    fn default() -> Self {
        ShardSpec { index: 0, count: 1 }
    }
}

impl ShardSpec {
    /// Parse `"i/N"` with 0 ≤ i < N.
    pub fn parse(s: &str) -> fastgrasp_core::Result<Self> {
        let bad = |msg: String| fastgrasp_core::Error::config("--shard", format!("`{s}`: {msg}"));
        let (a, b) = s
            .split_once('/')
            .ok_or_else(|| bad("expected i/N, e.g. 0/8".into()))?;
        let index: u32 = a
            .trim()
            .parse()
            .map_err(|_| bad("i is not a number".into()))?;
        let count: u32 = b
            .trim()
            .parse()
            .map_err(|_| bad("N is not a number".into()))?;
        if count == 0 || index >= count {
            return Err(bad(format!(
                "need 0 <= i < N (shards are 0-based: 0/{count} .. {}/{count})",
                count.max(1) - 1
            )));
        }
        Ok(ShardSpec { index, count })
    }

    /// The global trial ids of this shard, ascending, out of `total` trials.
    pub fn trials(&self, total: u64) -> Vec<u64> {
        (self.index as u64..total)
            .step_by(self.count as usize)
            .collect()
    }

    /// File name of this shard's result.
    pub fn file_name(&self) -> String {
        format!("shard-{:04}-of-{:04}.json", self.index, self.count)
    }
}

impl std::fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_trials() {
        let total = 103;
        let mut all: Vec<u64> = (0..5)
            .flat_map(|i| ShardSpec { index: i, count: 5 }.trials(total))
            .collect();
        all.sort();
        assert_eq!(
            all,
            (0..total).collect::<Vec<_>>(),
            "5 shards cover trials 0..103 exactly once"
        );
        assert_eq!(
            ShardSpec::parse("2/8").unwrap(),
            ShardSpec { index: 2, count: 8 }
        );
        let e = ShardSpec::parse("8/8").unwrap_err().to_string();
        assert!(e.contains("--shard") && e.contains("0-based"), "{e}");
        assert!(ShardSpec::parse("8/8").is_err());
        assert!(ShardSpec::parse("1").is_err());
    }
}
