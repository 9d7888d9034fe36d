//! `report.html` in a real browser: headless Chromium (`scripts/test.sh` installs it)
//! opens a design's report, renders every plot, logs no console message, and takes a
//! screenshot.

use fmusyn_tests::{LAG_PI_PROBLEM, fmusyn_ok, lag_fmu};
use std::path::Path;
use std::process::Command;

/// Runs headless Chromium with `args` and the page `url`; its stdout and stderr.
fn chromium(args: &[&str], url: &str) -> (String, String) {
    let profile = tempfile::tempdir().unwrap();
    let o = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--allow-file-access-from-files",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(args)
        .arg(url)
        .output()
        .expect("chromium runs (scripts/test.sh installs it: apt-get install chromium)");
    assert!(
        o.status.success(),
        "chromium: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn url(path: &Path) -> String {
    format!("file://{}", path.display())
}

#[test]
fn the_report_renders_in_chromium_with_every_plot_and_no_console_message() {
    let (dir, _fmu) = lag_fmu(&[]);
    std::fs::write(dir.path().join("pi.toml"), LAG_PI_PROBLEM).unwrap();
    fmusyn_ok(dir.path(), &["design", "pi.toml", "--out", "out", "--quiet"]);
    let report = dir.path().join("out/report.html");
    let html = std::fs::read_to_string(&report).unwrap();
    // Self-contained: no script, no stylesheet or image fetched from anywhere.
    assert!(!html.contains("<script") && !html.contains("<link") && !html.contains(" src="));
    // The page in a frame of a probe page, which reads what the browser made of it.
    let probe = dir.path().join("probe.html");
    std::fs::write(
        &probe,
        format!(
            r#"<!DOCTYPE html><html><body><iframe id="r" src="{}" width="1100" height="4000"></iframe>
<script>
document.getElementById("r").addEventListener("load", () => {{
  const d = document.getElementById("r").contentDocument;
  const svgs = [...d.querySelectorAll("figure svg")];
  const drawn = svgs.filter(s => {{ const b = s.getBoundingClientRect(); return b.width > 300 && b.height > 100; }});
  const images = [...d.images].filter(i => i.complete && i.naturalWidth > 0);
  document.body.setAttribute("data-probe",
    `plots=${{svgs.length}} drawn=${{drawn.length}} images=${{d.images.length}} loaded=${{images.length}} ` +
    `rows=${{d.querySelectorAll("tr").length}} violated=${{d.querySelectorAll("td.bad").length}}`);
}});
</script></body></html>"#,
            url(&report)
        ),
    )
    .unwrap();
    let (dom, _) = chromium(&["--dump-dom"], &url(&probe));
    let probe = dom
        .split("data-probe=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap_or_else(|| panic!("the probe ran: {dom}"));
    let field = |name: &str| -> usize {
        let value = probe
            .split(' ')
            .find_map(|kv| kv.strip_prefix(&format!("{name}=")));
        value
            .unwrap_or_else(|| panic!("{name} in {probe}"))
            .parse()
            .unwrap()
    };
    // The scenario plot and the convergence plot, both drawn; no image left unloaded.
    assert_eq!(field("plots"), 2, "{probe}");
    assert_eq!(field("drawn"), 2, "{probe}");
    assert_eq!(field("images"), field("loaded"), "{probe}");
    // Header rows and one row per constraint and design variable; the PI design is
    // solved, so nothing is coloured as violated.
    assert!(field("rows") >= 6, "{probe}");
    assert_eq!(field("violated"), 0, "{probe}");
    // The report alone: no console message at all, and a screenshot of the whole page.
    let shot = dir.path().join("report.png");
    let (_, log) = chromium(
        &[
            "--hide-scrollbars",
            "--window-size=1100,2400",
            &format!("--screenshot={}", shot.display()),
        ],
        &url(&report),
    );
    let console: Vec<&str> = log.lines().filter(|l| l.contains("CONSOLE")).collect();
    assert!(console.is_empty(), "{console:?}");
    let png = std::fs::read(&shot).unwrap();
    assert!(
        png.starts_with(b"\x89PNG") && png.len() > 20_000,
        "{} bytes",
        png.len()
    );
}
