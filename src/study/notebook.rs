//! The figures notebook: `index.html`, one section per figure.
//!
//! Each entry says what the paper's figure shows, what wavrad measured (the
//! numbers come from the run), and the command that regenerates it alone.

use std::path::Path;

/// One figure of the notebook.
#[derive(Debug, Clone)]
pub struct Entry {
    /// PNG file name inside the output directory.
    pub image: String,
    /// CSV file names beside it.
    pub csv: Vec<String>,
    pub title: String,
    /// What the paper's figure shows.
    pub paper: String,
    /// What wavrad measured, from this run.
    pub measured: String,
    /// The one command that regenerates this figure alone.
    pub command: String,
}

/// An extra table: (caption, header, rows).
pub type Table = (String, Vec<String>, Vec<Vec<String>>);

/// A table of the paper's claims against measured numbers.
#[derive(Debug, Clone, Default)]
pub struct ClaimTable {
    /// (claim, paper, measured, holds?)
    pub rows: Vec<(String, String, String, Option<bool>)>,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Renders the notebook page. `tables` are extra (caption, header, rows) tables.
pub fn render(
    title: &str,
    intro: &str,
    claims: &ClaimTable,
    tables: &[Table],
    entries: &[Entry],
) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", esc(title)));
    h.push_str(
        "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;line-height:1.45;color:#222}\
         img{max-width:100%;border:1px solid #ccc}table{border-collapse:collapse;margin:1em 0}\
         td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}\
         td:first-child{text-align:left}code{background:#f4f4f4;padding:1px 4px}\
         .yes{color:#070}.no{color:#a00}section{margin-bottom:3em}</style>\n</head>\n<body>\n",
    );
    h.push_str(&format!("<h1>{}</h1>\n<p>{}</p>\n", esc(title), esc(intro)));
    if !claims.rows.is_empty() {
        h.push_str(
            "<h2 id=\"claims\">The paper's claims against wavrad's measurements</h2>\n<table>\n",
        );
        h.push_str("<tr><th>claim</th><th>paper</th><th>wavrad measured</th><th>holds</th></tr>\n");
        for (c, p, m, ok) in &claims.rows {
            let (cls, word) = match ok {
                Some(true) => ("yes", "yes"),
                Some(false) => ("no", "no"),
                None => ("", "—"),
            };
            h.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td class=\"{cls}\">{word}</td></tr>\n",
                esc(c),
                esc(p),
                esc(m)
            ));
        }
        h.push_str("</table>\n");
    }
    for (caption, header, rows) in tables {
        h.push_str(&format!("<h3>{}</h3>\n<table>\n<tr>", esc(caption)));
        for c in header {
            h.push_str(&format!("<th>{}</th>", esc(c)));
        }
        h.push_str("</tr>\n");
        for r in rows {
            h.push_str("<tr>");
            for c in r {
                h.push_str(&format!("<td>{}</td>", esc(c)));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n");
    }
    h.push_str("<h2>Figures</h2>\n<ul>\n");
    for e in entries {
        h.push_str(&format!(
            "<li><a href=\"#{}\">{}</a></li>\n",
            esc(&anchor(&e.image)),
            esc(&e.title)
        ));
    }
    h.push_str("</ul>\n");
    for e in entries {
        h.push_str(&format!(
            "<section id=\"{}\">\n<h2>{}</h2>\n<img src=\"{}\" alt=\"{}\">\n",
            esc(&anchor(&e.image)),
            esc(&e.title),
            esc(&e.image),
            esc(&e.title)
        ));
        h.push_str(&format!("<p><b>The paper:</b> {}</p>\n", esc(&e.paper)));
        h.push_str(&format!(
            "<p><b>wavrad measured:</b> {}</p>\n",
            esc(&e.measured)
        ));
        let links: Vec<String> = e
            .csv
            .iter()
            .map(|c| format!("<a href=\"{}\">{}</a>", esc(c), esc(c)))
            .collect();
        if !links.is_empty() {
            h.push_str(&format!("<p><b>Data:</b> {}</p>\n", links.join(", ")));
        }
        h.push_str(&format!(
            "<p><b>Regenerate alone:</b> <code>{}</code></p>\n</section>\n",
            esc(&e.command)
        ));
    }
    h.push_str("</body>\n</html>\n");
    h
}

fn anchor(image: &str) -> String {
    Path::new(image)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}
