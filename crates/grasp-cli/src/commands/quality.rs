//! `grasp quality --input FILE [--batch]`: the classic and thesis quality indices of given
//! contacts (grasp-quality's `QualityRequest`, docs/conventions.md, File contracts); with
//! `--batch`, JSON Lines in and one answer line out per request, streamed; `--measures`
//! computes only the measures named.

use std::path::PathBuf;

use clap::Args;
use grasp_pipeline::{PipelineError, grasp_quality};

use crate::outcome::Outcome;
use grasp_reports::io_err;

/// Arguments of `grasp quality`.
#[derive(Debug, Args)]
pub struct QualityArgs {
    /// The request (JSON; with `--batch`, JSON Lines).
    #[arg(long)]
    input: PathBuf,
    /// Read JSON Lines and write one JSON line per request (errors as lines too).
    #[arg(long)]
    batch: bool,
    /// The measures to compute, comma-separated, of q1, q2, q3, q3_linf, gws_volume,
    /// force_closure, mirtich_canny (default: all but q3_linf, which the request's `linf`
    /// also asks for). The report holds only their fields; gws_volume builds the whole
    /// hull and costs about 7× the rest together, so leave it out when it is not needed.
    #[arg(long, value_name = "LIST")]
    measures: Option<String>,
}

/// Evaluates the request (or streams the batch to stdout).
pub fn run(args: &QualityArgs) -> Result<Outcome, PipelineError> {
    let path = &args.input;
    if path.is_dir() {
        return Err(PipelineError::Usage {
            message: format!(
                "--input {}: is a directory, not a request file",
                path.display()
            ),
        });
    }
    let measures: grasp_quality::QualityMeasures = match &args.measures {
        Some(list) => {
            list.parse()
                .map_err(|e: grasp_quality::QualityError| PipelineError::Usage {
                    message: format!("--measures {list}: {e}"),
                })?
        }
        None => grasp_quality::QualityMeasures::FULL_REPORT,
    };
    if args.batch {
        // Streamed: one line in memory at a time (MAX_BATCH_LINE_BYTES), answers written as
        // they are ready; a closed pipe (`| head`) ends the batch quietly.
        let file = std::fs::File::open(path).map_err(io_err(path))?;
        let out = std::io::BufWriter::new(std::io::stdout().lock());
        return match grasp_quality::evaluate_batch_measures(
            std::io::BufReader::new(file),
            out,
            measures,
        ) {
            Ok(_) => Ok(Outcome::done(String::new())),
            Err(grasp_quality::QualityError::Io(e))
                if e.kind() == std::io::ErrorKind::BrokenPipe =>
            {
                Ok(Outcome::done(String::new()))
            }
            Err(e) => Err(e.into()),
        };
    }
    let limit = grasp_quality::MAX_BATCH_LINE_BYTES as u64;
    let size = std::fs::metadata(path).map_err(io_err(path))?.len();
    if size > limit {
        return Err(PipelineError::Usage {
            message: format!(
                "--input {}: {size} bytes; a request is at most {limit} bytes (the largest \
                 admissible request is far smaller); for many requests use --batch",
                path.display()
            ),
        });
    }
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let request = grasp_quality::QualityRequest::from_json(text)?;
    let report =
        request.evaluate_measures(measures, &mut grasp_quality::QualityWorkspace::new())?;
    Outcome::json(&report)
}
