//! The one bounded reader for every input file: aircraft and study files,
//! input histories (`--input-csv`), optimizer checkpoints, the server's and
//! the Python package's loads.
//!
//! It refuses what is not a regular file (a named pipe would block the
//! reader forever, a device such as `/dev/zero` never ends, a directory has
//! no text) before opening it, and reads at most the limit (plus one byte,
//! to tell a file of exactly the limit from a longer one) instead of
//! checking a size after reading.

use std::io::Read;
use std::path::Path;

/// Size limit of aircraft, study and checkpoint files: 64 MiB (the largest
/// shipped file is under 100 kB; a 100-mode random aircraft is about 1 MB).
pub const FILE_LIMIT: u64 = 64 << 20;

/// Size limit of input histories (`--input-csv`): 256 MiB (about ten
/// million samples of a few columns).
pub const CSV_LIMIT: u64 = 256 << 20;

/// Why a file could not be read, in words (the caller names the file).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file does not exist or cannot be opened.
    #[error("cannot read the file: {0}")]
    Io(String),
    /// Not a regular file (a directory, named pipe, socket or device).
    #[error("not a regular file ({0}): input files must be regular files")]
    NotAFile(&'static str),
    /// Larger than the limit.
    #[error("larger than the {} MiB limit for {what}", limit >> 20)]
    TooLarge { limit: u64, what: &'static str },
    /// Not UTF-8 text.
    #[error("not UTF-8 text (a binary file?)")]
    NotText,
}

/// What kind of file system object `meta` describes, for the error.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a named pipe";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Read a regular text file of at most `limit` bytes; `what` names the kind
/// of file in the size error (`"aircraft and study files"`).
pub fn read_bounded(path: &Path, limit: u64, what: &'static str) -> Result<String, ReadError> {
    // stat first: opening a named pipe blocks until a writer appears
    let meta = std::fs::metadata(path).map_err(|e| ReadError::Io(e.to_string()))?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile(kind(&meta)));
    }
    let file = std::fs::File::open(path).map_err(|e| ReadError::Io(e.to_string()))?;
    // the object opened may differ from the one examined (a rename between
    // the two): check it again
    let meta = file.metadata().map_err(|e| ReadError::Io(e.to_string()))?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile(kind(&meta)));
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge { limit, what });
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| ReadError::Io(e.to_string()))?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { limit, what });
    }
    String::from_utf8(bytes).map_err(|_| ReadError::NotText)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_files_and_large_files_are_refused_with_the_reason() {
        let dir = std::env::temp_dir().join(format!("flexdyn-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(
            read_bounded(&dir, FILE_LIMIT, "aircraft and study files"),
            Err(ReadError::NotAFile("a directory"))
        );
        #[cfg(unix)]
        assert_eq!(
            read_bounded(
                Path::new("/dev/zero"),
                FILE_LIMIT,
                "aircraft and study files"
            ),
            Err(ReadError::NotAFile("a device"))
        );
        let f = dir.join("a.toml");
        std::fs::write(&f, "x".repeat(2048)).unwrap();
        let e = read_bounded(&f, 1024, "aircraft and study files").unwrap_err();
        assert_eq!(
            e,
            ReadError::TooLarge {
                limit: 1024,
                what: "aircraft and study files"
            }
        );
        assert_eq!(read_bounded(&f, 2048, "x").unwrap().len(), 2048);
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert_eq!(read_bounded(&f, 1024, "x"), Err(ReadError::NotText));
        assert!(matches!(
            read_bounded(&dir.join("missing.toml"), 1024, "x"),
            Err(ReadError::Io(_))
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
