//! report.html and report.md: the verdict first (what passed, what differs most, in plain
//! words), then the plots, then the full tables; the plots also as SVG files beside them.

use std::fmt::Write as _;
use std::path::Path;

use super::html_escape;

/// A report. `tables`: (heading, column heads, rows of cells); `plots`: (file stem, caption,
/// SVG text).
pub struct Report {
    pub title: String,
    /// The verdict, one plain sentence a line, shown first.
    pub verdict: Vec<String>,
    /// What was compared and how to read the figures (after the verdict).
    pub intro: Vec<String>,
    pub tables: Vec<(String, Vec<String>, Vec<Vec<String>>)>,
    pub plots: Vec<(String, String, String)>,
}

/// The page's style: a readable column, plots scaled to it, wide tables scrolled inside
/// their own box rather than past the page.
const STYLE: &str = "body{font-family:sans-serif;font-size:16px;line-height:1.4;max-width:1000px;margin:2em auto;padding:0 1em}\
h1{font-size:1.6em}h2{font-size:1.25em;margin-top:1.6em}\
.verdict{border:2px solid #888;border-radius:6px;padding:0.6em 1em;background:#f7f7f7}\
.verdict.pass{border-color:#2a7}.verdict.fail{border-color:#b00}\
.verdict li{margin:0.25em 0}\
.scroll{overflow-x:auto;max-width:100%}\
table{border-collapse:collapse;margin:0.5em 0 1em;font-size:14px}\
td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}\
th{background:#eee;max-width:12em;overflow-wrap:anywhere}td:first-child{text-align:left}\
.fail{color:#b00;font-weight:bold}.pass{color:#176}\
figure{margin:1em 0}figure svg{max-width:100%;height:auto;display:block}\
figcaption{font-size:14px;color:#333}";

impl Report {
    pub fn write(&self, out: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(out)?;
        let t = html_escape(&self.title);
        let mut html = format!(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width\"><title>{t}</title>\n<style>{STYLE}</style></head><body>\n<h1>{t}</h1>\n"
        );
        let mut md = format!("# {}\n\n", self.title);
        if !self.verdict.is_empty() {
            let failed = self.verdict.iter().any(|v| v.contains("FAILED"));
            let passed = self.verdict.iter().any(|v| v.contains("passed"));
            let class = match (failed, passed) {
                (true, _) => " fail",
                (false, true) => " pass",
                _ => "",
            };
            let _ = writeln!(html, "<div class=\"verdict{class}\"><ul>");
            md.push_str("## Verdict\n\n");
            for v in &self.verdict {
                let _ = writeln!(html, "<li>{}</li>", mark(&html_escape(v)));
                let _ = writeln!(md, "- {v}");
            }
            html.push_str("</ul></div>\n");
            md.push('\n');
        }
        for p in &self.intro {
            let _ = writeln!(html, "<p>{}</p>", html_escape(p));
            let _ = write!(md, "{p}\n\n");
        }
        if !self.plots.is_empty() {
            html.push_str("<h2>Plots</h2>\n");
            md.push_str("## Plots\n\n");
        }
        for (stem, title, svg) in &self.plots {
            let _ = writeln!(
                html,
                "<figure>{svg}<figcaption>{}</figcaption></figure>",
                html_escape(title)
            );
            let file = format!("{stem}.svg");
            std::fs::write(out.join(&file), svg)?;
            let _ = write!(md, "![{title}]({file})\n\n");
        }
        for (heading, head, rows) in &self.tables {
            table(&mut html, &mut md, heading, head, rows);
        }
        html.push_str("</body></html>\n");
        crate::output::write_atomic(&out.join("report.html"), html.as_bytes())?;
        crate::output::write_atomic(&out.join("report.md"), md.as_bytes())
    }
}

/// "passed" and "FAILED" in colour.
fn mark(s: &str) -> String {
    s.replace("FAILED", "<span class=\"fail\">FAILED</span>")
        .replace("passed", "<span class=\"pass\">passed</span>")
}

fn table(html: &mut String, md: &mut String, heading: &str, head: &[String], rows: &[Vec<String>]) {
    let _ = write!(
        html,
        "<h2>{}</h2>\n<div class=\"scroll\"><table><tr>{}</tr>\n",
        html_escape(heading),
        head.iter()
            .map(|h| format!("<th>{}</th>", html_escape(h)))
            .collect::<String>()
    );
    let _ = write!(
        md,
        "## {heading}\n\n| {} |\n|{}\n",
        head.join(" | "),
        "---|".repeat(head.len())
    );
    for r in rows {
        html.push_str("<tr>");
        for c in r {
            let class = if c.contains("FAIL") {
                " class=\"fail\""
            } else {
                ""
            };
            let _ = write!(html, "<td{class}>{}</td>", html_escape(c));
        }
        html.push_str("</tr>\n");
        let _ = writeln!(md, "| {} |", r.join(" | "));
    }
    html.push_str("</table></div>\n");
    md.push('\n');
}
