//! Headless Chromium (Debian's; `scripts/test.sh` installs it) for the report's browser tests:
//! screenshots decoded to pixels, and the DOM after a page's scripts ran, with the console log.
//! MODEL_TOOL_NO_BROWSER=1 skips these checks on purpose.

use std::path::{Path, PathBuf};
use std::process::Command;

const CHROMIUM: &str = "/usr/bin/chromium";

/// Chromium's path, or None when it is missing and MODEL_TOOL_NO_BROWSER=1 says to skip.
pub fn chromium() -> Option<PathBuf> {
    let path = Path::new(CHROMIUM);
    if path.exists() {
        return Some(path.to_path_buf());
    }
    if std::env::var("MODEL_TOOL_NO_BROWSER").as_deref() == Ok("1") {
        eprintln!("browser check skipped (MODEL_TOOL_NO_BROWSER=1)");
        return None;
    }
    panic!(
        "Chromium is needed for this test: `bash scripts/test.sh` installs it, or set MODEL_TOOL_NO_BROWSER=1 to skip"
    );
}

/// An RGBA image.
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<u8>,
}

impl Image {
    pub fn at(&self, x: usize, y: usize) -> [u8; 3] {
        let k = 4 * (y * self.width + x);
        [self.rgba[k], self.rgba[k + 1], self.rgba[k + 2]]
    }
}

/// Runs Chromium headless on `url` with `extra` arguments and a fresh profile of its own; its
/// stdout, and its log (stderr), which must hold no page error or console message.
fn run(chromium: &Path, url: &str, extra: &[String]) -> (String, String) {
    static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let run = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let profile =
        std::env::temp_dir().join(format!("model-tool-chromium-{}-{run}", std::process::id()));
    let _ = std::fs::remove_dir_all(&profile);
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&profile);
    let log = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{log}");
    for bad in ["Failed to load resource", "ERR_FILE_NOT_FOUND", "Uncaught"] {
        assert!(!log.contains(bad), "Chromium reported a page error: {log}");
    }
    // Every console message of the page (Chromium logs them as CONSOLE lines).
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(
        console.is_empty(),
        "the page wrote to the console: {console:?}"
    );
    (String::from_utf8_lossy(&out.stdout).into_owned(), log)
}

/// A screenshot of `file` (with `fragment`, e.g. "#selftest") at `width` × `height`, saved as
/// `png` and decoded.
pub fn screenshot(
    chromium: &Path,
    file: &Path,
    fragment: &str,
    (width, height): (usize, usize),
    png: &Path,
) -> Image {
    run(
        chromium,
        &format!("file://{}{fragment}", file.display()),
        &[
            format!("--window-size={width},{height}"),
            format!("--screenshot={}", png.display()),
        ],
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    let channels = info.color_type.samples();
    let rgba = pixels[..info.buffer_size()]
        .chunks(channels)
        .flat_map(|p| [p[0], p[1], p[2], if channels == 4 { p[3] } else { 255 }])
        .collect();
    Image {
        width: info.width as usize,
        height: info.height as usize,
        rgba,
    }
}

/// The DOM of `file` (with `fragment`) after its scripts ran.
pub fn dom(chromium: &Path, file: &Path, fragment: &str) -> String {
    run(
        chromium,
        &format!("file://{}{fragment}", file.display()),
        &[
            "--dump-dom".to_string(),
            "--window-size=1200,1600".to_string(),
        ],
    )
    .0
}
