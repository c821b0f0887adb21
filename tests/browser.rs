//! The notebook's `index.html` in a real headless Chromium: every `<img>`
//! loads (complete, naturalWidth > 0), every relative `href`/`src` exists and
//! loads, and every `#anchor` names an element of the page.
//!
//! The notebook is the directory in `WAVRAD_NOTEBOOK` if set, else the
//! committed `notebooks_out/`. A tiny HTTP server on 127.0.0.1 serves it
//! together with a checker page that loads `index.html` in a same-origin
//! iframe and writes its verdict (JSON) into its own DOM; Chromium runs with
//! `--dump-dom` and the test parses the verdict.
//!
//! The explorer (`explorer.html`) is driven the same way: a checker page
//! sets its basis, pair, n and eps slider, reads the displayed count and
//! error and hovers a dot; the server injects a console hook into
//! explorer.html so that errors on its console are reported too.
//!
//! The tests are `#[ignore]`d: they need chromium, and a test that passes
//! without it would say nothing. `.ci/run` runs them explicitly
//! (`cargo test --release --test browser -- --ignored`) when chromium is
//! installed, and prints `SKIPPED: browser tests (chromium not available)`
//! otherwise. Run with `--ignored` and no chromium, they fail.
//! `WAVRAD_CHROMIUM` names another binary.

mod browser_support;

use std::path::Path;

use browser_support::*;

#[test]
#[ignore = "needs chromium: run with --ignored (.ci/run does)"]
fn notebook_page_loads_in_chromium() {
    let chromium = chromium_or_fail();
    let dir = notebook_dir();
    assert!(
        dir.join("index.html").is_file(),
        "{} has no index.html (set WAVRAD_NOTEBOOK or run `wavrad figures`)",
        dir.display()
    );
    let v = check_in_chromium(&chromium, &dir);
    println!(
        "{}: {} images, {} relative links checked in chromium",
        dir.display(),
        v.images,
        v.links
    );
    if !v.external.is_empty() {
        println!("external links (not fetched): {:?}", v.external);
    }
    assert_eq!(v.index_status, 200, "index.html did not load");
    let html = std::fs::read_to_string(dir.join("index.html")).expect("read index.html");
    let tags = html.matches("<img ").count();
    assert!(tags > 0, "the notebook has no images");
    assert_eq!(v.images, tags, "chromium saw a different number of <img>");
    assert!(
        v.broken_images.is_empty(),
        "images that did not load: {:?}",
        v.broken_images
    );
    assert!(
        v.broken_links.is_empty(),
        "broken links: {:?}",
        v.broken_links
    );
    assert!(
        v.missing_anchors.is_empty(),
        "anchors with no target: {:?}",
        v.missing_anchors
    );
}

#[test]
#[ignore = "needs chromium: run with --ignored (.ci/run does)"]
fn checker_reports_a_missing_png_and_a_broken_link() {
    let chromium = chromium_or_fail();
    let src = notebook_dir();
    let html = std::fs::read_to_string(src.join("index.html"))
        .unwrap_or_else(|e| panic!("{}/index.html: {e}", src.display()));
    let broken = copy_notebook(&src, "broken");
    // One PNG of an <img> deleted, one linked CSV deleted, one anchor broken.
    let png = attr_values(&html, "src")
        .into_iter()
        .find(|s| s.ends_with(".png"))
        .expect("an <img> with a PNG");
    let csv = attr_values(&html, "href")
        .into_iter()
        .find(|s| s.ends_with(".csv"))
        .expect("a link to a CSV");
    std::fs::remove_file(broken.join(&png)).expect("delete the PNG");
    std::fs::remove_file(broken.join(&csv)).expect("delete the CSV");
    let anchor = attr_values(&html, "href")
        .into_iter()
        .find(|s| s.starts_with('#') && s.len() > 1)
        .expect("an in-page link");
    let bad = html.replacen(
        &format!("href=\"{anchor}\""),
        "href=\"#no-such-section\"",
        1,
    );
    std::fs::write(broken.join("index.html"), bad).expect("write index.html");

    let v = check_in_chromium(&chromium, &broken);
    let _ = std::fs::remove_dir_all(&broken);
    assert_eq!(v.index_status, 200);
    assert_eq!(v.broken_images, vec![png.clone()], "{v:?}");
    let links: Vec<&str> = v.broken_links.iter().map(|l| l.0.as_str()).collect();
    assert!(links.contains(&png.as_str()), "{v:?}");
    assert!(links.contains(&csv.as_str()), "{v:?}");
    assert_eq!(links.len(), 2, "{v:?}");
    assert!(v.broken_links.iter().all(|l| l.1 == 404), "{v:?}");
    assert_eq!(v.missing_anchors, vec!["#no-such-section".to_string()]);
}

/// One row of explorer.csv.
#[derive(Debug, Clone, PartialEq)]
struct ExplorerRow {
    basis: String,
    pair: String,
    n: usize,
    eps: f64,
    count: usize,
    error: f64,
}

fn explorer_csv(dir: &Path) -> Vec<ExplorerRow> {
    let text = std::fs::read_to_string(dir.join("explorer.csv"))
        .unwrap_or_else(|e| panic!("{}/explorer.csv: {e} (run `wavrad figures`)", dir.display()));
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("basis,pair,n,eps,count,relative_error"),
        "explorer.csv header"
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 6, "explorer.csv row {l:?}");
            ExplorerRow {
                basis: f[0].into(),
                pair: f[1].into(),
                n: f[2].parse().expect("n"),
                eps: f[3].parse().expect("eps"),
                count: f[4].parse().expect("count"),
                error: f[5].parse().expect("relative_error"),
            }
        })
        .collect()
}

/// One case the explorer test drives: (basis, pair, n, eps, hover cell).
type Case = (
    &'static str,
    &'static str,
    usize,
    f64,
    Option<(usize, usize)>,
);

/// `|a − b| ≤ rel·|b|`, false for NaN.
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// The cases of the explorer test; n = 32 is in the quick notebook as well
/// as the full one.
fn explorer_cases() -> Vec<Case> {
    vec![
        ("f2", "corner", 32, 1e-3, Some((4, 4))),
        ("haar", "parallel", 32, 5e-5, Some((0, 0))),
        ("m3", "corner", 32, 1e-6, None),
        ("m2", "parallel", 32, 0.2, None),
    ]
}

/// What the explorer showed for the cases, checked against explorer.csv
/// and the tableau computed here; returns every problem found.
fn explorer_problems(chromium: &Path, dir: &Path) -> Vec<String> {
    let rows = explorer_csv(dir);
    let cases = explorer_cases();
    let json = serde_json::Value::Array(
        cases
            .iter()
            .map(|(b, p, n, e, h)| {
                let mut c = serde_json::json!({"basis": b, "pair": p, "n": n, "eps": e});
                if let Some((r, k)) = h {
                    c["hover"] = serde_json::json!([r, k]);
                }
                c
            })
            .collect(),
    );
    let query: String = json
        .to_string()
        .bytes()
        .map(|b| {
            if b.is_ascii_alphanumeric() {
                (b as char).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect();
    let (v, console) = run_checker(
        chromium,
        dir,
        &format!("{EXPLORER_CHECK_PATH}?cases={query}"),
    );
    let mut problems = Vec::new();
    if v["ready"] != serde_json::Value::Bool(true) {
        problems.push("the explorer did not start (window.wavradExplorer missing)".to_string());
    }
    for e in strings(&v, "errors") {
        problems.push(format!("console: {e}"));
    }
    for l in console.iter().filter(|l| l.contains("explorer")) {
        problems.push(format!("chromium console: {l}"));
    }
    let status = v["status"].as_str().unwrap_or("?");
    if !status.is_empty() {
        problems.push(format!("the page says: {status}"));
    }
    let results = v["results"].as_array().cloned().unwrap_or_default();
    if results.len() != cases.len() {
        problems.push(format!(
            "{} results for {} cases",
            results.len(),
            cases.len()
        ));
    }
    let room = wavrad::flatland::Scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("flatland_scenes/room.json"),
    )
    .expect("room.json");
    let parallel = wavrad::flatland::Scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("flatland_scenes/parallel.json"),
    )
    .expect("parallel.json");
    for ((b, p, n, e, hover), r) in cases.iter().zip(&results) {
        let what = format!("{b} {p} n={n} eps={e}");
        if let Some(problem) = r["problem"].as_str() {
            problems.push(format!("{what}: {problem}"));
            continue;
        }
        let Some(row) = rows
            .iter()
            .find(|x| x.basis == *b && x.pair == *p && x.n == *n && (x.eps - e).abs() <= 1e-12 * e)
        else {
            problems.push(format!("{what}: no row in explorer.csv"));
            continue;
        };
        let shown = r["count"].as_str().unwrap_or("");
        if shown != row.count.to_string() {
            problems.push(format!(
                "{what}: shows count {shown:?}, explorer.csv has {}",
                row.count
            ));
        }
        let err: f64 = r["error"]
            .as_str()
            .unwrap_or("")
            .parse()
            .unwrap_or(f64::NAN);
        if !close(err, row.error, 5e-4) {
            problems.push(format!(
                "{what}: shows error {err}, explorer.csv has {}",
                row.error
            ));
        }
        if let Some((hr, hc)) = hover {
            // The tableau entry, computed here, and its level and kind.
            let basis = wavrad::basis::Basis::from_name(b).expect("basis");
            let (scene, recv, src) = if *p == "corner" {
                let bottom = room.index_of("bottom").or_else(|| room.index_of("floor"));
                (
                    &room,
                    bottom.expect("bottom"),
                    room.index_of("right").expect("right"),
                )
            } else {
                (&parallel, 0, 1)
            };
            let pm = wavrad::study::sparsity::pair_matrices(
                scene,
                &basis,
                recv,
                src,
                *n,
                &wavrad::flatland::Visibility::default(),
            );
            let value = pm.wavelet[[*hr, *hc]];
            let m = basis.m();
            let level_of = |i: usize| if i < m { 0 } else { (i / m).ilog2() };
            let level = level_of(*hr).max(level_of(*hc));
            let kind = |i: usize| {
                if i >= m << level && i >= m {
                    'ψ'
                } else {
                    'φ'
                }
            };
            let text = r["hover"].as_str().unwrap_or("").to_string();
            let want = format!("level {level} · {}{}", kind(*hr), kind(*hc));
            if !text.contains(&want) {
                problems.push(format!(
                    "{what}: hover over ({hr}, {hc}) says {text:?}, not {want:?}"
                ));
            }
            let shown: f64 = text
                .split("value = ")
                .nth(1)
                .and_then(|t| t.split_whitespace().next())
                .and_then(|t| t.parse().ok())
                .unwrap_or(f64::NAN);
            if !close(shown, value, 1e-3) {
                problems.push(format!(
                    "{what}: hover value {shown}, the tableau has {value}"
                ));
            }
        }
    }
    problems
}

#[test]
#[ignore = "needs chromium: run with --ignored (.ci/run does)"]
fn explorer_shows_the_csv_counts_in_chromium() {
    let chromium = chromium_or_fail();
    let dir = notebook_dir();
    assert!(
        dir.join("explorer.html").is_file(),
        "{} has no explorer.html (run `wavrad figures`)",
        dir.display()
    );
    let html = std::fs::read_to_string(dir.join("index.html")).expect("index.html");
    assert!(
        attr_values(&html, "href")
            .iter()
            .any(|h| h == "explorer.html"),
        "index.html does not link explorer.html"
    );
    let problems = explorer_problems(&chromium, &dir);
    assert!(problems.is_empty(), "explorer: {problems:#?}");
    for (b, p, n, e, _) in explorer_cases() {
        let row = explorer_csv(&dir)
            .into_iter()
            .find(|r| r.basis == b && r.pair == p && r.n == n && (r.eps - e).abs() <= 1e-12 * e)
            .expect("row");
        println!(
            "  {b} {p} n={n} eps={e}: count {} and error {:.3e} shown",
            row.count, row.error
        );
    }
    println!(
        "{}: explorer.html showed the counts and errors of explorer.csv for {} cases, no console errors",
        dir.display(),
        explorer_cases().len()
    );
}

#[test]
#[ignore = "needs chromium: run with --ignored (.ci/run does)"]
fn explorer_check_fails_with_a_broken_data_file() {
    let chromium = chromium_or_fail();
    let src = notebook_dir();
    let data = std::fs::read_to_string(src.join("explorer_data.js"))
        .unwrap_or_else(|e| panic!("{}/explorer_data.js: {e}", src.display()));

    // 1. Truncated: a syntax error, no data; the console shows it.
    let cut = copy_notebook(&src, "explorer_cut");
    std::fs::write(cut.join("explorer_data.js"), &data[..data.len() / 2]).expect("write");
    let p = explorer_problems(&chromium, &cut);
    let _ = std::fs::remove_dir_all(&cut);
    println!("truncated explorer_data.js: the check reports {p:#?}");
    assert!(
        p.iter().any(|x| x.starts_with("console: ")),
        "no console error for a truncated data file: {p:#?}"
    );
    assert!(
        p.iter().any(|x| x.starts_with("f2 corner n=32")),
        "the f2 corner case should fail too: {p:#?}"
    );

    // 2. Valid JavaScript whose survivors disagree with explorer.csv: every
    // coefficient of f2 corner 32 kept at every step, and its counts made
    // to agree, so that the page itself sees nothing wrong.
    let (head, body) = data
        .split_once("window.WAVRAD_EXPLORER = ")
        .expect("the data file sets window.WAVRAD_EXPLORER");
    let mut v: serde_json::Value =
        serde_json::from_str(body.trim_end().trim_end_matches(';')).expect("data JSON");
    let steps = v["eps"].as_array().expect("eps").len();
    let ds = v["datasets"]
        .as_array_mut()
        .expect("datasets")
        .iter_mut()
        .find(|d| d["basis"] == "f2" && d["pair"] == "corner" && d["n"] == 32)
        .expect("f2 corner 32 in the data");
    let size = ds["size"].as_u64().expect("size") as usize;
    let all = char::from(b'0' + steps as u8)
        .to_string()
        .repeat(size * size);
    ds["keep"] = serde_json::Value::String(all);
    ds["count"] = serde_json::json!(vec![size * size; steps]);
    let lied = copy_notebook(&src, "explorer_lie");
    std::fs::write(
        lied.join("explorer_data.js"),
        format!("{head}window.WAVRAD_EXPLORER = {v};\n"),
    )
    .expect("write");
    let p = explorer_problems(&chromium, &lied);
    let _ = std::fs::remove_dir_all(&lied);
    println!("explorer_data.js disagreeing with explorer.csv: the check reports {p:#?}");
    assert!(
        p.iter().all(|x| !x.starts_with("console")),
        "the page should not notice: {p:#?}"
    );
    let bad: Vec<&String> = p.iter().filter(|x| x.contains("shows count")).collect();
    assert_eq!(bad.len(), 1, "exactly the f2 corner case fails: {p:#?}");
    assert!(bad[0].starts_with("f2 corner n=32"), "{p:#?}");
}
