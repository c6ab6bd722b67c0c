//! The server's root directory: `load` paths are resolved against it and
//! a path that leads outside it is refused before anything is opened.
//!
//! A relative path is taken relative to the root, an absolute path must lie
//! inside it (written below the root as it was given or below its
//! canonical path). The check is made twice: on the path as written, with
//! `.` and `..` resolved lexically (so `../../etc/passwd` is refused
//! without touching the file system), then on the canonical path (every
//! symbolic link followed), so that a link inside the root pointing outside
//! it is refused too. When the path does not exist, the deepest existing folder
//! on it is checked instead, so that the "not found" answer cannot tell a
//! client whether a file outside the root exists.

use std::path::{Component, Path, PathBuf};

/// The canonical root directory of a server.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Root {
    /// Canonical.
    dir: PathBuf,
    /// As given, made absolute (lexically).
    named: PathBuf,
}

/// Why a root cannot be used, or a path is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RootError {
    /// The root directory itself does not exist or is not a folder.
    #[error("root directory {dir}: {reason}")]
    BadRoot { dir: String, reason: String },
    /// The path leads outside the root (by `..`, as an absolute path or
    /// through a symbolic link); it was not opened.
    #[error(
        "`{path}` is outside the server's root directory {root}: only files inside it can be \
         loaded (start the server with `flexdyn serve --root DIR` to serve another folder)"
    )]
    Outside { path: String, root: String },
    /// The path is inside the root but cannot be resolved (it does not
    /// exist, or a folder on it cannot be searched).
    #[error("{path}: cannot read the file: {reason}")]
    Unreadable { path: String, reason: String },
}

impl RootError {
    /// The server's error kind: `outside_root` for a path outside the
    /// root, `input` for the others.
    pub fn kind(&self) -> &'static str {
        match self {
            RootError::Outside { .. } => "outside_root",
            _ => "input",
        }
    }
}

fn shown(p: &Path) -> String {
    crate::fmt::printable(&p.display().to_string(), 200)
}

/// `path` with `.` dropped and `..` removing the previous component (at the
/// file system root, `..` stays there, as the kernel does), without looking
/// at the file system.
fn lexical(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

impl Root {
    /// The root at `dir` (canonicalized: symbolic links followed, made
    /// absolute); it must be an existing folder.
    pub fn new(dir: impl AsRef<Path>) -> Result<Root, RootError> {
        let given = dir.as_ref();
        let bad = |reason: String| RootError::BadRoot {
            dir: shown(given),
            reason,
        };
        let dir = std::fs::canonicalize(given).map_err(|e| bad(e.to_string()))?;
        if !dir.is_dir() {
            return Err(bad("not a folder".into()));
        }
        let named = lexical(&std::path::absolute(given).map_err(|e| bad(e.to_string()))?);
        Ok(Root { dir, named })
    }

    /// The canonical root directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The canonical path of `requested` (relative to the root, or
    /// absolute), if it lies inside the root; nothing is opened.
    pub fn resolve(&self, requested: &str) -> Result<PathBuf, RootError> {
        let outside = || RootError::Outside {
            path: crate::fmt::printable(requested, 200),
            root: shown(&self.dir),
        };
        let joined = self.dir.join(requested);
        let written = lexical(&joined);
        if !(written.starts_with(&self.dir) || written.starts_with(&self.named)) {
            return Err(outside());
        }
        match std::fs::canonicalize(&joined) {
            Ok(real) if real.starts_with(&self.dir) => Ok(real),
            Ok(_) => Err(outside()),
            Err(e) => {
                // Not found (or not searchable): say so only if the part
                // of the path that exists stays inside the root.
                let mut above = joined.parent();
                while let Some(dir) = above {
                    if let Ok(real) = std::fs::canonicalize(dir) {
                        if !real.starts_with(&self.dir) {
                            return Err(outside());
                        }
                        break;
                    }
                    above = dir.parent();
                }
                Err(RootError::Unreadable {
                    path: crate::fmt::printable(requested, 200),
                    reason: e.to_string(),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn abs_of(dir: &Path, rel: &str) -> String {
        dir.join(rel).display().to_string()
    }

    #[test]
    fn lexical_resolution_of_dots() {
        assert_eq!(lexical(Path::new("/a/b/../c/./d")), Path::new("/a/c/d"));
        assert_eq!(lexical(Path::new("/a/../../..")), Path::new("/"));
        assert_eq!(lexical(Path::new("/a/b/..")), Path::new("/a"));
    }

    #[cfg(unix)]
    #[test]
    fn paths_outside_the_root_are_refused() {
        let base = std::env::temp_dir().join(format!("flexdyn-root-{}", std::process::id()));
        let root_dir = base.join("root");
        std::fs::create_dir_all(root_dir.join("sub")).unwrap();
        std::fs::write(root_dir.join("sub/a.toml"), "x").unwrap();
        std::fs::write(base.join("secret.toml"), "x").unwrap();
        let _ = std::fs::remove_file(root_dir.join("link.toml"));
        let _ = std::fs::remove_file(root_dir.join("out"));
        std::os::unix::fs::symlink(base.join("secret.toml"), root_dir.join("link.toml")).unwrap();
        std::os::unix::fs::symlink(&base, root_dir.join("out")).unwrap();
        let root = Root::new(&root_dir).unwrap();
        // the root named through a link: absolute paths may use either name
        let _ = std::fs::remove_file(base.join("alias"));
        std::os::unix::fs::symlink(&root_dir, base.join("alias")).unwrap();
        let alias = Root::new(base.join("alias")).unwrap();
        assert_eq!(alias.dir(), root.dir());
        let via = base.join("alias/sub/a.toml").display().to_string();
        assert!(alias.resolve(&via).is_ok());
        assert!(alias.resolve(&abs_of(&root_dir, "sub/a.toml")).is_ok());
        assert_eq!(
            alias
                .resolve(&base.join("alias/../secret.toml").display().to_string())
                .map_err(|e| e.kind()),
            Err("outside_root")
        );
        let inside = root.resolve("sub/a.toml").unwrap();
        assert!(inside.starts_with(root.dir()) && inside.ends_with("sub/a.toml"));
        // absolute inside, and a `..` that stays inside
        let abs = abs_of(&root_dir, "sub/a.toml");
        assert_eq!(root.resolve(&abs).unwrap(), inside);
        assert_eq!(root.resolve("sub/../sub/a.toml").unwrap(), inside);
        for bad in [
            "../secret.toml",
            "sub/../../secret.toml",
            "/etc/passwd",
            "link.toml",
            "out/secret.toml",
            // missing files outside: the same answer as existing ones
            "../missing.toml",
            "out/missing.toml",
            "out/missing/deeper.toml",
        ] {
            let e = root.resolve(bad).unwrap_err();
            assert_eq!(e.kind(), "outside_root", "{bad}: {e}");
        }
        let e = root.resolve("sub/missing.toml").unwrap_err();
        assert!(
            matches!(e, RootError::Unreadable { .. }) && e.kind() == "input",
            "{e}"
        );
        assert!(matches!(
            Root::new(root_dir.join("sub/a.toml")),
            Err(RootError::BadRoot { .. })
        ));
        assert!(matches!(
            Root::new(base.join("no-such-dir")),
            Err(RootError::BadRoot { .. })
        ));
        std::fs::remove_dir_all(&base).unwrap();
    }
}
