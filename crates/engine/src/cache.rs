//! The size of the machine's last-level cache, which decides whether the step loop
//! prefetches the boxed bond states (docs/engine.md, *Beyond the caches*).

use std::sync::OnceLock;

/// Assumed where the system does not tell: the L3 slice of one core complex of recent x86
/// server and desktop parts.
const FALLBACK_BYTES: usize = 32 << 20;

/// Bytes of the largest cache the system reports for CPU 0 (Linux sysfs), read once.
pub(crate) fn last_level_bytes() -> usize {
    static BYTES: OnceLock<usize> = OnceLock::new();
    *BYTES.get_or_init(|| read_sysfs().unwrap_or(FALLBACK_BYTES))
}

fn read_sysfs() -> Option<usize> {
    let dir = std::fs::read_dir("/sys/devices/system/cpu/cpu0/cache").ok()?;
    dir.filter_map(|e| {
        let path = e.ok()?.path();
        let name = path.file_name()?.to_str()?;
        if !name.starts_with("index") {
            return None;
        }
        parse_size(&std::fs::read_to_string(path.join("size")).ok()?)
    })
    .max()
}

/// Parses a sysfs cache size: a number with an optional `K`, `M` or `G` suffix (binary
/// multiples), as in `32768K`.
fn parse_size(text: &str) -> Option<usize> {
    let t = text.trim();
    let (digits, shift) = match t.as_bytes().last()? {
        b'K' => (&t[..t.len() - 1], 10),
        b'M' => (&t[..t.len() - 1], 20),
        b'G' => (&t[..t.len() - 1], 30),
        _ => (t, 0),
    };
    digits.parse::<usize>().ok()?.checked_mul(1 << shift).filter(|&b| b > 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sysfs_sizes_parse_with_and_without_a_suffix() {
        assert_eq!(parse_size("32768K\n"), Some(32 << 20));
        assert_eq!(parse_size("1M"), Some(1 << 20));
        assert_eq!(parse_size("2G"), Some(2 << 30));
        assert_eq!(parse_size("512"), Some(512));
        for bad in ["", "K", "12Q", "-1K", "0K", "99999999999999999999G"] {
            assert_eq!(parse_size(bad), None, "{bad:?}");
        }
    }
}
