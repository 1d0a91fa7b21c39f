//! Reading and writing the project's files. Writing is atomic: a whole file or nothing.

use std::io::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::Context as _;

/// Reads a text file, naming it in the error.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Reads and validates a scene file.
pub fn read_scene(path: &Path) -> anyhow::Result<srem_plan::Scene> {
    let text = read_text(path)?;
    srem_plan::Scene::from_json(&text).with_context(|| format!("in {}", path.display()))
}

/// Temporary files written by this process so far (part of every temporary file's name).
static TEMP_FILES: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` atomically: into a temporary file beside it, synced, then renamed
/// over the target, so a reader sees the old file or the new one, never a part. The temporary
/// file's name holds the process id, a counter and 64 random bits, and it is created only if no
/// file has that name, so writers in any number of threads or processes never share one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let name = path
        .file_name()
        .with_context(|| format!("{} names no file", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.{}-{}-{:016x}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        TEMP_FILES.fetch_add(1, Ordering::Relaxed),
        rand::random::<u64>()
    ));
    let result = (|| -> std::io::Result<()> {
        let mut file = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)?;
        // The rename itself is durable once the folder is synced (not every platform can).
        if let Ok(folder) = std::fs::File::open(dir) {
            folder.sync_all().ok();
        }
        Ok(())
    })();
    if result.is_err() {
        std::fs::remove_file(&tmp).ok();
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

/// Whether `name` is one of [`write_atomic`]'s temporary files, and written by a process that is
/// no longer running: `.NAME.PID-COUNT-RANDOM.tmp`. Where the platform cannot say which processes
/// run (no `/proc`), none is stale.
fn is_stale_temp(name: &str) -> bool {
    let Some(stem) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")) else {
        return false;
    };
    let Some((_, tag)) = stem.rsplit_once('.') else {
        return false;
    };
    let mut parts = tag.split('-');
    let (Some(pid), Some(count), Some(random), None) = (parts.next(), parts.next(), parts.next(), parts.next()) else {
        return false;
    };
    let is_number = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let shaped =
        is_number(pid) && is_number(count) && random.len() == 16 && random.bytes().all(|b| b.is_ascii_hexdigit());
    shaped && Path::new("/proc/self").exists() && !Path::new("/proc").join(pid).exists()
}

/// Removes from `dir` the temporary files of [`write_atomic`] that a killed process left behind
/// (never one a running process may still be writing). Nothing reads them, so this only keeps
/// the folder clean; a folder that cannot be read is left alone.
pub fn remove_stale_temps(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        if entry.file_name().to_str().is_some_and(is_stale_temp) {
            std::fs::remove_file(entry.path()).ok();
        }
    }
}

/// Standard base64 (RFC 4648, with padding), for binary files sent in JSON.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[(n >> (18 - 6 * k)) as usize & 63]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The default scene, embedded in the binary (`scenes/default.scene.json`).
pub const DEFAULT_SCENE_JSON: &str = include_str!("../../scenes/default.scene.json");

/// The embedded default scene.
pub fn default_scene() -> anyhow::Result<srem_plan::Scene> {
    srem_plan::Scene::from_json(DEFAULT_SCENE_JSON).context("in the embedded default scene")
}

#[cfg(test)]
mod tests {
    #[test]
    fn only_temporary_files_of_dead_writers_are_stale() {
        let live = std::process::id();
        // Far above any pid a Linux kernel hands out (pid_max is at most 2^22).
        let dead = 99_999_999u64;
        assert!(super::is_stale_temp(&format!(
            ".left.net.{dead}-3-00ff00ff00ff00ff.tmp"
        )));
        assert!(!super::is_stale_temp(&format!(
            ".left.net.{live}-3-00ff00ff00ff00ff.tmp"
        )));
        for name in [
            "left.net",
            ".left.net",
            &format!("left.net.{dead}-3-00ff00ff00ff00ff.tmp"),
            &format!(".left.net.{dead}-3-00ff00ff.tmp"),
            &format!(".left.net.{dead}-x-00ff00ff00ff00ff.tmp"),
            &format!(".left.net.{dead}-3-00ff00ff00ff00ff-1.tmp"),
        ] {
            assert!(!super::is_stale_temp(name), "{name}");
        }
    }

    #[test]
    fn base64_matches_rfc_4648() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(super::base64(input.as_bytes()), expected);
        }
    }
}
