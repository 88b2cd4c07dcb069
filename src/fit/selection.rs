//! `--exercises`: which exercises enter the objective, by names and globs (`elev_*,dep_*`;
//! `*` any run of characters, `?` one character).

/// Whether `name` matches `pattern`.
pub fn matches(pattern: &str, name: &str) -> bool {
    fn go(p: &[char], n: &[char]) -> bool {
        match p.split_first() {
            None => n.is_empty(),
            Some(('*', rest)) => (0..=n.len()).any(|k| go(rest, &n[k..])),
            Some(('?', rest)) => !n.is_empty() && go(rest, &n[1..]),
            Some((c, rest)) => n.first() == Some(c) && go(rest, &n[1..]),
        }
    }
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    go(&p, &n)
}

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SelectionError {
    #[error("--exercises: '{pattern}' matches no exercise of the targets (they are: {known})")]
    NoMatch { pattern: String, known: String },
    #[error("--exercises selects no exercise")]
    Empty,
}

/// Indices into `names` selected by the comma-separated `list`, in `names`' order.
pub fn select(list: &str, names: &[&str]) -> Result<Vec<usize>, SelectionError> {
    let patterns: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .collect();
    if patterns.is_empty() {
        return Err(SelectionError::Empty);
    }
    for p in &patterns {
        if !names.iter().any(|n| matches(p, n)) {
            return Err(SelectionError::NoMatch {
                pattern: p.to_string(),
                known: names.join(", "),
            });
        }
    }
    Ok((0..names.len())
        .filter(|&i| patterns.iter().any(|p| matches(p, names[i])))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(matches("elev_*", "elev_lo"));
        assert!(matches("*_lo", "dep_lo"));
        assert!(matches("dep_??", "dep_lo"));
        assert!(!matches("dep_??", "dep_mid"));
        assert!(matches("ret_front", "ret_front"));
        assert!(!matches("ret", "ret_front"));
        assert!(matches("*", ""));
    }

    #[test]
    fn the_thesis_elevation_depression_scenario() {
        let names = ["elev_lo", "elev_mid", "dep_lo", "pro_back", "ret_mid"];
        assert_eq!(select("elev_*,dep_*", &names).unwrap(), vec![0, 1, 2]);
        assert_eq!(select(" ret_mid , elev_lo", &names).unwrap(), vec![0, 4]);
        assert!(matches!(
            select("elev_*,prot_*", &names),
            Err(SelectionError::NoMatch { .. })
        ));
        assert_eq!(select(" , ", &names), Err(SelectionError::Empty));
    }
}
