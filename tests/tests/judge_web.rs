//! `cell judge serve` end to end: two models' detections on the shared samples (as
//! `cell detect --json` writes them) and a `cell demo` run, judged in headless
//! Chromium driven through WebDriver (chromedriver, `./dev test` installs it): five
//! pairs by keyboard, the CSV checked against the sides the page showed, `cell eval
//! elo` on it, then a restart that skips what is judged and the rest by button and
//! key up to the done page; the screenshot is refreshed in docs/judge_page.png with CELL_UPDATE_SCREENSHOTS=1. Without a
//! browser: bad input named, nothing served, and a server that answers its own host
//! and JSON judgements only.
//!
//! The browser test skips only where chromedriver is absent and CELL_TEST_NO_BROWSER=1.

use std::collections::BTreeSet;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use cell_system_tests::{bin, copy_dir, run_cell, shared_samples};
use serde_json::{json, Value};

const SAMPLES: [&str; 6] = [
    "sample_000000",
    "sample_000001",
    "sample_000002",
    "sample_000003",
    "sample_000004",
    "sample_000005",
];
/// The sample whose left image is in the shared data (the others show the frontal grasp photo).
const RUN_SAMPLE: &str = "sample_000005";
const ARROW_LEFT: &str = "\u{E012}";
const ARROW_RIGHT: &str = "\u{E014}";
const ARROW_DOWN: &str = "\u{E015}";

/// `cell detect --json` output for one candidate at `camera_from_grasp`.
fn detection(sample: &icra_dataset::Sample, camera_from_grasp: &nalgebra::Isometry3<f64>, confidence: f64) -> Value {
    let k = &sample.observation_start.intrinsics;
    let origin = nalgebra::Point3::from(camera_from_grasp.translation.vector);
    let pixel = k.project(&origin).expect("in front of the camera");
    let pose = icra_dataset::Pose::from_isometry(camera_from_grasp);
    let image = icra_dataset::left_image_source(sample).expect("a left image").path_in(sample);
    json!({
        "input": image.display().to_string(),
        "model": "test.onnx",
        "variant": "cedirnet_6dof",
        "crop": icra_dataset::observation_crop(&sample.observation_start).as_array(),
        "depth": "synthetic",
        "peaks": 1,
        "candidates": [{ "pixel": pixel, "confidence": confidence, "depth_m": origin.z, "pose_camera": { "position": pose.position, "euler_xyz": pose.euler_xyz } }],
        "dropped": [],
    })
}

/// Model `alpha` (the annotated grasps), `beta` (12 cm to the side, turned) on
/// [`SAMPLES`], and a `cell demo` run `gamma` with one trial whose result frame is
/// [`RUN_SAMPLE`] (and one that failed before its grasp).
fn model_dirs(root: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let (alpha, beta, run) = (root.join("alpha"), root.join("beta"), root.join("runs/20261213T000000Z"));
    for d in [&alpha, &beta] {
        std::fs::create_dir_all(d).unwrap();
    }
    for name in SAMPLES {
        let sample = icra_dataset::load_sample(&shared_samples().join(name)).unwrap();
        let annotated = sample.grasp_pose_in_camera().expect("an annotated grasp").to_isometry();
        let shifted = nalgebra::Isometry3::translation(0.12, 0.02, 0.0) * annotated * nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, 0.9);
        std::fs::write(alpha.join(format!("{name}.json")), detection(&sample, &annotated, 0.95).to_string()).unwrap();
        std::fs::write(beta.join(format!("{name}.json")), detection(&sample, &shifted, 0.7).to_string()).unwrap();
    }
    let sample = icra_dataset::load_sample(&shared_samples().join(RUN_SAMPLE)).unwrap();
    let observation = run.join("trial_001/observation_result");
    copy_dir(&sample.observation_start.dir, &observation);
    let world_from_grasp = sample.observation_start.camera_pose_in_world.to_isometry()
        * nalgebra::Isometry3::translation(-0.1, 0.05, 0.0)
        * sample.grasp_pose_in_camera().unwrap().to_isometry();
    let pose = icra_dataset::Pose::from_isometry(&world_from_grasp);
    let camera_from_grasp = sample.observation_start.camera_pose_in_world.to_isometry().inverse() * world_from_grasp;
    let pixel = sample
        .observation_start
        .intrinsics
        .project(&nalgebra::Point3::from(camera_from_grasp.translation.vector))
        .unwrap();
    let candidate = |rank: u64, pixel: [f64; 2]| json!({ "rank": rank, "pixel": pixel, "confidence": 0.8, "position_world": pose.position, "euler_xyz_world": pose.euler_xyz });
    let records = [
        json!({ "event": "run_start", "trials": 2, "policy": "cedirnet_3dof_baseline", "unix_ms": 1 }),
        json!({ "event": "trial_start", "trial": 1, "unix_ms": 2 }),
        json!({ "event": "candidates", "trial": 1, "frame_sequence": 40, "count": 2, "best": [candidate(0, [10.0, 10.0]), candidate(1, pixel)], "unix_ms": 3 }),
        json!({ "event": "grasp_chosen", "trial": 1, "grasp": { "candidate_rank": 1, "frame_sequence": 40, "confidence": 0.8, "pose_world": { "position": pose.position, "euler_xyz": pose.euler_xyz } }, "unix_ms": 4 }),
        json!({ "event": "result_frame", "trial": 1, "frame": { "frame_sequence": 90, "source": RUN_SAMPLE }, "unix_ms": 5 }),
        json!({ "event": "trial_start", "trial": 2, "unix_ms": 6 }),
        json!({ "event": "trial_end", "trial": 2, "report": { "trial": 2, "outcome": "failed", "failed_step": "pick" }, "unix_ms": 7 }),
    ];
    let lines: String = records.iter().map(|r| format!("{r}\n")).collect();
    std::fs::write(run.join("trials.jsonl"), lines).unwrap();
    (alpha, beta, run)
}

struct KillOnDrop(Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A running `cell judge serve`: its URL and the lines it printed first.
struct Judge {
    _child: KillOnDrop,
    url: String,
    lines: Vec<String>,
}

impl Judge {
    fn start(args: &[&str]) -> Judge {
        let mut child = Command::new(bin("cell"))
            .args(["judge", "serve"])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap();
        let stdout = child.stdout.take().unwrap();
        let child = KillOnDrop(child);
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || forward_lines(stdout, tx));
        let first = rx.recv_timeout(Duration::from_secs(30)).expect("`cell judge serve` printed no URL within 30 s");
        let url = first
            .split_whitespace()
            .find(|w| w.starts_with("http://127.0.0.1:"))
            .unwrap_or_else(|| panic!("no URL in `{first}`"))
            .to_owned();
        let mut lines = vec![first];
        // The resume line, where there is one, follows at once.
        lines.extend(rx.recv_timeout(Duration::from_millis(500)));
        Judge { _child: child, url, lines }
    }
}

fn forward_lines(stdout: ChildStdout, tx: mpsc::Sender<String>) {
    for line in BufReader::new(stdout).lines().map_while(Result::ok) {
        eprintln!("[cell judge] {line}");
        let _ = tx.send(line);
    }
}

/// A WebDriver session on headless Chromium through chromedriver.
struct Browser {
    agent: ureq::Agent,
    session: String,
    _driver: KillOnDrop,
    // Chromium's profile, removed with the browser (it leaves ~40 MB in /tmp otherwise).
    _profile: tempfile::TempDir,
}

fn chromedriver() -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path).map(|d| d.join("chromedriver")).find(|p| p.is_file())
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

impl Browser {
    fn start(driver: &Path) -> Browser {
        let port = free_port();
        let child = Command::new(driver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let driver = KillOnDrop(child);
        let agent = ureq::AgentBuilder::new().timeout(Duration::from_secs(60)).build();
        let base = format!("http://127.0.0.1:{port}");
        let deadline = Instant::now() + Duration::from_secs(20);
        while agent
            .get(&format!("{base}/status"))
            .call()
            .map_or(true, |r| !r.into_string().unwrap_or_default().contains("\"ready\":true"))
        {
            assert!(Instant::now() < deadline, "chromedriver on port {port} not ready within 20 s");
            std::thread::sleep(Duration::from_millis(100));
        }
        let profile = tempfile::tempdir().unwrap();
        let user_data = format!("--user-data-dir={}", profile.path().display());
        let mut args = vec![
            user_data.as_str(),
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--window-size=1200,700",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
        ];
        args.push("--disable-extensions");
        let mut options = json!({ "args": args });
        if Path::new("/usr/bin/chromium").is_file() {
            options["binary"] = json!("/usr/bin/chromium");
        }
        let caps = json!({ "capabilities": { "alwaysMatch": { "goog:chromeOptions": options } } });
        let v = call(&agent, "POST", &format!("{base}/session"), Some(caps));
        let session = format!("{base}/session/{}", v["sessionId"].as_str().unwrap_or_else(|| panic!("no session: {v}")));
        let browser = Browser {
            agent,
            session,
            _driver: driver,
            _profile: profile,
        };
        // The screenshot's size is the viewport's: the window is larger by its frame.
        browser.cmd("POST", "/window/rect", Some(json!({ "width": 1200, "height": 700 })));
        let inner = browser.script("return [window.innerWidth, window.innerHeight]");
        let (w, h) = (inner[0].as_i64().unwrap(), inner[1].as_i64().unwrap());
        browser.cmd("POST", "/window/rect", Some(json!({ "width": 2400 - w, "height": 1400 - h })));
        browser
    }

    fn cmd(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        call(&self.agent, method, &format!("{}{path}", self.session), body)
    }

    fn open(&self, url: &str) {
        self.cmd("POST", "/url", Some(json!({ "url": url })));
    }

    fn script(&self, js: &str) -> Value {
        self.cmd("POST", "/execute/sync", Some(json!({ "script": js, "args": [] })))
    }

    fn text(&self, js: &str) -> Option<String> {
        self.script(js).as_str().map(str::to_owned)
    }

    fn key(&self, key: &str) {
        let actions = json!([{ "type": "keyDown", "value": key }, { "type": "keyUp", "value": key }]);
        self.cmd(
            "POST",
            "/actions",
            Some(json!({ "actions": [{ "type": "key", "id": "keyboard", "actions": actions }] })),
        );
    }

    fn click(&self, css: &str) {
        let element = self.cmd("POST", "/element", Some(json!({ "using": "css selector", "value": css })));
        let id = element
            .as_object()
            .and_then(|o| o.values().next())
            .and_then(Value::as_str)
            .unwrap_or_else(|| panic!("{css}: {element}"))
            .to_owned();
        self.cmd("POST", &format!("/element/{id}/click"), Some(json!({})));
    }

    fn screenshot(&self) -> Vec<u8> {
        base64_decode(self.cmd("GET", "/screenshot", None).as_str().expect("a base64 PNG"))
    }

    /// Polls `js` until it returns a string.
    fn wait_text(&self, js: &str, what: &str) -> String {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            if let Some(s) = self.text(js) {
                return s;
            }
            let error = self.text("return document.getElementById('error').hidden ? null : document.getElementById('error').textContent");
            assert!(error.is_none(), "the page shows an error waiting for {what}: {error:?}");
            assert!(Instant::now() < deadline, "the page did not show {what} within 60 s");
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.agent.delete(&self.session).call();
    }
}

/// A WebDriver command's `value`.
fn call(agent: &ureq::Agent, method: &str, url: &str, body: Option<Value>) -> Value {
    let request = agent.request(method, url);
    let response = match body {
        Some(b) => request.set("Content-Type", "application/json").send_string(&b.to_string()),
        None => request.call(),
    };
    let text = match response {
        Ok(r) => r.into_string().unwrap(),
        Err(ureq::Error::Status(code, r)) => panic!("WebDriver {method} {url}: {code} {}", r.into_string().unwrap_or_default()),
        Err(e) => panic!("WebDriver {method} {url}: {e}"),
    };
    let v: Value = serde_json::from_str(&text).unwrap();
    v["value"].clone()
}

fn base64_decode(s: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let digits: Vec<u8> = s.bytes().filter(|c| !c.is_ascii_whitespace() && *c != b'=').map(value).collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let n = chunk.iter().enumerate().fold(0u32, |n, (i, d)| n | (*d as u32) << (18 - 6 * i));
        out.extend_from_slice(&n.to_be_bytes()[1..chunk.len()]);
    }
    out
}

/// The pair the page shows once both images are drawn: (index, image, left model, right model, progress).
fn shown(browser: &Browser, after: Option<&str>) -> (String, String, String, String, String) {
    let guard = after.map_or(String::new(), |a| format!("&& m.dataset.shown !== '{a}'"));
    let index = browser.wait_text(
        &format!("const m = document.getElementById('pair'); return m.dataset.shown !== undefined {guard} ? m.dataset.shown : null"),
        "a pair",
    );
    let data = |k: &str| browser.text(&format!("return document.getElementById('pair').dataset.{k}")).unwrap();
    (
        index,
        data("image"),
        data("leftModel"),
        data("rightModel"),
        browser.text("return document.getElementById('progress').textContent").unwrap(),
    )
}

fn csv_lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path).unwrap().lines().map(str::to_owned).collect()
}

fn identity(image: &str, a: &str, b: &str) -> (String, String, String) {
    let (x, y) = if a <= b { (a, b) } else { (b, a) };
    (image.to_owned(), x.to_owned(), y.to_owned())
}

/// What a judge does on the page shown.
type Act = dyn Fn(&Browser);

/// What the pages showed and what the CSV must hold after it.
struct Recorder {
    judged: Vec<(String, String, String)>,
    csv: Vec<String>,
    screenshot: Option<Vec<u8>>,
}

impl Recorder {
    /// Judges the pair shown (after `previous`) with `act`, checking the page first.
    fn judge(&mut self, browser: &Browser, previous: Option<&str>, number: usize, act: &Act, result: &str) -> String {
        let (index, image, left, right, progress) = shown(browser, previous);
        assert_eq!(progress, format!("{number} / 8"));
        let body = browser.text("return document.body.innerText").unwrap();
        for model in ["alpha", "beta", "gamma"] {
            assert!(!body.contains(model), "the page shows the model name {model}: {body}");
        }
        assert!(
            !self.judged.contains(&identity(&image, &left, &right)),
            "pair {image} {left}/{right} shown again"
        );
        if image == RUN_SAMPLE && self.screenshot.is_none() {
            let png = browser.screenshot();
            assert!(png.starts_with(b"\x89PNG"), "the screenshot is not a PNG");
            self.screenshot = Some(shrink_png(&png));
            // `z` shows the whole image and back; it judges nothing.
            let width = || browser.script("return document.getElementById('left').width").as_u64().unwrap();
            let zoomed = width();
            browser.key("z");
            assert_eq!(width(), 2208, "the whole image after z");
            browser.key("z");
            assert_eq!(width(), zoomed);
            assert!(zoomed < 2208, "the zoomed view is the crop");
            assert_eq!(shown(browser, None).0, index, "z judged the pair");
        }
        act(browser);
        self.judged.push(identity(&image, &left, &right));
        self.csv.push(format!("{left},{right},{result}"));
        index
    }
}

#[test]
fn judging_in_the_browser_writes_the_csv_that_eval_elo_fits() {
    let Some(driver) = chromedriver() else {
        if std::env::var("CELL_TEST_NO_BROWSER").as_deref() == Ok("1") {
            eprintln!("judge_web: SKIPPED: no chromedriver on PATH and CELL_TEST_NO_BROWSER=1");
            return;
        }
        panic!("chromedriver not found on PATH: `./dev test` installs Debian's chromium and chromium-driver (set CELL_TEST_NO_BROWSER=1 to skip this test where there is no browser)");
    };
    let dir = tempfile::tempdir().unwrap();
    let (alpha, beta, run) = model_dirs(dir.path());
    let out = dir.path().join("judgements.csv");
    let gamma = format!("gamma={}", run.display());
    let args = [
        alpha.to_str().unwrap(),
        beta.to_str().unwrap(),
        gamma.as_str(),
        "--port",
        "0",
        "--out",
        out.to_str().unwrap(),
        "--seed",
        "11",
    ];
    // alpha-beta on six samples, and alpha-gamma, beta-gamma on the run's.
    let all: BTreeSet<_> = SAMPLES
        .iter()
        .map(|s| identity(s, "alpha", "beta"))
        .chain([identity(RUN_SAMPLE, "alpha", "gamma"), identity(RUN_SAMPLE, "beta", "gamma")])
        .collect();
    let mut rec = Recorder {
        judged: Vec::new(),
        csv: vec!["model_a,model_b,result".to_owned()],
        screenshot: None,
    };
    let browser = Browser::start(&driver);

    let judge = Judge::start(&args);
    assert!(judge.lines[0].contains("— 8 pairs, writing"), "{:?}", judge.lines);
    browser.open(&judge.url);
    let keys: [(&str, &str); 5] = [(ARROW_LEFT, "a"), ("l", "b"), ("t", "tie"), ("a", "a"), (ARROW_DOWN, "tie")];
    let mut previous: Option<String> = None;
    for (n, (key, result)) in keys.into_iter().enumerate() {
        let index = rec.judge(&browser, previous.as_deref(), n + 1, &|b: &Browser| b.key(key), result);
        previous = Some(index);
    }
    // The fifth judgement is in once the sixth pair shows.
    shown(&browser, previous.as_deref());
    assert_eq!(csv_lines(&out), rec.csv, "the CSV: model_a is the model shown left");
    let images = std::fs::read_to_string(format!("{}.pairs.jsonl", out.display())).unwrap();
    assert_eq!(images.lines().count(), 5, "{images}");
    let elo = run_cell(&["eval", "elo", out.to_str().unwrap()]);
    assert!(elo.status.success(), "cell eval elo: {}", String::from_utf8_lossy(&elo.stderr));
    assert!(
        String::from_utf8_lossy(&elo.stdout).starts_with("5 judgements"),
        "{}",
        String::from_utf8_lossy(&elo.stdout)
    );
    drop(judge);

    // A new session on the same file asks only the three pairs left.
    let judge = Judge::start(&args);
    assert!(judge.lines.get(1).is_some_and(|l| l.contains("5 of them judged already")), "{:?}", judge.lines);
    browser.open(&judge.url);
    let rest: [(&Act, &str); 3] = [
        (&|b| b.click("#judge-right"), "b"),
        (&|b| b.key(ARROW_RIGHT), "b"),
        (&|b| b.click("#judge-tie"), "tie"),
    ];
    let mut previous: Option<String> = None;
    for (n, (act, result)) in rest.into_iter().enumerate() {
        let index = rec.judge(&browser, previous.as_deref(), n + 6, act, result);
        previous = Some(index);
    }
    browser.wait_text("return document.body.dataset.done === 'true' ? 'done' : null", "the done page");
    let done = browser.text("return document.getElementById('done').innerText").unwrap();
    assert!(done.contains("All 8 pairs are judged") && done.contains(out.to_str().unwrap()), "{done}");
    assert_eq!(browser.text("return document.getElementById('progress').textContent").unwrap(), "8 / 8");
    assert_eq!(csv_lines(&out), rec.csv);
    assert_eq!(rec.judged.iter().cloned().collect::<BTreeSet<_>>(), all, "every pair once");
    let png = rec.screenshot.unwrap_or_else(|| panic!("no pair on {RUN_SAMPLE} was shown"));
    // docs/judge_page.png is refreshed on request only, so a test run leaves the checkout as it was.
    let path = match std::env::var_os("CELL_UPDATE_SCREENSHOTS") {
        Some(_) => Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/judge_page.png"),
        None => std::env::temp_dir().join(format!("judge_page-{}.png", std::process::id())),
    };
    std::fs::write(&path, &png).unwrap();
    eprintln!("screenshot: {} ({} KB)", path.display(), png.len() / 1024);
    let elo = run_cell(&["eval", "elo", out.to_str().unwrap(), "--json"]);
    assert!(elo.status.success(), "cell eval elo: {}", String::from_utf8_lossy(&elo.stderr));
    let fitted: Value = serde_json::from_slice(&elo.stdout).unwrap();
    assert_eq!(fitted["judgements"], 8);
}

/// The screenshot for docs/: photos make a large RGB PNG; a palette keeps it commit-sized.
fn shrink_png(screenshot: &[u8]) -> Vec<u8> {
    const LIMIT: usize = 290 * 1024;
    let rgba = image::load_from_memory(screenshot).unwrap().to_rgba8();
    let (w, h) = rgba.dimensions();
    assert!(
        (1100..=1300).contains(&w) && (600..=800).contains(&h),
        "screenshot {w}x{h}: expected about 1200x700"
    );
    for colours in [256, 128, 64] {
        let quant = color_quant::NeuQuant::new(1, colours, rgba.as_raw());
        let indices: Vec<u8> = rgba.as_raw().chunks_exact(4).map(|p| quant.index_of(p) as u8).collect();
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Indexed);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_palette(quant.color_map_rgb());
        encoder.set_compression(png::Compression::High);
        encoder.write_header().unwrap().write_image_data(&indices).unwrap();
        if out.len() < LIMIT {
            return out;
        }
    }
    panic!("the screenshot does not fit {LIMIT} bytes even in 64 colours");
}

/// `cell judge serve` with `args` must fail, naming `expected` in its error, before serving.
fn refused(args: &[&str], expected: &[&str]) {
    let out = Command::new(bin("cell"))
        .args(["judge", "serve"])
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(!out.status.success(), "{args:?} was accepted: {stdout}");
    assert!(!stdout.contains("http://"), "{args:?} served: {stdout}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: `{e}` not in the error: {stderr}");
    }
}

#[test]
fn bad_input_is_named_and_nothing_is_served() {
    let dir = tempfile::tempdir().unwrap();
    let (alpha, beta, run) = model_dirs(dir.path());
    let (alpha, beta, run) = (alpha.to_str().unwrap(), beta.to_str().unwrap(), run.to_str().unwrap());
    let csv = dir.path().join("j.csv");
    let out = csv.to_str().unwrap();
    let missing = dir.path().join("no_such_model");
    refused(
        &[alpha, missing.to_str().unwrap(), "--port", "0", "--out", out],
        &[
            missing.to_str().unwrap(),
            "does not exist",
            "expected a directory of `cell detect --json` outputs",
        ],
    );
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    refused(
        &[alpha, empty.to_str().unwrap(), "--port", "0", "--out", out],
        &[empty.to_str().unwrap(), "holds neither"],
    );
    let foreign = dir.path().join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("x.json"), "{\"a\": 1}").unwrap();
    refused(
        &[alpha, foreign.to_str().unwrap(), "--port", "0", "--out", out],
        &["x.json", "expected the output of `cell detect --json`"],
    );
    // No image in two sets: alpha's six samples against a run on another.
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    let only = std::fs::read_to_string(Path::new(alpha).join("sample_000001.json")).unwrap();
    std::fs::write(other.join("one.json"), only).unwrap();
    std::fs::remove_file(Path::new(alpha).join("sample_000001.json")).unwrap();
    refused(
        &[alpha, other.to_str().unwrap(), "--port", "0", "--out", out],
        &["nothing to judge", "no image is in at least two models' sets"],
    );
    refused(
        &[beta, "--port", "0", "--out", out],
        &["nothing to judge", "give two or more model directories"],
    );
    refused(
        &[other.to_str().unwrap(), &format!("gamma={run}"), "--port", "0", "--out", out],
        &["nothing to judge"],
    );
    refused(&[beta, beta, "--port", "0", "--out", out], &["model `beta` named twice"]);
    assert!(!csv.exists(), "a refused session wrote {}", csv.display());
    let unwritable = dir.path().join("no_such_dir/j.csv");
    refused(
        &[alpha, beta, "--port", "0", "--out", unwritable.to_str().unwrap()],
        &[unwritable.to_str().unwrap(), "cannot write"],
    );
    refused(&[alpha, beta, "--port", "0", "--out", dir.path().to_str().unwrap()], &["is a directory"]);
    refused(
        &[alpha, beta, "--port", "0", "--out", out, "--bind", "0.0.0.0"],
        &["--bind 0.0.0.0: refused", "127.0.0.1 only"],
    );
    std::fs::write(&csv, "a,b,c\n").unwrap();
    refused(&[alpha, beta, "--port", "0", "--out", out], &[out, "expected `model_a,model_b,result`"]);
}

#[test]
fn the_server_answers_its_own_host_and_json_judgements_only() {
    let dir = tempfile::tempdir().unwrap();
    let (alpha, beta, _) = model_dirs(dir.path());
    let out = dir.path().join("j.csv");
    let judge = Judge::start(&[alpha.to_str().unwrap(), beta.to_str().unwrap(), "--port", "0", "--out", out.to_str().unwrap()]);
    let agent = ureq::AgentBuilder::new().timeout(Duration::from_secs(30)).build();
    let status = |r: Result<ureq::Response, ureq::Error>| match r {
        Ok(r) => r.status(),
        Err(ureq::Error::Status(code, _)) => code,
        Err(e) => panic!("{e}"),
    };
    let url = judge.url.trim_end_matches('/');
    assert_eq!(status(agent.get(&format!("{url}/")).call()), 200);
    assert_eq!(
        status(agent.get(&format!("{url}/")).set("Host", "judge.example:80").call()),
        421,
        "a foreign Host is refused"
    );
    let state: Value = serde_json::from_str(&agent.get(&format!("{url}/api/state")).call().unwrap().into_string().unwrap()).unwrap();
    assert_eq!(state["total"], 6);
    let index = state["pair"]["index"].as_u64().unwrap();
    let body = json!({ "pair": index, "result": "left" }).to_string();
    let post = || agent.post(&format!("{url}/api/judge"));
    assert_eq!(
        status(post().set("Content-Type", "text/plain").send_string(&body)),
        403,
        "a form post is refused"
    );
    assert_eq!(
        status(
            post()
                .set("Content-Type", "application/json")
                .set("Origin", "http://judge.example")
                .send_string(&body)
        ),
        403,
        "a foreign origin is refused"
    );
    assert_eq!(
        status(
            post()
                .set("Content-Type", "application/json")
                .send_string("{\"pair\": 0, \"result\": \"maybe\"}")
        ),
        400
    );
    assert_eq!(csv_lines(&out), ["model_a,model_b,result"], "nothing judged yet");
    assert_eq!(status(post().set("Content-Type", "application/json").send_string(&body)), 200);
    assert_eq!(
        status(post().set("Content-Type", "application/json").send_string(&body)),
        409,
        "judged once only"
    );
    assert_eq!(csv_lines(&out).len(), 2);
    assert_eq!(status(agent.get(&format!("{url}/image/{index}/left")).call()), 200);
    assert_eq!(status(agent.get(&format!("{url}/image/99/left")).call()), 404);
}

#[test]
fn the_shipped_models_cell_detect_output_is_judged_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let (alpha, _, _) = model_dirs(dir.path());
    let shipped = dir.path().join("shipped");
    std::fs::create_dir(&shipped).unwrap();
    let detect = run_cell(&["detect", shared_samples().join(RUN_SAMPLE).to_str().unwrap(), "--json"]);
    assert!(detect.status.success(), "cell detect: {}", String::from_utf8_lossy(&detect.stderr));
    std::fs::write(shipped.join(format!("{RUN_SAMPLE}.json")), &detect.stdout).unwrap();
    let detected: Value = serde_json::from_slice(&detect.stdout).unwrap();
    let out = dir.path().join("j.csv");
    let judge = Judge::start(&[
        alpha.to_str().unwrap(),
        shipped.to_str().unwrap(),
        "--port",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(judge.lines[0].contains("— 1 pair, writing"), "{:?}", judge.lines);
    let state: Value = serde_json::from_str(&ureq::get(&format!("{}api/state", judge.url)).call().unwrap().into_string().unwrap()).unwrap();
    let pair = &state["pair"];
    assert_eq!(pair["image"], RUN_SAMPLE);
    let side = if pair["models"]["left"] == "shipped" { "left" } else { "right" };
    let grasp = &pair[side]["grasp"];
    assert_eq!(grasp["pixel"], detected["candidates"][0]["pixel"], "the first candidate is drawn");
    // Its pose projects to its pixel, so the axes start at the dot.
    let (origin, pixel) = (&grasp["origin"], &grasp["pixel"]);
    for i in 0..2 {
        assert!(
            (origin[i].as_f64().unwrap() - pixel[i].as_f64().unwrap()).abs() < 2.0,
            "origin {origin} against pixel {pixel}"
        );
    }
    assert_eq!(grasp["axes"].as_array().map(Vec::len), Some(3), "{grasp}");
    let view: Vec<f64> = pair["view"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let crop: Vec<f64> = detected["crop"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(
        view[0] <= crop[0] && view[1] <= crop[1] && view[2] >= crop[2] && view[3] >= crop[3],
        "view {view:?} holds the crop {crop:?}"
    );
}
