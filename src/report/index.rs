//! The report's index: `index.md` and `index.html` with the run's summary table, the figures
//! and those left out.

use std::path::PathBuf;

use serde_json::Value;

use super::ReportError;
use super::figures::Writer;
use crate::record::RunData;

/// The summary as (key, value) rows: nested objects flattened with dots, numbers with 4
/// significant digits, arrays of numbers in brackets.
pub fn summary_rows(summary: &Value) -> Vec<(String, String)> {
    fn fmt_num(x: f64) -> String {
        if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e5) {
            let s = format!("{x:.4}");
            let s = s.trim_end_matches('0').trim_end_matches('.');
            if s.is_empty() || s == "-" {
                "0".into()
            } else {
                s.to_string()
            }
        } else {
            format!("{x:.3e}")
        }
    }
    fn fmt(v: &Value) -> String {
        match v {
            Value::Number(n) => n.as_f64().map_or(n.to_string(), fmt_num),
            Value::Array(a) => format!("[{}]", a.iter().map(fmt).collect::<Vec<_>>().join(", ")),
            Value::String(s) => s.clone(),
            Value::Null => "–".into(),
            other => other.to_string(),
        }
    }
    fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
        match v {
            Value::Object(m) => {
                for (k, v) in m {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, v, out);
                }
            }
            other => out.push((prefix.to_string(), fmt(other))),
        }
    }
    let mut out = Vec::new();
    walk("", summary, &mut out);
    out
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

pub(super) fn write_index(w: &Writer, run: &RunData) -> Result<(PathBuf, PathBuf), ReportError> {
    let rows = run.summary.as_ref().map(summary_rows).unwrap_or_default();
    let mut md = format!("# {}\n\n", w.title);
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title>\
<style>body{{font-family:sans-serif;max-width:1100px;margin:auto}}td,th{{padding:2px 8px;text-align:left}}\
tr:nth-child(even){{background:#f3f3f3}}img{{max-width:100%;border:1px solid #ddd}}</style></head><body>\n<h1>{0}</h1>\n",
        html_escape(&w.title)
    );
    let span = |t: &[f64]| t.first().zip(t.last()).map(|(a, b)| b - a).unwrap_or(0.0);
    let facts = format!(
        "{} robot states over {:.2} s, {} controller rows, {} plan rows.",
        run.t.len(),
        span(&run.t),
        run.controller_t.len(),
        run.plan_t.len()
    );
    md.push_str(&format!("{facts}\n\n## Summary\n\n"));
    html.push_str(&format!("<p>{facts}</p>\n<h2>Summary</h2>\n"));
    if rows.is_empty() {
        md.push_str("The file has no summary (the run was cut short).\n\n");
        html.push_str("<p>The file has no summary (the run was cut short).</p>\n");
    } else {
        md.push_str("| quantity | value |\n|---|---|\n");
        html.push_str("<table><tr><th>quantity</th><th>value</th></tr>\n");
        for (k, v) in &rows {
            md.push_str(&format!("| `{k}` | {} |\n", v.replace('|', "\\|")));
            html.push_str(&format!(
                "<tr><td><code>{}</code></td><td>{}</td></tr>\n",
                html_escape(k),
                html_escape(v)
            ));
        }
        md.push('\n');
        html.push_str("</table>\n");
    }
    md.push_str("## Figures\n\n");
    html.push_str("<h2>Figures</h2>\n");
    for f in &w.figures {
        md.push_str(&format!(
            "### {} ({})\n\n![{}]({})\n\n",
            f.caption, f.thesis, f.caption, f.file
        ));
        html.push_str(&format!(
            "<h3>{} ({})</h3>\n<p><a href=\"{2}\"><img src=\"{2}\" alt=\"{0}\"></a></p>\n",
            html_escape(&f.caption),
            html_escape(&f.thesis),
            f.file
        ));
    }
    if !w.skipped.is_empty() {
        md.push_str("## Not drawn\n\n");
        html.push_str("<h2>Not drawn</h2>\n<ul>\n");
        for (f, why) in &w.skipped {
            md.push_str(&format!("- `{f}`: {why}\n"));
            html.push_str(&format!(
                "<li><code>{f}</code>: {}</li>\n",
                html_escape(why)
            ));
        }
        html.push_str("</ul>\n");
    }
    html.push_str("</body></html>\n");
    let md_path = w.dir.join("index.md");
    let html_path = w.dir.join("index.html");
    for (p, text) in [(&md_path, &md), (&html_path, &html)] {
        std::fs::write(p, text).map_err(|e| ReportError::Io {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
    }
    Ok((md_path, html_path))
}
