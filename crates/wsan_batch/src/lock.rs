//! One batch at a time per output folder: an exclusive lock on `OUT/.lock`, held for the
//! whole batch (or merge) and released when the process ends, however it ends.

use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::BatchError;

/// The lock file's name in an output folder.
pub const LOCK: &str = ".lock";

/// Holds an output folder's lock until dropped.
#[derive(Debug)]
pub struct FolderLock {
    _file: std::fs::File,
}

/// Takes `dir`'s lock, or says which process holds it.
pub fn lock(dir: &Path) -> Result<FolderLock, BatchError> {
    let path: PathBuf = dir.join(LOCK);
    // Never through a link, and only a regular file: a link planted at the lock's name
    // would have the batch write its pid into another file.
    let mut file = wsan_fs::open_lock(&path).map_err(|e| BatchError::io(&path, e))?;
    match file.try_lock() {
        Ok(()) => {
            let pid = std::process::id().to_string();
            file.set_len(0)
                .and_then(|()| file.rewind())
                .and_then(|()| file.write_all(pid.as_bytes()))
                .map_err(|e| BatchError::io(&path, e))?;
            Ok(FolderLock { _file: file })
        }
        Err(std::fs::TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            Err(BatchError::Locked {
                dir: dir.to_path_buf(),
                holder: holder.trim().parse().ok(),
            })
        }
        Err(std::fs::TryLockError::Error(e)) => Err(BatchError::io(&path, e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_a_folder_is_refused_naming_the_holder() {
        let dir = tempfile::tempdir().expect("tmp");
        let first = lock(dir.path()).expect("free");
        match lock(dir.path()) {
            Err(BatchError::Locked { holder, .. }) => assert_eq!(holder, Some(std::process::id())),
            other => panic!("expected a refusal, got {other:?}"),
        }
        drop(first);
        lock(dir.path()).expect("free again once released");
    }
}
