//! axum's `Json`, `Path` and `Query`, with their rejections answered as [`ApiError`]s, so a bad
//! request body or parameter gets the API's JSON error rather than axum's plain text.
//!
//! Use these in handlers instead of `axum::Json` and friends:
//!
//! ```ignore
//! async fn create(Json(body): Json<NewJob>) -> Result<(StatusCode, Json<Job>), ApiError> { ... }
//! ```

use axum::body::Bytes;
use axum::extract::rejection::{JsonRejection, MissingJsonContentType};
use axum::extract::{FromRequest, FromRequestParts, OptionalFromRequest, Request};
use axum::http::header::CONTENT_TYPE;
use axum::http::request::Parts;
use axum::response::{IntoResponse, Response};
use serde::de::DeserializeOwned;
use serde::Serialize;

use super::error::ApiError;

/// A JSON body (`axum::Json`) whose rejection is a 400 `invalid_json`; also a JSON response.
///
/// Every body of the API is an object: one that is not (an array, a number) is refused, where serde alone
/// would read a struct from an array too, field by field in order.
#[derive(Debug, Clone, Copy, Default)]
pub struct Json<T>(pub T);

impl<T, S> FromRequest<S> for Json<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        if !json_content_type(req.headers()) {
            return Err(JsonRejection::from(MissingJsonContentType::default()).into());
        }
        let bytes = Bytes::from_request(req, state).await.map_err(JsonRejection::from)?;
        object(&bytes)?;
        let axum::Json(value) = axum::Json::<T>::from_bytes(&bytes)?;
        Ok(Json(value))
    }
}

/// `Option<Json<T>>`: `None` when the request has no content type (an empty body), so a body whose
/// every field is optional can be left out.
impl<T, S> OptionalFromRequest<S> for Json<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Option<Self>, Self::Rejection> {
        if !req.headers().contains_key(CONTENT_TYPE) {
            return Ok(None);
        }
        <Json<T> as FromRequest<S>>::from_request(req, state).await.map(Some)
    }
}

/// `application/json`, or `application/<anything>+json`, as axum's `Json` takes.
fn json_content_type(headers: &axum::http::HeaderMap) -> bool {
    let Some(value) = headers.get(CONTENT_TYPE).and_then(|v| v.to_str().ok()) else {
        return false;
    };
    let essence = value.split(';').next().unwrap_or("").trim().to_ascii_lowercase();
    match essence.split_once('/') {
        Some(("application", subtype)) => subtype == "json" || subtype.ends_with("+json"),
        _ => false,
    }
}

/// 400 `invalid_json` unless the body is a JSON object (it may still be broken inside: serde says where).
fn object(bytes: &[u8]) -> Result<(), ApiError> {
    match bytes.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => Ok(()),
        _ => Err(ApiError::bad_request(
            "invalid_json",
            "o corpo da requisição precisa ser um objeto JSON ({\"campo\": valor, ...})",
        )),
    }
}

impl<T: Serialize> IntoResponse for Json<T> {
    fn into_response(self) -> Response {
        axum::Json(self.0).into_response()
    }
}

/// Path parameters (`axum::extract::Path`) whose rejection is a 400 `invalid_path`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Path<T>(pub T);

impl<T, S> FromRequestParts<S> for Path<T>
where
    T: DeserializeOwned + Send,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        let axum::extract::Path(value) = axum::extract::Path::<T>::from_request_parts(parts, state).await?;
        Ok(Path(value))
    }
}

/// A query string (`axum::extract::Query`) whose rejection is a 400 `invalid_query`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Query<T>(pub T);

impl<T, S> FromRequestParts<S> for Query<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        let axum::extract::Query(value) = axum::extract::Query::<T>::from_request_parts(parts, state).await?;
        Ok(Query(value))
    }
}

#[cfg(test)]
mod tests {
    use axum::body::Body;
    use axum::http::StatusCode;
    use serde::Deserialize;

    use super::*;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Body1 {
        env: String,
        seed: Option<u64>,
    }

    async fn extract(content_type: Option<&str>, body: &str) -> Result<Body1, ApiError> {
        let mut req = Request::builder().method("POST").uri("/api/x");
        if let Some(ct) = content_type {
            req = req.header("content-type", ct);
        }
        let req = req.body(Body::from(body.to_string())).unwrap();
        <Json<Body1> as FromRequest<()>>::from_request(req, &())
            .await
            .map(|Json(b)| b)
    }

    #[tokio::test]
    async fn json_rejections_are_400_invalid_json_saying_what_was_wrong() {
        let json = Some("application/json");
        assert_eq!(
            extract(json, r#"{"env": "CartPole-v1"}"#).await.unwrap().env,
            "CartPole-v1"
        );

        let e = extract(json, r#"{"env": "CartPole-v1""#).await.unwrap_err();
        assert_eq!((e.status, e.code), (StatusCode::BAD_REQUEST, "invalid_json"));
        assert!(
            e.message.contains("não é JSON válido") && e.message.contains("linha 1"),
            "{}",
            e.message
        );

        let e = extract(json, r#"{"seed": 1}"#).await.unwrap_err();
        assert_eq!((e.status, e.code), (StatusCode::BAD_REQUEST, "invalid_json"));
        assert!(e.message.contains("falta o campo `env`"), "{}", e.message);

        let e = extract(json, r#"{"env": 5}"#).await.unwrap_err();
        assert!(e.message.contains("env: tipo inválido: inteiro `5`"), "{}", e.message);

        let e = extract(json, r#"{"env": "CartPole-v1", "seed": -1}"#)
            .await
            .unwrap_err();
        assert!(
            e.message
                .contains("seed: valor inválido: inteiro `-1`, esperado um inteiro não negativo"),
            "{}",
            e.message
        );

        let e = extract(json, r#"{"env": "CartPole-v1", "sede": 1}"#).await.unwrap_err();
        assert!(e.message.contains("campo desconhecido `sede`"), "{}", e.message);

        // A struct is not read from an array (serde would, field by field).
        for not_object in [r#"["CartPole-v1", 1]"#, "[]", "5", r#""env""#, "null"] {
            let e = extract(json, not_object).await.unwrap_err();
            assert_eq!(
                (e.status, e.code),
                (StatusCode::BAD_REQUEST, "invalid_json"),
                "{not_object}"
            );
        }
        assert!(
            extract(Some("application/vnd.reforco+json; charset=utf-8"), r#" {"env": "x"}"#)
                .await
                .is_ok()
        );

        let e = extract(None, r#"{"env": "CartPole-v1"}"#).await.unwrap_err();
        assert_eq!((e.status, e.code), (StatusCode::BAD_REQUEST, "invalid_json"));
        assert!(e.message.contains("Content-Type: application/json"), "{}", e.message);
    }
}

/// The client's IP address (from the connection; `127.0.0.1` when a test drives the router
/// without one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClientIp(pub std::net::IpAddr);

impl<S: Send + Sync> FromRequestParts<S> for ClientIp {
    type Rejection = std::convert::Infallible;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, Self::Rejection> {
        let addr = parts
            .extensions
            .get::<axum::extract::ConnectInfo<std::net::SocketAddr>>()
            .map_or(std::net::Ipv4Addr::LOCALHOST.into(), |c| c.0.ip());
        Ok(ClientIp(addr))
    }
}
