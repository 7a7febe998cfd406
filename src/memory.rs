//! Memory budgets: what a command will allocate, estimated from the input's size before it
//! starts, against the memory available (`MemAvailable` of /proc/meminfo) or `--max-memory`. A
//! command that would not fit is refused with the estimate, the limit and the way out (exit 3)
//! instead of aborting on an allocation failure halfway.

#[cfg(test)]
use crate::bytes::human;
use crate::error::{Error, Result};

/// Bytes the system can give a process without swapping (Linux `MemAvailable`), if known.
pub fn available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Refuses `estimate` bytes when they exceed `max` (from `--max-memory`) or, without it, the
/// memory available; passes when neither is known.
pub fn check(what: String, estimate: u64, max: Option<u64>, way_out: &str) -> Result<()> {
    let (limit, source) = match max {
        Some(m) => (m, "allowed by --max-memory"),
        None => match available() {
            Some(a) => (a, "available"),
            None => return Ok(()),
        },
    };
    if estimate > limit {
        return Err(Error::TooBig {
            what,
            estimate,
            limit,
            limit_source: source.into(),
            way_out: way_out.into(),
        });
    }
    Ok(())
}

/// Peak bytes of planning on a `cells`-cell map with `headings` cost layers held at
/// `bytes_per_cost` (4 Float32, 1 quantised) with `searches` searches held at once (1 for
/// `plan` and `costdist`, 2 for `corridor`) and `written` bytes per cell of results held
/// (0 for `plan`; 5 for a surface: f32 cost and u8 backlink): the interleaved costs, per search
/// its state (8 B/cell: f32 g, u32 parent) and open list (8 B per entry; the frontier and stale
/// entries, allowed 1 B/cell on average), and the results. Bands are read in strips of ~4 M
/// cells, which is not counted.
pub fn plan_bytes(
    cells: u64,
    headings: u64,
    bytes_per_cost: u64,
    searches: u64,
    written: u64,
) -> u64 {
    cells * (headings * bytes_per_cost + searches * (8 + 1) + written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimates_are_refused_above_the_limit() {
        assert_eq!(human(12 << 30), "12.0 GiB");
        // The 20 000² 8-heading map: 16.4 GB in Float32, 6.8 GB quantised (measured:
        // 6.04 GiB peak, docs/performance.md).
        assert_eq!(plan_bytes(20_000 * 20_000, 8, 4, 1, 0), 16_400_000_000);
        assert!(plan_bytes(20_000 * 20_000, 8, 1, 1, 0) < 8 << 30);
        let e = check("planning".into(), 10 << 30, Some(1 << 30), "use a window").unwrap_err();
        assert_eq!(e.exit_code(), crate::error::exit_code::TOO_BIG);
        assert!(e.to_string().contains("10.0 GiB") && e.to_string().contains("--max-memory"));
        assert!(check("planning".into(), 1 << 20, Some(1 << 30), "").is_ok());
    }
}
