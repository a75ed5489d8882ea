//! This process's memory, as Linux reports it.

/// Peak resident memory of this process, bytes (Linux).
pub fn peak_rss() -> Option<u64> {
    rss_field("VmHWM:")
}

/// A `/proc/self/status` field in bytes (`VmHWM:`, `VmRSS:`).
pub fn rss_field(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
