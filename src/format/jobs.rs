//! The jobs table of `fit-batch`: one row per fit, `subject,model,targets` and the optional
//! `seed`, `starts`, `exercises` and `method` (docs/cohorts.md). Paths are as written; the command resolves
//! relative ones against the table's folder.

use super::document::Method;
use super::table::{self, read_table};
use crate::diagnostic::{Diagnostics, SourceFile, Span};

/// One fit of a cohort.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// The job's name and the folder its outputs go in.
    pub subject: String,
    pub model: String,
    pub targets: String,
    /// The fit's seed (`fit --seed`), if given.
    pub seed: Option<u64>,
    /// The fit's starts (`fit --starts`, at least 1), if given.
    pub starts: Option<u16>,
    /// The exercises that enter the objective (`fit --exercises`), if given.
    pub exercises: Option<String>,
    /// The exercise method (`fit --method`), if given: `thesis` or `static`.
    pub method: Option<String>,
    /// Where the row starts.
    pub at: usize,
}

const COLUMNS: [&str; 7] = [
    "subject",
    "model",
    "targets",
    "seed",
    "starts",
    "exercises",
    "method",
];

/// A subject name is a folder name on every system: letters, digits, `_`, `-` and `.`, not
/// starting with `.` (the batch's own temporary folders do).
fn valid_subject(s: &str) -> bool {
    !s.is_empty()
        && !s.starts_with('.')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

/// Reads the jobs; every problem is reported; `None` if any error.
pub fn read_jobs(source: &SourceFile, diags: &mut Diagnostics) -> Option<Vec<Job>> {
    let before = diags.items.len();
    let t = read_table(source, diags)?;
    table::check_columns(&t, &COLUMNS, "a jobs column", diags);
    for required in &COLUMNS[..3] {
        if t.column(required).is_none() {
            diags.error(
                Span::at(0),
                format!(
                    "missing column '{required}'; a jobs file has subject,model,targets[,seed][,starts][,exercises][,method]"
                ),
            );
        }
    }
    if diags.has_errors_since(before) {
        return None;
    }
    let (cs, cm, ct) = (
        t.column("subject")?,
        t.column("model")?,
        t.column("targets")?,
    );
    let (cseed, cstarts) = (t.column("seed"), t.column("starts"));
    let (cex, cme) = (t.column("exercises"), t.column("method"));
    let mut out: Vec<Job> = Vec::new();
    for row in &t.rows {
        if row.fields.len() != t.header.len() {
            continue; // reported by the table reader
        }
        let f = |i: usize| &row.fields[i];
        let subject = f(cs).text.clone();
        if !valid_subject(&subject) {
            diags.error(
                Span::at(f(cs).at),
                format!(
                    "column 'subject': '{subject}' cannot name a folder; use letters, digits, '_', '-' and '.', not starting with '.'"
                ),
            );
        } else if out.iter().any(|o| o.subject == subject) {
            diags.error(
                Span::at(f(cs).at),
                format!("subject '{subject}' is listed twice"),
            );
        }
        for (c, name) in [(cm, "model"), (ct, "targets")] {
            if f(c).text.is_empty() {
                diags.error(Span::at(f(c).at), format!("column '{name}': empty path"));
            }
        }
        let optional = |c: Option<usize>| c.map(f).filter(|x| !x.text.is_empty());
        let seed = optional(cseed).and_then(|x| match x.text.parse::<u64>() {
            Ok(v) => Some(v),
            Err(_) => {
                diags.error(
                    Span::at(x.at),
                    format!(
                        "column 'seed': expected a whole number ≥ 0, found '{}'",
                        x.text
                    ),
                );
                None
            }
        });
        let starts = optional(cstarts).and_then(|x| match x.text.parse::<u16>() {
            Ok(v) if v >= 1 => Some(v),
            _ => {
                diags.error(
                    Span::at(x.at),
                    format!(
                        "column 'starts': expected a whole number from 1 to {}, found '{}'",
                        u16::MAX,
                        x.text
                    ),
                );
                None
            }
        });
        let method = optional(cme).map(|x| {
            if !Method::NAMES.contains(&x.text.as_str()) {
                diags.error(
                    Span::at(x.at),
                    format!(
                        "column 'method': '{}'; {}",
                        x.text,
                        crate::diagnostic::expected_one_of(&x.text, &Method::NAMES)
                    ),
                );
            }
            x.text.clone()
        });
        out.push(Job {
            subject,
            model: f(cm).text.clone(),
            targets: f(ct).text.clone(),
            seed,
            starts,
            exercises: optional(cex).map(|x| x.text.clone()),
            method,
            at: row.at,
        });
    }
    if t.rows.is_empty() {
        diags.error(Span::at(0), "no jobs: the file has a header but no rows");
    }
    (!diags.has_errors_since(before)).then_some(out)
}

/// The jobs of shard `k` of `n` (0 ≤ k < n): every n-th job from the k-th, in table order, so
/// the shards of one table are disjoint and together hold every job.
pub fn shard(jobs: &[Job], k: usize, n: usize) -> Vec<(usize, &Job)> {
    jobs.iter()
        .enumerate()
        .filter(|(i, _)| i % n == k)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> (Option<Vec<Job>>, Vec<String>) {
        let source = SourceFile::new("jobs.csv", text);
        let mut diags = Diagnostics::default();
        let jobs = read_jobs(&source, &mut diags);
        let messages = diags
            .into_sorted()
            .iter()
            .map(|d| source.locate(d).to_string())
            .collect();
        (jobs, messages)
    }

    #[test]
    fn rows_with_and_without_the_optional_columns() {
        let (jobs, messages) = read(
            "subject,model,targets,seed,starts,method\ns01,m.xml,t1.csv,7,4,static\ns02,m.xml,t2.csv,,,\n",
        );
        assert!(messages.is_empty(), "{messages:?}");
        let jobs = jobs.unwrap();
        assert_eq!(jobs[0].seed, Some(7));
        assert_eq!((jobs[0].starts, jobs[1].starts), (Some(4), None));
        assert_eq!(jobs[0].method.as_deref(), Some("static"));
        assert_eq!((jobs[1].seed, jobs[1].method.as_deref()), (None, None));
    }

    #[test]
    fn problems_are_placed_at_their_cells() {
        let (jobs, messages) = read(
            "subject,model,targets,seed,method,starts\n.hidden,m.xml,t.csv,x,fast,0\ns1,m.xml,,1,thesis,\ns1,m.xml,t.csv,2,thesis,\n",
        );
        assert!(jobs.is_none());
        let joined = messages.join("\n");
        for expected in [
            "jobs.csv:2:1: error: column 'subject': '.hidden' cannot name a folder",
            "jobs.csv:2:21: error: column 'seed': expected a whole number",
            "jobs.csv:2:23: error: column 'method': 'fast'",
            "jobs.csv:2:28: error: column 'starts': expected a whole number from 1 to 65535, found '0'",
            "jobs.csv:3:10: error: column 'targets': empty path",
            "jobs.csv:4:1: error: subject 's1' is listed twice",
        ] {
            assert!(joined.contains(expected), "{expected} not in\n{joined}");
        }
    }

    #[test]
    fn shards_partition_the_jobs_in_order() {
        let text: String = std::iter::once("subject,model,targets\n".to_string())
            .chain((0..10).map(|i| format!("s{i},m.xml,t.csv\n")))
            .collect();
        let jobs = read(&text).0.unwrap();
        let mut seen: Vec<usize> = (0..4)
            .flat_map(|k| shard(&jobs, k, 4).into_iter().map(|(i, _)| i))
            .collect();
        assert_eq!(
            shard(&jobs, 1, 4)
                .iter()
                .map(|(i, _)| *i)
                .collect::<Vec<_>>(),
            [1, 5, 9]
        );
        seen.sort();
        assert_eq!(seen, (0..10).collect::<Vec<_>>());
    }
}
