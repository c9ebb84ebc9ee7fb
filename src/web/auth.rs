//! Who is asking: a [`Student`] (by session cookie, by API token, or, in development only, by the
//! `X-Reforco-User` header) or the [`Instructor`] (by their token or their session cookie).
//!
//! - Secrets never rest in the clear: session and API tokens are kept as SHA-256, resume codes
//!   as an HMAC keyed by a pepper of the server's, the instructor's token as SHA-256.
//! - Cookies are `HttpOnly; SameSite=Lax` (and `Secure` behind an https `--public-url`). A
//!   request authenticated by a cookie that changes state (any method but GET, HEAD and OPTIONS)
//!   must echo the session's CSRF value in `X-CSRF-Token`; the page reads it from the readable
//!   `reforco_csrf` cookie. Bearer requests carry no ambient authority and need no CSRF value.
//! - An extractor that finds nobody answers 401 with a message that says how to sign in.

use axum::extract::FromRequestParts;
use axum::http::header::{AUTHORIZATION, COOKIE};
use axum::http::request::Parts;
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode};
use hmac::{Hmac, Mac};
use rand::Rng;
use sha2::{Digest, Sha256};

use super::error::ApiError;
use super::state::AppState;
use crate::store::{self, Store, StoreError};

/// The student's session cookie.
pub const STUDENT_COOKIE: &str = "reforco_session";
/// The instructor's session cookie.
pub const INSTRUCTOR_COOKIE: &str = "reforco_instructor";
/// The CSRF value, readable by the page's scripts.
pub const CSRF_COOKIE: &str = "reforco_csrf";
/// The header a cookie-authenticated, state-changing request echoes the CSRF value in.
pub const CSRF_HEADER: &str = "x-csrf-token";
/// Development only (`--dev-user-header`): the header that names a student with no sign-in.
pub const DEV_USER_HEADER: &str = "x-reforco-user";
/// How long a sign-in lasts in the browser: as long as the server keeps the session at most.
pub const SESSION_DAYS: u64 = store::SESSION_MAX_AGE_DAYS as u64;

/// Longest display name, in characters.
pub const MAX_NAME_CHARS: usize = 64;

const SECRET_GRADING: &str = "grading_seed_key";
const SECRET_PEPPER: &str = "resume_code_pepper";
const SECRET_INSTRUCTOR: &str = "instructor_token_sha256";

/// The server's secrets, read (or made) once at start-up.
pub struct Secrets {
    /// Keys the held-out seeds: without it nobody can tell which episodes grade them.
    grading: Vec<u8>,
    pepper: Vec<u8>,
    instructor_hash: String,
}

impl std::fmt::Debug for Secrets {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Secrets(…)")
    }
}

impl Secrets {
    /// Reads the secrets from the store, making the missing ones. With `instructor_token` the
    /// stored hash follows the configuration; without, a token is made the first time and
    /// returned (to be printed once: it is stored only as a hash).
    pub fn load(store: &Store, instructor_token: Option<&str>) -> Result<(Secrets, Option<String>), StoreError> {
        let grading = hex_decode(&store.secret(SECRET_GRADING, || random_hex(32))?);
        let pepper = hex_decode(&store.secret(SECRET_PEPPER, || random_hex(32))?);
        let mut made = None;
        let instructor_hash = match instructor_token {
            Some(token) => {
                let hash = sha256_hex(token);
                if store.stored_secret(SECRET_INSTRUCTOR)?.is_some_and(|old| old != hash) {
                    // A new token is the instructor taking the class back: whoever signed in with the old one
                    // is signed out, on this start and every later one.
                    store.end_instructor_sessions()?;
                }
                store.set_secret(SECRET_INSTRUCTOR, &hash)?;
                hash
            }
            None => match store.stored_secret(SECRET_INSTRUCTOR)? {
                Some(hash) => hash,
                None => {
                    let token = format!("ri_{}", random_hex(20));
                    let hash = store.secret(SECRET_INSTRUCTOR, || sha256_hex(&token))?;
                    if hash == sha256_hex(&token) {
                        made = Some(token);
                    }
                    hash
                }
            },
        };
        Ok((
            Secrets {
                grading,
                pepper,
                instructor_hash,
            },
            made,
        ))
    }

    /// The resume code's stored form.
    pub fn resume_hash(&self, code: &str) -> String {
        hmac_hex(&self.pepper, normalize_code(code).as_bytes())
    }

    /// A seed for `purpose` (e.g. `heldout/7/CartPole-v1`), derived from the grading secret: the
    /// same every time for the same purpose, unknowable without the secret.
    pub fn derived_seed(&self, purpose: &str) -> u64 {
        let mut mac = Hmac::<Sha256>::new_from_slice(&self.grading).expect("HMAC takes any key length");
        mac.update(purpose.as_bytes());
        let bytes = mac.finalize().into_bytes();
        // Below 2^53, so the seed survives JSON and JavaScript unchanged where it is shown to the instructor.
        u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) >> 11
    }

    /// Whether `token` is the instructor's (compared in constant time).
    pub fn is_instructor_token(&self, token: &str) -> bool {
        constant_time_eq(sha256_hex(token).as_bytes(), self.instructor_hash.as_bytes())
    }
}

/// SHA-256 of `data`, as lower-case hex.
pub fn sha256_hex(data: impl AsRef<[u8]>) -> String {
    hex(&Sha256::digest(data.as_ref()))
}

fn hmac_hex(key: &[u8], message: &[u8]) -> String {
    let mut mac = Hmac::<Sha256>::new_from_slice(key).expect("HMAC takes any key length");
    mac.update(message);
    hex(&mac.finalize().into_bytes())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn hex_decode(text: &str) -> Vec<u8> {
    (0..text.len() / 2)
        .filter_map(|i| u8::from_str_radix(&text[2 * i..2 * i + 2], 16).ok())
        .collect()
}

/// `n` random bytes from the OS-seeded CSPRNG, as hex.
pub fn random_hex(n: usize) -> String {
    let mut bytes = vec![0u8; n];
    rand::rng().fill(&mut bytes[..]);
    hex(&bytes)
}

fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Letters and digits that cannot be misread for each other (no 0/O, 1/I/L).
const CODE_ALPHABET: &[u8] = b"ABCDEFGHJKMNPQRSTUVWXYZ23456789";

/// A code of `groups` groups of 4 characters, e.g. `K7QX-M2PA-9RTE` (60 bits for 3 groups).
pub fn random_code(groups: usize) -> String {
    let mut rng = rand::rng();
    (0..groups)
        .map(|_| {
            (0..4)
                .map(|_| CODE_ALPHABET[rng.random_range(0..CODE_ALPHABET.len())] as char)
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("-")
}

/// A code as typed (any case, spaces, dashes) in its canonical form.
pub fn normalize_code(code: &str) -> String {
    code.chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .map(|c| c.to_ascii_uppercase())
        .collect()
}

/// A display name as typed: trimmed, 1 to [`MAX_NAME_CHARS`] characters, no control characters.
pub fn display_name(raw: &str, field: &str) -> Result<String, ApiError> {
    let name = raw.trim();
    let chars = name.chars().count();
    if chars == 0 || chars > MAX_NAME_CHARS || name.chars().any(char::is_control) {
        return Err(ApiError::unprocessable(
            "invalid_name",
            format!("o nome precisa ter de 1 a {MAX_NAME_CHARS} caracteres, sem caracteres de controle"),
        )
        .with_field(field));
    }
    Ok(name.to_string())
}

/// The value of cookie `name` in the request, if any.
pub fn cookie(headers: &HeaderMap, name: &str) -> Option<String> {
    headers
        .get_all(COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|pair| pair.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v.to_string())
}

fn bearer(headers: &HeaderMap) -> Option<&str> {
    let value = headers.get(AUTHORIZATION)?.to_str().ok()?;
    let (scheme, token) = value.split_once(' ')?;
    scheme.eq_ignore_ascii_case("bearer").then(|| token.trim())
}

fn changes_state(method: &Method) -> bool {
    !matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS)
}

/// Refuses a cookie-authenticated request that changes state without the session's CSRF value.
fn check_csrf(parts: &Parts, session: &store::AuthSession) -> Result<(), ApiError> {
    if !changes_state(&parts.method) {
        return Ok(());
    }
    let sent = parts
        .headers
        .get(CSRF_HEADER)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    if constant_time_eq(sent.as_bytes(), session.csrf.as_bytes()) {
        Ok(())
    } else {
        Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "csrf",
            "o pedido não trouxe o cabeçalho X-CSRF-Token desta sessão; recarregue a página e tente de novo \
             (scripts usam um token de API: Authorization: Bearer …)",
        ))
    }
}

/// The cookies that start a session: the HttpOnly session token and the readable CSRF value
/// (appended: two `Set-Cookie` headers).
pub fn session_cookies(
    state: &AppState,
    name: &str,
    token: &str,
    csrf: &str,
) -> axum::response::AppendHeaders<[(axum::http::HeaderName, HeaderValue); 2]> {
    let secure = if state
        .settings
        .public_url
        .as_deref()
        .is_some_and(|u| u.starts_with("https://"))
    {
        "; Secure"
    } else {
        ""
    };
    let age = SESSION_DAYS * 24 * 3600;
    let set = axum::http::header::SET_COOKIE;
    axum::response::AppendHeaders([
        (
            set.clone(),
            HeaderValue::from_str(&format!(
                "{name}={token}; Path=/; Max-Age={age}; HttpOnly; SameSite=Lax{secure}"
            ))
            .expect("token characters are header-safe"),
        ),
        (
            set,
            HeaderValue::from_str(&format!(
                "{CSRF_COOKIE}={csrf}; Path=/; Max-Age={age}; SameSite=Lax{secure}"
            ))
            .expect("hex is header-safe"),
        ),
    ])
}

/// The cookie that ends session `name`.
pub fn clear_cookie(name: &str) -> (axum::http::HeaderName, HeaderValue) {
    (
        axum::http::header::SET_COOKIE,
        HeaderValue::from_str(&format!("{name}=; Path=/; Max-Age=0; HttpOnly; SameSite=Lax")).expect("ascii"),
    )
}

/// Starts a cookie session (`student_id` `None`: the instructor's). The CSRF value is always one
/// the server made: a `reforco_csrf` cookie the client sends is never adopted (a page of another
/// site may have planted it), but a live session of this browser (the student's beside the
/// instructor's) lends its own, so that both sessions keep working with the one cookie.
/// Returns the session token and the CSRF value, to be set as cookies.
pub async fn start_session(
    state: &AppState,
    headers: &HeaderMap,
    student_id: Option<i64>,
) -> Result<(String, String), ApiError> {
    let token = format!("rs_{}", random_hex(32));
    let hash = sha256_hex(&token);
    let live: Vec<String> = [STUDENT_COOKIE, INSTRUCTOR_COOKIE]
        .iter()
        .filter_map(|name| cookie(headers, name))
        .map(|t| sha256_hex(&t))
        .collect();
    let csrf = state
        .jobs
        .with_store(move |s| {
            let mut lent = None;
            for other in &live {
                if let Some(session) = s.auth_session(other)? {
                    lent = Some(session.csrf);
                    break;
                }
            }
            let csrf = lent.unwrap_or_else(|| random_hex(16));
            s.create_auth_session(&hash, student_id, &csrf)?;
            Ok(csrf)
        })
        .await?;
    Ok((token, csrf))
}

/// How a student's request proved who they are.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SignedInBy {
    /// The browser's session cookie (the session's token, hashed).
    Session { token_hash: String },
    /// An API token, for scripts.
    ApiToken,
    /// The development header, with no sign-in.
    DevHeader,
}

/// A signed-in student: the owner of what the request reads or changes.
#[derive(Clone, Debug)]
pub struct Student {
    pub student: store::Student,
    /// The `owner` value of their rows.
    pub owner: String,
    pub signed_in_by: SignedInBy,
}

impl Student {
    pub fn id(&self) -> i64 {
        self.student.id
    }

    /// The hash of this request's session token, or 403 `session_required`: what makes new credentials
    /// (an API token, a resume code) needs the student at their browser, not a script's token, so that a
    /// leaked token cannot outlive its revocation.
    pub fn browser_session(&self, what: &str) -> Result<&str, ApiError> {
        match &self.signed_in_by {
            SignedInBy::Session { token_hash } => Ok(token_hash),
            _ => Err(ApiError::new(
                StatusCode::FORBIDDEN,
                "session_required",
                format!("{what} só na sessão do navegador, em /entrar; um token de API não faz isso"),
            )),
        }
    }
}

fn sign_in_required() -> ApiError {
    ApiError::new(
        StatusCode::UNAUTHORIZED,
        "sign_in_required",
        "entre numa turma para treinar e guardar o seu progresso: abra /entrar no navegador, ou, num script, \
         envie Authorization: Bearer <token de API> (crie um em /entrar, depois de entrar)",
    )
}

impl FromRequestParts<AppState> for Student {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Self::Rejection> {
        find_student(parts, state).await?.ok_or_else(sign_in_required)
    }
}

/// A student if the request is signed in as one; `None` otherwise (pages that work for anyone).
#[derive(Clone, Debug)]
pub struct MaybeStudent(pub Option<Student>);

impl FromRequestParts<AppState> for MaybeStudent {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Self::Rejection> {
        Ok(MaybeStudent(find_student(parts, state).await?))
    }
}

async fn find_student(parts: &Parts, state: &AppState) -> Result<Option<Student>, ApiError> {
    let as_student = |s: store::Student, signed_in_by| Student {
        owner: s.owner(),
        student: s,
        signed_in_by,
    };
    if let Some(token) = bearer(&parts.headers) {
        if state.auth.is_instructor_token(token) {
            return Ok(None);
        }
        let hash = sha256_hex(token);
        let found = state
            .jobs
            .with_store(move |s| match s.student_by_api_token(&hash)? {
                Some(id) => s.get_student(id).map(Some),
                None => Ok(None),
            })
            .await?;
        return match found {
            Some(s) => Ok(Some(as_student(s, SignedInBy::ApiToken))),
            None => Err(ApiError::new(
                StatusCode::UNAUTHORIZED,
                "invalid_token",
                "este token de API não existe ou foi revogado; crie outro em /entrar",
            )),
        };
    }
    if let Some(token) = cookie(&parts.headers, STUDENT_COOKIE) {
        let token_hash = sha256_hex(&token);
        let hash = token_hash.clone();
        let found = state
            .jobs
            .with_store(move |s| match s.auth_session(&hash)? {
                Some(session) => match session.student_id {
                    Some(id) => Ok(Some((session, s.get_student(id)?))),
                    None => Ok(None),
                },
                None => Ok(None),
            })
            .await?;
        if let Some((session, student)) = found {
            check_csrf(parts, &session)?;
            return Ok(Some(as_student(student, SignedInBy::Session { token_hash })));
        }
    }
    if state.settings.dev_user_header {
        if let Some(value) = parts.headers.get(DEV_USER_HEADER) {
            let decoded = percent_encoding::percent_decode(value.as_bytes()).decode_utf8_lossy();
            let name = display_name(&decoded, "X-Reforco-User")?;
            let student = state
                .jobs
                .with_store(move |s| {
                    let class = s.default_class()?;
                    match s.student_without_resume(class.id, &name)? {
                        Some(found) => Ok(found),
                        None => s.create_student_without_resume(class.id, &name),
                    }
                })
                .await?;
            return Ok(Some(as_student(student, SignedInBy::DevHeader)));
        }
    }
    Ok(None)
}

/// The instructor, by their token (`Authorization: Bearer`) or their session cookie.
#[derive(Clone, Copy, Debug)]
pub struct Instructor;

impl Instructor {
    /// How the audit log names them.
    pub const ACTOR: &'static str = "instrutor";
}

impl FromRequestParts<AppState> for Instructor {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Self::Rejection> {
        if let Some(token) = bearer(&parts.headers) {
            return if state.auth.is_instructor_token(token) {
                Ok(Instructor)
            } else {
                Err(instructor_required("o token de instrutor enviado não confere"))
            };
        }
        if let Some(token) = cookie(&parts.headers, INSTRUCTOR_COOKIE) {
            let hash = sha256_hex(&token);
            let session = state.jobs.with_store(move |s| s.auth_session(&hash)).await?;
            if let Some(session) = session.filter(|s| s.student_id.is_none()) {
                check_csrf(parts, &session)?;
                return Ok(Instructor);
            }
        }
        Err(instructor_required("esta rota é do instrutor"))
    }
}

fn instructor_required(why: &str) -> ApiError {
    ApiError::new(
        StatusCode::UNAUTHORIZED,
        "instructor_required",
        format!(
            "{why}: entre em /instrutor com o token de instrutor, ou envie Authorization: Bearer <token de instrutor> \
             (o token vem de --instructor-token ou foi mostrado no terminal na primeira vez que o servidor iniciou)"
        ),
    )
}

/// Whoever may read a job: its owner, or the instructor (who reads every student's).
#[derive(Clone, Debug)]
pub enum Reader {
    Student(Student),
    Instructor,
}

impl FromRequestParts<AppState> for Reader {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Self::Rejection> {
        if let Some(student) = find_student(parts, state).await? {
            return Ok(Reader::Student(student));
        }
        match Instructor::from_request_parts(parts, state).await {
            Ok(_) => Ok(Reader::Instructor),
            Err(_) => Err(sign_in_required()),
        }
    }
}

impl Reader {
    /// Whether this reader may see what `owner` owns.
    pub fn may_read(&self, owner: &str) -> bool {
        match self {
            Reader::Student(s) => s.owner == owner,
            Reader::Instructor => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_readable_and_normalize_as_typed() {
        let code = random_code(3);
        assert_eq!(code.len(), 14);
        assert!(code.bytes().all(|b| b == b'-' || CODE_ALPHABET.contains(&b)), "{code}");
        assert_eq!(
            normalize_code(&code.to_lowercase().replace('-', " ")),
            code.replace('-', "")
        );
        assert_ne!(random_code(3), code, "two codes in a row differ");
    }

    #[test]
    fn cookies_are_found_by_name_among_others() {
        let mut h = HeaderMap::new();
        h.insert(COOKIE, HeaderValue::from_static("a=1; reforco_session=rs_x; b=2"));
        assert_eq!(cookie(&h, STUDENT_COOKIE).as_deref(), Some("rs_x"));
        assert_eq!(cookie(&h, "c"), None);
    }

    #[test]
    fn bearer_tokens_are_read_in_any_case_of_the_scheme() {
        let mut h = HeaderMap::new();
        h.insert(AUTHORIZATION, HeaderValue::from_static("bearer rf_abc"));
        assert_eq!(bearer(&h), Some("rf_abc"));
        h.insert(AUTHORIZATION, HeaderValue::from_static("Basic xyz"));
        assert_eq!(bearer(&h), None);
    }
}
