//! The recording options every trajectory-writing command shares: `--vars`,
//! `--max-output-rows`, `--allow-nonfinite`; and the check that refuses a huge output before
//! the run starts.

use anyhow::anyhow;
use clap::Args;
use fairway::sim::{CompiledModel, FlatVarId, VarSelection, DEFAULT_MAX_ROWS};

use super::Failure;

/// `--vars`, `--max-output-rows`, `--allow-nonfinite`.
#[derive(Debug, Args)]
pub struct RecordArgs {
    /// Variables to record, comma separated glob patterns on flat names (`pendulum.*`,
    /// `*.v`, `R1.i`), or `all`. Default: the states and the variables declared
    /// `output = true`.
    #[arg(long, value_delimiter = ',', value_name = "PATTERN,...")]
    pub vars: Option<Vec<String>>,
    /// Most rows the output may have (output times plus two per event); a larger request is
    /// refused before it runs. Default 1e6.
    #[arg(long, value_name = "N", value_parser = parse_rows, default_value_t = DEFAULT_MAX_ROWS)]
    pub max_output_rows: u64,
    /// Accept NaN or infinite values in the recorded variables (default: the run stops with an
    /// error naming the variable and the time).
    #[arg(long)]
    pub allow_nonfinite: bool,
}

/// A row count: a positive whole number, `1000000` or `1e6`.
fn parse_rows(text: &str) -> Result<u64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    // 2^53: every whole number below it is exact in an f64.
    if !((1.0..=9_007_199_254_740_992.0).contains(&v) && v.fract() == 0.0) {
        return Err(format!(
            "`{text}` must be a whole number from 1 to 2^53 (9.0e15)"
        ));
    }
    Ok(v as u64)
}

impl RecordArgs {
    /// The selection `--vars` asks for (`default` when none was given), resolved against
    /// `model`: a pattern that matches nothing is a usage error naming it.
    pub fn select(
        &self,
        model: &CompiledModel,
        default: VarSelection,
    ) -> Result<Vec<FlatVarId>, Failure> {
        let sel = match self.vars.as_deref() {
            None => default,
            Some([one]) if one.trim() == "all" => VarSelection::All,
            Some(patterns) => {
                VarSelection::Patterns(patterns.iter().map(|p| p.trim().to_string()).collect())
            }
        };
        model
            .select_vars(&sel)
            .map_err(|e| Failure::Usage(anyhow!("--vars: {e}")))
    }

    /// Refuses an output of `rows` rows (an estimate without events) above the limit; `what`
    /// names the options that set it.
    pub fn check_rows(&self, rows: f64, what: &str) -> Result<(), Failure> {
        if rows > self.max_output_rows as f64 {
            return Err(Failure::Usage(anyhow!(
                "{what}: about {rows:.3e} output rows, more than --max-output-rows ({}); record \
                 less often or over a shorter span, or raise --max-output-rows",
                self.max_output_rows
            )));
        }
        Ok(())
    }
}
