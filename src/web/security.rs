//! What every response says to the browser about how the page may be used, and which pages may
//! open a job's websocket.
//!
//! The pages load only their own files: no inline script, no other origin (`script-src 'self'`).
//! Styles are the stylesheet's and those set through the CSSOM (`element.style`), which CSP does
//! not govern; no `style` attribute is written. No page may frame ours (`frame-ancestors 'none'`).

use axum::extract::Request;
use axum::http::{header, HeaderMap, HeaderName, HeaderValue};
use axum::middleware::Next;
use axum::response::Response;
use tower_http::set_header::SetResponseHeaderLayer;

/// The Content-Security-Policy of every response.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self'; \
     img-src 'self' data: blob:; media-src 'self' blob:; connect-src 'self'; object-src 'none'; \
     base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// The headers every response carries (a handler's own value, if any, is kept).
pub fn header_layers() -> [SetResponseHeaderLayer<HeaderValue>; 4] {
    let fixed = |name: HeaderName, value: &'static str| {
        SetResponseHeaderLayer::if_not_present(name, HeaderValue::from_static(value))
    };
    [
        fixed(header::CONTENT_SECURITY_POLICY, CONTENT_SECURITY_POLICY),
        fixed(header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        fixed(header::X_FRAME_OPTIONS, "DENY"),
        fixed(header::REFERRER_POLICY, "same-origin"),
    ]
}

/// `Cache-Control: no-store` on every API answer to a request that says who is asking (a cookie,
/// a bearer token, the development header): such an answer may hold one student's work or the
/// instructor's view of the class, which no browser cache or proxy on a school's shared machines
/// may keep. An anonymous request's answer is the same for everyone, and left cacheable.
pub async fn no_store_when_personal(request: Request, next: Next) -> Response {
    let headers = request.headers();
    let personal = headers.contains_key(header::AUTHORIZATION)
        || headers.contains_key(header::COOKIE)
        || headers.contains_key(super::auth::DEV_USER_HEADER);
    let mut response = next.run(request).await;
    if personal {
        response
            .headers_mut()
            .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    }
    response
}

/// Whether a websocket request may be upgraded: a browser sends its page's `Origin`, which must
/// be this server (the request's `Host`, or the `--public-url`); a client that is not a browser
/// sends none.
pub fn origin_allowed(headers: &HeaderMap, public_url: Option<&str>) -> bool {
    let Some(origin) = headers.get(header::ORIGIN) else {
        return true;
    };
    let Some(origin) = origin.to_str().ok().and_then(authority) else {
        return false;
    };
    let host = headers.get(header::HOST).and_then(|h| h.to_str().ok());
    host.is_some_and(|h| h.eq_ignore_ascii_case(origin))
        || public_url
            .and_then(authority)
            .is_some_and(|p| p.eq_ignore_ascii_case(origin))
}

/// `host[:port]` of an `http(s)://` URL.
fn authority(url: &str) -> Option<&str> {
    let rest = url.strip_prefix("http://").or_else(|| url.strip_prefix("https://"))?;
    let end = rest.find('/').unwrap_or(rest.len());
    Some(&rest[..end]).filter(|a| !a.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(origin: Option<&str>, host: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(header::HOST, HeaderValue::from_str(host).unwrap());
        if let Some(o) = origin {
            h.insert(header::ORIGIN, HeaderValue::from_str(o).unwrap());
        }
        h
    }

    #[test]
    fn only_this_servers_pages_open_a_websocket() {
        assert!(origin_allowed(&headers(None, "127.0.0.1:8080"), None));
        assert!(origin_allowed(
            &headers(Some("http://127.0.0.1:8080"), "127.0.0.1:8080"),
            None
        ));
        assert!(!origin_allowed(
            &headers(Some("http://evil.example"), "127.0.0.1:8080"),
            None
        ));
        assert!(!origin_allowed(&headers(Some("null"), "127.0.0.1:8080"), None));
        // Behind a proxy: the public URL's host, over https.
        let public = Some("https://reforco.escola.br/");
        assert!(origin_allowed(
            &headers(Some("https://reforco.escola.br"), "10.0.0.5:8080"),
            public
        ));
        assert!(!origin_allowed(
            &headers(Some("https://outra.escola.br"), "10.0.0.5:8080"),
            public
        ));
    }
}
