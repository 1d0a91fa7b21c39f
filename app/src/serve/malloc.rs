//! The C allocator's bounds for a server that runs for days: glibc gives each thread that
//! allocates under contention an arena of its own (up to eight per core), and a freed block goes
//! back to its arena, not to the system; with plans, executions, recordings and trainings moving
//! between the runtime's blocking threads, every arena ends up holding its own high-water mark.
//! `MAX_ARENAS` caps them, so resident memory settles after the warm-up (the soak's curve) instead
//! of creeping up with each arena a new thread takes.

/// Arenas the allocator may use (glibc's default on 64-bit Linux is eight per core).
pub const MAX_ARENAS: i32 = 2;

/// Caps the allocator's arenas at `MAX_ARENAS` (Linux with glibc), unless `MALLOC_ARENA_MAX` in
/// the environment already says how many (the user's setting wins). Call it first, before the
/// server starts its threads. Elsewhere it does nothing.
pub fn bound_arenas() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    if std::env::var_os("MALLOC_ARENA_MAX").is_none() {
        // SAFETY: `mallopt` only changes the allocator's tunables; it is called before the
        // server's threads start, and glibc serialises it against allocations anyway.
        unsafe {
            libc::mallopt(libc::M_ARENA_MAX, MAX_ARENAS);
        }
    }
}
