//! `flexdyn serve`: the JSON-lines evaluation server on stdin/stdout
//! (protocol: [`crate::serve`], README "Using flexdyn from Python").

use crate::Error;

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Worker threads for evaluate_batch (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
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
    let stdin = std::io::stdin().lock();
    let stdout = std::io::stdout().lock();
    match crate::serve::serve(stdin, stdout) {
        Ok(()) => Ok(()),
        // The client closed its end: nothing left to answer.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Error::usage(format!("serve: I/O error: {e}"))),
    }
}
