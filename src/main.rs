//! `planscope`: record sampling-based motion-planner runs to MCAP logs and analyze them offline.

mod cmd;

use clap::Parser;

// glibc's malloc takes an arena lock once a second thread exists (the MCAP writer), which taxed
// every allocation of the planner thread; mimalloc's thread-local heaps do not.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let cli = cmd::Cli::parse();
    if let Err(e) = cmd::run(cli) {
        // A reader that went away (`planscope ... | head`) is not an error of ours.
        let closed = e.chain().any(|c| {
            c.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
        });
        if closed {
            return;
        }
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
