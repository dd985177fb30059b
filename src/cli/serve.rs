//! `gfins serve`: the design explorer. A local HTTP server (axum on a tokio runtime) with one
//! page, compiled into the binary, and the API it uses:
//!
//! - `GET /api/health` → `{"status":"ok","version":...}`;
//! - `GET /api/predict?model=lf&half_size_m=0.25&...` (predict's options, their CLI names
//!   without dashes, `_` for `-`) → what `gfins predict ... --format json` writes;
//!   `POST /api/predict` with the same options as a JSON object, plus `model_toml`,
//!   `array_toml`, `motion_toml` for uploaded files;
//! - `GET|POST /api/chart/predict.svg` (or `.png`) → the chart `gfins plot predict` draws;
//! - `GET|POST /api/files` → the design as model, array and sweep TOML and the command;
//! - any refused request → 400 with `{"error": "<the CLI's one-line message>"}`.
//!
//! Each request is parsed by the command line's own parser and computed by the command's own
//! code, so answers and messages are the command's. Nothing a request sends reads a file
//! ([`gfins::files::without_files`]) or writes one.

use super::*;

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

use axum::body::Bytes;
use axum::extract::{Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use clap::CommandFactory;

#[derive(Args, Debug)]
pub(super) struct ServeArgs {
    /// Address to listen on. The default, loopback, serves this machine only; any other
    /// address lets everyone who can reach it use the explorer.
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    host: String,
    /// Port (0: any free port; the address printed says which).
    #[arg(long, value_name = "PORT", default_value_t = 8700)]
    port: u16,
    /// Seconds a request may compute before it is answered 503 [default: 120].
    #[arg(long, value_name = "S", default_value_t = 120)]
    timeout_s: u64,
}

/// Largest request body: an uploaded model, array and motion with room to spare.
const MAX_BODY_BYTES: usize = 4 << 20;

/// Prepared engines kept, at most (and at most [`ENGINE_CACHE_BINS`] record bins in all).
const ENGINE_CACHE_LEN: usize = 16;

/// Record bins × spectra the cached engines may hold in all (~250 bytes each): ~0.5 GB.
const ENGINE_CACHE_BINS: u64 = 1 << 21;

/// The engines prepared for the models and scenario of recent requests, most recent first, so
/// that a request that changes only the array, its size or its estimator (a slider) is
/// answered without preparing again. A request gets a clone of the cached engine: a clone
/// keeps the design-independent quantities and starts with an empty vertical-shape memo, so
/// its answer is bit for bit that of a newly prepared engine, as `gfins predict` computes it.
pub(super) struct Engines {
    entries: Mutex<VecDeque<(String, u64, Arc<gfins::Predictor>)>>,
}

static ENGINES: OnceLock<Engines> = OnceLock::new();

/// The server's engine cache (None outside `gfins serve`).
pub(super) fn engines() -> Option<&'static Engines> {
    ENGINES.get()
}

impl Engines {
    /// `f` applied to an engine for `models` on `settings`: a clone of the cached one, or one
    /// prepared now and cached after `f` has used it (with the design-independent quantities
    /// it computed on first use, which later clones keep).
    pub(super) fn with_engine<R>(
        &self,
        models: &[AccelerometerModel],
        settings: &Scenario,
        f: impl FnOnce(&gfins::Predictor) -> gfins::Result<R>,
    ) -> gfins::Result<R> {
        // Debug prints every f64 so that it reads back exactly: equal keys, equal inputs.
        let key = format!("{models:?}|{settings:?}");
        let cached = {
            let mut e = self.entries.lock().unwrap_or_else(|p| p.into_inner());
            e.iter().position(|(k, _, _)| *k == key).map(|i| {
                let hit = e.remove(i).expect("found above");
                let engine = Arc::clone(&hit.2);
                e.push_front(hit);
                engine
            })
        };
        if let Some(engine) = cached {
            return f(&(*engine).clone());
        }
        let engine = gfins::Predictor::with_models(models, settings)?;
        let out = f(&engine)?;
        let weight = (settings.record.bins()? * models.len()) as u64;
        if weight <= ENGINE_CACHE_BINS {
            let mut e = self.entries.lock().unwrap_or_else(|p| p.into_inner());
            if !e.iter().any(|(k, _, _)| *k == key) {
                e.push_front((key, weight, Arc::new(engine)));
            }
            while e.len() > ENGINE_CACHE_LEN
                || e.iter().map(|(_, w, _)| w).sum::<u64>() > ENGINE_CACHE_BINS
            {
                e.pop_back();
            }
        }
        Ok(out)
    }
}

/// A refused request: the status and the one-line message.
struct Refused(StatusCode, String);

impl IntoResponse for Refused {
    fn into_response(self) -> Response {
        let body = serde_json::json!({ "error": self.1 }).to_string();
        (self.0, [(header::CONTENT_TYPE, "application/json")], body).into_response()
    }
}

fn bad(msg: impl Into<String>) -> Refused {
    Refused(StatusCode::BAD_REQUEST, msg.into())
}

/// A request's options as (name, value) pairs and its uploaded files' text.
#[derive(Debug, Default, Clone)]
struct Request {
    pairs: Vec<(String, String)>,
    model_toml: Option<String>,
    array_toml: Option<String>,
    motion_toml: Option<String>,
}

impl Request {
    fn from_query(pairs: Vec<(String, String)>) -> Result<Self, Refused> {
        for (k, _) in &pairs {
            if [MODEL_TOML, ARRAY_TOML, MOTION_TOML].contains(&k.as_str()) {
                return Err(bad(format!(
                    "invalid {k}: a file's text is sent in the JSON body of a POST request"
                )));
            }
        }
        Ok(Request {
            pairs,
            ..Default::default()
        })
    }

    /// A JSON object: options as strings, numbers, booleans or lists of numbers, and the
    /// files' text.
    fn from_body(body: &[u8]) -> Result<Self, Refused> {
        let v: serde_json::Value = serde_json::from_slice(body)
            .map_err(|e| bad(format!("request body: not JSON: {e}")))?;
        let serde_json::Value::Object(map) = v else {
            return Err(bad("request body: expected a JSON object of options"));
        };
        let mut r = Request::default();
        for (k, v) in map {
            let text = |v: &serde_json::Value| match v {
                serde_json::Value::String(s) => Ok(s.clone()),
                serde_json::Value::Number(n) => Ok(n.to_string()),
                serde_json::Value::Bool(b) => Ok(b.to_string()),
                other => Err(bad(format!(
                    "invalid {k}: expected a string, a number or a boolean, got {other}"
                ))),
            };
            let value = match &v {
                serde_json::Value::Array(items) => items
                    .iter()
                    .map(text)
                    .collect::<Result<Vec<_>, _>>()?
                    .join(","),
                serde_json::Value::Null => continue,
                other => text(other)?,
            };
            match k.as_str() {
                MODEL_TOML => r.model_toml = Some(value),
                ARRAY_TOML => r.array_toml = Some(value),
                MOTION_TOML => r.motion_toml = Some(value),
                _ => r.pairs.push((k, value)),
            }
        }
        Ok(r)
    }

    /// The command line these options stand for (`gfins <command...> <model> --flag=value
    /// ...`, then the `fixed` flags), the uploaded files named by their fields; a chart's
    /// `model` may list several, comma-separated.
    fn argv(&self, command: &[&str], fixed: &[(&str, &str)]) -> Result<Vec<String>, Refused> {
        let mut cmd = Cli::command();
        let mut sub = &mut cmd;
        for c in command {
            sub = sub
                .find_subcommand_mut(c)
                .expect("the server's commands exist");
        }
        let args: Vec<clap::Arg> = sub.get_arguments().cloned().collect();
        let mut model: Option<String> = None;
        let mut flags = Vec::new();
        let mut seen: Vec<&str> = Vec::new();
        for (k, v) in &self.pairs {
            if seen.contains(&k.as_str()) {
                return Err(bad(format!("invalid {k}: given more than once")));
            }
            seen.push(k);
            if k == "model" {
                model = Some(v.clone());
                continue;
            }
            let long = k.replace('_', "-");
            if fixed.iter().any(|(f, _)| *f == long)
                || ["help", "version", "output"].contains(&long.as_str())
            {
                return Err(bad(format!(
                    "invalid {k}: not an option of the server's API (it writes no file)"
                )));
            }
            let Some(arg) = args.iter().find(|a| a.get_long() == Some(long.as_str())) else {
                return Err(bad(format!(
                    "invalid {k}: no such option of gfins {} (the options are its flags \
                     without dashes, `_` for `-`)",
                    command.join(" ")
                )));
            };
            if arg.get_action().takes_values() {
                flags.push(format!("--{long}={v}"));
            } else {
                match v.as_str() {
                    "true" | "1" | "" | "on" => flags.push(format!("--{long}")),
                    "false" | "0" | "off" => {}
                    other => {
                        return Err(bad(format!(
                            "invalid {k}: expected true or false, got {other:?}"
                        )))
                    }
                }
            }
        }
        let model =
            match (model, &self.model_toml) {
                (Some(_), Some(_)) => return Err(bad(
                    "invalid model: give model (a bundled name) or model_toml (a file's text), \
                     not both",
                )),
                (None, Some(_)) => MODEL_TOML.to_string(),
                (Some(m), None) => m,
                (None, None) => {
                    return Err(bad("invalid model: missing (a bundled name: lf, hf, ...)"))
                }
            };
        for (name, text, path) in [
            ("array", &self.array_toml, ARRAY_TOML),
            ("motion", &self.motion_toml, MOTION_TOML),
        ] {
            if text.is_some() {
                if self.pairs.iter().any(|(k, _)| k == name) {
                    return Err(bad(format!(
                        "invalid {name}: give {name} or {name}_toml, not both"
                    )));
                }
                flags.push(format!("--{name}={path}"));
            }
        }
        let mut argv = vec!["gfins".to_string()];
        argv.extend(command.iter().map(|c| c.to_string()));
        if command == ["plot", "predict"] {
            argv.extend(model.split(',').map(str::to_string));
        } else {
            argv.push(model);
        }
        argv.extend(flags);
        for (f, v) in fixed {
            argv.push(format!("--{f}={v}"));
        }
        Ok(argv)
    }
}

/// A command's error as the request's refusal; a path that was not read gets the names a
/// request can use instead.
fn refused(e: &anyhow::Error) -> Refused {
    let mut msg = error_line(e, false);
    if msg.contains("not read: files are off") {
        let names = |v: Vec<&str>| v.join(", ");
        msg = format!(
            "{msg}; bundled models: {}; bundled arrays: {}",
            names(bundled_models().iter().map(|b| b.name).collect()),
            names(
                gfins::input::bundled_arrays()
                    .iter()
                    .map(|b| b.name)
                    .collect()
            )
        );
    }
    bad(msg)
}

fn parse(argv: &[String]) -> Result<Command, Refused> {
    Cli::try_parse_from(argv).map(|c| c.command).map_err(|e| {
        let line = usage_error_line(&e);
        bad(line.strip_prefix("error: ").unwrap_or(&line).to_string())
    })
}

/// What a predict request writes: the text and its media type.
fn predict(r: &Request) -> Result<Answer, Refused> {
    let format = r
        .pairs
        .iter()
        .find(|(k, _)| k == "format")
        .map_or("json", |(_, v)| v.as_str());
    let mut pairs = r.clone();
    pairs.pairs.retain(|(k, _)| k != "format");
    let argv = pairs.argv(&["predict"], &[("format", format)])?;
    let Command::Predict(mut a) = parse(&argv)? else {
        unreachable!("parsed as predict")
    };
    a.scenario.model_toml.clone_from(&r.model_toml);
    a.scenario.array.array_toml.clone_from(&r.array_toml);
    a.motion_toml.clone_from(&r.motion_toml);
    let media = match a.out.format {
        Format::Json => "application/json",
        Format::Csv => "text/csv; charset=utf-8",
        Format::Table => "text/plain; charset=utf-8",
        Format::Kalibr | Format::Vins | Format::OpenVins => "application/yaml",
    };
    let (text, _) = predict_text(&a).map_err(|e| refused(&e))?;
    Ok((text.into_bytes(), media))
}

/// The chart `gfins plot predict` draws for a request, as SVG or PNG.
fn chart(r: &Request, png: bool) -> Result<Vec<u8>, Refused> {
    let output = if png { "chart.png" } else { "chart.svg" };
    let argv = r.argv(&["plot", "predict"], &[("output", output)])?;
    let Command::Plot(PlotCommand::Predict(mut a)) = parse(&argv)? else {
        unreachable!("parsed as plot predict")
    };
    a.chart.in_memory = true;
    a.model_toml.clone_from(&r.model_toml);
    a.array.array_toml.clone_from(&r.array_toml);
    a.motion_toml.clone_from(&r.motion_toml);
    let fig = plot_predict_figure(&a).map_err(|e| refused(&e))?;
    let drawn = if png {
        gfins::plot::render_png(&fig).map(|(b, _)| b)
    } else {
        gfins::plot::render_svg(&fig).map(|(svg, _)| svg.into_bytes())
    };
    drawn.map_err(|e| bad(error_line(&e.into(), false)))
}

/// The design as files: its model and array TOML, a sweep file of this one design, and the
/// `gfins predict` command that reproduces the answer.
fn files(r: &Request) -> Result<String, Refused> {
    let mut pairs = r.clone();
    pairs.pairs.retain(|(k, _)| k != "format");
    let argv = pairs.argv(&["predict"], &[("format", "json")])?;
    let Command::Predict(_) = parse(&argv)? else {
        unreachable!("parsed as predict")
    };
    let get = |k: &str| {
        r.pairs
            .iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.as_str())
    };
    let model = get("model").unwrap_or("model.toml");
    let model_toml = match &r.model_toml {
        Some(t) => t.clone(),
        None => bundled_models()
            .iter()
            .find(|b| b.name == model)
            .map(|b| b.text.to_string())
            .ok_or_else(|| bad(format!("invalid model: {model} is not a bundled model")))?,
    };
    let array = get("array").unwrap_or("cube");
    let array_toml = match &r.array_toml {
        Some(t) => t.clone(),
        None => gfins::input::bundled_arrays()
            .iter()
            .find(|b| b.name == array)
            .map(|b| b.text.to_string())
            .ok_or_else(|| bad(format!("invalid array: {array} is not a bundled array")))?,
    };
    // The sweep: the design as its base, one axis of one value (a sweep needs an axis).
    let mut sweep = String::from("# One design, as the explorer shows it: gfins sweep this.toml\n");
    let q = |s: &str| toml::Value::String(s.to_string()).to_string();
    sweep += &format!(
        "model = {}\n",
        q(if r.model_toml.is_some() {
            "model.toml"
        } else {
            model
        })
    );
    sweep += &format!(
        "array = {}\n",
        q(if r.array_toml.is_some() {
            "array.toml"
        } else {
            array
        })
    );
    for k in ["estimator", "leakage"] {
        if let Some(v) = get(k) {
            sweep += &format!("{k} = {}\n", q(v));
        }
    }
    for k in [
        "noise_scale",
        "initial_tilt_error_rad",
        "initial_angular_velocity_error_rad_s",
    ] {
        if let Some(v) = get(k) {
            sweep += &format!("{k} = {v}\n");
        }
    }
    let on = |k: &str| get(k).is_some_and(|v| matches!(v, "true" | "1" | "" | "on"));
    let gravity = get("gravity_m_s2")
        .map(str::to_string)
        .or_else(|| on("gravity").then(|| gfins::navigation::STANDARD_GRAVITY_M_S2.to_string()));
    if let Some(g) = &gravity {
        sweep += &format!("gravity_m_s2 = {g}\nschuler = {}\n", !on("no_schuler"));
    }
    if get("sample_rate_hz").is_some() || get("duration_s").is_some() {
        sweep += "[record]\n";
        for k in ["sample_rate_hz", "duration_s"] {
            if let Some(v) = get(k) {
                sweep += &format!("{k} = {v}\n");
            }
        }
    }
    let half = get("half_size_m").unwrap_or("0.25");
    sweep += &format!("[axes]\nhalf_size_m = [{half}]\n");
    if let Some(t) = get("tau_s") {
        sweep += &format!("[outputs]\ntau_s = [{t}]\n");
    }
    let command = argv[..]
        .iter()
        .map(|a| {
            let a = a
                .replace(&format!("={MODEL_TOML}"), "=model.toml")
                .replace(&format!("={ARRAY_TOML}"), "=array.toml")
                .replace(&format!("={MOTION_TOML}"), "=motion.toml");
            let a = if a == MODEL_TOML {
                "model.toml".into()
            } else {
                a
            };
            // `--flag=value` as `--flag value`, unless the value reads as a flag.
            match a.split_once('=') {
                Some((f, v)) if f.starts_with("--") && !v.starts_with('-') => {
                    format!("{f} {}", shell_word(v))
                }
                _ => shell_word(&a),
            }
        })
        .collect::<Vec<_>>()
        .join(" ");
    Ok(serde_json::json!({
        "model_toml": model_toml,
        "array_toml": array_toml,
        "sweep_toml": sweep,
        "command": command,
    })
    .to_string())
}

/// `s` as one POSIX shell word (quoted only when it needs to be).
fn shell_word(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_=.,/:+@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The server's state: how many computations may run at once, and for how long.
#[derive(Clone)]
struct Limits {
    permits: Arc<tokio::sync::Semaphore>,
    timeout: Duration,
}

/// An answer: its body and media type.
type Answer = (Vec<u8>, &'static str);

/// Runs `f` on a blocking thread with files off, within the limits: its answer and the
/// milliseconds it computed, or a refusal.
async fn compute(
    limits: &Limits,
    f: impl FnOnce() -> Result<Answer, Refused> + Send + 'static,
) -> Result<(Answer, f64), Refused> {
    let work =
        async {
            let permit =
                limits.permits.clone().acquire_owned().await.map_err(|_| {
                    Refused(StatusCode::SERVICE_UNAVAILABLE, "server stopping".into())
                })?;
            tokio::task::spawn_blocking(move || {
                let _permit = permit;
                let t = std::time::Instant::now();
                let r = gfins::files::without_files(f);
                r.map(|a| (a, t.elapsed().as_secs_f64() * 1e3))
            })
            .await
            .map_err(|e| {
                Refused(
                    StatusCode::INTERNAL_SERVER_ERROR,
                    format!("internal error: the computation failed: {e}"),
                )
            })?
        };
    match tokio::time::timeout(limits.timeout, work).await {
        Ok(r) => r,
        Err(_) => Err(Refused(
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "the request took longer than the server's limit of {} s (--timeout-s); ask \
                 for a shorter record",
                limits.timeout.as_secs()
            ),
        )),
    }
}

type Pairs = Query<Vec<(String, String)>>;

/// The response: the answer with its computing time as a `Server-Timing` header (the
/// browser's resource timing shows it), or the refusal.
fn answer(r: Result<(Answer, f64), Refused>) -> Response {
    match r {
        Ok(((body, media), ms)) => (
            [
                (header::CONTENT_TYPE, media.to_string()),
                (
                    header::HeaderName::from_static("server-timing"),
                    format!("compute;dur={ms:.2}"),
                ),
            ],
            body,
        )
            .into_response(),
        Err(e) => e.into_response(),
    }
}

/// Answers a request read from a query or a body with `f`.
async fn respond(
    limits: &Limits,
    request: Result<Request, Refused>,
    f: fn(&Request) -> Result<Answer, Refused>,
) -> Response {
    answer(match request {
        Ok(r) => compute(limits, move || f(&r)).await,
        Err(e) => Err(e),
    })
}

/// A POST body, or the refusal of one too large.
fn body_request(
    body: Result<Bytes, axum::extract::rejection::BytesRejection>,
) -> Result<Request, Refused> {
    let body = body.map_err(|e| {
        bad(format!(
            "request body: not read ({}); the limit is {} MiB",
            e.body_text(),
            MAX_BODY_BYTES >> 20
        ))
    })?;
    Request::from_body(&body)
}

type Body = Result<Bytes, axum::extract::rejection::BytesRejection>;

fn chart_answer(r: &Request) -> Result<Answer, Refused> {
    chart(r, false).map(|s| (s, "image/svg+xml"))
}

fn png_answer(r: &Request) -> Result<Answer, Refused> {
    chart(r, true).map(|s| (s, "image/png"))
}

fn files_answer(r: &Request) -> Result<Answer, Refused> {
    files(r).map(|s| (s.into_bytes(), "application/json"))
}

async fn get_predict(State(l): State<Limits>, Query(q): Pairs) -> Response {
    respond(&l, Request::from_query(q), predict).await
}

async fn post_predict(State(l): State<Limits>, body: Body) -> Response {
    respond(&l, body_request(body), predict).await
}

async fn get_chart(State(l): State<Limits>, Query(q): Pairs) -> Response {
    respond(&l, Request::from_query(q), chart_answer).await
}

async fn post_chart(State(l): State<Limits>, body: Body) -> Response {
    respond(&l, body_request(body), chart_answer).await
}

async fn get_png(State(l): State<Limits>, Query(q): Pairs) -> Response {
    respond(&l, Request::from_query(q), png_answer).await
}

async fn post_png(State(l): State<Limits>, body: Body) -> Response {
    respond(&l, body_request(body), png_answer).await
}

async fn get_files(State(l): State<Limits>, Query(q): Pairs) -> Response {
    respond(&l, Request::from_query(q), files_answer).await
}

async fn post_files(State(l): State<Limits>, body: Body) -> Response {
    respond(&l, body_request(body), files_answer).await
}

async fn health() -> Response {
    let body = serde_json::json!({"status": "ok", "version": env!("CARGO_PKG_VERSION")});
    (
        [(header::CONTENT_TYPE, "application/json")],
        body.to_string(),
    )
        .into_response()
}

/// What the page's controls offer: the bundled models and arrays, the estimators.
async fn catalogue() -> Response {
    let models: Vec<&str> = bundled_models().iter().map(|b| b.name).collect();
    let arrays: Vec<&str> = gfins::input::bundled_arrays()
        .iter()
        .map(|b| b.name)
        .collect();
    let body = serde_json::json!({
        "models": models,
        "arrays": arrays,
        "estimators": ["integrating", "tensor"],
        "leakage": ["finite-record", "stationary"],
        "version": env!("CARGO_PKG_VERSION"),
    });
    (
        [(header::CONTENT_TYPE, "application/json")],
        body.to_string(),
    )
        .into_response()
}

const PAGE: &str = include_str!("serve_page.html");

async fn page() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-store"),
        ],
        PAGE,
    )
        .into_response()
}

async fn not_found() -> Response {
    Refused(
        StatusCode::NOT_FOUND,
        "no such page: the explorer is at /, the API under /api/ (health, predict, \
         chart/predict.svg or .png, files, catalogue)"
            .into(),
    )
    .into_response()
}

async fn wrong_method() -> Response {
    Refused(
        StatusCode::METHOD_NOT_ALLOWED,
        "method not allowed: /api/health and /api/catalogue take GET; predict, the charts and \
         files take GET (options in the query) or POST (a JSON body)"
            .into(),
    )
    .into_response()
}

pub(super) fn cmd_serve(a: ServeArgs) -> Result<()> {
    if a.timeout_s == 0 || a.timeout_s > 3600 {
        return Err(anyhow!(
            "invalid --timeout-s: must be 1..=3600 s, got {}",
            a.timeout_s
        ));
    }
    let ip: std::net::IpAddr = a.host.parse().map_err(|_| {
        anyhow!(
            "invalid --host: {:?} is not an IP address (e.g. 127.0.0.1, ::1, 0.0.0.0)",
            a.host
        )
    })?;
    let _ = ENGINES.set(Engines {
        entries: Mutex::new(VecDeque::new()),
    });
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let limits = Limits {
        permits: Arc::new(tokio::sync::Semaphore::new(cores)),
        timeout: Duration::from_secs(a.timeout_s),
    };
    let app = Router::new()
        .route("/", get(page))
        .route("/api/health", get(health))
        .route("/api/catalogue", get(catalogue))
        .route("/api/predict", get(get_predict).post(post_predict))
        .route("/api/chart/predict.svg", get(get_chart).post(post_chart))
        .route("/api/chart/predict.png", get(get_png).post(post_png))
        .route("/api/files", get(get_files).post(post_files))
        .fallback(not_found)
        .method_not_allowed_fallback(wrong_method)
        .layer(axum::extract::DefaultBodyLimit::max(MAX_BODY_BYTES))
        .with_state(limits);
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(cores.min(4))
        .max_blocking_threads(cores.max(2) * 4)
        .enable_io()
        .enable_time()
        .build()
        .map_err(|e| anyhow!("cannot start the server's runtime: {e}"))?;
    rt.block_on(async move {
        let listener = tokio::net::TcpListener::bind((ip, a.port))
            .await
            .map_err(|e| anyhow!("invalid --port {}: cannot listen on {ip}: {e}", a.port))?;
        let addr = listener
            .local_addr()
            .map_err(|e| anyhow!("cannot read the listening address: {e}"))?;
        if !ip.is_loopback() {
            eprintln!(
                "warning: serving on {ip}, not loopback: everyone who can reach this address \
                 can use the explorer"
            );
        }
        let host = match addr {
            std::net::SocketAddr::V6(v) => format!("[{}]", v.ip()),
            std::net::SocketAddr::V4(v) => v.ip().to_string(),
        };
        write_stdout(&format!(
            "gfins serve: open http://{host}:{}/ (Ctrl-C stops)\n",
            addr.port()
        ))?;
        // Answers go out as written: no Nagle delay on small responses.
        use axum::serve::ListenerExt;
        let listener = listener.tap_io(|tcp| {
            let _ = tcp.set_nodelay(true);
        });
        axum::serve(listener, app)
            .await
            .map_err(|e| anyhow!("server stopped: {e}"))
    })
}
