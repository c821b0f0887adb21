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

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The checker page, served at [`CHECK_PATH`] beside the notebook's files.
const CHECK_PAGE: &str = r#"<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>notebook check</title></head>
<body>
<pre id="verdict">pending</pre>
<iframe id="page" src="index.html" style="width:1100px;height:900px"></iframe>
<script>
// Only printable ASCII in the verdict, so that --dump-dom escapes nothing.
function ascii(s) {
  return s.replace(/[^\x20-\x7e]|[<>&]/g,
    c => '\\u' + c.charCodeAt(0).toString(16).padStart(4, '0'));
}
async function check() {
  const r = { index_status: 0, images: 0, links: 0, broken_images: [],
              broken_links: [], missing_anchors: [], external: [] };
  try {
    const res = await fetch('index.html', { cache: 'no-store' });
    r.index_status = res.status;
  } catch (e) { r.index_status = -1; }
  const doc = document.getElementById('page').contentDocument;
  const imgs = Array.from(doc.images);
  await Promise.all(imgs.map(img => img.complete ? null : new Promise(ok => {
    img.addEventListener('load', ok); img.addEventListener('error', ok); })));
  for (const img of imgs) {
    r.images++;
    if (!(img.complete && img.naturalWidth > 0)) r.broken_images.push(img.getAttribute('src'));
  }
  const seen = new Set();
  for (const el of doc.querySelectorAll('[href],[src]')) {
    for (const attr of ['href', 'src']) {
      const v = el.getAttribute(attr);
      if (v === null) continue;
      if (v.startsWith('#')) {
        const id = decodeURIComponent(v.slice(1));
        if (id !== '' && !doc.getElementById(id)) r.missing_anchors.push(v);
        continue;
      }
      if (/^[a-zA-Z][a-zA-Z0-9+.-]*:/.test(v) || v.startsWith('//')) { r.external.push(v); continue; }
      const url = new URL(v, doc.baseURI);
      url.hash = '';
      if (seen.has(url.href)) continue;
      seen.add(url.href);
      r.links++;
      try {
        const res = await fetch(url.href, { cache: 'no-store' });
        await res.arrayBuffer();
        if (!res.ok) r.broken_links.push({ link: v, status: res.status });
      } catch (e) { r.broken_links.push({ link: v, status: -1, error: String(e) }); }
    }
  }
  return r;
}
window.addEventListener('load', () => {
  check().then(r => r, e => ({ error: String(e) })).then(r => {
    document.getElementById('verdict').textContent = 'VERDICT' + ascii(JSON.stringify(r)) + 'ENDVERDICT';
  });
});
</script>
</body></html>
"#;

const CHECK_PATH: &str = "/__wavrad_check.html";

/// The explorer's checker page: loads `explorer.html?instrument` in a
/// same-origin iframe, runs the cases of its `cases` query parameter (JSON:
/// basis, pair, n, eps, optional hover [row, col]) through the page's own
/// controls, and writes what the page showed as its verdict.
const EXPLORER_CHECK_PAGE: &str = r#"<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>explorer check</title></head>
<body>
<pre id="verdict">pending</pre>
<iframe id="page" src="explorer.html?instrument=1" style="width:1200px;height:1100px"></iframe>
<script>
function ascii(s) {
  return s.replace(/[^\x20-\x7e]|[<>&]/g,
    c => '\\u' + c.charCodeAt(0).toString(16).padStart(4, '0'));
}
async function check() {
  const cases = JSON.parse(new URLSearchParams(location.search).get('cases') || '[]');
  const frame = document.getElementById('page');
  const w = frame.contentWindow, d = frame.contentDocument;
  const r = { ready: !!w.wavradExplorer, results: [] };
  for (const c of cases) {
    const out = { basis: c.basis, pair: c.pair, n: c.n, eps: c.eps };
    const set = (id, v) => {
      const el = d.getElementById(id);
      if (!el) { out.problem = 'no #' + id; return false; }
      el.value = String(v);
      if (el.value !== String(v)) { out.problem = 'no option ' + id + ' = ' + v; return false; }
      el.dispatchEvent(new w.Event('change'));
      return true;
    };
    if (set('basis', c.basis) && set('pair', c.pair) && set('n', c.n)) {
      const slider = d.getElementById('eps');
      const eps = (slider && slider.dataset.eps ? slider.dataset.eps.split(',') : []).map(Number);
      const k = eps.findIndex(e => Math.abs(e - c.eps) <= 1e-9 * c.eps);
      out.step = k;
      if (k < 0) {
        out.problem = 'no slider step for eps ' + c.eps;
      } else {
        slider.value = String(k);
        slider.dispatchEvent(new w.Event('input'));
        out.count = d.getElementById('count').textContent;
        out.error = d.getElementById('error').textContent;
        out.eps_shown = d.getElementById('eps-value').textContent;
        if (c.hover && w.wavradExplorer) {
          const p = w.wavradExplorer.cellCenter(c.hover[0], c.hover[1]);
          d.getElementById('matrix').dispatchEvent(new w.MouseEvent('mousemove',
            { clientX: p.x, clientY: p.y, bubbles: true }));
          out.hover = d.getElementById('hover').textContent;
        }
      }
    }
    r.results.push(out);
  }
  r.errors = w.__wavradErrors ? w.__wavradErrors.slice() : ['explorer.html was not instrumented'];
  const st = d.getElementById('status');
  r.status = st ? st.textContent : '(no #status)';
  return r;
}
window.addEventListener('load', () => {
  check().then(r => r, e => ({ error: String(e) })).then(r => {
    document.getElementById('verdict').textContent = 'VERDICT' + ascii(JSON.stringify(r)) + 'ENDVERDICT';
  });
});
</script>
</body></html>
"#;

const EXPLORER_CHECK_PATH: &str = "/__wavrad_explorer_check.html";

/// Injected at the top of `<head>` of explorer.html when it is asked for
/// with `?instrument`: records console.error/console.warn calls, uncaught
/// errors, failed loads and unhandled rejections in `window.__wavradErrors`.
const CONSOLE_HOOK: &str = r#"<script>
window.__wavradErrors = [];
(function () {
  var push = function (k, m) { window.__wavradErrors.push(k + ': ' + m); };
  ['error', 'warn'].forEach(function (level) {
    var orig = console[level];
    console[level] = function () {
      push('console.' + level, Array.prototype.map.call(arguments, String).join(' '));
      return orig.apply(console, arguments);
    };
  });
  window.addEventListener('error', function (e) {
    var t = e.target;
    if (t && t !== window && (t.src || t.href)) push('failed to load', t.src || t.href);
    else push('uncaught', (e.message || String(e)) + ' at ' + (e.filename || '?') + ':' + (e.lineno || 0));
  }, true);
  window.addEventListener('unhandledrejection', function (e) { push('unhandled rejection', String(e.reason)); });
})();
</script>
"#;

/// One Chromium at a time: the two tests would otherwise share 2 cores.
static CHROMIUM: Mutex<()> = Mutex::new(());

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("WAVRAD_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    for p in ["/usr/bin/chromium", "/usr/bin/chromium-browser"] {
        if Path::new(p).exists() {
            return Some(PathBuf::from(p));
        }
    }
    None
}

fn notebook_dir() -> PathBuf {
    match std::env::var_os("WAVRAD_NOTEBOOK") {
        Some(d) => {
            let d = PathBuf::from(d);
            if d.is_absolute() {
                d
            } else {
                Path::new(env!("CARGO_MANIFEST_DIR")).join(d)
            }
        }
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("notebooks_out"),
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wavrad_browser_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// A static file server for `root` on 127.0.0.1, plus the checker page.
struct Server {
    port: u16,
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl Server {
    fn start(root: &Path) -> Server {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind 127.0.0.1");
        let port = listener.local_addr().expect("local addr").port();
        let stop = Arc::new(AtomicBool::new(false));
        let (root, flag) = (root.to_path_buf(), stop.clone());
        let handle = std::thread::spawn(move || {
            for stream in listener.incoming() {
                if flag.load(Ordering::SeqCst) {
                    break;
                }
                if let Ok(s) = stream {
                    let root = root.clone();
                    std::thread::spawn(move || {
                        let _ = serve(s, &root);
                    });
                }
            }
        });
        Server {
            port,
            stop,
            handle: Some(handle),
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        let _ = TcpStream::connect(("127.0.0.1", self.port));
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("png") => "image/png",
        Some("csv") => "text/csv; charset=utf-8",
        Some("json") => "application/json",
        Some("js") => "text/javascript; charset=utf-8",
        Some("md") | Some("txt") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

fn serve(stream: TcpStream, root: &Path) -> std::io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(30)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request = String::new();
    reader.read_line(&mut request)?;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line)? == 0 || line == "\r\n" || line == "\n" {
            break;
        }
    }
    let mut parts = request.split_whitespace();
    let method = parts.next().unwrap_or("");
    let target = parts.next().unwrap_or("/");
    let path = target.split(['?', '#']).next().unwrap_or("/");
    let query = target.split_once('?').map_or("", |(_, q)| q);
    let body: Option<(Vec<u8>, &str)> = if path == CHECK_PATH {
        Some((CHECK_PAGE.as_bytes().to_vec(), "text/html; charset=utf-8"))
    } else if path == EXPLORER_CHECK_PATH {
        Some((
            EXPLORER_CHECK_PAGE.as_bytes().to_vec(),
            "text/html; charset=utf-8",
        ))
    } else if path == "/explorer.html" && query.contains("instrument") {
        std::fs::read_to_string(root.join("explorer.html"))
            .ok()
            .map(|html| {
                let hooked = match html.find("<head>") {
                    Some(i) => format!("{}{CONSOLE_HOOK}{}", &html[..i + 6], &html[i + 6..]),
                    None => format!("{CONSOLE_HOOK}{html}"),
                };
                (hooked.into_bytes(), "text/html; charset=utf-8")
            })
    } else {
        percent_decode(path.trim_start_matches('/')).and_then(|rel| {
            let rel = Path::new(&rel);
            let safe = rel
                .components()
                .all(|c| matches!(c, std::path::Component::Normal(_)));
            let file = root.join(rel);
            (safe && file.is_file())
                .then(|| std::fs::read(&file).ok().map(|b| (b, content_type(&file))))
                .flatten()
        })
    };
    let mut s = stream;
    match body {
        Some((b, ct)) => {
            write!(
                s,
                "HTTP/1.1 200 OK\r\nContent-Type: {ct}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
                b.len()
            )?;
            if method != "HEAD" {
                s.write_all(&b)?;
            }
        }
        None => {
            let msg = b"not found";
            write!(
                s,
                "HTTP/1.1 404 Not Found\r\nContent-Type: text/plain\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                msg.len()
            )?;
            if method != "HEAD" {
                s.write_all(msg)?;
            }
        }
    }
    s.flush()
}

/// What the checker page found.
#[derive(Debug)]
struct Verdict {
    index_status: i64,
    images: usize,
    links: usize,
    broken_images: Vec<String>,
    /// (link as written, HTTP status or -1)
    broken_links: Vec<(String, i64)>,
    missing_anchors: Vec<String>,
    external: Vec<String>,
}

fn strings(v: &serde_json::Value, key: &str) -> Vec<String> {
    v[key]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|x| x.as_str().unwrap_or_default().to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// Loads `page` (a path with its query) from a server of `dir` in headless
/// Chromium with `--dump-dom`; returns the checker's verdict (JSON) and the
/// console lines Chromium logged on stderr.
fn run_checker(chromium: &Path, dir: &Path, page: &str) -> (serde_json::Value, Vec<String>) {
    let _one = CHROMIUM.lock().unwrap_or_else(|e| e.into_inner());
    let server = Server::start(dir);
    let profile = scratch(&format!("profile_{}", server.port));
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--virtual-time-budget=20000")
        .arg("--dump-dom")
        .arg(format!("http://127.0.0.1:{}{page}", server.port))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    // Read both pipes in threads so that neither fills up.
    let mut out_pipe = child.stdout.take().expect("stdout");
    let mut err_pipe = child.stderr.take().expect("stderr");
    let out_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out_pipe.read_to_string(&mut s);
        s
    });
    let err_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err_pipe.read_to_string(&mut s);
        s
    });
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        if let Some(st) = child.try_wait().expect("wait for chromium") {
            break Some(st);
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let dom = out_thread.join().unwrap_or_default();
    let err = err_thread.join().unwrap_or_default();
    drop(server);
    let _ = std::fs::remove_dir_all(&profile);
    let tail: String = err
        .lines()
        .rev()
        .take(15)
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect::<Vec<_>>()
        .join("\n");
    let Some(status) = status else {
        panic!("chromium did not finish within 120 s; stderr ends:\n{tail}");
    };
    let json = dom
        .split_once("VERDICT")
        .and_then(|(_, rest)| rest.split_once("ENDVERDICT"))
        .map(|(j, _)| j)
        .unwrap_or_else(|| {
            panic!(
                "no verdict in chromium's DOM (exit {status}); DOM starts:\n{}\nstderr ends:\n{tail}",
                dom.chars().take(2000).collect::<String>()
            )
        });
    let v: serde_json::Value =
        serde_json::from_str(json).unwrap_or_else(|e| panic!("verdict {json:?}: {e}"));
    assert!(v.get("error").is_none(), "checker page failed: {v}");
    let console = err
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    (v, console)
}

/// Runs the notebook checker against `dir` in headless Chromium.
fn check_in_chromium(chromium: &Path, dir: &Path) -> Verdict {
    let (v, _) = run_checker(chromium, dir, CHECK_PATH);
    Verdict {
        index_status: v["index_status"].as_i64().unwrap_or(0),
        images: v["images"].as_u64().unwrap_or(0) as usize,
        links: v["links"].as_u64().unwrap_or(0) as usize,
        broken_images: strings(&v, "broken_images"),
        broken_links: v["broken_links"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|x| {
                        (
                            x["link"].as_str().unwrap_or_default().to_string(),
                            x["status"].as_i64().unwrap_or(0),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default(),
        missing_anchors: strings(&v, "missing_anchors"),
        external: strings(&v, "external"),
    }
}

/// The chromium binary; a test run without it fails (these tests are
/// `#[ignore]`d, and `.ci/run` runs them only where chromium is installed).
fn chromium_or_fail() -> PathBuf {
    chromium().unwrap_or_else(|| {
        panic!(
            "chromium not found (/usr/bin/chromium, /usr/bin/chromium-browser, or WAVRAD_CHROMIUM): \
             install it to run the browser tests; .ci/run prints SKIPPED instead of running them"
        )
    })
}

/// A copy of the notebook's files in a fresh scratch directory.
fn copy_notebook(src: &Path, name: &str) -> PathBuf {
    let dir = scratch(name);
    for e in std::fs::read_dir(src).expect("read notebook dir") {
        let e = e.expect("dir entry");
        if e.file_type().map(|t| t.is_file()).unwrap_or(false) {
            std::fs::copy(e.path(), dir.join(e.file_name())).expect("copy");
        }
    }
    dir
}

/// `src` values of the `<img>` tags and `href` values of the links in `html`.
fn attr_values(html: &str, attr: &str) -> Vec<String> {
    let key = format!("{attr}=\"");
    html.match_indices(&key)
        .filter_map(|(i, _)| {
            let rest = &html[i + key.len()..];
            rest.find('"').map(|e| rest[..e].to_string())
        })
        .collect()
}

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

/// The cases the explorer test drives: (basis, pair, n, eps, hover cell).
/// n = 32 is in the quick notebook as well as the full one.
fn explorer_cases() -> Vec<(&'static str, &'static str, usize, f64, Option<(usize, usize)>)> {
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
        problems.push(format!("{} results for {} cases", results.len(), cases.len()));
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
            problems.push(format!("{what}: shows count {shown:?}, explorer.csv has {}", row.count));
        }
        let err: f64 = r["error"].as_str().unwrap_or("").parse().unwrap_or(f64::NAN);
        if !((err - row.error).abs() <= 5e-4 * row.error.abs() + 1e-300) {
            problems.push(format!("{what}: shows error {err}, explorer.csv has {}", row.error));
        }
        if let Some((hr, hc)) = hover {
            // The tableau entry, computed here, and its level and kind.
            let basis = wavrad::basis::Basis::from_name(b).expect("basis");
            let (scene, recv, src) = if *p == "corner" {
                let bottom = room.index_of("bottom").or_else(|| room.index_of("floor"));
                (&room, bottom.expect("bottom"), room.index_of("right").expect("right"))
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
            let kind = |i: usize| if i >= m << level && i >= m { 'ψ' } else { 'φ' };
            let text = r["hover"].as_str().unwrap_or("").to_string();
            let want = format!("level {level} · {}{}", kind(*hr), kind(*hc));
            if !text.contains(&want) {
                problems.push(format!("{what}: hover over ({hr}, {hc}) says {text:?}, not {want:?}"));
            }
            let shown: f64 = text
                .split("value = ")
                .nth(1)
                .and_then(|t| t.split_whitespace().next())
                .and_then(|t| t.parse().ok())
                .unwrap_or(f64::NAN);
            if !((shown - value).abs() <= 1e-3 * value.abs()) {
                problems.push(format!("{what}: hover value {shown}, the tableau has {value}"));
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
        attr_values(&html, "href").iter().any(|h| h == "explorer.html"),
        "index.html does not link explorer.html"
    );
    let problems = explorer_problems(&chromium, &dir);
    assert!(problems.is_empty(), "explorer: {problems:#?}");
    for (b, p, n, e, _) in explorer_cases() {
        let row = explorer_csv(&dir)
            .into_iter()
            .find(|r| r.basis == b && r.pair == p && r.n == n && (r.eps - e).abs() <= 1e-12 * e)
            .expect("row");
        println!("  {b} {p} n={n} eps={e}: count {} and error {:.3e} shown", row.count, row.error);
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
    let all = char::from(b'0' + steps as u8).to_string().repeat(size * size);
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
