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

/**
 * `api('/api/jobs', { method: 'POST', body: {...} })` → the parsed JSON (null for 204).
 * Rejects with an ApiError; an AbortError passes through unchanged.
 */
export async function api(path, { method = 'GET', body, signal } = {}) {
  const init = { method, signal, headers: { Accept: 'application/json' } };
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
