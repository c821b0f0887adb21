//! The harness of tests/browser.rs: a static file server on 127.0.0.1
//! for a notebook directory, the checker pages it serves beside the files
//! (the notebook's links and images; the explorer's controls), the console
//! hook it injects into explorer.html, and headless Chromium with
//! `--dump-dom` to run them.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The checker page, served at [`CHECK_PATH`] beside the notebook's files.
pub const CHECK_PAGE: &str = r#"<!DOCTYPE html>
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

pub const CHECK_PATH: &str = "/__wavrad_check.html";

/// The explorer's checker page: loads `explorer.html?instrument` in a
/// same-origin iframe, runs the cases of its `cases` query parameter (JSON:
/// basis, pair, n, eps, optional hover [row, col]) through the page's own
/// controls, and writes what the page showed as its verdict.
pub const EXPLORER_CHECK_PAGE: &str = r#"<!DOCTYPE html>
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

pub const EXPLORER_CHECK_PATH: &str = "/__wavrad_explorer_check.html";

/// Injected at the top of `<head>` of explorer.html when it is asked for
/// with `?instrument`: records console.error/console.warn calls, uncaught
/// errors, failed loads and unhandled rejections in `window.__wavradErrors`.
pub const CONSOLE_HOOK: &str = r#"<script>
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
pub static CHROMIUM: Mutex<()> = Mutex::new(());

pub fn chromium() -> Option<PathBuf> {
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

pub fn notebook_dir() -> PathBuf {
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

pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wavrad_browser_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// A static file server for `root` on 127.0.0.1, plus the checker page.
pub struct Server {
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

pub fn percent_decode(s: &str) -> Option<String> {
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

pub fn content_type(path: &Path) -> &'static str {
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

pub fn serve(stream: TcpStream, root: &Path) -> std::io::Result<()> {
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
pub struct Verdict {
    pub index_status: i64,
    pub images: usize,
    pub links: usize,
    pub broken_images: Vec<String>,
    /// (link as written, HTTP status or -1)
    pub broken_links: Vec<(String, i64)>,
    pub missing_anchors: Vec<String>,
    pub external: Vec<String>,
}

pub fn strings(v: &serde_json::Value, key: &str) -> Vec<String> {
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
pub fn run_checker(chromium: &Path, dir: &Path, page: &str) -> (serde_json::Value, Vec<String>) {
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
pub fn check_in_chromium(chromium: &Path, dir: &Path) -> Verdict {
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
pub fn chromium_or_fail() -> PathBuf {
    chromium().unwrap_or_else(|| {
        panic!(
            "chromium not found (/usr/bin/chromium, /usr/bin/chromium-browser, or WAVRAD_CHROMIUM): \
             install it to run the browser tests; .ci/run prints SKIPPED instead of running them"
        )
    })
}

/// A copy of the notebook's files in a fresh scratch directory.
pub fn copy_notebook(src: &Path, name: &str) -> PathBuf {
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
pub fn attr_values(html: &str, attr: &str) -> Vec<String> {
    let key = format!("{attr}=\"");
    html.match_indices(&key)
        .filter_map(|(i, _)| {
            let rest = &html[i + key.len()..];
            rest.find('"').map(|e| rest[..e].to_string())
        })
        .collect()
}
