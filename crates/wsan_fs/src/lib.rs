//! The files wsan writes and reads, opened so that nothing planted at their names can turn
//! a write against another file or make a read hang.
//!
//! - An output ([`create`], [`write()`]) is written to a temporary file of its own, created
//!   exclusively (`O_CREAT | O_EXCL`, so a link or a pipe already at any name is never
//!   opened) next to it as `NAME.XXXXXX.partial`, synced, and renamed over `NAME` only when
//!   complete. Two writers of one name each have their own temporary file, so the name always
//!   holds one whole output; a writer that fails or is killed leaves at most its `.partial`
//!   file, which every reader refuses by its name.
//! - A file wsan keeps in its own folders and opens again ([`open_lock`], [`open_journal`],
//!   [`read_own`]) is opened without following a link (`O_NOFOLLOW`) and without blocking
//!   (`O_NONBLOCK`), and must be a regular file.
//! - An input ([`open_input`], [`read_input`]) must be a regular file: never a device, a
//!   pipe or a folder, checked on the open file itself, so a file swapped in after a check
//!   cannot make a read block.
//!
//! Errors are `std::io::Error`s whose message says, in a few lowercase words, what was
//! wrong (`a symbolic link, which wsan does not follow here`).
#![warn(missing_docs)]

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

/// An output being written: its temporary file's name and the name it will have.
/// Dropped without [`Pending::commit`], the temporary file is removed.
#[derive(Debug)]
pub struct Pending {
    temp: tempfile::TempPath,
    target: PathBuf,
}

impl Pending {
    /// The temporary file's path (`NAME.XXXXXX.partial`).
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// Syncs `file` (the one [`create`] gave) and renames it over the output's name.
    pub fn commit(self, file: File) -> io::Result<()> {
        file.sync_all()?;
        drop(file);
        self.temp.persist(&self.target).map_err(|e| e.error)?;
        // The rename itself is made durable with the folder.
        if let Ok(dir) = File::open(folder_of(&self.target)) {
            let _ = dir.sync_all();
        }
        Ok(())
    }
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

fn custom(kind: io::ErrorKind, msg: String) -> io::Error {
    io::Error::new(kind, msg)
}

/// Starts writing the output `path`: a new temporary file beside it, and what renames it into
/// place. The folder must exist, and `path` must not be a folder.
pub fn create(path: &Path) -> io::Result<(File, Pending)> {
    let name = path
        .file_name()
        .ok_or_else(|| custom(io::ErrorKind::InvalidInput, "not a file name".into()))?;
    let dir = folder_of(path);
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            return Err(custom(
                io::ErrorKind::NotADirectory,
                format!("'{}' is not a folder", dir.display()),
            ))
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(custom(
                io::ErrorKind::NotFound,
                format!("the folder '{}' does not exist", dir.display()),
            ))
        }
        Err(e) => return Err(e),
    }
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir()) {
        return Err(custom(
            io::ErrorKind::IsADirectory,
            "a folder is in the way".into(),
        ));
    }
    let mut prefix = name.to_owned();
    prefix.push(".");
    let temp = tempfile::Builder::new()
        .prefix(&prefix)
        .suffix(".partial")
        .rand_bytes(6)
        .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666))
        .tempfile_in(dir)?;
    let (file, temp) = temp.into_parts();
    Ok((
        file,
        Pending {
            temp,
            target: path.to_path_buf(),
        },
    ))
}

/// Writes `bytes` as the output `path` (see [`create`]).
pub fn write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let (mut file, pending) = create(path)?;
    file.write_all(bytes)?;
    pending.commit(file)
}

/// Why an opened file is not one wsan reads or writes, if it is not a regular file.
fn must_be_regular(file: &File) -> io::Result<()> {
    let t = file.metadata()?.file_type();
    if t.is_file() {
        return Ok(());
    }
    let what = if t.is_dir() {
        "a folder, not a file"
    } else if t.is_fifo() || t.is_socket() {
        "not a regular file (a pipe or socket)"
    } else {
        "not a regular file (a device)"
    };
    Err(custom(io::ErrorKind::InvalidInput, what.into()))
}

/// The error of an open that did not follow a link, or could not open a pipe.
fn opened(r: io::Result<File>) -> io::Result<File> {
    match r {
        Err(e) if e.raw_os_error() == Some(libc::ELOOP) => Err(custom(
            io::ErrorKind::InvalidInput,
            "a symbolic link, which wsan does not follow here".into(),
        )),
        // A pipe opened for writing without a reader, or a device without its driver.
        Err(e) if matches!(e.raw_os_error(), Some(libc::ENXIO) | Some(libc::ENODEV)) => Err(
            custom(io::ErrorKind::InvalidInput, "not a regular file".into()),
        ),
        Err(e) if e.raw_os_error() == Some(libc::EISDIR) => Err(custom(
            io::ErrorKind::IsADirectory,
            "a folder, not a file".into(),
        )),
        Err(e) => Err(e),
        Ok(f) => {
            must_be_regular(&f)?;
            Ok(f)
        }
    }
}

/// Opens an input named by the user (links are followed) for reading: it must be a regular
/// file. Opened without blocking, so a pipe or a device answers at once.
pub fn open_input(path: &Path) -> io::Result<File> {
    opened(
        OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
            .open(path),
    )
}

/// The bytes of an input of at most `max` bytes (see [`open_input`]).
pub fn read_input(path: &Path, max: u64) -> io::Result<Vec<u8>> {
    read_limited(open_input(path)?, max)
}

fn read_limited(file: File, max: u64) -> io::Result<Vec<u8>> {
    let len = file.metadata()?.len();
    if len > max {
        return Err(custom(
            io::ErrorKind::InvalidInput,
            format!("{len} bytes, more than the {max} an input may have"),
        ));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(max + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(custom(
            io::ErrorKind::InvalidInput,
            format!("more than the {max} bytes an input may have"),
        ));
    }
    Ok(bytes)
}

/// The bytes of a file wsan keeps in a folder of its own (a journal, a stamp): never through
/// a link, and only a regular file. A missing file is `ErrorKind::NotFound`.
pub fn read_own(path: &Path, max: u64) -> io::Result<Vec<u8>> {
    let f = opened(
        OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_NOCTTY)
            .open(path),
    )?;
    read_limited(f, max)
}

/// Opens (creating it if need be) a lock file for reading and writing, never through a link
/// and only a regular file.
pub fn open_lock(path: &Path) -> io::Result<File> {
    opened(
        OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .mode(0o666)
            .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_NOCTTY)
            .open(path),
    )
}

/// Opens (creating it if need be) a journal to append to, never through a link and only a
/// regular file.
pub fn open_journal(path: &Path) -> io::Result<File> {
    opened(
        OpenOptions::new()
            .append(true)
            .create(true)
            .mode(0o666)
            .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_NOCTTY)
            .open(path),
    )
}

/// Makes sure `path` is a folder of wsan's own: created if missing; refused if a link or
/// anything but a folder is there.
pub fn own_folder(path: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(m) if m.file_type().is_symlink() => Err(custom(
            io::ErrorKind::InvalidInput,
            "a symbolic link, which wsan does not follow here".into(),
        )),
        Ok(_) => Err(custom(io::ErrorKind::NotADirectory, "not a folder".into())),
        Err(e) if e.kind() == io::ErrorKind::NotFound => match std::fs::create_dir(path) {
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => own_folder(path),
            r => r,
        },
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fifo(path: &Path) {
        let ok = std::process::Command::new("mkfifo")
            .arg(path)
            .status()
            .expect("mkfifo runs")
            .success();
        assert!(ok, "mkfifo {}", path.display());
    }

    #[test]
    fn an_output_replaces_a_link_at_its_name_and_never_writes_through_it() {
        let dir = tempfile::tempdir().expect("tmp");
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "mine").expect("write");
        let out = dir.path().join("out.mcap");
        std::os::unix::fs::symlink(&victim, &out).expect("link");
        std::os::unix::fs::symlink(&victim, dir.path().join("out.mcap.partial")).expect("link");
        write(&out, b"trace").expect("written");
        assert_eq!(std::fs::read(&victim).expect("victim"), b"mine");
        assert!(!std::fs::symlink_metadata(&out)
            .expect("out")
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&out).expect("out"), b"trace");
    }

    #[test]
    fn a_fifo_at_the_partial_name_does_not_block_a_write() {
        let dir = tempfile::tempdir().expect("tmp");
        let out = dir.path().join("a.png");
        fifo(&dir.path().join("a.png.partial"));
        write(&out, b"png").expect("written");
        assert_eq!(std::fs::read(&out).expect("out"), b"png");
    }

    #[test]
    fn a_failed_output_leaves_nothing_and_names_a_missing_folder() {
        let dir = tempfile::tempdir().expect("tmp");
        let missing = dir.path().join("nope").join("x.mcap");
        let e = write(&missing, b"x").expect_err("no folder");
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert!(e.to_string().contains("nope"), "{e}");
        let (f, pending) = create(&dir.path().join("y")).expect("create");
        let temp = pending.temp_path().to_path_buf();
        assert!(temp.to_string_lossy().ends_with(".partial"));
        assert!(temp.exists());
        drop((f, pending));
        assert!(!temp.exists(), "an output not committed is removed");
        assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 0);
        std::fs::create_dir(dir.path().join("d")).expect("mkdir");
        assert!(write(&dir.path().join("d"), b"x").is_err());
    }

    #[test]
    fn writers_of_one_name_each_leave_it_whole() {
        let dir = tempfile::tempdir().expect("tmp");
        let out = dir.path().join("same");
        std::thread::scope(|s| {
            for i in 0..8u8 {
                let out = &out;
                s.spawn(move || write(out, &vec![i; 1 << 16]).expect("written"));
            }
        });
        let got = std::fs::read(&out).expect("out");
        assert_eq!(got.len(), 1 << 16);
        assert!(got.iter().all(|b| *b == got[0]), "one writer's bytes only");
        assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 1);
    }

    #[test]
    fn own_files_are_never_opened_through_a_link_nor_a_pipe() {
        let dir = tempfile::tempdir().expect("tmp");
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "mine").expect("write");
        let lock = dir.path().join(".lock");
        std::os::unix::fs::symlink(&victim, &lock).expect("link");
        let e = open_lock(&lock).expect_err("a link");
        assert!(e.to_string().contains("symbolic link"), "{e}");
        assert!(open_journal(&lock).is_err());
        assert!(read_own(&lock, 100).is_err());
        let pipe = dir.path().join("runs.jsonl");
        fifo(&pipe);
        assert!(open_journal(&pipe).is_err());
        assert!(open_lock(&pipe).is_err());
        let e = read_own(&pipe, 100).expect_err("a pipe");
        assert!(e.to_string().contains("pipe"), "{e}");
        assert!(open_input(&pipe).is_err(), "an input pipe answers at once");
        assert_eq!(std::fs::read(&victim).expect("victim"), b"mine");
        let missing = read_own(&dir.path().join("none"), 10).expect_err("missing");
        assert_eq!(missing.kind(), io::ErrorKind::NotFound);
    }

    #[test]
    fn an_own_folder_is_a_real_folder() {
        let dir = tempfile::tempdir().expect("tmp");
        let t = dir.path().join("traces");
        own_folder(&t).expect("created");
        own_folder(&t).expect("there");
        let elsewhere = tempfile::tempdir().expect("tmp");
        let l = dir.path().join("linked");
        std::os::unix::fs::symlink(elsewhere.path(), &l).expect("link");
        assert!(own_folder(&l).is_err());
        std::fs::write(dir.path().join("file"), "x").expect("write");
        assert!(own_folder(&dir.path().join("file")).is_err());
    }

    #[test]
    fn inputs_are_regular_files_within_their_size() {
        let dir = tempfile::tempdir().expect("tmp");
        let p = dir.path().join("s.toml");
        std::fs::write(&p, "0123456789").expect("write");
        assert_eq!(read_input(&p, 10).expect("read"), b"0123456789");
        assert!(read_input(&p, 9).is_err());
        assert!(read_input(dir.path(), 9).is_err());
        assert!(read_input(Path::new("/dev/zero"), 9).is_err());
    }
}
