//! `report.html`: one self-contained page per run (no network, no script, every plot an
//! inline SVG) that shows at a glance whether a design meets its specs: the status and
//! the headline numbers, the constraint table with violations in red, the design values,
//! the rounds of a worst-case run, and the plots the run wrote; for a sweep, its table
//! and its plot.

use super::ReportError;
use serde_json::Value;
use std::fmt::Write;
use std::path::Path;

const STYLE: &str = "body{font-family:sans-serif;margin:2em auto;max-width:1000px;color:#222}\
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}\
th{background:#f2f2f2}td.name,th.name{text-align:left}.bad{background:#fbe3e3;color:#900}\
.good{background:#e5f4e7;color:#155d27}.status{display:inline-block;padding:.2em .7em;border-radius:.3em;font-weight:bold}\
figure{margin:1em 0}figure svg{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{font-size:.9em;color:#555}dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}\
dt{color:#555}dd{margin:0}";

/// `text` with `&`, `<`, `>` and `"` escaped for HTML.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// A number as the report shows it: 6 significant digits, none for a missing one.
fn number(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) => format!("{x:.5e}"),
            Some(x) => format!("{}", (x * 1e6).round() / 1e6),
            None => n.to_string(),
        },
        Value::Null => String::new(),
        Value::String(s) => escape(s),
        other => escape(&other.to_string()),
    }
}

/// The page's head and title.
fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\
         <style>{STYLE}</style></head><body>\n<h1>{}</h1>\n{body}</body></html>\n",
        escape(title),
        escape(title)
    )
}

/// The SVG file `name` in `dir` as an inline figure (its XML prolog dropped), or nothing
/// if the run wrote no such file.
fn figure(dir: &Path, name: &str) -> Result<String, String> {
    let path = dir.join(name);
    if !path.is_file() {
        return Ok(String::new());
    }
    let svg = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let start = svg.find("<svg").unwrap_or(0);
    Ok(format!(
        "<figure>{}<figcaption>{}</figcaption></figure>\n",
        &svg[start..],
        escape(name)
    ))
}

/// An HTML table of `header` and `rows` (cells already HTML), the first column a name.
fn table(header: &[&str], rows: &[Vec<(String, &str)>]) -> String {
    let mut t = String::from("<table><tr>");
    for (i, h) in header.iter().enumerate() {
        let class = if i == 0 { " class=\"name\"" } else { "" };
        let _ = write!(t, "<th{class}>{}</th>", escape(h));
    }
    t.push_str("</tr>\n");
    for row in rows {
        t.push_str("<tr>");
        for (i, (cell, class)) in row.iter().enumerate() {
            let class = match (i, *class) {
                (0, "") => " class=\"name\"".to_owned(),
                (_, "") => String::new(),
                (_, c) => format!(" class=\"{c}\""),
            };
            let _ = write!(t, "<td{class}>{cell}</td>");
        }
        t.push_str("</tr>\n");
    }
    t.push_str("</table>\n");
    t
}

/// The status, coloured: green when every constraint holds.
fn status(result: &Value) -> String {
    let status = result["status"].as_str().unwrap_or("unknown");
    let met = result["feasible"].as_bool().unwrap_or(false) && result["max_violation"].as_f64() == Some(0.0);
    let class = if met { "good" } else { "bad" };
    format!(
        "<p><span class=\"status {class}\">{}</span></p>\n",
        escape(status)
    )
}

/// The headline numbers of a design's `result.json`.
fn headline(result: &Value) -> String {
    let mut d = String::from("<dl>");
    for (label, key) in [
        ("largest violation", "max_violation"),
        ("hard constraints met", "feasible"),
        ("objective f", "f"),
        ("hard violation g", "g"),
        ("iterations", "iterations"),
        ("simulations", "simulations"),
        ("wall time (s)", "wall_time_s"),
    ] {
        if !result[key].is_null() {
            let _ = write!(d, "<dt>{label}</dt><dd>{}</dd>", number(&result[key]));
        }
    }
    d.push_str("</dl>\n");
    d
}

/// Every constraint of `result.json`, a positive value (violated) in red.
fn constraints(result: &Value) -> String {
    let rows: Vec<Vec<(String, &str)>> = (result["constraints"].as_array().into_iter().flatten())
        .map(|c| {
            let violated = c["value"].as_f64().is_none_or(|v| v > 0.0);
            let class = if violated { "bad" } else { "good" };
            let kind = format!(
                "{} ({})",
                c["kind"].as_str().unwrap_or(""),
                if c["hard"].as_bool() == Some(true) {
                    "hard"
                } else {
                    "soft"
                }
            );
            // A frequency-domain row's name carries its variant already: `stability [nominal]`.
            let name = c["name"].as_str().unwrap_or("");
            vec![
                (escape(name), ""),
                (escape(&kind), ""),
                (number(&c["value"]), class),
                (number(&c["worst_time"]), ""),
                (number(&c["measure"]), ""),
                (number(&c["frequency"]), ""),
                ((if violated { "violated" } else { "met" }).to_owned(), class),
            ]
        })
        .collect();
    let header = [
        "constraint",
        "kind",
        "violation",
        "worst time (s)",
        "measure",
        "frequency (rad/s)",
        "",
    ];
    table(&header, &rows)
}

/// The design variables of `result.json`.
fn design(result: &Value) -> String {
    let rows: Vec<Vec<(String, &str)>> = (result["design"].as_object().into_iter().flatten())
        .map(|(name, v)| vec![(escape(name), ""), (number(v), "")])
        .collect();
    table(&["variable", "value"], &rows)
}

/// The rounds of a worst-case run.
fn rounds(wc: &Value) -> String {
    let rows: Vec<Vec<(String, &str)>> = (wc["rounds"].as_array().into_iter().flatten())
        .map(|r| {
            let s = &r["search"];
            let agree = match (s["within"].as_u64(), s["starts"].as_u64()) {
                (Some(w), Some(n)) => format!("{w} of {n}"),
                _ => String::new(),
            };
            let best = wc["best_round"] == r["round"];
            vec![
                (number(&r["round"]), ""),
                (number(&r["e_min"]), ""),
                (number(&r["e_max"]), if best { "good" } else { "" }),
                (number(&r["gap"]), ""),
                (agree, ""),
            ]
        })
        .collect();
    let converged = if wc["converged"].as_bool() == Some(true) {
        "converged"
    } else {
        "not converged"
    };
    format!(
        "<p>Fault index (E_M of the last round) {}, {converged}; the lowest E_M (green) is that of \
         round {}.</p>\n{}",
        number(&wc["fault_index"]),
        number(&wc["best_round"]),
        table(
            &["round", "E_m", "E_M", "E_d", "local searches within 0.1%"],
            &rows
        )
    )
}

/// Writes `report.html` in `dir` for a design run: `result` is its `result.json` and
/// `plots` the SVG files it wrote there, in the order shown.
pub(super) fn write_design_report(
    dir: &Path,
    title: &str,
    result: &Value,
    plots: &[String],
) -> Result<(), String> {
    let mut body = status(result);
    body.push_str(&headline(result));
    body.push_str("<h2>Constraints</h2>\n");
    body.push_str(&constraints(result));
    body.push_str("<h2>Design</h2>\n");
    body.push_str(&design(result));
    if !result["worst_case"].is_null() {
        body.push_str("<h2>Worst case over faults</h2>\n");
        body.push_str(&rounds(&result["worst_case"]));
    }
    body.push_str("<h2>Plots</h2>\n");
    for name in plots {
        body.push_str(&figure(dir, name)?);
    }
    let path = dir.join("report.html");
    crate::files::write_atomic(&path, page(title, &body).as_bytes())
}

/// Writes `report.html` in `dir` for a sweep: its table (`csv`, the text of `sweep.csv`)
/// and `sweep.svg`.
pub fn write_sweep_report(dir: &Path, title: &str, csv: &str) -> Result<(), ReportError> {
    sweep_report(dir, title, csv).map_err(ReportError::Write)
}

fn sweep_report(dir: &Path, title: &str, csv: &str) -> Result<(), String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let rows: Vec<Vec<(String, &str)>> = lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            let feasible = header.iter().position(|h| *h == "feasible");
            let bad = feasible.is_some_and(|j| cells.get(j) != Some(&"true"));
            cells
                .iter()
                .map(|c| (escape(c), if bad { "bad" } else { "" }))
                .collect()
        })
        .collect();
    let mut body = figure(dir, "sweep.svg")?;
    body.push_str("<h2>Every start of every cell</h2>\n");
    body.push_str(&table(&header, &rows));
    let path = dir.join("report.html");
    crate::files::write_atomic(&path, page(title, &body).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_page_escapes_names_and_colours_violations() {
        let dir = tempfile::tempdir().unwrap();
        let result = json!({
            "status": "stationary", "feasible": true, "max_violation": 0.25,
            "constraints": [
                {"name": "step/<y>", "kind": "envelope", "hard": false, "value": 0.25, "worst_time": 1.5},
                {"name": "u", "kind": "envelope", "hard": true, "value": -0.1},
            ],
            "design": {"ki[1,1]": 0.5},
        });
        std::fs::write(
            dir.path().join("a.svg"),
            "<?xml version=\"1.0\"?>\n<svg viewBox=\"0 0 1 1\"></svg>",
        )
        .unwrap();
        write_design_report(
            dir.path(),
            "p & q",
            &result,
            &["a.svg".into(), "missing.svg".into()],
        )
        .unwrap();
        let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
        assert!(html.contains("<title>p &amp; q</title>"), "{html}");
        assert!(html.contains("step/&lt;y&gt;") && !html.contains("<y>"));
        assert!(
            html.contains("<td class=\"bad\">0.25</td>") && html.contains("<td class=\"good\">-0.1</td>")
        );
        assert!(html.contains("<span class=\"status bad\">stationary</span>"));
        assert!(html.contains("<figure><svg viewBox") && !html.contains("<?xml"));
        assert!(!html.contains("missing.svg") && !html.contains("<script"));
    }
}
