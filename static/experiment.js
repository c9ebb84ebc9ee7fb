// The lesson's experiment: one training job per value of one hyperparameter, everything else
// from the preset, their rollout/ep_rew_mean curves overlaid. Mounted on
// `<div class="widget experiment" data-widget-id data-env data-preset data-parameter data-values
// data-total-timesteps>` (see src/course/widget.rs). The experiment is a record on the server
// (POST /api/experiments with the widget's id): a reload shows the student's latest one, a new
// run never overwrites it, and the values that do not fit the student's job limit wait their turn
// on the server and start by themselves.

import { api, envCatalog, widgetId } from './api.js';
import { LineChart, PALETTE } from './chart.js';
import { pageMetrics } from './live.js';
import { el, errorContent, fmt, isActive, overshootNote, statusBadge, STATUS_LABELS, presetName } from './ui.js';

/** STATUS_LABELS for more than one job. */
const STATUS_PLURALS = { finished: 'concluídos', stopped: 'parados', failed: 'falharam', interrupted: 'interrompidos', queued: 'na fila', running: 'treinando' };

const POLL_MS = 2000;
/** Polls of a job's metrics after it has ended: its last records reach the store a moment later. */
const SETTLE_POLLS = 2;

/** A value as the placeholder writes it (JSON, e.g. `0.0003` or `{"linear":0.001}`). */
function parseValue(token) {
  try {
    return JSON.parse(token);
  } catch {
    return token;
  }
}

/** How a value reads in the legend and the table: as it would be written in Python. */
function valueLabel(value, token) {
  if (value && typeof value === 'object' && 'linear' in value) return `linear de ${value.linear} até 0`;
  return typeof value === 'string' ? value : token;
}

const median = (xs) => {
  const s = xs.filter(Number.isFinite).sort((a, b) => a - b);
  if (!s.length) return NaN;
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};

const plural = (n, one, many) => `${n} ${n === 1 ? one : many}`;

export async function mount(root) {
  const { env, parameter, values } = root.dataset;
  if (!env || !parameter || !values) throw new Error('faltam data-env, data-parameter ou data-values no experimento.');
  const envs = await envCatalog();
  const info = envs.find((e) => e.id === env);
  if (!info) throw new Error(`o ambiente ${env} não existe neste servidor.`);
  const experiment = new Experiment(root, info);
  await experiment.restore();
}

class Experiment {
  constructor(root, info) {
    this.root = root;
    this.widget = widgetId(root);
    this.record = null;
    this.info = info;
    this.env = root.dataset.env;
    this.preset = root.dataset.preset || 'course';
    this.parameter = root.dataset.parameter;
    this.total = Number(root.dataset.totalTimesteps) || null;
    this.runs = root.dataset.values
      .split(/\s+/)
      .filter(Boolean)
      .map((token, i) => {
        const value = parseValue(token);
        return { token, value, label: valueLabel(value, token), color: PALETTE[i % PALETTE.length], job: null, state: null, error: null };
      });
    this.timer = 0;
    this.polling = false;
    this.submitting = false;
    this.build();
  }

  build() {
    const n = this.runs.length;
    const steps = fmt.int(this.total);
    const values = this.runs.map((r) => r.label).join(', ');
    this.intro = el(
      'p',
      { class: 'xp-intro' },
      `${n} treinos de ${this.env}, preset ${presetName(this.preset)} (${this.preset}), que só diferem em `,
      el('code', { text: this.parameter }),
      ` (${values}); ${steps} passos cada.`,
    );
    this.runButton = el('button', { type: 'button', class: 'primary', dataset: { action: 'run', start: '' }, text: 'Rodar experimento', onclick: () => this.run() });
    this.stopButton = el('button', { type: 'button', class: 'danger', dataset: { action: 'stop-all', stop: '' }, text: 'Parar todos', disabled: true, onclick: () => this.stopAll() });
    this.newButton = el('button', { type: 'button', dataset: { action: 'new' }, text: 'Rodar de novo', hidden: true, onclick: () => this.run() });
    this.status = el('p', { class: 'status-line xp-status', role: 'status', 'aria-live': 'polite', text: 'Pronto para rodar.' });
    this.error = el('p', { class: 'form-error', role: 'alert', hidden: true });
    this.queueNote = el('p', {
      class: 'field-help xp-queue-note',
      text: 'Os treinos entram na fila do servidor, que tem poucos processadores: alguns esperam outro terminar para começar. Os que passam do seu limite de treinos ao mesmo tempo ficam guardados e começam sozinhos, na ordem, assim que um treino seu terminar: não precisa apertar nada de novo. Cada vez que você roda, o experimento é novo; o anterior continua em Treinos.',
    });

    const chartBox = el('div', { class: 'xp-chart' });
    const threshold = this.info.reward_threshold;
    this.chart = new LineChart(chartBox, {
      title: 'rollout/ep_rew_mean de cada treino',
      help: 'A média do retorno dos últimos 100 episódios de treino, a cada atualização, como no TensorBoard.',
      yLabel: 'ep_rew_mean',
      xName: 'passo',
      height: 280,
      guides: Number.isFinite(threshold) ? [{ y: threshold, label: `resolvido: ${fmt.num(threshold)}` }] : [],
      emptyText: 'Aperte Rodar experimento.',
      className: 'xp-reward-chart',
    });
    for (const r of this.runs) this.chart.addSeries(r.token, { label: `${this.parameter} = ${r.label}`, color: r.color });
    // The legend names every value even before the first points.
    this.chart.legend.hidden = false;

    this.tbody = el('tbody');
    const table = el(
      'div',
      { class: 'table-wrap' },
      el(
        'table',
        { class: 'jobs-table xp-table' },
        el('caption', { class: 'sr-only', text: `Os treinos do experimento com ${this.parameter}` }),
        el(
          'thead',
          {},
          el(
            'tr',
            {},
            el('th', { scope: 'col' }, el('code', { text: this.parameter })),
            el('th', { scope: 'col', text: 'Situação' }),
            el('th', { scope: 'col', class: 'num hide-narrow', text: 'Passos' }),
            el('th', { scope: 'col', class: 'num', text: 'Último ep_rew_mean' }),
            el('th', { scope: 'col', class: 'num', text: 'time/fps (mediana)' }),
            el('th', { scope: 'col', text: 'Treino' }),
          ),
        ),
        this.tbody,
      ),
    );
    this.fpsNote = el('p', { class: 'xp-fps', hidden: true, 'aria-live': 'polite' });
    this.overshoot = el('p', { class: 'field-help xp-overshoot', hidden: true });

    this.root.replaceChildren(
      this.intro,
      el('div', { class: 'pg-actions xp-actions' }, this.runButton, this.stopButton, this.newButton, this.status),
      this.queueNote,
      this.error,
      chartBox,
      table,
      this.overshoot,
      this.fpsNote,
    );
    this.render();
  }

  /** The failed request's message (after `prefix`); without an error, clears it. */
  showError(error, prefix) {
    this.error.replaceChildren(...(error ? errorContent(error, prefix) : []));
    this.error.hidden = !error;
  }

  /** Starts a new experiment on the server: the runs that fit start now, the others wait their turn there. */
  async run() {
    this.showError(null);
    this.submitting = true;
    this.runButton.disabled = true;
    this.newButton.disabled = true;
    this.status.textContent = 'Enviando…';
    try {
      const body = this.widget
        ? { widget: this.widget }
        : { env: this.env, preset: this.preset, parameter: this.parameter, values: this.runs.map((r) => r.value), total_timesteps: this.total ?? undefined };
      const record = await api('/api/experiments', { method: 'POST', body });
      for (const r of this.runs) this.prepare(r);
      this.apply(record);
      this.root.dataset.started = 'true';
    } catch (error) {
      this.showError(error, 'O servidor não aceitou o experimento: ');
    } finally {
      this.submitting = false;
      this.newButton.disabled = false;
      this.render();
      this.poll();
    }
  }

  prepare(r) {
    r.cursor = { progress: 0, episode: 0 };
    r.xs = [];
    r.ys = [];
    r.fps = [];
    r.lastTotal = 0;
    r.settle = SETTLE_POLLS;
    r.jobId = null;
    this.chart.replace(r.token, [], []);
  }

  /** Takes the server's record of the experiment: each run's state, job and error. */
  apply(record) {
    this.record = record;
    this.root.dataset.experimentId = String(record.id);
    record.runs.forEach((run, i) => {
      const r = this.runs[i];
      if (!r) return;
      if (r.jobId !== (run.job?.id ?? null) && run.job) {
        // A run that started since the last look: its curve starts now.
        r.cursor = { progress: 0, episode: 0 };
        r.xs = [];
        r.ys = [];
        r.fps = [];
        r.settle = SETTLE_POLLS;
        this.chart.replace(r.token, [], []);
      }
      r.jobId = run.job?.id ?? null;
      r.job = run.job;
      r.state = run.state;
      r.error = run.error;
    });
  }

  async stopAll() {
    if (!this.record) return;
    this.showError(null);
    this.stopButton.disabled = true;
    this.status.textContent = 'Parando…';
    try {
      this.apply(await api(`/api/experiments/${this.record.id}/stop`, { method: 'POST' }));
    } catch (error) {
      this.showError(error, 'Não foi possível parar: ');
    }
    this.render();
    this.poll();
  }

  /** The student's latest experiment of this widget, as the server kept it. */
  async restore() {
    if (!this.widget) return;
    this.status.textContent = 'Reencontrando o seu experimento…';
    try {
      const { experiments } = await api(`/api/experiments?widget=${encodeURIComponent(this.widget)}&limit=1`);
      if (!experiments.length || this.record) {
        if (!this.record) this.status.textContent = 'Pronto para rodar.';
        return;
      }
      for (const r of this.runs) this.prepare(r);
      this.apply(experiments[0]);
    } catch (error) {
      this.showError(error, 'Não foi possível reencontrar o experimento: ');
    }
    this.render();
    this.poll();
  }

  /** One round: the record (which runs started), then each unsettled job's new progress records; again in a moment while any moves. */
  async poll() {
    if (this.polling || !this.record) return;
    this.polling = true;
    window.clearTimeout(this.timer);
    try {
      const id = this.record.id;
      const record = await api(`/api/experiments/${id}`);
      if (this.record?.id !== id) return;
      this.apply(record);
      await Promise.all(this.runs.filter((r) => r.job && r.settle > 0).map((r) => this.update(r)));
    } catch (error) {
      this.showError(error);
    } finally {
      this.polling = false;
    }
    this.render();
    if (this.record?.active || this.runs.some((r) => r.job && r.settle > 0)) this.timer = window.setTimeout(() => this.poll(), POLL_MS);
  }

  async update(r) {
    const job = r.job;
    await pageMetrics(job.id, r.cursor, {
      onProgress: (rows) => {
        if (r.job?.id !== job.id) return;
        const xs = [];
        const ys = [];
        for (const { record } of rows) {
          const x = record['time/total_timesteps'];
          r.lastTotal = Math.max(r.lastTotal, x || 0);
          if (Number.isFinite(record['time/fps'])) r.fps.push(record['time/fps']);
          const y = record['rollout/ep_rew_mean'];
          if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
          xs.push(x);
          ys.push(y);
        }
        r.xs.push(...xs);
        r.ys.push(...ys);
        this.chart.extend(r.token, xs, ys);
      },
    });
    if (!isActive(job.status)) r.settle -= 1;
  }

  render() {
    const record = this.record;
    const active = Boolean(record?.active);
    this.runButton.hidden = Boolean(record);
    this.runButton.disabled = this.submitting;
    this.stopButton.disabled = !active;
    // Again, as a new experiment, once this one has ended (or been stopped): it stays in Treinos.
    this.newButton.hidden = !record || active;
    const empty = !record
      ? 'Aperte Rodar experimento.'
      : active
        ? 'Os pontos chegam a cada atualização.'
        : 'Os treinos pararam antes da primeira atualização: ainda não há pontos.';
    if (this.chart.emptyText !== empty) {
      this.chart.emptyText = empty;
      this.chart.schedule();
    }
    if (record && !this.submitting) this.status.textContent = this.summary();
    this.root.dataset.finished = String(Boolean(record?.finished));
    this.root.dataset.active = String(active);
    this.tbody.replaceChildren(...this.runs.map((r) => this.row(r)));
    const over = this.runs.map((r) => (r.job ? overshootNote(r.job) : '')).find(Boolean) ?? '';
    this.overshoot.textContent = over;
    this.overshoot.hidden = !over;
    this.renderFps();
  }

  summary() {
    const counts = new Map();
    const add = (key) => counts.set(key, (counts.get(key) || 0) + 1);
    for (const r of this.runs) {
      if (r.job) add(r.job.status);
      else if (r.state === 'pending') add('pending');
      else add('none');
    }
    const words = { pending: ['esperando a vez', 'esperando a vez'], none: ['sem treino', 'sem treino'] };
    const parts = [...counts].map(([key, n]) => {
      const [one, many] = words[key] ?? [STATUS_LABELS[key] ?? key, STATUS_PLURALS[key] ?? STATUS_LABELS[key] ?? key];
      return `${n} ${n > 1 ? many : one}`;
    });
    let text = `Experimento #${this.record.id}: ${parts.join(', ')}.`;
    if (counts.get('pending')) {
      const n = counts.get('pending');
      text += n === 1
        ? ' 1 treino espera você ter vaga (o seu limite de treinos ao mesmo tempo) e começa sozinho assim que um treino seu terminar.'
        : ` ${n} treinos esperam você ter vaga (o seu limite de treinos ao mesmo tempo) e começam sozinhos, na ordem, assim que os seus treinos forem terminando.`;
    }
    const queued = this.runs.filter((r) => r.job?.status === 'queued');
    if (queued.length) {
      const first = Math.min(...queued.map((r) => (Number.isInteger(r.job.queue_position) ? r.job.queue_position : Infinity)));
      if (!Number.isFinite(first)) text += ' Na fila, esperando um processador livre.';
      else if (first === 0) text += ' O primeiro da fila é o próximo a treinar.';
      else text += ` O primeiro da fila tem ${plural(first, 'treino', 'treinos')} na frente.`;
    }
    return text;
  }

  row(r) {
    const job = r.job;
    const value = el('th', { scope: 'row' }, el('span', { class: 'swatch xp-swatch', style: `background:${r.color}`, 'aria-hidden': 'true' }), el('code', { text: r.label }));
    if (!job) {
      let text = 'ainda não rodou';
      let cls = 'muted';
      if (r.state === 'pending') text = r.error ? `esperando a vez (${r.error})` : 'esperando a vez: começa quando um treino seu terminar';
      else if (r.state === 'cancelled') [text, cls] = [r.error ? `cancelado: ${r.error}` : 'cancelado (o experimento foi parado antes)', r.error ? 'bad' : 'muted'];
      else if (r.state === 'started') [text, cls] = ['o treino foi excluído', 'bad'];
      return el('tr', { dataset: { value: r.token, state: r.state ?? 'none' } }, value, el('td', { colspan: 5, class: cls, text }));
    }
    const done = Math.max(job.num_timesteps || 0, r.lastTotal || 0);
    const last = r.ys?.length ? r.ys[r.ys.length - 1] : NaN;
    const fps = median(r.fps || []);
    return el(
      'tr',
      { dataset: { value: r.token, jobId: job.id, status: job.status, state: r.state } },
      value,
      el(
        'td',
        {},
        statusBadge(job.status, job.queue_position),
        job.status === 'failed' && job.error ? el('span', { class: 'progress-text', text: job.error }) : null,
        job.status === 'stopped' && !job.started_ms ? el('span', { class: 'progress-text', text: 'antes de começar' }) : null,
      ),
      el('td', { class: 'num hide-narrow' }, `${fmt.int(done)}`, el('span', { class: 'progress-text', text: `de ${fmt.int(job.total_timesteps)}` })),
      el('td', { class: 'num', dataset: { last: Number.isFinite(last) ? last : '' }, text: fmt.num(last) }),
      el('td', { class: 'num', text: Number.isFinite(fps) ? fmt.int(fps) : '—' }),
      el('td', {}, el('a', { href: `/jobs/${job.id}`, text: `#${job.id}`, 'aria-label': `ver o treino #${job.id} (${this.parameter} = ${r.label})` })),
    );
  }

  /** With n_envs, how many more steps per second each run measured than the one with fewest envs. */
  renderFps() {
    if (this.parameter !== 'n_envs') return;
    const measured = this.runs
      .filter((r) => r.job && Number.isFinite(Number(r.value)))
      .map((r) => ({ n: Number(r.value), fps: median(r.fps || []), job: r.job }))
      .filter((m) => Number.isFinite(m.fps) && m.fps > 0)
      .sort((a, b) => a.n - b.n);
    if (measured.length < 2) {
      this.fpsNote.hidden = true;
      return;
    }
    const base = measured[0];
    const envs = (n) => `${n} ${n === 1 ? 'env' : 'envs'}`;
    const ratios = measured
      .slice(1)
      .map((m) => `${envs(m.n)}: ${fmt.num(m.fps / base.fps, 2)}× os passos por segundo de ${envs(base.n)} (${fmt.int(m.fps)} contra ${fmt.int(base.fps)})`);
    const overlap = measured.some((a, i) => measured.some((b, j) => i < j && overlaps(a.job, b.job)));
    this.fpsNote.textContent = `Medido (mediana de time/fps): ${ratios.join('; ')}.${
      overlap
        ? ' Alguns destes treinos rodaram ao mesmo tempo e dividiram os processadores do servidor: a comparação é só aproximada.'
        : ''
    } Mais envs dão mais passos por segundo, mas cada atualização passa a usar n_steps × n_envs passos: compare também as curvas por passo.`;
    this.fpsNote.hidden = false;
  }
}

/** Whether two jobs trained during a common stretch of time. */
function overlaps(a, b) {
  if (!a.started_ms || !b.started_ms) return false;
  const aEnd = a.finished_ms ?? Date.now();
  const bEnd = b.finished_ms ?? Date.now();
  return a.started_ms < bEnd && b.started_ms < aEnd;
}
