//! `flexdyn serve`: the JSON-lines evaluation server on stdin/stdout
//! (protocol: [`crate::serve`], docs/server.md).

use crate::Error;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Worker threads for evaluate_batch (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// The folder `load` may read aircraft files from (relative paths are
    /// taken inside it; paths leading outside it are refused). Default: the
    /// working directory.
    #[arg(long, value_name = "DIR")]
    pub root: Option<PathBuf>,
}

pub fn run(args: &ServeArgs) -> Result<(), Error> {
    if let Some(n) = args.threads {
        if n == 0 {
            return Err(Error::usage("--threads: expected at least 1"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Error::usage(format!("--threads: {e}")))?;
    }
    let root = args.root.clone().unwrap_or_else(|| PathBuf::from("."));
    let mut server =
        crate::serve::Server::with_root(&root).map_err(|e| Error::usage(format!("--root: {e}")))?;
    let stdin = std::io::stdin().lock();
    let stdout = std::io::stdout().lock();
    match server.run(stdin, stdout) {
        Ok(()) => Ok(()),
        // The client closed its end: nothing left to answer.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Error::usage(format!("serve: I/O error: {e}"))),
    }
}
