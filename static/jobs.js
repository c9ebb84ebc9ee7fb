// The jobs page: the jobs, newest first, a page at a time, with their status and progress,
// refreshed every 2 s, and the `rollout/ep_rew_mean` curves of the jobs ticked for comparison,
// overlaid in one chart. Each job is named by what sets it apart: its env, its preset, the
// hyperparameters it changed from the preset, and the lesson widget it came from.

import { api, envCatalog, withQuery } from './api.js';
import { LineChart } from './chart.js';
import { pageMetrics } from './live.js';
import { el, errorContent, fmt, isActive, presetName, statusBadge } from './ui.js';

const REFRESH_MS = 2000;
const PAGE = 100;
const CURVE_KEY = 'rollout/ep_rew_mean';
let shown = PAGE;
let envs = [];

/** A hyperparameter's value as it reads in a label: `0.001`, `linear de 0.001`. */
const valueText = (v) => (v && typeof v === 'object' && 'linear' in v ? `linear de ${v.linear}` : String(v));

/** The hyperparameters `job` changed from its preset: `["learning_rate = 1e-05"]`. */
function changes(job) {
  const preset = envs.find((e) => e.id === job.env_id)?.presets?.[job.preset];
  if (!preset) return [];
  return Object.entries(job.hyperparameters)
    .filter(([k, v]) => k !== 'seed' && JSON.stringify(v) !== JSON.stringify(preset[k]))
    .map(([k, v]) => `${k} = ${valueText(v)}`);
}

/** What sets a job apart: `CartPole-v1 · curso · learning_rate = 1e-05`. */
function jobLabel(job) {
  return [job.env_id, presetName(job.preset), ...changes(job)].join(' · ');
}

/** Where the job came from: its lesson widget (`06 · learning-rate`), or a script. */
function origin(job) {
  if (!job.widget) return el('span', { class: 'muted', text: 'API' });
  const [slug, key] = job.widget.split('/');
  return el('a', { href: `/lessons/${slug}`, title: job.widget, text: `lição ${slug.split('-')[0]} · ${key}` });
}

const app = document.getElementById('jobs-app');
const rows = new Map(); // job id → { tr, job, ... }
const compared = new Map(); // job id → metrics cursor

const banner = el('p', { class: 'form-error', role: 'alert', hidden: true });
const empty = el(
  'div',
  { class: 'empty-state', hidden: true },
  'Nenhum treino ainda. Abra uma ',
  el('a', { href: '/', text: 'lição' }),
  ' e aperte Treinar.',
);
const tbody = el('tbody');
const table = el(
  'div',
  { class: 'table-wrap', hidden: true },
  el(
    'table',
    { class: 'jobs-table' },
    el('caption', { class: 'sr-only', text: 'Treinos, do mais novo ao mais antigo' }),
    el(
      'thead',
      {},
      el(
        'tr',
        {},
        el('th', { scope: 'col' }, el('span', { class: 'sr-only', text: 'Comparar' })),
        el('th', { scope: 'col', class: 'num', text: '#' }),
        el('th', { scope: 'col', text: 'Treino' }),
        el('th', { scope: 'col', class: 'hide-narrow', text: 'Origem' }),
        el('th', { scope: 'col', text: 'Situação' }),
        el('th', { scope: 'col', text: 'Progresso' }),
        el('th', { scope: 'col', class: 'hide-narrow', text: 'Criado' }),
      ),
    ),
    tbody,
  ),
);
const compareSection = el(
  'section',
  { class: 'compare', 'aria-labelledby': 'compare-title' },
  el('h2', { id: 'compare-title', text: 'Comparar curvas' }),
  el('p', { class: 'muted', text: 'Marque treinos na tabela para sobrepor o retorno médio deles (rollout/ep_rew_mean, a média dos últimos 100 episódios).' }),
);
const chart = new LineChart(compareSection, {
  title: 'Retorno médio (rollout/ep_rew_mean)',
  yLabel: 'retorno médio',
  smoothing: 0,
  height: 300,
  className: 'compare-chart',
  emptyText: 'Marque um ou mais treinos na tabela.',
});
const more = el('button', { type: 'button', hidden: true, dataset: { action: 'more' }, text: `Mostrar mais ${PAGE} treinos, mais antigos`, onclick: () => {
  shown += PAGE;
  refresh();
} });
app.replaceChildren(banner, empty, table, more, compareSection);

function newRow(job) {
  const check = el('input', {
    type: 'checkbox',
    class: 'compare-check',
    'aria-label': `Comparar o treino #${job.id}`,
    onchange: (e) => (e.target.checked ? compare(job) : uncompare(job.id)),
  });
  const progress = el('progress', { max: 1, value: 0, 'aria-label': `Progresso do treino #${job.id}` });
  const progressText = el('span', { class: 'progress-text' });
  const status = el('td', { class: 'status-cell' });
  const tr = el(
    'tr',
    { dataset: { jobId: job.id } },
    el('td', {}, check),
    el('td', { class: 'num' }, el('a', { href: `/jobs/${job.id}`, text: `#${job.id}` })),
    el('td', { class: 'job-label', text: jobLabel(job) }),
    el('td', { class: 'hide-narrow' }, origin(job)),
    status,
    el('td', { class: 'progress-cell' }, progress, progressText),
    el('td', { class: 'hide-narrow', text: fmt.date(job.created_ms) }),
  );
  return { tr, status, progress, progressText, job };
}

function updateRow(row, job) {
  row.job = job;
  row.status.replaceChildren(statusBadge(job.status, job.queue_position));
  row.progress.max = job.total_timesteps;
  row.progress.value = Math.min(job.num_timesteps, job.total_timesteps);
  row.progressText.textContent = `${fmt.int(job.num_timesteps)} de ${fmt.int(job.total_timesteps)}`;
}

async function compare(job) {
  const cursor = { progress: 0, episode: 0 };
  compared.set(job.id, cursor);
  chart.addSeries(job.id, { label: `#${job.id} ${jobLabel(job)}` });
  await readCurve(job.id);
}

function uncompare(id) {
  compared.delete(id);
  chart.removeSeries(id);
}

async function readCurve(id) {
  const cursor = compared.get(id);
  if (!cursor) return;
  await pageMetrics(id, cursor, {
    onProgress: (progress) => {
      if (!compared.has(id)) return;
      for (const p of progress) {
        const y = p.record[CURVE_KEY];
        if (y !== undefined) chart.push(id, p.num_timesteps, y);
      }
    },
  });
}

async function refresh() {
  try {
    const page = await api(withQuery('/api/jobs', { limit: Math.min(shown, 1000) }));
    const { jobs } = page;
    more.hidden = !page.next_before || shown >= 1000;
    banner.hidden = true;
    empty.hidden = jobs.length > 0;
    table.hidden = jobs.length === 0;
    const order = [];
    for (const job of jobs) {
      let row = rows.get(job.id);
      if (!row) {
        row = newRow(job);
        rows.set(job.id, row);
      }
      updateRow(row, job);
      order.push(row.tr);
    }
    const ids = new Set(jobs.map((j) => j.id));
    for (const [id, row] of rows) {
      if (!ids.has(id)) {
        rows.delete(id);
        uncompare(id);
        row.tr.remove();
      }
    }
    // Re-inserting a row would take the focus from its checkbox: only when the order changed.
    const current = [...tbody.children];
    if (current.length !== order.length || current.some((tr, i) => tr !== order[i])) tbody.replaceChildren(...order);
    await Promise.all(jobs.filter((j) => compared.has(j.id) && isActive(j.status)).map((j) => readCurve(j.id)));
  } catch (error) {
    banner.replaceChildren(...errorContent(error, 'Não foi possível atualizar a lista: '));
    banner.hidden = false;
  }
}

async function loop() {
  if (!document.hidden) await refresh();
  setTimeout(loop, REFRESH_MS);
}

envCatalog()
  .then((list) => {
    envs = list;
  })
  .catch(() => {})
  .finally(loop);
