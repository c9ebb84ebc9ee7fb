// The JSON API as promises. A failed request rejects with an ApiError whose message is the
// server's own (in Portuguese, saying what was wrong and what is allowed), so the page can show it
// as is, next to the field the server names. Identity is the server's session cookie: the page
// only echoes the CSRF cookie on changes and asks who is signed in (`me`).

export class ApiError extends Error {
  constructor(message, { status = 0, code = 'error', field = null, script = null } = {}) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
    this.code = code;
    this.field = field;
    /** A student's script failed: `{code, message, location: {line, column}, snippet}`. */
    this.script = script;
  }
}

const CSRF_COOKIE = 'reforco_csrf';

/**
 * The value of the readable `reforco_csrf` cookie, echoed in `X-CSRF-Token` on every
 * state-changing request: another site can make the browser send the session cookie, but it
 * cannot read this one.
 */
export function csrfToken() {
  for (const part of document.cookie.split(';')) {
    const [name, ...rest] = part.trim().split('=');
    if (name === CSRF_COOKIE) return decodeURIComponent(rest.join('='));
  }
  return '';
}

/**
 * `api('/api/jobs', { method: 'POST', body: {...} })` → the parsed JSON (null for 204).
 * `raw` sends a Blob or File as the body instead, with its `contentType` (an upload);
 * `download` resolves to the Response itself (a file to save) instead of its JSON.
 * Rejects with an ApiError; an AbortError passes through unchanged.
 */
export async function api(path, { method = 'GET', body, raw, contentType, signal, keepalive, download = false } = {}) {
  const init = { method, signal, keepalive, headers: { Accept: 'application/json' } };
  if (method !== 'GET' && method !== 'HEAD') init.headers['X-CSRF-Token'] = csrfToken();
  if (raw !== undefined) {
    init.headers['Content-Type'] = contentType || raw.type || 'application/octet-stream';
    init.body = raw;
  } else if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (e) {
    if (e.name === 'AbortError') throw e;
    throw new ApiError('Não foi possível falar com o servidor do Reforço. Ele está rodando? Tente de novo em instantes.', {
      code: 'network',
    });
  }
  if (response.ok && download) return response;
  if (response.ok && (response.status === 204 || method === 'HEAD')) return null;
  const text = await response.text();
  let data = null;
  if (text) {
    try {
      data = JSON.parse(text);
    } catch {
      data = null;
    }
  }
  if (!response.ok) {
    const error = data && data.error;
    throw new ApiError(error?.message || `O servidor respondeu ${response.status} ${response.statusText}.`, {
      status: response.status,
      code: error?.code || 'http_error',
      field: error?.field || null,
      script: error?.script || null,
    });
  }
  return data;
}

let signedIn = null;

/**
 * Who is signed in: `{student, class}` of GET /api/me, or null. Asked once per page: the session
 * only changes on /entrar and with "Sair", which tell the page through `setMe`.
 */
export function me() {
  // Signing in sets the CSRF cookie with the session one: without it this browser has no session
  // to ask about (and a first visit spares the server, and the console, a 401 on every page).
  if (!signedIn && !csrfToken()) signedIn = Promise.resolve(null);
  signedIn ??= api('/api/me').catch((error) => {
    if (error.status === 401) return null;
    signedIn = null;
    throw error;
  });
  return signedIn;
}

/** After joining, resuming or signing out (`null`): the new identity, told to the page (`reforco:me`). */
export function setMe(value) {
  signedIn = Promise.resolve(value);
  window.dispatchEvent(new CustomEvent('reforco:me', { detail: value }));
}

/** Ends this browser's session (already ended elsewhere counts as done) and tells the page. */
export async function signOut() {
  try {
    await api('/api/me/signout', { method: 'POST' });
  } catch (error) {
    if (error.status !== 401) throw error;
  }
  setMe(null);
}

/** Whether `error` is the server's "sign in first" (a page then links to /entrar). */
export const needsSignIn = (error) => error?.status === 401 && error.code === 'sign_in_required';

let catalog = null;
/** `GET /api/envs`'s list (ids, descriptions, presets, hyperparameter table), fetched once per page. */
export function envCatalog() {
  catalog ??= api('/api/envs')
    .then((body) => body.envs)
    .catch((error) => {
      catalog = null;
      throw error;
    });
  return catalog;
}

/** The env `id`: from the catalogue, or from the server (a script version saved since it was read). */
export async function envInfo(id) {
  const found = (await envCatalog()).find((e) => e.id === id);
  return found ?? api(`/api/envs/${encodeURIComponent(id)}`);
}

/** `path` with the query `params` (undefined and null values left out). */
export function withQuery(path, params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) if (v !== undefined && v !== null) q.set(k, String(v));
  const text = q.toString();
  return text ? `${path}?${text}` : path;
}

/**
 * The signed-in student's jobs (the server lists only the caller's), newest first, filtered by
 * `env`, `status` (a list) and `widget`; at most `limit`. Rejects with an ApiError.
 */
export async function myJobs({ env, status, widget, limit } = {}) {
  const page = await api(withQuery('/api/jobs', { env, status: status?.join(','), widget, limit }));
  return page.jobs;
}

/** The student's finished jobs on `envId`; none when the list cannot be read, so a widget still works. */
export const finishedJobs = (envId) => myJobs({ env: envId, status: ['finished'] }).catch(() => []);

/** The lesson widget a placeholder is (`<lesson slug>/<key>`), as the server records its work. */
export const widgetId = (root) => root.dataset.widgetId || null;
