// Pieces shared by the pages that show evaluations (the job page, the lesson's evaluate and compare
// widgets): the figures of an evaluation beside the random baseline, the trajectories of its first
// episodes — the robot's paths on its arena, or CartPole's cart position and pole angle — and a
// player of each of those episodes. `env` is always the env's entry of GET /api/envs.

import { myJobs } from './api.js';
import { LineChart, PALETTE } from './chart.js';
import { limitOf, viewOf } from './env-layout.js';
import { Player } from './player.js';
import { TrajectoryView } from './robot.js';
import { el, fmt, STATUS_LABELS, presetName } from './ui.js';

/** Episodes the pages ask the server to return step by step. */
export const MAX_TRAJECTORIES = 5;

const signed = (x, digits) => `${x >= 0 ? '+' : '−'}${fmt.num(Math.abs(x), digits)}`;

/** "487 ± 12": evaluate_policy's mean and standard deviation of the episode returns. */
export const meanStd = (r) => `${fmt.num(r.mean_reward)} ± ${fmt.num(r.std_reward)}`;

/** `<dl class="facts">` of `[term, description]` pairs (falsy pairs are left out). */
export function factList(facts, className = 'facts eval-facts') {
  return el(
    'dl',
    { class: className },
    facts.filter(Boolean).map(([dt, dd]) => el('div', {}, el('dt', { text: dt }), el('dd', {}, dd))),
  );
}

/**
 * How much better than the random policy on the same seeds: the difference of the mean returns,
 * the ratio only when the random mean is positive (a ratio to a negative or zero mean means
 * nothing), and the success rates' difference in percentage points where the env has a success.
 */
export function improvement(r, b) {
  const diff = r.mean_reward - b.mean_reward;
  let text = `${signed(diff)} de retorno médio`;
  if (b.mean_reward > 0 && r.mean_reward >= 0) text += ` (${fmt.num(r.mean_reward / b.mean_reward, 3)}× o do acaso)`;
  if (Number.isFinite(r.success_rate) && Number.isFinite(b.success_rate)) {
    text += `; ${signed((r.success_rate - b.success_rate) * 100)} pontos percentuais de sucesso`;
  }
  return { text, diff, good: diff > 0 };
}

/** The facts of an evaluation (`result`) and, when there is one, its random `baseline`. */
export function evaluationFacts(r, b) {
  const facts = [
    ['Retorno médio ± desvio', meanStd(r)],
    Number.isFinite(r.success_rate) ? ['Taxa de sucesso', fmt.pct(r.success_rate)] : null,
    Number.isFinite(r.collision_rate) ? ['Colisões', fmt.pct(r.collision_rate)] : null,
  ];
  if (b) {
    facts.push([
      'Ao acaso, nas mesmas sementes',
      `${meanStd(b)}${Number.isFinite(b.success_rate) ? ` · sucesso ${fmt.pct(b.success_rate)}` : ''}`,
    ]);
    const gain = improvement(r, b);
    facts.push(['Melhora sobre o acaso', el('span', { class: gain.good ? 'good' : 'bad', text: gain.text })]);
  }
  return facts;
}

/** CartPole's episodes: the cart's position and the pole's angle over each, with the env's limits. */
function cartPoleCharts(parent, env, trajectories) {
  const charts = [
    { key: 'x', title: 'Posição do carrinho x (m)', scale: 1, limit: limitOf(env, 'x_threshold')?.value, unit: ' m' },
    { key: 'theta', title: 'Ângulo da haste θ (graus)', scale: 180 / Math.PI, limit: limitOf(env, 'theta_threshold')?.value, unit: '°' },
  ];
  for (const c of charts) {
    const chart = new LineChart(parent, {
      title: c.title,
      xLabel: 'passo do episódio',
      xName: 'passo',
      height: 220,
      guides: Number.isFinite(c.limit)
        ? [
            { y: c.limit * c.scale, label: `+${fmt.num(c.limit * c.scale, 2)}${c.unit}` },
            { y: -c.limit * c.scale, label: `−${fmt.num(c.limit * c.scale, 2)}${c.unit}` },
          ]
        : [],
      className: 'trajectory-chart',
    });
    trajectories.forEach((t, i) => {
      const id = `t${i}`;
      chart.addSeries(id, { label: `semente ${t.seed} (retorno ${fmt.num(t.return)})`, color: PALETTE[i % PALETTE.length], width: 1.5 });
      chart.extend(
        id,
        t.states.map((_, k) => k),
        t.states.map((s) => s[c.key] * c.scale),
      );
    });
  }
}

/**
 * The trajectories of one policy's evaluation episodes, appended to `parent`: a TrajectoryView
 * for the robot envs; for CartPole its two charts, straight into `parent` without a `title`, or in
 * a titled group with one.
 */
export function plotTrajectories(parent, env, trajectories, { title = '' } = {}) {
  if (!trajectories?.length) return;
  if (viewOf(env) === 'robot') {
    new TrajectoryView(parent, { title: title || 'Trajetórias' }).set(trajectories);
    return;
  }
  if (!title) {
    cartPoleCharts(parent, env, trajectories);
    return;
  }
  const group = el('section', { class: 'traj-group', 'aria-label': title }, el('h4', { class: 'traj-group-title', text: title }));
  parent.append(group);
  cartPoleCharts(group, env, trajectories);
}

/**
 * "Ver o agente" on an evaluation's recorded episodes (`columns`: `[{title, trajectories}]`, the
 * policies), appended to `parent`: any of them, played back at the env's real speed.
 */
export function episodePlayer(parent, env, columns) {
  const episodes = columns.flatMap((c) =>
    (c.trajectories ?? []).map((t) => ({
      label: `${c.title} · semente ${t.seed} · retorno ${fmt.num(t.return)}${t.success === true ? ' · chegou' : t.success === false ? ' · não chegou' : ''}`,
      episode: t,
    })),
  );
  if (!episodes.length) return null;
  return new Player(parent, { env, title: 'Ver o agente: os episódios desta avaliação', episodes });
}

/**
 * The student's jobs on `envId` that have a model (finished, or stopped: a stopped job saves its
 * model too), newest first.
 */
export const jobsWithModel = (envId) => myJobs({ env: envId, status: ['finished', 'stopped'] });

/** Fills `select` with the student's jobs with a model on `envId`, keeping the chosen one; answers the jobs. */
export async function reloadJobOptions(select, envId) {
  const keep = select.value;
  const jobs = await jobsWithModel(envId);
  select.replaceChildren(...jobs.map(jobOption));
  if (jobs.some((j) => String(j.id) === keep)) select.value = keep;
  return jobs;
}

/** A job as an option of a select: "#12 · 50.000 passos · tuned · concluído em 15/12/26 14:03". */
export function jobOption(job) {
  const when = fmt.date(job.finished_ms ?? job.created_ms);
  const text = `#${job.id} · ${fmt.int(job.num_timesteps)} passos · preset ${presetName(job.preset)} · ${STATUS_LABELS[job.status] ?? job.status} em ${when}`;
  return el('option', { value: job.id, text });
}

let pickers = 0;

/**
 * The first episodes of several policies on the same seeds, side by side (`columns`:
 * `[{title, trajectories}]`), in a `.eval-plots` grid appended to `container`. Where the arena
 * changes with the seed (obstacles), the episodes of all seeds on one canvas would pile their
 * obstacles up: a choice of seed then shows that one episode of every policy.
 */
export function trajectoryComparison(container, env, columns) {
  const shown = columns.filter((c) => c.trajectories?.length);
  if (!shown.length) return;
  const grid = el('div', { class: 'eval-plots' });
  const perSeed =
    viewOf(env) === 'robot' && shown.some((c) => c.trajectories.some((t) => Array.isArray(t.states?.[0]?.obstacles) && t.states[0].obstacles.length));
  if (!perSeed) {
    container.append(grid);
    for (const c of shown) plotTrajectories(grid, env, c.trajectories, { title: c.title });
    return;
  }
  const seeds = [...new Set(shown.flatMap((c) => c.trajectories.map((t) => t.seed)))].sort((a, b) => a - b);
  const views = shown.map((c) => ({ c, view: new TrajectoryView(grid, { title: c.title }) }));
  const show = (seed) => {
    for (const { c, view } of views) view.set(c.trajectories.filter((t) => t.seed === seed));
  };
  const name = `seed-picker-${pickers}`;
  pickers += 1;
  const picker = el(
    'fieldset',
    { class: 'seed-picker' },
    el('legend', { text: 'Episódio (cada semente tem seus obstáculos; todas as políticas na mesma)' }),
    seeds.map((seed, i) =>
      el(
        'label',
        { class: 'check' },
        el('input', { type: 'radio', name, value: seed, checked: i === 0, onchange: () => show(seed) }),
        `semente ${fmt.int(seed).replace(/\./g, '')}`,
      ),
    ),
  );
  container.append(picker, grid);
  show(seeds[0]);
}
