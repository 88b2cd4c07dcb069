//! Where a result came from, so that it can be reproduced: the tool's version, the command line,
//! the method options in effect and the SHA-256 of every input file. It goes into the JSON of
//! `simulate` and `fit` (and a report's `fit.json`) as `"provenance"`, and into the HTML report's
//! footer.

use serde::Serialize;
use sha2::{Digest, Sha256};
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Provenance {
    pub tool_version: String,
    /// The arguments as given, the program's name first.
    pub command_line: Vec<String>,
    /// The method options in effect (defaults filled in).
    pub options: serde_json::Value,
    pub inputs: Vec<Input>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Input {
    pub path: String,
    pub sha256: String,
}

/// The SHA-256 of `bytes`, as 64 lowercase hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Provenance {
    /// The provenance of a run with `command_line` and `options` that read `inputs` (each read
    /// again here to hash it).
    pub fn new(
        command_line: Vec<String>,
        options: serde_json::Value,
        inputs: &[&Path],
    ) -> std::io::Result<Provenance> {
        let read = inputs
            .iter()
            .map(|p| Ok((p.display().to_string(), std::fs::read(p)?)))
            .collect::<std::io::Result<Vec<_>>>()?;
        let named: Vec<(&str, &[u8])> = read.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
        Ok(Provenance::of(command_line, options, &named))
    }

    /// The provenance of a run whose inputs were read already: (name, bytes) each.
    pub fn of(
        command_line: Vec<String>,
        options: serde_json::Value,
        inputs: &[(&str, &[u8])],
    ) -> Provenance {
        Provenance {
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            command_line,
            options,
            inputs: inputs
                .iter()
                .map(|(path, bytes)| Input {
                    path: path.to_string(),
                    sha256: sha256_hex(bytes),
                })
                .collect(),
        }
    }

    /// Adds itself to `json` (a JSON document, an object) as `"provenance"`.
    pub fn add_to(&self, json: &mut serde_json::Value) {
        if let Some(object) = json.as_object_mut() {
            object.insert(
                "provenance".into(),
                serde_json::to_value(self).expect("provenance serialises"),
            );
        }
    }

    /// The HTML report's footer.
    pub fn html_footer(&self) -> String {
        use crate::format::write::escape;
        let mut o = String::from("<footer>\n<h2>Provenance</h2>\n<dl>\n");
        o.push_str(&format!(
            "<dt>model-tool</dt><dd>{}</dd>\n<dt>command line</dt><dd><code>{}</code></dd>\n<dt>options</dt><dd><code>{}</code></dd>\n",
            escape(&self.tool_version),
            escape(&self.command_line.join(" ")),
            escape(&self.options.to_string())
        ));
        for input in &self.inputs {
            o.push_str(&format!(
                "<dt>{}</dt><dd>SHA-256 <code>{}</code></dd>\n",
                escape(&input.path),
                input.sha256
            ));
        }
        o.push_str("</dl>\n</footer>\n");
        o
    }
}

/// A fit's method options in effect (defaults filled in), for its provenance.
pub fn fit_options<S>(
    fit: &crate::fit::Fit<S>,
    targets: &[crate::format::targets::Target],
    gravity: bool,
    method: &str,
) -> serde_json::Value {
    let o = &fit.options;
    serde_json::json!({
        "gravity": gravity,
        "method": method,
        "fitted_exercises": fit.fitted_exercises.iter().map(|&i| targets[i].exercise.clone()).collect::<Vec<_>>(),
        "params": o.parameters.iter().map(|p| p.symbol()).collect::<Vec<_>>(),
        "restarts": o.restarts,
        "starts": o.starts,
        "start_spread": crate::fit::START_SPREAD,
        "seed": o.seed,
        "kick": o.kick,
        "max_iterations": o.solver.max_iterations,
        "polish_budget": crate::fit::POLISH_BUDGET,
        "polish_segment": crate::fit::POLISH_SEGMENT,
        "start": match o.start {
            crate::fit::rescale::Start::Model => "model",
            crate::fit::rescale::Start::Rescaled(_) => "rescaled",
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_matches_the_standard_test_vectors() {
        // FIPS 180-2, appendix B.1, and the empty message.
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
    }
}
