//! Which shard of a study runs what: a shard is named `I/N` (1-based) on the command line
//! or read from a batch scheduler's variables, and each case, refinement and plan belongs
//! to the shard its name hashes to, so adding one moves no other.

use sha2::{Digest, Sha256};

/// Shard `index` of `count` (1 ≤ index ≤ count).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// 1-based.
    pub index: u32,
    /// How many shards the study is split into.
    pub count: u32,
}

/// The most shards a study may be split into.
pub const MAX_SHARDS: u32 = 10_000;

impl Shard {
    /// `I/N`, as `--shard` takes it.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let fix = "give I/N with 1 ≤ I ≤ N, e.g. 2/4, or auto";
        let (i, n) = text.split_once('/').ok_or_else(|| format!("`{text}` is not I/N; {fix}"))?;
        let number =
            |s: &str| s.trim().parse::<u32>().map_err(|_| format!("`{text}`: `{s}` is not a whole number; {fix}"));
        Shard::new(number(i)?, number(n)?).map_err(|e| format!("`{text}`: {e}; {fix}"))
    }

    /// Shard `index` of `count`, checked.
    pub fn new(index: u32, count: u32) -> Result<Shard, String> {
        if count == 0 || count > MAX_SHARDS {
            Err(format!("{count} shards: the count must be 1..={MAX_SHARDS}"))
        } else if index == 0 || index > count {
            Err(format!("shard {index} of {count}: the index must be 1..={count}"))
        } else {
            Ok(Shard { index, count })
        }
    }

    /// Whether the case, refinement or plan with this key (see [`case_key`],
    /// [`refinement_key`], [`plan_key`]) is this shard's.
    pub fn owns(&self, key: &str) -> bool {
        shard_of(key, self.count) == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The shard (1-based) of `count` that `key` belongs to: SHA-256 of the key, its first
/// eight bytes as a number, modulo `count`. Fixed by the key alone, on every machine and in
/// every version.
pub fn shard_of(key: &str, count: u32) -> u32 {
    let digest = Sha256::digest(key.as_bytes());
    let head = u64::from_be_bytes(digest[..8].try_into().expect("a SHA-256 digest has 32 bytes"));
    (head % u64::from(count.max(1))) as u32 + 1
}

/// A case's key: its id.
pub fn case_key(id: &str) -> String {
    format!("case {id}")
}

/// A suite refinement's key.
pub fn refinement_key(name: &str) -> String {
    format!("refine {name}")
}

/// A suite plan's key.
pub fn plan_key(name: &str) -> String {
    format!("plan {name}")
}

/// What `run --shard` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardRequest {
    /// `I/N`.
    Given(Shard),
    /// `auto`: from the batch scheduler's variables.
    Auto,
}

impl ShardRequest {
    /// `I/N` or `auto`.
    pub fn parse(text: &str) -> Result<ShardRequest, String> {
        if text == "auto" {
            Ok(ShardRequest::Auto)
        } else {
            Shard::parse(text).map(ShardRequest::Given)
        }
    }

    /// The shard, and where it came from; `count` is `--shard-count`, which only
    /// `auto` reads (Kubernetes does not tell a pod its job's completions; a Slurm task
    /// submitted alone again does not know its first array's size).
    pub fn resolve(self, count: Option<u32>, var: impl Fn(&str) -> Option<String>) -> Result<FoundShard, String> {
        match self {
            ShardRequest::Given(shard) if count.is_some_and(|c| c != shard.count) => Err(format!(
                "--shard {shard} with --shard-count {}: they disagree; --shard-count goes with --shard auto",
                count.unwrap_or_default()
            )),
            ShardRequest::Given(shard) => Ok(FoundShard { shard, source: "--shard".to_owned() }),
            ShardRequest::Auto => shard_from_env(var, count),
        }
    }
}

/// Where `--shard auto` found the shard.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FoundShard {
    /// The shard.
    pub shard: Shard,
    /// Which scheduler's variables gave it, with their values, as the run says it.
    pub source: String,
}

/// The shard a batch scheduler gives this process, from its environment (`var` reads one
/// variable): a Slurm array task (`SLURM_ARRAY_TASK_ID`, `_MIN`, `_COUNT`, and `_STEP`
/// when the array has one: its place in the array; with `count`, task K is shard K of
/// `count`), else a Kubernetes Indexed Job's `JOB_COMPLETION_INDEX` (0-based) with `count`
/// given on the command line.
pub fn shard_from_env(var: impl Fn(&str) -> Option<String>, count: Option<u32>) -> Result<FoundShard, String> {
    let read =
        |name: &str| -> Result<Option<i64>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => v.trim().parse::<i64>().map(Some).map_err(|_| {
                    format!("--shard auto: {name}={v} is not a whole number; unset it or give --shard I/N")
                }),
            }
        };
    if let Some(id) = read("SLURM_ARRAY_TASK_ID")? {
        let missing =
            |name: &str| format!("--shard auto: SLURM_ARRAY_TASK_ID is set but {name} is not; give --shard I/N");
        let min = read("SLURM_ARRAY_TASK_MIN")?.ok_or_else(|| missing("SLURM_ARRAY_TASK_MIN"))?;
        let total = read("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| missing("SLURM_ARRAY_TASK_COUNT"))?;
        let step = read("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
        let offset = id - min;
        if offset < 0 || offset % step != 0 {
            return Err(format!(
                "--shard auto: SLURM_ARRAY_TASK_ID={id} is not in the array from {min} by {step}; give --shard I/N"
            ));
        }
        let (index, of, source) = match count {
            // Given the count, task K is shard K of it: a task submitted again alone
            // (`sbatch --array=K`) runs the shard it ran in the whole array.
            Some(n) => {
                if total > i64::from(n) {
                    return Err(format!(
                        "--shard auto: the array has {total} tasks (SLURM_ARRAY_TASK_COUNT), more than --shard-count {n}; \
                         make the two agree"
                    ));
                }
                if !(1..=i64::from(n)).contains(&id) {
                    return Err(format!(
                        "--shard auto: SLURM_ARRAY_TASK_ID={id} is not a shard of --shard-count {n} (1 to {n}); \
                         number the array from 1 (--array=1-{n})"
                    ));
                }
                (id, i64::from(n), format!("Slurm array task SLURM_ARRAY_TASK_ID={id} of --shard-count {n}"))
            }
            None => (
                offset / step + 1,
                total,
                format!(
                    "Slurm array task SLURM_ARRAY_TASK_ID={id} (SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_COUNT={total}{})",
                    if step == 1 { String::new() } else { format!(", SLURM_ARRAY_TASK_STEP={step}") }
                ),
            ),
        };
        let shard = Shard::new(u32::try_from(index).unwrap_or(u32::MAX), u32::try_from(of).unwrap_or(0))
            .map_err(|e| format!("--shard auto (Slurm): {e}"))?;
        return Ok(FoundShard { shard, source });
    }
    if let Some(index) = read("JOB_COMPLETION_INDEX")? {
        let count = count.ok_or_else(|| {
            "--shard auto: JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job) but the job's completions are not \
             known here; add --shard-count N (the job's spec.completions)"
                .to_owned()
        })?;
        let index = u32::try_from(index + 1).unwrap_or(0);
        let shard = Shard::new(index, count).map_err(|e| format!("--shard auto (Kubernetes): {e}"))?;
        let source = format!("Kubernetes Indexed Job JOB_COMPLETION_INDEX={} of {count} (--shard-count)", index - 1);
        return Ok(FoundShard { shard, source });
    }
    Err("--shard auto: no scheduler's variables are set (SLURM_ARRAY_TASK_ID for a Slurm array, \
         JOB_COMPLETION_INDEX for a Kubernetes Indexed Job); give --shard I/N"
        .to_owned())
}

/// SHA-256 of `bytes` in hex: how a shard records what it ran.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| vars.iter().find(|(k, _)| *k == name).map(|(_, v)| (*v).to_owned())
    }

    #[test]
    fn each_kind_of_unit_has_its_own_key_and_the_same_shard_in_every_version() {
        // SHA-256 of the key, its first eight bytes big-endian, modulo the count, plus one:
        // computed apart (Python's hashlib) for these keys.
        let pinned = [
            (case_key("exercise"), [2, 2, 2, 5]),
            (refinement_key("exercise"), [1, 1, 3, 5]),
            (plan_key("still-life"), [1, 2, 1, 7]),
            (refinement_key("pool"), [2, 1, 4, 6]),
            (plan_key("asset"), [1, 1, 3, 7]),
        ];
        for (key, shards) in pinned {
            assert_eq!([2, 3, 4, 7].map(|n| shard_of(&key, n)), shards, "{key}");
        }
        assert_eq!(sha256_hex(b"abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    }

    #[test]
    fn a_given_shard_and_a_shard_count_must_agree() {
        let given = ShardRequest::Given(Shard { index: 2, count: 4 });
        let none = |_: &str| None;
        assert_eq!(given.resolve(None, none).unwrap().shard, Shard { index: 2, count: 4 });
        assert_eq!(given.resolve(Some(4), none).unwrap().source, "--shard");
        let error = given.resolve(Some(3), none).unwrap_err();
        assert!(error.contains("--shard 2/4 with --shard-count 3: they disagree"), "{error}");
    }

    #[test]
    fn a_slurm_task_outside_its_array_is_refused() {
        let task = |id: &str, min: &str, step: &str| {
            let vars = [
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", min),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_STEP", step),
            ];
            shard_from_env(env(&vars), None)
        };
        // Below the array's first task (on its step), and between two tasks of a step of 2.
        assert!(task("1", "3", "1").unwrap_err().contains("SLURM_ARRAY_TASK_ID=1 is not in the array from 3 by 1"));
        assert!(task("4", "1", "2").unwrap_err().contains("is not in the array from 1 by 2"));
        assert_eq!(task("5", "1", "2").unwrap().shard, Shard { index: 3, count: 4 });
    }

    #[test]
    fn parses_i_of_n_and_refuses_the_rest() {
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        assert_eq!(Shard::parse("1/1"), Ok(Shard { index: 1, count: 1 }));
        for bad in ["0/4", "5/4", "2", "a/4", "2/0", "-1/4", "1/10001"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn slurm_array_with_a_minimum_and_a_step() {
        let vars = [
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ];
        // 3, 5, 7: task 7 is the third.
        assert_eq!(shard_from_env(env(&vars), None).unwrap().shard, Shard { index: 3, count: 3 });
        let vars = [("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert_eq!(shard_from_env(env(&vars), None).unwrap().shard, Shard { index: 1, count: 4 });
        assert!(shard_from_env(env(&vars), Some(5)).is_err());
        let vars = [("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_MIN", "1")];
        assert!(shard_from_env(env(&vars), None).unwrap_err().contains("SLURM_ARRAY_TASK_COUNT"));
    }

    #[test]
    fn with_a_shard_count_a_slurm_task_is_the_shard_of_its_id_also_submitted_alone() {
        let task = |id: &str, min: &str, tasks: &str, count: u32| {
            let vars = [("SLURM_ARRAY_TASK_ID", id), ("SLURM_ARRAY_TASK_MIN", min), ("SLURM_ARRAY_TASK_COUNT", tasks)];
            shard_from_env(env(&vars), Some(count))
        };
        // Task 2 of the array 1-4: shard 2/4 with the count or without it.
        assert_eq!(task("2", "1", "4", 4).unwrap().shard, Shard { index: 2, count: 4 });
        // Task 3 submitted again alone (--array=3: the array 3-3 of one task) is still 3/4,
        // where its place in that array would make it 1/1.
        let again = task("3", "3", "1", 4).unwrap();
        assert_eq!(again.shard, Shard { index: 3, count: 4 });
        assert_eq!(again.source, "Slurm array task SLURM_ARRAY_TASK_ID=3 of --shard-count 4");
        let vars = [("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_MIN", "3"), ("SLURM_ARRAY_TASK_COUNT", "1")];
        assert_eq!(shard_from_env(env(&vars), None).unwrap().shard, Shard { index: 1, count: 1 });
        // An array larger than the count, and task IDs outside 1..=count, are refused.
        assert!(task("2", "1", "5", 4)
            .unwrap_err()
            .contains("the array has 5 tasks (SLURM_ARRAY_TASK_COUNT), more than --shard-count 4"));
        assert!(task("0", "0", "4", 4)
            .unwrap_err()
            .contains("SLURM_ARRAY_TASK_ID=0 is not a shard of --shard-count 4 (1 to 4)"));
        assert!(task("5", "5", "1", 4).unwrap_err().contains("number the array from 1 (--array=1-4)"));
        assert_eq!(task("4", "4", "1", 4).unwrap().shard, Shard { index: 4, count: 4 });
    }

    #[test]
    fn kubernetes_index_is_zero_based_and_needs_a_count() {
        let vars = [("JOB_COMPLETION_INDEX", "3")];
        assert_eq!(shard_from_env(env(&vars), Some(4)).unwrap().shard, Shard { index: 4, count: 4 });
        assert!(shard_from_env(env(&vars), None).unwrap_err().contains("--shard-count"));
        assert!(shard_from_env(env(&vars), Some(3)).is_err());
    }

    #[test]
    fn every_key_in_exactly_one_shard() {
        let keys: Vec<String> = (0..200).map(|k| case_key(&format!("sweep/level-{k}"))).collect();
        for count in 1..=7 {
            let shards: Vec<Shard> = (1..=count).map(|i| Shard::new(i, count).unwrap()).collect();
            for key in &keys {
                assert_eq!(shards.iter().filter(|s| s.owns(key)).count(), 1, "{key} in {count} shards");
            }
            // Every shard gets some of 200 keys: the hash spreads them.
            assert!(shards.iter().all(|s| keys.iter().any(|k| s.owns(k))), "{count}");
        }
    }
}
