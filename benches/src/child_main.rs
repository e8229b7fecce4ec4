//! The subscriber child's main: receive, then print one report line on stdout.

use std::io::Write;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use cell_contract::FrameLayout;

use crate::protocol::{ChildArgs, READY_LINE};
use crate::{iceoryx_handoff, uds_handoff, Transport};

pub fn run_child(args: &ChildArgs) -> Result<()> {
    if !(1..=8192).contains(&args.width) || !(1..=8192).contains(&args.height) {
        bail!(
            "frame size {}x{} is outside 1..=8192",
            args.width,
            args.height
        );
    }
    let layout = FrameLayout::new(args.width, args.height);
    let idle = Duration::from_millis(args.idle_timeout_ms);
    let ready = || {
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "{READY_LINE}");
        let _ = out.flush();
    };
    let report = match args.transport {
        Transport::Iceoryx2 | Transport::Iceoryx2Poll => {
            let cell = args
                .cell
                .as_deref()
                .context("--cell is required for iceoryx2")?;
            if args.transport == Transport::Iceoryx2Poll {
                iceoryx_handoff::subscribe_polling(cell, layout, args.count, idle, ready)?
            } else {
                iceoryx_handoff::subscribe(cell, layout, args.count, idle, ready)?
            }
        }
        Transport::Uds => {
            let socket = args
                .socket
                .as_deref()
                .context("--socket is required for uds")?;
            uds_handoff::subscribe(socket, layout, args.count, idle, ready)?
        }
    };
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", report.to_line()).context("writing the report")?;
    out.flush().context("writing the report")?;
    Ok(())
}
