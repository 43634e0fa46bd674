//! The example reports of docs/examples/*/report.html rendered in a real browser (headless
//! Chromium, Debian's `chromium`): no element may reach past the page's width (wide tables
//! scroll inside their own box, which is allowed), and every SVG must render (an inline
//! `<svg>` laid out with a size and drawn content; an `<img>` of an SVG loaded with a size).
//! At two widths: 1200 px (the screenshots in docs/screenshots/) and 800 px.
//!
//! The check is a script appended to a copy of each report; Chromium runs it and prints the
//! DOM (`--dump-dom`), from which the test reads the script's findings. A control page with a
//! too-wide element and a missing SVG shows that the check finds both. Without chromium on
//! PATH (build.rs sets `cfg(chromium)`), the tests are ignored.

use std::path::{Path, PathBuf};
use std::process::Command;

const CHECK: &str = r#"<script>
(function () {
  var w = document.documentElement.clientWidth;
  var overflow = [];
  document.querySelectorAll('body *').forEach(function (e) {
    var inScroll = e.parentElement && e.parentElement.closest('.scroll');
    var inSvg = e.parentElement && e.parentElement.closest('svg');
    if (inScroll || inSvg || e.tagName === 'SCRIPT') return;
    var r = e.getBoundingClientRect();
    // Name the outermost element that overflows, not each of its descendants.
    var up = e.parentElement;
    if (up && up !== document.body && up.getBoundingClientRect().right > w + 1) return;
    if (r.right > w + 1) overflow.push(e.tagName.toLowerCase() + (e.className ? '.' + e.className : '') + ' ends at ' + Math.round(r.right) + ' px');
  });
  var bad = [];
  document.querySelectorAll('svg').forEach(function (s, k) {
    var r = s.getBoundingClientRect();
    var drawn = s.querySelectorAll('path,polyline,line,circle,rect,text').length;
    if (r.width < 100 || r.height < 50 || drawn < 5) bad.push('svg ' + k + ': ' + Math.round(r.width) + 'x' + Math.round(r.height) + ', ' + drawn + ' shapes');
  });
  document.querySelectorAll('img').forEach(function (i) {
    if (!i.complete || i.naturalWidth === 0) bad.push('img ' + i.getAttribute('src') + ' did not load');
  });
  var pre = document.createElement('pre');
  pre.id = 'bridge-check';
  pre.textContent = JSON.stringify({width: w, scroll_width: document.documentElement.scrollWidth,
    overflow: overflow, svgs: document.querySelectorAll('svg').length, bad_svgs: bad});
  document.body.appendChild(pre);
})();
</script>"#;

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/examples");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path().join("report.html"))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}

/// What the check script found in `html` (a page with its files in `files_from`) at `width`.
fn render(html: &str, files_from: Option<&Path>, width: u32) -> serde_json::Value {
    let tmp = tempfile::tempdir().unwrap();
    if let Some(d) = files_from {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "svg") {
                std::fs::copy(&p, tmp.path().join(p.file_name().unwrap())).unwrap();
            }
        }
    }
    let page = tmp.path().join("page.html");
    let with_check = match html.rfind("</body>") {
        Some(k) => format!("{}{CHECK}{}", &html[..k], &html[k..]),
        None => format!("{html}{CHECK}"),
    };
    std::fs::write(&page, with_check).unwrap();
    let out = Command::new("timeout")
        .arg("60")
        .arg("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--virtual-time-budget=2000",
        ])
        .arg(format!(
            "--user-data-dir={}",
            tmp.path().join("profile").display()
        ))
        .arg(format!("--window-size={width},900"))
        .arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&out.stdout);
    let start = dom
        .find("<pre id=\"bridge-check\">")
        .unwrap_or_else(|| panic!("no check output: {}", String::from_utf8_lossy(&out.stderr)))
        + "<pre id=\"bridge-check\">".len();
    let end = start + dom[start..].find("</pre>").unwrap();
    let text = dom[start..end]
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

#[test]
#[cfg_attr(
    not(chromium),
    ignore = "chromium is not on PATH (apt-get install chromium)"
)]
fn the_check_finds_a_too_wide_element_and_a_missing_svg() {
    let html = "<!DOCTYPE html><html><body><div style=\"width:3000px\">wide</div>\
                <img src=\"missing.svg\"></body></html>";
    let r = render(html, None, 800);
    assert_eq!(r["overflow"].as_array().unwrap().len(), 1, "{r}");
    let bad = r["bad_svgs"].as_array().unwrap();
    assert!(
        bad.iter()
            .any(|b| b.as_str().unwrap().contains("missing.svg")),
        "{r}"
    );
}

#[test]
#[cfg_attr(
    not(chromium),
    ignore = "chromium is not on PATH (apt-get install chromium)"
)]
fn every_example_report_fits_the_page_and_its_svgs_render() {
    let reports = examples();
    assert!(reports.len() >= 5, "{reports:?}");
    let mut problems = Vec::new();
    for p in &reports {
        let html = std::fs::read_to_string(p).unwrap();
        for width in [1200, 800] {
            let r = render(&html, p.parent(), width);
            let name = p.parent().unwrap().file_name().unwrap().to_string_lossy();
            if !r["overflow"].as_array().unwrap().is_empty()
                || !r["bad_svgs"].as_array().unwrap().is_empty()
                || r["scroll_width"].as_f64() > r["width"].as_f64()
            {
                problems.push(format!("{name} at {width} px: {r}"));
            }
            assert!(r["svgs"].as_u64().unwrap() >= 1, "{name}: no plot");
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
