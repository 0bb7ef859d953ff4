//! `hddas serve`: the dashboard server.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::time::Duration;

use clap::Args;
use tokio::net::TcpListener;

use super::CliError;
use crate::http::static_files::check_static_dir;
use crate::limits::ServerLimits;
use crate::state::AppState;

#[derive(Debug, Clone, Args)]
pub struct ServeArgs {
    /// Address to listen on. The default is reachable from this machine only; `0.0.0.0`
    /// opens the dashboard to the local network.
    #[arg(long, default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    pub host: IpAddr,
    /// TCP port (0 picks a free one).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Serve the files of this directory in front of the page built into the binary (for
    /// front-end work, e.g. `--static-dir web`).
    #[arg(long, value_name = "DIR")]
    pub static_dir: Option<PathBuf>,
    /// Address of a running Rerun viewer (e.g. 127.0.0.1:9876) that the page's "Send to
    /// Rerun" button streams runs to (needs the `rerun` feature).
    #[arg(long, value_name = "ADDR")]
    pub rerun_viewer: Option<String>,
    /// Also answer to this host name (`NAME` or `NAME:PORT`), e.g. the machine's LAN name
    /// with `--host 0.0.0.0`. Requests naming any other host are refused (DNS-rebinding
    /// protection); the loopback names and the bound address are always allowed. Repeatable.
    #[arg(long, value_name = "NAME", action = clap::ArgAction::Append)]
    pub allow_host: Vec<String>,
    /// What one client and all of them together may ask of the server (the CLI's own
    /// commands run any spec the field table accepts).
    #[command(flatten)]
    pub limits: ServerLimits,
}

/// Log filter when `RUST_LOG` is not set: warnings, and the server's own notices.
pub const DEFAULT_LOG_FILTER: &str = "warn,hddas=info,hddas_server=info";

/// Logs to stderr, filtered by `RUST_LOG` (the `tracing-subscriber` `EnvFilter` syntax).
fn init_logging() {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(DEFAULT_LOG_FILTER));
    // A second call (tests that serve twice in one process) keeps the first subscriber.
    let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init();
}

pub fn run(args: &ServeArgs) -> Result<(), CliError> {
    init_logging();
    if let Some(dir) = &args.static_dir {
        check_static_dir(dir).map_err(CliError::Usage)?;
    }
    args.limits.check().map_err(CliError::Usage)?;
    if args.rerun_viewer.is_some() && !cfg!(feature = "rerun") {
        return Err(CliError::Usage(
            "this hddas was built without the `rerun` feature, so --rerun-viewer is not available; \
             rebuild with `cargo build -p hddas --features rerun`"
                .to_string(),
        ));
    }
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Io(format!("cannot start the runtime: {e}")))?;
    let outcome = runtime.block_on(async {
        let wanted = SocketAddr::new(args.host, args.port);
        let listener =
            TcpListener::bind(wanted).await.map_err(|e| CliError::Io(format!("cannot listen on {wanted}: {e}")))?;
        let addr = listener.local_addr().map_err(|e| CliError::Io(e.to_string()))?;
        if !args.host.is_loopback() {
            eprintln!(
                "warning: listening on {} — anyone on your network can open the dashboard and start runs \
                 (by this machine's IP address, or by a name given with --allow-host NAME)",
                args.host
            );
        }
        let shown =
            if addr.ip().is_unspecified() { SocketAddr::new(Ipv4Addr::LOCALHOST.into(), addr.port()) } else { addr };
        println!("HDD-AS Lab dashboard: http://{shown}/");
        match &args.static_dir {
            Some(dir) => println!("serving {} in front of the built-in page (Ctrl-C to stop)", dir.display()),
            None => println!("serving the built-in page (Ctrl-C to stop)"),
        }
        let limits = &args.limits;
        println!(
            "limits: {} runs at once, {} per client, {} waiting; a run at most {} solver steps, {} samples per signal, \
             {} s long (hddas serve --help lists them all)",
            limits.runs(),
            limits.max_client_runs,
            limits.max_queue,
            limits.max_run_cost,
            limits.max_output_samples,
            limits.max_duration_s
        );
        let mut state =
            AppState::new(addr, limits.runs()).with_limits(limits.clone()).with_allowed_hosts(&args.allow_host);
        if let Some(dir) = &args.static_dir {
            state = state.with_static_dir(dir);
        }
        if let Some(viewer) = &args.rerun_viewer {
            println!("\"Send to Rerun\" streams runs to {}", crate::http::recording_api::viewer_display(viewer));
            state = state.with_rerun_viewer(viewer.as_str());
        }
        serve_until_signal(listener, state).await
    });
    // Solver threads of cancelled runs stop within a chunk; do not wait for them longer.
    runtime.shutdown_timeout(RUNTIME_STOP);
    outcome
}

/// How long shutdown waits for open connections and sockets to close before exiting anyway.
pub const SHUTDOWN_DEADLINE: Duration = Duration::from_secs(3);

/// How long the runtime waits for solver threads once the server has stopped.
const RUNTIME_STOP: Duration = Duration::from_millis(500);

/// Serves until SIGINT or SIGTERM, then shuts down: stops accepting, cancels every run (HTTP
/// runs answer 503), closes every websocket with `1001 server shutting down`, and returns
/// once connections and sockets have closed or [`SHUTDOWN_DEADLINE`] has passed. A second
/// Ctrl-C exits at once.
async fn serve_until_signal(listener: TcpListener, state: AppState) -> Result<(), CliError> {
    let shutdown = state.shutdown.clone();
    let sessions = state.sessions.clone();
    let server = crate::serve_with_shutdown(listener, state, shutdown.clone().cancelled_owned());
    let mut server = std::pin::pin!(server);
    tokio::select! {
        served = &mut server => return served.map_err(|e| CliError::Io(e.to_string())),
        signal = termination_signal() => eprintln!("{signal}: shutting down (Ctrl-C again to stop now)"),
    }
    shutdown.cancel();
    // Listening for Ctrl-C replaced its default action; restore a way out.
    tokio::spawn(async {
        let _ = tokio::signal::ctrl_c().await;
        std::process::exit(130);
    });
    sessions.close();
    let drained = async {
        let served = server.await;
        sessions.wait().await;
        served
    };
    match tokio::time::timeout(SHUTDOWN_DEADLINE, drained).await {
        Ok(served) => served.map_err(|e| CliError::Io(e.to_string())),
        Err(_) => {
            eprintln!("connections still open after {} s; stopping anyway", SHUTDOWN_DEADLINE.as_secs());
            Ok(())
        }
    }
}

/// Waits for SIGINT or SIGTERM and names it.
#[cfg(unix)]
async fn termination_signal() -> &'static str {
    use tokio::signal::unix::{SignalKind, signal};
    match (signal(SignalKind::interrupt()), signal(SignalKind::terminate())) {
        (Ok(mut int), Ok(mut term)) => tokio::select! {
            _ = int.recv() => "SIGINT",
            _ = term.recv() => "SIGTERM",
        },
        _ => {
            let _ = tokio::signal::ctrl_c().await;
            "Ctrl-C"
        }
    }
}

/// Waits for Ctrl-C (the only termination signal outside Unix).
#[cfg(not(unix))]
async fn termination_signal() -> &'static str {
    let _ = tokio::signal::ctrl_c().await;
    "Ctrl-C"
}
