//! The API's contract, as the OpenAPI document states it, against a live server: for every operation of the
//! document, requests are generated from the document itself — path and query parameters and JSON bodies
//! drawn from their declared schemas: valid values, the bounds and one past them, huge integers, values of
//! the wrong type, missing required fields, unknown ones, long and unicode strings, bodies of the wrong
//! content type or over the size limit — and sent as a student (bearer token), as the instructor and
//! without a sign-in. Every answer must:
//!
//! - not be a 5xx;
//! - have a status the operation lists, with a body of the documented media type that fits the schema
//!   documented for that status (JSON bodies checked by `common::schema`), and a `Retry-After` only where
//!   that status documents one;
//! - refuse (not 2xx) every request the document calls invalid (a value out of its schema, a missing
//!   required part) or unauthorised (no sign-in the operation's `security` accepts): so the document states
//!   no range wider than the server's;
//! - not refuse as malformed (400 `invalid_json`, `invalid_path` or `invalid_query` from the extractors)
//!   a request the document calls valid: so it states no range narrower than the server's.
//!
//! The generator is proptest with a fixed seed per operation, so a failure in CI reproduces; the server has
//! generous rate limits so that 429 appears only where a test means it (`rate_limits_answer_429_as_documented`).

use crate::common;
use crate::common::schema::{check, check_request, properties, resolve};

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use percent_encoding::{utf8_percent_encode, AsciiSet, NON_ALPHANUMERIC};
use proptest::prelude::*;
use proptest::strategy::Union;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};
use reforco::web::rate_limit::{Rate, RateLimitSettings};
use serde_json::{json, Map, Value};

/// Requests per operation.
const CASES: u32 = 96;

const METHODS: [&str; 5] = ["get", "post", "put", "patch", "delete"];

/// What a path segment or a query value keeps unescaped.
const KEEP: &AsciiSet = &NON_ALPHANUMERIC.remove(b'-').remove(b'_').remove(b'.').remove(b'~');

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Who {
    Student,
    Instructor,
    Anonymous,
}

#[derive(Clone, Debug)]
enum Body {
    None,
    /// `application/json`.
    Json(Value),
    /// JSON text under another content type (as a cross-site form sends it).
    JsonAs(&'static str, Value),
    /// Raw bytes under a content type: broken JSON, or an upload.
    Bytes(&'static str, Vec<u8>),
    /// A JSON body over the 2 MB limit.
    Huge,
}

#[derive(Clone, Debug)]
struct Request {
    who: Who,
    /// `(name, value)`, as the server will read them (see [`as_read`]).
    path: Vec<(String, Value)>,
    query: Vec<(String, Value)>,
    body: Body,
}

/// What the generator draws from besides the schemas: the ids and names the fixtures made, so that
/// requests reach real records too.
struct Known {
    ints: Vec<i128>,
    strings: Vec<String>,
    /// Values that fit a field or parameter of this name, tried more often than the rest.
    by_name: std::collections::HashMap<&'static str, Vec<Value>>,
    zip: Vec<u8>,
}

impl Known {
    fn hints(&self, name: &str) -> Vec<Value> {
        self.by_name.get(name).cloned().unwrap_or_default()
    }
}

struct Ctx<'a> {
    doc: &'a Value,
    known: &'a Known,
}

// ---------------------------------------------------------------------------------------------------------
// Values from schemas.

fn int_value(n: i128) -> Value {
    if let Ok(i) = i64::try_from(n) {
        Value::from(i)
    } else if let Ok(u) = u64::try_from(n) {
        Value::from(u)
    } else {
        // Past every integer type: JSON can only say it as a float.
        Value::from(n as f64)
    }
}

fn exact(v: &Value) -> Option<i128> {
    v.as_i64().map(i128::from).or_else(|| v.as_u64().map(i128::from))
}

fn bound(schema: &Value, key: &str, otherwise: i128) -> i128 {
    let v = &schema[key];
    v.as_i64()
        .map(i128::from)
        .or_else(|| v.as_u64().map(i128::from))
        .unwrap_or(otherwise)
}

/// Values of the wrong type for anything.
fn wild() -> BoxedStrategy<Value> {
    prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        (-3i64..300).prop_map(Value::from),
        Just(json!(1.5)),
        Just(json!(-0.0)),
        Just(json!("texto")),
        Just(json!([])),
        Just(json!([1, "dois"])),
        Just(json!({})),
        Just(json!({"a": {"b": null}})),
    ]
    .boxed()
}

fn integers(ctx: &Ctx, schema: &Value, hints: &[Value]) -> BoxedStrategy<Value> {
    let min = bound(schema, "minimum", i64::MIN.into());
    let max = bound(schema, "maximum", i64::MAX.into());
    let low = min.max(0).min(max);
    let mut known: Vec<i128> = hints.iter().filter_map(exact).collect();
    if known.is_empty() {
        known = ctx.known.ints.clone();
    }
    prop_oneof![
        3 => low..=max.min(low + 50),
        2 => min..=max,
        1 => Just(min),
        1 => Just(max),
        1 => Just(min - 1),
        1 => Just(max + 1),
        2 => proptest::sample::select(known),
        1 => proptest::sample::select(vec![
            i128::from(u64::MAX) + 1,
            i128::from(i64::MIN) - 1,
            u64::MAX.into(),
            i64::MIN.into(),
            i128::from(i64::MAX) + 1,
            i128::from(u32::MAX) + 1,
        ]),
    ]
    .prop_map(int_value)
    .boxed()
}

fn strings(ctx: &Ctx, schema: &Value, hints: &[Value]) -> BoxedStrategy<Value> {
    let known: Vec<String> = ctx.known.strings.clone();
    let mut hinted: Vec<String> = hints.iter().filter_map(|h| h.as_str().map(String::from)).collect();
    hinted.extend(schema["example"].as_str().map(String::from));
    if hinted.is_empty() {
        hinted = known.clone();
    }
    prop_oneof![
        6 => proptest::sample::select(hinted),
        3 => proptest::sample::select(known),
        2 => "[a-zA-Z0-9_-]{1,12}",
        1 => "\\PC{0,24}",
        1 => proptest::sample::select(vec![
            "á".repeat(5000),
            "x".repeat(70),
            " ".to_string(),
            "  Ana  ".to_string(),
            "ação 🤖 ☃".to_string(),
            "../../etc/passwd".to_string(),
            "a/b".to_string(),
            "%00".to_string(),
            "\u{0}\u{7}".to_string(),
            "DROP TABLE jobs;--".to_string(),
        ]),
    ]
    .prop_map(Value::from)
    .boxed()
}

/// Values for `schema`: mostly of its type (in range and past it), sometimes `null`, sometimes anything.
fn values(ctx: &Ctx, schema: &Value, hints: &[Value], depth: usize) -> BoxedStrategy<Value> {
    let schema = resolve(ctx.doc, schema);
    if depth > 5 {
        return wild();
    }
    for key in ["oneOf", "anyOf"] {
        if let Some(alternatives) = schema.get(key).and_then(Value::as_array) {
            let arms: Vec<BoxedStrategy<Value>> = alternatives
                .iter()
                .map(|alt| values(ctx, alt, hints, depth + 1))
                .chain([wild()])
                .collect();
            return Union::new(arms).boxed();
        }
    }
    if let Some(allowed) = schema.get("enum").and_then(Value::as_array) {
        return prop_oneof![
            6 => proptest::sample::select(allowed.clone()),
            1 => strings(ctx, schema, hints),
            1 => wild(),
        ]
        .boxed();
    }
    // Values known to fit a field of this name (a job's id, a lesson's widget), whatever its type.
    if !hints.is_empty() && depth < 5 {
        let hinted = proptest::sample::select(hints.to_vec());
        let rest = values(ctx, schema, &[], depth);
        return prop_oneof![1 => hinted, 2 => rest].boxed();
    }
    let types: Vec<&str> = match schema.get("type") {
        Some(Value::String(t)) => vec![t.as_str()],
        Some(Value::Array(ts)) => ts.iter().filter_map(Value::as_str).collect(),
        _ => Vec::new(),
    };
    let nullable = types.contains(&"null");
    let main = types.iter().find(|t| **t != "null").copied();
    let typed: BoxedStrategy<Value> = match main {
        Some("integer") => integers(ctx, schema, hints),
        Some("number") => prop_oneof![
            (-1e3f64..1e3).prop_map(Value::from),
            Just(json!(0.0)),
            Just(json!(1e308)),
            Just(json!(-1e308)),
        ]
        .boxed(),
        Some("boolean") => any::<bool>().prop_map(Value::from).boxed(),
        Some("string") => strings(ctx, schema, hints),
        Some("array") => {
            let items = values(ctx, &schema["items"], hints, depth + 1);
            let most = schema["maxItems"].as_u64().map_or(6, |m| m.min(7) as usize + 1);
            proptest::collection::vec(items, 0..=most).prop_map(Value::from).boxed()
        }
        Some("object") | None if schema.get("properties").is_some() || schema.get("allOf").is_some() => {
            objects(ctx, schema, depth)
        }
        Some("object") => match schema.get("additionalProperties") {
            Some(extra @ Value::Object(_)) => {
                let keys = proptest::sample::select(ctx.known.strings.clone());
                proptest::collection::btree_map(keys, values(ctx, extra, hints, depth + 1), 0..4)
                    .prop_map(|m| Value::Object(m.into_iter().collect()))
                    .boxed()
            }
            _ => prop_oneof![
                Just(json!({})),
                proptest::collection::btree_map("[a-z_]{1,12}", wild(), 0..4)
                    .prop_map(|m| Value::Object(m.into_iter().collect())),
            ]
            .boxed(),
        },
        // A schema that takes anything (`{}`).
        _ => return wild(),
    };
    if nullable {
        prop_oneof![8 => typed, 2 => Just(Value::Null), 1 => wild()].boxed()
    } else {
        prop_oneof![10 => typed, 1 => wild()].boxed()
    }
}

/// Objects of `schema`'s fields: each required one there nearly always, each optional one half the time,
/// and now and then a field it does not have.
fn objects(ctx: &Ctx, schema: &Value, depth: usize) -> BoxedStrategy<Value> {
    let props = properties(ctx.doc, schema).unwrap_or_default();
    let required: BTreeSet<String> = std::iter::once(schema)
        .chain(schema["allOf"].as_array().into_iter().flatten())
        .flat_map(|s| resolve(ctx.doc, s)["required"].as_array().cloned().unwrap_or_default())
        .filter_map(|r| r.as_str().map(String::from))
        .collect();
    let fields: Vec<BoxedStrategy<Option<(String, Value)>>> = props
        .iter()
        .map(|(name, prop)| {
            let p = if required.contains(name) { 0.95 } else { 0.5 };
            let name = name.clone();
            proptest::option::weighted(p, values(ctx, prop, &ctx.known.hints(&name), depth + 1))
                .prop_map(move |v| v.map(|v| (name.clone(), v)))
                .boxed()
        })
        .chain([proptest::option::weighted(0.05, wild())
            .prop_map(|v| v.map(|v| ("campo_que_nao_existe".to_string(), v)))
            .boxed()])
        .collect();
    fields
        .prop_map(|fields| Value::Object(fields.into_iter().flatten().collect::<Map<String, Value>>()))
        .boxed()
}

// ---------------------------------------------------------------------------------------------------------
// Requests from operations.

fn params<'a>(op: &'a Value, place: &'a str) -> impl Iterator<Item = &'a Value> + 'a {
    op["parameters"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(move |p| p["in"] == place)
}

fn schemes(op: &Value) -> Vec<String> {
    op["security"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|r| match r.as_object() {
            Some(m) if m.is_empty() => vec![String::new()],
            Some(m) => m.keys().cloned().collect(),
            None => Vec::new(),
        })
        .collect()
}

fn request_strategy(ctx: &Ctx, op: &Value) -> BoxedStrategy<Request> {
    let s = schemes(op);
    let instructor_op = s.iter().any(|x| x.starts_with("instructor"));
    let who = if instructor_op {
        prop_oneof![4 => Just(Who::Instructor), 1 => Just(Who::Student), 1 => Just(Who::Anonymous)].boxed()
    } else {
        prop_oneof![4 => Just(Who::Student), 1 => Just(Who::Anonymous), 1 => Just(Who::Instructor)].boxed()
    };
    let param_values = |place: &str, optional: bool| -> Vec<BoxedStrategy<Option<(String, Value)>>> {
        params(op, place)
            .map(|p| {
                let name = p["name"].as_str().unwrap().to_string();
                let mut hints: Vec<Value> = ctx.known.hints(&name);
                hints.extend(
                    p.get("example")
                        .cloned()
                        .or_else(|| p["schema"].get("example").cloned()),
                );
                let schema = resolve(ctx.doc, &p["schema"]).clone();
                let in_path = place == "path";
                // As the URL carries it, then as the server reads it back.
                let values = values(ctx, &p["schema"], &hints, 0).prop_map(move |v| {
                    let mut text = text_of(&v);
                    if in_path && text.is_empty() {
                        // An empty segment is another route (the fallback's), not this parameter.
                        text = "-".into();
                    }
                    as_read(&schema, &text)
                });
                let p_present = if !optional || p["required"] == true { 0.95 } else { 0.6 };
                proptest::option::weighted(p_present, values)
                    .prop_map(move |v| v.map(|v| (name.clone(), v)))
                    .boxed()
            })
            .collect()
    };
    let path = param_values("path", false);
    let query = param_values("query", true);
    let content = op["requestBody"]["content"].as_object().cloned().unwrap_or_default();
    let body: BoxedStrategy<Body> = if let Some(json) = content.get("application/json") {
        let schema = json["schema"].clone();
        let v = values(ctx, &schema, &[], 0);
        prop_oneof![
            24 => v.clone().prop_map(Body::Json),
            2 => Just(Body::None),
            2 => v.prop_map(|v| Body::JsonAs("text/plain", v)),
            1 => proptest::sample::select(vec![&b"{\"env\": "[..], b"", b"[1, 2", b"\xff\xfe", b"nul"])
                .prop_map(|b| Body::Bytes("application/json", b.to_vec())),
            1 => Just(Body::Huge),
        ]
        .boxed()
    } else if let Some(media) = content.keys().next() {
        assert_eq!(media, "application/zip", "a body this test does not know how to make");
        prop_oneof![
            3 => Just(Body::Bytes("application/zip", ctx.known.zip.clone())),
            2 => proptest::collection::vec(any::<u8>(), 0..256).prop_map(|b| Body::Bytes("application/zip", b)),
            1 => Just(Body::Bytes("application/zip", ctx.known.zip[..ctx.known.zip.len() / 2].to_vec())),
            1 => Just(Body::None),
        ]
        .boxed()
    } else {
        Just(Body::None).boxed()
    };
    (who, path, query, body)
        .prop_map(|(who, path, query, body)| Request {
            who,
            path: path.into_iter().flatten().collect(),
            query: query.into_iter().flatten().collect(),
            body,
        })
        .boxed()
}

/// A parameter's text, as the URL carries it.
fn text_of(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        other => other.to_string(),
    }
}

/// What the server reads from a parameter's `text`, to be checked against the parameter's schema: an integer
/// or a boolean where it parses as one (as Rust's `parse` does), otherwise the text itself.
fn as_read(schema: &Value, text: &str) -> Value {
    let is = |t: &str| schema["type"] == t || schema["type"].as_array().is_some_and(|a| a.iter().any(|x| x == t));
    if is("integer") {
        if let Ok(i) = text.parse::<i64>() {
            return Value::from(i);
        }
        if let Ok(u) = text.parse::<u64>() {
            return Value::from(u);
        }
    }
    if is("boolean") {
        if let Ok(b) = text.parse::<bool>() {
            return Value::from(b);
        }
    }
    Value::from(text)
}

/// Why the document calls `req` invalid (empty when it is valid).
fn violations(doc: &Value, op: &Value, req: &Request) -> Vec<String> {
    let mut out = Vec::new();
    for (place, given) in [("path", &req.path), ("query", &req.query)] {
        for p in params(op, place) {
            let name = p["name"].as_str().unwrap();
            match given.iter().find(|(n, _)| n == name) {
                Some((_, v)) => {
                    if let Err(e) = check_request(doc, &p["schema"], v, &format!("{place} {name}")) {
                        out.push(e);
                    }
                }
                None if p["required"] == true => out.push(format!("{place} {name} is missing")),
                None => {}
            }
        }
    }
    // The websocket's upgrade headers are never sent (see below).
    for p in params(op, "header").filter(|p| p["required"] == true) {
        out.push(format!("header {} is missing", p["name"]));
    }
    let body = &op["requestBody"];
    let required = body["required"] == true;
    match &req.body {
        Body::None if required => out.push("the body is missing".into()),
        Body::None => {}
        Body::Json(v) => {
            if let Err(e) = check_request(doc, &body["content"]["application/json"]["schema"], v, "body") {
                out.push(e);
            }
        }
        Body::JsonAs(ct, _) => out.push(format!("a JSON body sent as {ct}")),
        Body::Bytes("application/json", _) => out.push("a body that is not JSON".into()),
        Body::Bytes(..) => {}
        Body::Huge => out.push("a body over the limit".into()),
    }
    out
}

/// Whether `who` is one of the sign-ins the operation's `security` takes.
fn authorized(op: &Value, who: Who) -> bool {
    let s = schemes(op);
    if s.is_empty() || s.iter().any(String::is_empty) {
        return true;
    }
    let has = |name: &str| s.iter().any(|x| x == name);
    match who {
        Who::Student => has("bearer") || has("session"),
        Who::Instructor => has("instructor") || has("instructor_session"),
        Who::Anonymous => false,
    }
}

// ---------------------------------------------------------------------------------------------------------
// Sending and checking.

struct Target<'a> {
    app: &'a common::App,
    client: reqwest::Client,
    student_token: String,
}

async fn send(t: &Target<'_>, method: &str, template: &str, req: &Request) -> Result<reqwest::Response, String> {
    let mut url_path = template.to_string();
    for (name, v) in &req.path {
        let text = text_of(v);
        url_path = url_path.replace(&format!("{{{name}}}"), &utf8_percent_encode(&text, KEEP).to_string());
    }
    let query: Vec<String> = req
        .query
        .iter()
        .map(|(k, v)| format!("{k}={}", utf8_percent_encode(&text_of(v), KEEP)))
        .collect();
    let url = if query.is_empty() {
        format!("{}{url_path}", t.app.url)
    } else {
        format!("{}{url_path}?{}", t.app.url, query.join("&"))
    };
    // An oversized body is read through and refused (`web::leftover`): its connection is reused like any other.
    let mut r = t.client.request(method.to_uppercase().parse().unwrap(), url);
    r = match req.who {
        Who::Student => r.bearer_auth(&t.student_token),
        Who::Instructor => r.bearer_auth(common::INSTRUCTOR_TOKEN),
        Who::Anonymous => r,
    };
    r = match &req.body {
        Body::None => r,
        Body::Json(v) => r.json(v),
        Body::JsonAs(ct, v) => r.header("content-type", *ct).body(v.to_string()),
        Body::Bytes(ct, b) => r.header("content-type", *ct).body(b.clone()),
        Body::Huge => r.json(&json!({"x": "a".repeat(2 << 20)})),
    };
    r.send().await.map_err(|e| format!("no answer: {e}"))
}

/// Sends `req` and checks the answer against the document (see the module's doc).
/// `Ok` is the status answered.
async fn probe(
    t: &Target<'_>,
    doc: &Value,
    method: &str,
    path: &str,
    op: &Value,
    req: &Request,
) -> Result<u16, String> {
    let id = op["operationId"].as_str().unwrap();
    let invalid = violations(doc, op, req);
    let allowed = authorized(op, req.who);
    let resp = send(t, method, path, req).await?;
    let status = resp.status().as_u16();
    let retry_after = resp
        .headers()
        .get("retry-after")
        .map(|v| v.to_str().unwrap_or("?").to_string());
    let ct = resp
        .headers()
        .get("content-type")
        .map(|v| v.to_str().unwrap_or("?").to_string())
        .unwrap_or_default();
    let bytes = resp.bytes().await.map_err(|e| format!("reading the body: {e}"))?;
    let what = format!("{id} → {status}");
    let text = String::from_utf8_lossy(&bytes[..bytes.len().min(600)]).to_string();

    if status >= 500 {
        return Err(format!("{what}: a server error: {text}"));
    }
    let documented = &op["responses"][status.to_string()];
    if !documented.is_object() {
        return Err(format!(
            "{what}, which it does not list ({:?}): {text}",
            op["responses"].as_object().map(|r| r.keys().collect::<Vec<_>>())
        ));
    }
    let media = ct.split(';').next().unwrap_or("").trim().to_string();
    let mut json_body = None;
    match documented["content"].as_object().filter(|c| !c.is_empty()) {
        Some(content) => {
            let Some(media_type) = content.get(&media) else {
                return Err(format!(
                    "{what} answered {ct:?}, documented {:?}",
                    content.keys().collect::<Vec<_>>()
                ));
            };
            let schema = &media_type["schema"];
            if media.ends_with("json") {
                let body: Value =
                    serde_json::from_slice(&bytes).map_err(|e| format!("{what}: the JSON body does not parse: {e}"))?;
                check(doc, schema, &body, &what).map_err(|e| format!("{e}\nbody: {body}"))?;
                json_body = Some(body);
            } else if resolve(doc, schema)["format"] != "binary" {
                std::str::from_utf8(&bytes).map_err(|e| format!("{what}: a text body that is not UTF-8: {e}"))?;
            }
        }
        None if !bytes.is_empty() => return Err(format!("{what} has a body the document does not describe: {text}")),
        None => {}
    }
    if let Some(after) = retry_after {
        if documented["headers"].get("Retry-After").is_none() {
            return Err(format!("{what} sent Retry-After, which it does not document"));
        }
        if after.parse::<u64>().map_or(true, |s| s < 1) {
            return Err(format!("{what}: Retry-After {after:?} is not a number of seconds"));
        }
    }
    let code = json_body
        .as_ref()
        .and_then(|b| b["error"]["code"].as_str())
        .unwrap_or("");
    let blamed = json_body.as_ref().is_some_and(|b| b["error"].get("field").is_some());
    if (200..300).contains(&status) && !(invalid.is_empty() && allowed) {
        return Err(format!(
            "{what}: taken, though the document refuses it: {}",
            if allowed {
                invalid.join("; ")
            } else {
                format!("{:?} may not call it", req.who)
            }
        ));
    }
    let malformed = (status == 400 && ["invalid_json", "invalid_path", "invalid_query"].contains(&code) && !blamed)
        || status == 413;
    if malformed && invalid.is_empty() && allowed {
        return Err(format!(
            "{what}: refused as malformed, though the document takes it: {text}"
        ));
    }
    Ok(status)
}

/// A seed of its own for each operation, fixed.
fn seed_of(id: &str) -> [u8; 32] {
    let mut seed = *b"reforco: the API contract, 2026.";
    for (i, b) in id.bytes().enumerate() {
        seed[i % 32] ^= b;
    }
    seed
}

/// Destructive operations last, and last of all the one that may revoke the student's own token.
fn rank(method: &str, op: &Value) -> u8 {
    match op["operationId"].as_str().unwrap_or("") {
        "revoke_token" => 3,
        "close_class" | "rotate_class_code" | "revoke_certificate" | "instructor_sign_out" | "sign_out" => 2,
        _ if method == "delete" => 2,
        // After the operations on the fixture's session: a student keeps 8, and new ones push out the oldest.
        "create_session" => 1,
        id if id.starts_with("stop_") => 1,
        _ => 0,
    }
}

/// Jobs, evaluations, sessions, scripts, quiz attempts, reports and an experiment of the student's, for the
/// generator to name; and the strings the server knows (env ids, widgets, lessons, items).
async fn fixtures(app: &common::App) -> Known {
    let user = "ana";
    let job = app.create(common::small(2048), user).await;
    app.wait_status(job, &["finished"]).await;
    let mut ints: Vec<i128> = vec![0, 1, 2, job.into()];
    let mut id_of = |v: &Value, key: &str| {
        let id = v[key].as_i64().unwrap_or_else(|| panic!("no {key} in {v}"));
        ints.push(id.into());
    };
    let (status, v) = app
        .post(
            &format!("/api/jobs/{job}/evaluate"),
            json!({"n_eval_episodes": 2, "n_trajectories": 1}),
            user,
        )
        .await;
    assert_eq!(status, 201, "{v}");
    id_of(&v, "id");
    let (status, v) = app.post("/api/envs/CartPole-v1/sessions", json!({}), user).await;
    assert_eq!(status, 201, "{v}");
    id_of(&v, "id");
    let source = include_str!("../../lessons/scripts/robo_alcanca_objetivo.py");
    let (status, v) = app
        .post(
            "/api/scripts",
            json!({"name": "Sonda", "kind": "env", "source": source}),
            user,
        )
        .await;
    assert_eq!(status, 201, "{v}");
    let (status, v) = app.post("/api/quizzes/conceitos/attempts", json!({}), user).await;
    assert_eq!(status, 201, "{v}");
    id_of(&v, "attempt_id");
    let (status, v) = app
        .post(
            "/api/reports",
            json!({"body": "relatório do teste de contrato ".repeat(10)}),
            user,
        )
        .await;
    assert_eq!(status, 201, "{v}");
    id_of(&v, "id");
    let experiment = json!({"env": "CartPole-v1", "parameter": "learning_rate", "values": [0.001, 0.0003],
        "total_timesteps": 1024});
    let (status, v) = app.post("/api/experiments", experiment, user).await;
    assert_eq!(status, 201, "{v}");
    id_of(&v, "id");
    let (_, tokens) = app.get_as("/api/me/tokens", user).await;
    for t in tokens["tokens"].as_array().unwrap() {
        id_of(t, "id");
    }
    ints.push(app.student_id(user).await.into());
    // A stopped job, to resume.
    let stopped = app.create(common::small(4096), user).await;
    let (status, v) = app.post(&format!("/api/jobs/{stopped}/stop"), json!({}), user).await;
    assert!(status == 200 || status == 409, "{status} {v}");
    app.wait_status(stopped, &["stopped", "finished"]).await;
    ints.push(stopped.into());

    let mut strings: Vec<String> = [
        "conceitos",
        "curvas",
        "ros2",
        "Sonda",
        "random",
        "trained",
        "ABERTA",
        "aprovado",
    ]
    .map(String::from)
    .to_vec();
    strings.push("meu/Sonda-v1".into());
    let (_, envs) = app.get("/api/envs").await;
    for e in envs["envs"].as_array().unwrap() {
        strings.push(e["id"].as_str().unwrap().to_string());
    }
    let (_, progress) = app.get_as("/api/progress", user).await;
    for lesson in progress["lessons"].as_array().unwrap() {
        strings.push(lesson["slug"].as_str().unwrap().to_string());
        for a in lesson["activities"].as_array().unwrap() {
            strings.push(a["widget"].as_str().unwrap().to_string());
        }
    }
    let (_, checklist) = app.get_as("/api/checklist", user).await;
    for item in checklist["items"].as_array().unwrap() {
        strings.push(item["item"].as_str().unwrap().to_string());
    }
    let zip = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/sb3/ppo_cartpole.zip"
    ))
    .unwrap();
    let texts = |list: &[&str]| list.iter().map(|s| Value::from(*s)).collect::<Vec<_>>();
    let env_ids: Vec<Value> = envs["envs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].clone())
        .collect();
    let mut by_name = std::collections::HashMap::new();
    by_name.insert("env", env_ids.clone());
    by_name.insert("class_code", texts(&["ABERTA", "aberta"]));
    by_name.insert("display_name", texts(&["Bia", "Carla Dias"]));
    by_name.insert("resume_code", vec![Value::from(app.student(user).await.resume_code)]);
    by_name.insert("token", texts(&[common::INSTRUCTOR_TOKEN]));
    by_name.insert("name", texts(&["Sonda", "Turma B"]));
    by_name.insert("source", vec![Value::from(source)]);
    by_name.insert(
        "body",
        vec![Value::from("um relatório do teste de contrato ".repeat(8))],
    );
    by_name.insert("comment", texts(&["ok", "refazer a seção 9"]));
    by_name.insert("reason", texts(&["fraude"]));
    by_name.insert("label", texts(&["notebook"]));
    by_name.insert("verdict", texts(&["aprovado", "revisar"]));
    by_name.insert(
        "status",
        texts(&["finished", "finished,stopped", "concluido", "revisar"]),
    );
    by_name.insert("parameter", texts(&["learning_rate", "n_steps", "gamma"]));
    by_name.insert("policy", texts(&["random", "trained"]));
    by_name.insert("version", vec![Value::from(1)]);
    by_name.insert("job", vec![Value::from(job)]);
    by_name.insert("values", vec![json!([0.001, 0.0003]), json!([64, 128, 256])]);
    by_name.insert("policies", vec![json!(["random"]), json!([{"job": job}, "random"])]);
    by_name.insert(
        "slug",
        progress["lessons"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["slug"].clone())
            .collect(),
    );
    let mut ids: Vec<Value> = env_ids;
    ids.extend(texts(&["conceitos", "curvas", "ros2"]));
    ids.extend(ints.iter().map(|i| Value::from(*i as i64)));
    by_name.insert("id", ids);
    let widgets: Vec<Value> = strings
        .iter()
        .filter(|s| s.contains('/') && !s.starts_with("meu/"))
        .map(|s| Value::from(s.as_str()))
        .collect();
    by_name.insert("widget", widgets);
    Known {
        ints,
        strings,
        by_name,
        zip,
    }
}

/// Limits no generated sequence reaches: 429 only where a test means it.
fn generous() -> RateLimitSettings {
    let lots = Rate {
        burst: 1_000_000,
        per: Duration::from_secs(1),
    };
    RateLimitSettings {
        join: lots,
        join_class: lots,
        instructor_sign_in: lots,
        create_job: lots,
        evaluate: lots,
        grade: lots,
        upload: lots,
        report: lots,
        save_script: lots,
        quiz_attempt: lots,
    }
}

#[test]
fn every_operation_answers_generated_requests_as_its_document_says() {
    let started = Instant::now();
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let app = rt.block_on(common::spawn_with(1, None, |s| {
        s.rate_limits = generous();
        // Valid jobs are small ones: the worker is free for the evaluations the generator asks for.
        s.limits.max_timesteps = 4096;
    }));
    let doc: Value = rt.block_on(async {
        let r = reqwest::get(format!("{}/api/openapi.json", app.url)).await.unwrap();
        assert_eq!(r.status().as_u16(), 200);
        r.json().await.unwrap()
    });
    let known = rt.block_on(fixtures(&app));
    let target = Target {
        app: &app,
        client: reqwest::Client::builder()
            .timeout(Duration::from_secs(30))
            .build()
            .unwrap(),
        student_token: rt.block_on(app.token("ana")),
    };
    let ctx = Ctx {
        doc: &doc,
        known: &known,
    };

    let mut ops: Vec<(String, String, Value)> = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for method in METHODS {
            if let Some(op) = item.get(method) {
                ops.push((path.clone(), method.to_string(), op.clone()));
            }
        }
    }
    assert!(ops.len() >= 70, "{} operations", ops.len());
    ops.sort_by_key(|(_, method, op)| rank(method, op));

    let mut failures = Vec::new();
    let mut succeeded = Vec::new();
    let mut sent = 0;
    for (path, method, op) in &ops {
        let id = op["operationId"].as_str().unwrap().to_string();
        // The websocket (`job_events_websocket`) is requested without its upgrade headers: a plain GET, which
        // it refuses (400). The upgrade itself (101, then the messages) is `api_openapi`'s and `api_stream`'s.
        let config = Config {
            cases: CASES,
            failure_persistence: None,
            max_shrink_iters: 16,
            max_shrink_time: 5_000,
            ..Config::default()
        };
        let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed_of(&id)));
        let strategy = request_strategy(&ctx, op);
        let statuses = std::sync::Mutex::new(BTreeSet::new());
        let op_started = Instant::now();
        let result = runner.run(&strategy, |req| {
            let status = rt
                .block_on(probe(&target, &doc, method, path, op, &req))
                .map_err(TestCaseError::fail)?;
            statuses.lock().unwrap().insert(status);
            Ok(())
        });
        let statuses = statuses.into_inner().unwrap();
        if statuses.iter().any(|s| (200..300).contains(s)) {
            succeeded.push(id.clone());
        }
        println!("{id}: {statuses:?} in {:.2} s", op_started.elapsed().as_secs_f64());
        sent += CASES;
        match result {
            Ok(()) => {}
            Err(TestError::Fail(reason, req)) => failures.push(format!(
                "{} {path} ({id}): {reason}\n  request: {req:?}",
                method.to_uppercase()
            )),
            Err(e) => failures.push(format!("{id}: {e}")),
        }
    }
    println!(
        "{} operations, {sent} requests, {:.1} s; a 2xx from {}",
        ops.len(),
        started.elapsed().as_secs_f64(),
        succeeded.len()
    );
    rt.block_on(app.shutdown());
    // The generator reaches the handlers, not only the extractors' refusals.
    assert!(
        succeeded.len() * 3 >= ops.len() * 2,
        "a 2xx from only {} of {} operations: {succeeded:?}",
        succeeded.len(),
        ops.len()
    );
    assert!(
        failures.is_empty(),
        "{} operations break the contract:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

/// A 429 is one its operation documents, with the `Retry-After` it documents and the error body.
#[tokio::test(flavor = "multi_thread")]
async fn rate_limits_answer_429_as_documented() {
    let one = Rate {
        burst: 1,
        per: Duration::from_secs(60),
    };
    let app = common::spawn_with(1, None, |s| {
        s.rate_limits = RateLimitSettings {
            join: one,
            grade: one,
            ..generous()
        };
    })
    .await;
    let doc: Value = serde_json::from_str(reforco::web::openapi::document()).unwrap();
    let ana = app.client_as("ana").await; // the one join this address may make
    let join = reqwest::Client::new()
        .post(format!("{}/api/students", app.url))
        .json(&json!({"display_name": "bia", "class_code": "ABERTA"}));
    let checklist = ana.get(format!("{}/api/checklist", app.url));
    let first = ana.get(format!("{}/api/checklist", app.url)).send().await.unwrap();
    assert_eq!(first.status().as_u16(), 200);
    for (path, method, req) in [("/api/students", "post", join), ("/api/checklist", "get", checklist)] {
        let r = req.send().await.unwrap();
        assert_eq!(r.status().as_u16(), 429, "{method} {path}");
        let after: u64 = r.headers()["retry-after"].to_str().unwrap().parse().unwrap();
        assert!((1..=60).contains(&after), "{after}");
        let body: Value = r.json().await.unwrap();
        assert_eq!(body["error"]["code"], "rate_limited");
        let documented = &doc["paths"][path][method]["responses"]["429"];
        assert!(
            documented["description"].as_str().unwrap().contains("`rate_limited`"),
            "{path}"
        );
        assert!(documented["headers"].get("Retry-After").is_some(), "{path}");
        let schema = &documented["content"]["application/json"]["schema"];
        check(&doc, schema, &body, path).unwrap();
    }
    app.shutdown().await;
}
