// A job's events, live: the websocket `/api/jobs/{id}/ws` (history first, then each event as it
// happens), reconnecting with backoff while the job is active. Where websockets never get
// through (a proxy, an old server), the same events are polled from the JSON API instead.

import { api } from './api.js';
import { isActive, sleep } from './ui.js';

const POLL_MS = 1500;
const PAGE = 1000;
const MAX_BACKOFF_MS = 15000;
/** Failed first connections before giving up on websockets for this page. */
const WS_ATTEMPTS = 2;

/**
 * Pages through `/api/jobs/{id}/metrics` from `cursor` (`{progress: 0, episode: 0}` at first,
 * advanced in place, so the next call reads only what is new),
 * handing each page of progress rows and episodes to the callbacks.
 */
export async function pageMetrics(id, cursor, { onProgress, onEpisodes }) {
  for (;;) {
    const query = new URLSearchParams({
      since: cursor.progress,
      // Without episodes to read, skip them all.
      since_episode: onEpisodes ? cursor.episode : Number.MAX_SAFE_INTEGER,
      limit: PAGE,
    });
    const page = await api(`/api/jobs/${id}/metrics?${query}`);
    if (page.progress.length) {
      cursor.progress = page.progress[page.progress.length - 1].iteration;
      onProgress?.(page.progress);
    }
    if (page.episodes.length && onEpisodes) {
      cursor.episode = page.episodes[page.episodes.length - 1].id;
      onEpisodes(page.episodes.map((e) => ({ type: 'episode', ...e })));
    }
    if (page.progress.length < PAGE && page.episodes.length < PAGE) return;
  }
}

/** Every stored progress row (and, with `onEpisodes`, every episode) of a job. */
export function loadMetrics(id, callbacks) {
  return pageMetrics(id, { progress: 0, episode: 0 }, callbacks);
}

/**
 * Follows job `id`: `onReset()` whenever the history is about to be sent again (each new
 * connection), `onEvent(event)` for each event, `onConnection(state, detail)` with 'live',
 * 'reconnecting' (detail: the delay in ms), 'polling', 'ended' or 'error' (detail: the error).
 * Returns `{ close() }`.
 */
export function followJob(id, { onEvent, onReset = () => {}, onConnection = () => {} }) {
  let closed = false;
  let socket = null;
  let timer = 0;
  let attempts = 0;
  let everOpened = false;
  let active = true;

  const deliver = (event) => {
    if (event.type === 'status') active = isActive(event.status);
    onEvent(event);
  };

  const poll = async () => {
    onReset();
    onConnection('polling');
    const cursor = { progress: 0, episode: 0 };
    let seen = null;
    while (!closed) {
      try {
        const job = await api(`/api/jobs/${id}`);
        const key = `${job.status}:${job.queue_position}`;
        if (key !== seen) {
          seen = key;
          deliver({ type: 'status', status: job.status, queue_position: job.queue_position, error: job.error });
        }
        await pageMetrics(id, cursor, {
          onProgress: (rows) => rows.forEach((r) => !closed && deliver({ type: 'progress', record: r.record })),
          onEpisodes: (events) => events.forEach((e) => !closed && deliver(e)),
        });
        if (!isActive(job.status)) {
          onConnection('ended');
          return;
        }
      } catch (error) {
        onConnection('error', error);
        if (error.status === 404) return; // deleted: nothing more will come
      }
      await sleep(POLL_MS);
    }
  };

  const connect = () => {
    const url = new URL(`/api/jobs/${id}/ws`, window.location.href);
    url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
    const ws = new WebSocket(url);
    socket = ws;
    let opened = false;
    ws.addEventListener('open', () => {
      opened = true;
      everOpened = true;
      attempts = 0;
      onReset();
      onConnection('live');
    });
    ws.addEventListener('message', (message) => {
      if (closed) return;
      let event;
      try {
        event = JSON.parse(message.data);
      } catch {
        console.error('mensagem inválida do servidor', message.data);
        return;
      }
      deliver(event);
    });
    ws.addEventListener('close', () => {
      socket = null;
      if (closed) return;
      if (opened && !active) {
        onConnection('ended');
        return;
      }
      attempts += 1;
      if (!everOpened && attempts >= WS_ATTEMPTS) {
        poll();
        return;
      }
      const delay = Math.min(MAX_BACKOFF_MS, 1000 * 2 ** (attempts - 1));
      onConnection('reconnecting', delay);
      timer = setTimeout(connect, delay);
    });
  };

  connect();
  return {
    close() {
      closed = true;
      clearTimeout(timer);
      socket?.close();
    },
  };
}
