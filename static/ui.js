// Small shared helpers for the pages: building elements, and numbers, dates and statuses worded
// in Portuguese.

/** `el('button', { class: 'primary', type: 'submit', onclick: f }, 'Treinar')`. */
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (value === undefined || value === null || value === false) continue;
    if (key === 'class') node.className = value;
    else if (key === 'text') node.textContent = value;
    else if (key === 'dataset') Object.assign(node.dataset, value);
    else if (key.startsWith('on') && typeof value === 'function') node.addEventListener(key.slice(2), value);
    else if (value === true) node.setAttribute(key, '');
    else node.setAttribute(key, String(value));
  }
  node.append(...children.flat().filter((c) => c !== null && c !== undefined && c !== false));
  return node;
}

const LOCALE = 'pt-BR';
const intFormat = new Intl.NumberFormat(LOCALE, { maximumFractionDigits: 0 });
const compactFormat = new Intl.NumberFormat(LOCALE, { notation: 'compact', maximumFractionDigits: 1 });
const dateFormat = new Intl.DateTimeFormat(LOCALE, { dateStyle: 'short', timeStyle: 'short' });

export const fmt = {
  /** 50000 → "50.000". */
  int: (n) => (Number.isFinite(n) ? intFormat.format(n) : '—'),
  /** 50000 → "50 mil": axis ticks and tight spaces. */
  compact: (n) => (Number.isFinite(n) ? compactFormat.format(n) : '—'),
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

/** The job statuses, as the API names them, in Portuguese. */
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

/** One sentence about where a job stands, for a status line. */
/**
 * The status line of a job. `saved_timesteps`, when known (the `model` event), is the step count of
 * the saved model: on a stop it includes the rollout under way, which the last update does not.
 */
export function statusSentence({ status, queue_position: queuePosition, error, num_timesteps: done, total_timesteps: total, saved_timesteps: saved }) {
  const steps = Number.isFinite(done) && Number.isFinite(total) ? `${fmt.int(done)} de ${fmt.int(total)} passos` : '';
  switch (status) {
    case 'queued':
      if (!Number.isInteger(queuePosition)) return 'Na fila, esperando um processador livre…';
      return queuePosition === 0 ? 'Na fila: é o próximo a treinar.' : `Na fila: ${queuePosition} treino(s) na frente.`;
    case 'running':
      return steps ? `Treinando: ${steps} (${fmt.pct(done / total)}).` : 'Treinando…';
    case 'finished':
      return steps ? `Concluído: ${fmt.int(done)} passos.` : 'Concluído.';
    case 'stopped':
      if (Number.isFinite(saved)) return `Parado: o modelo guardado treinou ${fmt.int(saved)} passos.`;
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

export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/**
 * What a widget remembers across reloads (its jobs), per page and per widget `index`, under
 * `reforco:<kind>:<path>:<index>` in localStorage.
 */
export function widgetMemory(kind) {
  const key = (index) => `reforco:${kind}:${window.location.pathname}:${index}`;
  return {
    get(index) {
      try {
        return JSON.parse(window.localStorage.getItem(key(index)));
      } catch {
        return null;
      }
    },
    set(index, value) {
      try {
        if (value === null) window.localStorage.removeItem(key(index));
        else window.localStorage.setItem(key(index), JSON.stringify(value));
      } catch {
        // Private windows may refuse storage; the widget works without it.
      }
    },
  };
}
