//! Opening the files quadsim reads: only regular files, checked before they are opened, so a
//! named pipe (FIFO), a device, a socket or a directory given as a scenario, a campaign file, a
//! base, a merge input or found in an output directory is refused at once (opening a FIFO for
//! reading would block until some writer appears; reading a device may never end) — and, inside
//! an output directory, without following a symbolic link out of it.
//!
//! The type is checked on the path first, then again on the opened file (the path could be
//! replaced in between); the file is opened non-blocking (`O_NONBLOCK`, no effect on a regular
//! file) so that a FIFO swapped in between cannot block the open either, and, with
//! [`Links::Refuse`], with `O_NOFOLLOW`.

use std::fs::{self, File, FileType, OpenOptions};
use std::io;
use std::path::Path;

/// Whether the last component of a path may be a symbolic link.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Links {
    /// Followed: a path the user named (a scenario, a campaign file, a merge input).
    Follow,
    /// Refused: a file quadsim finds in a directory it writes (a stream, the manifest), which a
    /// link must not redirect elsewhere.
    Refuse,
}

/// What a file that is not a regular file is, for messages (`None`: a regular file).
pub fn irregular_kind(file_type: FileType) -> Option<&'static str> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return Some("a named pipe (FIFO)");
        }
        if file_type.is_char_device() {
            return Some("a character device");
        }
        if file_type.is_block_device() {
            return Some("a block device");
        }
        if file_type.is_socket() {
            return Some("a socket");
        }
    }
    if file_type.is_dir() {
        Some("a directory")
    } else if file_type.is_symlink() {
        Some("a symbolic link")
    } else if file_type.is_file() {
        None
    } else {
        Some("not a regular file")
    }
}

fn refuse(kind: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("it is {kind}, not a regular file"),
    )
}

fn check(file_type: FileType, links: Links) -> io::Result<()> {
    match irregular_kind(file_type) {
        None => Ok(()),
        Some(kind) if file_type.is_symlink() && links == Links::Refuse => Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("it is {kind}, which quadsim does not follow inside a directory it writes"),
        )),
        Some(kind) => Err(refuse(kind)),
    }
}

/// Opens `path` with `options` if it is a regular file (module documentation); an error names
/// what it is instead ("it is a named pipe (FIFO), not a regular file").
pub fn open_regular(path: &Path, options: &mut OpenOptions, links: Links) -> io::Result<File> {
    let metadata = match links {
        Links::Follow => fs::metadata(path)?,
        Links::Refuse => fs::symlink_metadata(path)?,
    };
    check(metadata.file_type(), links)?;
    #[cfg(unix)]
    {
        use rustix::fs::OFlags;
        use std::os::unix::fs::OpenOptionsExt;
        let mut flags = OFlags::NONBLOCK;
        if links == Links::Refuse {
            flags |= OFlags::NOFOLLOW;
        }
        options.custom_flags(flags.bits() as i32);
    }
    let file = options.open(path)?;
    check(file.metadata()?.file_type(), links)?;
    Ok(file)
}

/// [`open_regular`] for reading.
pub fn open_to_read(path: &Path, links: Links) -> io::Result<File> {
    open_regular(path, OpenOptions::new().read(true), links)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_open() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.toml");
        fs::write(&file, "x").unwrap();
        assert!(open_to_read(&file, Links::Refuse).is_ok());
        let e = open_to_read(dir.path(), Links::Follow).unwrap_err();
        assert_eq!(e.to_string(), "it is a directory, not a regular file");
        #[cfg(unix)]
        {
            let link = dir.path().join("link.toml");
            std::os::unix::fs::symlink(&file, &link).unwrap();
            assert!(open_to_read(&link, Links::Follow).is_ok());
            let e = open_to_read(&link, Links::Refuse).unwrap_err();
            assert!(e.to_string().contains("symbolic link"), "{e}");
            let e = open_to_read(Path::new("/dev/null"), Links::Follow).unwrap_err();
            assert!(e.to_string().contains("a character device"), "{e}");
        }
    }
}
