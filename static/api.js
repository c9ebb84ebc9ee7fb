// The JSON API as promises. A failed request rejects with an ApiError whose message is the
// server's own (in Portuguese, saying what was wrong and what is allowed), so the page can show it
// as is, next to the field the server names.

export class ApiError extends Error {
  constructor(message, { status = 0, code = 'error', field = null } = {}) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
    this.code = code;
    this.field = field;
  }
}

const USER_KEY = 'reforco:user';

/** The student's name chosen in the page header ('' when none): the owner of their jobs and progress. */
export function currentUser() {
  try {
    return window.localStorage.getItem(USER_KEY) || '';
  } catch {
    return '';
  }
}

/** Sets (or, with '', forgets) the student's name; pages listen for `reforco:user`. */
export function setUser(name) {
  try {
    if (name) window.localStorage.setItem(USER_KEY, name);
    else window.localStorage.removeItem(USER_KEY);
  } catch {
    // Private windows may refuse storage: the name then lasts as long as the page.
  }
  window.dispatchEvent(new CustomEvent('reforco:user', { detail: name }));
}

/**
 * `api('/api/jobs', { method: 'POST', body: {...} })` → the parsed JSON (null for 204).
 * Sends the student's name as `X-Reforco-User` (percent-encoded: headers are ASCII).
 * Rejects with an ApiError; an AbortError passes through unchanged.
 */
export async function api(path, { method = 'GET', body, signal, keepalive } = {}) {
  const init = { method, signal, keepalive, headers: { Accept: 'application/json' } };
  const user = currentUser();
  if (user) init.headers['X-Reforco-User'] = encodeURIComponent(user);
  if (body !== undefined) {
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
    });
  }
  return data;
}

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

/** `path` with the query `params` (undefined and null values left out). */
export function withQuery(path, params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) if (v !== undefined && v !== null) q.set(k, String(v));
  const text = q.toString();
  return text ? `${path}?${text}` : path;
}

/**
 * The student's jobs (the name in the header, or the anonymous ones), newest first, filtered by
 * `env`, `status` (a list) and `widget`; at most `limit`. Rejects with an ApiError.
 */
export async function myJobs({ env, status, widget, limit } = {}) {
  const page = await api(withQuery('/api/jobs', { mine: true, env, status: status?.join(','), widget, limit }));
  return page.jobs;
}

/** The student's finished jobs on `envId`; none when the list cannot be read, so a widget still works. */
export const finishedJobs = (envId) => myJobs({ env: envId, status: ['finished'] }).catch(() => []);

/** The lesson widget a placeholder is (`<lesson slug>/<key>`), as the server records its work. */
export const widgetId = (root) => root.dataset.widgetId || null;
