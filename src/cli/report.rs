//! `argos report`: the thesis's figures of a recorded run ([`crate::report::report`]).

use std::path::PathBuf;

use super::{CliError, to_json};

/// The arguments of `argos report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The recorded run (MCAP).
    #[arg(value_name = "RUN.mcap")]
    pub run: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "report")]
    pub out: PathBuf,
    /// Title on every figure (default: the file name and the controller).
    #[arg(long)]
    pub title: Option<String>,
    /// Print JSON (the figures written and those left out, with why).
    #[arg(long)]
    pub json: bool,
}

/// `argos report`: writes the report and lists its figures and those left out.
pub fn report(a: &ReportArgs) -> Result<String, CliError> {
    let rep = crate::report::report(&a.run, &a.out, a.title.as_deref())?;
    if a.json {
        return to_json(&rep);
    }
    let mut s = rep.line();
    for f in &rep.figures {
        s.push_str(&format!("  {:<22} {} ({})\n", f.file, f.caption, f.thesis));
    }
    for (f, why) in &rep.skipped {
        s.push_str(&format!("  {f:<22} not drawn: {why}\n"));
    }
    Ok(s)
}
