//! The memory this process may use, for the default `--max-memory`: the least of half the
//! machine's memory, the process's own limits (`RLIMIT_AS` and `RLIMIT_DATA`, what `ulimit
//! -v` and `ulimit -d` set) and its control group's (`memory.max` under cgroup v2,
//! `memory.limit_in_bytes` under v1: what Slurm and containers set). Each is read from
//! `/proc` and `/sys` as text; a source that cannot be read sets no limit.

use std::path::Path;

/// One limit and where it comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limit {
    /// Bytes.
    pub bytes: u64,
    /// Its source, in a few words (`half the machine's memory`, `ulimit -v`).
    pub source: &'static str,
}

/// The default memory budget: the least limit, or 8 GiB when none can be read.
pub fn default_memory() -> Limit {
    least(&[
        machine_half(),
        proc_limit("Max address space", "ulimit -v"),
        proc_limit("Max data size", "ulimit -d"),
        cgroup_limit(),
    ])
    .unwrap_or(Limit {
        bytes: 8 << 30,
        source: "the default 8 GiB",
    })
}

fn least(limits: &[Option<Limit>]) -> Option<Limit> {
    limits.iter().flatten().copied().min_by_key(|l| l.bytes)
}

fn read(path: impl AsRef<Path>) -> Option<String> {
    std::fs::read_to_string(path).ok()
}

fn machine_half() -> Option<Limit> {
    let text = read("/proc/meminfo")?;
    meminfo_total(&text).map(|b| Limit {
        bytes: b / 2,
        source: "half the machine's memory",
    })
}

/// `MemTotal` of `/proc/meminfo`, bytes.
fn meminfo_total(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

fn proc_limit(name: &str, source: &'static str) -> Option<Limit> {
    let text = read("/proc/self/limits")?;
    soft_limit(&text, name).map(|bytes| Limit { bytes, source })
}

/// The soft limit on the line of `/proc/self/limits` named `name`, unless unlimited.
fn soft_limit(text: &str, name: &str) -> Option<u64> {
    let rest = text.lines().find_map(|l| l.strip_prefix(name))?;
    rest.split_whitespace().next()?.parse().ok()
}

fn cgroup_limit() -> Option<Limit> {
    let groups = read("/proc/self/cgroup")?;
    let source = "the control group's memory limit";
    let (v2, v1) = cgroup_paths(&groups);
    let mut found = Vec::new();
    if let Some(p) = v2 {
        found.push(cgroup_file("/sys/fs/cgroup", &p, "memory.max"));
    }
    if let Some(p) = v1 {
        found.push(cgroup_file(
            "/sys/fs/cgroup/memory",
            &p,
            "memory.limit_in_bytes",
        ));
    }
    found
        .into_iter()
        .flatten()
        .min()
        .map(|bytes| Limit { bytes, source })
}

/// The process's cgroup v2 path (`0::/path`) and v1 memory path (`N:memory:/path`).
fn cgroup_paths(text: &str) -> (Option<String>, Option<String>) {
    let mut v2 = None;
    let mut v1 = None;
    for line in text.lines() {
        let mut parts = line.splitn(3, ':');
        let (Some(id), Some(controllers), Some(path)) = (parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        if id == "0" && controllers.is_empty() {
            v2 = Some(path.to_string());
        } else if controllers.split(',').any(|c| c == "memory") {
            v1 = Some(path.to_string());
        }
    }
    (v2, v1)
}

/// The least limit in `file` of the cgroup at `path` under `root` and its ancestors; inside a
/// container the group's own folder is often the mount's root, which is read too.
fn cgroup_file(root: &str, path: &str, file: &str) -> Option<u64> {
    let mut best: Option<u64> = None;
    let mut dir = Path::new(root).join(path.trim_start_matches('/'));
    loop {
        if let Some(b) = read(dir.join(file)).as_deref().and_then(cgroup_value) {
            best = Some(best.map_or(b, |x| x.min(b)));
        }
        if dir == Path::new(root) || !dir.pop() {
            break;
        }
    }
    best
}

/// A cgroup memory limit: `max` (v2) and the v1 "unlimited" (a page-rounded `i64::MAX`) set
/// none.
fn cgroup_value(text: &str) -> Option<u64> {
    let t = text.trim();
    if t == "max" {
        return None;
    }
    let b: u64 = t.parse().ok()?;
    (b < 1 << 62).then_some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_read_from_the_kernels_text() {
        let limits = "Limit                     Soft Limit           Hard Limit           Units     \n\
                      Max data size             unlimited            unlimited            bytes     \n\
                      Max address space         4294967296           unlimited            bytes     \n";
        assert_eq!(soft_limit(limits, "Max address space"), Some(4 << 30));
        assert_eq!(soft_limit(limits, "Max data size"), None);
        assert_eq!(
            meminfo_total("MemTotal:       24576000 kB\nMemFree: 1 kB\n"),
            Some(24576000 * 1024)
        );
        assert_eq!(
            cgroup_paths("12:memory:/slurm/uid_0/job_7\n0::/user.slice/x.scope\n"),
            (
                Some("/user.slice/x.scope".to_string()),
                Some("/slurm/uid_0/job_7".to_string())
            )
        );
        assert_eq!(cgroup_paths("4:cpu,memory:/a\n").1, Some("/a".to_string()));
        assert_eq!(cgroup_value("max\n"), None);
        assert_eq!(cgroup_value("9223372036854771712\n"), None);
        assert_eq!(cgroup_value("2147483648\n"), Some(2 << 30));
    }

    #[test]
    fn the_least_limit_wins_and_says_where_it_comes_from() {
        let a = Limit {
            bytes: 12 << 30,
            source: "half the machine's memory",
        };
        let b = Limit {
            bytes: 4 << 30,
            source: "ulimit -v",
        };
        assert_eq!(least(&[Some(a), None, Some(b)]), Some(b));
        assert_eq!(least(&[None, None]), None);
        let here = default_memory();
        assert!(here.bytes > 0);
    }

    #[test]
    fn a_cgroup_limit_is_the_least_of_the_group_and_its_ancestors() {
        let dir = tempfile::tempdir().expect("tmp");
        let root = dir.path().to_str().expect("utf-8");
        std::fs::create_dir_all(dir.path().join("slurm/job_7")).expect("mkdir");
        std::fs::write(dir.path().join("slurm/memory.max"), "1073741824\n").expect("w");
        std::fs::write(dir.path().join("slurm/job_7/memory.max"), "max\n").expect("w");
        assert_eq!(
            cgroup_file(root, "/slurm/job_7", "memory.max"),
            Some(1 << 30)
        );
        assert_eq!(cgroup_file(root, "/elsewhere", "memory.max"), None);
        std::fs::write(dir.path().join("memory.max"), "536870912\n").expect("w");
        assert_eq!(cgroup_file(root, "/elsewhere", "memory.max"), Some(1 << 29));
    }
}
