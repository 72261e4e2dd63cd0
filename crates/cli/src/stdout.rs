//! Printing a command's result to standard output without the panic `println!` gives when
//! the reader has gone (`rockdem thresholds … | head`).

use std::io::Write;

/// Writes `text` to standard output; a closed pipe ends the output quietly, as in other
/// command-line tools, while any other write error is returned.
pub fn print(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
