//! Reading the files a user names (problems, meshes, configs, manifests): regular files only
//! (a FIFO would block, a device would never end) and no larger than a cap, checked before the
//! bytes are read.

use std::io::{self, Read};
use std::path::Path;

/// The cap on an input file's size unless [`MAX_FILE_ENV`] sets another: 512 MiB, far above any
/// planning mesh, far below this machine's memory.
pub const DEFAULT_MAX_FILE_BYTES: u64 = 512 << 20;

/// The environment variable that sets the cap, in bytes.
pub const MAX_FILE_ENV: &str = "PLANSCOPE_MAX_FILE_BYTES";

/// The cap in force.
pub fn max_file_bytes() -> u64 {
    std::env::var(MAX_FILE_ENV)
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(DEFAULT_MAX_FILE_BYTES)
}

/// The bytes of the regular file at `path`, if it is no larger than [`max_file_bytes`]; the
/// error says which rule it breaks.
pub fn read_file(path: &Path) -> io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "not a regular file (a directory, FIFO or device)",
        ));
    }
    let cap = max_file_bytes();
    let too_big = |n: u64| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{n} bytes or more, over the limit of {cap} bytes (set {MAX_FILE_ENV} to raise it)"
            ),
        )
    };
    if meta.len() > cap {
        return Err(too_big(meta.len()));
    }
    // The file may grow between the check and the read: read no more than the cap allows.
    let mut out = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?
        .take(cap + 1)
        .read_to_end(&mut out)?;
    if out.len() as u64 > cap {
        return Err(too_big(out.len() as u64));
    }
    Ok(out)
}

/// [`read_file`] as UTF-8 text.
pub fn read_text(path: &Path) -> io::Result<String> {
    String::from_utf8(read_file(path)?)
        .map_err(|_| io::Error::new(io::ErrorKind::InvalidData, "not UTF-8 text"))
}

/// Writes `data` to `path` through a temporary file beside it, renamed over `path` once
/// complete: a reader never sees half a file, and a failed write (a full disk) leaves no
/// partial or temporary file behind.
pub fn write_atomic(path: &Path, data: &[u8]) -> io::Result<()> {
    use std::io::Write as _;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(data)?;
        f.sync_data()
    });
    let done = written.and_then(|()| std::fs::rename(&tmp, path));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}
