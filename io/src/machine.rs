//! What the operating system says of this process's memory, for the
//! budget of a run ([`corrugation::budget::Budget::check`]): the files
//! /proc/meminfo, /proc/self/limits and /proc/self/status read here, their
//! text read by the core ([`MachineMemory::from_proc`]). Where there is no
//! /proc, the core's fallback applies (4 GiB available, no address-space
//! limit).
//!
//! # Example
//!
//! ```
//! let m = corrugation_io::machine::memory();
//! assert!(m.available() > 0.0);
//! let budget = corrugation::budget::Budget::new(Some(1.0), false).unwrap();
//! assert!(budget.check(&m, "a small run", 1e6, 1.0).is_ok());
//! ```

use corrugation::budget::MachineMemory;

/// The memory available now and the room under the address-space limit
/// (`ulimit -v`) of this process, asked of /proc now.
pub fn memory() -> MachineMemory {
    let read = |path: &str| std::fs::read_to_string(path).ok();
    MachineMemory::from_proc(
        read("/proc/meminfo").as_deref(),
        read("/proc/self/limits").as_deref(),
        read("/proc/self/status").as_deref(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_machine_says_its_memory_where_it_has_a_proc() {
        let m = memory();
        if std::path::Path::new("/proc/meminfo").exists() {
            let kb = m.available_bytes.unwrap() / 1024.0;
            assert!(kb >= 1.0 && kb.fract() == 0.0, "{kb}");
        }
        if let Some(room) = m.address_space_room {
            assert!(room >= 0.0);
        }
    }
}
