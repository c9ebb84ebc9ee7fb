// Small shared helpers for the pages: building elements, and numbers, dates and statuses worded
// in Portuguese; errors worded for people, with the way in when the server asks to sign in.

import { needsSignIn } from './api.js';

/** `el('button', { class: 'primary', type: 'submit', onclick: f }, 'Treinar')`. */
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (value === undefined || value === null || value === false) continue;
    if (key === 'class') node.className = value;
    else if (key === 'text') node.textContent = value;
    else if (key === 'dataset') Object.assign(node.dataset, value);
    // Through the CSSOM: the Content-Security-Policy refuses style attributes.
    else if (key === 'style') node.style.cssText = value;
    else if (key.startsWith('on') && typeof value === 'function') node.addEventListener(key.slice(2), value);
    else if (value === true) node.setAttribute(key, '');
    else node.setAttribute(key, String(value));
  }
  node.append(...children.flat().filter((c) => c !== null && c !== undefined && c !== false));
  return node;
}

/**
 * Where "Entrar na turma" leads: /entrar, which sends the student back here afterwards. Only the
 * path and query: /entrar accepts nothing else as where to go back to.
 */
export const signInHref = () => `/entrar?volta=${encodeURIComponent(window.location.pathname + window.location.search)}`;

export const signInLink = (text = 'Entrar na turma') => el('a', { class: 'sign-in-link', href: signInHref(), text });

/** The server's messages start in lower case, to follow a prefix; alone, they start a sentence. */
export const sentence = (text) => text.charAt(0).toUpperCase() + text.slice(1);

/**
 * What a widget shows for a failed request: `prefix` and the server's message and, when the
 * server asks to sign in first, the link to do it (the message alone would be a dead end).
 */
export function errorContent(error, prefix = '') {
  const text = prefix ? `${prefix}${error.message}` : sentence(error.message);
  return needsSignIn(error) ? [text, ' ', signInLink()] : [text];
}

/**
 * The inline Markdown of quiz prompts and explanations as nodes: `code`, **strong** and
 * *emphasis*. Everything else stays text, so nothing in it can become markup.
 */
export function inlineMarkdown(text) {
  const nodes = [];
  for (const [i, part] of String(text).split(/(`[^`]+`)/).entries()) {
    if (i % 2) nodes.push(el('code', { text: part.slice(1, -1) }));
    else if (part) nodes.push(...emphasis(part));
  }
  return nodes;
}

function emphasis(text) {
  const nodes = [];
  const pattern = /\*\*([^*]+)\*\*|\*([^*\s][^*]*?)\*/g;
  let last = 0;
  for (const m of text.matchAll(pattern)) {
    if (m.index > last) nodes.push(text.slice(last, m.index));
    nodes.push(m[1] !== undefined ? el('strong', { text: m[1] }) : el('em', { text: m[2] }));
    last = m.index + m[0].length;
  }
  if (last < text.length) nodes.push(text.slice(last));
  return nodes;
}

/**
 * A button that copies `text()` to the clipboard and says so for a moment; where the clipboard
 * is refused (plain http on another machine), it selects `fallback`'s text for Ctrl+C instead.
 */
export function copyButton(text, { label = 'Copiar', fallback } = {}) {
  const button = el('button', { type: 'button', class: 'copy-button', text: label });
  const status = el('span', { class: 'copy-status', role: 'status', 'aria-live': 'polite' });
  button.addEventListener('click', async () => {
    try {
      await navigator.clipboard.writeText(text());
      status.textContent = 'Copiado.';
    } catch {
      if (fallback) window.getSelection()?.selectAllChildren(fallback);
      status.textContent = 'Não deu para copiar daqui: o texto está selecionado, use Ctrl+C.';
    }
    setTimeout(() => {
      status.textContent = '';
    }, 4000);
  });
  return el('span', { class: 'copy' }, button, status);
}

const LOCALE = 'pt-BR';
const intFormat = new Intl.NumberFormat(LOCALE, { maximumFractionDigits: 0 });
const oneDecimal = new Intl.NumberFormat(LOCALE, { maximumFractionDigits: 1 });
const dateFormat = new Intl.DateTimeFormat(LOCALE, { dateStyle: 'short', timeStyle: 'short' });

export const fmt = {
  /** 50000 → "50.000". */
  int: (n) => (Number.isFinite(n) ? intFormat.format(n) : '—'),
  /** 50000 → "50 mil", 1200000 → "1,2 mi": axis ticks and tight spaces (never "m", which reads as metres). */
  compact(n) {
    if (!Number.isFinite(n)) return '—';
    const abs = Math.abs(n);
    if (abs >= 1e6) return `${oneDecimal.format(n / 1e6)} mi`;
    if (abs >= 1e3) return `${oneDecimal.format(n / 1e3)} mil`;
    return oneDecimal.format(n);
  },
  /** A measured value with `digits` significant digits: 0.000312 → "0,000312", 487.25 → "487". */
  num(x, digits = 3) {
    if (!Number.isFinite(x)) return '—';
    if (x !== 0 && (Math.abs(x) < 1e-4 || Math.abs(x) >= 1e7)) {
      const [mantissa, exponent] = x.toExponential(digits - 1).split('e');
      return `${mantissa.replace(/\.?0+$/, '').replace('.', ',')}e${exponent.replace('+', '')}`;
    }
    const abs = Math.abs(x);
    const decimals = abs >= 10 ** digits ? 0 : Math.max(0, digits - 1 - Math.floor(Math.log10(abs || 1)));
    return new Intl.NumberFormat(LOCALE, { maximumFractionDigits: Math.min(decimals, 8) }).format(x);
  },
  /** 0.953 → "95,3 %". */
  pct: (x) => (Number.isFinite(x) ? `${new Intl.NumberFormat(LOCALE, { maximumFractionDigits: 1 }).format(x * 100)}\u00a0%` : '—'),
  date: (ms) => (Number.isFinite(ms) ? dateFormat.format(new Date(ms)) : '—'),
  bytes(n) {
    if (!Number.isFinite(n)) return '—';
    const units = ['B', 'kB', 'MB', 'GB'];
    let i = 0;
    while (n >= 1000 && i < units.length - 1) {
      n /= 1000;
      i += 1;
    }
    return `${new Intl.NumberFormat(LOCALE, { maximumFractionDigits: i ? 1 : 0 }).format(n)} ${units[i]}`;
  },
  duration(ms) {
    if (!Number.isFinite(ms) || ms < 0) return '—';
    const s = Math.round(ms / 1000);
    if (s < 60) return `${s} s`;
    const m = Math.floor(s / 60);
    if (m < 60) return `${m} min ${s % 60} s`;
    return `${Math.floor(m / 60)} h ${m % 60} min`;
  },
};

/** The presets as the pages name them; the API's names (`course`, `tuned`) follow in brackets. */
export const PRESET_LABELS = { course: 'curso (padrões do SB3)', tuned: 'ajustado para o ambiente' };
export const presetName = (preset) => ({ course: 'curso', tuned: 'ajustado' })[preset] ?? preset ?? 'preset ?';

/** The baseline controllers as the pages name them. */
const POLICY_NAMES = {
  random: 'ao acaso',
  proportional: 'controlador proporcional',
  'proportional-reverse': 'proporcional com ré',
  reactive: 'reativa, desvia pelo LIDAR',
  potential: 'campo potencial',
};

/** `potential` → "campo potencial (potential)"; a name the pages do not know stays as it is. */
export const policyName = (name) => (POLICY_NAMES[name] ? `${POLICY_NAMES[name]} (${name})` : name);

export const STATUS_LABELS = {
  queued: 'na fila',
  running: 'treinando',
  finished: 'concluído',
  stopped: 'parado',
  failed: 'falhou',
  interrupted: 'interrompido',
};

export const isActive = (status) => status === 'queued' || status === 'running';

/** A pill with the status in Portuguese (and the place in the queue). */
export function statusBadge(status, queuePosition) {
  const label = STATUS_LABELS[status] || status;
  const text = status === 'queued' && Number.isInteger(queuePosition) ? `${label} (${queuePosition + 1}º)` : label;
  return el('span', { class: `status status-${status}`, dataset: { status }, text });
}

/** Steps of one rollout of `job`: `n_steps × n_envs`. */
export const rolloutSize = (job) => (job.hyperparameters?.n_steps ?? NaN) * (job.n_envs ?? job.hyperparameters?.n_envs ?? NaN);

/**
 * Why a job trained past its `total_timesteps`, in one line (or ''): as in SB3, training stops at
 * the end of the rollout that reaches the total.
 */
export function overshootNote(job) {
  const done = job.num_timesteps;
  const total = job.total_timesteps;
  const rollout = rolloutSize(job);
  if (!(done > total) || !Number.isFinite(rollout)) return '';
  return `Passou de ${fmt.int(total)} porque o treino só para no fim de um rollout, como no SB3: cada um tem n_steps × n_envs = ${fmt.int(rollout)} passos.`;
}

/**
 * The status line of a job. `num_timesteps` is the step count the API reports: after a stop, that
 * of the saved model, which includes the rollout under way.
 */
export function statusSentence(job) {
  const { status, queue_position: queuePosition, error, num_timesteps: done, total_timesteps: total } = job;
  const steps = Number.isFinite(done) && Number.isFinite(total) ? `${fmt.int(done)} de ${fmt.int(total)} passos` : '';
  const over = overshootNote(job);
  switch (status) {
    case 'queued':
      if (!Number.isInteger(queuePosition)) return 'Na fila, esperando um processador livre…';
      return queuePosition === 0 ? 'Na fila: é o próximo a treinar.' : `Na fila: ${queuePosition} treino(s) na frente.`;
    case 'running':
      return steps ? `Treinando: ${steps} (${fmt.pct(Math.min(1, done / total))}).` : 'Treinando…';
    case 'finished':
      return `${Number.isFinite(done) ? `Concluído: ${fmt.int(done)} passos.` : 'Concluído.'}${over ? ` ${over}` : ''}`;
    case 'stopped':
      if (done < rolloutSize(job)) {
        return `Parado em ${fmt.int(done)} passos, antes da primeira atualização da política (uma a cada n_steps × n_envs = ${fmt.int(rolloutSize(job))} passos): o modelo guardado ainda é o inicial, que age quase ao acaso.`;
      }
      return `Parado${Number.isFinite(done) ? ` em ${fmt.int(done)} passos` : ''}; o modelo treinado até ali foi guardado.`;
    case 'failed':
      return `O treino falhou: ${error || 'erro desconhecido'}.`;
    case 'interrupted':
      return `Interrompido${error ? `: ${error}` : ' (o servidor parou durante o treino)'}; dá para retomar do último checkpoint.`;
    default:
      return status || '';
  }
}

/**
 * Whether long optional parts (the hyperparameter form, the metric charts) start open: on a
 * phone they would push the Treinar button and the reward chart far down.
 */
export const wideScreen = () => window.matchMedia('(min-width: 52rem)').matches;

/** What a page adds to its status line while the live connection is down. */
export function connectionNote(state, detail) {
  return state === 'reconnecting' ? ` Conexão perdida; tentando de novo em ${Math.round(detail / 1000)} s…` : '';
}

/** `fn`, called at most once per animation frame however often the result is called. */
export function perFrame(fn) {
  let frame = 0;
  return () => {
    if (!frame) {
      frame = requestAnimationFrame(() => {
        frame = 0;
        fn();
      });
    }
  };
}

/**
 * A play/pause button's content: ▶ or ⏸ (drawn with CSS, as ⏸ is missing from many fonts) and
 * the word.
 */
export function playLabel(playing, playText) {
  return playing
    ? [el('span', { class: 'icon-pause', 'aria-hidden': 'true' }), 'pausar']
    : [el('span', { 'aria-hidden': 'true', text: '▶' }), playText];
}

export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
