//! A strict reader for the small CSV tables the tool takes (poses, targets): a header row, then
//! data rows; every field keeps its line and column so problems are reported like the model's.
//!
//! RFC 4180 quoting is supported; blank lines and lines starting with `#` are skipped; every
//! row must have as many fields as the header.

use crate::diagnostic::{Diagnostics, SourceFile, Span, expected_one_of};
use crate::format::value::parse_number;

#[derive(Clone, Debug)]
pub struct Field {
    pub text: String,
    /// Byte offset of the field's first character in the file.
    pub at: usize,
}

#[derive(Clone, Debug)]
pub struct Row {
    /// Byte offset of the row's start.
    pub at: usize,
    pub fields: Vec<Field>,
}

#[derive(Clone, Debug)]
pub struct Table {
    pub header: Vec<Field>,
    pub rows: Vec<Row>,
}

impl Table {
    /// Index of a header column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h.text == name)
    }
}

/// Splits `source` into a table; problems go to `diags` (and `None` if the header is missing).
pub fn read_table(source: &SourceFile, diags: &mut Diagnostics) -> Option<Table> {
    let text = &source.text;
    let mut rows: Vec<Row> = Vec::new();
    // A UTF-8 byte-order mark (what spreadsheet programs write) is not part of the first field.
    let mut at = if text.starts_with('\u{feff}') { 3 } else { 0 };
    while at < text.len() {
        let (row, next) = split_row(text, at, diags);
        let blank = row.fields.len() == 1 && row.fields[0].text.trim().is_empty();
        let comment = row.fields.first().is_some_and(|f| f.text.starts_with('#'));
        if !blank && !comment {
            rows.push(row);
        }
        at = next;
    }
    if rows.is_empty() {
        diags.error(
            Span::at(0),
            "the file is empty; expected a header row of column names",
        );
        return None;
    }
    let header = rows.remove(0);
    if let Some(separator) = other_separator(&header) {
        diags.error(
            Span::at(header.at),
            format!(
                "the header is one column holding {separator}s: this file is separated by {separator}s, and model-tool reads comma-separated files; save it as \"CSV (comma delimited)\", or replace each {separator} by a comma"
            ),
        );
        return None;
    }
    let mut seen: Vec<&str> = Vec::new();
    for h in &header.fields {
        if h.text.trim().is_empty() {
            diags.error(Span::at(h.at), "empty column name in the header");
        } else if seen.contains(&h.text.as_str()) {
            diags.error(
                Span::at(h.at),
                format!("column '{}' appears twice in the header", h.text),
            );
        }
        seen.push(&h.text);
    }
    for row in &rows {
        if row.fields.len() != header.fields.len() {
            diags.error(
                Span::at(row.at),
                format!(
                    "this row has {} fields; the header has {}",
                    row.fields.len(),
                    header.fields.len()
                ),
            );
        }
    }
    Some(Table {
        header: header.fields,
        rows,
    })
}

/// The separator a one-column header shows its file uses instead of commas (what spreadsheet
/// programs write in locales whose decimal mark is a comma).
fn other_separator(header: &Row) -> Option<&'static str> {
    let [only] = header.fields.as_slice() else {
        return None;
    };
    [(';', "semicolon"), ('\t', "tab")]
        .into_iter()
        .find(|(c, _)| only.text.contains(*c))
        .map(|(_, name)| name)
}

/// One row starting at byte `at`: its fields, and where the next row starts.
fn split_row(text: &str, at: usize, diags: &mut Diagnostics) -> (Row, usize) {
    let bytes = text.as_bytes();
    let mut fields = Vec::new();
    let mut i = at;
    loop {
        let start = i;
        let mut value = String::new();
        if i < bytes.len() && bytes[i] == b'"' {
            i += 1;
            loop {
                match text[i..].find('"') {
                    None => {
                        diags.error(Span::at(start), "unclosed quote in this field");
                        value.push_str(&text[i..]);
                        i = text.len();
                        break;
                    }
                    Some(k) => {
                        value.push_str(&text[i..i + k]);
                        i += k + 1;
                        if i < bytes.len() && bytes[i] == b'"' {
                            value.push('"');
                            i += 1;
                        } else {
                            break;
                        }
                    }
                }
            }
            // Only a separator or the end of the line may follow a closing quote.
            let rest_end = text[i..].find([',', '\n']).map_or(text.len(), |k| i + k);
            if !text[i..rest_end].trim().is_empty() {
                diags.error(
                    Span::at(i),
                    "text after a closing quote; expected `,` or the end of the line",
                );
            }
            i = rest_end;
        } else {
            let end = text[i..].find([',', '\n']).map_or(text.len(), |k| i + k);
            value.push_str(text[i..end].trim_end_matches('\r'));
            i = end;
        }
        let lead = value.len() - value.trim_start().len();
        fields.push(Field {
            text: value.trim().to_string(),
            at: start + lead,
        });
        if i < bytes.len() && bytes[i] == b',' {
            i += 1;
            continue;
        }
        if i < bytes.len() && bytes[i] == b'\n' {
            i += 1;
        }
        return (Row { at, fields }, i);
    }
}

/// A field as a finite number, or an error at the field naming its column.
pub fn number(field: &Field, column: &str, diags: &mut Diagnostics) -> Option<f64> {
    match parse_number(&field.text) {
        Ok(v) => Some(v),
        Err(e) => {
            diags.error(
                Span::at(field.at),
                format!("column '{column}': expected a finite number; {e}"),
            );
            None
        }
    }
}

/// Reports header columns that are not in `known` (with a suggestion).
pub fn check_columns(table: &Table, known: &[&str], what: &str, diags: &mut Diagnostics) {
    for h in &table.header {
        if !h.text.is_empty() && !known.contains(&h.text.as_str()) {
            diags.error(
                Span::at(h.at),
                format!(
                    "unknown column '{}': not {what}; {}",
                    h.text,
                    expected_one_of(&h.text, known)
                ),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_keep_their_positions_and_quotes_work() {
        let src = SourceFile::new("t.csv", "pose,q\n# note\n\n\"a, \"\"b\"\"\", 1.5\r\nc,2\n");
        let mut d = Diagnostics::default();
        let t = read_table(&src, &mut d).unwrap();
        assert!(d.items.is_empty(), "{:?}", d.items);
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.rows[0].fields[0].text, "a, \"b\"");
        assert_eq!(t.rows[0].fields[1].text, "1.5");
        assert_eq!(src.line_col(t.rows[0].fields[1].at), (4, 13));
        assert_eq!(src.line_col(t.rows[1].fields[1].at), (5, 3));
    }

    #[test]
    fn ragged_rows_and_duplicate_columns_are_errors() {
        let src = SourceFile::new("t.csv", "q,q\n1\n");
        let mut d = Diagnostics::default();
        read_table(&src, &mut d).unwrap();
        assert_eq!(d.items.len(), 2, "{:?}", d.items);
    }
}
