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
        // Our error types show their cause in their own message; a cause already shown is not
        // repeated.
        let mut line = String::new();
        for cause in e.chain().map(|c| c.to_string()) {
            if !line.contains(&cause) {
                if !line.is_empty() {
                    line.push_str(": ");
                }
                line.push_str(&cause);
            }
        }
        eprintln!("error: {line}");
        std::process::exit(2);
    }
}
