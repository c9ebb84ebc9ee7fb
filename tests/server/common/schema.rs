//! A small checker for the subset of JSON Schema that utoipa writes: `$ref`, `allOf`, `oneOf`, `anyOf`, `type`
//! (one or several), `enum`, `properties`/`required`/`additionalProperties`, `items`, and the bounds
//! (`minimum`/`maximum`, `minItems`/`maxItems`, `minLength`/`maxLength`). `api_openapi` checks the server's
//! answers with it; `api_contract` both its answers and the requests it generates.
//!
//! Two readings of an object's keys: an answer ([`check`]) may have no key its schema does not list (the
//! document is to describe all it sends), while a request ([`check_request`]) is read as JSON Schema says: an
//! unlisted key is wrong only where `additionalProperties` is `false`.

use std::collections::BTreeMap;

use serde_json::{json, Value};

/// `schema` with its `$ref`s followed.
pub fn resolve<'a>(doc: &'a Value, schema: &'a Value) -> &'a Value {
    match schema.get("$ref").and_then(Value::as_str) {
        Some(r) => {
            let name = r.strip_prefix("#/components/schemas/").expect("local $ref");
            let target = &doc["components"]["schemas"][name];
            assert!(!target.is_null(), "unresolved $ref {r}");
            resolve(doc, target)
        }
        None => schema,
    }
}

/// The properties an object schema lists, through `$ref`s and `allOf`; `None` for a free-form object.
pub fn properties(doc: &Value, schema: &Value) -> Option<BTreeMap<String, Value>> {
    let schema = resolve(doc, schema);
    let mut out: Option<BTreeMap<String, Value>> = None;
    if let Some(props) = schema.get("properties").and_then(Value::as_object) {
        out.get_or_insert_with(BTreeMap::new)
            .extend(props.iter().map(|(k, v)| (k.clone(), v.clone())));
    }
    for part in schema.get("allOf").and_then(Value::as_array).into_iter().flatten() {
        if let Some(p) = properties(doc, part) {
            out.get_or_insert_with(BTreeMap::new).extend(p);
        }
    }
    out
}

fn type_fits(t: &str, v: &Value) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        "integer" => v.is_i64() || v.is_u64(),
        "number" => v.is_number(),
        "string" => v.is_string(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        other => panic!("unknown schema type {other}"),
    }
}

/// Which reading of an object's unlisted keys (see the module's doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Answer,
    Request,
}

/// Whether the answer `v` fits `schema`: an object may have no key its schema (with its `allOf` parts) does
/// not list; the parts of an `allOf` are checked without, since each lists only its own keys.
pub fn check(doc: &Value, schema: &Value, v: &Value, at: &str) -> Result<(), String> {
    check_in(doc, schema, v, at, Mode::Answer, true)
}

/// Whether the request value `v` fits `schema`, as JSON Schema reads it.
pub fn check_request(doc: &Value, schema: &Value, v: &Value, at: &str) -> Result<(), String> {
    check_in(doc, schema, v, at, Mode::Request, true)
}

/// `v` as a number to compare with a bound: exact for integers.
fn exact(v: &Value) -> Option<i128> {
    v.as_i64().map(i128::from).or_else(|| v.as_u64().map(i128::from))
}

fn below(v: &Value, bound: &Value) -> bool {
    match (exact(v), exact(bound)) {
        (Some(a), Some(b)) => a < b,
        _ => v.as_f64().unwrap_or(f64::NAN) < bound.as_f64().unwrap_or(f64::NAN),
    }
}

fn check_in(doc: &Value, schema: &Value, v: &Value, at: &str, mode: Mode, strict: bool) -> Result<(), String> {
    let schema = resolve(doc, schema);
    for part in schema.get("allOf").and_then(Value::as_array).into_iter().flatten() {
        check_in(doc, part, v, at, mode, false)?;
    }
    for key in ["oneOf", "anyOf"] {
        if let Some(alternatives) = schema.get(key).and_then(Value::as_array) {
            let errors: Vec<String> = alternatives
                .iter()
                .filter_map(|alt| check_in(doc, alt, v, at, mode, true).err())
                .collect();
            if errors.len() == alternatives.len() {
                return Err(format!("{at}: fits none of {key}: {errors:?}"));
            }
        }
    }
    match schema.get("type") {
        Some(Value::String(t)) if !type_fits(t, v) => return Err(format!("{at}: {v} is not {t}")),
        Some(Value::Array(ts)) if !ts.iter().any(|t| type_fits(t.as_str().unwrap(), v)) => {
            return Err(format!("{at}: {v} is none of {ts:?}"));
        }
        _ => {}
    }
    if let Some(allowed) = schema.get("enum").and_then(Value::as_array) {
        if !allowed.contains(v) {
            return Err(format!("{at}: {v} is not one of {allowed:?}"));
        }
    }
    if v.is_number() {
        if let Some(min) = schema.get("minimum") {
            if below(v, min) {
                return Err(format!("{at}: {v} is below the minimum {min}"));
            }
        }
        if let Some(max) = schema.get("maximum") {
            if below(max, v) {
                return Err(format!("{at}: {v} is above the maximum {max}"));
            }
        }
    }
    if let Some(s) = v.as_str() {
        let chars = s.chars().count() as u64;
        if schema
            .get("minLength")
            .and_then(Value::as_u64)
            .is_some_and(|n| chars < n)
        {
            return Err(format!("{at}: {chars} characters, under minLength"));
        }
        if schema
            .get("maxLength")
            .and_then(Value::as_u64)
            .is_some_and(|n| chars > n)
        {
            return Err(format!("{at}: {chars} characters, over maxLength"));
        }
    }
    if let Some(obj) = v.as_object() {
        for name in schema.get("required").and_then(Value::as_array).into_iter().flatten() {
            let name = name.as_str().unwrap();
            if !obj.contains_key(name) {
                return Err(format!("{at}: required `{name}` is missing"));
            }
        }
        let props = schema.get("properties").and_then(Value::as_object);
        for (key, value) in obj {
            match props.and_then(|p| p.get(key)) {
                Some(p) => check_in(doc, p, value, &format!("{at}.{key}"), mode, true)?,
                None => match schema.get("additionalProperties") {
                    Some(Value::Bool(false)) if mode == Mode::Request && strict => {
                        let listed = properties(doc, schema).is_some_and(|all| all.contains_key(key));
                        if !listed {
                            return Err(format!("{at}: `{key}` is not a field of it"));
                        }
                    }
                    Some(extra @ Value::Object(_)) => check_in(doc, extra, value, &format!("{at}.{key}"), mode, true)?,
                    _ => {}
                },
            }
        }
        if mode == Mode::Answer && strict {
            if let Some(props) = properties(doc, schema) {
                if let Some(key) = obj.keys().find(|k| !props.contains_key(*k)) {
                    return Err(format!("{at}: `{key}` is not documented"));
                }
            }
        }
    }
    if let Some(array) = v.as_array() {
        let n = array.len() as u64;
        if schema.get("minItems").and_then(Value::as_u64).is_some_and(|m| n < m) {
            return Err(format!("{at}: {n} items, under minItems"));
        }
        if schema.get("maxItems").and_then(Value::as_u64).is_some_and(|m| n > m) {
            return Err(format!("{at}: {n} items, over maxItems"));
        }
        if let Some(items) = schema.get("items") {
            for (i, item) in array.iter().enumerate() {
                check_in(doc, items, item, &format!("{at}[{i}]"), mode, true)?;
            }
        }
    }
    Ok(())
}

/// Panics unless the answer `v` fits the component schema `name`.
pub fn check_schema(doc: &Value, name: &str, v: &Value) {
    let schema = json!({ "$ref": format!("#/components/schemas/{name}") });
    if let Err(e) = check(doc, &schema, v, name) {
        panic!("{e}\nin {v}");
    }
}

/// Resolves every `$ref` of `v` (panicking on one that does not resolve).
pub fn walk_refs(doc: &Value, v: &Value) {
    match v {
        Value::Object(map) => {
            if map.contains_key("$ref") {
                resolve(doc, v);
            }
            map.values().for_each(|x| walk_refs(doc, x));
        }
        Value::Array(a) => a.iter().for_each(|x| walk_refs(doc, x)),
        _ => {}
    }
}
