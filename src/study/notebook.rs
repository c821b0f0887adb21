//! The figures notebook: `index.html`, one section per figure.
//!
//! Each entry says what the paper's figure shows, what wavrad measured (the
//! numbers come from the run), and the command that regenerates it alone.
//! Above the figures: how the page was made, the paper's claims against the
//! measured numbers, extra tables (sparsity, benchmarks), and a contents list.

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

/// A row of claims.csv: (claim, paper, measured, holds).
pub type Claim = (String, String, String, Option<bool>);

/// A table of the paper's claims against measured numbers.
#[derive(Debug, Clone, Default)]
pub struct ClaimTable {
    pub rows: Vec<Claim>,
}

/// A titled table with an anchor, a note under it and links to its data.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// The element id (for the contents list).
    pub id: String,
    pub title: String,
    /// A paragraph before the table.
    pub note: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// Files beside index.html holding the same numbers.
    pub csv: Vec<String>,
}

/// Everything on the page.
#[derive(Debug, Clone, Default)]
pub struct Page {
    pub title: String,
    pub intro: String,
    /// Facts about the run that made the page: (what, value).
    pub run: Vec<(String, String)>,
    pub claims: ClaimTable,
    /// Tables between the claims and the figures (sparsity, benchmarks, …).
    pub sections: Vec<Section>,
    pub entries: Vec<Entry>,
    /// Pages beside this one, linked under the intro.
    pub links: Vec<PageLink>,
}

/// A link to a page beside index.html (e.g. the matrix explorer).
#[derive(Debug, Clone, Default)]
pub struct PageLink {
    pub href: String,
    /// The link's text (bold).
    pub text: String,
    /// What the page holds, after the link.
    pub note: String,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1040px;margin:2em auto;padding:0 1em;\
line-height:1.45;color:#222}\
img{max-width:100%;border:1px solid #ccc}\
table{border-collapse:collapse;margin:0.6em 0 1.2em 0;font-size:0.92em}\
td,th{border:1px solid #bbb;padding:3px 8px;text-align:right;vertical-align:top}\
th{background:#eee;text-align:left}td:first-child{text-align:left}\
td.text{text-align:left}\
code{background:#f4f4f4;padding:1px 4px;font-size:0.92em}\
.yes{color:#070;font-weight:bold}.no{color:#a00;font-weight:bold}\
section{margin-bottom:2.6em}nav ul{columns:2}\
p.cmd code{display:inline-block;white-space:pre-wrap;word-break:break-all}\
p.link a{font-weight:bold}";

/// A cell is numeric-looking when it starts with a digit, a sign or a dot.
fn is_text(s: &str) -> bool {
    !s.trim_start_matches(['-', '+', '<', '≤', ' '])
        .starts_with(|c: char| c.is_ascii_digit() || c == '.')
}

fn table_html(h: &mut String, header: &[String], rows: &[Vec<String>]) {
    h.push_str("<table>\n<tr>");
    for c in header {
        h.push_str(&format!("<th>{}</th>", esc(c)));
    }
    h.push_str("</tr>\n");
    for r in rows {
        h.push_str("<tr>");
        for (i, c) in r.iter().enumerate() {
            if header.get(i).is_some_and(|h| h == "command") {
                h.push_str(&format!("<td class=\"text\"><code>{}</code></td>", esc(c)));
                continue;
            }
            let cls = match c.as_str() {
                "yes" => " class=\"yes\"",
                "no" => " class=\"no\"",
                _ if i > 0 && is_text(c) => " class=\"text\"",
                _ => "",
            };
            h.push_str(&format!("<td{cls}>{}</td>", esc(c)));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
}

fn links_html(files: &[String]) -> String {
    files
        .iter()
        .map(|c| format!("<a href=\"{}\">{}</a>", esc(c), esc(c)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Renders the notebook page.
pub fn render_page(p: &Page) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    h.push_str(&format!("<title>{}</title>\n", esc(&p.title)));
    h.push_str(&format!("<style>{STYLE}</style>\n</head>\n<body>\n"));
    h.push_str(&format!(
        "<h1>{}</h1>\n<p>{}</p>\n",
        esc(&p.title),
        esc(&p.intro)
    ));
    for l in &p.links {
        h.push_str(&format!(
            "<p class=\"link\"><a href=\"{}\">{}</a>{}</p>\n",
            esc(&l.href),
            esc(&l.text),
            if l.note.is_empty() {
                String::new()
            } else {
                format!(": {}", esc(&l.note))
            }
        ));
    }
    if !p.run.is_empty() {
        h.push_str("<table class=\"run\">\n<tr><th colspan=\"2\">This run</th></tr>\n");
        for (k, v) in &p.run {
            h.push_str(&format!(
                "<tr><td>{}</td><td class=\"text\">{}</td></tr>\n",
                esc(k),
                esc(v)
            ));
        }
        h.push_str("</table>\n");
    }
    // Contents.
    h.push_str("<nav>\n<h2>Contents</h2>\n<ul>\n");
    if !p.claims.rows.is_empty() {
        h.push_str(
            "<li><a href=\"#claims\">The paper's claims against the measurements</a></li>\n",
        );
    }
    for s in &p.sections {
        h.push_str(&format!(
            "<li><a href=\"#{}\">{}</a></li>\n",
            esc(&s.id),
            esc(&s.title)
        ));
    }
    for e in &p.entries {
        h.push_str(&format!(
            "<li><a href=\"#{}\">{}</a></li>\n",
            esc(&anchor(&e.image)),
            esc(&e.title)
        ));
    }
    h.push_str("</ul>\n</nav>\n");
    if !p.claims.rows.is_empty() {
        h.push_str(
            "<section id=\"claims\">\n<h2>The paper's claims against wavrad's measurements</h2>\n<table>\n",
        );
        h.push_str("<tr><th>claim</th><th>paper</th><th>wavrad measured (this run)</th><th>holds</th></tr>\n");
        for (c, paper, m, ok) in &p.claims.rows {
            let (cls, word) = match ok {
                Some(true) => ("yes", "yes"),
                Some(false) => ("no", "no"),
                None => ("", "—"),
            };
            h.push_str(&format!(
                "<tr><td>{}</td><td class=\"text\">{}</td><td class=\"text\">{}</td><td class=\"{cls}\">{word}</td></tr>\n",
                esc(c),
                esc(paper),
                esc(m)
            ));
        }
        h.push_str("</table>\n</section>\n");
    }
    for s in &p.sections {
        h.push_str(&format!(
            "<section id=\"{}\">\n<h2>{}</h2>\n",
            esc(&s.id),
            esc(&s.title)
        ));
        if !s.note.is_empty() {
            h.push_str(&format!("<p>{}</p>\n", esc(&s.note)));
        }
        table_html(&mut h, &s.header, &s.rows);
        if !s.csv.is_empty() {
            h.push_str(&format!("<p><b>Data:</b> {}</p>\n", links_html(&s.csv)));
        }
        h.push_str("</section>\n");
    }
    h.push_str("<h2 id=\"figures\">Figures</h2>\n");
    for e in &p.entries {
        h.push_str(&format!(
            "<section id=\"{}\">\n<h3>{}</h3>\n<img src=\"{}\" alt=\"{}\">\n",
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
        if !e.csv.is_empty() {
            h.push_str(&format!("<p><b>Data:</b> {}</p>\n", links_html(&e.csv)));
        }
        h.push_str(&format!(
            "<p class=\"cmd\"><b>Regenerate alone:</b> <code>{}</code></p>\n</section>\n",
            esc(&e.command)
        ));
    }
    h.push_str("</body>\n</html>\n");
    h
}

/// Renders a page of claims, (caption, header, rows) tables and entries.
pub fn render(
    title: &str,
    intro: &str,
    claims: &ClaimTable,
    tables: &[Table],
    entries: &[Entry],
) -> String {
    render_page(&Page {
        title: title.into(),
        intro: intro.into(),
        run: Vec::new(),
        claims: claims.clone(),
        sections: tables
            .iter()
            .enumerate()
            .map(|(i, (caption, header, rows))| Section {
                id: format!("table{}", i + 1),
                title: caption.clone(),
                header: header.clone(),
                rows: rows.clone(),
                ..Section::default()
            })
            .collect(),
        entries: entries.to_vec(),
        links: Vec::new(),
    })
}

/// The element id of a figure: its image's file stem.
pub fn anchor(image: &str) -> String {
    Path::new(image)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// `README.md` of the output directory: what made it, and every file in it
/// (`files`, sorted) with what it holds, from the page's entries and sections.
pub fn render_readme(p: &Page, files: &[String]) -> String {
    let mut what: std::collections::BTreeMap<&str, String> = Default::default();
    for e in &p.entries {
        what.insert(e.image.as_str(), e.title.clone());
        for c in &e.csv {
            what.entry(c.as_str())
                .or_insert_with(|| format!("the numbers of “{}”", e.title));
        }
    }
    for s in &p.sections {
        for c in &s.csv {
            what.entry(c.as_str())
                .or_insert_with(|| format!("the table “{}”", s.title));
        }
    }
    let mut out = String::from(
        "# notebooks_out\n\nEverything here is written by `cargo run --release -- figures` \
         (and nothing else; this file too): open `index.html` to read it. Every PNG has its \
         numbers in a CSV beside it.\n\n",
    );
    for (k, v) in &p.run {
        if k == "command" || k == "sizes" {
            out.push_str(&format!("- {k}: `{v}`\n"));
        }
    }
    out.push_str("\n| file | what it holds |\n|---|---|\n");
    for f in files {
        let desc = match what.get(f.as_str()) {
            Some(d) => d.clone(),
            None if f == "index.html" => "the notebook page: every figure with the paper's \
                                          claim, the measured numbers and the command"
                .into(),
            None if f == "README.md" => "this list".into(),
            None => "written by an earlier `figures --only` run".into(),
        };
        out.push_str(&format!("| `{f}` | {} |\n", desc.replace('|', "\\|")));
    }
    out
}
