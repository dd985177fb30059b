//! `gfins serve`: its API answers what the command line writes, byte for byte, and refuses
//! what the command line refuses with the command line's message (as a 400); no request reads
//! or writes a file.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};

use super::cli::{gfins, succeeds, write};

/// A server on a free loopback port, stopped when dropped.
struct Server {
    child: Child,
    addr: String,
}

impl Server {
    fn start() -> Server {
        Self::start_with(&[])
    }

    /// A server with these options after `serve --port 0`.
    fn start_with(options: &[&str]) -> Server {
        let mut child = Command::new(assert_cmd::cargo::cargo_bin("gfins"))
            .args(["serve", "--port", "0"])
            .args(options)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut line = Vec::new();
        let mut out = child.stdout.take().unwrap();
        let mut b = [0u8; 1];
        while out.read(&mut b).unwrap() == 1 && b[0] != b'\n' {
            line.push(b[0]);
        }
        let line = String::from_utf8(line).unwrap();
        // "gfins serve: open http://127.0.0.1:PORT/ (Ctrl-C stops)"
        let addr = line
            .split("http://")
            .nth(1)
            .and_then(|s| s.split('/').next())
            .unwrap_or_else(|| panic!("no address in {line:?}"))
            .to_string();
        Server { child, addr }
    }

    /// (status, content type, body) of one request.
    fn request(&self, method: &str, path: &str, body: &[u8]) -> (u16, String, Vec<u8>) {
        let mut s = TcpStream::connect(&self.addr).unwrap();
        let head = format!(
            "{method} {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\
             Content-Type: application/json\r\nContent-Length: {}\r\n\r\n",
            self.addr,
            body.len()
        );
        s.write_all(head.as_bytes()).unwrap();
        // A body the server refuses to read may be cut short: what was sent is enough.
        let _ = s.write_all(body);
        let mut raw = Vec::new();
        s.read_to_end(&mut raw).unwrap();
        let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
        let head = String::from_utf8_lossy(&raw[..split]).to_string();
        let status: u16 = head.split(' ').nth(1).unwrap().parse().unwrap();
        let media = head
            .lines()
            .find_map(|l| {
                l.to_ascii_lowercase()
                    .strip_prefix("content-type: ")
                    .map(str::to_string)
            })
            .unwrap_or_default();
        assert!(
            !head
                .to_ascii_lowercase()
                .contains("transfer-encoding: chunked"),
            "{head}"
        );
        (status, media, raw[split + 4..].to_vec())
    }

    fn get(&self, path: &str) -> (u16, String, Vec<u8>) {
        self.request("GET", path, b"")
    }

    fn post(&self, path: &str, json: &serde_json::Value) -> (u16, String, Vec<u8>) {
        self.request("POST", path, json.to_string().as_bytes())
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The query string of CLI-style options: `[("half_size_m", "0.3")]` → `half_size_m=0.3`.
fn query(pairs: &[(&str, &str)]) -> String {
    pairs
        .iter()
        .map(|(k, v)| format!("{k}={}", v.replace(',', "%2C")))
        .collect::<Vec<_>>()
        .join("&")
}

/// The command-line arguments of the same options (`gravity=true` → `--gravity`).
fn flags(pairs: &[(&str, &str)]) -> Vec<String> {
    let mut v = Vec::new();
    for (k, val) in pairs {
        if *k == "model" {
            v.insert(0, val.to_string());
            continue;
        }
        let f = format!("--{}", k.replace('_', "-"));
        if *val == "true" {
            v.push(f);
        } else {
            v.push(format!("{f}={val}"));
        }
    }
    v
}

/// The error line `gfins predict <args>` prints, without `error: `.
fn cli_error(args: &[String]) -> String {
    let out = gfins().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8(out.stderr).unwrap();
    let line = err.lines().last().unwrap();
    // A usage error's pointer to --help is the command line's only.
    let line = line.strip_suffix(" (see gfins --help)").unwrap_or(line);
    line.strip_prefix("error: ").unwrap_or(line).to_string()
}

fn error_of(body: &[u8]) -> String {
    let v: serde_json::Value = serde_json::from_slice(body).unwrap();
    v["error"].as_str().unwrap().to_string()
}

#[test]
fn health_catalogue_and_page() {
    let s = Server::start();
    let (code, media, body) = s.get("/api/health");
    assert_eq!((code, media.as_str()), (200, "application/json"));
    let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(v["status"], "ok");
    assert_eq!(v["version"], env!("CARGO_PKG_VERSION"));
    let (_, _, body) = s.get("/api/catalogue");
    let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let models: Vec<&str> = v["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    for m in ["lf", "hf", "lf-thermal"] {
        assert!(models.contains(&m), "{models:?}");
    }
    let (code, media, page) = s.get("/");
    assert_eq!(code, 200);
    assert!(media.starts_with("text/html"), "{media}");
    let page = String::from_utf8(page).unwrap();
    // Nothing is fetched from elsewhere: no absolute URL in a src or href.
    assert!(page.contains("gfins design explorer"));
    assert!(!page.contains("src=\"http") && !page.contains("href=\"http"));
    let (code, _, body) = s.get("/nowhere");
    assert_eq!(code, 404);
    assert!(error_of(&body).contains("/api/"));
    let (code, media, body) = s.request("POST", "/api/health", b"{}");
    assert_eq!((code, media.as_str()), (405, "application/json"));
    assert!(error_of(&body).starts_with("method not allowed"));
}

/// `/api/predict` writes what `gfins predict --format json` writes, byte for byte: the bundled
/// models and arrays, sizes and estimators answered by one cached engine in turn (its clones
/// start with an empty shape memo), and navigation on Earth.
#[test]
fn api_predict_is_the_cli_json_byte_for_byte() {
    let s = Server::start();
    let cases: &[&[(&str, &str)]] = &[
        &[("model", "lf")],
        &[("model", "lf"), ("half_size_m", "0.4")],
        &[
            ("model", "lf"),
            ("half_size_m", "0.1"),
            ("noise_scale", "3"),
        ],
        &[("model", "hf")],
        &[
            ("model", "hf"),
            ("array", "tetra12"),
            ("estimator", "tensor"),
        ],
        &[
            ("model", "lf-thermal"),
            ("array", "face12"),
            ("half_size_m", "0.3"),
        ],
        &[
            ("model", "lf"),
            ("leakage", "stationary"),
            ("tau_s", "1,10,100"),
        ],
        &[
            ("model", "hf"),
            ("gravity", "true"),
            ("frequency_points", "256"),
        ],
        &[
            ("model", "hf"),
            ("gravity", "true"),
            ("half_size_m", "0.3"),
            ("frequency_points", "256"),
        ],
        &[
            ("model", "lf"),
            ("gravity", "true"),
            ("no_schuler", "true"),
            ("initial_tilt_error_rad", "1e-5"),
        ],
        &[
            ("model", "lf"),
            ("sample_rate_hz", "2"),
            ("duration_s", "2000"),
        ],
    ];
    for case in cases {
        let (code, media, body) = s.get(&format!("/api/predict?{}", query(case)));
        assert_eq!(code, 200, "{case:?}: {}", String::from_utf8_lossy(&body));
        assert_eq!(media, "application/json");
        let mut args = vec!["predict".to_string()];
        args.extend(flags(case));
        args.extend(["--format".into(), "json".into()]);
        let cli = succeeds(&args);
        assert!(body == cli.as_bytes(), "{case:?}: differs from {args:?}");
    }
    // The other formats too.
    let (code, media, body) = s.get("/api/predict?model=lf&format=csv");
    assert_eq!((code, media.as_str()), (200, "text/csv; charset=utf-8"));
    assert_eq!(
        body,
        succeeds(&["predict", "lf", "--format", "csv"]).as_bytes()
    );
    let (_, media, body) = s.get("/api/predict?model=hf&format=kalibr");
    assert_eq!(media, "application/yaml");
    assert_eq!(
        body,
        succeeds(&["predict", "hf", "--format", "kalibr"]).as_bytes()
    );
}

/// Uploaded files' text gives what the same files give on the command line (the inputs echo
/// names the field instead of the path), and the answer's media type is the format's.
#[test]
fn api_predict_posts_uploaded_files() {
    let s = Server::start();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = |p: &str| std::fs::read_to_string(root.join(p)).unwrap();
    let body = serde_json::json!({
        "model_toml": text("models/hf.toml"),
        "array_toml": text("arrays/tetra12.toml"),
        "motion_toml": text("models/motion-paper.toml"),
        "half_size_m": 0.3,
        "tau_s": [1.0, 10.0],
        "frequency_points": 512,
    });
    let (code, _, got) = s.post("/api/predict", &body);
    assert_eq!(code, 200, "{}", String::from_utf8_lossy(&got));
    let cli = succeeds(&[
        "predict",
        root.join("models/hf.toml").to_str().unwrap(),
        "--array",
        root.join("arrays/tetra12.toml").to_str().unwrap(),
        "--motion",
        root.join("models/motion-paper.toml").to_str().unwrap(),
        "--half-size-m",
        "0.3",
        "--tau-s",
        "1,10",
        "--frequency-points",
        "512",
        "--format",
        "json",
    ]);
    let mut got: serde_json::Value = serde_json::from_slice(&got).unwrap();
    let mut cli: serde_json::Value = serde_json::from_str(&cli).unwrap();
    assert_eq!(got["inputs"]["model_file"], "model_toml");
    assert_eq!(got["inputs"]["array_file"], "array_toml");
    for v in [&mut got, &mut cli] {
        for k in ["model_file", "array_file", "motion_file"] {
            v["inputs"].as_object_mut().unwrap().remove(k);
        }
    }
    assert!(got == cli, "the upload's budget differs from the files'");
    assert!(got["linear_acceleration_motion_asd"].is_object());
}

/// Every kind of input the command line refuses is a 400 whose error is the command line's
/// one-line message.
#[test]
fn api_refuses_what_the_cli_refuses_with_its_message() {
    let s = Server::start();
    let cases: &[&[(&str, &str)]] = &[
        &[("model", "lf"), ("half_size_m", "-1")],
        &[("model", "lf"), ("half_size_m", "nan")],
        &[("model", "lf"), ("noise_scale", "inf")],
        &[("model", "lf"), ("noise_scale", "abc")],
        &[("model", "lf"), ("sample_rate_hz", "0")],
        &[("model", "lf"), ("duration_s", "-5")],
        // A record too large for the engine: refused before anything is allocated.
        &[
            ("model", "lf"),
            ("sample_rate_hz", "1e6"),
            ("duration_s", "1e6"),
        ],
        &[("model", "lf"), ("leakage", "sideways")],
        &[("model", "lf"), ("tau_s", "1e9")],
        &[("model", "lf"), ("tau_s", "1,x")],
        &[("model", "lf"), ("estimator", "magic")],
        &[("model", "lf"), ("estimator", "tensor")],
        &[("model", "lf"), ("no_schuler", "true")],
        &[("model", "lf"), ("gravity_m_s2", "-9")],
        &[("model", "lf"), ("initial_tilt_error_rad", "-1")],
        &[("model", "lf"), ("frequency_points", "0")],
        &[("model", "lf"), ("budget_at_tau", "1e9")],
        &[("model", "lf"), ("kalibr_inflate", "2")],
    ];
    for case in cases {
        let (code, media, body) = s.get(&format!("/api/predict?{}", query(case)));
        assert_eq!(code, 400, "{case:?}: {}", String::from_utf8_lossy(&body));
        assert_eq!(media, "application/json");
        let mut args = vec!["predict".to_string()];
        args.extend(flags(case));
        args.extend(["--format".into(), "json".into()]);
        let want = cli_error(&args);
        let got = error_of(&body);
        assert_eq!(got, want, "{case:?}");
        assert!(!got.contains('\n'));
    }
}

/// What only a server is asked: options it does not have, files it does not read, bodies it
/// does not take. Each is a 400 naming what is wrong; nothing on disk is read or written.
#[test]
fn api_refuses_files_and_malformed_requests() {
    let s = Server::start();
    let dir = tempfile::tempdir().unwrap();
    let model = write(
        dir.path(),
        "secret.toml",
        "name = \"w\"\nprovenance = \"t\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 256.0\n\
         [[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-3\nexponent = 0.0\n",
    );
    let out = dir.path().join("out.json");
    let path = model.to_str().unwrap();
    let must_refuse = |what: &str, r: (u16, String, Vec<u8>), needle: &str| {
        assert_eq!(r.0, 400, "{what}: {}", String::from_utf8_lossy(&r.2));
        let e = error_of(&r.2);
        assert!(e.contains(needle), "{what}: {e:?} lacks {needle:?}");
        assert!(!e.contains('\n'), "{what}: {e:?}");
    };
    // A path, for the model, an array or a motion: not read.
    for key in ["model", "array", "motion"] {
        let q = if key == "model" {
            format!("/api/predict?model={path}")
        } else {
            format!("/api/predict?model=lf&{key}={path}")
        };
        must_refuse(key, s.get(&q), "not read: files are off");
    }
    // Uploaded text that names files: a measured spectrum, another sensor model.
    let measured = "name = \"m\"\nprovenance = \"t\"\n[record]\nsample_rate_hz = 1.0\n\
                    duration_s = 256.0\n[[term]]\nkind = \"measured\"\nfile = \"/etc/hostname\"\n";
    must_refuse(
        "measured file",
        s.post("/api/predict", &serde_json::json!({"model_toml": measured})),
        "not read",
    );
    let cube =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("arrays/cube.toml"))
            .unwrap();
    let naming = cube.replacen(
        "axis = [1.0, 1.0, 0.0]",
        &format!("axis = [1.0, 1.0, 0.0]\nmodel = {path:?}"),
        1,
    );
    must_refuse(
        "array naming a model file",
        s.post(
            "/api/predict",
            &serde_json::json!({"model": "lf", "array_toml": naming}),
        ),
        "not read",
    );
    // No output, no unknown option, no option twice, no text in a query.
    must_refuse(
        "output",
        s.get(&format!("/api/predict?model=lf&output={}", out.display())),
        "invalid output: not an option",
    );
    must_refuse(
        "unknown",
        s.get("/api/predict?model=lf&warp=9"),
        "invalid warp: no such option",
    );
    must_refuse(
        "twice",
        s.get("/api/predict?model=lf&half_size_m=0.1&half_size_m=0.2"),
        "invalid half_size_m: given more than once",
    );
    must_refuse(
        "text in a query",
        s.get("/api/predict?model_toml=x"),
        "invalid model_toml: a file's text is sent in the JSON body",
    );
    must_refuse(
        "no model",
        s.get("/api/predict?half_size_m=0.1"),
        "invalid model: missing",
    );
    must_refuse(
        "boolean",
        s.get("/api/predict?model=lf&gravity=maybe"),
        "invalid gravity: expected true or false",
    );
    must_refuse(
        "both",
        s.post(
            "/api/predict",
            &serde_json::json!({"model": "lf", "model_toml": "x"}),
        ),
        "not both",
    );
    // Bodies: not JSON, not an object, a bad value type, too large.
    must_refuse(
        "not JSON",
        s.request("POST", "/api/predict", b"{model: lf"),
        "request body: not JSON",
    );
    must_refuse(
        "not an object",
        s.request("POST", "/api/predict", b"[1, 2]"),
        "expected a JSON object",
    );
    must_refuse(
        "nested",
        s.post("/api/predict", &serde_json::json!({"model": {"a": 1}})),
        "invalid model: expected a string",
    );
    let big = vec![b' '; 5 << 20];
    must_refuse(
        "too large",
        s.request("POST", "/api/predict", &big),
        "the limit is 4 MiB",
    );
    // A malformed upload: the parser's message, naming the field and the line.
    must_refuse(
        "malformed upload",
        s.post(
            "/api/predict",
            &serde_json::json!({"model_toml": "name = \"x\"\n[[term]]\nkind = 3\n"}),
        ),
        "model_toml:",
    );
    assert!(!out.exists(), "a request wrote a file");
    // The server still answers.
    assert_eq!(s.get("/api/health").0, 200);
}

/// A malformed uploaded file is refused with the message the command line gives for the same
/// text in a file, the field in place of the path.
#[test]
fn api_refuses_malformed_uploads_with_the_cli_messages() {
    let s = Server::start();
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cube = std::fs::read_to_string(root.join("arrays/cube.toml")).unwrap();
    let lf = std::fs::read_to_string(root.join("models/lf.toml")).unwrap();
    let cases: Vec<(&str, String)> = vec![
        ("model_toml", "name = \"x\"\n[[term]]\nkind = 3\n".into()),
        ("model_toml", "this is not toml".into()),
        (
            "model_toml",
            lf.replace("exponent = 0.0", "exponent = 0.0\ncolour = 1"),
        ),
        (
            "model_toml",
            lf.replace("asd_at_1hz = 8.0e-10", "asd_at_1hz = -8.0e-10"),
        ),
        (
            "array_toml",
            cube.replace("axis = [1.0, 1.0, 0.0]", "axis = [0.0, 0.0, 0.0]"),
        ),
        (
            "array_toml",
            cube.replace("half_size_m = 0.25", "half_size_m = \"big\""),
        ),
        (
            "motion_toml",
            "[[angular_acceleration]]\naxis = \"w\"\n".into(),
        ),
    ];
    for (field, text) in &cases {
        let mut body = serde_json::json!({ field.to_string(): text });
        if *field != "model_toml" {
            body["model"] = "lf".into();
        }
        let (code, _, got) = s.post("/api/predict", &body);
        assert_eq!(code, 400, "{field}: {}", String::from_utf8_lossy(&got));
        let file = write(dir.path(), &format!("{field}.toml"), text);
        let path = file.to_str().unwrap();
        let mut args = vec!["predict".to_string()];
        match *field {
            "model_toml" => args.push(path.into()),
            "array_toml" => args.extend(["lf".into(), "--array".into(), path.into()]),
            _ => args.extend(["lf".into(), "--motion".into(), path.into()]),
        }
        args.extend(["--format".into(), "json".into()]);
        let want = cli_error(&args).replace(path, field);
        assert_eq!(error_of(&got), want, "{field}: {text}");
    }
}

/// The server's own options: a bad host, port or timeout is a one-line error, exit 1.
#[test]
fn serve_refuses_bad_options() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    for (args, needle) in [
        (vec!["serve", "--host", "localhost:80"], "invalid --host"),
        (vec!["serve", "--timeout-s", "0"], "invalid --timeout-s"),
        (vec!["serve", "--port", port.as_str()], "invalid --port"),
    ] {
        let out = gfins().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(
            err.starts_with("error: ") && err.contains(needle),
            "{args:?}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

/// A computation past `--timeout-s` is answered 503 with the one-line JSON error, and the
/// server goes on answering. The request is HF on an 80 000 s record (4e6 bins): 2.8 s and
/// 0.9 GB as a whole `gfins predict` process on the 2-core development machine, so a limit of
/// 1 s holds on a machine up to ~2.5× faster.
#[test]
fn a_request_past_the_time_limit_is_answered_503() {
    let s = Server::start_with(&["--timeout-s", "1"]);
    let (status, media, body) = s.get("/api/predict?model=hf&duration_s=80000&format=table");
    assert_eq!(status, 503, "{}", String::from_utf8_lossy(&body));
    assert_eq!(media, "application/json");
    assert_eq!(
        error_of(&body),
        "the request took longer than the server's limit of 1 s (--timeout-s); ask for a \
         shorter record"
    );
    let (status, _, _) = s.get("/api/health");
    assert_eq!(status, 200);
}

/// The chart is `gfins plot predict`'s, byte for byte (several models and arrays; the budget by
/// contributor); the design's files and command reproduce the answer.
#[test]
fn api_chart_files_and_command_reproduce_the_cli() {
    let s = Server::start();
    let dir = tempfile::tempdir().unwrap();
    for (q, args) in [
        (
            "model=lf,hf&array=cube,tetra12",
            vec!["lf", "hf", "--array", "cube,tetra12"],
        ),
        (
            "model=lf&budget=true&half_size_m=0.3&noise_scale=2",
            vec![
                "lf",
                "--budget",
                "--half-size-m",
                "0.3",
                "--noise-scale",
                "2",
            ],
        ),
    ] {
        for (ext, want_media) in [("svg", "image/svg+xml"), ("png", "image/png")] {
            let (code, media, drawn) = s.get(&format!("/api/chart/predict.{ext}?{q}"));
            assert_eq!(code, 200, "{}", String::from_utf8_lossy(&drawn));
            assert_eq!(media, want_media);
            let out = dir.path().join(format!("c.{ext}"));
            let mut a = vec!["plot", "predict"];
            a.extend(args.iter().copied());
            a.extend(["--output", out.to_str().unwrap()]);
            succeeds(&a);
            assert!(
                std::fs::read(&out).unwrap() == drawn,
                "{q}: the {ext} chart differs"
            );
        }
    }
    let q = "model=hf&array=tetra12&half_size_m=0.3&noise_scale=2&gravity=true&no_schuler=true\
             &initial_tilt_error_rad=1e-6&tau_s=1%2C10&frequency_points=256";
    let (code, _, files) = s.get(&format!("/api/files?{q}"));
    assert_eq!(code, 200);
    let files: serde_json::Value = serde_json::from_slice(&files).unwrap();
    let cmd = files["command"].as_str().unwrap();
    assert!(cmd.starts_with("gfins predict hf "), "{cmd}");
    let words: Vec<&str> = cmd.split(' ').skip(1).collect();
    let (code, _, api) = s.get(&format!("/api/predict?{q}"));
    assert_eq!(code, 200);
    assert!(succeeds(&words).as_bytes() == api, "{cmd}");
    // The sweep file of the design runs, and its one row is the design.
    let sweep = write(
        dir.path(),
        "sweep.toml",
        files["sweep_toml"].as_str().unwrap(),
    );
    let table = succeeds(&["sweep", sweep.to_str().unwrap(), "--format", "csv"]);
    let mut rows = csv::Reader::from_reader(table.as_bytes());
    let header = rows.headers().unwrap().clone();
    let row = rows.records().next().unwrap().unwrap();
    let col = |name: &str| {
        let i = header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{header:?}"));
        row[i].to_string()
    };
    assert_eq!(col("half_size_m").parse::<f64>().unwrap(), 0.3);
    // Its numbers are the design's (the sweep's prepared engine: to 1e-12).
    let api: serde_json::Value = serde_json::from_slice(&api).unwrap();
    for (column, key, i) in [
        (
            "linear_acceleration_adev_x_tau_1s",
            "linear_acceleration_adev",
            0,
        ),
        (
            "angular_velocity_adev_z_tau_10s",
            "angular_velocity_adev",
            1,
        ),
    ] {
        let swept: f64 = col(column).parse().unwrap();
        let want = api[key]["x"][i].as_f64().unwrap();
        let want = if column.contains("_z_") {
            api[key]["z"][i].as_f64().unwrap()
        } else {
            want
        };
        assert!(
            (swept / want - 1.0).abs() < 1e-12,
            "{column}: {swept} vs {want}"
        );
    }
    // The model and array files are the bundled ones.
    let hf = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/hf.toml"))
        .unwrap();
    assert_eq!(files["model_toml"].as_str().unwrap(), hf);
}
