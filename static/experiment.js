// The lesson's experiment: one training job per value of one hyperparameter, everything else
// from the preset, their rollout/ep_rew_mean curves overlaid. Mounted on
// `<div class="widget experiment" data-env data-preset data-parameter data-values
// data-total-timesteps>` (see src/course/widget.rs). The jobs are remembered per page and widget,
// so a reload finds the experiment again.

import { api, envCatalog } from './api.js';
import { LineChart, PALETTE } from './chart.js';
import { pageMetrics } from './live.js';
import { el, fmt, isActive, statusBadge, STATUS_LABELS, presetName, widgetMemory } from './ui.js';

/** STATUS_LABELS for more than one job. */
const STATUS_PLURALS = { finished: 'concluídos', stopped: 'parados', failed: 'falharam', interrupted: 'interrompidos' };

const POLL_MS = 2000;
const SERVER_DEFAULT_TIMESTEPS = 100000;
/** Polls of a job's metrics after it has ended: its last records reach the store a moment later. */
const SETTLE_POLLS = 2;

const memory = widgetMemory('experiment');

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

let mounted = 0;

export async function mountExperiment(root) {
  const index = mounted;
  mounted += 1;
  const { env, parameter, values } = root.dataset;
  if (!env || !parameter || !values) throw new Error('faltam data-env, data-parameter ou data-values no experimento.');
  const envs = await envCatalog();
  const info = envs.find((e) => e.id === env);
  if (!info) throw new Error(`o ambiente ${env} não existe neste servidor.`);
  new Experiment(root, index, info);
}

class Experiment {
  constructor(root, index, info) {
    this.root = root;
    this.index = index;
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
        return { token, value, label: valueLabel(value, token), color: PALETTE[i % PALETTE.length], job: null, error: null };
      });
    this.timer = 0;
    this.polling = false;
    this.submitting = false;
    this.build();
    this.restore();
  }

  /** What the remembered experiment must match to be this one (the lesson may have changed). */
  get signature() {
    return [this.env, this.preset, this.parameter, this.total, this.runs.map((r) => r.token).join(' ')].join('|');
  }

  build() {
    const n = this.runs.length;
    const steps = this.total ? fmt.int(this.total) : `${fmt.int(SERVER_DEFAULT_TIMESTEPS)} (o padrão do servidor)`;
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
    this.newButton = el('button', { type: 'button', dataset: { action: 'new' }, text: 'Novo experimento', hidden: true, onclick: () => this.reset() });
    this.status = el('p', { class: 'status-line xp-status', role: 'status', 'aria-live': 'polite', text: 'Pronto para rodar.' });
    this.error = el('p', { class: 'form-error', role: 'alert', hidden: true });
    this.queueNote = el('p', {
      class: 'field-help xp-queue-note',
      text: 'Os treinos entram na fila do servidor, que tem poucos processadores: alguns esperam outro terminar para começar. Cada aluno pode ter até 4 treinos na fila ou rodando ao mesmo tempo.',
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

    this.root.replaceChildren(
      this.intro,
      el('div', { class: 'pg-actions xp-actions' }, this.runButton, this.stopButton, this.newButton, this.status),
      this.queueNote,
      this.error,
      chartBox,
      table,
      this.fpsNote,
    );
    this.render();
  }

  showError(message) {
    this.error.textContent = message;
    this.error.hidden = !message;
  }

  save() {
    const jobs = {};
    for (const r of this.runs) if (r.job) jobs[r.token] = r.job.id;
    memory.set(this.index, Object.keys(jobs).length ? { signature: this.signature, jobs } : null);
  }

  /** The request that trains one value: `n_envs` has its own field, the rest are hyperparameters. */
  body(r) {
    const body = { env: this.env, preset: this.preset, hyperparameters: {} };
    if (this.total) body.total_timesteps = this.total;
    if (this.parameter === 'n_envs') body.n_envs = r.value;
    else body.hyperparameters[this.parameter] = r.value;
    return body;
  }

  /** Starts a job for every value that has none yet (all of them, the first time). */
  async run() {
    this.showError('');
    this.submitting = true;
    this.runButton.disabled = true;
    this.status.textContent = 'Enviando…';
    const refused = [];
    for (const r of this.runs) {
      if (r.job) continue;
      try {
        r.job = await api('/api/jobs', { method: 'POST', body: this.body(r) });
        r.error = null;
        this.prepare(r);
        this.save();
      } catch (error) {
        r.error = error.message;
        refused.push(`${this.parameter} = ${r.label}: ${error.message}`);
        // The owner's limit and a full queue refuse the next ones too.
        if (error.status === 429 || error.status === 503) break;
      }
      this.render();
    }
    this.submitting = false;
    if (this.runs.some((r) => r.job)) this.root.dataset.started = 'true';
    if (refused.length) {
      this.showError(
        `O servidor não aceitou ${plural(refused.length, 'treino', 'treinos')} — ${refused.join(' · ')}. Quando houver vaga (pare ou espere um treino seu terminar), aperte “Rodar os que faltam”.`,
      );
    }
    this.render();
    this.poll();
  }

  prepare(r) {
    r.cursor = { progress: 0, episode: 0 };
    r.xs = [];
    r.ys = [];
    r.fps = [];
    r.lastTotal = 0;
    r.settle = SETTLE_POLLS;
    this.chart.replace(r.token, [], []);
  }

  async stopAll() {
    this.showError('');
    this.stopButton.disabled = true;
    this.status.textContent = 'Parando…';
    const errors = [];
    await Promise.all(
      this.runs
        .filter((r) => r.job && isActive(r.job.status))
        .map((r) =>
          api(`/api/jobs/${r.job.id}/stop`, { method: 'POST' }).catch((error) => {
            if (error.status !== 409) errors.push(`#${r.job.id}: ${error.message}`);
          }),
        ),
    );
    if (errors.length) this.showError(`Não foi possível parar: ${errors.join(' · ')}`);
    this.poll();
  }

  /** Forgets this experiment (its jobs stay on the server, listed in Treinos) for a new one. */
  reset() {
    window.clearTimeout(this.timer);
    for (const r of this.runs) {
      r.job = null;
      r.error = null;
      this.chart.replace(r.token, [], []);
    }
    memory.set(this.index, null);
    this.showError('');
    this.status.textContent = 'Pronto para rodar.';
    this.render();
    this.runButton.focus();
  }

  async restore() {
    const saved = memory.get(this.index);
    if (!saved || saved.signature !== this.signature || !saved.jobs) return;
    this.status.textContent = 'Reencontrando o experimento…';
    await Promise.all(
      this.runs.map(async (r) => {
        const id = saved.jobs[r.token];
        if (!id) return;
        try {
          r.job = await api(`/api/jobs/${id}`);
          this.prepare(r);
        } catch (error) {
          if (error.status !== 404) r.error = error.message;
        }
      }),
    );
    this.save();
    this.render();
    this.poll();
  }

  /** One round: each unsettled job's row and new progress records; again in a moment while any moves. */
  async poll() {
    if (this.polling) return;
    this.polling = true;
    window.clearTimeout(this.timer);
    try {
      await Promise.all(this.runs.filter((r) => r.job && r.settle > 0).map((r) => this.update(r)));
    } finally {
      this.polling = false;
    }
    this.render();
    if (this.runs.some((r) => r.job && r.settle > 0)) this.timer = window.setTimeout(() => this.poll(), POLL_MS);
  }

  async update(r) {
    const asked = r.job;
    // A reset (or a new run) while the answer travels: it is about a job no longer shown.
    const current = () => r.job === asked || r.job?.id === asked.id;
    try {
      const row = await api(`/api/jobs/${asked.id}`);
      if (!current()) return;
      r.job = row;
      await pageMetrics(row.id, r.cursor, {
        onProgress: (rows) => {
          if (!current()) return;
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
      if (current() && !isActive(row.status)) r.settle -= 1;
    } catch (error) {
      if (!current()) return;
      if (error.status === 404) {
        r.job = null;
        r.error = 'o treino foi excluído';
        this.save();
      } else {
        r.error = error.message;
      }
    }
  }

  render() {
    const withJob = this.runs.filter((r) => r.job);
    const active = withJob.filter((r) => isActive(r.job.status));
    const missing = this.runs.length - withJob.length;
    this.runButton.hidden = missing === 0;
    this.runButton.textContent = withJob.length ? 'Rodar os que faltam' : 'Rodar experimento';
    this.stopButton.disabled = active.length === 0;
    // A new experiment once this one has ended (or been stopped): its jobs stay in Treinos.
    this.newButton.hidden = withJob.length === 0 || active.length > 0;
    const empty = withJob.length ? 'Os pontos chegam a cada atualização.' : 'Aperte Rodar experimento.';
    if (this.chart.emptyText !== empty) {
      this.chart.emptyText = empty;
      this.chart.schedule();
    }
    this.runButton.disabled = this.submitting;
    if (withJob.length && !this.submitting) this.status.textContent = this.summary(withJob, missing);
    this.tbody.replaceChildren(...this.runs.map((r) => this.row(r)));
    this.renderFps();
  }

  summary(withJob, missing) {
    const counts = new Map();
    for (const r of withJob) counts.set(r.job.status, (counts.get(r.job.status) || 0) + 1);
    const parts = [...counts].map(([status, n]) => `${n} ${(n > 1 && STATUS_PLURALS[status]) || STATUS_LABELS[status] || status}`);
    if (missing) parts.push(`${missing} sem treino`);
    const queued = withJob.filter((r) => r.job.status === 'queued');
    let text = `Experimento: ${parts.join(', ')}.`;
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
      return el(
        'tr',
        { dataset: { value: r.token } },
        value,
        el('td', { colspan: 5, class: r.error ? 'bad' : 'muted', text: r.error ? `sem treino: ${r.error}` : 'ainda não rodou' }),
      );
    }
    const done = Math.max(job.num_timesteps || 0, r.lastTotal || 0);
    const last = r.ys?.length ? r.ys[r.ys.length - 1] : NaN;
    const fps = median(r.fps || []);
    return el(
      'tr',
      { dataset: { value: r.token, jobId: job.id, status: job.status } },
      value,
      el('td', {}, statusBadge(job.status, job.queue_position), job.status === 'failed' && job.error ? el('span', { class: 'progress-text', text: job.error }) : null),
      el('td', { class: 'num hide-narrow' }, `${fmt.int(done)}`, el('span', { class: 'progress-text', text: `de ${fmt.int(job.total_timesteps)}` })),
      el('td', { class: 'num', text: fmt.num(last) }),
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
