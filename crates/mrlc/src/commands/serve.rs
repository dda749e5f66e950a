//! `mrlc serve`: the interactive explorer in the browser and its JSON API
//! (crates/mrlc-serve; docs/serve.md).

use crate::args::ModelArgs;
use anyhow::{Context, Result};
use clap::Args;
use mrlc_core::Preset;
use mrlc_serve::{AppState, BasePreset, Limits};
use std::net::{IpAddr, Ipv4Addr, SocketAddr};

#[derive(Debug, Args)]
pub struct ServeArgs {
    /// The preset the page and the API start from (--preset/--config, then --set).
    #[command(flatten)]
    pub model: ModelArgs,
    /// TCP port (0: any free port, printed).
    #[arg(long, default_value_t = 8050)]
    pub port: u16,
    /// Address to listen on. The default reaches this machine only; any
    /// other lets anyone who can reach it run computations (a warning is printed).
    #[arg(long, default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST), value_name = "IP")]
    pub bind: IpAddr,
}

pub fn run(args: &ServeArgs) -> Result<()> {
    ignore_sigpipe();
    // Loaded once to refuse a bad preset or --set before listening.
    let (_, text) = args.model.load_with_text()?;
    let start = BasePreset {
        preset: Preset::from_toml_str(&text)?,
        settings: args.model.settings.clone(),
    };
    let state = AppState::new(start, Limits::default());
    let addr = SocketAddr::new(args.bind, args.port);
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .with_context(|| format!("cannot listen on {addr}"))?;
        let local = listener.local_addr()?;
        if !mrlc_serve::is_loopback(&local) {
            eprintln!(
                "warning: listening on {local}, reachable from other machines: anyone who can reach it can run computations on this one (the default, 127.0.0.1, is this machine only)"
            );
        }
        println!("mrlc serve: http://{local}/  (Ctrl-C to stop)");
        mrlc_serve::serve(listener, state)
            .await
            .context("the server failed")
    })
}

/// `main` restores SIGPIPE's default (so `mrlc … | head` ends quietly);
/// a server must ignore it again, or the first client that closes its
/// connection mid-answer kills the process. Writes to a closed socket then
/// fail with EPIPE, which the server handles per connection.
fn ignore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called before the runtime or any other thread starts;
    // ignoring a signal has no other effect.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
}
